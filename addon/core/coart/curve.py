"""The curve Blender draws through a channel's keys (auto-clamped Bézier handles, F-curve auto smoothing 'NONE'):
handle slopes and lengths (_tangents), the Bézier per key interval (_coefs, _interp) and evaluate(). Split out of
coart/keys.py, whose docstring describes the emulation (checked against bpy in tests/blender/test_coart_bezier.py);
keys.py re-exports these names."""
from __future__ import annotations

import numpy as np

HANDLE = 2.5614  # Blender: an auto handle reaches 1/2.5614 of its interval in x (BKE_nurb_handle_calc)
RATIO = 5.0      # ... but no longer than 5 x the handle on the other side


def _tangents(x: np.ndarray, y: np.ndarray, first: np.ndarray | None = None, last: np.ndarray | None = None):
    """Blender's auto-clamped handles with F-curve auto smoothing 'NONE': (slope, left x-length, right x-length)
    per key. Slope = mean of the two secants; flat at extrema and at a curve's first/last key (constant
    extrapolation); a handle may not pass the neighbouring key's value, and if one is clamped the other is aligned
    to it. ``first``/``last`` mark the end keys of each curve when several curves are laid end to end (default:
    one curve)."""
    n = len(x)
    if first is None:
        first, last = np.zeros(n, bool), np.zeros(n, bool)
        first[0] = last[-1] = True
    end = first | last
    dx, dy = x[1:] - x[:-1], y[1:] - y[:-1]
    hl0, hr0 = np.empty(n), np.empty(n)
    hl0[0], hl0[1:], hr0[:-1], hr0[-1] = 1.0, dx, dx, 1.0
    hl0, hr0 = np.where(first, hr0, hl0), np.where(last, hl0, hr0)  # an end key mirrors its one neighbour
    dl, dr = np.empty(n), np.empty(n)
    dl[0], dl[1:], dr[:-1], dr[-1] = 0.0, dy, dy, 0.0
    inner = ~end
    dl *= inner
    dr *= inner
    hl, hr = np.minimum(hl0, RATIO * hr0) / HANDLE, np.minimum(hr0, RATIO * hl0) / HANDLE
    t = 0.5 * (dl / hl0 + dr / hr0)
    # limits: the left handle stays above/below the previous key, the right one the next key
    lim = np.minimum(np.abs(dl) / hl, np.abs(dr) / hr)
    t = np.copysign(np.minimum(np.abs(t), lim), t)
    t *= (dl * dr) > 0                                  # extremum, a flat side or an end key: horizontal handles
    return t, hl, hr


def _coefs(x, y, tan, t) -> np.ndarray:
    """Per key interval t (a row each): x0, h, y0, y1 - y0, then the Bézier in power form, x(u) = x0 + h (A u +
    B u^2 + C u^3) and y(u) = y0 + Y1 u + Y2 u^2 + Y3 u^3 (handle x-lengths a, b inside the interval, slopes m0,
    m1 at its ends), and 1 where the curve is not constant."""
    m, hl, hr = tan
    x0, y0, y1, m0, m1 = x[t], y[t], y[t + 1], m[t], m[t + 1]
    h = x[t + 1] - x0
    a, b = hr[t], hl[t + 1]
    ca, cb = a / h, 1.0 - b / h
    ya, yb = y0 + m0 * a, y1 - m1 * b                 # handle heights
    dy = y1 - y0
    live = (dy != 0) | (m0 != 0) | (m1 != 0)
    return np.stack([x0, h, y0, dy, 3 * ca, 3 * cb - 6 * ca, 1 + 3 * ca - 3 * cb,
                     3 * (ya - y0), 3 * (y0 - 2 * ya + yb), dy + 3 * (ya - yb), live])


def _interp(coef, g, xs, mode):
    """The curve of key interval ``g`` (column of ``coef``) at x = ``xs``, and the per-sample coefficients."""
    x0, h, y0, dy, A, B, C, Y1, Y2, Y3, live = np.take(coef, g, axis=1)
    r = (xs - x0) / h
    u = np.minimum(np.maximum(r, 0.0), 1.0)
    if mode == "linear":
        return y0 + dy * u, live
    # cubic Bezier in x as well as y: solve x(u) = x (monotone; Newton from the linear guess converges fast)
    A2, C3 = B + B, C + C + C
    for _ in range(3):  # error < 2e-6 after 3 steps (x(u) is nearly linear: the handles are ~0.39 of the interval)
        xu = ((C * u + B) * u + A) * u
        dxu = (C3 * u + A2) * u + A
        u -= (xu - r) / np.maximum(dxu, 1e-9)
        np.maximum(u, 0.0, out=u)
        np.minimum(u, 1.0, out=u)
    return ((Y3 * u + Y2) * u + Y1) * u + y0, (y0 + dy * np.minimum(np.maximum(r, 0.0), 1.0)), live


