"""Many dialogue lines on one face: generate and Clear All time for 1,000 (baseline) and 10,000 distinct lines
through the generate operator (one run: core planning in worker processes, lines packed into pages), the batch,
the line-by-line write path and the shot-overlap check — linear means the 10x run takes about 10x.

    python benchmarks/bench_lines.py [--lines 10000] [--base 1000] [--batch] [--writes] [--workers N]

The operator runs ``bpy.ops.lafal.generate`` end to end on a Text block of DISTINCT lines (pieces of 1-8 words of
the Table-5 sentences, each with a made-up counter word, so no two lines are equal), blink/brow keys on. ``--batch``
also runs ``python -m addon.batch`` on as many distinct shots (the bundled face, each shot's report printed).
``--writes`` writes pre-planned lines one at a time with line.write, outside a run (a track per line, as one
generate call per line makes them), at --base and --write-lines (default 2,000: Blender's cost of each new NLA
strip grows with the strips already there, so this path is not linear; a run packs its lines). Wall and CPU
(process) time are printed: the machine may be shared, CPU time is the steadier figure.
"""
from __future__ import annotations

import argparse
import dataclasses
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "blender"))

import bpy  # noqa: E402

from addon.blender import keys, line, mapping  # noqa: E402

SENTENCES = [s.strip() for s in (ROOT / "tests" / "data" / "table5_sentences.txt").read_text(encoding="utf-8")
             .splitlines() if s.strip() and not s.startswith("#")]
LIFE_KEYS = ["AU45_Blink", "AU1_InnerBrowRaiser", "AU2_OuterBrowRaiser", "AU4_BrowLowerer"]


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)   # worker processes (core/workers.py), once they ended
    return r.ru_utime + r.ru_stime


class Clock:
    """Wall and CPU seconds since start (``workers``: the CPU of ended worker processes since start)."""
    def __init__(self):
        self.w, self.c, self.k = time.perf_counter(), time.process_time(), _children_cpu()

    def stop(self) -> tuple[float, float]:
        self.workers = _children_cpu() - self.k
        return time.perf_counter() - self.w, time.process_time() - self.c


def fresh_face(life: bool = False):
    from conftest import channel_names, make_test_face
    bpy.ops.wm.read_homefile(use_empty=True)
    return make_test_face("BenchFace", keys=channel_names() + (LIFE_KEYS if life else []))


def rows_of(obj):
    return line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))


def planned(obj, rows):
    reqs = [line.LineRequest(f"s{i}", t, start_frame=1) for i, t in enumerate(SENTENCES)]
    t0 = time.perf_counter()
    plans = line.plan_lines(reqs, 24.0, obj, rows, 1)
    return plans, (time.perf_counter() - t0) / len(reqs)


def write_and_clear(n: int, life: bool = False) -> dict:
    obj = fresh_face(life)
    rows = rows_of(obj)
    plans, _ = planned(obj, rows)
    scene = bpy.context.scene
    start, clock = 1, Clock()
    for i in range(n):
        p, curves = plans[i % len(plans)]
        shift = start - p.request.start_frame
        req = dataclasses.replace(p.request, line_id=f"L{i}", start_frame=start)
        q = dataclasses.replace(p, request=req, warnings=[], info=[])
        line.write(scene, obj, q, rows, {k: (f + shift, v) for k, (f, v) in curves.items()})
        start += int(p.analysis["duration"] * 24) + 12
    write = clock.stop()
    key = obj.data.shape_keys
    assert len(keys.line_ids(key)) == n
    tracks = len(key.animation_data.nla_tracks)
    clock = Clock()
    gone = line.clear(scene, obj, None)
    clear = clock.stop()
    assert gone == n and not keys.line_ids(key)
    assert not (key.animation_data and len(key.animation_data.nla_tracks)), "Clear All left tracks"
    return {"write": write, "clear": clear, "last": start, "tracks": tracks}


