"""Dynamic time warping with memory linear in length.

``banded`` runs the DP row by row over a per-row column window [lo, hi); the horizontal step inside a row is
vectorised with a running minimum (D[j] = S[j] + min_{k<=j}(A[k] - S[k]), S = prefix sum of the row's costs).
``multiscale`` halves both sequences down to a small size, aligns there fully, and refines the path level by
level inside a band of ``radius`` frames around the projected coarse path (FastDTW-style).
"""
from __future__ import annotations

import numpy as np

DIAG, UP, LEFT = 0, 1, 2


def _row_costs(X: np.ndarray, Y: np.ndarray, lo: np.ndarray, width: int, i0: int, i1: int) -> np.ndarray:
    idx = np.minimum(lo[i0:i1, None] + np.arange(width)[None, :], len(Y) - 1)
    diff = Y[idx] - X[i0:i1, None, :]
    return np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))


def banded(X: np.ndarray, Y: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Path (rows, cols) and the local cost along it, restricted to columns lo[i] <= j < hi[i]."""
    N = len(X)
    lo = np.asarray(lo, np.int64)
    hi = np.asarray(hi, np.int64)
    width = int((hi - lo).max())
    back = np.zeros((N, width), np.uint8)
    block = max(1, 2_000_000 // max(1, width * X.shape[1]))
    costs = None
    prev = None
    inf = np.inf
    for i in range(N):
        if i % block == 0:
            costs = _row_costs(X, Y, lo, width, i, min(N, i + block))
        a, b = int(lo[i]), int(hi[i])
        c = costs[i % block, : b - a].astype(np.float64)
        S = np.cumsum(c)
        if prev is None:
            A = np.full(b - a, inf)
            if a == 0:
                A[0] = c[0]
            choice = np.zeros(b - a, np.uint8)
        else:
            pa, pb = int(lo[i - 1]), int(hi[i - 1])
            ext = np.full(b - a + 1, inf)        # D[i-1, a-1 .. b-1]
            s, e = max(a - 1, pa), min(b, pb)
            if e > s:
                ext[s - a + 1: e - a + 1] = prev[s - pa: e - pa]
            diag, up = ext[:-1], ext[1:]
            choice = (up < diag).astype(np.uint8)
            A = c + np.minimum(diag, up)
        T = A - S
        M = np.minimum.accumulate(T)
        D = S + M
        choice[M < T] = LEFT
        back[i, : b - a] = choice
        prev = D
    # backtrack from the last cell
    i, j = N - 1, int(hi[-1]) - 1
    if j != len(Y) - 1 or not np.isfinite(prev[j - int(lo[-1])]):
        raise ValueError("band does not reach the end")
    rows, cols = [], []
    while True:
        rows.append(i)
        cols.append(j)
        if i == 0 and j == 0:
            break
        step = back[i, j - int(lo[i])]
        if step == DIAG:
            i, j = i - 1, j - 1
        elif step == UP:
            i -= 1
        else:
            j -= 1
        if i < 0 or j < 0:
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


def multiscale(X: np.ndarray, Y: np.ndarray, radius: int = 12, min_size: int = 400):
    """Path (rows, cols) and local costs aligning X to Y, memory O((N + M) * radius)."""
    if min(len(X), len(Y)) <= min_size:
        return full(X, Y)
    r, c, _ = multiscale(_halve(X), _halve(Y), radius, min_size)
    lo, hi = band_from_path(r, c, len(X), len(Y), radius)
    return banded(X, Y, lo, hi)
