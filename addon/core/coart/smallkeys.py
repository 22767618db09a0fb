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

from bisect import bisect_left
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


def _tangent(idx: list, y: list, n: int, k: int):
    """keys._tangents at key k (``idx``: sorted key positions in the flat series of curves of n samples, ``y``
    its values): (slope, left x-length, right x-length). It depends on keys k-1, k and k+1 only; x differences
    inside a curve are differences of positions (whole numbers, exact as floats)."""
    p = idx[k]
    f = p % n
    if f == 0:                                  # a curve's first key mirrors its one neighbour
        q = idx[k + 1]
        hl0 = hr0 = float(q - p)
        dl = (y[p] - y[idx[k - 1]]) * 0.0 if k else 0.0       # end keys: both secants masked (dl *= inner)
        dr = (y[q] - y[p]) * 0.0
    elif f == n - 1:                            # ... and its last
        o = idx[k - 1]
        hl0 = hr0 = float(p - o)
        dl = (y[p] - y[o]) * 0.0
        dr = (y[idx[k + 1]] - y[p]) * 0.0 if k + 1 < len(idx) else 0.0
    else:
        o, q = idx[k - 1], idx[k + 1]
        hl0, hr0 = float(p - o), float(q - p)
        dl, dr = (y[p] - y[o]) * 1.0, (y[q] - y[p]) * 1.0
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


def _errors(idx: list, tan: list, y: list, ts: list, j: int) -> list:
    """keys._Curves.errors (with keys._coefs) for the samples strictly inside key interval j:
    [(sample, error - tolerance)]."""
    p0, p1 = idx[j], idx[j + 1]
    y0, y1 = y[p0], y[p1]
    m0, _, a = tan[j]
    m1, b, _ = tan[j + 1]
    h = float(p1 - p0)
    ca, cb = a / h, 1.0 - b / h
    ya, yb = y0 + m0 * a, y1 - m1 * b
    dy = y1 - y0
    live = (dy != 0) or (m0 != 0) or (m1 != 0)
    A = 3 * ca
    B = 3 * cb - 6 * ca
    C = 1 + A - 3 * cb
    Y1, Y2, Y3 = 3 * (ya - y0), 3 * (y0 - 2 * ya + yb), dy + 3 * (ya - yb)
    A2, C3 = B + B, C + C + C
    out = []
    for s in range(p0 + 1, p1):
        r = (s - p0) / h                # a sample strictly inside the interval: 0 < r < 1, r is its own clip
        ysv, tsv = y[s], ts[s]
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


def rounds(y: list, ts: list, n: int, idx: list, tan: list, groups: list, left: int) -> list:
    """The greedy loop of keys.simplify_all, from a state it reached, to the end: ``y``/``ts`` the flat series
    (curves of n samples end to end) and tolerances, ``idx`` the sorted key positions and ``tan`` their
    (slope, hl, hr), ``groups`` the last evaluation ([(sample, excess)] per re-evaluated interval, in order),
    ``left`` the rounds left of MAX_ROUNDS. Returns the sorted key positions."""
    idx, tan = list(idx), list(tan)
    for _ in range(left):
        new = []
        for grp in groups:              # one new key per offending interval: its worst sample (ties: all)
            if grp:
                worst = max([e for _, e in grp])
                if worst > 0:
                    new.extend([s for s, e in grp if e > 0 and e >= worst])
        if not new:
            return idx
        for f in new:                   # in order: each lands after the ones before it
            k = bisect_left(idx, f)
            idx.insert(k, f)
            tan.insert(k, None)
        last = len(idx) - 1
        # only the new keys and their neighbours can get another tangent (keys._changed compares them all)
        near = sorted({j for f in new for k in (bisect_left(idx, f),) for j in (k - 1, k, k + 1) if 0 <= j <= last})
        moved_l, moved_r = set(), set()    # keys whose left / right interval's curve changed
        for k in near:
            tk = _tangent(idx, y, n, k)
            o = tan[k]
            if o is None or not (o[0] == tk[0] and o[1] == tk[1]):
                moved_l.add(k)
            if o is None or not (o[0] == tk[0] and o[2] == tk[2]):
                moved_r.add(k)
            tan[k] = tk
        changed = sorted({k for k in moved_r if k < last} | {k - 1 for k in moved_l if k > 0})
        # (no interval from one curve's last key to the next curve's first)
        groups = [_errors(idx, tan, y, ts, j) for j in changed if idx[j] % n != n - 1]
    # did not converge: keep every offending frame
    return sorted(set(idx) | {s for grp in groups for s, e in grp if e > 0})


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
    tan = [_tangent(idx, y, n, k) for k in range(len(idx))]
    groups = [_errors(idx, tan, y, ts, j) for j in range(len(idx) - 1)]
    return rounds(y, ts, n, idx, tan, groups, MAX_ROUNDS)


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
