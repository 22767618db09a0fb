"""A line that starts late in its sound (its first phoneme an hour into the timings): the per-frame passes skip
the silent lead-in, whose frames are provably at rest, so the cost no longer grows with it.

Which frames (gap()): the lead-in is a long pause (segments.plan: Span(0, first phoneme) once it is longer than
rest_pause), and constraints.apply makes every frame whose pause gain is exactly 0 — mouth time at least RELAX
inside the pause on both sides — rest: values 0.0 (``values[rest] = 0.0`` after the hold filter; settle leaves
fixed frames alone), class weights all REST (x 0, then + 1.0), every channel mandatory. Nothing else writes there:
contact frames reach at most the min-hold window w before their phoneme's sound and vowel openings at most w
beyond a vowel, both kept out by 2w + 2 frames; the hold filters only mix frames that are all 0. So those rows
are known without computing them, whatever the dominance there.

The rows around the gap are computed as M's chunks are (coart._Chunks): a sub-clip with every segment, phoneme
and pause, reaching ``margin`` frames into the gap on the side that touches it, of which only the rows outside the
gap are kept — bit for bit those of the whole clip. tests/core/test_coart_lead_in.py compares with the whole clip.
"""
from __future__ import annotations

import math

import numpy as np

from ..phonemes import Viseme
from . import hold
from .frames import FrameContext
from .tuning import RELAX

MIN_GAP = 2048   # frames of provable rest from which the lead-in is skipped (below, the whole clip is cheap)


def gap(plan, ctx: FrameContext, controls, margin: int) -> tuple[int, int] | None:
    """Absolute frames [g0, g1) of the lead-in that are at rest (module doc), or None when there is no long one
    (or the clip starts before frame 0, where M's chunk rows are not exact)."""
    if ctx.start_frame < 0 or not plan.pauses or plan.pauses[0][0] != 0.0:
        return None
    lead = controls.anticipation
    a, b = plan.pauses[0][0] - lead, plan.pauses[0][1] - lead     # mouth time, as constraints.pause_gain
    r = min(RELAX, (b - a) / 3)
    if r <= 0:
        return None
    w = hold.frames_for(controls.effective_min_hold, ctx.fps)
    g0 = max(int(math.ceil(ctx.frame_of(a + r))) + 1, ctx.first_frame)
    g1 = min(int(math.floor(ctx.frame_of(b - r))) - 1 - 2 * w - 2, ctx.last_frame)
    if g1 - g0 < MIN_GAP + 2 * margin:
        return None
    return g0, g1


def rest_rows(n: int, n_c: int, n_k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` rows of frames at rest: values (n, n_c), class weights (n, n_k), mandatory (module doc)."""
    w = np.zeros((n, n_k))
    w[:, Viseme.REST] = 1.0
    return np.zeros((n, n_c)), w, np.ones((n, n_c), dtype=bool)


def passes(ctx: FrameContext, g: tuple[int, int], margin: int, run):
    """values, class weights, mandatory (the whole clip's rows) and closure frames, computing only the rows
    around the gap ``g``: ``run(sub FrameContext)`` -> (values, class weights, constraints.Result) of passes 3-4
    on a sub-clip with every segment."""
    g0, g1 = g
    f0, end = ctx.first_frame, ctx.first_frame + ctx.count
    head = FrameContext(ctx.fps, ctx.start_frame, f0, g0 + margin - f0)
    tail = FrameContext(ctx.fps, ctx.start_frame, g1 - margin, end - (g1 - margin))
    hv, hw, hf = run(head)
    tv, tw, tf = run(tail)
    values, cls_w, mandatory = rest_rows(ctx.count, hv.shape[1], hw.shape[1])
    k = g0 - f0
    values[:k], cls_w[:k], mandatory[:k] = hv[:k], hw[:k], hf.mandatory[:k]
    k = g1 - f0
    values[k:], cls_w[k:], mandatory[k:] = tv[margin:], tw[margin:], tf.mandatory[margin:]
    closure_frames = dict(hf.closure_frames)
    closure_frames.update(tf.closure_frames)
    return values, cls_w, mandatory, closure_frames
