"""What the lip-sync report (coart/report.py) measures on the curves, for one line or many at once: the channels
sampled at integer frames as Blender draws them (curve.evaluate_frames, bit for bit keys.evaluate), and the
significant extrema of every channel with their hold widths.

Many lines at once because the batch reports every shot: the numpy work of all of them is then done in a few
calls instead of a few hundred small ones per line (issue 9.11); each line's numbers are the same as alone.
"""
from __future__ import annotations

import math
from itertools import chain

import numpy as np

from ..errors import LafalInputError
from . import curve, targets

EXACT_FRAMES = 2.0 ** 52   # beyond this a frame number is not exact in float64: such a line samples as evaluate does


def _channels(animation: dict) -> dict:
    chans = animation.get("channels")
    if not isinstance(chans, dict) or not chans:
        raise LafalInputError("The animation has no \"channels\"; expected the JSON of animate.")
    return chans


def _checked_channel(name, kl) -> np.ndarray:
    try:
        arr = np.asarray(kl, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        raise LafalInputError(f"The channel {name} must be a list of [frame, value] pairs.") from None
    if len(arr) == 0 or not np.all(np.isfinite(arr)) or np.any(np.diff(arr[:, 0]) <= 0):
        raise LafalInputError(f"The channel {name} needs keys with increasing frames and finite values.")
    return arr


def _all_keys(chans_of_lines: list) -> tuple | None:
    """(keys (N, 2), first row of each channel, key count of each) of the channels of all the lines, in order,
    when every line's channels are a non-empty dict of non-empty lists of [frame, value] lists with increasing
    frames and finite values: their numbers converted in one np.array (each number as it converts in its
    channel's own array). None for anything else: then each line is taken channel by channel (_line_keys), which
    names the first bad one."""
    flat, sizes = [], []
    for chans in chans_of_lines:
        if not isinstance(chans, dict) or not chans:
            return None
        for kl in chans.values():
            if type(kl) is not list or not kl:
                return None
            flat += kl
            sizes.append(len(kl))
    if set(map(type, flat)) != {list} or set(map(len, flat)) != {2}:
        return None
    try:   # a flat list of the numbers: numpy converts it several times faster than the nested one
        arr = np.array(list(chain.from_iterable(flat)), dtype=float)
    except (TypeError, ValueError):
        return None
    if arr.shape != (2 * len(flat),) or not np.isfinite(arr).all():
        return None
    arr = arr.reshape(-1, 2)
    sizes = np.array(sizes)
    start = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    rising = np.diff(arr[:, 0]) > 0
    rising[start[1:] - 1] = True          # the step from one channel's last key to the next one's first
    return (arr, start, sizes) if rising.all() else None


def _line_keys(animation: dict) -> tuple:
    chans = _channels(animation)
    got = _all_keys([chans])
    if got is None:
        arrs = [_checked_channel(name, kl) for name, kl in chans.items()]
        sizes = np.array([len(a) for a in arrs])
        got = np.concatenate(arrs), np.concatenate(([0], np.cumsum(sizes)[:-1])), sizes
    return got


def sample_many(animations: list) -> list[tuple[np.ndarray, np.ndarray]]:
    """[(frames, values (n, C))] of each animation: its channels at the integer frames of its range (each value
    bit for bit what keys.evaluate gives the channel alone). Raises what sampling them one by one would raise
    first."""
    names = targets.channels()
    got = _all_keys([an.get("channels") if isinstance(an, dict) else None for an in animations])
    if got is None:   # something to complain about (or an odd form): line by line, in order
        lines = [_line_keys(an) for an in animations]
        arr = np.concatenate([ln[0] for ln in lines])
        shift = np.cumsum([0] + [len(ln[0]) for ln in lines[:-1]])
        start = np.concatenate([ln[1] + s for ln, s in zip(lines, shift)])
        sizes = np.concatenate([ln[2] for ln in lines])
    else:
        arr, start, sizes = got
    out, rows, first, count, parts = [], [], [], [], []
    c0 = 0
    for an in animations:
        chans = an["channels"]
        c1 = c0 + len(chans)
        st, sz = start[c0:c1], sizes[c0:c1]
        frames = np.arange(math.floor(arr[st, 0].min()), math.ceil(arr[st + sz - 1, 0].max()) + 1)
        values = np.zeros((len(frames), len(names)))
        where = {name: c0 + k for k, name in enumerate(chans)}
        cols = []
        exact = max(abs(int(frames[0])), abs(int(frames[-1]))) < EXACT_FRAMES
        for j, name in enumerate(names):
            k = where.get(name)
            if k is None:
                continue
            if sizes[k] == 1:
                values[:, j] = arr[start[k], 1]
            elif exact:
                cols.append(j)
                rows.append(k)
            else:
                kx, ky = arr[start[k]:start[k] + sizes[k]].T
                values[:, j] = curve.evaluate(kx, ky, frames, "bezier")
        first += [int(frames[0])] * len(cols)
        count += [len(frames)] * len(cols)
        parts.append((values, cols))
        out.append((frames, values))
        c0 = c1
    if rows:
        st, sz = start[rows], sizes[rows]
        idx = np.repeat(st - np.concatenate(([0], np.cumsum(sz)[:-1])), sz) + np.arange(sz.sum())
        flat = curve.evaluate_frames(arr[idx, 0], arr[idx, 1], sz, np.array(first), np.array(count))
        o = 0
        for values, cols in parts:
            if cols:
                n = len(values)
                values[:, cols] = flat[o:o + n * len(cols)].reshape(len(cols), n).T
                o += n * len(cols)
    return out


def sample(animation: dict):
    """(frames, values (n, C)) at integer frames over the animation's range (each value bit for bit what
    keys.evaluate gives the channel alone: curve.evaluate_frames)."""
    return sample_many([animation])[0]


def _pivots(y: list[float], swing: float, first: int) -> list[int]:
    """The alternating significant extrema (indices) of y: a zig-zag with hysteresis ``swing``, starting with 0.
    ``first``: the first index at least ``swing`` from y[0] (before it the zig-zag has no direction and records
    nothing). ``y`` is a list of Python floats: the same IEEE operations as on numpy scalars, several times
    faster."""
    piv = [0]
    ext, top = first, y[first]
    up = top > y[0]
    for i in range(first + 1, len(y)):
        v = y[i]
        if up:
            if v >= top:
                ext, top = i, v
            elif top - v >= swing:        # = abs(v - top): IEEE subtraction is exact up to the sign
                piv.append(ext)
                up, ext, top = False, i, v
        elif v <= top:
            ext, top = i, v
        elif v - top >= swing:
            piv.append(ext)
            up, ext, top = True, i, v
    return piv


def _segments(lo: np.ndarray, count: np.ndarray):
    """(segment of each element, index lo[s] + position) of consecutive index runs lo[s] .. lo[s] + count[s] - 1."""
    seg = np.repeat(np.arange(len(lo)), count)
    starts = np.concatenate(([0], np.cumsum(count)[:-1]))
    return seg, np.arange(len(seg)) - starts[seg] + lo[seg], starts


def _widths(Y: np.ndarray, a: np.ndarray, k: np.ndarray, b: np.ndarray, base: np.ndarray):
    """Hold width at each extremum k between its neighbouring extrema a < k < b (indices into Y): the width at
    half the smaller swing, its crossings interpolated. All the extrema at once, elementwise the same operations
    as walking out from k sample by sample (min/max/copysign of numpy scalars are numpy's): the left end is the
    last sample in [a, k) not beyond the half level, + 1 (a if there is none), the right end the first in (k, b],
    - 1 (b if none). (widths, True where both ends are whole frames a and b: the width is then the int b - a)."""
    ya, yk, yb = Y[a], Y[k], Y[b]
    prom = np.minimum(np.abs(yk - ya), np.abs(yk - yb))
    level = yk - np.copysign(prom / 2, yk - ya)
    sgn = np.where(yk > ya, 1.0, -1.0)
    seg, i, starts = _segments(a, k - a)
    left = np.maximum.reduceat(np.where(sgn[seg] * (Y[i] - level[seg]) > 0, a[seg], i + 1), starts)
    seg, i, starts = _segments(k + 1, b - k)
    right = np.minimum.reduceat(np.where(sgn[seg] * (Y[i] - level[seg]) > 0, b[seg], i - 1), starts)
    # interpolate the half-level crossings, at the index within the extremum's own channel (``base``: where its
    # channel starts in Y), as the width always was: fr - fl of larger numbers would round differently
    at_l, at_r = left - base, right - base
    fl = at_l - (sgn * (Y[left] - level)) / np.maximum(sgn * (Y[left] - Y[left - 1]), 1e-12)
    fl = np.where(left > a, fl, at_l)
    nxt = np.minimum(right + 1, len(Y) - 1)
    fr = at_r + (sgn * (Y[right] - level)) / np.maximum(sgn * (Y[right] - Y[nxt]), 1e-12)
    fr = np.where(right < b, fr, at_r)
    return fr - fl, (left == a) & (right == b)


def holds_many(lines: list) -> list[list[tuple[float, str, int]]]:
    """For each (frames, values (n, C), swing): [(hold width in frames, channel, frame)] of the significant
    extrema of every channel, channel by channel in order. A channel none of whose values is ``swing`` from its
    first has none (the zig-zag never gets a direction): skipped. A width is a Python float (the report makes
    the one it rounds a numpy.float64 again), or an int when both its ends are whole frames."""
    names = targets.channels()
    Ys, a, k, b, base, chan, frame0, per_line = [], [], [], [], [], [], [], []
    off = 0
    for frames, V, swing in lines:
        before = len(k)
        if len(V) >= 2:
            n = len(V)
            away = np.abs(V[1:] - V[0]) >= swing
            first = away.argmax(axis=0) + 1
            live = np.flatnonzero(away.any(axis=0)).tolist()
            cols = V[:, live].T
            Ys.append(cols.ravel())
            for c, (j, y) in enumerate(zip(live, cols.tolist())):
                piv = _pivots(y, swing, int(first[j]))
                if len(piv) >= 3:
                    b0, m = off + c * n, len(piv) - 2
                    a += [b0 + p for p in piv[:-2]]
                    k += [b0 + p for p in piv[1:-1]]
                    b += [b0 + p for p in piv[2:]]
                    base += [b0] * m
                    chan += [names[j]] * m
                    frame0 += [int(frames[0]) - b0] * m
            off += len(live) * n
        per_line.append(len(k) - before)
    if not k:
        return [[] for _ in lines]
    a, k, b = np.array(a), np.array(k), np.array(b)
    width, whole = _widths(np.concatenate(Ys), a, k, b, np.array(base))
    at = (k + np.array(frame0)).tolist()
    span = (b - a).tolist()
    every = [(sp if wh else w, name, f) for w, wh, sp, name, f in zip(width.tolist(), whole.tolist(), span, chan, at)]
    out, o = [], 0
    for m in per_line:
        out.append(every[o:o + m])
        o += m
    return out


def channel_holds(V: np.ndarray, names, frames: np.ndarray, swing: float) -> list[tuple[float, str, int]]:
    """holds_many of one line (``names``: targets.channels(), the columns of V)."""
    assert tuple(names) == targets.channels()
    return holds_many([(frames, V, swing)])[0]
