"""What the lip-sync report (coart/report.py) measures on the curves, for one line or many at once: the channels
sampled at integer frames as Blender draws them (curve.evaluate_frames, bit for bit keys.evaluate), and the
significant extrema of every channel with their hold widths.

Many lines at once because the batch reports every shot: the numpy work of all of them is then done in a few
calls instead of a few hundred small ones per line (issue 9.11); each line's numbers are the same as alone.
"""
from __future__ import annotations

import math
from itertools import chain
from typing import NamedTuple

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


class Block(NamedTuple):
    """Many lines sampled into one array: line l is rows starts[l] : starts[l] + counts[l]."""
    frames: np.ndarray     # (rows,) int: each row's frame
    values: np.ndarray     # (rows, C)
    starts: np.ndarray
    counts: np.ndarray

    def lines(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [(self.frames[s:s + n], self.values[s:s + n])
                for s, n in zip(self.starts.tolist(), self.counts.tolist())]


def _one_by_one(animation: dict):
    """sample() as the report always did it, channel by channel (for frame numbers too large to be exact)."""
    names = targets.channels()
    arr, start, sizes = _line_keys(animation)
    frames = np.arange(math.floor(arr[start, 0].min()), math.ceil(arr[start + sizes - 1, 0].max()) + 1)
    values = np.zeros((len(frames), len(names)))
    where = {name: k for k, name in enumerate(animation["channels"])}
    for j, name in enumerate(names):
        k = where.get(name)
        if k is not None:
            kx, ky = arr[start[k]:start[k] + sizes[k]].T
            values[:, j] = curve.evaluate(kx, ky, frames, "bezier")
    return frames, values


def sample_block(animations: list) -> Block | None:
    """The channels of all the lines at the integer frames of each line's range, in one Block (each value bit
    for bit what keys.evaluate gives the channel alone); None when a line's frame numbers are too large to be
    exact in float64 (sample_many then samples line by line). Raises what sampling them one by one would raise
    first."""
    names = targets.channels()
    got = _all_keys([an.get("channels") if isinstance(an, dict) else None for an in animations])
    if got is None:   # something to complain about (or an odd form): line by line, in order
        keyed = [_line_keys(an) for an in animations]
        arr = np.concatenate([ln[0] for ln in keyed])
        shift = np.cumsum([0] + [len(ln[0]) for ln in keyed[:-1]])
        start = np.concatenate([ln[1] + s for ln, s in zip(keyed, shift)])
        sizes = np.concatenate([ln[2] for ln in keyed])
    else:
        arr, start, sizes = got
    nch = np.array([len(an["channels"]) for an in animations])
    ch0 = np.concatenate(([0], np.cumsum(nch)[:-1]))
    f0 = [math.floor(v) for v in np.minimum.reduceat(arr[start, 0], ch0).tolist()]
    f1 = [math.ceil(v) for v in np.maximum.reduceat(arr[start + sizes - 1, 0], ch0).tolist()]
    if max(max(map(abs, f0)), max(map(abs, f1))) >= EXACT_FRAMES:
        return None
    counts = np.array(f1) - np.array(f0) + 1
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    total, C = int(counts.sum()), len(names)
    frames = np.repeat(np.array(f0) - starts, counts) + np.arange(total)
    values = np.zeros((total, C))
    rows, dest, first, count = [], [], [], []
    one = (sizes == 1).tolist()
    for an, c0, s, n, lo in zip(animations, ch0.tolist(), starts.tolist(), counts.tolist(), f0):
        where = {name: c0 + k for k, name in enumerate(an["channels"])}
        for j, name in enumerate(names):
            k = where.get(name)
            if k is None:
                continue
            if one[k]:
                values[s:s + n, j] = arr[start[k], 1]
            else:
                rows.append(k)
                dest.append(s * C + j)
                first.append(lo)
                count.append(n)
    if rows:
        st, sz, count = start[rows], sizes[rows], np.array(count)
        idx = np.repeat(st - np.concatenate(([0], np.cumsum(sz)[:-1])), sz) + np.arange(sz.sum())
        flat = curve.evaluate_frames(arr[idx, 0], arr[idx, 1], sz, np.array(first), count)
        # curve c's samples go down its column: flat index (row) * C + column
        pos = np.arange(len(flat)) - np.repeat(np.concatenate(([0], np.cumsum(count)[:-1])), count)
        values.reshape(-1)[np.repeat(np.array(dest), count) + pos * C] = flat
    return Block(frames, values, starts, counts)


def sample_many(animations: list) -> list[tuple[np.ndarray, np.ndarray]]:
    """[(frames, values (n, C))] of each animation: its channels at the integer frames of its range (each value
    bit for bit what keys.evaluate gives the channel alone). Raises what sampling them one by one would raise
    first."""
    if not animations:
        return []
    block = sample_block(animations)
    return block.lines() if block is not None else [_one_by_one(an) for an in animations]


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


def holds_block(block: Block, swings: list[float]) -> list[list[tuple[float, str, int]]]:
    """For each line of ``block`` (its zig-zag hysteresis in ``swings``): [(hold width in frames, channel,
    frame)] of the significant extrema of every channel, channel by channel in order. A channel none of whose
    values (after the first) is ``swing`` from its first has none (the zig-zag never gets a direction): skipped.
    A width is a Python float (the report makes the one it rounds a numpy.float64 again), or an int when both
    its ends are whole frames."""
    names = targets.channels()
    V, starts, counts = block.values, block.starts, block.counts
    total = len(V)
    if not len(counts):
        return []
    # per line and channel the first row at least swing from the line's first row (elementwise as line by line)
    away = np.abs(V - np.repeat(V[starts], counts, axis=0)) >= np.repeat(np.asarray(swings, float), counts)[:, None]
    away[starts] = False
    row = np.arange(total) - np.repeat(starts, counts)
    first = np.minimum.reduceat(np.where(away, row[:, None], total), starts, axis=0)
    cols = V.T.tolist()
    a, k, b, base, chan, frame0, per_line = [], [], [], [], [], [], []
    f_start = block.frames[starts].tolist() if total else []
    for s, n, swing, fl, f_s in zip(starts.tolist(), counts.tolist(), swings, first.tolist(), f_start):
        before = len(k)
        for j, fj in enumerate(fl):
            if fj >= total:
                continue
            piv = _pivots(cols[j][s:s + n], swing, fj)
            if len(piv) >= 3:
                b0, m = j * total + s, len(piv) - 2
                a += [b0 + p for p in piv[:-2]]
                k += [b0 + p for p in piv[1:-1]]
                b += [b0 + p for p in piv[2:]]
                base += [b0] * m
                chan += [names[j]] * m
                frame0 += [f_s - b0] * m
        per_line.append(len(k) - before)
    if not k:
        return [[] for _ in per_line]
    a, k, b = np.array(a), np.array(k), np.array(b)
    width, whole = _widths(V.T.ravel(), a, k, b, np.array(base))
    at = (k + np.array(frame0)).tolist()
    span = (b - a).tolist()
    every = [(sp if wh else w, name, f) for w, wh, sp, name, f in zip(width.tolist(), whole.tolist(), span, chan, at)]
    out, o = [], 0
    for m in per_line:
        out.append(every[o:o + m])
        o += m
    return out


def stacked(lines: list) -> Block:
    """The Block of lines given as [(frames (consecutive ints), values (n, C))]."""
    counts = np.array([len(V) for _, V in lines], dtype=np.int64)
    return Block(np.concatenate([np.asarray(f) for f, _ in lines]), np.concatenate([V for _, V in lines]),
                 np.concatenate(([0], np.cumsum(counts)[:-1])).astype(np.int64), counts)


def holds_many(lines: list) -> list[list[tuple[float, str, int]]]:
    """holds_block of lines given as [(frames (consecutive ints), values (n, C), swing)]."""
    if not lines:
        return []
    return holds_block(stacked([(f, V) for f, V, _ in lines]), [sw for _, _, sw in lines])


def channel_holds(V: np.ndarray, names, frames: np.ndarray, swing: float) -> list[tuple[float, str, int]]:
    """holds_many of one line (``names``: targets.channels(), the columns of V)."""
    assert tuple(names) == targets.channels()
    return holds_many([(frames, V, swing)])[0]
