"""Text → timed phonemes, syllables and visemes (the ANALYSIS JSON)."""
from __future__ import annotations

import argparse
import os
import sys

from ..analyze import analyze
from ..errors import LafalInputError
from ..lang.evowel import ELexicon
from . import json_line
from .textinput import add_text_arguments, print_warnings, read_texts


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_text_arguments(parser)
    parser.add_argument("--rate", type=float, default=1.0, help="speaking rate (1.0 normal, 2.0 twice as fast)")
    parser.add_argument("--lexicon", metavar="TSV", help="user lexicon (word<TAB>respelling) over the built-in one")
    parser.add_argument("--names", metavar="FILE|LIST",
                        help="words to read as names wherever they stand: a file with one name per line, "
                             "or names separated by commas (e.g. Eddy,Helena)")
    parser.add_argument("--json", action="store_true", help="print JSON, one document per text and line")


def read_names(spec: str | None) -> list[str]:
    """The ``--names`` value: a file (one name per line, # comments) or a comma-separated list."""
    if not spec:
        return []
    if os.path.exists(spec) and not os.path.isfile(spec) or os.sep in spec and not os.path.exists(spec):
        # a path the user meant as a file (a folder, a device, a typo): not a list of one odd name
        what = "is a folder" if os.path.isdir(spec) else "is not a regular file" if os.path.exists(spec) \
            else "does not exist"
        raise LafalInputError(f"The names file {spec} {what}; give a file with one name per line, or names "
                              "separated by commas.")
    if os.path.isfile(spec):
        try:
            with open(spec, encoding="utf-8-sig") as fh:
                rows = [ln.strip() for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
        except (OSError, UnicodeDecodeError) as exc:
            raise LafalInputError(f"Cannot read the names file {spec}: {exc}.") from None
        return rows
    return [n.strip() for n in spec.split(",") if n.strip()]


def _human(result: dict) -> str:
    lines = []
    for w in result["words"]:
        # syllables of the respelling (é = /e/, e = schwa): the same letters as the word, so the same slices
        resp = w.get("respelling", w["text"]).replace("-", "")
        cuts, pos = [], 0
        for s in w["syllables"]:
            cuts.append(resp[pos:pos + len(s["text"])])
            pos += len(s["text"])
        sy = "-".join(cuts)
        pats = " ".join(s["pattern"] for s in w["syllables"])
        phs = " ".join(p["symbol"] for s in w["syllables"] for p in s["phonemes"])
        vis = " ".join(str(p["viseme"]) for s in w["syllables"] for p in s["phonemes"])
        lines.append(f"{w['start']:7.3f}–{w['end']:7.3f}  {w['text']:<16} {sy:<20} {pats:<18} /{phs}/  visemes {vis}")
    lines.append(f"duration {result['duration']:.3f} s, {len(result['words'])} words, {len(result['pauses'])} pauses")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    texts = read_texts(args)
    names = read_names(args.names)
    lexicon = ELexicon(user_path=args.lexicon) if args.lexicon or names else None
    if names:
        lexicon.mark_names(names)
    failed = 0
    for no, text in enumerate(texts, 1):
        line = no if len(texts) > 1 else None
        try:
            result = analyze(text, rate=args.rate, lexicon=lexicon)
        except LafalInputError as exc:
            if line is None:
                raise
            print(f"error: line {no}: {exc}", file=sys.stderr)
            failed += 1
            continue
        print_warnings(result, line)
        print(json_line(result) if args.json else _human(result))
    return 2 if failed else 0
