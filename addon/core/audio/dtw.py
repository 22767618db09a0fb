"""Dynamic time warping with memory linear in length.

``banded`` runs the DP row by row over a per-row column window [lo, hi); the horizontal step inside a row is
vectorised with a running minimum (D[j] = S[j] + min_{k<=j}(A[k] - S[k]), S = prefix sum of the row's costs).
``multiscale`` halves both sequences down to a small size, aligns there fully, and refines the path level by
level inside a band of ``radius`` frames around the projected coarse path (FastDTW-style).
"""
from __future__ import annotations

import numpy as np

DIAG, UP, LEFT = 0, 1, 2


def _row_costs(X: np.ndarray, Y: np.ndarray, lo: np.ndarray, width: int, i0: int, i1: int,
               sub: int = 128) -> np.ndarray:
    """Euclidean distances of rows i0..i1 of X to Y[lo[i] : lo[i] + width] (clipped at the end of Y).
    Per sub-block of rows, one matrix product against the window of Y the block's bands span
    (|x|^2 + |y|^2 - 2 x.y), then the band cells are picked out: a BLAS call instead of a gather of
    (rows, width, dims) differences."""
    out = np.empty((i1 - i0, width), np.float32)
    sq_x = np.einsum("ij,ij->i", X[i0:i1], X[i0:i1])
    for a in range(i0, i1, sub):
        b = min(i1, a + sub)
        w0 = int(lo[a])
        w1 = min(len(Y), int(lo[b - 1]) + width)
        Yw = Y[w0:w1]
        prod = X[a:b] @ Yw.T                                   # (rows, window)
        idx = np.minimum(lo[a:b, None] + np.arange(width)[None, :], len(Y) - 1) - w0
        idx = np.minimum(idx, len(Yw) - 1)
        sq_y = np.einsum("ij,ij->i", Yw, Yw)
        flat = idx + (np.arange(b - a) * prod.shape[1])[:, None]       # take_along_axis, without its overhead
        d2 = sq_x[a - i0:b - i0, None] + sq_y[idx] - 2.0 * prod.ravel().take(flat)
        np.sqrt(np.maximum(d2, 0.0), out=out[a - i0:b - i0])
    return out


BIG = 1e10          # cost outside a row's band: large but finite, so running sums never meet inf - inf


BLOCK_ROWS = 128    # rows per block: each block is held at its own widest row (a band is wide only in places)


