"""Write a line's timings in another tool's format (Rhubarb, Moho, Papagayo-NG, SRT/WebVTT captions, Lafal JSON)."""
from __future__ import annotations

import argparse
import sys

from ..errors import LafalInputError
from .textinput import add_text_arguments, check_text, print_warnings, read_texts


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..exchange.formats import EXPORTS
    add_text_arguments(parser)
    parser.add_argument("--format", required=True, choices=EXPORTS, help="the format to write")
    parser.add_argument("--timings", metavar="FILE.json", help="ANALYSIS JSON (analyze/align/import) instead of a text")
    parser.add_argument("--fps", type=float, default=24.0, help="frames per second of moho, pg2 and animation (24)")
    parser.add_argument("--rate", type=float, default=1.0, help="speaking rate for text input (1.0 normal)")
    parser.add_argument("--unit", choices=("words", "syllables", "phonemes"), default="words",
                        help="unit of captions (srt, vtt: words or syllables) and of audacity labels")
    parser.add_argument("--max-chars", type=int, default=0,
                        help="captions: group units into lines of at most N characters (0: one cue per unit)")
    parser.add_argument("--voice", default="Voice 1", help="pg2: the voice (character) name")
    parser.add_argument("--sound", default="", help="rhubarb-json/xml, pg2: the sound file the timings belong to")
    parser.add_argument("--extended-shapes", default="GHX", metavar="GHX",
                        help="rhubarb-*: the optional shapes you drew, of G H X (others become basic shapes)")
    parser.add_argument("-o", "--output", metavar="FILE", help="write to FILE (default: standard output)")


def _analysis(args: argparse.Namespace) -> dict:
    if args.timings:
        if args.text is not None or args.file:
            raise LafalInputError("Give either --timings or a text, not both.")
        from ..exchange import files
        data = files.load_json_file(args.timings, "timings")
        if isinstance(data, list):
            if len(data) != 1:
                raise LafalInputError("The timings file holds several lines; export one line at a time.")
            data = data[0]
        from .. import validate
        validate.analysis(data, "timings")
        return data
    from ..analyze import analyze
    result = analyze(" ".join(read_texts(args)), rate=args.rate)
    print_warnings(result)
    return result


def run(args: argparse.Namespace) -> int:
    from ..exchange import files
    from ..exchange.formats import export
    if args.max_chars < 0:
        raise LafalInputError("--max-chars must be 0 or more.")
    voice, sound = check_text(args.voice, "The --voice name"), check_text(args.sound, "The --sound name")
    text = export(_analysis(args), args.format, fps=args.fps, unit=args.unit, max_chars=args.max_chars,
                  voice=voice, sound_file=sound, extended=args.extended_shapes)
    if args.output is not None:                 # -o "" is a mistake, not standard output
        files.write_text(args.output, text)     # replaced whole, or left as it was
    else:
        sys.stdout.write(text)
    return 0
