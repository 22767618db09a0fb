"""Pass 5 — keys: simplify each per-frame channel to few [frame, value] keys for Bézier (auto-clamped) F-curves.

Kept: the first and last frame, every turning point (local extremum or end of a flat run) that stands out by more
than the tolerance, then, greedily, the worst frame until both linear interpolation and the auto-clamped Bézier through the keys stay
within ``tolerance`` of the per-frame curve at every integer frame, and exact (half the rounding step) on the
mandatory frames (closures, labiodental targets).

No overshoot: Blender's auto-clamped handles are flat at a key that is an extremum of its neighbours and otherwise
clamped to the neighbours' values, so the curve between two keys stays between their values; keys are a subset of
the samples, which lie in [0, intensity]. ``evaluate(..., "bezier")`` reproduces Blender's curve for F-curves with
auto smoothing 'NONE' (checked against bpy in tests/blender/test_coart_bezier.py): handle slope = mean of the two
secants, x-length 1/2.5614 of the interval (at most 5x the other side), clamped and aligned, and the Bézier solved
in x. The F-curve writer must set ``fcurve.auto_smoothing = 'NONE'``: Blender's default for new curves,
'CONT_ACCEL', solves the handles globally and can differ by a few hundredths.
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


HANDLE = 2.5614  # Blender: an auto handle reaches 1/2.5614 of its interval in x (BKE_nurb_handle_calc)
RATIO = 5.0      # ... but no longer than 5 x the handle on the other side


def _tangents(x: np.ndarray, y: np.ndarray):
    """Blender's auto-clamped handles with F-curve auto smoothing 'NONE': (slope, left x-length, right x-length)
    per key. Slope = mean of the two secants; flat at extrema and at the first/last key (constant extrapolation);
    a handle may not pass the neighbouring key's value, and if one is clamped the other is aligned to it."""
    n = len(x)
    m, hl, hr = np.zeros(n), np.zeros(n), np.zeros(n)
    if n < 2:
        return m, hl, hr
    h = np.diff(x)
    hl[1:] = h
    hr[:-1] = h
    hl[0], hr[-1] = h[0], h[-1]                     # an end key mirrors its one neighbour
    hl, hr = np.minimum(hl, RATIO * hr) / HANDLE, np.minimum(hr, RATIO * hl) / HANDLE
    if n < 3:
        return m, hl, hr
    dy = np.diff(y)
    ml, mr = dy[:-1] / h[:-1], dy[1:] / h[1:]
    t = 0.5 * (ml + mr)
    # limits: the left handle stays above/below the previous key, the right one the next key
    lim = np.minimum(np.abs(dy[:-1]) / hl[1:-1], np.abs(dy[1:]) / hr[1:-1])
    t = np.sign(t) * np.minimum(np.abs(t), lim)
    t[(dy[:-1] * dy[1:]) <= 0] = 0.0                # extremum (or a flat side): horizontal handles
    m[1:-1] = t
    return m, hl, hr


def _interp(kx, ky, tan, k, x, mode):
    x0, x1, y0, y1 = kx[k], kx[k + 1], ky[k], ky[k + 1]
    h = x1 - x0
    u = np.clip((x - x0) / h, 0.0, 1.0)
    if mode == "linear":
        return y0 + (y1 - y0) * u
    m, hl, hr = tan
    a, b = hr[k], hl[k + 1]                          # handle x-lengths inside the interval
    ya, yb = y0 + m[k] * a, y1 - m[k + 1] * b        # handle heights
    # cubic Bezier in x as well as y: solve x(u) = x (monotone; Newton from the linear guess converges fast)
    ca, cb = a / h, 1.0 - b / h
    for _ in range(3):  # error < 2e-6 after 3 steps (x(u) is nearly linear: the handles are ~0.39 of the interval)
        v = 1.0 - u
        xu = 3 * v * v * u * ca + 3 * v * u * u * cb + u * u * u
        dxu = 3 * v * v * ca + 6 * v * u * (cb - ca) + 3 * u * u * (1.0 - cb)
        u = np.clip(u - (xu - (x - x0) / h) / np.maximum(dxu, 1e-9), 0.0, 1.0)
    v = 1.0 - u
    return v * v * v * y0 + 3 * v * v * u * ya + 3 * v * u * u * yb + u * u * u * y1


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


def _errors(y, keep, x, tol, sub=None):
    """Error of the key curve at samples ``sub`` (all if None): the linear error, and where that is within
    ``tol`` also the Bézier error (a sample already off on the line needs a key anyway); plus the key interval of
    every sample."""
    idx = np.flatnonzero(keep)
    k = np.minimum(np.cumsum(keep) - 1, len(idx) - 2)          # key interval of every sample
    kx, ky = x[idx], y[idx]
    ks, xs, ys, ts = (k, x, y, tol) if sub is None else (k[sub], x[sub], y[sub], tol[sub])
    err = np.abs(_interp(kx, ky, None, ks, xs, "linear") - ys)
    tan = _tangents(kx, ky)
    # only where the line is within tolerance, and not on flat intervals with flat handles (the curve is constant)
    flat = (ky[:-1] == ky[1:]) & (tan[0][:-1] == 0) & (tan[0][1:] == 0)
    more = np.flatnonzero((err <= ts) & ~flat[ks])
    if len(more):
        bez = _interp(kx, ky, tan, ks[more], xs[more], "bezier")
        err[more] = np.maximum(err[more], np.abs(bez - ys[more]))
    return err, k


def simplify(y: np.ndarray, mandatory: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the kept samples of the 1-D series ``y`` (already rounded)."""
    if len(y) < 3:
        return np.arange(len(y))
    keep = significant(y, turning_points(y), tolerance)
    tol = np.where(mandatory, EXACT, tolerance)  # constraint frames must come out exact
    x = np.arange(len(y), dtype=float)
    err, k = _errors(y, keep, x, tol)
    for _ in range(MAX_ROUNDS):
        excess = err - tol
        bad = excess > 0
        if not bad.any():
            break
        # one new key per offending interval: the frame most beyond its tolerance (ties: all of them)
        starts = np.flatnonzero(keep)[:-1]
        worst = np.maximum.reduceat(excess, starts)
        new = bad & (excess >= worst[k])
        keep |= new
        # a new key changes its own intervals and, through the Bézier tangents, one more on each side: recompute
        # the error only there
        k = np.minimum(np.cumsum(keep) - 1, int(keep.sum()) - 2)
        touched = np.zeros(int(keep.sum()) + 2, dtype=bool)
        kn = k[new]
        for d in (-2, -1, 0, 1):
            touched[np.clip(kn + d, 0, len(touched) - 1)] = True
        sub = np.flatnonzero(touched[k])
        err[sub] = _errors(y, keep, x, tol, sub)[0]
    else:  # did not converge: keep every offending frame (always exact there)
        keep |= _errors(y, keep, x, tol)[0] > tol
    return np.flatnonzero(keep)


def channel_keys(frames: np.ndarray, values: np.ndarray, mandatory: np.ndarray, tolerance: float) -> list[list[float]]:
    y = np.round(values, DECIMALS)
    idx = simplify(y, mandatory, tolerance)
    return np.stack([frames[idx].astype(float), y[idx]], axis=1).tolist()
