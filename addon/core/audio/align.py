"""Align a recording to its transcript: guide-voice reference, MFCC+delta DTW, boundary refinement.

1. The text is analysed and spoken by the guide voice, at a rate matched to the recording's speech length.
2. Both signals (speech part plus a margin) become MFCC+delta features; multiscale DTW (memory linear in
   length) maps every reference frame to recording frames; each phoneme boundary follows the path.
3. On the recording's signal: plosives start at the closure (steepest energy drop near the mapped start),
   silences of 150 ms or more at word boundaries become pauses.
4. Per word, the mean DTW distance gives a confidence; low ones, stretched or squeezed words become warnings.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import LafalAudioError
from . import audio_io, dtw, features as feat, phonemes_espeak as pe
from .refine import Envelope, find_closure, silent_runs, speech_threshold
from .voice import MAX_RATE, MIN_RATE, Spoken, speak_words, words_from_analysis

MARGIN_S = 0.15          # silence kept around the speech of both signals
PAUSE_MIN_S = 0.15       # a recording silence this long at a word boundary becomes a pause
# confidence = logistic of (mean DTW distance of the word's frames) / (their distance to the nearest reference
# frame anywhere). Calibrated on guide-voice variants (benchmarks/bench_align_accuracy.py): right text
# median 1.16, p90 1.33; wrong text p10 1.36, median 1.55.
CONF_MID, CONF_SCALE = 1.4, 0.06
LOW_CONFIDENCE = 0.5
POOL_S = 2.5             # nearest reference frames are looked for within this reach of the word


def _speech_span(env: Envelope) -> tuple[float, float] | None:
    loud = np.flatnonzero(env.db > speech_threshold(env) + 6.0)
    if loud.size == 0:
        return None
    return env.time(int(loud[0])), env.time(int(loud[-1]))


def _reference(words, pauses, voice: str, rate: float) -> tuple[Spoken, Envelope]:
    ref = speak_words(words, pauses, rate=rate, voice=voice)
    return ref, Envelope(ref.samples, ref.sample_rate)


def _mapper(rows: np.ndarray, cols: np.ndarray, n_ref: int):
    """Reference boundary positions (in frames, vectorised) -> recording frames, from the DTW path.
    Boundary j sits between reference frames j-1 and j; it maps to the midpoint between the last recording frame
    matched to column j-1 and the first one matched to column j."""
    first = rows[np.clip(np.searchsorted(cols, np.arange(n_ref), side="left"), 0, len(rows) - 1)].astype(np.float64)
    last = rows[np.clip(np.searchsorted(cols, np.arange(n_ref), side="right") - 1, 0, len(rows) - 1)].astype(np.float64)
    edge = np.concatenate(([first[0] - 0.5], 0.5 * (last[:-1] + first[1:]), [last[-1] + 0.5]))
    grid = np.arange(n_ref + 1, dtype=np.float64)

    def to_rec(j: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(j, np.float64) + 0.5, grid, edge)
    return to_rec


def align(audio_path, text, *, lexicon=None, voice: str = "female", hop_s: float = 0.005, radius: int = 12,
          refine: bool = True, match_rate: bool = True) -> dict:
    from ..analyze import analyze, retime
    sr = audio_io.WORK_RATE
    samples = audio_io.load(audio_path, sr)
    analysis = text if isinstance(text, dict) else analyze(text, lexicon=lexicon)
    words, pauses = words_from_analysis(analysis)
    env = Envelope(samples, sr)
    span = _speech_span(env)
    name = Path(str(audio_path)).name
    if span is None or span[1] - span[0] < 0.05:
        raise LafalAudioError(f"The recording {name} has no audible speech.")
    warnings: list[str] = []

    # the text-only durations are calibrated on the guide voice at rate 1.0: use them to guess the rate that
    # matches the recording, so one synthesis usually suffices
    rec_len = span[1] - span[0]
    guess = analysis["duration"] - sum(p["end"] - p["start"] for p in analysis.get("pauses", []))
    rate = min(max(guess / rec_len, MIN_RATE), MAX_RATE) if match_rate else 1.0
    ref, ref_env = _reference(words, pauses, voice, rate)
    ref_span = _speech_span(ref_env) or (0.0, len(ref.samples) / sr)
    ratio = (ref_span[1] - ref_span[0]) / rec_len
    if match_rate and abs(ratio - 1.0) > 0.15 and MIN_RATE < rate * ratio < MAX_RATE:
        rate *= ratio
        ref, ref_env = _reference(words, pauses, voice, rate)
        ref_span = _speech_span(ref_env) or (0.0, len(ref.samples) / sr)
        ratio = (ref_span[1] - ref_span[0]) / rec_len
    if not 0.5 < ratio < 2.0:
        warnings.append(f"The speech in the recording lasts {rec_len:.1f} s but the text takes about "
                        f"{(ref_span[1] - ref_span[0]):.1f} s to say even at the guide voice's limit rate; "
                        f"is it the right recording for this text?")

    # crop both to their speech plus a margin, so leading/trailing silences of any length do not matter
    # (zero padding where a file has less than the margin, so both crops start and end with equal silence)
    rec_a, rec_b = span[0] - MARGIN_S, span[1] + MARGIN_S
    ref_a, ref_b = ref_span[0] - MARGIN_S, ref_span[1] + MARGIN_S
    hop = feat.hop_samples(sr, hop_s)
    hop_t = hop / sr
    F_rec = feat.features(_crop(samples, rec_a, rec_b, sr), sr, hop_s)
    F_ref = feat.features(_crop(ref.samples, ref_a, ref_b, sr), sr, hop_s)
    rows, cols, cost = dtw.multiscale(F_rec, F_ref, radius=radius)
    to_rec = _mapper(rows, cols, len(F_ref))

    ref_iv = np.clip(np.asarray(ref.intervals, np.float64), ref_a, ref_b)
    mapped = rec_a + to_rec((ref_iv - ref_a) / hop_t) * hop_t
    intervals = mapped.tolist()
    _monotone(intervals, len(samples) / sr)

    if refine:
        _refine_closures(env, ref.symbols, intervals, [_adjacent(ref, k) for k in range(len(intervals))])
        _pauses_from_silence(env, ref, intervals)
        _monotone(intervals, len(samples) / sr)

    word_conf = _word_confidence(ref, rows, cols, cost, ref_a, hop_t, F_rec, F_ref)
    warnings += _mismatch_warnings(analysis, ref, intervals, word_conf)
    out = retime(analysis, [tuple(iv) for iv in intervals], duration=len(samples) / sr)
    for w, c in zip(out["words"], word_conf):
        w["confidence"] = round(float(c), 3)
    out["warnings"] = list(analysis.get("warnings", [])) + warnings
    out["audio"] = str(audio_path)
    out["sample_rate"] = sr
    return out


def _crop(x: np.ndarray, a: float, b: float, sr: int) -> np.ndarray:
    ia, ib = int(round(a * sr)), int(round(b * sr))
    seg = x[max(ia, 0): max(min(ib, len(x)), 0)]
    return np.concatenate((np.zeros(max(0, -ia), np.float32), seg, np.zeros(max(0, ib - len(x)), np.float32)))


def _monotone(iv: list[list[float]], total: float) -> None:
    """Clamp to the recording and make every phoneme start at or after the previous one's end."""
    last = 0.0
    for p in iv:
        p[0] = min(max(p[0], last), total)
        p[1] = min(max(p[1], p[0]), total)
        last = p[1]


