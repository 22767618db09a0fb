"""A generate run as one transaction (blender/transaction.py): what parking the earlier versions costs, and that
it stays linear. Same process, same face, same planned curves:

    python benchmarks/bench_transactions.py [--lines 2000] [--base 500]

For --base and --lines lines (word markers on), each over a first version of the same lines (as regenerating a
script does): written again line by line with plain ``line.write`` (no run, each line replacing its earlier
version at once: the baseline, how generate wrote before runs were transactions), as one run (park every earlier
version, write, commit) and as a run whose last line fails (park, write, roll back). Prints CPU seconds, µs per
line, the --lines/--base growth of each and its ratio to the baseline at --lines. While a run writes, the earlier
versions are still on the Key (muted), so the NLA holds up to twice the tracks; Blender's per-line costs grow with
the tracks (strip name checks, lookups by name), hence a run costs somewhat more than the baseline. The CPU of
this shared machine swings ±30 %.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "blender"))

import bpy  # noqa: E402

from addon.blender import keys, line, mapping, timings_store, transaction  # noqa: E402

SENTENCES = [s.strip() for s in (ROOT / "tests" / "data" / "table5_sentences.txt").read_text(encoding="utf-8")
             .splitlines() if s.strip() and not s.startswith("#")]


def _planned(n: int):
    from conftest import make_test_face
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_test_face("BenchFace")
    rows = line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))
    reqs = [line.LineRequest(f"s{i}", t, start_frame=1, markers="words") for i, t in enumerate(SENTENCES)]
    base = line.plan_lines(reqs, 24.0, obj, rows, 1)
    out, start = [], 1
    for i in range(n):
        p, curves = base[i % len(base)]
        shift = start - p.request.start_frame
        req = dataclasses.replace(p.request, line_id=f"L{i}", start_frame=start)
        q = dataclasses.replace(p, request=req, warnings=[], info=[])
        out.append((obj, rows, q, {k: (f + shift, v) for k, (f, v) in curves.items()}))
        start += int(p.analysis["duration"] * 24) + 12
    return obj, out


def measure(n: int) -> dict:
    obj, planned = _planned(n)
    scene = bpy.context.scene
    for o, r, p, c in planned:     # the first version (not timed)
        line.write(scene, o, p, r, c)
    t0 = time.process_time()
    for o, r, p, c in planned:
        line.write(scene, o, p, r, c)
    plain = time.process_time() - t0
    t0 = time.process_time()
    transaction.write_lines(scene, planned)
    commit = time.process_time() - t0
    real = timings_store.remember
    calls = []

    def fail_last(o, p):
        calls.append(1)
        if len(calls) == n:
            raise RuntimeError("injected")
        return real(o, p)
    timings_store.remember = fail_last
    t0 = time.process_time()
    try:
        transaction.write_lines(scene, planned)
    except RuntimeError:
        pass
    finally:
        timings_store.remember = real
    rollback = time.process_time() - t0
    assert len(keys.line_ids(obj.data.shape_keys)) == n
    return {"plain": plain, "run+commit": commit, "run+rollback": rollback}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=2000)
    ap.add_argument("--base", type=int, default=500)
    args = ap.parse_args(argv)
    base, big = measure(args.base), measure(args.lines)
    print(f"CPU seconds (process time), {args.base} and {args.lines} lines, word markers on")
    for k in base:
        print(f"  {k:13s} {base[k]:7.2f} s ({1e6 * base[k] / args.base:6.0f} µs/line)   {big[k]:7.2f} s "
              f"({1e6 * big[k] / args.lines:6.0f} µs/line)   x{big[k] / base[k]:.1f} for x{args.lines / args.base:.1f} "
              f"lines   vs plain: x{big[k] / big['plain']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
