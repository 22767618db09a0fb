"""The CLI commands (one module each: ``add_arguments(parser)`` and ``run(args) -> int``) and their shared output."""
from __future__ import annotations

import argparse
import json
import os
import sys


def json_line(obj, compact: bool = False) -> str:
    """One JSON document on one line: UTF-8 text, with U+2028/U+2029 escaped (they are line breaks to readers
    that split lines, e.g. str.splitlines and JavaScript)."""
    seps = (",", ":") if compact else None
    text = json.dumps(obj, ensure_ascii=False, separators=seps, allow_nan=False)
    return text.replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


class LazyObject:
    """A JSON object whose (key, value) pairs are made while write_json_line writes them (e.g. one channel's keys
    at a time); any other iterator that is no list, tuple or dict is written as an array of its items."""

    def __init__(self, pairs):
        self.pairs = pairs


STREAM_BLOCK = 2048   # items of a lazy array encoded per write


def write_json_line(out, parts) -> None:
    """Write ``json_line(dict(parts), compact=True)`` and a newline to the text stream ``out``, a piece at a time:
    ``parts`` are (key, value) pairs in order; a LazyObject or an iterator value is consumed item by item, so the
    whole document is never one string (issue 9.12: an hour-long clip's JSON is hundreds of MB)."""
    out.write("{")
    for k, (key, value) in enumerate(parts):
        out.write(("," if k else "") + json_line(key, compact=True) + ":")
        _write_value(out, value)
    out.write("}\n")


def _write_value(out, value) -> None:
    if isinstance(value, LazyObject):
        out.write("{")
        for k, (key, v) in enumerate(value.pairs):
            out.write(("," if k else "") + json_line(key, compact=True) + ":" + json_line(v, compact=True))
            del v
        out.write("}")
    elif isinstance(value, (list, tuple, dict, str, int, float, bool)) or value is None:
        out.write(json_line(value, compact=True))
    else:   # an iterator of array items, encoded a block at a time
        out.write("[")
        sep, block = "", []
        for item in value:
            block.append(item)
            if len(block) == STREAM_BLOCK:
                out.write(sep + json_line(block, compact=True)[1:-1])
                sep, block = ",", []
        if block:
            out.write(sep + json_line(block, compact=True)[1:-1])
        out.write("]")


class OneLineParser(argparse.ArgumentParser):
    """argparse with its usage errors on one line (`error: ...`, exit 2), as every other CLI error."""

    def error(self, message: str):
        msg = " ".join(str(message).split())
        self.exit(2, f"error: {msg} (see {self.prog} --help)\n")


def quiet_broken_pipe() -> int:
    """The reader went away (`... | head`): no traceback, and no second error when Python flushes stdout at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
    return 141   # 128 + SIGPIPE, what a shell reports for a writer killed by the closed pipe
