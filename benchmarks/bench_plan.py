"""Per-line planning cost of the core (issue 9.11): analyze + animate(frames="none") for a 1-word line, a Table-5
sentence (8 words) and a 96-word line, then lines per second over 1,000 distinct short lines (1-8-word pieces of
the Table-5 sentences).

The baseline runs in the same process: the committed ``addon/`` of BASE (the commit before the speed work, or
``--base REV``) is extracted with ``git archive`` into a temporary folder and imported as a second package, and
each measurement alternates baseline and current code. Times are the best of several rounds, CPU time
(time.process_time) and wall time both: this machine is shared, so read the ratios rather than the absolute
figures. Also checks that both give the same JSON for every line measured.

Second round, each against the previous code path in the same process (switched off or wrapped, same output
checked): a line whose first phoneme starts an hour into its timings (the silent lead-in skipped: coart/leadin.py,
keys._lead_in), life() on short lines (its seven channels in one simplification), analyze.retime (a skeleton copy
instead of copy.deepcopy).

First of all (issue 9.11, session 4): the add-on's per-line planning, analyze + strength (frames="none"), of
2,000 distinct lines as benchmarks/bench_lines.py makes them: the code of BASE_LINES line by line, now line by
line, and now in batches (coart.strength.animate_many_with), CPU ms per line, the same JSON checked for each line.

Session 5 (``--parts N``): each item of a line's core work as the add-on runs it (analyze, begin_with / begin,
finish_many in chunks of 128, life_many in calls of 256) on N distinct lines, BASE_PARTS against now, CPU ms per
line, every dict checked to be the same.

Run: python benchmarks/bench_plan.py [--base REV] [--lines 1000] [--no-base] [--second-only] [--distinct 2000]
     [--distinct-only] [--parts 2000]
"""
from __future__ import annotations

import argparse
import copy
import importlib
import io
import json
import os
import random
import subprocess
import sys
import tarfile
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from addon.core import analyze as cur_analyze  # noqa: E402
from addon.core import coart as cur_coart  # noqa: E402
from script_lines import distinct_lines  # noqa: E402  (bench_lines.py's lines, without bpy)

BASE = "d05455e"   # the last commit before the planning-speed work (issue 9.11)
TABLE5 = os.path.join(ROOT, "tests", "data", "table5_sentences.txt")
SENTENCE = "aku mendapat kiriman kado ulang tahun dari ibu"
LONG = " ".join(["saya makan nasi goreng di rumah makan padang"] * 12)   # 96 words


