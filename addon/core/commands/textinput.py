"""Shared input options of the text commands: a TEXT argument, `--file F` or `-` (stdin), one text per line."""
from __future__ import annotations

import argparse
import sys

from ..errors import LafalInputError


def add_text_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("text", nargs="?", help="the text; '-' reads texts from stdin, one per line")
    parser.add_argument("--file", "-f", metavar="F", help="read texts from F (UTF-8), one per line")


def _lines(text: str) -> list[str]:
    # only \n (and \r\n) end a line: str.splitlines would also split at U+2028, form feeds, \x1c..\x1e
    return [ln.rstrip("\r") for ln in text.split("\n")]


def _decode(data: bytes, where: str) -> str:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise LafalInputError(f"{where} is not valid UTF-8 (byte 0x{data[exc.start]:02x} at position "
                              f"{exc.start}).") from None
    return text[1:] if text.startswith("\ufeff") else text   # a byte-order mark is not text


def check_text(text: str, where: str) -> str:
    """A TEXT argument with bytes that are not UTF-8 arrives with lone surrogates (surrogateescape)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise LafalInputError(f"{where} is not valid UTF-8.") from None
    return text


def _stdin_text() -> str:
    buf = getattr(sys.stdin, "buffer", None)
    if buf is None:   # a replaced stdin without bytes (tests): its text as given
        return check_text(sys.stdin.read(), "Standard input")
    return _decode(buf.read(), "Standard input")


def read_file(path: str) -> bytes:
    """The bytes of a text file (or a pipe), bounded: a device such as /dev/zero is refused, not read to the end
    of memory."""
    from ..exchange import files
    try:
        return files.read_bytes(path, pipes=True)
    except LafalInputError as exc:
        raise LafalInputError(f"Cannot use the text file: {exc}") from None


def read_texts(args: argparse.Namespace) -> list[str]:
    """The texts to process: one from TEXT, or one per non-blank line of --file / stdin."""
    if args.file and args.text not in (None, "-"):
        raise LafalInputError("Give either a TEXT or --file, not both.")
    if args.file:
        data = read_file(args.file)
        texts = [ln for ln in _lines(_decode(data, f"The text file {args.file}")) if ln.strip()]
        if not texts:
            raise LafalInputError(f"The file {args.file} has no text.")
        return texts
    if args.text == "-" or args.text is None and not sys.stdin.isatty():
        texts = [ln for ln in _lines(_stdin_text()) if ln.strip()]
        if not texts:
            raise LafalInputError("No text on standard input.")
        return texts
    if args.text is None:
        raise LafalInputError("Give a TEXT, --file F or '-' for standard input.")
    return [check_text(args.text, "The text")]


def print_warnings(result: dict, line_no: int | None = None) -> None:
    where = f"line {line_no}: " if line_no is not None else ""
    for w in result.get("warnings", ()):
        print(f"warning: {where}{w}", file=sys.stderr)
