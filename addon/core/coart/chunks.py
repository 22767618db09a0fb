"""The chunks of frames coart's per-frame passes run on for a long clip (animation_parts), and the margin a
long silent lead-in keeps (run_passes): split out of coart/__init__.py."""
from __future__ import annotations

import math

import numpy as np

from .. import phonemes
from . import constraints, dominance, hold, segments
from .controls import Controls
from .frames import FrameContext


class _Chunks:
    """The chunks of frames the per-frame passes run on: (sub FrameContext, segments, timed phonemes, long pauses,
    rows of the chunk's arrays to keep). One chunk (the whole clip, as run_passes) unless the clip is longer than
    ``chunk_frames`` and starts at frame >= 0.

    Why a chunk's kept frames are exactly those of the whole clip: every step is local in frames.
    * Dominance (pass 3) at a frame is a sum over the segments whose window reaches it, in segment order: the chunk
      gets every segment within twice the widest window (REACH) of its frames, and dominance.blend sums them in
      batches of dominance.CHUNK segments, so the chunk's list is led by inert segments (far outside the clip, one
      of every unit of the clip first, so the channels it groups are the same) that put every real segment at
      its index of the whole clip modulo dominance.CHUNK: the same batches, the same sums, bit for bit. Its window
      rows are (seconds x fps + start) - first frame: exact for either first frame when start >= 0.
    * Constraints (pass 4) per frame (pause gain, pulls on contact rows) are the same frame by frame; the closure
      and vowel spans are computed from the phonemes around the chunk, with at least two p/b/m/f/v and CONTEXT
      seconds beyond it on each side (a span depends on its neighbours and on the nearest closure before and
      after it). What the chunk's edges change — the hold filter's padding (2 x (w-1) frames per filter, two
      filters) and a vowel cut by the edge (its frames, widened by w) — stays within the margin computed on both
      sides of the kept frames and dropped: 4(w-1) + 2w + the longest vowel + 8 frames.
    tests/core/test_animate_memory.py checks chunked == unchunked on texts with and without pauses."""

    CONTEXT = 2.0   # seconds of phonemes beyond a chunk's computed frames
    REACH = 2.0     # ... of segments: times the widest dominance window, plus a second

    def __init__(self, timed, plan, ctx: FrameContext, c: Controls, chunk_frames: int):
        self.timed, self.plan, self.ctx, self.c = timed, plan, ctx, c
        w = hold.frames_for(c.effective_min_hold, ctx.fps)
        s_f = ctx.frame_of(np.array([p.start for p in timed]))
        e_f = ctx.frame_of(np.array([p.end for p in timed]))
        vowel = np.isin([p.symbol for p in timed], phonemes.VOWELS)
        longest = int(math.ceil(float((e_f - s_f)[vowel].max()))) if vowel.any() else 0
        self.margin = 4 * max(w - 1, 0) + 2 * w + longest + 8
        self.size = max(int(chunk_frames), 4 * self.margin)
        self.s_f, self.e_f = s_f, e_f
        self.whole = ctx.count <= self.size + 2 * self.margin or ctx.start_frame < 0

    def __iter__(self):
        ctx, plan = self.ctx, self.plan
        if self.whole:
            yield ctx, plan.segments, self.timed, plan.pauses, slice(0, ctx.count)
            return
        segs = plan.segments
        seg_end = np.maximum.accumulate(np.array([s.end for s in segs]))            # for searchsorted:
        seg_start = np.minimum.accumulate(np.array([s.start for s in segs])[::-1])[::-1]   # both sorted
        names = list(dict.fromkeys(s.unit for s in segs))
        reach = self.REACH * _widest_window(names, self.c) + 1.0
        far = (-1.0 - reach) * 10.0 - abs(ctx.last_frame - ctx.start_frame) / ctx.fps * 10.0
        cons = np.flatnonzero(np.isin([int(p.viseme) for p in self.timed],
                                      [int(v) for v in constraints.constrained_classes()]))
        lead = self.c.anticipation
        p_a = np.array([a - lead for a, _ in plan.pauses])
        p_b = np.array([b - lead for _, b in plan.pauses])
        fps, s0, first, end = ctx.fps, ctx.start_frame, ctx.first_frame, ctx.first_frame + ctx.count
        ctx_f = self.CONTEXT * fps
        for k0 in range(first, end, self.size):
            k1 = min(k0 + self.size, end)
            e0, e1 = max(k0 - self.margin, first), min(k1 + self.margin, end)
            sub = FrameContext(fps, s0, e0, e1 - e0)
            t0, t1 = (e0 - s0) / fps, (e1 - 1 - s0) / fps
            i0 = int(np.searchsorted(seg_end, t0 - reach, side="left"))
            i1 = int(np.searchsorted(seg_start, t1 + reach, side="right"))
            n_pad = i0 % dominance.CHUNK
            while n_pad < len(names):
                n_pad += dominance.CHUNK
            pads = [segments.Segment(far, far, names[k % len(names)], "rest", phonemes.Viseme.REST)
                    for k in range(n_pad)]
            j0 = int(np.searchsorted(self.e_f, e0 - ctx_f, side="left"))
            j1 = int(np.searchsorted(self.s_f, e1 + ctx_f, side="right"))
            k = int(np.searchsorted(cons, j0))          # two constrained phonemes before, two after
            j0 = max(int(cons[k - 2]) - 2, 0) if k >= 2 else 0
            k = int(np.searchsorted(cons, j1))
            j1 = min(int(cons[k + 1]) + 3, len(self.timed)) if k + 1 < len(cons) else len(self.timed)
            near = np.flatnonzero((p_b > t0 - 1.0) & (p_a < t1 + 1.0)).tolist()
            yield sub, pads + segs[i0:i1], self.timed[j0:j1], [plan.pauses[q] for q in near], \
                slice(k0 - e0, k1 - e0)


def _widest_window(units, c: Controls) -> float:
    """Seconds beyond its core a segment's dominance reaches at most (dominance.blend's window, any unit)."""
    out = 0.0
    for u in units:
        P = dominance.params(u)
        theta = np.minimum(P[1], P[2]).min() * c.theta_gain
        out = max(out, float((math.log(1 / dominance.EPS) / theta) ** (1 / P[3].min())))
    return out
