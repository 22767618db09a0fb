"""Pass 5 for short clips: keys.simplify_all, channel by channel in plain Python floats.

For a dialogue line (a few dozen frames, 16 channels) the numpy version spends its time in the overhead of
~1,000 calls on arrays of a few hundred elements; this one does the same arithmetic on Python floats, which for
such sizes is several times faster. It must give the same keys, so every float expression below repeats the
numpy one operation by operation, in the same order (IEEE +, -, *, /, min, max and abs give the same doubles in
both; nothing here is a transcendental or a reduction whose order could differ): see keys._tangents, _coefs,
_interp, _Curves.errors and simplify_all for the reasoning, which is not repeated here. tests/core/
test_coart_smallkeys.py checks both versions against each other on random and real channels.

One channel at a time is the same as all channels end to end (keys.py's docstring), and the greedy loop's round
limit applies to each channel separately just as it does to them jointly (a converged channel adds no keys).
"""
from __future__ import annotations

from math import copysign

from .keys import EXACT, HANDLE, MAX_ROUNDS, RATIO


def _significant(y: list, tolerance: float, w: int = 3) -> list:
    """keys.significant(y, keys.turning_points(y), tolerance) for one channel (n >= 3), as a list of bools."""
    n = len(y)
    keep = [True] * n
    prev = (y[1] > y[0]) - (y[1] < y[0])
    for i in range(1, n - 1):
        d = (y[i + 1] > y[i]) - (y[i + 1] < y[i])
        if d == prev:                                   # strictly monotone or flat on both sides: no turning point
            keep[i] = False
        else:
            yi = y[i]
            left, right = y[max(0, i - w):i + 1], y[i:i + w + 1]   # the edge-padded windows of keys.significant
            prom_max = min(yi - min(left), yi - min(right))
            prom_min = min(max(left) - yi, max(right) - yi)
            keep[i] = max(prom_max, prom_min) > tolerance
        prev = d
    return keep


def _tangent(x: list, y: list, k: int):
    """keys._tangents at key k of one curve (at least two keys): (slope, left x-length, right x-length). It
    depends on keys k-1, k and k+1 only."""
    last = len(x) - 1
    if k == 0:
        hl0 = hr0 = x[1] - x[0]                                 # an end key mirrors its one neighbour
        dl, dr = 0.0, (y[1] - y[0]) * 0.0                      # end keys: both secants masked (dl *= inner)
    elif k == last:
        hl0 = hr0 = x[k] - x[k - 1]
        dl, dr = (y[k] - y[k - 1]) * 0.0, 0.0
    else:
        hl0, hr0 = x[k] - x[k - 1], x[k + 1] - x[k]
        dl, dr = (y[k] - y[k - 1]) * 1.0, (y[k + 1] - y[k]) * 1.0
    a, b = RATIO * hr0, RATIO * hl0
    hl = (hl0 if hl0 <= a else a) / HANDLE                      # all positive: no signed zeros to tell apart
    hr = (hr0 if hr0 <= b else b) / HANDLE
    t = 0.5 * (dl / hl0 + dr / hr0)
    lim_l, lim_r = abs(dl) / hl, abs(dr) / hr
    lim = lim_l if lim_l <= lim_r else lim_r
    at = abs(t)
    t = copysign(at if at <= lim else lim, t)
    t *= 1.0 if (dl * dr) > 0 else 0.0              # extremum, a flat side or an end key: horizontal handles
    return t, hl, hr


def _coef(x, y, tan, j):
    """keys._coefs for key interval j (``tan``: a (slope, hl, hr) per key): (x0, h, y0, dy, A, B, C, Y1, Y2, Y3,
    live)."""
    x0, y0, y1 = x[j], y[j], y[j + 1]
    m0, _, a = tan[j]
    m1, b, _ = tan[j + 1]
    h = x[j + 1] - x0
    ca, cb = a / h, 1.0 - b / h
    ya, yb = y0 + m0 * a, y1 - m1 * b
    dy = y1 - y0
    live = (dy != 0) or (m0 != 0) or (m1 != 0)
    return (x0, h, y0, dy, 3 * ca, 3 * cb - 6 * ca, 1 + 3 * ca - 3 * cb,
            3 * (ya - y0), 3 * (y0 - 2 * ya + yb), dy + 3 * (ya - yb), live)


