"""Co-articulation: timed phonemes (ANALYSIS JSON) → per-channel FACS curves (ANIMATION JSON). No bpy.

The passes, in the order run_passes() and animate() run them, and what flows from one to the next (each a module
with a testable function, in the spirit of Rhubarb's animation passes):

  0. timings.read(analysis)                  → timed: [Timed(symbol, viseme, start, end)], sound time in seconds,
                                               silences dropped (a gap between phonemes is a pause)
  1. segments.plan(timed, total=, controls=, fps=, long_pauses=)
                                             → Plan: segments [Segment(start, end, unit, kind, viseme, phoneme)]
                                               in *mouth* time (sound time − anticipation; diphthongs as two
                                               glides, rest/hold segments for pauses, short segments lengthened
                                               or merged by minhold.enforce), the long pauses that rest, diphones,
                                               gaps (pauses and whether they rest), merged phoneme indices
     FrameContext.covering(plan.end_time, fps, start_frame)
                                             → ctx: the sampled frames (frames.py), immutable, handed to every
                                               pass below
  2. targets.phoneme_target / targets.scale  → target_of(unit): the (C,) channel target after the controls
                                               (cached per unit: _scaled)
  3. dominance.blend(plan.segments, ctx=, controls=, target_of=)
                                             → values (frames, C) and class_weights (frames, N_CLASSES), new
                                               arrays: Cohen–Massaro blend of the segment targets
  4. constraints.apply(values, class_weights, ctx=, timed=, plan=, controls=, target_of=)
                                             → edits values and class_weights in place, in seven numbered steps
                                               (its docstring: pauses rest, contact frames from contacts.py,
                                               vowel openings from openings.py, hold filter, re-impose, settle,
                                               clamp); returns Result(mandatory (frames, C) bool, closure_frames)
  5. keys.all_channel_keys(ctx.frames, values, mandatory, tolerance)
                                             → per channel [[frame, value], ...]: few keys whose auto-clamped
                                               Bézier stays within tolerance (exact on mandatory values)

animate() then writes the ANIMATION JSON: "version" (VERSION), fps, start_frame, channels (step 5), phonemes
(step 0 in frames), frames (class weights of step 4, unless frames="none"), diphones, controls, merged and pauses
(step 1). report.report() measures an ANIMATION dict the way a viewer sees it, counting the designed short
contacts from the same contacts.py frames as step 4. Tuned constants and tolerances: tuning.py; the controls:
controls.py from data/controls.tsv; viseme classes: phonemes.Viseme from data/visemes.tsv.

Many lines (issue 9.11): animate_many() / strength.animate_many_with() give the list of one call per line, made
together: begin() runs a line up to its keys (a Pending, its last key frame known), finish_many() makes the keys of
all of them in a few simplifications (manykeys.py) and, for lines without frame weights (frames="none", with or
without strength), their dominance blends in one set of numpy calls (manyblend.py) and their constraints over
their rows stacked (manyconstraints.py; a short line's spans on Python numbers: linespans.py). animation.py holds
animate() and run_passes().

animation_parts() gives the same document for a writer that encodes it a piece at a time (the CLI's
`animate --json`, issue 9.12): steps 3-4 run on chunks of frames (_Chunks: each chunk's kept frames are bit for
bit those of the whole clip), their results are kept rounded as step 5 and the frame weights read them (uint16),
and the keys are made a channel at a time while they are written; memory stays linear and a fraction of animate's.
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..errors import LafalInputError
from ..gcpause import no_gc
from .. import phonemes
from . import constraints, dominance, keys, leadin, segments, targets, timings
from .animation import (FRAME_BLOCK, VERSION, Pending, _animate, _check_start, _frame_list, _num, _scaled, animate,
                        animate_many, begin, checked, finish_many, run_passes)
from .chunks import _Chunks, _widest_window
from .controls import Controls, check_fps, make_controls
from .frames import FrameContext
from .report import format_report, report

__all__ = ["animate", "animate_many", "begin", "finish_many", "Pending", "animation_parts", "report", "format_report",
           "Controls", "make_controls", "run_passes"]


# --- the same document for a writer that encodes it a piece at a time (CLI `animate --json`, issue 9.12) -------

class _Rounded:
    """A per-frame (frames, C) array kept as its values rounded to ``decimals`` — exactly what the keys and the
    frame weights read (np.round(x, d) is rint(x * 10**d) / 10**d) — as uint16 codes rint(x * 10**d): a quarter
    of float64. A block that does not fit (never for values in [0, 2]) turns the store into those floats."""

    def __init__(self, n: int, c: int, decimals: int):
        self.scale = 10.0 ** decimals
        self.data = np.zeros((n, c), dtype=np.uint16)

    def put(self, rows: slice, block: np.ndarray) -> None:
        codes = np.rint(block * self.scale)
        if self.data.dtype == np.uint16 and not (codes.size == 0 or (codes.min() >= 0 and codes.max() <= 65535)):
            self.data = self.data / self.scale
        self.data[rows] = codes if self.data.dtype == np.uint16 else codes / self.scale

    def rounded(self, cols=slice(None)) -> np.ndarray:
        """np.round(x, decimals) of the stored columns (float64)."""
        d = self.data[:, cols]
        return d / self.scale if d.dtype == np.uint16 else d.copy()


CHUNK_FRAMES = 1 << 15   # frames per chunk of the per-frame passes in animation_parts (tests lower it)


def _rounded_passes(timed, plan, ctx: FrameContext, c: Controls, weights: bool, chunk_frames: int | None = None):
    """Pass 3 and 4 (as run_passes) a chunk of frames at a time, their results kept rounded as the keys and the
    frame weights read them: (values _Rounded, mandatory (frames, C) bool, class weights _Rounded or None). Each
    chunk's float arrays are let go as soon as they are stored; see _Chunks for why a chunk is exact."""
    scaled = functools.partial(_scaled, controls=c)
    n_c = len(targets.channels())
    store = _Rounded(ctx.count, n_c, keys.DECIMALS)
    w_store = _Rounded(ctx.count, targets.N_CLASSES, 3) if weights else None
    mandatory = None
    chunks = _Chunks(timed, plan, ctx, c, CHUNK_FRAMES if chunk_frames is None else chunk_frames)
    g = leadin.gap(plan, ctx, c, chunks.margin)   # a long silent lead-in's frames are rest (coart/leadin.py, S)
    for sub, segs, phon, pauses, keep in chunks:
        if g is not None and g[0] <= sub.first_frame + keep.start and sub.first_frame + keep.stop <= g[1]:
            rows = slice(keep.start + sub.first_frame - ctx.first_frame, keep.stop + sub.first_frame - ctx.first_frame)
            store.data[rows] = 0                        # values 0.0 (the code and the float alike)
            if w_store is not None:
                w_store.put(rows, leadin.rest_rows(rows.stop - rows.start, 0, targets.N_CLASSES)[1])
            if mandatory is None:
                mandatory = np.zeros((ctx.count, n_c), dtype=bool)
            mandatory[rows] = True
            continue
        values, cls_w = dominance.blend(segs, ctx=sub, controls=c, target_of=scaled)
        fixed = constraints.apply(values, cls_w, ctx=sub, timed=phon, plan=dataclasses.replace(plan, pauses=pauses),
                                  controls=c, target_of=scaled)
        rows = slice(keep.start + sub.first_frame - ctx.first_frame, keep.stop + sub.first_frame - ctx.first_frame)
        store.put(rows, values[keep])
        if w_store is not None:
            w_store.put(rows, cls_w[keep])
        if mandatory is None:
            mandatory = fixed.mandatory if sub.count == ctx.count else np.zeros((ctx.count, n_c), dtype=bool)
        if mandatory is not fixed.mandatory:
            mandatory[rows] = fixed.mandatory[keep]
        del values, cls_w, fixed
    return store, mandatory, w_store