def keys_only(n: int) -> tuple[float, float]:
    """keys.write_line / keys.clear_lines alone (the NLA part of a line), on the same curves (CPU seconds)."""
    obj = fresh_face()
    plans, _ = planned(obj, rows_of(obj))
    key = obj.data.shape_keys
    start, t0 = 1, time.process_time()
    for i in range(n):
        p, curves = plans[i % len(plans)]
        shift = start - p.request.start_frame
        keys.write_line(key, f"L{i}", {k: (f + shift, v) for k, (f, v) in curves.items()})
        start += int(p.analysis["duration"] * 24) + 12
    t_write = time.process_time() - t0
    t0 = time.process_time()
    assert len(keys.clear_lines(key)) == n
    return t_write, time.process_time() - t0


def overlap_check(n: int) -> float:
    """The batch's overlap warnings on n shots, every one overlapping the next (the worst case)."""
    reqs = [line.LineRequest(f"s{i}", "a", start_frame=10 * i) for i in range(n)]
    plans = [(line.Plan(r, {}, {}, 24.0), {}) for r in reqs]
    spans = [(r.start_frame, r.start_frame + 15.0, i) for i, r in enumerate(reqs)]
    t0 = time.perf_counter()
    line._warn_overlaps(spans, [p.request for p, _ in plans], lambda i, t: plans[i][0].warnings.append(t))
    return time.perf_counter() - t0


from script_lines import counter_word, distinct_lines  # noqa: E402,F401  (bpy-free, shared)


def full_generate(n: int, life: bool = True) -> dict:
    import addon
    obj = fresh_face(life)
    addon.register()
    try:
        s = bpy.context.scene.lafal
        s.guide_voice = False
        txt = bpy.data.texts.new("script")
        txt.write("\n".join(distinct_lines(n)) + "\n")
        s.text_source, s.text_block, s.line_id, s.target = "TEXT", txt, "sc", obj
        clock = Clock()
        assert bpy.ops.lafal.generate() == {"FINISHED"}
        gen = clock.stop()
        workers_cpu = clock.workers
        tracks = len(obj.data.shape_keys.animation_data.nla_tracks)
        assert len(keys.line_ids(obj.data.shape_keys)) == n
        clock = Clock()
        assert bpy.ops.lafal.clear(all_lines=True) == {"FINISHED"}
        return {"generate": gen, "clear": clock.stop(), "workers": workers_cpu,
                "tracks": tracks}
    finally:
        addon.unregister()


def batch_run(n: int, tmp: str) -> dict:
    """``python -m addon.batch`` on a shot list of n distinct lines, onto the bundled face (a process of its own:
    wall, its CPU with its workers', its peak memory)."""
    import os
    import subprocess
    shots = Path(tmp) / f"shots{n}.tsv"
    shots.write_text("id\ttext\n" + "".join(f"s{i}\t{t}\n" for i, t in enumerate(distinct_lines(n))),
                     encoding="utf-8")
    out = Path(tmp) / f"shots{n}.blend"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "addon.batch", "--shots", str(shots), "--out", str(out)], cwd=ROOT,
                   check=True, stdout=subprocess.DEVNULL, env=dict(os.environ))
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return {"wall": wall, "cpu": cpu, "peak": after.ru_maxrss / 1024}


