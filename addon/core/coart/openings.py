"""Pass 4, step 3 — vowel openings: every vowel shows a visible opening on its own frames (coart/contacts.py).

A vowel with fewer than ``window`` own frames borrows the missing ones from the frames next to it that are no
closure (a consonant that does not constrain the lips, or a pause), left first. If fewer than ``window`` of those
frames show the opening already (contacts.visible), all of them are pulled toward the vowel's target just far
enough to show it; a vowel with ``window`` visible frames (or all of them, if it has fewer) keeps its
co-articulation. A span of ``window`` visible frames survives the hold filter by itself; the rows of the vowels
that still have fewer (squeezed between two closures) are returned to be re-imposed after the filter.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import contacts
from .fastnp import clip as _clip
from .frames import FrameContext


class HeldRows(NamedTuple):
    """Rows of the per-frame arrays and their values, to re-impose after the hold filter."""
    rows: np.ndarray
    values: np.ndarray


def _widen(vowels: contacts.VowelFrames, sounds: contacts.SoundSpans, closures: contacts.ContactFrames,
           ctx: FrameContext, window: int):
    """(phoneme ids, first, last frames) of the vowel spans inside the clip, each widened towards ``window``
    frames into the neighbouring frames that are no closure (left first, then right)."""
    if len(sounds.constrained) <= contacts.SMALL:
        return _widen_small(vowels, sounds, closures, ctx, window)
    lim_lo, lim_hi = contacts.span_limits(vowels.first, vowels.last, vowels.ids, sounds.constrained,
                                          closures.first, closures.last)
    lim_lo = np.maximum(lim_lo, ctx.first_frame).astype(np.int64)
    lim_hi = np.minimum(lim_hi, ctx.last_frame).astype(np.int64)
    lo, hi = np.maximum(vowels.first, ctx.first_frame), np.minimum(vowels.last, ctx.last_frame)
    inside = lo <= hi
    vid, lo, hi, lim_lo, lim_hi = vowels.ids[inside], lo[inside], hi[inside], lim_lo[inside], lim_hi[inside]
    need = np.maximum(window - (hi - lo + 1), 0)
    room_l, room_r = np.maximum(lo - lim_lo, 0), np.maximum(lim_hi - hi, 0)
    take_l = np.minimum(room_l, need - np.minimum(room_r, need // 2))
    take_r = np.minimum(room_r, need - take_l)
    return vid, lo - take_l, hi + take_r


def _widen_small(vowels, sounds, closures, ctx: FrameContext, window: int):
    """_widen on Python ints (the same values)."""
    v_lo, v_hi, ids = vowels.first.tolist(), vowels.last.tolist(), vowels.ids.tolist()
    lim_lo, lim_hi = contacts.span_limits_small(v_lo, v_hi, ids, sounds.constrained.tolist(),
                                                closures.first.tolist(), closures.last.tolist())
    vid, out_lo, out_hi = widen_lists(ids, v_lo, v_hi, lim_lo, lim_hi, ctx.first_frame, ctx.last_frame, window)
    return np.array(vid, dtype=np.int64), np.array(out_lo, dtype=np.int64), np.array(out_hi, dtype=np.int64)


def widen_lists(ids, v_lo, v_hi, lim_lo, lim_hi, f0: int, f1: int, window: int):
    """_widen's steps on lists of Python numbers (vowel spans, their limits, the clip's first and last frame)."""
    vid, out_lo, out_hi = [], [], []
    for i, a, b, la, lb in zip(ids, v_lo, v_hi, lim_lo, lim_hi):
        lo, hi = max(a, f0), min(b, f1)
        if lo > hi:
            continue
        need = max(window - (hi - lo + 1), 0)
        room_l, room_r = max(lo - int(max(la, f0)), 0), max(int(min(lb, f1)) - hi, 0)
        take_l = min(room_l, need - min(room_r, need // 2))
        take_r = min(room_r, need - take_l)
        vid.append(i)
        out_lo.append(lo - take_l)
        out_hi.append(hi + take_r)
    return vid, out_lo, out_hi


_PARTS = [u for pair in contacts.DIPHTHONGS.values() for u in pair]


def _goals(symbols, vid, frame, owner, sounds: contacts.SoundSpans, target_of) -> np.ndarray:
    """The scaled target each frame of the vowel spans shows (rows, C): its vowel's, or for a diphthong the first
    vowel's before the middle of its sound and the second's after it."""
    units = [symbols[i] for i in vid.tolist()]
    names = list(dict.fromkeys(units + _PARTS))
    where = {u: k for k, u in enumerate(names)}
    code = np.array([where[u] for u in units], dtype=np.int64)[owner]
    i_of = vid[owner]
    dip = [where[d] for d in contacts.DIPHTHONGS if d in where]
    for k in np.flatnonzero(np.isin(code, dip)).tolist() if dip else ():   # (most lines have no diphthong)
        i = int(i_of[k])
        code[k] = where[contacts.vowel_target(symbols[i], frame[k], sounds.start[i], sounds.end[i])]
    return np.stack([target_of(u) for u in names])[code]


def open_vowels(values: np.ndarray, mandatory: np.ndarray, *, ctx: FrameContext, sounds: contacts.SoundSpans,
                closures: contacts.ContactFrames, vowels: contacts.VowelFrames, window: int,
                target_of) -> HeldRows | None:
    """Pull the vowels' own frames of ``values`` to a visible opening and mark the pulled frames ``mandatory``
    (both in place, module doc). Returns the squeezed vowels' rows, or None when the clip has no vowel frame."""
    spans = vowel_rows(ctx=ctx, sounds=sounds, closures=closures, vowels=vowels, window=window, target_of=target_of)
    return None if spans is None else pull_open(values, mandatory, *spans, window)