KEYS_TOGETHER = keys.BLOCK   # frames up to which all channels' keys are made in one call (tests lower it)
KEYS_APART = 4               # channels per call beyond that (their keys are held until the call returns)


def _channel_pairs(frames, store: _Rounded, mandatory: np.ndarray, tolerance: float):
    """(channel name, keys) in channel order, computed a block of channels at a time: all of them at once for a
    short clip (all_channel_keys' own batches), KEYS_APART at a time for a long one (which all_channel_keys
    simplifies one by one, as it does for all of them)."""
    names = targets.channels()
    n = len(frames)
    per = len(names) if n <= KEYS_TOGETHER else KEYS_APART   # (all_channel_keys goes a channel at a time then)
    for a in range(0, len(names), per):
        cols = slice(a, min(a + per, len(names)))
        for name, k in zip(names[cols], keys.all_channel_keys(frames, store.rounded(cols), mandatory[:, cols],
                                                              tolerance)):
            yield name, k


def _weight_items(frames, store: _Rounded):
    """The "frames" items of _frame_list, a block at a time from the rounded class weights."""
    for a in range(0, len(frames), FRAME_BLOCK):
        w = store.data[a:a + FRAME_BLOCK]
        w = w / store.scale if w.dtype == np.uint16 else w   # k / 1000: keys.float_table's floats
        n_c = w.shape[1]
        flat = w.ravel().tolist()
        yield from ({"frame": f, "weights": flat[k:k + n_c]}
                    for f, k in zip(frames[a:a + FRAME_BLOCK].tolist(), range(0, len(flat), n_c)))


