"""Pass 5 — keys: simplify each per-frame channel to few [frame, value] keys for Bézier (auto-clamped) F-curves.

Kept: the first and last frame, every turning point (local extremum or end of a flat run) that stands out by more
than the tolerance, then, greedily, the worst frame until both linear interpolation and the auto-clamped Bézier through the keys stay
within ``tolerance`` of the per-frame curve at every integer frame, and exact (half the rounding step) on the
mandatory frames (closures, labiodental targets).

No overshoot: Blender's auto-clamped handles are flat at a key that is an extremum of its neighbours and otherwise
clamped to the neighbours' values, so the curve between two keys stays between their values; keys are a subset of
the samples, which lie in [0, intensity]. ``evaluate(..., "bezier")`` emulates that curve as a cubic Hermite with
tangents (s_left + s_right)/2, zero at extrema and ends, limited to 3x each adjacent secant (handles 1/3 of the
interval, clamped to the neighbour's value).
"""
from __future__ import annotations

import numpy as np

DECIMALS = 4
MAX_ROUNDS = 60
EXACT = 0.5 * 10 ** -DECIMALS


def turning_points(y: np.ndarray) -> np.ndarray:
    """Boolean mask: first, last, extrema and flat-run ends of a 1-D series."""
    n = len(y)
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    if n > 2:
        d1, d2 = np.diff(y)[:-1], np.diff(y)[1:]
        mono = ((d1 > 0) & (d2 > 0)) | ((d1 < 0) & (d2 < 0)) | ((d1 == 0) & (d2 == 0))
        keep[1:-1] = ~mono
    return keep


def _tangents(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    m = np.zeros_like(y)
    if len(x) < 3:
        return m
    h = np.diff(x)
    dy = np.diff(y)
    s = dy / h
    ml = s[:-1]
    mr = s[1:]
    t = 0.5 * (ml + mr)
    extremum = (ml * mr) <= 0
    lim = np.minimum(3 * np.abs(ml), 3 * np.abs(mr))
    t = np.sign(t) * np.minimum(np.abs(t), lim)
    t[extremum] = 0.0
    m[1:-1] = t
    return m


def _interp(kx, ky, m, k, x, mode):
    x0, x1, y0, y1 = kx[k], kx[k + 1], ky[k], ky[k + 1]
    h = x1 - x0
    u = np.clip((x - x0) / h, 0.0, 1.0)
    if mode == "linear":
        return y0 + (y1 - y0) * u
    u2 = u * u
    u3 = u2 * u
    return ((2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * h * m[k]
            + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * h * m[k + 1])


def evaluate(kx: np.ndarray, ky: np.ndarray, x: np.ndarray, mode: str = "bezier") -> np.ndarray:
    """Value of the curve through keys (kx, ky) at x (constant extrapolation)."""
    kx, ky, x = np.asarray(kx, float), np.asarray(ky, float), np.asarray(x, float)
    if len(kx) == 1:
        return np.full_like(x, ky[0])
    k = np.clip(np.searchsorted(kx, x, side="right") - 1, 0, len(kx) - 2)
    return _interp(kx, ky, _tangents(kx, ky) if mode != "linear" else None, k, x, mode)


def significant(y: np.ndarray, keep: np.ndarray, tolerance: float, w: int = 3) -> np.ndarray:
    """Of the turning points ``keep``, those that stand out by more than ``tolerance`` within +-w frames
    (smaller wiggles are left to the error pass: dropping a key can never make the clamped curve overshoot)."""
    pad = np.pad(y, w, mode="edge")
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * w + 1)
    left, right = win[:, :w + 1], win[:, w:]
    prom_max = np.minimum(y - left.min(axis=1), y - right.min(axis=1))
    prom_min = np.minimum(left.max(axis=1) - y, right.max(axis=1) - y)
    out = keep & (np.maximum(prom_max, prom_min) > tolerance)
    out[0] = out[-1] = True
    return out


def _errors(y, keep, x):
    idx = np.flatnonzero(keep)
    k = np.minimum(np.cumsum(keep) - 1, len(idx) - 2)          # key interval of every sample
    kx, ky = x[idx], y[idx]
    lin = _interp(kx, ky, None, k, x, "linear")
    bez = _interp(kx, ky, _tangents(kx, ky), k, x, "bezier")
    return np.maximum(np.abs(lin - y), np.abs(bez - y)), k


def simplify(y: np.ndarray, mandatory: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the kept samples of the 1-D series ``y`` (already rounded)."""
    if len(y) < 3:
        return np.arange(len(y))
    keep = significant(y, turning_points(y), tolerance)
    tol = np.where(mandatory, EXACT, tolerance)  # constraint frames must come out exact
    x = np.arange(len(y), dtype=float)
    for _ in range(MAX_ROUNDS):
        err, k = _errors(y, keep, x)
        excess = err - tol
        bad = excess > 0
        if not bad.any():
            break
        # one new key per offending interval: the frame most beyond its tolerance (ties: all of them)
        starts = np.flatnonzero(keep)[:-1]
        worst = np.maximum.reduceat(excess, starts)
        keep |= bad & (excess >= worst[k])
    else:  # did not converge: keep every offending frame (always exact there)
        keep |= _errors(y, keep, x)[0] > tol
    return np.flatnonzero(keep)


def channel_keys(frames: np.ndarray, values: np.ndarray, mandatory: np.ndarray, tolerance: float) -> list[list[float]]:
    y = np.round(values, DECIMALS)
    idx = simplify(y, mandatory, tolerance)
    return np.stack([frames[idx].astype(float), y[idx]], axis=1).tolist()
