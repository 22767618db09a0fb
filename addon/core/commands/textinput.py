"""Shared input options of the text commands: a TEXT argument, `--file F` or `-` (stdin), one text per line."""
from __future__ import annotations

import argparse
import sys

from ..errors import LafalInputError


def add_text_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("text", nargs="?", help="the text; '-' reads texts from stdin, one per line")
    parser.add_argument("--file", "-f", metavar="F", help="read texts from F (UTF-8), one per line")


def read_texts(args: argparse.Namespace) -> list[str]:
    """The texts to process: one from TEXT, or one per non-blank line of --file / stdin."""
    if args.file and args.text not in (None, "-"):
        raise LafalInputError("Give either a TEXT or --file, not both.")
    if args.file:
        try:
            with open(args.file, encoding="utf-8-sig") as fh:   # a byte-order mark is not text
                lines = fh.read().splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise LafalInputError(f"Cannot read the text file {args.file}: {exc}.") from None
        texts = [ln for ln in lines if ln.strip()]
        if not texts:
            raise LafalInputError(f"The file {args.file} has no text.")
        return texts
    if args.text == "-" or args.text is None and not sys.stdin.isatty():
        texts = [ln for ln in sys.stdin.read().splitlines() if ln.strip()]
        if not texts:
            raise LafalInputError("No text on standard input.")
        return texts
    if args.text is None:
        raise LafalInputError("Give a TEXT, --file F or '-' for standard input.")
    return [args.text]


def print_warnings(result: dict, line_no: int | None = None) -> None:
    where = f"line {line_no}: " if line_no is not None else ""
    for w in result.get("warnings", ()):
        print(f"warning: {where}{w}", file=sys.stderr)
