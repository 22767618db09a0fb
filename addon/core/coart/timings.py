"""Pass 0 — read the timed phonemes out of an ANALYSIS dict (text-only or aligned), with one-sentence errors."""
from __future__ import annotations

import math
from dataclasses import dataclass
from math import isfinite

from .. import phonemes
from ..errors import LafalInputError

SIL = phonemes.SILENCE


@dataclass(frozen=True)
class Timed:
    symbol: str
    viseme: int
    start: float  # seconds, sound time
    end: float


def _time(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise LafalInputError(f"The timings have a non-numeric {what} ({value!r}).")
    return float(value)


def _phoneme_dicts(analysis: dict):
    if "words" in analysis:
        words = analysis["words"]
        if not isinstance(words, list):
            raise LafalInputError("The timings' \"words\" must be a list.")
        for w in words:
            if not isinstance(w, dict) or not isinstance(w.get("syllables"), list):
                raise LafalInputError("Every word in the timings needs a \"syllables\" list.")
            for syl in w["syllables"]:
                if not isinstance(syl, dict) or not isinstance(syl.get("phonemes"), list):
                    raise LafalInputError("Every syllable in the timings needs a \"phonemes\" list.")
                yield from syl["phonemes"]
    elif isinstance(analysis.get("phonemes"), list):  # flat form, e.g. an aligner's output
        yield from analysis["phonemes"]
    else:
        raise LafalInputError("The timings have neither \"words\" nor \"phonemes\"; expected the JSON of analyze.")


def read(analysis) -> list[Timed]:
    """Phonemes in order, silences dropped (gaps are pauses). Raises LafalInputError on malformed timings."""
    if not isinstance(analysis, dict):
        raise LafalInputError("The timings must be a JSON object (the output of analyze).")
    inv = phonemes.inventory()
    out: list[Timed] = []
    last_end = -math.inf
    for p in _phoneme_dicts(analysis):
        if not isinstance(p, dict) or "symbol" not in p:
            raise LafalInputError("Every phoneme in the timings needs a \"symbol\", \"start\" and \"end\".")
        sym = p["symbol"]
        if sym not in inv:
            raise LafalInputError(f"The timings contain an unknown phoneme symbol {sym!r}.")
        start, end = p.get("start"), p.get("end")
        # a finite float as it is (what _time returns for it); anything else through _time and its message
        start = start if type(start) is float and isfinite(start) else _time(start, f"start for {sym!r}")
        end = end if type(end) is float and isfinite(end) else _time(end, f"end for {sym!r}")
        if start < 0 or end < start:
            raise LafalInputError(f"The phoneme {sym!r} has an impossible interval {start:g}–{end:g} s.")
        if start < last_end - 1e-3:
            raise LafalInputError(f"The phoneme {sym!r} at {start:g} s starts before the previous one ends "
                                  f"({last_end:g} s); timings must be in order.")
        start = max(start, last_end) if last_end > -math.inf else start
        end = max(end, start)
        last_end = end
        if sym == SIL:
            continue
        out.append(Timed(sym, inv[sym].viseme, start, end))
    if not out:
        raise LafalInputError("The timings contain no phonemes to animate.")
    return out


def duration(analysis: dict, timed: list[Timed]) -> float:
    d = analysis.get("duration")
    if isinstance(d, (int, float)) and not isinstance(d, bool) and math.isfinite(d):
        return max(float(d), timed[-1].end)
    return timed[-1].end


def long_pauses(analysis: dict) -> list[tuple[float, float]]:
    """Sound intervals of the pauses marked ``"strength": "long"`` (sentence ends; analyze and retime set it), in
    order. Pauses without a strength, or malformed ones, are left to the duration rule."""
    out = []
    pauses = analysis.get("pauses") if isinstance(analysis, dict) else None
    for p in pauses if isinstance(pauses, list) else []:
        if isinstance(p, dict) and p.get("strength") == "long":
            a, b = p.get("start"), p.get("end")
            if all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in (a, b)):
                out.append((float(a), float(b)))
    return sorted(out)
