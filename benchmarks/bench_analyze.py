"""Benchmark: analyze() on a 10,000-word Indonesian text (target < 1 s), against espeak-ng's own phonemiser
(espeak_TextToPhonemes, libespeak-ng from the espeakng-loader wheel) on the same text, in the same process.
Also checks linear time: 100,000 words vs 10,000.

    .venv/bin/python benchmarks/bench_analyze.py
"""
from __future__ import annotations

import ctypes
import random
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from addon.core.analyze import analyze  # noqa: E402


def make_text(n_words: int, seed: int = 1) -> str:
    sentences = [ln for ln in (ROOT / "tests/data/table5_sentences.txt").read_text(encoding="utf-8").splitlines()
                 if ln.strip() and not ln.startswith("#")]
    extra = ("Pada tahun 2024, harga beras naik 15% menjadi Rp12.500 per kilo. Dr. Sari tinggal di Jl. Merdeka "
             "No. 17; anak-anak bermain di taman setiap sore. Apakah kamu sudah makan? Ya, sudah!")
    rng = random.Random(seed)
    pool = [s.capitalize() + "." for s in sentences] + [extra]
    words, out = 0, []
    while words < n_words:
        s = rng.choice(pool)
        out.append(s)
        words += len(s.split())
    return " ".join(out)


def espeak_phonemise(text: str) -> float:
    import espeakng_loader
    lib = ctypes.CDLL(espeakng_loader.get_library_path())
    lib.espeak_Initialize.restype = ctypes.c_int
    lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
    lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
    lib.espeak_TextToPhonemes.restype = ctypes.c_char_p
    lib.espeak_TextToPhonemes.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_int, ctypes.c_int]
    if lib.espeak_Initialize(0x02, 0, espeakng_loader.get_data_path().encode(), 0) < 0:
        raise RuntimeError("espeak-ng did not initialise")
    lib.espeak_SetVoiceByName(b"id")
    buf = ctypes.create_string_buffer(text.encode("utf-8"))
    ptr = ctypes.c_void_p(ctypes.addressof(buf))
    t0 = time.perf_counter()
    n = 0
    while ptr.value:  # the call advances ptr clause by clause, NULL at the end
        lib.espeak_TextToPhonemes(ctypes.byref(ptr), 1, 0x02)  # UTF-8 text, IPA output
        n += 1
    return time.perf_counter() - t0


def timed(fn, *args):
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def main() -> None:
    text = make_text(10_000)
    n = len(text.split())
    analyze(make_text(200, seed=2))  # warm the table caches (not the per-text work)
    t_ours = timed(analyze, text)
    print(f"analyze: {n} words in {t_ours:.3f} s = {n / t_ours:,.0f} words/s (target < 1 s)")
    try:
        t_esp = espeak_phonemise(text)
        print(f"espeak-ng TextToPhonemes (id): {t_esp:.3f} s = {n / t_esp:,.0f} words/s")
        print(f"ratio espeak/analyze: {t_esp / t_ours:.2f}x (above 1: Lafal is faster)")
    except (ImportError, OSError, RuntimeError) as exc:
        print(f"espeak-ng baseline unavailable: {exc}")
    big = make_text(100_000, seed=3)
    t_big = timed(analyze, big)
    nb = len(big.split())
    print(f"analyze: {nb} words in {t_big:.3f} s; time ratio 100k/10k = {t_big / t_ours:.1f} (linear ≈ 10)")


if __name__ == "__main__":
    main()
