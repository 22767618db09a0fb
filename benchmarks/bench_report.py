"""Cost of the lip-sync report (issue 9.11: the batch prints one per shot; it was ~43 % of a 2,000-shot batch's CPU).

N distinct lines (script_lines.distinct_lines, analyze + animate(frames="none"), 24 fps, and every 4th line at 30 fps
with other controls) are reported by the report before the speed work (tests/core/report_reference.py, a verbatim
copy of coart/report.py at da92567) and by the current coart.report, in the same process, taking turns within each
round; the figure is the best round's CPU time (time.process_time) per report: the machine is shared, read the
ratio. Every report is checked to be exactly the reference's (keys, values, types, float bits). Also
coart.report.report_many (all the lines of a chunk at once, chunks of 128 as blender/mapping.finish_mapped gets
them) and problems.report_lines / report_lines_many (what the batch prints per shot).

Run: .venv/bin/python benchmarks/bench_report.py [--lines 300] [--rounds 5]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from addon.core.analyze import analyze  # noqa: E402
from addon.core.coart import animate, report  # noqa: E402
from addon.core.coart.report import report_many  # noqa: E402
from addon.core.exchange import problems  # noqa: E402
from script_lines import distinct_lines  # noqa: E402
from tests.core import report_reference as ref  # noqa: E402


def make(n: int) -> list[tuple[dict, dict]]:
    out = []
    for i, text in enumerate(distinct_lines(n)):
        a = analyze(text)
        ctl = {"fps": 30, "intensity": 0.8, "min_hold": 0.1} if i % 4 == 3 else {"fps": 24}
        out.append((animate(a, frames="none", **ctl), a))
    return out


def timed_rounds(methods: dict, data: list, rounds: int, chunk: int = 128) -> dict:
    """Best round's CPU ms per line of each method (fn(animations, analyses) on a chunk of lines). Within a
    round the methods take turns chunk by chunk, so a change in the machine's load hits them alike."""
    best = {k: float("inf") for k in methods}
    parts = [data[i:i + chunk] for i in range(0, len(data), chunk)]
    for _ in range(rounds):
        total = dict.fromkeys(methods, 0.0)
        for part in parts:
            ans, analyses = [an for an, _ in part], [a for _, a in part]
            for k, fn in methods.items():
                t0 = time.process_time()
                fn(ans, analyses)
                total[k] += time.process_time() - t0
        for k in methods:
            best[k] = min(best[k], total[k] / len(data) * 1000)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lines", type=int, default=300)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    data = make(args.lines)
    for an, a in data:                                  # same output, line by line
        ref.assert_exact(report(an, a), ref.report(an, a))
        ref.assert_exact(report(an), ref.report(an))
    print(f"{len(data)} distinct lines: every report exactly the reference's (with and without the analysis)")
    many = report_many([an for an, _ in data], [a for _, a in data])
    for rep, (an, a) in zip(many, data):
        ref.assert_exact(rep, ref.report(an, a))
    print("report_many of all of them: every report exactly the reference's")

    def each(fn):
        return lambda ans, analyses: [fn(an, a) for an, a in zip(ans, analyses)]
    best = timed_rounds({"old": each(ref.report), "new": each(report), "many": report_many,
                         "lines_old": each(lambda an, a: problems._lines(problems._check(a, an, ref.report(an, a)),
                                                                         20)),
                         "lines": each(lambda an, a: problems.report_lines(a, an)),
                         "lines_many": lambda ans, analyses: problems.report_lines_many(analyses, ans)},
                        data, args.rounds)
    old = best["old"]
    print(f"CPU ms per line (best of {args.rounds} rounds, same process, shared machine: read the ratios):")
    print(f"  report, old (da92567, tests/core/report_reference.py): {old:7.3f}")
    print(f"  report, new (coart.report), line by line:             {best['new']:7.3f}   x{old / best['new']:.2f}")
    print(f"  report_many, new, 128 lines a call:                   {best['many']:7.3f}   x{old / best['many']:.2f}")
    lo = best["lines_old"]
    print(f"  problems.report_lines (batch text), old report:       {lo:7.3f}")
    print(f"  problems.report_lines, new, line by line:             {best['lines']:7.3f}   x{lo / best['lines']:.2f}")
    print(f"  problems.report_lines_many, new, 128 lines a call:    {best['lines_many']:7.3f}   "
          f"x{lo / best['lines_many']:.2f}")


if __name__ == "__main__":
    main()
