"""Pass 5 — keys: simplify each per-frame channel to few [frame, value] keys for Bézier (auto-clamped) F-curves.

Kept: the first and last frame, every turning point (local extremum or end of a flat run) that stands out by more
than the tolerance, every mandatory frame that is not inside a flat run (it must come out exact), then, greedily, the worst frame until both linear interpolation and the auto-clamped Bézier through the keys stay
within ``tolerance`` of the per-frame curve at every integer frame, and exact (half the rounding step) on the
mandatory frames (closures, labiodental targets).

No overshoot: Blender's auto-clamped handles are flat at a key that is an extremum of its neighbours and otherwise
clamped to the neighbours' values, so the curve between two keys stays between their values; keys are a subset of
the samples, which lie in [0, intensity]. ``evaluate(..., "bezier")`` (coart/curve.py) reproduces Blender's curve
for F-curves with auto smoothing 'NONE' (checked against bpy in tests/blender/test_coart_bezier.py): handle slope =
mean of the two secants, x-length 1/2.5614 of the interval (at most 5x the other side), clamped and aligned, and
the Bézier solved in x. The F-curve writer must set ``fcurve.auto_smoothing = 'NONE'``: Blender's default for new
curves, 'CONT_ACCEL', solves the handles globally and can differ by a few hundredths.

Speed: all channels are simplified in one pass. They are laid end to end in one flat series (a channel's first and
last frame are always keys, and no sample is ever assigned to the span from one channel's last key to the next
one's first), so every round of the greedy loop is a handful of numpy calls for all channels together, and after a
round only the spans next to the new keys are re-evaluated. Constant channels (all-zero or flat) are answered with
their two end keys without entering the loop. The result is the same as simplifying channel by channel; a long
clip goes in batches of about BLOCK samples (whole channels), which keeps the arrays in cache.
"""
from __future__ import annotations

import functools

import numpy as np

DECIMALS = 4
MAX_ROUNDS = 60
EXACT = 0.5 * 10 ** -DECIMALS
BLOCK = 1 << 16  # samples per batch of channels (a long clip goes channel by channel)
EBLOCK = 1 << 15 # samples per block of the error evaluation (bounds the temporaries of a long clip)
FEW = 24         # samples per round up to which the error is computed in Python floats
SMALL = 400      # samples (frames x channels) up to which plain Python floats beat numpy (benchmarks/bench_plan.py)
SMALL_ONE = 800  # ... and frames of a single channel (numpy's cost per call is then shared by one channel only)

from .curve import HANDLE, RATIO, _coefs, _interp, _tangents, evaluate  # noqa: E402,F401  (curve.py: Blender's curve)
from .smallkeys import sample_errors, simplify_channel  # noqa: E402  (it reads the constants above)


def turning_points(y: np.ndarray) -> np.ndarray:
    """Boolean mask: first, last, extrema and flat-run ends along the last axis (1-D, or one row per channel)."""
    keep = np.zeros(y.shape, dtype=bool)
    keep[..., 0] = keep[..., -1] = True
    if y.shape[-1] > 2:
        d = np.sign(y[..., 1:] - y[..., :-1])
        keep[..., 1:-1] = d[..., :-1] != d[..., 1:]   # not strictly monotone and not flat on both sides
    return keep


def significant(y: np.ndarray, keep: np.ndarray, tolerance: float, w: int = 3) -> np.ndarray:
    """Of the turning points ``keep``, those that stand out by more than ``tolerance`` within +-w frames along the
    last axis (smaller wiggles are left to the error pass: dropping a key can never make the clamped curve
    overshoot)."""
    n = y.shape[-1]
    pad = y[..., np.arange(-w, n + w).clip(0, n - 1)]   # edge-padded by w (np.pad's own overhead is large)
    # running min/max over the w+1 frames ending (left) or starting (right) at each frame
    lo_l, hi_l = pad[..., :n].copy(), pad[..., :n].copy()
    lo_r, hi_r = pad[..., 2 * w:].copy(), pad[..., 2 * w:].copy()
    for k in range(1, w + 1):
        a, b = pad[..., k:k + n], pad[..., 2 * w - k:2 * w - k + n]
        np.minimum(lo_l, a, out=lo_l)
        np.maximum(hi_l, a, out=hi_l)
        np.minimum(lo_r, b, out=lo_r)
        np.maximum(hi_r, b, out=hi_r)
    prom_max = np.minimum(y - lo_l, y - lo_r)
    prom_min = np.minimum(hi_l - y, hi_r - y)
    out = keep & (np.maximum(prom_max, prom_min) > tolerance)
    out[..., 0] = out[..., -1] = True
    return out


