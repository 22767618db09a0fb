"""`animate` on one huge text: time and peak memory of the CLI (``python -m addon.core animate --json``) with
``--frames none`` and ``--frames weights``, for 100,000 words and a 10,000-word baseline (ratio: linear = 10).

    python benchmarks/bench_animate_memory.py [--words 100000] [--base 10000]

Each run is its own process (peak memory = its ru_maxrss); the JSON goes to /dev/null. The text is the ten
Table-5 sentences repeated, as one line (one document; no punctuation, so no pause to cut at). Times: wall and
CPU seconds (user + system) of the command in the child; the time ratio is of CPU seconds, which the shared machine's load
changes less than wall time.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SENTENCES = [s.strip() for s in (ROOT / "tests" / "data" / "table5_sentences.txt").read_text(encoding="utf-8")
             .splitlines() if s.strip() and not s.startswith("#")]


def text_of(words: int) -> str:
    out, n, i = [], 0, 0
    while n < words:
        s = SENTENCES[i % len(SENTENCES)]
        out.append(s)
        n += len(s.split())
        i += 1
    return " ".join(out)


def child(mode: str, path: str) -> None:
    sys.path.insert(0, str(ROOT))
    from addon.core.__main__ import main
    t0, c0 = time.perf_counter(), time.process_time()
    with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
        code = main(["animate", "--json", "--frames", mode, "--file", path])
    dt = time.perf_counter() - t0
    cpu = time.process_time() - c0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"code": code, "seconds": dt, "cpu": cpu, "peak_mb": rss}), file=sys.stderr)


def run(mode: str, words: int, tmp: str) -> dict:
    path = os.path.join(tmp, f"text_{words}.txt")
    if not os.path.exists(path):
        Path(path).write_text(text_of(words) + "\n", encoding="utf-8")
    r = subprocess.run([sys.executable, __file__, "--child", mode, path], capture_output=True, text=True)
    return json.loads(r.stderr.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--words", type=int, default=100_000)
    ap.add_argument("--base", type=int, default=10_000)
    ap.add_argument("--child", nargs=2, metavar=("MODE", "FILE"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(*a.child)
        return
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("none", "weights"):
            b, big = run(mode, a.base, tmp), run(mode, a.words, tmp)
            print(f"--frames {mode:<7}  {a.base:>7} words {b['seconds']:6.1f} s (cpu {b['cpu']:5.1f}) {b['peak_mb']:5.0f} MB"
                  f"   {a.words:>7} words {big['seconds']:6.1f} s (cpu {big['cpu']:5.1f}) {big['peak_mb']:5.0f} MB   "
                  f"ratio cpu {big['cpu'] / b['cpu']:4.1f} memory {big['peak_mb'] / b['peak_mb']:4.1f}"
                  + ("" if big["code"] == 0 else f"   exit {big['code']}"))


if __name__ == "__main__":
    main()