def vowel_rows(*, ctx: FrameContext, sounds, closures, vowels, window: int, target_of):
    """What open_vowels pulls: (rows, the vowel span of each row, each span's frames, the goal (rows, C), least
    AU25 and most AU24 per row), or None when the clip has no vowel frame."""
    vid, lo, hi = _widen(vowels, sounds, closures, ctx, window)
    if not len(vid):
        return None
    frame, owner = contacts.ranges(lo, hi)
    goal = _goals(sounds.symbols, vid, frame, owner, sounds, target_of)
    least_part, most_press = contacts.thresholds(goal, target_of)   # the visible opening (contacts.py)
    return frame - ctx.first_frame, owner, hi - lo + 1, goal, least_part, most_press


def pull_open(values, mandatory, rows, owner, span, goal, least_part, most_press, window: int) -> HeldRows:
    """open_vowels' pull on the rows of vowel_rows (also of many lines' rows stacked: constraints.apply_many;
    every step is per row, or per span through ``owner``)."""
    now = values[rows]
    j25, j24 = contacts.J25, contacts.J24
    # how far toward the goal each frame must move for the lips to part enough / press little enough
    part = np.where(now[:, j25] < least_part,
                    (least_part - now[:, j25]) / np.maximum(goal[:, j25] - now[:, j25], 1e-12), 0.0)
    press = np.where(now[:, j24] > most_press,
                     (now[:, j24] - most_press) / np.maximum(now[:, j24] - goal[:, j24], 1e-12), 0.0)
    amount = _clip(np.maximum(part, press), 0.0, 1.0)
    # a vowel with `window` visible frames (or all of them, if it has fewer) shows already: leave it as it is
    seen = np.bincount(owner, weights=(amount == 0), minlength=len(span))
    amount[(seen >= np.minimum(span, window))[owner]] = 0.0
    values[rows] = now + amount[:, None] * (goal - now)
    mandatory[rows[amount > 0]] = True
    squeezed = rows[(span < window)[owner]]
    mandatory[squeezed] = True
    return HeldRows(squeezed, values[squeezed].copy())
