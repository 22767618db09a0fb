"""Align a recording (WAV, FLAC, OGG, MP3) to its text and print the timing JSON with per-word confidence."""
from __future__ import annotations

import argparse
import sys

from ..errors import LafalInputError
from . import json_line
from .textinput import read_file


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("audio", help="the recording")
    parser.add_argument("text", nargs="?", help="its transcript (or --file F)")
    parser.add_argument("--file", "-f", metavar="F", help="read the transcript from F (UTF-8)")
    parser.add_argument("--voice", choices=("female", "male"), default="female", help="reference voice")
    parser.add_argument("--no-refine", action="store_true", help="skip the boundary refinement on the signal")
    parser.add_argument("--json", action="store_true", help="print the ANALYSIS JSON")


def _transcript(args: argparse.Namespace) -> str:
    if args.file and args.text:
        raise LafalInputError("Give either a TEXT or --file, not both.")
    if args.file:
        data = read_file(args.file)      # bounded; a folder or device named as such
        try:
            body = data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise LafalInputError(f"The text file {args.file} is not valid UTF-8 (byte 0x{data[exc.start]:02x} "
                                  f"at position {exc.start}).") from None
        text = " ".join(ln.strip() for ln in body.split("\n") if ln.strip())
    else:
        text = args.text or ""
    if not text.strip():
        raise LafalInputError("Give the transcript as TEXT or --file F.")
    return text


def run(args: argparse.Namespace) -> int:
    from ..audio import align
    result = align(args.audio, _transcript(args), voice=args.voice, refine=not args.no_refine)
    for w in result.get("warnings", ()):
        print(f"warning: {w}", file=sys.stderr)
    if args.json:
        print(json_line(result))
    else:
        for w in result["words"]:
            print(f"{w['start']:7.3f}–{w['end']:7.3f}  {w['text']:<16} confidence {w['confidence']:.2f}")
    return 0
