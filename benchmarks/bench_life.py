"""Benchmark: idle life (blinks, brows, head) and strength for long dialogue, and the pitch tracker on a recording.

- life() on ~10 minutes and ~1 hour of text (the paper's Table-5 sentences joined), against coart.animate on the same
  analysis in the same process (life should cost a fraction of the mouth);
- prosody.analyse on 10 minutes of a voice-like signal (22.05 kHz), against the signal's own length (real-time
  factor) — the prosody of an hour-long recording must stay in seconds and in bounded memory (blocks of frames);
- strength.syllable_gains on the 10-minute text;
- short dialogue lines (issue 9.11): life() per line on ``--lines`` distinct 1-8-word lines (bench_lines.py's
  ``distinct_lines``), the committed code of BASE (``--base REV``: ``addon/core`` extracted with ``git archive`` and
  imported as a second package, as bench_plan.py does) against today's life() and life_many() in the same process,
  CPU time (time.process_time), best of 3 alternating rounds; the JSON of every line is checked to be the same.
Run: python benchmarks/bench_life.py [--lines 1000] [--base REV] [--short-only]
"""
from __future__ import annotations

import argparse
import importlib
import io
import json
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from addon.core.analyze import analyze  # noqa: E402
from addon.core.coart import animate, strength  # noqa: E402
from addon.core.life import HEAD_CHANNELS, LIFE_CHANNELS, life, life_many, prosody  # noqa: E402
from script_lines import distinct_lines  # noqa: E402  (bench_lines.py's lines, without bpy)

BASE = "2fee2dd"   # the last commit before life_many and the per-line speed work (issue 9.11)

TABLE5 = ROOT / "tests" / "data" / "table5_sentences.txt"
TEXTS = [t for t in TABLE5.read_text(encoding="utf-8").splitlines() if t.strip() and not t.startswith("#")]


def long_analysis(seconds: float) -> dict:
    text = " ".join(TEXTS)
    one = analyze(text)
    reps = max(1, int(seconds / one["duration"]))
    return analyze(" ".join([text] * reps))


def timed(fn, *a, **kw):
    t = time.perf_counter()
    out = fn(*a, **kw)
    return out, time.perf_counter() - t


def load_base_life(rev: str, tmp: str):
    """``addon/core/life`` at git revision ``rev`` (with the rest of its core), imported as ``lafal_life_base``."""
    blob = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "addon/core"], check=True,
                          capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(tmp)
    Path(tmp, "addon", "core").rename(Path(tmp, "lafal_life_base"))
    sys.path.insert(0, tmp)
    return importlib.import_module("lafal_life_base.life")


def short_lines(count: int, rev: str) -> int:
    analyses = [analyze(t) for t in distinct_lines(count)]
    starts = list(range(1, 1 + 100 * count, 100))                     # each line at its own start frame
    kw = {"fps": 24.0, "seed": 0}
    with tempfile.TemporaryDirectory() as tmp:
        base = load_base_life(rev, tmp)
        runs = {
            "base life() per line": lambda: [base.life(a, start_frame=s, **kw) for a, s in zip(analyses, starts)],
            "life() per line": lambda: [life(a, start_frame=s, **kw) for a, s in zip(analyses, starts)],
            "life_many(all lines)": lambda: life_many(analyses, fps=24.0, start_frames=starts, seeds=0),
            "life_many, 256 a call": lambda: [d for j in range(0, count, 256) for d in life_many(
                analyses[j:j + 256], fps=24.0, start_frames=starts[j:j + 256], seeds=0)],   # packing.LIFE_EVERY
            "life_many, no head": lambda: life_many(analyses, fps=24.0, start_frames=starts, seeds=0,
                                                    channels=LIFE_CHANNELS[:4]),
            "life_many, head only": lambda: life_many(analyses, fps=24.0, start_frames=starts, seeds=0,
                                                      channels=HEAD_CHANNELS),
        }
        best = dict.fromkeys(runs, float("inf"))
        outs = {}
        for _ in range(3):
            for name, fn in runs.items():
                c = time.process_time()
                outs[name] = fn()
                best[name] = min(best[name], time.process_time() - c)
    ref = [json.dumps(d, sort_keys=True) for d in outs["base life() per line"]]
    same = all(json.dumps(d, sort_keys=True) == r
               for name in ("life() per line", "life_many(all lines)", "life_many, 256 a call")
               for d, r in zip(outs[name], ref))
    for name, keep in (("life_many, no head", LIFE_CHANNELS[:4]), ("life_many, head only", HEAD_CHANNELS)):
        for d, r in zip(outs[name], ref):
            full = json.loads(r)
            full["channels"] = {k: v for k, v in full["channels"].items() if k in keep}
            same = same and json.dumps(full, sort_keys=True) == json.dumps(d, sort_keys=True)
    print(f"life on {count} distinct short lines (1-8 words + a counter word, fps 24, seed 0), CPU ms per line, "
          f"best of 3 rounds; base = {rev} in the same process:")
    b = best["base life() per line"]
    for name, t in best.items():
        print(f"  {name:<22} {t / count * 1e3:7.3f} ms/line   ratio base/this {b / t:5.2f}")
    print(f"  same JSON as base for every line (subsets: the same channels): {'yes' if same else 'NO'}")
    return 0 if same else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=1000)
    ap.add_argument("--base", default=BASE)
    ap.add_argument("--short-only", action="store_true")
    args = ap.parse_args(argv)
    status = short_lines(args.lines, args.base)
    if args.short_only:
        return status
    for label, secs in (("10 min", 600), ("1 hour", 3600)):
        a = long_analysis(secs)
        _, t_mouth = timed(animate, a, frames="none")
        out, t_life = timed(life, a, seed=1)
        n_keys = sum(len(v) for v in out["channels"].values())
        blinks = len(out["events"]["blinks"])
        print(f"life {label}: {a['duration']:.0f} s of speech, {t_life:.2f} s ({n_keys} keys, {blinks} blinks = "
              f"{blinks / a['duration'] * 60:.1f}/min); coart.animate {t_mouth:.2f} s; ratio life/mouth "
              f"{t_life / t_mouth:.2f}")
        if secs == 600:
            _, t_gain = timed(strength.syllable_gains, a)
            print(f"strength.syllable_gains {label} (text): {t_gain:.2f} s; ratio to the mouth {t_gain / t_mouth:.2f}")
    sr, seconds = 22050, 600
    t = np.arange(int(seconds * sr)) / sr
    f0 = 150 * 2 ** (4 * np.sin(2 * np.pi * 0.3 * t) / 12)
    ph = 2 * np.pi * np.cumsum(f0) / sr
    x = (0.2 * sum(np.sin(h * ph) / h for h in range(1, 8))).astype(np.float32)
    del t, ph
    pro, t_pro = timed(prosody.analyse, x, sr)
    err = np.abs(12 * np.log2(pro.f0[pro.voiced] / (150 * 2 ** (4 * np.sin(2 * np.pi * 0.3 * pro.times[pro.voiced])
                                                                / 12))))
    print(f"prosody.analyse {seconds // 60} min of audio: {t_pro:.2f} s, real-time factor {t_pro / seconds:.4f} "
          f"(ratio to the audio length), median pitch error {np.median(err):.3f} semitones, "
          f"voiced {pro.voiced.mean() * 100:.1f} %")
    return status


if __name__ == "__main__":
    sys.exit(main())