def _errors(coef, lo: int, hi: int, ys: list, ts: list):
    """keys._Curves.errors for the samples lo+1 .. hi-1 of one key interval: [(sample, error - tolerance)]."""
    x0, h, y0, dy, A, B, C, Y1, Y2, Y3, live = coef
    A2, C3 = B + B, C + C + C
    out = []
    for s in range(lo + 1, hi):
        r = (s - x0) / h                # s is a sample strictly inside the interval: 0 < r < 1, r is its own clip
        ysv, tsv = ys[s], ts[s]
        err = abs((y0 + dy * r) - ysv)
        if err <= tsv and live:
            u = r
            for _ in range(3):          # the Newton steps of keys._interp, clipped to [0, 1] after each
                dxu = (C3 * u + A2) * u + A
                u -= ((((C * u + B) * u + A) * u) - r) / (dxu if dxu > 1e-9 else 1e-9)
                if u < 0.0:
                    u = 0.0
                elif u > 1.0:
                    u = 1.0
            eb = abs((((Y3 * u + Y2) * u + Y1) * u + y0) - ysv)
            if eb > err:
                err = eb
        out.append((s, err - tsv))
    return out


def simplify_channel(y: list, mand: list, tolerance: float) -> list:
    """Sorted kept sample indices of one channel (``y`` rounded floats, n >= 3; ``mand`` bools): what
    keys.simplify_all keeps for that row."""
    n = len(y)
    keep = _significant(y, tolerance)
    for i in range(n):
        if mand[i] and not keep[i] and not (0 < i < n - 1 and y[i] == y[i - 1] and y[i] == y[i + 1]):
            keep[i] = True
    ts = [EXACT if mk else tolerance for mk in mand]
    idx = [i for i in range(n) if keep[i]]
    x = [float(i) for i in idx]
    ky = [y[i] for i in idx]
    tan = [_tangent(x, ky, k) for k in range(len(idx))]
    groups = [_errors(_coef(x, ky, tan, j), idx[j], idx[j + 1], y, ts) for j in range(len(idx) - 1)]
    for _ in range(MAX_ROUNDS):
        new = []
        for grp in groups:
            if grp:
                worst = max([e for _, e in grp])
                if worst > 0:
                    new.extend([s for s, e in grp if e > 0 and e >= worst])
        if not new:
            break
        old = dict(zip(idx, tan))
        idx = sorted(idx + new)
        x = [float(i) for i in idx]
        ky = [y[i] for i in idx]
        pos = {f: k for k, f in enumerate(idx)}
        last = len(idx) - 1
        # only the new keys and their neighbours can get another tangent (keys._changed compares them all)
        near = sorted({j for f in new for j in (pos[f] - 1, pos[f], pos[f] + 1) if 0 <= j <= last})
        tan = [old.get(f) for f in idx]
        moved_l, moved_r = set(), set()    # keys whose left / right interval's curve changed
        for k in near:
            tk = _tangent(x, ky, k)
            o = tan[k]
            if o is None or not (o[0] == tk[0] and o[1] == tk[1]):
                moved_l.add(k)
            if o is None or not (o[0] == tk[0] and o[2] == tk[2]):
                moved_r.add(k)
            tan[k] = tk
        changed = sorted({k for k in moved_r if k < last} | {k - 1 for k in moved_l if k > 0})
        groups = [_errors(_coef(x, ky, tan, j), idx[j], idx[j + 1], y, ts) for j in changed]
    else:  # did not converge: keep every offending frame
        idx = sorted(set(idx) | {s for grp in groups for s, e in grp if e > 0})
    return idx


def sample_errors(x0s, hs, y0s, y1s, m0s, m1s, hrs, hls, xs, ys, ts) -> list:
    """keys._Curves.errors on a few samples given per sample (lists: the interval's x0, h, end values, end
    slopes, handle lengths; the sample's x, y, tolerance): the error per sample. For the last rounds of the
    greedy loop, where a handful of samples is left and numpy's per-call cost is all there is."""
    out = []
    for x0, h, y0, y1, m0, m1, a, b, xv, yv, tv in zip(x0s, hs, y0s, y1s, m0s, m1s, hrs, hls, xs, ys, ts):
        dy = y1 - y0
        r = (xv - x0) / h
        err = abs((y0 + dy * r) - yv)
        if err <= tv and (dy != 0 or m0 != 0 or m1 != 0):
            ca, cb = a / h, 1.0 - b / h
            ya, yb = y0 + m0 * a, y1 - m1 * b
            A = 3 * ca
            B = 3 * cb - 6 * ca
            C = 1 + A - 3 * cb
            A2, C3 = B + B, C + C + C
            u = r
            for _ in range(3):
                dxu = (C3 * u + A2) * u + A
                u -= ((((C * u + B) * u + A) * u) - r) / (dxu if dxu > 1e-9 else 1e-9)
                if u < 0.0:
                    u = 0.0
                elif u > 1.0:
                    u = 1.0
            eb = abs((((dy + 3 * (ya - yb)) * u + 3 * (y0 - 2 * ya + yb)) * u + 3 * (ya - y0)) * u + y0 - yv)
            if eb > err:
                err = eb
        out.append(err)
    return out
