"""Pass 1, last step — minimum hold on the segments: no segment shorter than min_hold where time can be found.

A segment shorter than min_hold borrows the missing time from its nearest neighbours with time to spare (half from
each side where both have it), moving a p/b/m/f/v in between over whole (a "bibi" vowel takes its frames from the
rest before the first b, and the closures keep theirs). What is still a little short stays (the hold pass,
coart/hold.py, keeps its shape on screen for whole frames); what is shorter than MERGE x min_hold is merged into
the neighbour with the closer target (never a p/b/m/f/v or a rest, which must stay visible). p/b/m/f/v are
served first: they cannot merge. Up to three rounds: a merge can give a short p/b/m next to it the time it lacked.

The constants (MERGE, REACH, MAX_SHIFT) and tolerances are in coart/tuning.py. Segments are immutable; a round
works on _Slots (the segments by their position at the start of the round, where a merge joins two positions into
one segment) and builds the new list from them.
"""
from __future__ import annotations

import functools

import numpy as np

from . import targets
from .constraints import constrained_classes
from .tuning import CLIP_EDGE, MAX_SHIFT, MERGE, REACH, TIME_EPS

ROUNDS = 3


@functools.lru_cache(maxsize=None)
def _distance(a: str, b: str) -> float:
    """How different two units' targets are (sum of absolute channel differences)."""
    return float(np.abs(targets.phoneme_target(a) - targets.phoneme_target(b)).sum())


class _Slots:
    """The segments of one round by their position at its start. ``head[k]``: the position whose entry in ``seg``
    holds position k's segment — k itself, or the first position of the run a merge joined k into — so positions
    computed before a merge stay valid. (Plain lists: _spare reads them a few hundred thousand times an hour.)"""

    def __init__(self, segs):
        self.seg = list(segs)
        self.head = list(range(len(self.seg)))
        cc = constrained_classes()   # per entry of seg: Segment.constrained (only a merge changes a kind)
        self.con = [s.kind == "phone" and s.viseme in cc for s in self.seg]

    def __len__(self) -> int:
        return len(self.seg)

    def __getitem__(self, k: int):
        return self.seg[self.head[k]]

    def __setitem__(self, k: int, seg) -> None:
        h = self.head[k]
        self.seg[h] = seg
        self.con[h] = seg.kind == "phone" and seg.viseme in constrained_classes()

    def same(self, a: int, b: int) -> bool:
        """Do positions a and b show one (merged) segment?"""
        return self.head[a] == self.head[b]

    def join(self, k: int) -> None:
        """Position k (and the positions already joined to it) become one segment with position k - 1, the one
        at k - 1's head, which the caller has updated."""
        new, old = self.head[k - 1], self.head[k]
        while k < len(self.head) and self.head[k] == old:
            self.head[k] = new
            k += 1

    def segments(self) -> list:
        """The new list: one entry per segment."""
        return [s for k, s in enumerate(self.seg) if self.head[k] == k]


def enforce(segs: list, min_hold: float) -> tuple[list, list[int]]:
    """(new segment list, indices of the phonemes merged into a neighbour)."""
    merged: list[int] = []
    if min_hold <= 0:
        return segs, merged
    for _ in range(ROUNDS):
        n = len(segs)
        segs = _round(segs, min_hold, merged)
        if len(segs) == n:
            break
    return segs, merged


def _spare(slots: _Slots, i: int, step: int, min_hold: float) -> tuple[float, int]:
    """(seconds segment i may borrow, position of the lender) on one side (step -1: left, +1: right)."""
    seg, head, con = slots.seg, slots.head, slots.con   # con: Segment.constrained of each entry
    n = len(head)
    short_is_constrained = con[head[i]]
    moved = 0
    for k in range(1, REACH + 1):
        j = i + step * k
        if not 0 <= j < n:
            return 0.0, j
        hj, hb = head[j], head[j - step]
        lender, before = seg[hj], seg[hb]    # before: the segment between it and i (or i)
        if lender.kind == "glide" or hj == hb:
            return 0.0, j
        if k > 1 and not (short_is_constrained or con[hb]):
            return 0.0, j  # a short vowel moves only a p/b/m/f/v over whole; a short p/b/m/f/v moves anything
        # a rest keeps half of min_hold; a p/b/m/f/v that must stay visible may take a neighbour down to MERGE x
        # min_hold, unless that one is itself squeezed between two p/b/m/f/v ("bibi": the i keeps its frames)
        squeezed = con[hj] or con[head[j + step] if 0 <= j + step < n else hj]
        floor = 0.5 if lender.kind == "rest" else MERGE if short_is_constrained and not squeezed else 1.0
        spare = (lender.end - lender.start) - floor * min_hold
        if spare > TIME_EPS:
            limit = MAX_SHIFT * min_hold if moved else spare
            if moved and step < 0:  # a segment moved over whole must keep a little of itself in the clip (t >= 0)
                limit = min(limit, max(0.0, before.end - CLIP_EDGE))
            return max(0.0, min(spare, limit)), j
        moved += 1
    return 0.0, i


