"""Speak the text with the embedded guide voice: write a WAV and print its timing JSON (as analyze)."""
from __future__ import annotations

import argparse

from ..errors import LafalInputError
from . import json_line
from .textinput import add_text_arguments, print_warnings, read_texts


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_text_arguments(parser)
    parser.add_argument("-o", "--output", required=True, metavar="OUT.wav", help="the WAV file to write")
    parser.add_argument("--rate", type=float, default=1.0, help="speaking rate (1.0 = 175 words per minute)")
    parser.add_argument("--pitch", type=int, default=50, help="pitch 0-99 (default 50)")
    parser.add_argument("--voice", choices=("female", "male"), default="female", help="voice variant")
    parser.add_argument("--json", action="store_true", help="print the ANALYSIS JSON")


def run(args: argparse.Namespace) -> int:
    from ..audio import speak
    texts = read_texts(args)
    if len(texts) > 1:
        texts = [" ".join(texts)]     # one WAV: the lines are spoken one after the other
    if not texts[0].strip():
        raise LafalInputError("There is no text to speak.")
    result = speak(texts[0], args.output, rate=args.rate, pitch=args.pitch, voice=args.voice)
    print_warnings(result)
    if args.json:
        print(json_line(result))
    else:
        for w in result["words"]:
            print(f"{w['start']:7.3f}–{w['end']:7.3f}  {w['text']}")
        print(f"wrote {result['audio']} ({result['duration']:.2f} s, {result['sample_rate']} Hz)")
    return 0
