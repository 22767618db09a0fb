"""Brows: AU1+AU2 raise over the end of a question and on the phrase's most prominent syllable (emphasis, from
the voice's pitch and loudness, or the nuclear accent of a text-only line), more on a phrase ending in "!";
AU4 lowers a little on question words (apa, siapa ...) and negations (tidak, bukan ...)."""
from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from .fastnp import clip as _clip
from .params import params


@dataclass(frozen=True)
class BrowMove:
    start: float
    end: float
    amount: float
    channel: str      # "raise" (AU1+AU2) | "lower" (AU4)
    why: str


def _zscore(x: np.ndarray) -> np.ndarray:
    ok = np.isfinite(x)
    if ok.sum() < 2:
        return np.zeros_like(x)
    sd = np.std(x[ok])
    z = (x - np.mean(x[ok])) / (sd if sd > 1e-6 else 1.0)
    return np.where(ok, z, 0.0)


def prominence(pitch: np.ndarray, loud: np.ndarray) -> np.ndarray:
    return 0.6 * _zscore(pitch) + 0.4 * _zscore(loud)


def plan(syls, prom: np.ndarray, text_only: bool) -> list[BrowMove]:
    p = params()
    moves: list[BrowMove] = []
    phrases: dict[int, list[int]] = {}
    for i, s in enumerate(syls):
        phrases.setdefault(s.phrase, []).append(i)
    emph: list[BrowMove] = []
    for idx in phrases.values():
        last = syls[idx[-1]]
        if last.mark == "?":
            # from the last word's stressed syllable (or the phrase's last two syllables) to the phrase end
            nuc = [i for i in idx if syls[i].nuclear] or idx[-2:]
            moves.append(BrowMove(syls[nuc[0]].start - 0.1, last.end + 0.25, p["brow_question"], "raise", "question"))
            continue
        if text_only:
            cand = [i for i in idx if syls[i].nuclear] or idx[-1:]
            best = cand[0]
            amount = p["brow_exclaim"] if last.mark == "!" else (p["brow_emphasis"] * 0.6 if len(idx) >= 4 else 0.0)
        else:
            best = max(idx, key=lambda i: prom[i])
            amount = (p["brow_exclaim"] if last.mark == "!" else
                      p["brow_emphasis"] * min(1.0, prom[best] / 2.0) if prom[best] >= p["brow_prominence"] else 0.0)
        if amount > 0.02:
            s = syls[best]
            emph.append(BrowMove(s.start - 0.05, s.end + 0.1, float(amount), "raise", "emphasis"))
    # emphasis raises too close together: keep the stronger one
    emph.sort(key=lambda m: -m.amount)
    taken = sorted(q.start for q in moves)          # the questions' raises, then each kept emphasis
    kept: list[BrowMove] = []
    for m in emph:
        k = bisect.bisect_left(taken, m.start)
        near = [taken[i] for i in (k - 1, k) if 0 <= i < len(taken)]
        if all(abs(m.start - t) >= p["brow_min_gap"] for t in near):
            kept.append(m)
            bisect.insort(taken, m.start)
    moves += kept
    spans: dict[int, list] = {}
    for s in syls:
        if s.cue:
            spans.setdefault(s.word, [s.start, s.end, s.cue])[1] = s.end
    for a, b, cue in spans.values():
        amount = p["brow_wh_lower"] if cue == "wh" else p["brow_negation"]
        moves.append(BrowMove(a - 0.05, b + 0.05, amount, "lower", cue))
    return sorted(moves, key=lambda m: m.start)


def curves(moves: list[BrowMove], times: np.ndarray) -> dict[str, np.ndarray]:
    times = np.asarray(times)
    p = params()
    raise_, lower = np.zeros(len(times)), np.zeros(len(times))
    for m in moves:
        i = times.searchsorted(m.start, side="left")
        j = times.searchsorted(m.end + p["brow_release"], side="right")
        t = times[i:j]                      # only the move's own samples
        up = _clip((t - m.start) / p["brow_attack"], 0, 1)
        down = _clip((m.end + p["brow_release"] - t) / p["brow_release"], 0, 1)
        v = np.minimum(up, down)
        v = m.amount * v * v * (3 - 2 * v)
        out = raise_ if m.channel == "raise" else lower
        out[i:j] = np.maximum(out[i:j], v)
    return {"AU1_InnerBrowRaiser": raise_, "AU2_OuterBrowRaiser": p["brow_outer_share"] * raise_,
            "AU4_BrowLowerer": lower}
