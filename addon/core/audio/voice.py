"""The guide voice: speak Lafal phonemes with espeak-ng and return samples + per-phoneme intervals.

Timings come from espeak's phoneme events, except that plosives/affricates start at their closure (found in
the synthesised signal) instead of at the burst where espeak puts the event.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import LafalInputError
from . import espeak, phonemes_espeak as pe
from .refine import Envelope, find_closure

VOICES = {"female": "id+f3", "male": "id+m3"}
MIN_RATE, MAX_RATE = 80 / espeak.DEFAULT_WPM, 450 / espeak.DEFAULT_WPM


@dataclass
class Spoken:
    samples: np.ndarray                 # float32 mono
    sample_rate: int
    symbols: list[str]                  # Lafal symbols in order
    intervals: list[tuple[float, float]]  # seconds, one per symbol
    word_index: list[int]               # word of each symbol


def words_from_analysis(analysis: dict, rate: float = 1.0) -> tuple[list[list[list[str]]], list[str | None]]:
    """(words -> syllables -> symbols, pause after each word) from an ANALYSIS JSON dict (text spoken at rate)."""
    # an allophone the voice can say (the glottal stop ʔ written k) replaces its symbol
    words = [[[p.get("allophone") or p["symbol"] for p in syl["phonemes"]] for syl in w["syllables"]]
             for w in analysis["words"]]
    pauses: list[str | None] = [None] * len(words)
    for pz in analysis.get("pauses", []):
        for k, w in enumerate(analysis["words"][:-1]):
            nxt = analysis["words"][k + 1]
            if pz["start"] >= w["end"] - 1e-6 and pz["end"] <= nxt["start"] + 1e-6:
                strength = pz.get("strength") or ("long" if (pz["end"] - pz["start"]) * rate >= 0.35 else "short")
                pauses[k] = strength
    return words, pauses


def voice_name(voice: str) -> str:
    try:
        return VOICES[voice]
    except KeyError:
        raise LafalInputError(f"The guide voice must be one of {', '.join(VOICES)}, not '{voice}'.") from None


def speak_words(words: Sequence[Sequence[Sequence[str]]], pauses: Sequence[str | None] = (), rate: float = 1.0,
                pitch: int = 50, voice: str = "female", closures: bool = True) -> Spoken:
    if not any(p for w in words for s in w for p in s):
        raise LafalInputError("There is nothing to speak.")
    if not MIN_RATE - 1e-9 <= rate <= MAX_RATE + 1e-9:
        raise LafalInputError(f"The guide voice rate must be between {MIN_RATE:.2f} and {MAX_RATE:.2f}, not {rate:g}.")
    if not 0 <= pitch <= 99:
        raise LafalInputError(f"The guide voice pitch must be between 0 and 99, not {pitch}.")
    text = pe.espeak_input(words, pauses)
    syn = espeak.synth(text, voice_name(voice), int(round(espeak.DEFAULT_WPM * rate)), int(pitch))
    symbols, word_index = [], []
    for k, w in enumerate(words):
        for syl in w:
            for p in syl:
                symbols.append(p)
                word_index.append(k)
    expected = [pe.mnemonic(s) for s in symbols]
    spans = pe.map_events(expected, syn.events, len(syn.samples))
    sr = syn.sample_rate
    iv = [(a / sr, b / sr) for a, b in spans]
    if closures:
        iv = move_to_closures(Envelope(syn.samples, sr), symbols, iv)
    return Spoken(syn.samples, sr, symbols, iv, word_index)


def move_to_closures(env: Envelope, symbols: Sequence[str], iv: list[tuple[float, float]],
                     back_s: float = 0.12) -> list[tuple[float, float]]:
    """Start each plosive at its closure; the previous phoneme (if adjacent) ends there."""
    out = list(iv)
    for k, sym in enumerate(symbols):
        if not pe.has_closure(sym):
            continue
        start, end = out[k]
        adjacent = k > 0 and abs(out[k - 1][1] - start) < 1e-4
        earliest = out[k - 1][0] + 0.3 * (start - out[k - 1][0]) if adjacent else start - back_s
        if k > 0 and not adjacent:
            earliest = max(earliest, out[k - 1][1])
        t = find_closure(env, start, earliest, back_s=back_s)
        if t is None or t >= end - 0.005:
            continue
        out[k] = (t, end)
        if adjacent:
            out[k - 1] = (out[k - 1][0], t)
    return out
