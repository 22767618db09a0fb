"""Per-word confidence and region warnings: does the audio sound like the text?

Per word, on the cepstral mean/variance-normalised features of both signals (features.py):
- *match*: the word's mean DTW path distance over the mean distance of the same recording frames to their
  nearest reference frames within POOL_S (a free, text-independent best local match). Right text ~1.0-1.3
  whatever the voice or channel, since both distances grow together; a wrong word cannot follow its nearest
  frames, so the ratio rises.
- *duration*: the path gives the word log(recording frames / reference frames); beyond +-DUR_TOL (the rate is
  already matched) each unit adds DUR_WEIGHT (inserted or missing speech stretches or squeezes a neighbour).
- *region*: the mean of that word score over the word and REGION_REACH neighbours each side: a wrong sentence
  raises every word a little, a single wrong word raises one a lot.
score = max(word score, region score + REGION_OFFSET); a word warns above THRESHOLD. Runs of warned words
(gaps of one word bridged) become one warning with the word numbers, the times and a likely cause.

Constants from benchmarks/bench_align_confidence.py (correct audio in six voice variants and six degradations,
2% false warnings; wrong sentence, substituted, missing and extra words).
"""
from __future__ import annotations

import math

import numpy as np

POOL_S = 2.5             # nearest reference frames are looked for within this reach of the word
DUR_TOL, DUR_WEIGHT = 0.2, 0.6
REGION_REACH = 2
THRESHOLD = 1.48         # word score at the 99th percentile of correct words
REGION_OFFSET = 0.07     # region threshold 1.41 = THRESHOLD - REGION_OFFSET
SCALE = 0.06             # confidence = logistic((THRESHOLD - score) / SCALE): 0.5 at the threshold
STRETCH = 0.7            # |log duration ratio| above this names extra / missing speech as the likely cause

# the score shipped first (kept for the benchmark): the match ratio alone, warned above 1.4
LEGACY_MID, LEGACY_SCALE, LEGACY_THRESHOLD = 1.4, 0.06, 1.4


def word_ranges(word_index) -> list[tuple[int, int]]:
    """[first, last+1) phoneme index of each word."""
    out: list[tuple[int, int]] = []
    for k, w in enumerate(word_index):
        if k == 0 or w != word_index[k - 1]:
            out.append((k, k + 1))
        else:
            out[-1] = (out[-1][0], k + 1)
    return out


def _word_cols(det) -> list[tuple[int, int]]:
    """Reference frame range [a, b) of each word."""
    h = det.ref.hop_t
    iv = det.ref.intervals
    return [(int(math.floor(iv[k0][0] / h)), max(int(math.ceil(iv[k1 - 1][1] / h)), int(math.floor(iv[k0][0] / h)) + 1))
            for k0, k1 in word_ranges(det.ref.word_index)]


def _match_and_duration(det) -> tuple[np.ndarray, np.ndarray]:
    F_rec, F_ref, rows, cols, cost = det.F_rec, det.ref.features, det.rows, det.cols, det.cost
    reach = int(round(POOL_S / det.ref.hop_t))
    sq_ref = (F_ref * F_ref).sum(1)
    match, dur = [], []
    for a, b in _word_cols(det):
        sel = np.flatnonzero((cols >= a) & (cols < b))
        if sel.size:
            n_rec = int(rows[sel[-1]] - rows[sel[0]] + 1)
            sel = sel[:: max(1, sel.size // 48)]
            fr = F_rec[rows[sel]]
            p0, p1 = max(0, a - reach), min(len(F_ref), b + reach)
            d2 = (fr * fr).sum(1)[:, None] + sq_ref[None, p0:p1] - 2.0 * fr @ F_ref[p0:p1].T
            best = np.sqrt(np.maximum(d2.min(axis=1), 0.0)).mean()
            match.append(float(cost[sel].mean() / max(best, 1e-6)))
            dur.append(math.log(max(n_rec, 1) / max(b - a, 1)))
        else:
            match.append(THRESHOLD + 4 * SCALE)
            dur.append(0.0)
    return np.array(match), np.array(dur)


def legacy_scores(det) -> list[float]:
    return _match_and_duration(det)[0].tolist()


def scores_and_durations(det) -> tuple[np.ndarray, np.ndarray]:
    match, dur = _match_and_duration(det)
    word = match + DUR_WEIGHT * np.maximum(0.0, np.abs(dur) - DUR_TOL)
    k = REGION_REACH
    padded = np.pad(word, k, mode="edge")
    region = np.convolve(padded, np.ones(2 * k + 1) / (2 * k + 1), mode="valid")
    return np.maximum(word, region + REGION_OFFSET), dur


def word_scores(det) -> list[float]:
    return scores_and_durations(det)[0].tolist()


def to_confidence(scores) -> list[float]:
    return [1.0 / (1.0 + math.exp(min(50.0, (s - THRESHOLD) / SCALE))) for s in scores]


def region_warnings(texts, scores, durations, w_times) -> list[str]:
    """One warning per run of words scoring above THRESHOLD (a single good word inside a run is bridged)."""
    bad = [s > THRESHOLD for s in scores]
    out, n, k = [], len(bad), 0
    while k < n:
        if not bad[k]:
            k += 1
            continue
        e = k
        while e + 1 < n and (bad[e + 1] or (e + 2 < n and bad[e + 2])):
            e += 1
        conf = min(to_confidence(scores[k:e + 1]))
        d = durations[k:e + 1]
        if max(d) > STRETCH:
            cause = "there seems to be extra speech (or a hesitation) in the audio there"
        elif min(d) < -STRETCH:
            cause = "part of the text seems to be missing from the audio there"
        else:
            cause = "the audio does not sound like the text"
        out.append(f"{_words(texts, k, e)} at {w_times[k][0]:.2f}–{w_times[e][1]:.2f} s: {cause} "
                   f"(confidence {conf:.2f}).")
        k = e + 1
    return out


def _words(texts, a: int, b: int) -> str:
    if a == b:
        return f'Word {a + 1} ("{texts[a]}")'
    shown = texts[a:b + 1] if b - a < 8 else texts[a:a + 3] + ["…"] + texts[b - 2:b + 1]
    return f'Words {a + 1}–{b + 1} ("{" ".join(shown)}")'
