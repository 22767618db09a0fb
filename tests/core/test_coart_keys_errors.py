"""keys._Curves.errors_at computes the Bézier error only on the samples that need it (the line within tolerance,
a non-constant interval): the same floats as computing it on every sample and choosing (the code before)."""
from __future__ import annotations

import numpy as np
import pytest

from addon.core.coart import keys


def _reference(cv, keyed, t, sub, g):
    kx, ky, (m, hl, hr) = keyed
    xs, ys, ts = cv.xyt.take(sub, axis=1)
    i0 = t[g]
    i1 = i0 + 1
    x0, y0, y1, m0, m1 = kx[i0], ky[i0], ky[i1], m[i0], m[i1]
    h = kx[i1] - x0
    a, b = hr[i0], hl[i1]
    ca, cb = a / h, 1.0 - b / h
    ya, yb = y0 + m0 * a, y1 - m1 * b
    dy = y1 - y0
    live = (dy != 0) | (m0 != 0) | (m1 != 0)
    A = 3 * ca
    B = 3 * cb - 6 * ca
    C = 1 + A - 3 * cb
    Y1, Y2, Y3 = 3 * (ya - y0), 3 * (y0 - 2 * ya + yb), dy + 3 * (ya - yb)
    r = (xs - x0) / h
    u = r.copy()
    A2, C3 = B + B, C + C + C
    for _ in range(3):
        xu = ((C * u + B) * u + A) * u
        dxu = (C3 * u + A2) * u + A
        u -= (xu - r) / np.maximum(dxu, 1e-9)
        np.maximum(u, 0.0, out=u)
        np.minimum(u, 1.0, out=u)
    bez = ((Y3 * u + Y2) * u + Y1) * u + y0
    err = np.abs((y0 + dy * r) - ys)
    use = (err <= ts) & live
    return np.where(use, np.maximum(err, np.abs(bez - ys)), err), ts


@pytest.mark.parametrize("seed", range(12))
def test_errors_on_the_needed_samples_equal_errors_on_all(seed):
    rng = np.random.default_rng(seed)
    c, n = int(rng.integers(1, 6)), int(rng.integers(30, 120))
    y = np.round(np.clip(np.cumsum(rng.normal(0, 0.05, (c, n)), axis=1), 0, 1), keys.DECIMALS)
    y[:, n // 3:n // 2] = 0.0                                        # flat runs: constant intervals
    tol = np.where(rng.random((c, n)) < 0.1, keys.EXACT, 0.01)
    cv = keys._Curves(y, tol)
    keep = rng.random(c * n) < 0.15
    keep[::n] = keep[n - 1::n] = True
    idx = keep.nonzero()[0]
    keyed = cv.tangents(idx)
    t, sub, g = cv.samples(idx, np.arange(len(idx) - 1))
    assert len(sub) > keys.FEW
    got, want = cv.errors_at(keyed, t, sub, g), _reference(cv, keyed, t, sub, g)
    assert got[0].tobytes() == want[0].tobytes() and got[1].tobytes() == want[1].tobytes()