class _Curves:
    """C curves of n samples laid end to end in one flat series: y, x (frame within its curve), tolerance."""

    def __init__(self, y: np.ndarray, tol: np.ndarray, x: np.ndarray | None = None):
        c, n = y.shape
        self.y, self.tol = y.ravel(), tol.ravel()
        self.x = np.tile(np.arange(n, dtype=float) if x is None else x, c)
        self.xyt = np.stack([self.x, self.y, self.tol])
        self.last = np.zeros(c * n, dtype=bool)         # last sample of each curve
        self.last[n - 1::n] = True
        self.first = self.x == 0

    def samples(self, idx, t):
        """The samples strictly inside key intervals ``t`` (sorted, unique; the span from one curve's last key
        to the next curve's first is no interval) and, for each, its position in ``t``."""
        t = t[~self.last[idx[t]]]
        lo = idx[t] + 1
        cnt = idx[t + 1] - lo
        tot = int(cnt.sum())
        g = np.arange(len(t)).repeat(cnt)     # array methods: the np.* wrappers cost more than the work here
        sub = np.arange(tot) - (cnt.cumsum() - cnt - lo).repeat(cnt)
        return t, sub, g

    def tangents(self, idx):
        """(key x, key y, _tangents) of the keys ``idx``."""
        kx, ky = self.x[idx], self.y[idx]
        return kx, ky, _tangents(kx, ky, self.first[idx], self.last[idx])

    def errors(self, keyed, t, sub, g):
        """errors_at in blocks of EBLOCK samples (elementwise, so the same floats): a long clip's first round
        evaluates every sample, and its ~25 temporaries per sample would otherwise all be clip-sized."""
        if len(sub) <= EBLOCK:
            return self.errors_at(keyed, t, sub, g)
        parts = [self.errors_at(keyed, t, sub[a:a + EBLOCK], g[a:a + EBLOCK]) for a in range(0, len(sub), EBLOCK)]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    def errors_at(self, keyed, t, sub, g):
        """Error of the key curves at samples ``sub`` (in intervals t[g]): the linear error, and where that is
        within tolerance also the Bézier error (a sample already off on the line needs a key anyway); and the
        tolerance there. ``keyed``: tangents(idx).

        The arithmetic of _coefs and _interp(..., "bezier") operation by operation (the same floats), but per
        sample rather than per interval and then gathered (no stacking, ~40 numpy calls fewer per round); the
        samples lie strictly inside their intervals, so 0 < r < 1 and _interp's clip of r is the identity."""
        kx, ky, (m, hl, hr) = keyed
        xs, ys, ts = self.xyt.take(sub, axis=1)
        i0 = t[g]
        i1 = i0 + 1
        x0, y0, y1, m0, m1 = kx[i0], ky[i0], ky[i1], m[i0], m[i1]
        h = kx[i1] - x0
        a, b = hr[i0], hl[i1]
        if len(sub) <= FEW:   # the last rounds: a few samples, cheaper as Python floats (the same arithmetic)
            return np.array(sample_errors(*(v.tolist() for v in (x0, h, y0, y1, m0, m1, a, b, xs, ys, ts)))), ts
        dy = y1 - y0
        live = (dy != 0) | (m0 != 0) | (m1 != 0)
        r = (xs - x0) / h
        err = np.abs((y0 + dy * r) - ys)
        # the Bézier only where the line is within tolerance, and not on constant intervals: computed on those
        # samples only (about 2 in 5; every step is elementwise, so the same floats as on all of them)
        k = ((err <= ts) & live).nonzero()[0]
        if not len(k):
            return err, ts
        a, b, h, y0, y1, m0, m1, dy, r, ys_k = (v[k] for v in (a, b, h, y0, y1, m0, m1, dy, r, ys))
        ca, cb = a / h, 1.0 - b / h
        ya, yb = y0 + m0 * a, y1 - m1 * b
        A = 3 * ca
        B = 3 * cb - 6 * ca
        C = 1 + A - 3 * cb
        Y1, Y2, Y3 = 3 * (ya - y0), 3 * (y0 - 2 * ya + yb), dy + 3 * (ya - yb)
        u = r.copy()
        A2, C3 = B + B, C + C + C
        for _ in range(3):
            xu = ((C * u + B) * u + A) * u
            dxu = (C3 * u + A2) * u + A
            u -= (xu - r) / np.maximum(dxu, 1e-9)
            np.maximum(u, 0.0, out=u)
            np.minimum(u, 1.0, out=u)
        bez = ((Y3 * u + Y2) * u + Y1) * u + y0
        err[k] = np.maximum(err[k], np.abs(bez - ys_k))
        return err, ts


