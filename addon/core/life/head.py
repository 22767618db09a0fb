"""Head motion that follows the prosody: the head rises with the pitch (Head_Pitch goes negative: chin up), tilts
with the loudness (Head_Roll), and drifts slowly from side to side (Head_Yaw, seeded); all through a zero-phase
inertia filter and back to rest in long silences. Radians, as Blender rotations of a head looking along -Y:
pitch about X (+ = chin down, a nod), yaw about Z (+ = turns to the character's left, +X), roll about Y.

``curves_many`` computes many lines' curves at once (life_many): the filter then runs over all their series
together, one numpy step per sample index, with the same IEEE double operations per element as the scalar loop."""
from __future__ import annotations

import numpy as np

from .fastnp import clip as _clip
from .params import params
from .prosody import Prosody

MANY = 16          # series from which the filter runs as numpy columns (below, Python floats are faster)
CELLS = 1 << 19    # samples (longest series x series) of one batch of columns: 4 MB


def _alpha(dt: float, tau: float):
    return 1.0 - np.exp(-dt / max(tau, 1e-6))


def smooth(x: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """Forward-backward first-order low-pass (no lag)."""
    return smooth_many([x], [_alpha(dt, tau)])[0]


def _smooth_floats(x: list, a: float) -> list:
    # the same IEEE double operations in Python floats (indexing numpy scalars was ~5x slower)
    acc = x[0]
    out = []
    put = out.append
    for v in x:
        acc += a * (v - acc)
        put(acc)
    back = []
    put = back.append
    for v in reversed(out):
        acc += a * (v - acc)
        put(acc)
    back.reverse()
    return back


def _smooth_columns(xs: list, alphas: list) -> list:
    """The filter of many float64 series at once: the series as columns sorted by length (longest first), so the
    series still running at sample k are a prefix of the columns; each step is the scalar loop's step on them."""
    n = np.array([len(x) for x in xs])
    order = np.argsort(-n, kind="stable")
    ns = n[order]
    w_at = np.searchsorted(-ns, -np.arange(ns[0]), side="left").tolist()   # series longer than k, per k
    y = np.zeros((int(ns[0]), len(xs)))
    for c, j in enumerate(order.tolist()):
        y[:n[j], c] = xs[j]
    a = np.array([float(alphas[j]) for j in order.tolist()])
    acc = y[0].copy()
    for k, w in enumerate(w_at):
        run = acc[:w]
        run += a[:w] * (y[k, :w] - run)
        y[k, :w] = run
    for k in range(len(w_at) - 1, -1, -1):
        w = w_at[k]
        run = acc[:w]
        run += a[:w] * (y[k, :w] - run)
        y[k, :w] = run
    out = [None] * len(xs)
    for c, j in enumerate(order.tolist()):
        out[j] = y[:n[j], c].copy()
    return out


def smooth_many(xs: list, alphas: list) -> list:
    """[smooth(x) for x in xs] with each series' filter coefficient a = 1 - exp(-dt / tau), bit for bit.
    Float64 series go as numpy columns in batches of similar length (longest first) of at most CELLS samples
    (bounded memory: one long line among thousands of short ones does not pad them all to its length); a batch
    that would hold fewer than MANY series runs in Python floats."""
    out = list(xs)
    cols = []
    for j, x in enumerate(xs):
        if len(x) and x.dtype != np.float64:
            out[j] = _smooth_array(x, alphas[j])
        elif len(x):
            cols.append(j)
    cols.sort(key=lambda j: -len(xs[j]))
    k = 0
    while k < len(cols):
        width = CELLS // len(xs[cols[k]])
        batch = cols[k:k + width]
        if len(batch) >= MANY:
            for j, y in zip(batch, _smooth_columns([xs[j] for j in batch], [alphas[j] for j in batch])):
                out[j] = y
            k += len(batch)
        else:
            j = cols[k]
            out[j] = np.array(_smooth_floats(xs[j].tolist(), float(alphas[j])))
            k += 1
    return out


def _smooth_array(x: np.ndarray, a) -> np.ndarray:
    y = np.empty_like(x)
    acc = x[0]
    for k in range(len(x)):
        acc += a * (x[k] - acc)
        y[k] = acc
    acc = y[-1]
    for k in range(len(x) - 1, -1, -1):
        acc += a * (y[k] - acc)
        y[k] = acc
    return y


def _z(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    xm = x[mask]
    k = len(xm)
    if k < 2:
        return np.zeros_like(x)
    # np.mean and np.std of xm, by their own steps (a pairwise sum, divided by the count), ~4x faster
    m = np.add.reduce(xm) / k
    d = xm - m
    sd = np.sqrt(np.add.reduce(d * d) / k)
    return (x - m) / (sd if sd > 1e-6 else 1.0)


def curves(pro: Prosody, times: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    return curves_many([(pro, times, rng)])[0]


def curves_many(items: list) -> list[dict[str, np.ndarray]]:
    """[curves(pro, times, rng) for pro, times, rng in items]."""
    p = params()
    tau = p["head_smooth"]
    dts, speaking = [], []
    for pro, _, _ in items:
        dts.append(float(pro.times[1] - pro.times[0]) if len(pro.times) > 1 else 0.01)
        speaking.append(pro.energy_db > (np.max(pro.energy_db) - 30.0) if len(pro.energy_db) else np.zeros(0, bool))
    # "speaking" with the short gaps between words closed: the head stays up through a word boundary
    held = smooth_many([s.astype(float) for s in speaking], [_alpha(dt, 0.25) for dt in dts])
    series, alphas, act = [], [], []
    for (pro, _, _), dt, sp, h in zip(items, dts, speaking, held):
        active = h > 0.2
        voiced = pro.voiced
        pitch = _clip(_z(pro.pitch_filled(), voiced) if voiced.any() else np.zeros(len(pro.times)), -2.5, 2.5)
        loud = _clip(_z(pro.energy_db, sp), -2.5, 2.5)
        series += [active.astype(float), pitch * active, loud * active]
        alphas += [_alpha(dt, 0.3), _alpha(dt, tau), _alpha(dt, 2 * tau)]
    sm = smooth_many(series, alphas)
    lim = p["head_limit"]
    out = []
    for k, (pro, times, rng) in enumerate(items):
        env, sp, sl = sm[3 * k:3 * k + 3]
        # ease in from rest at the line's start and back to rest at its end (no pop between lines)
        span = pro.times[-1] if len(pro.times) else 0.0
        env = env * _clip(pro.times / 0.4, 0, 1) * _clip((span - pro.times) / 0.4, 0, 1)
        hp = -sp * env * p["head_pitch"]   # higher pitch: chin up
        hr = sl * env * p["head_roll"]
        # yaw: two slow sinusoids with seeded phases and rates around head_yaw_hz
        f1, f2 = p["head_yaw_hz"] * rng.uniform(0.7, 1.3, size=2) * np.array([1.0, 2.1])
        ph1, ph2 = rng.uniform(0, 2 * np.pi, size=2)
        yaw = p["head_yaw"] * (0.75 * np.sin(2 * np.pi * f1 * pro.times + ph1)
                               + 0.25 * np.sin(2 * np.pi * f2 * pro.times + ph2))
        hy = yaw * env
        out.append({name: _clip(np.interp(times, pro.times, y, left=0.0, right=0.0), -lim, lim)
                    for name, y in (("Head_Pitch", hp), ("Head_Yaw", hy), ("Head_Roll", hr))})
    return out