def _adjacent(ref: Spoken, k: int) -> bool:
    return k > 0 and abs(ref.intervals[k][0] - ref.intervals[k - 1][1]) < 1e-4


def _refine_closures(env: Envelope, symbols: Sequence[str], iv: list[list[float]], adjacent: list[bool],
                     reach_s: float = 0.04) -> None:
    """Snap each plosive start to the steepest energy drop within reach_s of the DTW position."""
    for k, sym in enumerate(symbols):
        if not pe.has_closure(sym) or k == 0:
            continue
        start, end = iv[k]
        prev_start = iv[k - 1][0]
        earliest = max(prev_start + 0.3 * (start - prev_start), start - reach_s)
        if not adjacent[k]:
            earliest = max(earliest, iv[k - 1][1])
        t = find_closure(env, start, earliest, back_s=reach_s, ahead_s=min(reach_s, 0.6 * (end - start)))
        if t is None:
            continue
        iv[k][0] = t
        if adjacent[k]:
            iv[k - 1][1] = t


def _pauses_from_silence(env: Envelope, ref: Spoken, iv: list[list[float]]) -> None:
    """A long silence at a word boundary: the previous word ends where it starts, the next starts at its end."""
    runs = silent_runs(env, speech_threshold(env), PAUSE_MIN_S)
    if not runs:
        return
    firsts = [k for k in range(1, len(iv)) if ref.word_index[k] != ref.word_index[k - 1]]
    for k in firsts:
        lo, hi = min(iv[k - 1][1], iv[k][0]), max(iv[k - 1][1], iv[k][0])
        for s, e in runs:
            if s <= hi + 0.06 and e >= lo - 0.06 and s > iv[k - 1][0] + 0.02 and e < iv[k][1] - 0.02:
                iv[k - 1][1] = max(iv[k - 1][0] + 0.01, min(iv[k - 1][1], s))
                iv[k][0] = min(iv[k][1] - 0.01, max(iv[k][0], e))
                break


