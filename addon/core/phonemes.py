"""The phoneme inventory (paper Table 2) and viseme classes (Table 4), read from data tables."""
from __future__ import annotations

import functools
from dataclasses import dataclass

from . import tables

SILENCE = "sil"


@dataclass(frozen=True)
class Phoneme:
    symbol: str
    kind: str        # vowel | consonant | silence
    viseme: int
    place: str
    manner: str
    ipa: str
    base_ms: float

    @property
    def is_vowel(self) -> bool:
        return self.kind == "vowel"


@functools.lru_cache(maxsize=None)
def inventory() -> dict[str, Phoneme]:
    out = {}
    for row in tables.load("phonemes"):
        out[row["symbol"]] = Phoneme(row["symbol"], row["kind"], int(row["viseme"]), row["place"],
                                     row["manner"], row["ipa"], float(row["base_ms"]))
    return out


def viseme_of(symbol: str) -> int:
    return inventory()[symbol].viseme


def is_vowel(symbol: str) -> bool:
    return inventory()[symbol].kind == "vowel"


VOWELS = ("a", "e", "E", "i", "o", "u", "au", "ai", "oi")
CONSONANTS = ("b", "p", "m", "f", "d", "t", "n", "l", "g", "k", "h", "j", "z", "c", "s", "r", "w", "y", "v",
              "sy", "ng", "kh", "ny")
