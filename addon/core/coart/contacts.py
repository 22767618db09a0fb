"""Which integer frames carry a p/b/m closure or an f/v contact, and which frames a vowel keeps of its own.

Shared by the constraints pass (which imposes them) and the report (which must not call a designed contact a
flicker), so both count exactly the same frames: both build SoundSpans and call contact_frames / vowel_frames
(the report also designed_frames). Everything in frames (absolute, start_frame included).

* Closure frames of a p/b/m (contact frames of an f/v): the integer frames inside its sound interval [start, end)
  — the acoustic interval of a bilabial is its closure, the burst ends it — or the frame nearest its middle when none
  is inside. The mouth lead shapes the blended approach (dominance pass), not the closure itself. A closure shorter
  than the min-hold window w (coart/hold.py) is extended backwards, a frame at a time up to w frames in all, into a
  pause freely and into the previous phoneme only while that one keeps at least w integer frames of its own: slower
  speech gets w-frame closures, fast speech gets 1-frame closures rather than swallowing a vowel.
* Own frames of a vowel: the integer frames of its sound interval that are no closure/contact frame. On them the
  vowel must show: it reaches a visible opening (``visible``) and the hold filter may not fill it away.
* Visible opening: AU25 (lips part) at least min(the vowel's own AU25, the u's AU25) and AU24 (lip press) at most
  PRESS_VISIBLE of the closure's press. The u's lips part (0.25 at intensity 1) is the smallest opening any vowel
  has in viseme/phoneme_targets.tsv, so it is the least a vowel can show and still read as open; a press above about
  a quarter of the closure's 0.7 (0.175) holds the lips together against that parting on the face.
"""
from __future__ import annotations

import bisect
import itertools
import math
from typing import NamedTuple

import numpy as np

from .. import phonemes
from . import targets
from .tuning import FRAME_EPS

PRESS_VISIBLE = 0.25  # of the closure's AU24 target: the most lip press a visible vowel opening may keep
DIPHTHONGS = {"au": ("a", "u"), "ai": ("a", "i"), "oi": ("o", "i")}
J25, J24 = targets.channel_index("AU25_LipsPart"), targets.channel_index("AU24_LipPressor")


class SoundSpans(NamedTuple):
    """Every phoneme's sound interval in frames (float, absolute) and whether its class is constrained."""
    symbols: list[str]
    start: np.ndarray
    end: np.ndarray
    constrained: np.ndarray      # bool per phoneme: p/b/m/f/v (a class of constraints.tsv)

    @classmethod
    def of(cls, symbols, visemes, start, end, constrained_classes) -> "SoundSpans":
        return cls(list(symbols), np.asarray(start, float), np.asarray(end, float),
                   np.array([v in constrained_classes for v in visemes], dtype=bool))


class ContactFrames(NamedTuple):
    """The closure/contact frames of the constrained phonemes, in phoneme order (absolute frames, inclusive)."""
    ids: np.ndarray      # phoneme index of each constrained phoneme
    first: np.ndarray
    last: np.ndarray
    window: int          # min-hold window in frames the spans were extended towards (coart/hold.py)


class VowelFrames(NamedTuple):
    """The own frames of every vowel (absolute, inclusive; last < first when it keeps none)."""
    ids: np.ndarray      # phoneme index
    first: np.ndarray
    last: np.ndarray
    contact_before: np.ndarray   # bool: a closure/contact frame right before the span
    contact_after: np.ndarray    # ... and right after it


def contact_frames(sounds: SoundSpans, window: int) -> ContactFrames:
    """The one source of the frames a p/b/m closure or an f/v contact covers (module doc)."""
    first, last = closure_spans(sounds.start, sounds.end, sounds.constrained, window)
    return ContactFrames(np.flatnonzero(sounds.constrained), first, last, window)


def vowel_frames(sounds: SoundSpans, contacts: ContactFrames) -> VowelFrames:
    """The frames each vowel keeps of its own between the closure/contact frames."""
    return VowelFrames(*vowel_spans(sounds.start, sounds.end, sounds.symbols, sounds.constrained,
                                    contacts.first, contacts.last))


def designed_frames(sounds: SoundSpans, contacts: ContactFrames, vowels: VowelFrames) -> set[int]:
    """Frames of the designed short contacts the report must not call flickers: closures/contacts shorter than the
    window, and the own frames (fewer than the window) of a vowel with a closure/contact frame right before and
    right after them."""
    w = contacts.window
    if w <= 1 or not len(sounds.symbols):
        return set()
    out: set[int] = set()
    for a, b in zip(contacts.first.tolist(), contacts.last.tolist()):
        if b - a + 1 < w:
            out.update(range(a, b + 1))
    for a, b, l_, r_ in zip(vowels.first.tolist(), vowels.last.tolist(), vowels.contact_before.tolist(),
                            vowels.contact_after.tolist()):
        if l_ and r_ and 0 < b - a + 1 < w:
            out.update(range(a, b + 1))
    return out


