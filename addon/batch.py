"""Headless Lafal: text or a shot list → keys (+ sound strips) in a .blend, optionally an mp4 with sound.

    python -m addon.batch --text "ayah membaca koran" --out out/line.blend --render out/line.mp4
    blender -b face.blend --python tools/lafal_blender.py -- --shots shots.tsv --out out/shots.blend

Shot list: TSV with a header ``id  text  audio  start  character`` (only id and text needed; relative audio paths are relative
to the TSV; a shot without a start follows the previous one after a short gap). Bad input: exit 2 and one sentence
on stderr.
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import stat
import sys
import tempfile

import bpy

from .blender import bake as bake_mod, cast, compat, face, line, mapping, packing, scene as scene_mod, targets, \
    transaction
from .core import tables
from .core.coart.controls import control_specs
from .core.commands import OneLineParser, quiet_broken_pipe
from .core.errors import LafalError
from .core import workers
from .core.gcpause import no_gc
from .ui.job import WORKERS_FROM



class BadInput(Exception):
    pass


def build_parser() -> argparse.ArgumentParser:
    ap = OneLineParser(prog="python -m addon.batch", description=__doc__.strip().splitlines()[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--text", help="one dialogue line")
    src.add_argument("--shots", help="TSV shot list: id, text, optional audio, optional start frame")
    ap.add_argument("--audio", default="", help="recording of --text (aligned; its strip plays it)")
    ap.add_argument("--line-id", default="1", help="line id for --text (default 1)")
    ap.add_argument("--blend", default="", help="input .blend (default: the current file under blender -b, else "
                                                "the bundled face)")
    ap.add_argument("--target", default="", help="mesh object to animate (default: LafalFace or the first mesh "
                                                 "with shape keys)")
    ap.add_argument("--out", default="", help="write the result to this .blend")
    ap.add_argument("--render", default="", help="render the lines to this .mp4 (H.264 + AAC)")
    ap.add_argument("--overwrite", action="store_true", help="let --render replace an existing video file")
    ap.add_argument("--engine", default="workbench", help="workbench (default, CPU), eevee or cycles")
    ap.add_argument("--resolution", default="640x640", help="WxH or one number for a square (default 640x640)")
    ap.add_argument("--fps", type=float, default=None, help="scene frame rate (default: keep the file's)")
    ap.add_argument("--start-frame", type=int, default=1)
    ap.add_argument("--guide-voice", action="store_true", help="speak lines that have no recording")
    ap.add_argument("--voice", default="female", choices=("female", "male"))
    ap.add_argument("--pitch", type=float, default=None)
    ap.add_argument("--rate", type=float, default=1.0)
    for sp in control_specs("batch"):   # the animation controls: data/controls.tsv
        if sp.kind == "choice":
            ap.add_argument(sp.flag, default=sp.default, choices=sp.values, help=sp.help)
        else:
            ap.add_argument(sp.flag, type=float, default=sp.default,
                            help=f"{sp.help} ({sp.lo:g}-{sp.hi:g}, default {sp.default:.3g})")
    ap.add_argument("--step", type=int, choices=(1, 2), default=None,
                    help="2D mouths (Grease Pencil, image sets): drawings on ones (1) or twos (2)")
    ap.add_argument("--preset", default=mapping.AUTO, help="rig preset (auto, " + ", ".join(mapping.preset_names())
                    + ") or a TSV file")
    ap.add_argument("--lexicon", metavar="TSV", default="",
                    help="user pronunciation lexicon (word<TAB>respelling) over the built-in one")
    ap.add_argument("--markers", nargs="?", const="words", default="", choices=("words", "syllables"),
                    help="timeline markers at each word (default) or syllable")
    ap.add_argument("--bake", action="store_true", help="bake every character's lines into one plain action on "
                    "its shape keys for the scene range (line tracks kept, muted)")
    return ap


def parse_resolution(text: str) -> tuple[int, int]:
    try:
        parts = [int(p) for p in text.lower().split("x")]
    except ValueError:
        parts = []
    if len(parts) == 1:
        parts *= 2
    if len(parts) != 2 or min(parts) < 4 or max(parts) > 8192:
        raise BadInput(f"The resolution {text!r} is not WxH between 4 and 8192.")
    return parts[0], parts[1]


def check_input_file(path: str, what: str) -> None:
    """A file to read: it exists and is a regular file (a folder or a pipe is named as such, not "missing")."""
    if not os.path.exists(path):
        raise BadInput(f"{what} {path} does not exist.")
    if not os.path.isfile(path):
        raise BadInput(f"{what} {path} is not a regular file (a folder, a pipe or a device).")


def check_output_file(path: str, flag: str, ext: tuple[str, ...], overwrite: bool = True) -> None:
    """A file to write: the right extension, not a folder or a device, and (unless ``overwrite``) not there yet."""
    if os.path.isdir(path):
        raise BadInput(f"{flag} {path} is a folder; give the file to write, e.g. {os.path.join(path, 'lines' + ext[0])}.")
    if not path.lower().endswith(ext):
        raise BadInput(f"{flag} needs a file name ending in {' or '.join(ext)}, not {path}.")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise BadInput(f"{flag} {path} cannot be used: {exc.strerror or exc}.") from None
    if not stat.S_ISREG(st.st_mode):
        raise BadInput(f"{flag} {path} is not a regular file (a pipe or a device); Lafal only writes files.")
    if not overwrite:
        raise BadInput(f"{flag} {path} already exists; pass --overwrite to replace it.")


def read_shots(path: str) -> list[dict]:
    check_input_file(path, "The shot list")
    rows = tables.load_user(path)
    base = os.path.dirname(os.path.abspath(path))
    shots, seen = [], set()
    for i, row in enumerate(rows, 1):
        sid, text = row.get("id", "").strip(), row.get("text", "").strip()
        if not sid or not text:
            raise BadInput(f"Shot {i} of {path} needs an id and a text.")
        if sid in seen:
            raise BadInput(f"The shot id {sid!r} appears twice in {path}.")
        seen.add(sid)
        audio = row.get("audio", "").strip()
        if audio and not os.path.isabs(audio):
            audio = os.path.join(base, audio)
        start = row.get("start", "").strip()
        try:
            start_frame = int(start) if start else None
        except ValueError:
            raise BadInput(f"The start frame of shot {sid!r} is not a whole number: {start!r}.") from None
        # optional ``character`` column: the object that speaks the shot (default: --target)
        shots.append({"id": sid, "text": text, "audio": audio, "start": start_frame,
                      "character": row.get("character", "").strip()})
    if not shots:
        raise BadInput(f"The shot list {path} has no shots.")
    return shots


def find_target(name: str):
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise BadInput(f"There is no object called {name!r} in the file.")
        return obj
    obj = bpy.data.objects.get(face.FACE_OBJECT)
    if obj is not None:
        return obj
    for obj in bpy.data.objects:
        if obj.type == "MESH" and obj.data.shape_keys and len(obj.data.shape_keys.key_blocks) > 1:
            return obj
    raise BadInput("The file has no mesh with shape keys; pass --blend with a face or --target.")


def target_rows(obj, args) -> list:
    """Mapping rows of a target: shape keys by preset, or a rig's poses / a 2D mouth's drawings (targets.py)."""
    if targets.is_other(obj):   # D2 (issue 11): armatures (rigify preset), Grease Pencil and image-set mouths
        if args.step is not None:
            obj[targets.STEP_PROP] = args.step
        return line.mapped_rows(obj, targets.rows_for(obj, args.preset))
    return line.mapped_rows(obj, preset_rows(args.preset, obj.data.shape_keys.key_blocks.keys(), repr(obj.name)))


def preset_rows(preset: str, key_names, target: str = "the target") -> list:
    if preset.lower().endswith(".tsv"):
        if not os.path.isfile(preset):
            raise BadInput(f"The rig preset file {preset} does not exist.")
        rows = mapping.apply_preset(mapping.load_user_preset(preset), key_names)
    elif preset == mapping.AUTO:   # auto-match tries every preset and says which it chose (issue 11)
        chosen, rows = mapping.automatch(key_names)
        if rows:
            print(f"auto-match: preset {chosen} for {target}")
    else:
        rows = mapping.automap(key_names, preset)
    if not rows:
        raise BadInput(f"The rig preset {preset!r} matches none of the shape keys of {target}; try --preset auto "
                       "(FACS names and ARKit aliases) or a preset file of your own.")
    return rows


def open_input(blend: str) -> None:
    if blend:
        check_input_file(blend, "The input file")
        try:
            bpy.ops.wm.open_mainfile(filepath=os.path.abspath(blend))
        except RuntimeError:
            raise BadInput(f"The input file {blend} is not a .blend file Blender can open.") from None
    elif not bpy.data.filepath:  # the bpy module starts with the default scene: use the bundled face
        if not face.available():
            raise BadInput("The bundled face (assets/face.blend) is missing; pass --blend with a face.")
        bpy.ops.wm.open_mainfile(filepath=str(face.asset_path()))


def render(scene, path: str, engine: str, resolution, with_audio: bool) -> None:
    os.makedirs(os.path.dirname(os.path.abspath(path)) or ".", exist_ok=True)
    scene.render.engine = engine
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    if engine == "CYCLES":
        scene.cycles.samples = min(scene.cycles.samples, 16)
        scene.cycles.device = "CPU"
    compat.set_video_output(scene, os.path.abspath(path), with_audio)
    if scene.camera is None:
        raise BadInput("The file has no camera to render with.")
    bpy.ops.render.render(animation=True, scene=scene.name)


def run(args) -> int:
    # 1. everything about the input that can be checked without touching the scene
    if args.text is not None and not args.text.strip():
        raise BadInput("The text is empty; pass the dialogue line with --text.")
    if args.audio and args.shots:
        raise BadInput("--audio goes with --text; put recordings in the shot list's audio column.")
    if args.audio:
        check_input_file(args.audio, "The recording")
    if args.render:
        check_output_file(args.render, "--render", (".mp4", ".m4v", ".mov", ".mkv"), overwrite=args.overwrite)
    if args.fps is not None and not (1 <= args.fps <= 240):
        raise BadInput(f"The frame rate {args.fps:g} is outside 1–240.")
    resolution = parse_resolution(args.resolution)
    if args.out:
        check_output_file(args.out, "--out", (".blend",))
    shots = read_shots(args.shots) if args.shots else [
        {"id": args.line_id, "text": args.text, "audio": args.audio, "start": args.start_frame}]
    for s in shots:
        if s["audio"]:
            check_input_file(s["audio"], f"The recording of shot {s['id']!r},")
    # 2. the file and target
    open_input(args.blend)
    scene = bpy.context.scene
    try:
        engine = compat.resolve_engine(scene, args.engine)
    except ValueError as exc:
        raise BadInput(str(exc)) from None
    if args.fps is not None:
        scene_mod.set_fps(scene, args.fps)
    obj = find_target(args.target)
    line.validate_target(obj)
    rows = target_rows(obj, args)
    out_dir = os.path.dirname(os.path.abspath(args.out)) if args.out else ""
    # without --out nothing is kept: a guide voice goes to a temp folder that is removed at the end
    tmp_dir = tempfile.mkdtemp(prefix="lafal_") if not out_dir and args.guide_voice else ""
    try:
        return _plan_write_save(args, scene, obj, rows, shots, engine, resolution,
                                os.path.join(out_dir, "lafal_audio") if out_dir else tmp_dir)
    finally:
        if tmp_dir:
            shutil.rmtree(tmp_dir, ignore_errors=True)


def _plan_write_save(args, scene, obj, rows, shots, engine, resolution, audio_dir) -> int:
    fps = scene_mod.fps(scene)
    out_dir = os.path.dirname(os.path.abspath(args.out)) if args.out else ""
    controls = {sp.name: getattr(args, sp.name) for sp in control_specs("batch")}
    # 3. plan every line (core only), then write
    reqs = [line.LineRequest(line_id=s["id"], text=s["text"], start_frame=s["start"], audio=s["audio"],
                             guide_voice=args.guide_voice and not s["audio"], voice=args.voice, pitch=args.pitch,
                             rate=args.rate, audio_dir=audio_dir, controls=controls, markers=args.markers,
                             lexicon=args.lexicon) for s in shots]
    run = transaction.Run(scene, reqs)   # before planning: a run that fails takes its guide voices back too
    try:
        # many shots: their keys and life made in worker processes too (core/workers.py; None: here only)
        pool = workers.Pool.start() if len(shots) >= WORKERS_FROM else None
        try:
            with no_gc():   # every shot's plan is held until the write: a collection would walk them all (ui/job.py)
                stage = _plan(args, reqs, shots, fps, obj, rows, pool)
                # one transaction: a shot failing while it is written (or Ctrl-C) takes back every shot; written
                # a part at a time while the workers make the next shots
                planned, results = packing.write_staged(scene, stage, run, pool)
        finally:
            if pool is not None:
                pool.close()
    except (LafalError, BadInput):
        run.rollback()
        raise
    except Exception as exc:   # Blender refused a write, the disk is full: which shot, and nothing is saved
        run.rollback()
        if run.failed_line is None:
            raise
        raise BadInput(f"Shot {run.failed_line} could not be written ({_last_line(exc)}); nothing was saved.") \
            from None
    except BaseException:
        run.rollback()
        raise
    _report(scene, results, planned, args)
    if args.out:
        os.makedirs(out_dir, exist_ok=True)
        save_blend(os.path.abspath(args.out))
        print(f"saved {args.out}")
    if args.render:
        render(scene, args.render, engine, resolution, with_audio=any(r["strip"] for r in results))
        print(f"rendered {args.render} ({scene.frame_end - scene.frame_start + 1} frames, {engine})")
    return 0


def _plan(args, reqs, shots, fps, obj, rows, pool=None):
    """Every shot placed (no scene change): the staging.Stager whose done() gives [(obj, rows, plan, curves)]."""
    if any(s.get("character") for s in shots):   # several characters: each shot on its speaker's face
        cast_of = {}
        for s in shots:
            who = s.get("character") or obj.name
            if who not in cast_of:
                o = find_target(who)
                line.validate_target(o)
                cast_of[who] = (o, target_rows(o, args))
        return cast.place_cast([(r, *cast_of[s.get("character") or obj.name]) for r, s in zip(reqs, shots)], fps,
                               args.start_frame, pool=pool, slim=True, report=True, place_first=True)
    # slim + report: each shot's report is made with its keys, which then go (the writers read the curves)
    return line.stage_lines(reqs, fps, obj, rows, args.start_frame, pool=pool, slim=True, report=True)


def _report(scene, results, planned, args) -> None:
    """The frame range, each line's summary and report on stdout (warnings on stderr), the bake."""
    first = min(r["frames"][0] for r in results)
    last = max(r["frames"][1] for r in results)
    scene.frame_start, scene.frame_end = max(0, math.floor(first)), math.ceil(last)
    for r in results:
        for w in r["warnings"]:
            print(f"warning: {r['line']}: {w}", file=sys.stderr)
        print(f"line {r['line']}: {r['keys']} keys on {r['shape_keys']} shape keys, frames "
              f"{r['frames'][0]:.0f}-{r['frames'][1]:.0f}" + (f", sound {r['strip']}" if r["strip"] else ""))
    from .core.exchange.problems import report_lines   # each line's lip-sync report, problems at frames (issue 12)
    for _, _, p, _ in planned:
        lines = p.report if p.report is not None else report_lines(p.analysis, p.animation)
        print(f"report {p.request.line_id}:\n  " + "\n  ".join(lines))
    if args.bake:
        for o in {o.name: o for o, _, _, _ in planned}.values():
            b = bake_mod.bake(scene, o, keep_lines=True)
            print(f"baked {o.name}: {b['action']}, frames {b['frames'][0]}-{b['frames'][1]}, {b['channels']} shape keys")


