"""Pass 3 for many lines at once: dominance.blend's channel values of a batch of dialogue lines in one set of numpy
calls (issue 9.11), for lines whose class weights are not wanted (frames="none").

    blend_many(lines, controls=, target_of=) == [dominance.blend(segs, ctx=ctx, ...)[0] for segs, ctx in lines]

Why the floats are the same: every step of dominance.blend is elementwise per (segment, frame) pair or a sum per
(frame, channel) bin, and the lines get disjoint rows of one (frames, C) array, so a bin only ever sums pairs of
its own line, in the same order (segment, then frame), from 0.0 as blend's one chunk does (a line of more than
dominance.CHUNK segments is blended on its own). Channels whose parameters agree for every unit of the batch share
a dominance column: a finer grouping than a line's own, which computes each channel's column from the same
parameters. Times, windows and frame rows use each line's own fps, start and first frame, in blend's order of
operations. tests/core/test_coart_manykeys.py compares the planned lines with and without the batch.
"""
from __future__ import annotations

import numpy as np

from . import dominance
from .dominance import CHUNK, EPS, FUSED

PAIRS = 1 << 14   # (segment, frame) pairs per batch, about (bounds the temporaries, keeps them in cache)


def blend_many(lines, *, controls, target_of) -> list:
    """The (frames, C) values of each (segments, FrameContext) of ``lines`` (new arrays, blend's ``values``)."""
    out: list = [None] * len(lines)
    batch, size = [], 0
    for i, (segs, ctx) in enumerate(lines):
        if len(segs) > CHUNK:
            out[i] = dominance.blend(segs, ctx=ctx, controls=controls, target_of=target_of)[0]
            continue
        batch.append(i)
        size += len(segs) * 24
        if size >= PAIRS:
            _blend(lines, batch, out, controls, target_of)
            batch, size = [], 0
    if batch:
        _blend(lines, batch, out, controls, target_of)
    return out


def _blend(lines, batch: list, out: list, controls, target_of) -> None:
    segs = [s for i in batch for s in lines[i][0]]
    n_seg = np.array([len(lines[i][0]) for i in batch])
    ctxs = [lines[i][1] for i in batch]
    n_fs = np.array([c.count for c in ctxs])
    rows0 = np.cumsum(n_fs) - n_fs                              # each line's first row in the batch's arrays
    code, T, P, alpha, th_b, th_a, cexp = dominance.unit_tables(segs, controls, target_of)
    n_c = T.shape[1]
    if not bool(np.all(cexp == 1.0)):   # blend's d ** c: not batched (dominance.tsv has c = 1 throughout)
        for i in batch:
            out[i] = dominance.blend(lines[i][0], ctx=lines[i][1], controls=controls, target_of=target_of)[0]
        return
    # per segment: its line's fps, start frame, first frame and frame count (blend's scalars)
    fps = np.repeat(np.array([c.fps for c in ctxs]), n_seg)
    s0 = np.repeat(np.array([c.start_frame for c in ctxs], dtype=float), n_seg)
    f0 = np.repeat(np.array([c.first_frame for c in ctxs], dtype=float), n_seg)
    n_f = np.repeat(n_fs, n_seg)
    base = np.repeat(rows0, n_seg)
    t_f = np.concatenate([c.times for c in ctxs])
    core_lo, core_hi, lo, hi = dominance.windows(segs, code, th_b, th_a, cexp, fps, s0, f0, n_f)
    uniq, grp, rep = dominance.channel_groups(P)
    alpha, th_b, th_a = alpha[:, rep], th_b[:, rep], th_a[:, rep]
    total = int(n_fs.sum())
    counts = np.maximum(hi - lo, 0)
    seg = np.repeat(np.arange(len(segs)), counts)
    offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    fi = lo[seg] + offs + base[seg]                             # the pair's row in the batch's arrays
    t = t_f[fi]
    u = code[seg]
    before = t < core_lo[seg]
    d = np.where(before, core_lo[seg] - t, np.maximum(t - core_hi[seg], 0.0))[:, None]
    theta = np.where(before[:, None], th_b[u], th_a[u])
    D = alpha[u] * np.maximum(np.exp(-theta * d) - EPS, 0.0)
    tg = T[u]
    n_g = len(uniq)
    if len(fi) * n_c <= FUSED:
        num = np.bincount((fi[:, None] * n_c + np.arange(n_c)).ravel(), weights=(D[:, grp] * tg).ravel(),
                          minlength=total * n_c).reshape(total, n_c)
        den_g = np.bincount((fi[:, None] * n_g + np.arange(n_g)).ravel(), weights=D.ravel(),
                            minlength=total * n_g).reshape(total, n_g)
    else:
        num = np.empty((total, n_c))
        den_g = np.empty((total, n_g))
        for j in range(n_c):
            num[:, j] = np.bincount(fi, weights=D[:, grp[j]] * tg[:, j], minlength=total)
        for g in range(n_g):
            den_g[:, g] = np.bincount(fi, weights=D[:, g], minlength=total)
    num += 0.0   # blend adds its one chunk's sums to zeros: 0.0 + (-0.0) is 0.0
    np.maximum(den_g, 1e-300, out=den_g)
    num /= den_g[:, grp]
    for i, r0, n in zip(batch, rows0.tolist(), n_fs.tolist()):
        out[i] = num[r0:r0 + n]
