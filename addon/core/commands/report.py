"""Lip-sync report: closure hit rate, shortest hold, flickers, largest per-frame change, lead."""
from __future__ import annotations

import argparse
import json

from ..errors import LafalInputError
from .animate import add_control_arguments, analyses, controls_of, load_json


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_control_arguments(parser)
    parser.add_argument("--animation", metavar="FILE.json", help="report on an ANIMATION JSON (from `animate --json`)")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    from ..coart import animate, format_report, report
    if args.animation:
        if args.text is not None or args.file:
            raise LafalInputError("Give either --animation or a text, not both.")
        anim = load_json(args.animation, "animation")
        analysis = load_json(args.timings, "timings") if args.timings else None
        pairs = [(anim, analysis)]
    else:
        pairs = [(animate(a, fps=args.fps, start_frame=args.start_frame, **controls_of(args)), a)
                 for a in analyses(args)]
    for anim, analysis in pairs:
        rep = report(anim, analysis)
        print(json.dumps(rep, ensure_ascii=False) if args.json else format_report(rep))
    return 0