def save_blend(out: str) -> None:
    """Save to ``out``: the input file's own relative paths are remapped by Blender; Lafal's sounds are then made
    relative to the new .blend ("//lafal_audio/..."), so the folder can be moved or shared whole."""
    for snd in bpy.data.sounds:
        snd.filepath = bpy.path.abspath(snd.filepath)
    bpy.ops.wm.save_as_mainfile(filepath=out, compress=True)
    if not len(bpy.data.sounds):   # keys only: nothing to make relative (10,000 shots: seconds per save)
        return
    for snd in bpy.data.sounds:
        try:
            snd.filepath = "//" + os.path.relpath(snd.filepath, os.path.dirname(out)).replace(os.sep, "/")
        except ValueError:   # another drive (Windows): keep it absolute
            pass
    prefs = bpy.context.preferences.filepaths
    versions, prefs.save_version = prefs.save_version, 0   # no .blend1 from this second save
    try:
        bpy.ops.wm.save_mainfile(compress=True)
    finally:
        prefs.save_version = versions


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return 2 if exc.code else 0
    try:
        return run(args)
    except (BadInput, LafalError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:   # Ctrl-C: the conventional 130, one line, no traceback
        print("error: interrupted; nothing was saved.", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return quiet_broken_pipe()
    except OSError as exc:   # a folder that cannot be made, a disk that is full
        print(f"error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return 2
    except RuntimeError as exc:   # Blender refused to save or render; its message is one line
        print(f"error: {_last_line(exc)}", file=sys.stderr)
        return 2
    except (ValueError, TypeError, ReferenceError, MemoryError) as exc:   # a write Blender refused
        print(f"error: Lafal could not write the lines ({_last_line(exc)}); nothing was saved.", file=sys.stderr)
        return 2


def _last_line(exc) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[-1]


if __name__ == "__main__":
    sys.exit(main())