def _word_ranges(ref: Spoken) -> list[tuple[int, int]]:
    """[first, last+1) phoneme index of each word."""
    out: list[tuple[int, int]] = []
    for k, w in enumerate(ref.word_index):
        if k == 0 or w != ref.word_index[k - 1]:
            out.append((k, k + 1))
        else:
            out[-1] = (out[-1][0], k + 1)
    return out


def _word_confidence(ref: Spoken, rows: np.ndarray, cols: np.ndarray, cost: np.ndarray, ref_a: float,
                     hop_t: float, F_rec: np.ndarray, F_ref: np.ndarray) -> list[float]:
    """Per word: mean path distance over the mean distance of the same recording frames to their nearest
    reference frame anywhere (voice differences cancel out; a wrong word cannot follow its nearest frames)."""
    reach = int(round(POOL_S / hop_t))
    sq_ref = (F_ref * F_ref).sum(1)
    out = []
    for k0, k1 in _word_ranges(ref):
        a = (ref.intervals[k0][0] - ref_a) / hop_t
        b = (ref.intervals[k1 - 1][1] - ref_a) / hop_t
        sel = np.flatnonzero((cols >= math.floor(a)) & (cols < math.ceil(b)))
        if sel.size:
            sel = sel[:: max(1, sel.size // 48)]
            fr = F_rec[rows[sel]]
            p0, p1 = max(0, int(a) - reach), min(len(F_ref), int(b) + reach)
            pool = F_ref[p0:p1]
            d2 = (fr * fr).sum(1)[:, None] + sq_ref[None, p0:p1] - 2.0 * fr @ pool.T
            best = np.sqrt(np.maximum(d2.min(axis=1), 0.0)).mean()
            d = float(cost[sel].mean() / max(best, 1e-6))
        else:
            d = CONF_MID + 4 * CONF_SCALE
        out.append(1.0 / (1.0 + math.exp((d - CONF_MID) / CONF_SCALE)))
    return out


def _fmt_words(analysis: dict, a: int, b: int) -> str:
    txt = " ".join(w["text"] for w in analysis["words"][a:b + 1])
    return f'"{txt}"' if b == a else f'"{txt}" (words {a + 1}–{b + 1})'


def _mismatch_warnings(analysis: dict, ref: Spoken, iv: list[list[float]], conf: list[float]) -> list[str]:
    out = []
    n = len(conf)
    ranges = _word_ranges(ref)
    w_start = [iv[k0][0] for k0, _ in ranges]
    w_end = [iv[k1 - 1][1] for _, k1 in ranges]
    k = 0
    while k < n:                                    # runs of low-confidence words
        if conf[k] >= LOW_CONFIDENCE:
            k += 1
            continue
        e = k
        while e + 1 < n and conf[e + 1] < LOW_CONFIDENCE:
            e += 1
        out.append(f"The audio at {w_start[k]:.2f}–{w_end[e]:.2f} s does not sound like {_fmt_words(analysis, k, e)} "
                   f"(confidence {min(conf[k:e + 1]):.2f}).")
        k = e + 1
    ref_w = [(ref.intervals[k0][0], ref.intervals[k1 - 1][1]) for k0, k1 in ranges]
    for w in range(n):
        got, exp = w_end[w] - w_start[w], ref_w[w][1] - ref_w[w][0]
        if got > 4 * exp and got - exp > 0.6:
            out.append(f"{_fmt_words(analysis, w, w)} takes {got:.2f} s in the audio at {w_start[w]:.2f} s (about "
                       f"{exp:.2f} s expected): extra speech or a hesitation there?")
        elif got < 0.25 * exp and exp > 0.15:
            out.append(f"{_fmt_words(analysis, w, w)} seems to be missing from the audio near {w_start[w]:.2f} s.")
    return out