SMALL = 64   # spans/phonemes up to which the functions below work on Python ints and floats (the same values;
             # a dialogue line has a few dozen, where numpy's per-call cost is most of the time)


def ranges(first: np.ndarray, last: np.ndarray):
    """Concatenated integer ranges first..last (inclusive) and the index of the range each element belongs to."""
    if len(first) <= SMALL:
        frames: list = []
        owner: list = []
        for k, (a, b) in enumerate(zip(first.tolist(), last.tolist())):
            if b >= a:
                frames.extend(range(a, b + 1))
                owner.extend([k] * (b - a + 1))
        return np.array(frames, dtype=np.int64), np.array(owner, dtype=np.int64)
    counts = np.maximum(last - first + 1, 0)
    owner = np.repeat(np.arange(len(first)), counts)
    offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    return first[owner] + offs, owner


def sound_frames(s_f, e_f):
    """Inclusive integer bounds (lo, hi) of the frames inside [s_f, e_f) (hi < lo: none)."""
    return np.ceil(np.asarray(s_f, float) - FRAME_EPS), np.ceil(np.asarray(e_f, float) - FRAME_EPS) - 1


def closure_spans(s_f, e_f, constrained, window: int):
    """First and last closure frame (inclusive int arrays) of every constrained phoneme, in phoneme order.
    ``s_f``/``e_f``: sound intervals of *all* phonemes in frames, ``constrained``: bool mask (p/b/m/f/v),
    ``window``: the min-hold window in frames (module doc)."""
    if len(s_f) <= SMALL:
        first, last = _closure_spans_small(np.asarray(s_f, float).tolist(), np.asarray(e_f, float).tolist(),
                                           np.asarray(constrained, bool).tolist(), window)
        _separate_lists(first, last)
        return np.array(first, dtype=np.int64), np.array(last, dtype=np.int64)
    s_f, e_f = np.asarray(s_f, float), np.asarray(e_f, float)
    constrained = np.asarray(constrained, bool)
    lo, hi = sound_frames(s_f, e_f)
    near = np.floor(0.5 * (s_f + e_f) + 0.5)
    empty = lo > hi
    lo_c, hi_c = np.where(empty, near, lo), np.where(empty, near, hi)
    ids = np.flatnonzero(constrained)
    first, last = lo_c[ids].copy(), hi_c[ids].copy()
    if window > 1 and len(ids):
        need = np.maximum(window - (last - first + 1), 0)
        prev = ids - 1
        has_prev = prev >= 0
        prev_at = np.maximum(prev, 0)
        prev_hi = np.where(has_prev, hi[prev_at], -np.inf)
        # the previous phoneme's own frames start after the closure before it (if that one reaches into it)
        last_before = np.full(len(s_f), -np.inf)
        last_before[ids] = last
        last_before = np.maximum.accumulate(last_before)           # last closure frame up to each phoneme
        closure_before_prev = np.where(prev >= 1, last_before[np.maximum(prev - 1, 0)], -np.inf)
        own_lo = np.where(has_prev, np.maximum(lo[prev_at], closure_before_prev + 1), np.inf)
        top = np.minimum(prev_hi, first - 1)
        own = np.where(has_prev & ~constrained[prev_at], np.maximum(top - own_lo + 1, 0), 0)
        closure_to_prev = np.where(has_prev, last_before[prev_at], -np.inf)   # closures up to the previous phoneme
        # frames of a pause before it are free
        gap = np.clip(first - 1 - np.maximum(prev_hi, closure_to_prev), 0, need)
        take = gap + np.clip(own - window, 0, need - gap)
        first = first - take
    first, last = _separate(first.astype(np.int64), last.astype(np.int64))
    return first, last


