"""Boundary refinement on the signal: a fine log-energy envelope and the closure of plosives.

A plosive's mouth closes at the *closure* (the energy drop after the previous sound), tens of ms before the
burst. espeak's phoneme events and DTW on MFCCs both tend to sit at the burst; we look for the steepest
energy drop shortly before it.
"""
from __future__ import annotations

import numpy as np

ENV_HOP_S = 0.001       # 1 ms resolution
ENV_WIN_S = 0.005


class Envelope:
    """Log energy (dB) every millisecond, computed from a running sum (linear time and memory)."""

    def __init__(self, samples: np.ndarray, sr: int) -> None:
        hop = max(1, int(round(ENV_HOP_S * sr)))
        k = max(1, int(round(ENV_WIN_S / ENV_HOP_S)))      # window = k hops
        x = np.asarray(samples, np.float32)
        n = len(x) // hop
        blocks = np.einsum("ij,ij->i", x[: n * hop].reshape(n, hop), x[: n * hop].reshape(n, hop)).astype(np.float64)
        e = np.convolve(blocks, np.ones(k), mode="valid") / (k * hop) if n >= k else np.zeros(1)
        self.db = (10.0 * np.log10(e + 1e-10)).astype(np.float32)
        win = k * hop
        self.hop_s = hop / sr
        self.offset_s = win / (2 * sr)        # frame k is centred at offset + k*hop
        self.sr = sr

    def index(self, t: float) -> int:
        return int(np.clip(round((t - self.offset_s) / self.hop_s), 0, len(self.db) - 1))

    def time(self, k: float) -> float:
        return self.offset_s + k * self.hop_s


def find_closure(env: Envelope, start: float, earliest: float, back_s: float = 0.12, ahead_s: float = 0.015,
                 min_drop_db: float = 6.0) -> float | None:
    """Time of the steepest energy drop in [max(earliest, start-back_s), start+ahead_s], or None if no clear drop."""
    lo = env.index(max(earliest, start - back_s))
    hi = env.index(start + ahead_s)
    lag = 4                                   # compare 4 ms apart
    if hi - lo < lag + 1:
        return None
    seg = env.db[lo:hi + lag + 1]
    d = seg[lag:] - seg[:-lag]                # d[k] = db[lo+k+lag] - db[lo+k]
    k = int(np.argmin(d[: hi - lo]))
    if d[k] > -min_drop_db:
        return None
    return env.time(lo + k + lag / 2)


def silent_runs(env: Envelope, threshold_db: float, min_s: float) -> list[tuple[float, float]]:
    """Stretches quieter than ``threshold_db`` lasting at least ``min_s`` seconds, as (start, end) times."""
    quiet = env.db < threshold_db
    if not quiet.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate(([0], quiet.astype(np.int8), [0]))))
    runs = []
    for a, b in zip(edges[::2], edges[1::2]):
        if (b - a) * env.hop_s >= min_s:
            runs.append((env.time(a), env.time(b)))
    return runs


def speech_threshold(env: Envelope) -> float:
    """A silence threshold: 35 dB under the loud speech level, never under the noise floor + 6 dB."""
    if len(env.db) == 0:
        return -60.0
    loud = float(np.percentile(env.db, 95))
    floor = float(np.percentile(env.db, 5))
    return max(loud - 35.0, floor + 6.0)