def evaluate(kx: np.ndarray, ky: np.ndarray, x: np.ndarray, mode: str = "bezier") -> np.ndarray:
    """Value of the curve through keys (kx, ky) at x (constant extrapolation)."""
    kx, ky, x = np.asarray(kx, float), np.asarray(ky, float), np.asarray(x, float)
    if len(kx) == 1:
        return np.full_like(x, ky[0])
    k = np.clip(np.searchsorted(kx, x, side="right") - 1, 0, len(kx) - 2)
    return _interp(_coefs(kx, ky, _tangents(kx, ky), np.arange(len(kx) - 1)), k, x, mode)[0]



def _laid(KX: np.ndarray, KY: np.ndarray, sizes: np.ndarray):
    """(coefficients of every key interval, first key of each curve) of curves laid end to end (``sizes`` keys
    each, at least 2). Every step is elementwise, so each number is the same IEEE operation as for the curve
    alone, with one exception: an end key's slope is +0.0 alone, but here its dl/dr are the (zeroed) secants
    across the seam, which may give -0.0, so the ends are set to +0.0 again."""
    start = np.concatenate(([0], np.cumsum(sizes)[:-1])).astype(np.int64)
    first, last = np.zeros(len(KX), bool), np.zeros(len(KX), bool)
    first[start], last[start + sizes - 1] = True, True
    tan = _tangents(KX, KY, first, last)
    tan[0][first | last] = 0.0
    return _coefs(KX, KY, tan, np.flatnonzero(~last)), start


def evaluate_many(curves, x: np.ndarray, mode: str = "bezier") -> np.ndarray:
    """(len(curves), len(x)): row i = evaluate(*curves[i], x, mode), bit for bit, in one pass over all the keys
    (the report samples 16 channels of a few keys each: per-curve calls were mostly numpy overhead)."""
    x = np.asarray(x, float)
    out = np.empty((len(curves), len(x)))
    multi, kxs, kys = [], [], []
    for i, (kx, ky) in enumerate(curves):
        kx, ky = np.asarray(kx, float), np.asarray(ky, float)
        if len(kx) == 1:
            out[i] = ky[0]
        else:
            multi.append(i)
            kxs.append(kx)
            kys.append(ky)
    if not multi:
        return out
    coef, start = _laid(np.concatenate(kxs), np.concatenate(kys), np.array([len(k) for k in kxs]))
    # curve c's interval k is column start[c] - c + k (each curve before it has one interval fewer than keys)
    g = np.concatenate([np.clip(np.searchsorted(kx, x, side="right") - 1, 0, len(kx) - 2) + (s - c)
                        for c, (kx, s) in enumerate(zip(kxs, start))])
    out[multi] = _interp(coef, g, np.tile(x, len(multi)), mode)[0].reshape(len(multi), len(x))
    return out


def evaluate_frames(KX: np.ndarray, KY: np.ndarray, sizes: np.ndarray, first: np.ndarray,
                    count: np.ndarray) -> np.ndarray:
    """The Bézier curves laid end to end in KX/KY (``sizes`` keys each, at least 2), curve c at the integer
    frames first[c] .. first[c] + count[c] - 1 (its keys within them), laid end to end: bit for bit what
    evaluate gives.
    * Which interval frame f is in (evaluate's searchsorted: the keys <= f) is counted without a search: key <= f
      exactly when ceil(key) <= f.
    * Only samples inside a live interval (coefs: not constant) go through _interp's Newton steps. On a constant
      one dy = m0 = m1 = 0, so Y1, Y2, Y3 are all (signed) zeros and ((Y3 u + Y2) u + Y1) u + y0 is the same for
      every u in [0, 1] (u is never -0.0: it starts as max(r, 0.0) and only shrinks by subtraction). On a frame
      at an interval's first key r = +0.0 and the steps keep u = +0.0 (x(0) = 0 exactly, u -= (+-0) / dx).
      Either way the value is the polynomial at u = +0.0, computed once per interval."""
    m = len(sizes)
    coef, start = _laid(KX, KY, sizes)
    curve_of = np.repeat(np.arange(m), sizes)
    slot = np.concatenate(([0], np.cumsum(count + 1)[:-1]))          # count + 1 tally slots per curve
    col = np.clip(np.ceil(KX) - first[curve_of], 0, count[curve_of]).astype(np.int64)
    tally = np.bincount(slot[curve_of] + col, minlength=int((count + 1).sum()))
    run = np.cumsum(tally)
    sample_of = np.repeat(np.arange(m), count)
    pos = np.arange(len(sample_of)) - np.concatenate(([0], np.cumsum(count)[:-1]))[sample_of]
    s0 = slot[sample_of]
    below = run[s0 + pos] - (run[s0] - tally[s0])                       # keys <= the frame, in its own curve
    g = np.minimum(np.maximum(below - 1, 0), sizes[sample_of] - 2) + (start - np.arange(m))[sample_of]
    x = (first[sample_of] + pos).astype(float)
    live = (coef[10, g] != 0) & (x != coef[0, g])
    const = ((coef[9] * 0.0 + coef[8]) * 0.0 + coef[7]) * 0.0 + coef[2]
    out = const[g]
    out[live] = _interp(coef, g[live], x[live], "bezier")[0]
    return out
