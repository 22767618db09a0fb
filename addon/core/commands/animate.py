"""Text or timings → lip-sync curves on the FACS channels (the ANIMATION JSON)."""
from __future__ import annotations

import argparse
import sys

from .. import validate
from ..errors import LafalInputError
from . import LazyObject, json_line, write_json_line
from .textinput import add_text_arguments, print_warnings, read_texts


def add_control_arguments(parser: argparse.ArgumentParser) -> None:
    """Inputs and controls shared by `animate` and `report`."""
    add_text_arguments(parser)
    parser.add_argument("--timings", metavar="FILE.json",
                        help="ANALYSIS JSON (from `analyze --json` or an aligned recording) instead of a text")
    parser.add_argument("--rate", type=float, default=1.0, help="speaking rate for text input (1.0 normal)")
    parser.add_argument("--fps", type=float, default=24.0, help="frames per second (any, e.g. 23.976; default 24)")
    parser.add_argument("--start-frame", type=int, default=1, help="frame of the first sound (default 1)")
    from ..coart.controls import control_specs   # one spec per control: data/controls.tsv
    g = parser.add_argument_group("controls")
    for sp in control_specs("cli"):   # default None: the library's default applies (and is validated there)
        if sp.kind == "choice":
            g.add_argument(sp.flag, choices=sp.values, help=f"{sp.help} (default {sp.default})")
        else:
            g.add_argument(sp.flag, type=float, help=f"{sp.help} ({sp.lo:g}-{sp.hi:g}, default {sp.default:.3g})")


def controls_of(args: argparse.Namespace) -> dict:
    return {"intensity": args.intensity, "jaw": args.jaw, "lips": args.lips, "smoothing": args.smoothing,
            "anticipation": args.anticipation, "min_hold": args.min_hold, "style": args.style,
            "tolerance": args.tolerance}


def load_json(path: str, what: str):
    """The JSON document of --timings/--animation, read bounded like every exchange file (regular files and pipes
    up to 64 MB; a device such as /dev/zero is refused unread) with every failure as one sentence."""
    from ..exchange.files import load_json_file
    return load_json_file(path, what)


def analyses(args: argparse.Namespace) -> list[dict]:
    """The ANALYSIS dicts to animate: from --timings, or analyze() of each text."""
    if args.timings:
        if args.text not in (None,) or args.file:
            raise LafalInputError("Give either --timings or a text, not both.")
        return validate.analyses(load_json(args.timings, "timings"), f"timings file {args.timings}")
    from ..analyze import analyze
    out = []
    for text in read_texts(args):
        result = analyze(text, rate=args.rate)
        print_warnings(result)
        out.append(result)
    return out


def check_start_frame(args: argparse.Namespace) -> int:
    if not -validate.MAX_FRAME <= args.start_frame <= validate.MAX_FRAME:
        raise LafalInputError(f"The start frame must be within ±{validate.MAX_FRAME}.")
    return args.start_frame


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_control_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the ANIMATION JSON (one document per line)")
    parser.add_argument("--frames", choices=("weights", "none"), default="weights",
                        help="per-frame viseme weights in the JSON (default) or none (a fraction of the size)")
    # D2 (issue 11): the stepped dominant class per drawn frame, what 2D replacement mouths show
    parser.add_argument("--classes", action="store_true",
                        help='add "classes": [[frame, class], ...], the class a 2D mouth shows per drawn frame')
    parser.add_argument("--step", type=int, default=1, choices=(1, 2), help="2D drawings on ones (1) or twos (2)")
    parser.add_argument("--life", action="store_true", help="add blinks, brows and head motion (core/life)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the --life motion (default 0)")
    parser.add_argument("--strength", action="store_true",
                        help="jaw/lip strength per syllable from the voice's loudness and pitch (the timings' audio),"
                             " or from stress and phrase position for a text (coart/strength)")


def _human(anim: dict) -> str:
    ch = anim["channels"]
    lo, hi = min(k[0][0] for k in ch.values()), max(k[-1][0] for k in ch.values())
    lines = [f"{len(anim['phonemes'])} phonemes, frames {lo:g}–{hi:g} "
             f"at {anim['fps']} fps, {sum(len(v) for v in ch.values())} keys"]
    for name, keys in ch.items():
        peak = max(v for _, v in keys)
        lines.append(f"  {name:<24} {len(keys):4d} keys, peak {peak:.2f}")
    if anim.get("strength"):
        from ..coart.strength import format_range
        lines.append("  " + format_range(anim["strength"]))
    return "\n".join(lines)


def lazy_channels(parts: list) -> list:
    """animation_parts with its "channels" pairs marked as a JSON object for write_json_line."""
    return [(k, LazyObject(v) if k == "channels" else v) for k, v in parts]


def run(args: argparse.Namespace) -> int:
    from ..coart import animate
    start = check_start_frame(args)
    # the 2D classes (and life's frame range) read the per-frame weights: made for them, dropped after
    extras = getattr(args, "classes", False) or getattr(args, "life", False)
    docs = analyses(args)
    if args.json and not (extras or getattr(args, "strength", False)):
        from ..coart import animation_parts
        from ..gcpause import no_gc
        while docs:   # written a piece at a time; each analysis is let go once read (issue 9.12)
            parts = lazy_channels(animation_parts(docs.pop(0), fps=args.fps, start_frame=start, frames=args.frames,
                                                  **controls_of(args)))
            with no_gc():   # millions of small key lists made and dropped (as animate() does, core/gcpause.py)
                write_json_line(sys.stdout, parts)
            del parts
        return 0
    for analysis in docs:
        anim = animate(analysis, fps=args.fps, start_frame=start, frames="weights" if extras else args.frames,
                       **controls_of(args))
        if getattr(args, "classes", False):
            from ..coart.classes import stepped_classes
            anim["classes"] = stepped_classes(anim, args.step)
        if getattr(args, "strength", False):
            from ..coart import strength
            strength.apply(anim, analysis)
        if getattr(args, "life", False):
            from ..life import add_life
            add_life(anim, analysis, seed=args.seed)
        if args.frames == "none":
            anim["frames"] = []
        print(json_line(anim, compact=True) if args.json else _human(anim))
    return 0