def _closure_spans_small(s_f: list, e_f: list, constrained: list, window: int):
    """closure_spans on lists, step by step the same values (every frame is a whole number, exact as a float)."""
    inf = math.inf
    lo = [math.ceil(s - FRAME_EPS) for s in s_f]
    hi = [math.ceil(e - FRAME_EPS) - 1 for e in e_f]
    ids = [i for i, c in enumerate(constrained) if c]
    first, last = [], []
    for i in ids:
        if lo[i] > hi[i]:
            near = math.floor(0.5 * (s_f[i] + e_f[i]) + 0.5)
            first.append(near)
            last.append(near)
        else:
            first.append(lo[i])
            last.append(hi[i])
    if window <= 1 or not ids:
        return first, last
    last_before = [-inf] * len(s_f)
    for i, b in zip(ids, last):
        last_before[i] = b
    last_before = list(itertools.accumulate(last_before, max))   # last closure frame up to each phoneme
    out = []
    for i, a, b in zip(ids, first, last):
        need = max(window - (b - a + 1), 0)
        prev = i - 1
        if prev >= 0:
            prev_hi = hi[prev]
            closure_before_prev = last_before[prev - 1] if prev >= 1 else -inf
            own_lo = max(lo[prev], closure_before_prev + 1)
            own = max(min(prev_hi, a - 1) - own_lo + 1, 0) if not constrained[prev] else 0
            closure_to_prev = last_before[prev]
        else:
            prev_hi, own, closure_to_prev = -inf, 0, -inf
        gap = min(max(a - 1 - max(prev_hi, closure_to_prev), 0), need)
        take = gap + min(max(own - window, 0), need - gap)
        out.append(int(a - take))
    return out, last


def _separate(first: np.ndarray, last: np.ndarray):
    """Constrained phonemes in a row ("mf", "mb") must not share a frame (the later one would undo the earlier one):
    the later span starts after the earlier one ends; if nothing would be left of it, the earlier one ends a frame
    before the later one's last frame instead. Spans in phoneme order (arrays of frames, inclusive)."""
    first, last = first.copy(), last.copy()
    for k in np.flatnonzero(first[1:] <= last[:-1]).tolist():
        if first[k + 1] > last[k]:      # already fixed by an earlier step
            continue
        if last[k] + 1 <= last[k + 1]:
            first[k + 1] = last[k] + 1
        elif last[k + 1] - 1 >= first[k]:
            last[k], first[k + 1] = last[k + 1] - 1, last[k + 1]
    return first, last


def _separate_lists(first: list, last: list) -> None:
    """_separate on lists of ints, in place (the same steps)."""
    for k in [k for k in range(len(first) - 1) if first[k + 1] <= last[k]]:
        if first[k + 1] > last[k]:
            continue
        if last[k] + 1 <= last[k + 1]:
            first[k + 1] = last[k] + 1
        elif last[k + 1] - 1 >= first[k]:
            last[k], first[k + 1] = last[k + 1] - 1, last[k + 1]


def vowel_spans(s_f, e_f, symbols, constrained, first, last):
    """(phoneme indices, lo, hi) of every vowel's own frames (inclusive; hi < lo when a vowel keeps none), and
    whether a closure/contact frame touches the span on the left and on the right."""
    if len(s_f) <= SMALL:
        return _vowel_spans_small(np.asarray(s_f, float).tolist(), np.asarray(e_f, float).tolist(), symbols,
                                  np.asarray(constrained, bool).tolist(), np.asarray(first).tolist(),
                                  np.asarray(last).tolist())
    s_f, e_f = np.asarray(s_f, float), np.asarray(e_f, float)
    n = len(s_f)
    vow = set(phonemes.VOWELS)
    ids = np.array([i for i, s in enumerate(symbols) if s in vow], dtype=np.int64)
    lo, hi = sound_frames(s_f, e_f)
    cid = np.flatnonzero(np.asarray(constrained, bool))
    lb = np.full(n, -np.inf)
    lb[cid] = last
    lb = np.maximum.accumulate(lb)                   # last closure frame of phonemes up to i
    fa = np.full(n, np.inf)
    fa[cid] = first
    fa = np.minimum.accumulate(fa[::-1])[::-1]       # first closure frame of phonemes from i on
    if not len(ids):
        z = np.zeros(0, np.int64)
        return ids, z, z, z.astype(bool), z.astype(bool)
    before = lb[np.maximum(ids - 1, 0)] if n else lb
    before = np.where(ids >= 1, before, -np.inf)
    after = np.where(ids + 1 < n, fa[np.minimum(ids + 1, n - 1)], np.inf)
    v_lo = np.maximum(lo[ids], before + 1)
    v_hi = np.minimum(hi[ids], after - 1)
    return ids, v_lo.astype(np.int64), v_hi.astype(np.int64), before + 1 == v_lo, after - 1 == v_hi


def _vowel_spans_small(s_f: list, e_f: list, symbols, constrained: list, first: list, last: list):
    """vowel_spans on lists (the same values)."""
    ids, v_lo, v_hi, c_before, c_after = vowel_spans_lists(s_f, e_f, symbols, constrained, first, last)
    if not ids:
        z = np.zeros(0, np.int64)
        return np.array(ids, dtype=np.int64), z, z, z.astype(bool), z.astype(bool)
    return (np.array(ids, dtype=np.int64), np.array(v_lo, dtype=np.int64), np.array(v_hi, dtype=np.int64),
            np.array(c_before, dtype=bool), np.array(c_after, dtype=bool))