def _changed(tan, tan_old, is_new):
    """Key intervals whose curve changed when the keys ``is_new`` were inserted: those next to a new key, and
    those whose end handles moved (a new neighbour changes a key's slope and handle lengths)."""
    moved_l, moved_r = is_new.copy(), is_new.copy()
    old = ~is_new
    m, hl, hr = (a[old] for a in tan)
    same_m = m == tan_old[0]
    moved_l[old] = ~(same_m & (hl == tan_old[1]))      # what the interval to the left of a key uses
    moved_r[old] = ~(same_m & (hr == tan_old[2]))      # ... and the interval to its right
    return (moved_r[:-1] | moved_l[1:]).nonzero()[0]


def simplify_all(y: np.ndarray, mandatory: np.ndarray, tolerance: float, x: np.ndarray | None = None) -> np.ndarray:
    """Boolean keep-mask (C, n) for C per-frame series ``y`` (already rounded), each simplified on its own.
    ``tolerance``: one for all, or one per series (C,).
    ``x``: the samples' frames from the first (float, n; default 0..n-1): a series with samples left out (see
    _lead_in)."""
    c, n = y.shape
    if n < 3:
        return np.ones((c, n), dtype=bool)
    tolerance = np.asarray(tolerance, float)
    if tolerance.ndim:
        tolerance = tolerance[:, None]
    keep = significant(y, turning_points(y), tolerance)
    # a mandatory frame must come out exact: unless it lies inside a flat run it will need a key of its own, so
    # it gets one now (fewer rounds, and the greedy pass then places fewer keys around it)
    inside = np.zeros_like(keep)
    inside[:, 1:-1] = (y[:, 1:-1] == y[:, :-2]) & (y[:, 1:-1] == y[:, 2:])
    keep |= mandatory & ~inside
    keep = keep.ravel()
    tol = np.where(mandatory, EXACT, tolerance)  # constraint frames must come out exact
    idx = _greedy(_Curves(y, tol, x), keep.nonzero()[0])
    keep = np.zeros(c * n, dtype=bool)
    keep[idx] = True
    return keep.reshape(c, n)


def _greedy(cv: "_Curves", idx: np.ndarray) -> np.ndarray:
    """simplify_all's greedy loop on the flat series ``cv`` from the sorted first keys ``idx``: the kept
    positions (also coart/manykeys.py's, for many lines' channels end to end)."""
    keyed = cv.tangents(idx)
    t, sub, g = cv.samples(idx, np.arange(len(idx) - 1))
    err, ts = cv.errors(keyed, t, sub, g)
    for _ in range(MAX_ROUNDS):
        # only samples just re-evaluated can be off: the others' intervals did not change
        excess = err - ts
        bad = excess > 0
        if not bad.any():
            break
        # one new key per offending interval: the frame most beyond its tolerance (ties: all of them)
        step = np.empty(len(g), dtype=bool)
        step[0], step[1:] = True, g[1:] != g[:-1]
        worst = np.maximum.reduceat(excess, step.nonzero()[0])
        new = sub[bad & (excess >= worst[step.cumsum() - 1])]
        pos = idx.searchsorted(new) + np.arange(len(new))
        is_new = np.zeros(len(idx) + len(new), dtype=bool)
        is_new[pos] = True
        grown = np.empty(len(is_new), dtype=idx.dtype)    # np.insert(idx, pos - arange, new), cheaper
        grown[pos] = new
        grown[~is_new] = idx
        idx = grown
        # recompute the error only on the intervals the new keys changed (their own two, and through the Bézier
        # handles at most one more on each side)
        tan_old = keyed[2]
        keyed = cv.tangents(idx)
        t, sub, g = cv.samples(idx, _changed(keyed[2], tan_old, is_new))
        err, ts = cv.errors(keyed, t, sub, g)
    else:  # did not converge: keep every offending frame (always exact there)
        idx = np.union1d(idx, sub[err > ts])
    return idx


