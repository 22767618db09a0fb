"""Keying a one-hour dialogue into the Lafal face: seconds from text to keys, and bulk keys vs keyframe_insert.

    python benchmarks/bench_keys.py [--minutes 60] [--line-seconds 360]

The dialogue is the ten Table-5 sentences repeated to an hour of speech, split into lines of about
--line-seconds each (a scene's worth). Also timed: the same pipeline with one line per sentence (core-bound).
Baseline in the same process: a keyframe_insert loop on a sample of the same keys, scaled per key.
Prints .blend size and peak memory (ru_maxrss).
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import bpy  # noqa: E402

from addon.blender import face, line, mapping  # noqa: E402

SENTENCES_FILE = ROOT / "tests" / "data" / "table5_sentences.txt"


def sentences() -> list[str]:
    return [s.strip() for s in SENTENCES_FILE.read_text(encoding="utf-8").splitlines() if s.strip() and not s.startswith("#")]


def load_face():
    if face.available():
        bpy.ops.wm.open_mainfile(filepath=str(face.asset_path()))
        return bpy.data.objects[face.FACE_OBJECT]
    sys.path.insert(0, str(ROOT / "tests" / "blender"))
    from conftest import make_test_face
    bpy.ops.wm.read_homefile(use_empty=True)
    return make_test_face("LafalFace")


def dialogue_lines(minutes: float, line_seconds: float) -> list[str]:
    """Texts of about line_seconds of speech each, adding up to ``minutes``."""
    from addon.core import analyze
    per = {s: analyze.analyze(s)["duration"] for s in sentences()}
    lines, cur, cur_s, total = [], [], 0.0, 0.0
    i = 0
    while total < minutes * 60:
        s = sentences()[i % len(per)]
        i += 1
        cur.append(s)
        cur_s += per[s] + 0.4
        total += per[s] + 0.4
        if cur_s >= line_seconds:
            lines.append(". ".join(cur) + ".")
            cur, cur_s = [], 0.0
    if cur:
        lines.append(". ".join(cur) + ".")
    return lines


def key_dialogue(obj, texts, fps=24) -> dict:
    rows = line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys()))
    t0 = time.perf_counter()
    plans, start, t_core = [], 1, 0.0
    for i, text in enumerate(texts):
        c0 = time.perf_counter()
        p = line.plan(line.LineRequest(line_id=f"L{i + 1:04d}", text=text, start_frame=start), fps)
        curves = line.curves_for(obj, p, rows)
        t_core += time.perf_counter() - c0
        plans.append((p, curves))
        start = int(max(float(f.max()) for f, _ in curves.values())) + 12
    w0 = time.perf_counter()
    n_keys = 0
    for p, curves in plans:
        n_keys += line.write(bpy.context.scene, obj, p, rows, curves)["keys"]
    t_write = time.perf_counter() - w0
    return {"total": time.perf_counter() - t0, "core": t_core, "write": t_write, "keys": n_keys,
            "lines": len(texts), "frames": start}


def insert_loop_per_key(obj, n_sample=3000) -> float:
    """Seconds per key for keyframe_insert on a fresh key of the same mesh (sample of n_sample keys)."""
    kb = obj.data.shape_keys.key_blocks["AU26_JawDrop"]
    ad = obj.data.shape_keys.animation_data
    saved = ad.action if ad else None
    if ad:
        ad.action = None
    t0 = time.perf_counter()
    for i in range(n_sample):
        kb.value = (i % 7) / 7
        kb.keyframe_insert("value", frame=1 + i * 0.5)
    dt = time.perf_counter() - t0
    act = obj.data.shape_keys.animation_data.action
    obj.data.shape_keys.animation_data.action = saved
    bpy.data.actions.remove(act)
    return dt / n_sample


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--line-seconds", type=float, default=360.0)
    ap.add_argument("--skip-per-sentence", action="store_true")
    args = ap.parse_args(argv)
    obj = load_face()
    texts = dialogue_lines(args.minutes, args.line_seconds)
    r = key_dialogue(obj, texts)
    print(f"one-hour dialogue as {r['lines']} lines of ~{args.line_seconds:.0f} s: {r['keys']} keys, "
          f"{r['frames']} frames")
    print(f"  text->keys total   {r['total']:.2f} s   (target < 5 s)  core {r['core']:.2f} s, keys {r['write']:.2f} s")
    per_key_bulk = r["write"] / r["keys"]
    per_key_loop = insert_loop_per_key(obj)
    print(f"  bulk write         {per_key_bulk * 1e6:.2f} us/key")
    print(f"  keyframe_insert    {per_key_loop * 1e6:.1f} us/key (3000-key sample, same process)")
    print(f"  ratio              {per_key_loop / per_key_bulk:.0f}x   (target >= 100x)")
    path = os.path.join(tempfile.mkdtemp(prefix="lafal_bench_"), "hour.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
    print(f"  .blend (compressed) {os.path.getsize(path) / 1e6:.1f} MB")
    if not args.skip_per_sentence:
        obj = load_face()
        per = dialogue_lines(args.minutes, 0.0)
        r2 = key_dialogue(obj, per)
        print(f"same hour, one line per sentence ({r2['lines']} lines): total {r2['total']:.2f} s, "
              f"core {r2['core']:.2f} s, keys {r2['write']:.2f} s")
    print(f"peak memory (max RSS) {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
