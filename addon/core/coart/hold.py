"""Constraints pass, steps 4 and 6 — minimum hold on the per-frame curves: no shape shows for fewer than ``w`` frames.

A flat morphological opening then closing of every channel with a window of ``w`` frames (w = min_hold x fps,
rounded): a peak narrower than w frames is cut down to the level it keeps for w frames, a dip narrower than w is
filled up the same way. Monotone transitions (the designed in-betweens: a→u glides, ramps into a closure) are left
exactly as they are, and the filter only ever moves a value toward its neighbours, so it cannot overshoot. That is
"merge too-short segments rather than flicker", done on what the viewer sees. After it every peak and every dip has
a plateau of at least w frames, so its width at half height is at least w frames (coart/report.py measures that).
The constraints pass re-imposes closures and labiodental contacts afterwards; the segments pass has already made
them (and the vowels between them) at least w frames long where the timing allows.
"""
from __future__ import annotations

import math

import numpy as np

from .tuning import FRAME_EPS

WHOLE = 1 << 14  # frames up to which all channels are filtered at once (fewer calls); longer clips column by column


def frames_for(min_hold: float, fps: float) -> int:
    """Window of the filter in whole frames (1 = off): min_hold x fps rounded, halves down (2 frames at 23.976 to
    30 fps, 5 at 60), and at least 2 as soon as min_hold is more than two thirds of a frame. A plateau of w frames
    measures at least w - 0.45 frames at half height (the crossing on the steep side can lie just outside it), so
    it clears the report's flicker threshold of 0.75 w."""
    h = min_hold * fps
    if h <= 0.67:
        return 1
    return max(2, int(math.ceil(h - 0.5 - FRAME_EPS)))


def _filter(y: np.ndarray, w: int, op1, op2) -> np.ndarray:
    """op2 over w-frame windows of (op1 over w-frame windows): op1=min, op2=max is an opening, the reverse a
    closing. The clip's edges are padded with their own values (a shape that starts the clip is not cut)."""
    n, p = len(y), w - 1
    pad = np.concatenate([np.repeat(y[:1], p, axis=0), y, np.repeat(y[-1:], p, axis=0)])
    e = pad[:n + p].copy()
    for k in range(1, w):
        op1(e, pad[k:k + n + p], out=e)
    out = e[:n].copy()
    for k in range(1, w):
        op2(out, e[k:k + n], out=out)
    return out


def opening(y: np.ndarray, w: int) -> np.ndarray:
    return _filter(y, w, np.minimum, np.maximum)


def closing(y: np.ndarray, w: int) -> np.ndarray:
    return _filter(y, w, np.maximum, np.minimum)


def apply(values: np.ndarray, w: int) -> None:
    """Filter every channel of ``values`` (frames, C) in place."""
    if w <= 1 or len(values) < 2:
        return
    if len(values) <= WHOLE:
        values[:] = closing(opening(values, w), w)
        return
    for j in range(values.shape[1]):  # a channel at a time: the filter's padded copies stay one column long
        values[:, j] = closing(opening(values[:, j], w), w)


def settle(values: np.ndarray, w: int, fixed: np.ndarray) -> None:
    """Closing then opening of every channel, in place, only where ``fixed`` (frames, C) is False."""
    if w <= 1 or len(values) < 2:
        return
    if len(values) <= WHOLE:
        np.copyto(values, opening(closing(values, w), w), where=~fixed)
        return
    for j in range(values.shape[1]):
        col = values[:, j]
        np.copyto(col, opening(closing(col, w), w), where=~fixed[:, j])


# --- many lines at once (constraints.apply_many, issue 9.11): the same filters on the lines' rows stacked -------

class Stacked:
    """Lines' per-frame arrays stacked end to end (``ns``: frames per line, each >= 1), each padded with ``w - 1``
    copies of its own edge rows, so one run of the filter over the stack gives every line's rows as _filter gives
    them alone: a window of a line's rows only ever reaches its own padded block (min and max are exact, and taken
    in the same order), the blocks are cut out again by ``ext``."""

    def __init__(self, ns, w: int):
        ns = np.asarray(ns, dtype=np.int64)
        p = w - 1
        self.w, self.p = w, p
        off = np.cumsum(ns) - ns                    # each line's first row in the stack
        size = ns + 2 * p
        line = np.repeat(np.arange(len(ns)), size)
        local = np.arange(int(size.sum())) - np.repeat(np.cumsum(size) - size, size) - p
        self.idx = off[line] + np.minimum(np.maximum(local, 0), ns[line] - 1)   # padded block -> stacked row
        self.ext = np.arange(int(ns.sum())) + 2 * p * np.repeat(np.arange(len(ns)), ns)   # ... and back

    def _filter(self, y: np.ndarray, op1, op2) -> np.ndarray:
        pad = y[self.idx]
        n, p = len(pad) - 2 * self.p, self.p      # _filter over the whole padded stack
        e = pad[:n + p].copy()
        for k in range(1, self.w):
            op1(e, pad[k:k + n + p], out=e)
        out = e[:n].copy()
        for k in range(1, self.w):
            op2(out, e[k:k + n], out=out)
        return out[self.ext]

    def opening(self, y: np.ndarray) -> np.ndarray:
        return self._filter(y, np.minimum, np.maximum)

    def closing(self, y: np.ndarray) -> np.ndarray:
        return self._filter(y, np.maximum, np.minimum)
