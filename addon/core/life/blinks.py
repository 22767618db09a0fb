"""Blinks: a natural rate while speaking, drawn with a seeded generator, pulled to pauses and phrase starts, and
moved off p/b/m closures (a blink landing on a lip closure reads as the whole face shutting)."""
from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from .fastnp import clip as _clip
from .params import params


@dataclass(frozen=True)
class Blink:
    start: float
    duration: float
    at_pause: bool


def _closed_phase(t: float, d: float, p: dict) -> tuple[float, float]:
    return t + p["blink_close"] * d * 0.7, t + (p["blink_close"] + p["blink_hold"]) * d


def _off_bilabials(t: float, d: float, bilabials: list, p: dict) -> float:
    """The nearest start within blink_lip_shift whose closed phase misses every p/b/m interval (t if none)."""
    starts = [s for s, _ in bilabials]

    def clear(t0):
        a, b = _closed_phase(t0, d, p)
        # intervals are in time order and do not overlap: only those starting before b can meet [a, b]
        k = bisect.bisect_left(starts, b)
        return all(e <= a for _, e in bilabials[max(0, k - 3):k])
    if clear(t):
        return t
    for step in np.arange(0.02, p["blink_lip_shift"] + 1e-9, 0.02):
        for cand in (t - step, t + step):
            if cand >= 0 and clear(cand):
                return float(cand)
    return t


def plan(duration: float, pauses: list, phrase_starts: list, bilabials: list, rng: np.random.Generator) -> list[Blink]:
    """Blinks over [0, duration]: gamma-distributed gaps around the mean rate (never under blink_min_gap); a blink
    near a pause or a phrase start moves there (with probability blink_snap_p), and pause blinks may be longer."""
    p = params()
    mean_gap = 60.0 / p["blink_per_min"]
    shape = p["blink_shape"]
    min_gap = p["blink_min_gap"]
    # the gamma's mean sits above the floor so that the gaps still average mean_gap
    scale = max(mean_gap - min_gap, 0.1) / shape
    # where a blink would like to fall: the middle of each pause, just before each phrase start
    spots = sorted([(0.5 * (a + b), True) for a, b in pauses if b - a >= 0.12]
                   + [(max(0.0, s - 0.12), False) for s in phrase_starts[1:]])
    spot_t = [s for s, _ in spots]
    out: list[Blink] = []
    t = float(rng.uniform(0.2, 0.5) * mean_gap)
    used = set()
    while t < duration - 0.1:
        at_pause = False
        if spots and rng.uniform() < p["blink_snap_p"]:
            lo_i = bisect.bisect_left(spot_t, t - p["blink_snap"])
            hi_i = bisect.bisect_right(spot_t, t + p["blink_snap"])
            near = [(abs(spot_t[i] - t), i) for i in range(lo_i, hi_i) if i not in used]
            if near:
                _, i = min(near)
                prev = out[-1].start if out else -1e9
                if spots[i][0] - prev >= min_gap:
                    used.add(i)
                    t, at_pause = spots[i][0], spots[i][1]
        hi = p["blink_pause_dur_max"] if at_pause else p["blink_dur_max"]
        d = float(rng.uniform(p["blink_dur_min"], hi))
        start = max(0.0, t - 0.3 * d)   # the lid is closed around t
        if not at_pause:
            start = _off_bilabials(start, d, bilabials, p)
        if start + d <= duration + 0.3:
            out.append(Blink(round(start, 4), round(d, 4), at_pause))
        t = t + min_gap + float(rng.gamma(shape, scale))
    return out


def curve(blinks: list[Blink], times: np.ndarray) -> np.ndarray:
    """AU45 per sample time: a fast close, a short hold, a slower opening (smoothstep ramps)."""
    times = np.asarray(times)
    p = params()
    y = np.zeros(len(times))
    for b in blinks:
        c1 = b.start + p["blink_close"] * b.duration
        c2 = c1 + p["blink_hold"] * b.duration
        end = b.start + b.duration
        i, j = times.searchsorted(b.start, side="left"), times.searchsorted(end, side="right")
        t = times[i:j]                      # only the blink's own samples (an hour has a thousand blinks)
        up = _clip((t - b.start) / max(c1 - b.start, 1e-6), 0, 1)
        down = _clip((end - t) / max(end - c2, 1e-6), 0, 1)
        v = np.minimum(up, down)
        y[i:j] = np.maximum(y[i:j], v * v * (3 - 2 * v))
    return y