def _moved(seg, start: float, end: float):
    """``seg`` with new bounds (a new record: segments are immutable)."""
    return seg._make((start, end) + seg[2:])


def _shift(slots: _Slots, i: int, step: int, j: int, x: float) -> None:
    """Move the boundaries between segment i and lender j by x seconds toward j (the segments in between move over
    whole, keeping their duration)."""
    if x <= 0:
        return
    seg, head = slots.seg, slots.head   # positions i..j are distinct segments (_spare stops at a joined pair)
    d = -x if step < 0 else x
    lo, hi = (j, i) if step < 0 else (i, j)
    a = seg[head[lo]]
    seg[head[lo]] = _moved(a, a.start, a.end + d)      # the left one of the two ends only at its end
    for k in range(lo + 1, hi):
        a = seg[head[k]]
        seg[head[k]] = _moved(a, a.start + d, a.end + d)
    a = seg[head[hi]]
    seg[head[hi]] = _moved(a, a.start + d, a.end)      # the right one only at its start


def _into_left(left, s, right) -> bool:
    """Merge ``s`` into its left neighbour (else its right one): the closer target, but a glide (half of a
    diphthong) absorbs only if both neighbours are glides."""
    if left.kind == "glide" and right.kind != "glide":
        return False
    if right.kind == "glide" and left.kind != "glide":
        return True
    return _distance(left.unit, s.unit) <= _distance(right.unit, s.unit)


def _merge(slots: _Slots, i: int, merged: list[int]) -> None:
    """Merge the segment at position i into a neighbour: the neighbour grows over it, the two positions join."""
    s, left, right = slots[i], slots[i - 1], slots[i + 1]
    into_left = _into_left(left, s, right)
    if s.phoneme >= 0:
        merged.append(s.phoneme)
    if slots.same(i, i - 1 if into_left else i + 1):
        # i already is that neighbour (it absorbed it in this round and is still this short): nothing grows, and
        # the segment keeps the mark "merged" (kind) while staying in the list — the behaviour the golden outputs
        # were recorded with; dominance treats it as a plain phone
        slots[i] = s._replace(kind="merged")
    elif into_left:
        slots[i - 1] = _moved(left, left.start, s.end)
        slots.join(i)
    else:
        slots[i + 1] = _moved(right, s.start, right.end)
        slots[i] = slots[i + 1]
        slots.join(i + 1)


def _round(segs: list, min_hold: float, merged: list[int]) -> list:
    slots = _Slots(segs)
    # only segments that start short need work: lenders stop at their floor and merging only lengthens
    lim = min_hold - TIME_EPS
    short = [i for i in range(1, len(segs) - 1) if segs[i].end - segs[i].start < lim]   # (Python floats: a line
    first = [segs[i].constrained for i in short]                                        # has a few dozen)
    order = [i for i, f in zip(short, first) if f] + [i for i, f in zip(short, first) if not f]
    for i in order:  # p/b/m/f/v first: they cannot merge
        s = slots[i]
        need = min_hold - s.duration
        if need <= TIME_EPS or s.kind == "glide":
            continue
        (spare_l, lender_l), (spare_r, lender_r) = _spare(slots, i, -1, min_hold), _spare(slots, i, 1, min_hold)
        take_r = min(spare_r, need - min(spare_l, need / 2))
        take_l = min(spare_l, need - take_r)
        _shift(slots, i, -1, lender_l, take_l)
        _shift(slots, i, 1, lender_r, take_r)
        s = slots[i]
        if s.duration >= MERGE * min_hold - TIME_EPS or s.constrained or s.kind == "rest":
            continue
        _merge(slots, i, merged)
    return slots.segments()
