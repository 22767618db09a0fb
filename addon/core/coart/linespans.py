"""What the constraints need to know of one dialogue line, on Python numbers: its contact Pulls and closure frames
and its vowel rows, as contacts.contact_frames + constraints.contact_pulls + openings.vowel_rows give them (the
same values, arrays and dtypes), without the numpy arrays in between — for a line of at most contacts.SMALL
phonemes, where numpy's cost per call is most of the time. coart/manyconstraints.py calls it for each line of a
batch; tests/core/test_coart_small_spans.py compares it with the functions it stands for.
"""
from __future__ import annotations

import numpy as np

from . import constraints, contacts, openings


def line_spans(timed, ctx, window: int, target_of):
    """(Pulls, closure frames, vowel rows or None) of the line ``timed`` on the frames ``ctx``."""
    symbols = [p.symbol for p in timed]
    s0, fps = ctx.start_frame, ctx.fps
    s_f = [s0 + p.start * fps for p in timed]     # ctx.frame_of, element by element
    e_f = [s0 + p.end * fps for p in timed]
    cc = constraints.constrained_classes()
    constrained = [p.viseme in cc for p in timed]
    first, last = contacts._closure_spans_small(s_f, e_f, constrained, window)
    contacts._separate_lists(first, last)
    ids = [i for i, c in enumerate(constrained) if c]
    f0, top = ctx.first_frame, ctx.count - 1
    spans = []
    for i, a, b in zip(ids, first, last):          # constraints._contact_pulls_small
        a, b = max(a, f0) - f0, min(b - f0, top)
        if a <= b:
            spans.append((i, a, b))
    pulls, frames = constraints.pulls_of(spans, timed, f0, target_of)
    v_ids, v_lo, v_hi, _, _ = contacts.vowel_spans_lists(s_f, e_f, symbols, constrained, first, last)
    lim_lo, lim_hi = contacts.span_limits_small(v_lo, v_hi, v_ids, constrained, first, last)
    vid, lo, hi = openings.widen_lists(v_ids, v_lo, v_hi, lim_lo, lim_hi, f0, ctx.last_frame, window)
    if not vid:
        return pulls, frames, None
    rows, owner = [], []
    for k, (a, b) in enumerate(zip(lo, hi)):       # contacts.ranges
        rows.extend(range(a, b + 1))
        owner.extend([k] * (b - a + 1))
    frame = np.array(rows, dtype=np.int64)
    owner = np.array(owner, dtype=np.int64)
    sounds = contacts.SoundSpans(symbols, s_f, e_f, constrained)   # (what openings._goals reads of it)
    goal = openings._goals(symbols, np.array(vid, dtype=np.int64), frame, owner, sounds, target_of)
    least_part, most_press = contacts.thresholds(goal, target_of)
    span = np.array(hi, dtype=np.int64) - np.array(lo, dtype=np.int64) + 1
    return pulls, frames, (frame - f0, owner, span, goal, least_part, most_press)