def vowel_spans_lists(s_f: list, e_f: list, symbols, constrained: list, first: list, last: list):
    """vowel_spans on lists, to lists (the same values; the frames as ints)."""
    inf = math.inf
    n = len(s_f)
    vow = _VOWELS
    ids = [i for i, s in enumerate(symbols) if s in vow]
    if not ids:
        return ids, [], [], [], []
    lb, fa = [-inf] * n, [inf] * n
    cid = [i for i, c in enumerate(constrained) if c]
    for i, b in zip(cid, last):
        lb[i] = b
    for i, a in zip(cid, first):
        fa[i] = a
    lb = list(itertools.accumulate(lb, max))               # last closure frame of phonemes up to i
    fa = list(itertools.accumulate(fa[::-1], min))[::-1]   # first closure frame of phonemes from i on
    v_lo, v_hi, c_before, c_after = [], [], [], []
    for i in ids:
        before = lb[i - 1] if i >= 1 else -inf
        after = fa[i + 1] if i + 1 < n else inf
        a = max(math.ceil(s_f[i] - FRAME_EPS), before + 1)
        b = min(math.ceil(e_f[i] - FRAME_EPS) - 1, after - 1)
        v_lo.append(int(a))
        v_hi.append(int(b))
        c_before.append(before + 1 == a)
        c_after.append(after - 1 == b)
    return ids, v_lo, v_hi, c_before, c_after


_VOWELS = frozenset(phonemes.VOWELS)


def span_limits(lo, hi, vid, constrained, first, last):
    """For vowel spans (lo, hi) of phonemes ``vid``: the first and last frame a span may grow to without touching a
    closure/contact frame (+-inf where none limits it)."""
    if len(constrained) <= SMALL:
        out_lo, out_hi = span_limits_small(np.asarray(lo).tolist(), np.asarray(hi).tolist(),
                                           np.asarray(vid).tolist(), np.asarray(constrained, bool).tolist(),
                                           np.asarray(first).tolist(), np.asarray(last).tolist())
        return np.array(out_lo, dtype=float), np.array(out_hi, dtype=float)
    cid = np.flatnonzero(np.asarray(constrained, bool))
    if not len(cid):
        return np.full(len(lo), -np.inf), np.full(len(lo), np.inf)
    k = np.searchsorted(cid, vid)                     # constrained phonemes before vowel i: cid[:k]
    pl = np.where(k > 0, last[np.maximum(k - 1, 0)], -np.inf)
    nf = np.where(k < len(cid), first[np.minimum(k, len(cid) - 1)], np.inf)
    return np.minimum(pl + 1, lo), np.maximum(nf - 1, hi)


def span_limits_small(lo: list, hi: list, vid: list, constrained: list, first: list, last: list):
    """span_limits on lists, to lists (the same values)."""
    cid = [i for i, c in enumerate(constrained) if c]
    if not cid:
        return [-math.inf] * len(lo), [math.inf] * len(lo)
    out_lo, out_hi = [], []
    for a, b, v in zip(lo, hi, vid):
        k = bisect.bisect_left(cid, v)                # constrained phonemes before vowel v: cid[:k]
        out_lo.append(min(last[k - 1] + 1 if k > 0 else -math.inf, a))
        out_hi.append(max(first[k] - 1 if k < len(cid) else math.inf, b))
    return out_lo, out_hi


def vowel_target(symbol: str, frame: float, s_f: float, e_f: float) -> str:
    """The vowel whose shape frame ``frame`` of ``symbol`` shows (a diphthong glides from its first vowel to its
    second at the middle of its sound)."""
    if symbol in DIPHTHONGS:
        return DIPHTHONGS[symbol][0 if frame < 0.5 * (s_f + e_f) else 1]
    return symbol


def thresholds(T: np.ndarray, scaled_target):
    """Per row of vowel targets ``T`` (rows, C): (least AU25, most AU24) of a visible opening (module doc)."""
    u25 = float(scaled_target("u")[J25])
    thr25 = np.minimum(T[:, J25], u25)
    thr24 = PRESS_VISIBLE * float(scaled_target("b")[J24])
    return thr25, np.full(len(T), thr24)


def visible(V: np.ndarray, thr25: np.ndarray, thr24: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """Per row of values ``V``: is the opening visible?"""
    return (V[:, J25] >= thr25 - tol) & (V[:, J24] <= thr24 + tol)