def _row(label, base, big, nb, nl, field):
    (bw, bc), (w, c) = base[field], big[field]
    per = lambda t, n: t / n * 1000  # noqa: E731
    print(f"{label:<22} {nb:>6}: {bw:7.2f} s wall {bc:7.2f} s cpu ({per(bc, nb):5.2f} ms/line)   {nl:>6}: {w:7.2f} s "
          f"wall {c:7.2f} s cpu ({per(c, nl):5.2f} ms/line)   cpu ratio {c / max(bc, 1e-9):5.1f} (linear: "
          f"{nl / nb:.0f})")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=10000)
    ap.add_argument("--base", type=int, default=1000)
    ap.add_argument("--full", action="store_true", help="(the default now; kept for old command lines)")
    ap.add_argument("--skip-write", action="store_true", help="(the default now; kept for old command lines)")
    ap.add_argument("--no-generate", action="store_true", help="skip the operator runs")
    ap.add_argument("--writes", action="store_true", help="also the line-by-line write path (--write-lines)")
    ap.add_argument("--write-lines", type=int, default=2000)
    ap.add_argument("--batch", action="store_true", help="also the batch (python -m addon.batch) on --base and "
                    "--lines distinct shots (minutes)")
    ap.add_argument("--workers", type=int, default=None, help="LAFAL_WORKERS for the runs (0: none; default: cores)")
    a = ap.parse_args(argv)
    if a.workers is not None:
        import os
        os.environ["LAFAL_WORKERS"] = str(a.workers)
    obj = fresh_face()
    _, per_line = planned(obj, rows_of(obj))
    print(f"plan (core analyze + animate, frames=none): {per_line * 1000:.1f} ms per Table-5 sentence")
    if a.writes:
        for life in (False, True):
            base, big = write_and_clear(a.base, life), write_and_clear(a.write_lines, life)
            tag = "with life" if life else "no life"
            _row(f"write ({tag})", base, big, a.base, a.write_lines, "write")
            _row(f"Clear All ({tag})", base, big, a.base, a.write_lines, "clear")
            print(f"{'':<22} NLA tracks on the Key at {a.write_lines} lines: {big['tracks']}; last frame {big['last']}")
        (kbw, kbc), (kw, kc) = keys_only(a.base), keys_only(a.write_lines)
        print(f"keys only (cpu): write {a.base} {kbw:.2f} s, {a.write_lines} {kw:.2f} s (ratio {kw / kbw:.1f}); "
              f"clear_lines {kbc:.3f} s, {kc:.3f} s (ratio {kc / max(kbc, 1e-9):.1f})")
    ob, on = overlap_check(10 * a.base), overlap_check(10 * a.lines)
    print(f"overlap check {10 * a.base:>6} shots {ob * 1000:7.1f} ms   {10 * a.lines:>6} shots {on * 1000:7.1f} "
          f"ms   ratio {on / max(ob, 1e-9):5.1f}")
    if not a.no_generate:
        base, big = full_generate(a.base), full_generate(a.lines)
        for n, r in ((a.base, base), (a.lines, big)):
            (w, c), k = r["generate"], r["workers"]
            print(f"operator generate {n:>6} lines: {w:7.2f} s wall; cpu {c:6.2f} s here + {k:6.2f} s in worker "
                  f"processes = {(c + k) / n * 1000:5.2f} ms/line")
        tot = lambda r: r["generate"][1] + r["workers"]  # noqa: E731
        print(f"{'':<22} wall ratio {big['generate'][0] / base['generate'][0]:5.1f}, cpu ratio "
              f"{tot(big) / max(tot(base), 1e-9):5.1f} (linear: {a.lines / a.base:.0f}); NLA tracks on the Key: "
              f"{base['tracks']} / {big['tracks']}; 10,000-line target 60 s: wall "
              f"{big['generate'][0] * 10000 / a.lines:.0f} s")
        _row("operator Clear All", base, big, a.base, a.lines, "clear")
    if a.batch:
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            b, g = batch_run(a.base, tmp), batch_run(a.lines, tmp)
        for n, r in ((a.base, b), (a.lines, g)):
            print(f"batch (bundled face) {n:>6} shots: {r['wall']:7.2f} s wall; cpu {r['cpu']:6.2f} s with its "
                  f"workers = {r['cpu'] / n * 1000:5.2f} ms/shot; peak memory of the batch process {r['peak']:.0f} MB")
        print(f"{'':<22} wall ratio {g['wall'] / b['wall']:5.1f}, cpu ratio {g['cpu'] / b['cpu']:5.1f} (linear: "
              f"{a.lines / a.base:.0f}); 10,000-shot target 60 s: wall {g['wall'] * 10000 / a.lines:.0f} s")
    print(f"peak memory (ru_maxrss) {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