def banded(X: np.ndarray, Y: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Path (rows, cols) and the local cost along it, restricted to columns lo[i] <= j < hi[i] (lo, hi
    non-decreasing). Every row of a block of BLOCK_ROWS is held at the block's full width Wb, starting at its own
    lo: the previous row is read through one shifted slice, so a row costs a fixed handful of numpy calls."""
    N = len(X)
    lo = np.asarray(lo, np.int64)
    hi = np.asarray(hi, np.int64)
    width = hi - lo
    W = int(width.max())
    inf = np.inf
    P = np.full(2 * W + 2, inf)          # P[1:Wb+1] = previous row, P[0] and the tail: outside it
    # the loop is per-call overhead bound: views of P for every shift made once per width, outputs passed
    # positionally, the row sums in float64 up front (the adds would cast them anyway: same values)
    views: dict[int, tuple] = {}
    shift = np.minimum(np.diff(lo, prepend=lo[0]), W).tolist()
    minimum, less, add, acc = np.minimum, np.less, np.add, np.minimum.accumulate
    # per cell, one byte: 2 = came from the left, 1 = from above, 0 = diagonal; row i starts at off[i]
    codes: list[bytes] = []
    off: list[int] = []
    pos, w_prev = 0, W
    for b0 in range(0, N, BLOCK_ROWS):
        b1 = min(N, b0 + BLOCK_ROWS)
        Wb = int(width[b0:b1].max())
        if Wb not in views:
            views[Wb] = ([P[d:d + Wb] for d in range(W + 1)], [P[d + 1:d + 1 + Wb] for d in range(W + 1)],
                         P[1:Wb + 1], np.empty(Wb), np.empty(Wb), np.empty(Wb))
        diag_v, up_v, row, T, M, m = views[Wb]
        P[w_prev + 1:] = inf             # what a wider block left past the previous row's width
        w_prev = Wb
        from_up = np.zeros((b1 - b0, Wb), bool)
        from_left = np.zeros((b1 - b0, Wb), bool)
        C = _row_costs(X, Y, lo, Wb, b0, b1)
        C[np.arange(Wb)[None, :] >= width[b0:b1, None]] = BIG
        S_blk = np.cumsum(C, axis=1)
        CS = (C - S_blk).astype(np.float64)   # D[j] = S[j] + min_k<=j (c[k] - S[k] + m[k]), m = min(diag, up)
        S_blk = S_blk.astype(np.float64)
        if b0 == 0:
            m[:] = inf
            if lo[0] == 0:
                m[0] = 0.0
        else:                            # the first row reads the previous block's last row, at its width
            d = shift[b0]
            minimum(diag_v[d], up_v[d], out=m)
            less(up_v[d], diag_v[d], from_up[0])
        add(CS[0], m, T)
        acc(T, 0, None, M)
        less(M, T, from_left[0])
        P[1:] = inf                      # nothing past this block's width from here on
        add(S_blk[0], M, row)
        for i, cs, s_row, fu, fl in zip(range(b0 + 1, b1), CS[1:], S_blk[1:], from_up[1:], from_left[1:]):
            d = shift[i]
            diag, up = diag_v[d], up_v[d]
            minimum(diag, up, out=m)
            less(up, diag, fu)
            add(cs, m, T)
            acc(T, 0, None, M)
            less(M, T, fl)
            add(s_row, M, row)
        codes.append(np.where(from_left, np.uint8(2), from_up.view(np.uint8)).tobytes())
        off += range(pos, pos + (b1 - b0) * Wb, Wb)
        pos += (b1 - b0) * Wb
    code = b"".join(codes)
    # backtrack from the last cell
    i, j = N - 1, int(hi[-1]) - 1
    if j != len(Y) - 1 or not P[1 + j - int(lo[-1])] < BIG:
        raise ValueError("band does not reach the end")
    lo_l = lo.tolist()
    wid = width.tolist()
    rows, cols = [], []
    while True:
        rows.append(i)
        cols.append(j)
        if i == 0 and j == 0:
            break
        c = code[off[i] + j - lo_l[i]]
        if c == 2:
            j -= 1
        elif c:
            i -= 1
        else:
            i, j = i - 1, j - 1
        if i < 0 or j < 0 or j < lo_l[i] or j - lo_l[i] >= wid[i]:
            raise ValueError("path left the band")
    rows = np.array(rows[::-1], np.int64)
    cols = np.array(cols[::-1], np.int64)
    diff = X[rows] - Y[cols]
    return rows, cols, np.sqrt(np.einsum("ij,ij->i", diff, diff))


def full(X: np.ndarray, Y: np.ndarray):
    N, M = len(X), len(Y)
    return banded(X, Y, np.zeros(N, np.int64), np.full(N, M, np.int64))


def _halve(Z: np.ndarray) -> np.ndarray:
    n = len(Z) // 2 * 2
    h = (Z[:n:2] + Z[1:n:2]) * 0.5
    if len(Z) % 2:
        h = np.concatenate((h, Z[-1:]))
    return h


def band_from_path(rows: np.ndarray, cols: np.ndarray, N: int, M: int, radius: int, scale: int = 2):
    """Per-row window at the finer level around a coarse path (each coarse cell covers scale x scale cells)."""
    lo = np.full(N, M, np.int64)
    hi = np.zeros(N, np.int64)
    for d in range(scale):
        r = np.minimum(rows * scale + d, N - 1)
        np.minimum.at(lo, r, cols * scale)
        np.maximum.at(hi, r, np.minimum(cols * scale + scale, M))
    lo = np.minimum.accumulate(lo[::-1])[::-1]      # make monotone (rows a coarse path skipped)
    hi = np.maximum.accumulate(hi)
    idx = np.arange(N)
    lo = lo[np.maximum(idx - radius, 0)] - radius
    hi = hi[np.minimum(idx + radius, N - 1)] + radius
    lo = np.clip(lo, 0, M - 1)
    hi = np.clip(hi, 1, M)
    lo[0] = 0
    hi[-1] = M
    return lo, np.maximum(hi, lo + 1)


MIN_SIZE = 400


def multiscale(X: np.ndarray, Y: np.ndarray, radius: int = 12, min_size: int = MIN_SIZE):
    """Path (rows, cols) and local costs aligning X to Y, memory O((N + M) * radius)."""
    if min(len(X), len(Y)) <= min_size:
        return full(X, Y)
    r, c, _ = multiscale(_halve(X), _halve(Y), radius, min_size)
    lo, hi = band_from_path(r, c, len(X), len(Y), radius)
    return banded(X, Y, lo, hi)