def load_base(rev: str, tmp: str, name: str = "lafal_base"):
    """(analyze module, coart package) of ``addon/core`` at git revision ``rev``, imported as ``name``."""
    blob = subprocess.run(["git", "-C", ROOT, "archive", rev, "addon/core"], check=True,
                          capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(tmp)
    os.rename(os.path.join(tmp, "addon", "core"), os.path.join(tmp, name))
    os.rmdir(os.path.join(tmp, "addon"))
    sys.path.insert(0, tmp)
    return importlib.import_module(f"{name}.analyze"), importlib.import_module(f"{name}.coart")


def plan(mods, text):
    analyze, coart = mods
    return coart.animate(analyze.analyze(text), fps=24, frames="none")


def best_of(fns, rounds=15, min_time=0.05):
    """Best per-call (cpu ms, wall ms) of each function over ``rounds`` rounds of enough calls to take about
    ``min_time``; the functions take turns within each round (the machine is shared: the best of many short
    turns is the figure least disturbed by the others' load)."""
    n = []
    for fn in fns:
        fn()
        k, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < min_time:
            fn()
            k += 1
        n.append(max(1, k))
    cpu, wall = [float("inf")] * len(fns), [float("inf")] * len(fns)
    for _ in range(rounds):
        for j, fn in enumerate(fns):
            c0, w0 = time.process_time(), time.perf_counter()
            for _ in range(n[j]):
                fn()
            cpu[j] = min(cpu[j], (time.process_time() - c0) / n[j] * 1e3)
            wall[j] = min(wall[j], (time.perf_counter() - w0) / n[j] * 1e3)
    return list(zip(cpu, wall))


def short_lines(count: int) -> list[str]:
    """``count`` distinct lines of 1-8 words cut from the Table-5 sentences, seeded."""
    with open(TABLE5, encoding="utf-8") as fh:
        sents = [ln.split() for ln in fh if ln.strip() and not ln.startswith("#")]
    rng = random.Random(0)
    seen: dict[str, None] = {}
    for s in sents:                      # every piece of every sentence first
        for k in range(1, 9):
            for i in range(len(s) - k + 1):
                seen.setdefault(" ".join(s[i:i + k]))
    words = [w for s in sents for w in s]
    while len(seen) < count:             # then pieces of shuffled word streams
        rng.shuffle(words)
        i = 0
        while i < len(words) and len(seen) < count:
            k = rng.randint(1, 8)
            seen.setdefault(" ".join(words[i:i + k]))
            i += k
    return list(seen)[:count]


def throughput(variants, lines, chunk=50):
    """Lines per second (cpu, wall) of each variant over ``lines``, the variants taking turns a chunk of lines at
    a time (so a change in the machine's load hits them alike)."""
    cpu, wall = [0.0] * len(variants), [0.0] * len(variants)
    for a in range(0, len(lines), chunk):
        for k, mods in enumerate(variants):
            c0, w0 = time.process_time(), time.perf_counter()
            for text in lines[a:a + chunk]:
                plan(mods, text)
            cpu[k] += time.process_time() - c0
            wall[k] += time.perf_counter() - w0
    return [(len(lines) / c, len(lines) / w) for c, w in zip(cpu, wall)]


def shifted(analysis: dict, seconds: float) -> dict:
    """The analysis with every start/end (and the duration) moved ``seconds`` later."""
    out = copy.deepcopy(analysis)

    def walk(o):
        if isinstance(o, dict):
            for k, v in o.items():
                if k in ("start", "end") and isinstance(v, (int, float)):
                    o[k] = v + seconds
                else:
                    walk(v)
        elif isinstance(o, list):
            for v in o:
                walk(v)
    walk(out)
    out["duration"] += seconds
    return out


def turns(fns, rounds=3):
    """Best CPU seconds of each function, taking turns."""
    best = [float("inf")] * len(fns)
    for _ in range(rounds):
        for j, fn in enumerate(fns):
            c0 = time.process_time()
            fn()
            best[j] = min(best[j], time.process_time() - c0)
    return best


def second_round(lines) -> int:
    from addon.core import life as lifemod
    from addon.core.coart import keys, leadin
    from addon.core.commands import json_line

    def full(fn):      # the lead-in computed frame by frame (both shortcuts off)
        saved = leadin.MIN_GAP, keys.LEAD_IN
        leadin.MIN_GAP, keys.LEAD_IN = 10 ** 12, 10 ** 12
        try:
            return fn()
        finally:
            leadin.MIN_GAP, keys.LEAD_IN = saved
    print("a line starting late in its sound: animate('saya makan' shifted, fps=24, frames='none'), CPU s, "
          "best of 3 turns: lead-in skipped vs computed frame by frame")
    for sec in (600.0, 3600.0):
        a = shifted(cur_analyze.analyze("saya makan"), sec)
        fast = lambda: cur_coart.animate(a, fps=24, frames="none")   # noqa: E731
        if json_line(fast()) != json_line(full(fast)):
            print("OUTPUT DIFFERS for the lead-in")
            return 1
        t = turns([fast, lambda: full(fast)])
        print(f"  lead-in {sec:6.0f} s   now {t[0]:6.3f}   frame by frame {t[1]:6.3f}   x{t[1] / t[0]:.1f}")

    real = keys.all_channel_keys

    def per_channel(frames, values, mandatory, tolerance):   # life's old way: one call per channel
        import numpy as np
        tol = np.broadcast_to(np.asarray(tolerance, float), (values.shape[1],))
        return [real(frames, values[:, j:j + 1], mandatory[:, j:j + 1], float(tol[j]))[0]
                for j in range(values.shape[1])]
    analyses = [cur_analyze.analyze(t) for t in lines[:300]]
    now = lambda: [lifemod.life(a, fps=24, seed=1) for a in analyses]   # noqa: E731

    def old():
        keys.all_channel_keys = per_channel
        try:
            return now()
        finally:
            keys.all_channel_keys = real
    if now() != old():
        print("OUTPUT DIFFERS for life")
        return 1
    t = turns([now, old])
    print(f"life() on {len(analyses)} lines of 1-8 words, ms per line (CPU): one call {t[0] / len(analyses) * 1e3:.2f}"
          f"   one per channel {t[1] / len(analyses) * 1e3:.2f}   x{t[1] / t[0]:.2f}")

    big = cur_analyze.analyze(" ".join(["saya makan nasi goreng di rumah makan padang"] * 400))
    iv = [(p["start"] * 1.1, p["end"] * 1.1) for p in cur_analyze.iter_phonemes(big)]
    skel = cur_analyze._skeleton_copy

    def deep():
        cur_analyze._skeleton_copy = copy.deepcopy
        try:
            return cur_analyze.retime(big, iv)
        finally:
            cur_analyze._skeleton_copy = skel
    fast = lambda: cur_analyze.retime(big, iv)   # noqa: E731
    if json.dumps(fast()) != json.dumps(deep()):
        print("OUTPUT DIFFERS for retime")
        return 1
    t = turns([fast, deep], rounds=5)
    print(f"analyze.retime of {len(iv)} phonemes, ms (CPU): skeleton copy {t[0] * 1e3:.0f}   deepcopy {t[1] * 1e3:.0f}"
          f"   x{t[1] / t[0]:.2f}")
    return 0


# --- issue 9.11, session 4: the add-on's per-line planning (analyze + strength, frames="none") of distinct lines ---

BASE_LINES = "2fee2dd"   # the last commit before the batch planning (coart.strength.animate_many_with)
def lines_round(n: int, tmp: str, chunk: int = 100) -> int:
    """Per-line CPU ms of analyze + strength over ``n`` distinct lines: the base (BASE_LINES, one animate_with per
    line), now one animate_with per line, and now strength.animate_many_with on ``chunk`` lines at a time (what
    the add-on's plan_lines can call); the three take turns a chunk at a time. Same JSON checked for every line."""
    from addon.core.coart import strength as cur_strength
    from addon.core.gcpause import no_gc
    b_an, _ = load_base(BASE_LINES, tmp, "lafal_base_lines")
    b_strength = importlib.import_module("lafal_base_lines.coart.strength")
    lines = distinct_lines(n)
    kw = dict(fps=24, frames="none")

    def base(texts):
        return [b_strength.animate_with(b_an.analyze(t), start_frame=1, **kw) for t in texts]

    def one(texts):
        return [cur_strength.animate_with(cur_analyze.analyze(t), start_frame=1, **kw) for t in texts]

    def many(texts):
        return cur_strength.animate_many_with([cur_analyze.analyze(t) for t in texts], start_frames=1, **kw)
    for a in range(0, n, chunk):   # the same JSON for every line (and warm caches for the timing below)
        part = lines[a:a + chunk]
        want = [json.dumps(d, sort_keys=True) for d in base(part)]
        for fn in (one, many):
            if [json.dumps(d, sort_keys=True) for d in fn(part)] != want:
                print(f"OUTPUT DIFFERS from {BASE_LINES} ({fn.__name__}) in lines {a}..{a + chunk}")
                return 1
    print(f"output identical to {BASE_LINES} on {n} distinct lines (strength, frames='none'), line by line and batched")
    cpu = [0.0, 0.0, 0.0]
    for a in range(0, n, chunk):
        part = lines[a:a + chunk]
        for k, fn in enumerate((base, one, many)):
            with no_gc():   # as animate itself: the turns differ in the garbage they leave, not in the work
                c0 = time.process_time()
                fn(part)
                cpu[k] += time.process_time() - c0
    b, o, m = (x / n * 1e3 for x in cpu)
    print(f"{n} distinct lines of 1-8 words + a counter word (bench_lines.distinct_lines), analyze + strength, "
          f"fps 24, frames='none', CPU ms per line (taking turns {chunk} lines at a time):")
    print(f"  base {BASE_LINES} (animate_with per line) {b:6.2f}   now animate_with per line {o:6.2f} (x{b / o:.2f})"
          f"   now animate_many_with x{chunk} {m:6.2f} (x{b / m:.2f})")
    return 0


# --- issue 9.11, session 5: the core's per-line work as the add-on plans lines, item by item, base vs now ---

BASE_PARTS = "da92567"   # the commit before session 5's per-line work in the core


def parts_round(n: int, tmp: str, chunk: int = 128, life_every: int = 256, rounds: int = 2) -> int:
    """CPU ms per line of each item of the add-on's planning of ``n`` distinct lines, BASE_PARTS and now taking
    turns ``life_every`` lines at a time (the order swapped every turn, ``rounds`` passes over the lines, the
    times summed): analyze; strength.begin_with (the operator) and coart.begin (the batch), each line starting
    after the previous one's last key; coart.finish_many of ``chunk`` lines at a time (blender/mapping.
    finish_mapped's chunks); life.life_many of ``life_every`` lines (blender/packing.LIFE_EVERY). Every dict is
    checked to be the same as the base's (json.dumps: same keys, order and float reprs)."""
    from addon.core import life as cur_life
    from addon.core.coart import strength as cur_strength
    from addon.core.gcpause import no_gc
    load_base(BASE_PARTS, tmp, "lafal_base_parts")
    mods = {"base": tuple(importlib.import_module(f"lafal_base_parts.{m}")
                          for m in ("analyze", "coart", "coart.strength", "life")),
            "now": (cur_analyze, cur_coart, cur_strength, cur_life)}
    lines = distinct_lines(n)
    cpu: dict = {}
    same = True
    paths = {"begin_with (strength)": lambda st, co, x, s: st.begin_with(x, fps=24, start_frame=s, frames="none"),
             "coart.begin (no strength)": lambda st, co, x, s: co.begin(x, 24, s, "none")}

    def timed(key, fn):
        with no_gc():   # as the core's own calls: the turns differ in the garbage they leave, not in the work
            c0 = time.process_time()
            out = fn()
            t = time.process_time() - c0
        cpu[key] = cpu.get(key, 0.0) + t
        return out

    def turn(who, part, start):
        an, co, st, li = mods[who]
        docs = []
        a = timed((who, "analyze"), lambda: [an.analyze(t) for t in part])
        for path, beg in paths.items():
            def begin_all():
                out, s = [], start
                for x in a:
                    out.append(beg(st, co, x, s))
                    s = int(out[-1].last_frame) + 12
                return out
            pend = timed((who, path), begin_all)
            docs += timed((who, f"finish_many x{chunk} after {path.split()[0]}"),
                          lambda: [d for k in range(0, len(pend), chunk) for d in co.finish_many(pend[k:k + chunk])])
        starts = [start + 100 * i for i in range(len(part))]
        docs += timed((who, f"life_many x{life_every}"),
                      lambda: li.life_many(a, fps=24.0, start_frames=starts, seeds=0))
        return [json.dumps(d) for d in a + docs]

    k = 0
    for _ in range(rounds):
        for j in range(0, n, life_every):
            part = lines[j:j + life_every]
            got = {who: turn(who, part, 1 + 10 * j) for who in (("base", "now") if k % 2 == 0 else ("now", "base"))}
            same = same and got["base"] == got["now"]
            k += 1
    if not same:
        print(f"OUTPUT DIFFERS from {BASE_PARTS}")
        return 1
    print(f"{n} distinct lines (script_lines.distinct_lines), fps 24, frames='none': every dict identical to "
          f"{BASE_PARTS} (analysis, both paths' animations, life)")
    print(f"CPU ms per line ({rounds} passes; base {BASE_PARTS} and now taking turns {life_every} lines at a time "
          f"in this process):")
    per = {key: t / (n * rounds) * 1e3 for key, t in cpu.items()}
    for key in [k for w, k in cpu if w == "now"]:
        b, o = per[("base", key)], per[("now", key)]
        print(f"  {key:44s} base {b:6.3f}   now {o:6.3f}   x{b / o:.2f}")
    for path in paths:
        keys_ = ["analyze", path, f"finish_many x{chunk} after {path.split()[0]}", f"life_many x{life_every}"]
        tb, tn = (sum(per[(w, k)] for k in keys_) for w in ("base", "now"))
        print(f"  all of a line, {path:29s} base {tb:6.3f}   now {tn:6.3f}   x{tb / tn:.2f}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default=BASE, help="git revision of the baseline (default: %(default)s)")
    ap.add_argument("--no-base", action="store_true", help="current code only")
    ap.add_argument("--lines", type=int, default=1000)
    ap.add_argument("--second-only", action="store_true", help="only the second round's comparisons")
    ap.add_argument("--distinct", type=int, default=2000, help="distinct lines of the issue 9.11 round (0: skip)")
    ap.add_argument("--distinct-only", action="store_true", help="only the issue 9.11 round (distinct lines)")
    ap.add_argument("--parts", type=int, default=0, metavar="N",
                    help=f"only the per-item round against {BASE_PARTS} on N distinct lines (session 5)")
    args = ap.parse_args(argv)
    if args.parts:
        with tempfile.TemporaryDirectory() as tmp:
            status = parts_round(args.parts, tmp)
            sys.path.remove(tmp)
        return status
    cur = (cur_analyze, cur_coart)
    if args.second_only:
        return second_round(short_lines(args.lines))
    if args.distinct and not args.no_base:
        with tempfile.TemporaryDirectory() as tmp:
            status = lines_round(args.distinct, tmp)
            sys.path.remove(tmp)
        if status or args.distinct_only:
            return status
    with tempfile.TemporaryDirectory() as tmp:
        base = None
        if not args.no_base:
            try:
                base = load_base(args.base, tmp)
            except (OSError, subprocess.CalledProcessError) as exc:
                print(f"baseline {args.base} not available ({exc}); current code only")
        cases = [("1 word", "halo"), ("Table-5 sentence, 8 words", SENTENCE), ("96 words", LONG)]
        lines = short_lines(args.lines)
        if base is not None:   # same output, or the comparison means nothing
            for text in [t for _, t in cases] + lines[::50]:
                if json.dumps(plan(cur, text), sort_keys=True) != json.dumps(plan(base, text), sort_keys=True):
                    print(f"OUTPUT DIFFERS from {args.base} for {text!r}")
                    return 1
            print(f"output identical to {args.base} on {len(cases) + len(lines[::50])} lines")
        print("per line, analyze + animate(fps=24, frames='none'), ms (cpu / wall): best of 15 turns, taking turns with the baseline")
        for name, text in cases:
            mods = [cur] if base is None else [cur, base]
            an = best_of([lambda m=m: m[0].analyze(text) for m in mods])
            pl = best_of([lambda m=m: plan(m, text) for m in mods])
            row = f"  {name:26s} now  {pl[0][0]:7.2f} / {pl[0][1]:7.2f}  (analyze {an[0][0]:.2f})"
            if base is not None:
                row += (f"   base {pl[1][0]:7.2f} / {pl[1][1]:7.2f}  (analyze {an[1][0]:.2f})"
                        f"   speed-up x{pl[1][0] / pl[0][0]:.2f} cpu, x{pl[1][1] / pl[0][1]:.2f} wall")
            print(row)
        print(f"{len(lines)} distinct lines of 1-8 words, lines per second (cpu / wall)")
        res = throughput([cur] if base is None else [cur, base], lines)
        ls_cur = res[0]
        row = f"  now  {ls_cur[0]:7.1f} / {ls_cur[1]:7.1f}"
        if base is not None:
            ls_b = res[1]
            row += f"   base {ls_b[0]:7.1f} / {ls_b[1]:7.1f}   ratio x{ls_cur[0] / ls_b[0]:.2f} cpu, x{ls_cur[1] / ls_b[1]:.2f} wall"
        print(row)
        if base is not None:
            sys.path.remove(tmp)
    return second_round(lines)


if __name__ == "__main__":
    sys.exit(main())
