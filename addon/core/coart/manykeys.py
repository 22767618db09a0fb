"""Pass 5 for many lines at once: the keys of a batch of dialogue lines in a few simplifications of all their
channels end to end (issue 9.11: 10,000 lines).

    many_channel_keys(jobs) == [keys.all_channel_keys(*job) for job in jobs]   (jobs: (frames, values, mandatory,
                                                                                tolerance) per line)

keys.simplify_all lays one line's channels end to end (curves of one length n); here the curves of many lines, of
different lengths, share one flat series, so a round of the greedy loop is one handful of numpy calls for the
whole batch rather than per line (a line's ~16 channels of ~60 frames are too small an array for numpy to pay
off). Nothing of a curve reaches into its neighbours: turning points, significance (windows clipped at the
curve's own ends, as keys.significant's edge padding) and flat runs are computed inside each curve, and the
greedy loop (keys._greedy, the same code) never joins a curve's last key to the next one's first; each curve
converges on its own (keys.py's docstring), so the keys are those of keys.all_channel_keys bit for bit.
A line that all_channel_keys answers some other way (short: smallkeys; a long lead-in: keys._lead_in; longer than
keys.BLOCK / C frames) is passed to it unchanged. tests/core/test_coart_manykeys.py compares both.
"""
from __future__ import annotations

import numpy as np

from . import keys
from .keys import DECIMALS, EXACT

POOL = 1 << 14   # samples (frames x channels) simplified in one call: arrays that stay in cache (bench_plan.py)


def many_channel_keys(jobs) -> list:
    """[keys.all_channel_keys(frames, values, mandatory, tolerance) for each job], the same lists."""
    out: list = [None] * len(jobs)
    pool, size = [], 0
    for i, (frames, values, mandatory, tolerance) in enumerate(jobs):
        values = np.asarray(values)
        mand = np.asarray(mandatory, bool)
        n, c = values.shape
        frames = np.asarray(frames)
        if n < 3 or n * c <= keys.SMALL or (c == 1 and n <= keys.SMALL_ONE) or n > keys.BLOCK // c or \
                keys._lead_in(frames, values, mand)[3] is not None:
            out[i] = keys.all_channel_keys(frames, values, mand, tolerance)
            continue
        y = np.round(np.asarray(values, float).T, DECIMALS)     # (c, n), as all_channel_keys rounds them
        pool.append((i, frames, y, mand.T, np.broadcast_to(np.asarray(tolerance, float), (c,))))
        size += n * c
        if size >= POOL:
            _run(pool, out)
            pool, size = [], 0
    if pool:
        _run(pool, out)
    return out


def _run(pool: list, out: list) -> None:
    """Simplify the channels of the pooled lines together and write each line's keys into ``out``."""
    top = 2 * 10 ** DECIMALS
    ys = np.concatenate([p[2].ravel() for p in pool])
    lens = np.concatenate([np.full(len(p[2]), p[2].shape[1]) for p in pool])
    ends = np.cumsum(lens)
    starts = ends - lens
    const = np.minimum.reduceat(ys == ys[np.repeat(starts, lens)], starts)   # flat channel: its two end keys
    keep = np.zeros(len(ys), dtype=bool)
    keep[starts[const]] = keep[ends[const] - 1] = True
    if not const.all():
        live = ~np.repeat(const, lens)
        mand = np.concatenate([p[3].ravel() for p in pool])
        tol = np.concatenate([p[4] for p in pool])
        keep[live] = _simplify_ragged(ys[live], mand[live], lens[~const], tol[~const])
    codes = np.rint(ys[keep] * 10.0 ** DECIMALS).astype(np.int64)
    if len(codes) and (codes.min() < 0 or codes.max() > top):   # a value outside the shared floats (keys.py)
        vals = keys.key_values(ys[keep], codes, np.repeat(np.arange(len(lens)), lens)[keep], len(lens), top)
    else:
        vals = map(keys.float_table(DECIMALS, top).__getitem__, codes.tolist())
    # every key of the pool at once: [frame, value] pairs in channel order, then cut per channel and line
    fr = np.concatenate([np.tile(np.asarray(p[1], float), len(p[2])) for p in pool])
    pairs = list(map(list, zip(fr[keep].tolist(), vals)))
    cut = np.add.reduceat(keep, starts).cumsum().tolist()
    r = 0
    prev = 0
    for i, _, y, *_ in pool:
        rows = []
        for e in cut[r:r + len(y)]:
            rows.append(pairs[prev:e])
            prev = e
        r += len(y)
        out[i] = rows


def _simplify_ragged(y: np.ndarray, mand: np.ndarray, lens: np.ndarray, tol_row: np.ndarray) -> np.ndarray:
    """keys.simplify_all's keep-mask, flat, for curves of lengths ``lens`` (each >= 3) laid end to end in ``y``
    (rounded), with mandatory samples ``mand`` and one tolerance per curve ``tol_row``."""
    total = len(y)
    ends = np.cumsum(lens)
    starts = ends - lens
    rs = np.repeat(starts, lens)               # per sample: its curve's first and last position
    re = np.repeat(ends - 1, lens)
    pos = np.arange(total)
    first, last = pos == rs, pos == re
    tol = np.repeat(tol_row, lens)
    # keys.turning_points, per curve: differences across two curves are never read (end samples are kept)
    keep = np.zeros(total, dtype=bool)
    d = np.sign(y[1:] - y[:-1])
    keep[1:-1] = d[:-1] != d[1:]
    keep |= first | last
    # keys.significant: running min/max over the w+1 samples ending / starting at each sample, clipped at the ends
    w = 3
    lo_l = hi_l = lo_r = hi_r = y
    for k in range(1, w + 1):
        a, b = y[np.maximum(pos - k, rs)], y[np.minimum(pos + k, re)]
        lo_l, hi_l = np.minimum(lo_l, a), np.maximum(hi_l, a)
        lo_r, hi_r = np.minimum(lo_r, b), np.maximum(hi_r, b)
    prom_max = np.minimum(y - lo_l, y - lo_r)
    prom_min = np.minimum(hi_l - y, hi_r - y)
    keep &= np.maximum(prom_max, prom_min) > tol
    keep |= first | last
    # mandatory samples not inside a flat run get a key (simplify_all)
    inside = np.zeros(total, dtype=bool)
    inside[1:-1] = (y[1:-1] == y[:-2]) & (y[1:-1] == y[2:])
    inside &= ~(first | last)
    keep |= mand & ~inside
    cv = keys._Curves.__new__(keys._Curves)
    cv.y, cv.tol = y, np.where(mand, EXACT, tol)
    cv.x = (pos - rs).astype(float)
    cv.xyt = np.stack([cv.x, cv.y, cv.tol])
    cv.last, cv.first = last, first
    idx = keys._greedy(cv, keep.nonzero()[0])
    out = np.zeros(total, dtype=bool)
    out[idx] = True
    return out
