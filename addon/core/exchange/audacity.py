"""Audacity label tracks (File ▸ Export ▸ Labels): "start<TAB>end<TAB>label" per line, seconds; a line starting with
a backslash (or a tab) after a label holds its spectral selection and is skipped. Point labels (start = end) last
until the next label. Labels are words, or phonemes when every label is a Lafal symbol, its IPA or a silence."""
from __future__ import annotations

import math

from ..errors import LafalInputError
from . import files
from .assemble import WordSpan, is_phoneme_label, is_silence


def read(text: str) -> list[WordSpan]:
    rows = []
    for n, line in enumerate(files.lines(text), 1):
        if not line.strip() or line.startswith("\\") or line.startswith("\t"):
            continue
        files.count(len(rows), "labels")
        parts = line.split("\t")
        if len(parts) < 2:
            raise LafalInputError(f"Line {n} of the label track is not 'start<TAB>end<TAB>label'.")
        try:
            a, b = float(parts[0]), float(parts[1])
        except (ValueError, OverflowError):
            raise LafalInputError(f"Line {n} of the label track does not start with two times in seconds.") from None
        if not (math.isfinite(a) and math.isfinite(b)) or a < 0 or b < a:
            raise LafalInputError(f"Line {n} of the label track has an impossible span {files.show(parts[0])}–"
                                  f"{files.show(parts[1])}.")
        files.seconds(b, f"label end on line {n}")
        rows.append([a, b, parts[2].strip() if len(parts) > 2 else ""])
    if not rows:
        raise LafalInputError("The label track has no labels.")
    rows.sort(key=lambda r: r[0])
    for r, nxt in zip(rows, rows[1:] + [None]):
        if r[1] <= r[0] and nxt is not None:    # a point label: until the next one
            r[1] = nxt[0]
    return [WordSpan(t, a, b) for a, b, t in rows]


def labels_are_phonemes(spans: list[WordSpan]) -> bool:
    """Phoneme labels: every label is a Lafal phoneme or a silence, and at least one is not a silence."""
    speech = [s for s in spans if not is_silence(s.text)]
    return bool(speech) and all(is_phoneme_label(s.text) for s in speech)


def write(analysis: dict, unit: str = "words") -> str:
    """A label track of the line's words, syllables or phonemes ("%f\\t%f\\t%s", as Audacity exports labels).
    Word and phoneme tracks import back (after editing them in Audacity, say); syllables are for looking at."""
    words = analysis.get("words") or []
    if unit == "words":
        rows = [(w["start"], w["end"], w["text"]) for w in words]
    elif unit == "syllables":
        rows = [(s["start"], s["end"], s["text"]) for w in words for s in w["syllables"]]
    elif unit == "phonemes":
        rows = [(p["start"], p["end"], p["symbol"]) for w in words for s in w["syllables"] for p in s["phonemes"]]
    else:
        raise LafalInputError(f"Audacity labels are of words, syllables or phonemes, not {unit!r}.")
    if not rows:
        raise LafalInputError("The timings have no words to label.")
    return "".join(f"{float(a):.6f}\t{float(b):.6f}\t{t}\n" for a, b, t in rows)
