"""Read a Papagayo .pg2/.pgo, a Rhubarb TSV/JSON/XML result, Moho switch data or an Audacity label track into
Lafal's ANALYSIS JSON."""
from __future__ import annotations

import argparse

from . import json_line
from .textinput import check_text, print_warnings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..exchange.formats import IMPORTS
    parser.add_argument("path", metavar="FILE", help="the file to import")
    parser.add_argument("--text", help="the line's text: Indonesian words for a file that has only mouth shapes or "
                                       "phonemes, or word-for-word replacements of the file's words")
    parser.add_argument("--format", choices=IMPORTS, help="the file's format (default: from its name and content)")
    parser.add_argument("--voice", help="Papagayo: the voice to read (default: the first)")
    parser.add_argument("--fps", type=float, default=24.0, help="Moho switch file: its frame rate (default 24)")
    parser.add_argument("--lexicon", metavar="TSV", help="user lexicon (word<TAB>respelling) over the built-in one")
    parser.add_argument("--json", action="store_true", help="print the ANALYSIS JSON")


def _human(a: dict) -> str:
    lines = [f"{w['start']:7.3f}–{w['end']:7.3f}  {w['text']:<16} /"
             f"{' '.join(p['symbol'] for s in w['syllables'] for p in s['phonemes'])}/" for w in a["words"]]
    lines.append(f"from {a.get('imported_from')}: duration {a['duration']:.3f} s, {len(a['words'])} words, "
                 f"{len(a['pauses'])} pauses")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from ..exchange.formats import import_file
    lexicon = None
    if args.lexicon:
        from ..lang.evowel import ELexicon
        lexicon = ELexicon(user_path=args.lexicon)
    text = check_text(args.text, "The --text") if args.text is not None else None
    voice = check_text(args.voice, "The --voice name") if args.voice is not None else None
    result = import_file(args.path, text, args.format, lexicon, voice, args.fps, pipes=True)
    print_warnings(result)
    print(json_line(result) if args.json else _human(result))
    return 0