def animation_parts(analysis: dict, fps: float = 24.0, start_frame: int = 1, frames: str = "weights", *,
                    chunk_frames: int | None = None, **controls) -> list[tuple[str, object]]:
    """animate()'s document as (key, value) pairs in its order, for a writer that encodes it a piece at a time
    (commands.write_json_line): the values of "channels" (an iterator of (name, keys) pairs), "phonemes",
    "frames" and "diphones" (iterators of items) are made while they are written. The same JSON as animate(),
    at a fraction of the memory: the per-frame results are kept rounded (uint16) and the keys made a channel at a
    time; a caller that passes the analysis without keeping it lets it go once it is read. ``chunk_frames``: frames
    per chunk of the per-frame passes (default CHUNK_FRAMES; the result does not depend on it)."""
    fps, start_frame, c = checked(fps, start_frame, frames, controls)
    with no_gc():
        timed = timings.read(analysis)
        total, long_pauses = timings.duration(analysis, timed), timings.long_pauses(analysis)
        del analysis
        plan = segments.plan(timed, total=total, controls=c, fps=fps, long_pauses=long_pauses)
        ctx = FrameContext.covering(plan.end_time, fps, start_frame)
        store, mandatory, w_store = _rounded_passes(timed, plan, ctx, c, frames == "weights", chunk_frames)
    fr = functools.partial(_frame_of, start_frame=start_frame, fps=fps)
    merged = [timed[i].symbol + f"@{fr(timed[i].start)}" for i in plan.merged]
    pauses = [{"start_frame": fr(g.start), "end_frame": fr(g.end), "rest": g.rests} for g in plan.gaps]
    # the phonemes and diphones as a few arrays: their objects (and the plan's segments) go before the keys
    phon = _Rows(fr, ("symbol", "viseme", "start_frame", "end_frame"),
                 [(p.symbol, int(p.viseme), p.start, p.end) for p in timed])
    del timed
    diphones = _Rows(fr, ("from", "to", "start_frame", "end_frame"),
                     [(d.first, d.second, d.start, d.end) for d in plan.diphones])
    del plan
    return [("version", VERSION), ("fps", _num(fps)), ("start_frame", start_frame),
            ("channels", _channel_pairs(ctx.frames, store, mandatory, c.tolerance)), ("phonemes", iter(phon)),
            ("frames", _weight_items(ctx.frames, w_store) if w_store is not None else []),
            ("diphones", iter(diphones)), ("controls", c.as_dict()), ("merged", merged), ("pauses", pauses)]


class _Rows:
    """Items {name: value} of rows (text, int-or-text, sound time, sound time) kept as arrays (the texts coded
    into a small table); the times come out as frames (``fr``), exactly as from the original objects."""

    def __init__(self, fr, names, rows):
        self.fr, self.names = fr, names
        self.tables, self.cols = [], []
        for k, col in enumerate(zip(*rows) if rows else [()] * 4):
            if k < 2:
                table = list(dict.fromkeys(col))
                where = {v: i for i, v in enumerate(table)}
                self.tables.append(table)
                self.cols.append(np.array([where[v] for v in col], dtype=np.int32))
            else:
                self.cols.append(np.array(col, dtype=float))

    def __iter__(self):
        (t0, t1), (n0, n1, n2, n3) = self.tables, self.names
        start, fps = self.fr.keywords["start_frame"], self.fr.keywords["fps"]
        for a in range(0, len(self.cols[0]), FRAME_BLOCK):
            a0, a1, s, e = (col[a:a + FRAME_BLOCK].tolist() for col in self.cols)
            # round(start + t * fps, 3): _frame_of, inline
            yield from ({n0: t0[i], n1: t1[j], n2: round(start + x * fps, 3), n3: round(start + y * fps, 3)}
                        for i, j, x, y in zip(a0, a1, s, e))


def _frame_of(t: float, *, start_frame: int, fps: float) -> float:
    return round(start_frame + t * fps, 3)   # as _animate's table of sound time -> frame
