"""Syllables of an ANALYSIS with what the face reacts to: lexical stress, phrase position, question/exclamation.

Indonesian stress is weak and regular: on the penultimate syllable, or the last one when the penultimate has a
schwa (e). Phrases end at a pause or a punctuation mark in the source text; the phrase's nuclear accent is the
stressed syllable of its last word.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass

from .params import cues

BOUNDARY = ",.;:!?…"
VOWELS = ("a", "e", "E", "i", "o", "u", "au", "ai", "oi")   # tuples: "in" compares with ==, as before
LIPS = ("p", "b", "m")


@dataclass
class Syl:
    word: int            # word index
    start: float
    end: float
    vowel: tuple         # (start, end) of the nucleus, or the syllable itself
    stressed: bool
    phrase: int
    first_in_phrase: bool
    last_in_phrase: bool
    nuclear: bool        # stressed syllable of the phrase's last word
    mark: str            # the phrase's final punctuation ("?", "!", "." or "")
    cue: str             # "wh" | "negation" | "" (the word's cue)
    bilabial: list       # (start, end) of p/b/m inside the syllable


def stressed_index(syllables: list[dict]) -> int:
    n = len(syllables)
    if n < 2:
        return 0
    penult = syllables[-2]
    vowels = [p["symbol"] for p in penult.get("phonemes", []) if p["symbol"] in ("a", "e", "E", "i", "o", "u",
                                                                               "au", "ai", "oi")]
    return n - 1 if vowels and vowels[0] == "e" and n > 2 else n - 2


def _marks_after(analysis: dict) -> list[str]:
    """The punctuation between each word and the next (the strongest mark), from the source text."""
    text = analysis.get("text") or ""
    words = analysis["words"]
    out = []
    for k, w in enumerate(words):
        a = (w.get("source") or [0, 0])[1]
        b = (words[k + 1].get("source") or [len(text)] * 2)[0] if k + 1 < len(words) else len(text)
        gap = text[a:b] if isinstance(a, int) and isinstance(b, int) and a <= b else ""
        found = [c for c in gap if c in BOUNDARY]
        out.append("?" if "?" in found else "!" if "!" in found else found[-1] if found else "")
    return out


def _pause_after(analysis: dict) -> list[bool]:
    words = analysis["words"]
    out = [False] * len(words)
    ends = [w["end"] for w in words]
    for pz in analysis.get("pauses", []):
        # the word whose end is the last one at or before the pause's start (words are in time order)
        k = bisect.bisect_right(ends, pz["start"] + 1e-6) - 1
        if 0 <= k < len(words) - 1 and pz["end"] <= words[k + 1]["start"] + 1e-6:
            out[k] = True
    return out


def syllables(analysis: dict) -> list[Syl]:
    words = analysis["words"]
    marks, pauses = _marks_after(analysis), _pause_after(analysis)
    ends = [bool(marks[k]) or pauses[k] or k == len(words) - 1 for k in range(len(words))]
    phrase_of, p = [], 0
    for k in range(len(words)):
        phrase_of.append(p)
        if ends[k]:
            p += 1
    last_word = {}
    for k, ph in enumerate(phrase_of):
        last_word[ph] = k
    phrase_mark = {ph: marks[k] for ph, k in last_word.items()}
    cue = cues()
    out: list[Syl] = []
    for k, w in enumerate(words):
        syls = w["syllables"]
        si = stressed_index(syls)
        ph_k = phrase_of[k]
        mark, word_cue, last = phrase_mark[ph_k], cue.get(w["text"].lower(), ""), last_word[ph_k] == k
        for j, s in enumerate(syls):
            nuc, lips = None, []
            for q in s.get("phonemes", []):    # one pass: the first vowel and every p/b/m (disjoint sets)
                sym = q["symbol"]
                if sym in VOWELS:
                    if nuc is None:
                        nuc = (q["start"], q["end"])
                elif sym in LIPS:
                    lips.append((q["start"], q["end"]))
            start, end = float(s["start"]), float(s["end"])
            out.append(Syl(k, start, end, nuc if nuc is not None else (start, end), j == si, ph_k, False, False,
                           j == si and last, mark, word_cue, lips))
    for i in range(1, len(out)):
        a, b = out[i - 1], out[i]
        if a.phrase != b.phrase:
            a.last_in_phrase = b.first_in_phrase = True
    if out:
        out[0].first_in_phrase = out[-1].last_in_phrase = True
    return out


def phrase_starts(syls: list[Syl]) -> list[float]:
    return [s.start for s in syls if s.first_in_phrase]
