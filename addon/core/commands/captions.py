"""Captions of a line as SubRip (.srt) or WebVTT (.vtt): words, or syllables with --syllables.

From a TEXT (timed by the text-only durations at --rate) or --timings FILE.json (the JSON of analyze, speak or
align, i.e. the times of a recording). Several texts (one per line of --file or stdin) follow each other with half
a second between them. The formats are written by core/exchange/captions.py.
"""
from __future__ import annotations

import argparse

from ..errors import LafalInputError
from ..validate import MAX_SECONDS
from .textinput import add_text_arguments

GAP_S = 0.5


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_text_arguments(parser)
    parser.add_argument("--timings", metavar="FILE.json", help="ANALYSIS JSON (analyze, speak or align) instead of a text")
    parser.add_argument("--format", choices=("srt", "vtt"), default="srt", help="SubRip (default) or WebVTT")
    parser.add_argument("--syllables", action="store_true", help="one cue per syllable instead of per word")
    parser.add_argument("--max-chars", type=int, default=0,
                        help="group words into lines of at most this many characters (0: one cue per unit)")
    parser.add_argument("--offset", type=float, default=0.0, help="seconds added to every time")
    parser.add_argument("--rate", type=float, default=1.0, help="speaking rate for text input (1.0 normal)")


def run(args: argparse.Namespace) -> int:
    from ..exchange import captions
    from .animate import analyses
    if args.max_chars < 0:
        raise LafalInputError("--max-chars must be 0 or more.")
    if not 0 <= args.offset <= MAX_SECONDS:      # also NaN; a negative time has no place in a caption file
        raise LafalInputError(f"--offset must be between 0 and {MAX_SECONDS} seconds, not {args.offset:g}.")
    unit = "syllables" if args.syllables else "words"
    cues, offset = [], float(args.offset)
    if args.timings:          # read bounded (a device is refused), then checked against the contract
        if args.text is not None or args.file:
            raise LafalInputError("Give either --timings or a text, not both.")
        from .. import validate
        from ..exchange import files
        docs = validate.analyses(files.load_json_file(args.timings, "timings"), f"timings file {args.timings}")
    else:
        docs = analyses(args)
    for analysis in docs:
        cues += captions.cues(analysis, unit=unit, max_chars=args.max_chars, offset=offset)
        offset += float(analysis.get("duration") or 0.0) + GAP_S
    if not cues:
        raise LafalInputError("There is nothing to caption.")
    out = captions.to_vtt(cues) if args.format == "vtt" else captions.to_srt(cues)
    print(out, end="" if out.endswith("\n") else "\n")
    return 0