def simplify(y: np.ndarray, mandatory: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the kept samples of the 1-D series ``y`` (already rounded)."""
    return np.flatnonzero(simplify_all(np.asarray(y, float)[None], np.asarray(mandatory)[None], tolerance)[0])


@functools.lru_cache(maxsize=8)
def float_table(decimals: int, top: int) -> tuple:
    """k / 10**decimals for k = 0..top: exactly what np.round(x, decimals) returns for k = rint(x * 10**decimals),
    as shared float objects (a long clip has millions of keys but only a few thousand distinct rounded values)."""
    return tuple((np.arange(top + 1) / 10.0 ** decimals).tolist())


def rounded_floats(y: np.ndarray, decimals: int, top: int) -> list:
    """np.round(y, decimals).tolist() for 1-D ``y`` in [0, top / 10**decimals], with shared float objects."""
    codes = np.rint(np.asarray(y, float) * 10.0 ** decimals).astype(np.int64)
    if len(codes) and (codes.min() < 0 or codes.max() > top):   # outside the table: plain floats
        return np.round(y, decimals).tolist()
    return list(map(float_table(decimals, top).__getitem__, codes.tolist()))


def key_values(kept: np.ndarray, codes: np.ndarray, rows: np.ndarray, n_rows: int, top: int) -> list:
    """The kept rounded values ``kept`` (codes rint(x * 10**DECIMALS), row of each ``rows`` of ``n_rows``) as
    rounded_floats gives them row by row when some are outside [0, top]: np.round's floats, which are the shared
    table's k / 10**DECIMALS except that np.round keeps a -0.0 — a row wholly inside the table gets 0.0 there."""
    vals = np.round(kept, DECIMALS)
    off = np.zeros(n_rows, dtype=bool)
    off[rows[(codes < 0) | (codes > top)]] = True
    vals[~off[rows] & (vals == 0)] = 0.0
    return vals.tolist()


def all_channel_keys(frames: np.ndarray, values: np.ndarray, mandatory: np.ndarray,
                     tolerance) -> list[list[list[float]]]:
    """Keys of every channel of ``values`` (n_frames, C): per channel a list of [frame, value] pairs.
    ``tolerance``: one for every channel, or one per channel (C,) (life's head rotations and brows)."""
    values = np.asarray(values)
    mand = np.asarray(mandatory, bool)
    n, c = values.shape
    if n == 0:
        return [[] for _ in range(c)]
    tolerance = np.broadcast_to(np.asarray(tolerance, float), (c,))
    frames, values, mand, x = _lead_in(np.asarray(frames), values, mand)
    n = len(frames)
    fr_obj = np.asarray(frames, float).tolist()   # one float object per frame, shared by every channel's keys
    top = 2 * 10 ** DECIMALS                      # values lie in [0, intensity <= 2]
    if x is None and (n * c <= SMALL or (c == 1 and n <= SMALL_ONE)):
        return _small_channel_keys(fr_obj, values, mand, tolerance.tolist(), top)
    out: list = [None] * c
    per = max(1, BLOCK // n)    # channels simplified together: few numpy calls, arrays that stay in cache
    for a in range(0, c, per):
        cols = np.arange(a, min(a + per, c))
        y = np.round(np.asarray(values[:, cols], float).T, DECIMALS)   # (block, n): rounded a block at a time
        const = (y == y[:, :1]).all(axis=1)
        keep = np.zeros(y.shape, dtype=bool)
        keep[const, 0] = keep[const, -1] = True   # flat channel: its two end keys (one for a 1-frame clip)
        live = np.flatnonzero(~const)
        if len(live):
            keep[live] = simplify_all(y[live], mand[:, cols[live]].T, tolerance[cols[live]], x)
        _pairs_into(out, cols.tolist(), y, keep, fr_obj, top)
    return out


def _pairs_into(out: list, cols: list, y: np.ndarray, keep: np.ndarray, fr_obj: list, top: int) -> None:
    """out[j] = the [frame, value] keys of row k of the rounded ``y`` (block, n) kept by ``keep``, j = cols[k]."""
    codes = np.rint(y[keep] * 10.0 ** DECIMALS).astype(np.int64)   # what rounded_floats does, row by row
    rows, at = keep.nonzero()
    if len(codes) and (codes.min() < 0 or codes.max() > top):       # outside the table: plain floats
        vals = key_values(y[keep], codes, rows, len(y), top)
    else:
        vals = map(float_table(DECIMALS, top).__getitem__, codes.tolist())
    # all the block's keys at once: [frame, value] pairs in row order, then cut per channel
    pairs = list(map(list, zip(map(fr_obj.__getitem__, at.tolist()), vals)))
    ends = keep.sum(axis=1).cumsum().tolist()
    for j, e0, e1 in zip(cols, [0] + ends, ends):
        out[j] = pairs[e0:e1]



LEAD_IN = 256   # rows of a leading run of equal rows from which the run's inside is left out of the simplification
LEAD_PAD = 8    # rows kept at either end of it (turning_points and significant look 3 rows to each side)


def _lead_in(frames: np.ndarray, values: np.ndarray, mand: np.ndarray):
    """(frames, values, mandatory, x): a line that starts late in its sound has a long silent lead-in, the same
    rounded values from the first frame to just before the first phoneme (and, between the short relax ramps at
    either end, the same mandatory rows: a rest pause). The inside of that run is left out of the
    simplification (x: the kept rows' frames from the first), the same keys at a cost independent of its length:
    * keys: the run's end rows are kept, so every local test (turning points, significance, flat runs) sees the
      same neighbours; no key ever lands inside the run (below), so every left-out row lies in the key interval
      [k, K] that holds the run's start (k before it, K after it);
    * errors: from k on the curve is at the run's value c with a flat handle (an end key, or a flat left side),
      so both the line and the Bezier (c + 3q u^2 (1-u) + dy u^3, q between 0 and dy) move away from c
      monotonically in x, and the run's rows share one tolerance: a left-out row's excess is at most that of the
      run's last row (with the line off there, the usual case for a lead-in at tolerance EXACT), so the worst row
      of the interval, and whether it is off, are the same. x is exact (frame numbers), so are the kept floats.
    tests/core/test_coart_lead_in.py: a line shifted by N seconds keys as the same line shifted by M seconds."""
    n = len(frames)
    if n < LEAD_IN or not (np.diff(frames[:2]) == 1).all():
        return frames, values, mand, None
    y0 = np.round(values[0], DECIMALS)
    end, a, size = n, 1, LEAD_IN
    while a < n:                       # first row whose values differ, in growing blocks (usually in the first)
        blk = slice(a, min(a + size, n))
        diff = ~(np.round(values[blk], DECIMALS) == y0).all(axis=1)
        if diff.any():
            end = a + int(diff.argmax())
            break
        a, size = a + size, min(4 * size, 1 << 14)
    if end < LEAD_IN or end >= n - LEAD_PAD:
        return frames, values, mand, None
    # the run: the longest stretch of rows before ``end`` with one mandatory row (the relax ramps at the clip's
    # start and before the first phoneme round to the same values but are not mandatory)
    cut = np.r_[0, np.flatnonzero((mand[1:end] != mand[:end - 1]).any(axis=1)) + 1, end]
    k = int(np.argmax(np.diff(cut)))
    start, stop = int(cut[k]), int(cut[k + 1])
    if stop - start < LEAD_IN:
        return frames, values, mand, None
    rows = np.r_[0:start + LEAD_PAD, stop - LEAD_PAD:n]
    f = frames[rows]
    return f, values[rows], mand[rows], (f - frames[0]).astype(float)


def _small_channel_keys(fr_obj: list, values: np.ndarray, mand: np.ndarray, tolerance: list, top: int) -> list:
    """all_channel_keys for a short clip through smallkeys.simplify_channel (the same keys, a few numpy calls in
    all; a channel with a kept value outside the shared-float table gets rounded_floats' plain floats)."""
    n = len(fr_obj)
    y = np.round(np.asarray(values, float).T, DECIMALS)
    codes = np.rint(y * 10.0 ** DECIMALS).astype(np.int64).tolist()
    table = float_table(DECIMALS, top)
    out = []
    for j, (row, code, mk) in enumerate(zip(y.tolist(), codes, mand.T.tolist())):
        first = row[0]
        if all(v == first for v in row):
            idx = [0, n - 1] if n > 1 else [0]      # flat channel: its two end keys (one for a 1-frame clip)
        elif n < 3:
            idx = list(range(n))
        else:
            idx = simplify_channel(row, mk, tolerance[j])
        kept = [code[i] for i in idx]
        if min(kept) < 0 or max(kept) > top:
            out.append(list(map(list, zip(map(fr_obj.__getitem__, idx), rounded_floats(y[j][idx], DECIMALS, top)))))
        else:
            out.append([[fr_obj[i], table[k]] for i, k in zip(idx, kept)])
    return out
