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
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..errors import LafalInputError
from ..gcpause import no_gc
from . import constraints, dominance, keys, segments, targets, timings
from .controls import Controls, check_fps, make_controls
from .frames import FrameContext
from .report import format_report, report

__all__ = ["animate", "animation_parts", "report", "format_report", "Controls", "make_controls", "run_passes"]


def _check_start(start_frame) -> int:
    if isinstance(start_frame, bool) or not isinstance(start_frame, (int, float)) \
            or not math.isfinite(start_frame) or float(start_frame) != int(start_frame):
        raise LafalInputError(f"The start frame must be a whole number, not {start_frame!r}.")
    return int(start_frame)


@functools.lru_cache(maxsize=4096)
def _scaled(unit: str, controls: Controls) -> np.ndarray:
    """A phoneme's target after the controls (cached across calls: a batch of lines shares its controls)."""
    out = targets.scale(targets.phoneme_target(unit), controls)
    out.setflags(write=False)
    return out


def run_passes(analysis: dict, fps: float, start_frame: int, controls: Controls, keep_blended: bool = True, *,
               gains: dict | None = None) -> dict:
    """All passes; returns the intermediate results (for tests and the report; "blended", the values before the
    constraints, is None unless ``keep_blended``). ``gains``: strength.syllable_gains(...) (F, issue 13)."""
    timed = timings.read(analysis)
    plan = segments.plan(timed, total=timings.duration(analysis, timed), controls=controls, fps=fps,
                         long_pauses=timings.long_pauses(analysis))
    ctx = FrameContext.covering(plan.end_time, fps, start_frame)
    scaled = functools.partial(_scaled, controls=controls)
    values, cls_w = dominance.blend(plan.segments, ctx=ctx, controls=controls, target_of=scaled)
    if gains is not None:   # strength from the voice: before the constraints, which re-impose closures and clamp
        from .strength import frame_gains
        values *= frame_gains(gains, ctx, targets.channels(), controls.anticipation)
    blended = values.copy() if keep_blended else None
    fixed = constraints.apply(values, cls_w, ctx=ctx, timed=timed, plan=plan, controls=controls, target_of=scaled)
    return {"timed": timed, "plan": plan, "context": ctx, "frames": ctx.frames, "values": values,
            "blended": blended, "class_weights": cls_w, "mandatory": fixed.mandatory,
            "closure_frames": fixed.closure_frames}


# The ANIMATION JSON's "version": bumped when the format changes incompatibly (docs/ARCHITECTURE.md).
VERSION = 1

FRAME_BLOCK = 1 << 15  # frames converted to Python lists at a time (bounds the temporaries)


def _frame_list(frames: np.ndarray, cls_w: np.ndarray) -> list[dict]:
    """[{"frame", "weights": ten class weights rounded to 3 decimals}], built a block at a time with shared float
    objects (the same values as np.round(cls_w, 3).tolist(), at a fraction of the memory)."""
    out: list[dict] = []
    n_c = cls_w.shape[1]
    for a in range(0, len(frames), FRAME_BLOCK):
        flat = keys.rounded_floats(cls_w[a:a + FRAME_BLOCK].ravel(), 3, 1000)
        out.extend({"frame": f, "weights": flat[k:k + n_c]}
                   for f, k in zip(frames[a:a + FRAME_BLOCK].tolist(), range(0, len(flat), n_c)))
    return out


def _num(x: float):
    return int(x) if float(x).is_integer() else x


def animate(analysis: dict, fps: float = 24.0, start_frame: int = 1, frames: str = "weights", *,
            gains: dict | None = None, **controls) -> dict:
    """ANIMATION JSON for an ANALYSIS dict (docs/ARCHITECTURE.md). Controls: see coart.controls.Controls.
    ``frames="none"`` leaves the per-frame class weights out ("frames": []): most of the size of a long clip."""
    if frames not in ("weights", "none"):
        raise LafalInputError(f"frames must be 'weights' or 'none', not {frames!r}.")
    fps = check_fps(fps)
    start_frame = _check_start(start_frame)
    c = make_controls(**controls)
    with no_gc():  # building ~10^6 small lists for an hour of dialogue (see core/gcpause.py)
        return _animate(analysis, fps, start_frame, c, frames == "weights", gains)


def _animate(analysis: dict, fps: float, start_frame: int, c: Controls, weights: bool = True,
             gains: dict | None = None) -> dict:
    r = run_passes(analysis, fps, start_frame, c, keep_blended=False, gains=gains)
    # each part of the result is built from what it needs, which is then let go: a long clip's per-segment
    # objects and per-frame arrays do not stay alive next to the lists of the result (the peak is the result)
    timed, plan = r.pop("timed"), r.pop("plan")
    dip = plan.diphones
    # sound time -> frame, once per distinct time (phoneme boundaries repeat as diphone boundaries)
    times = {t for p in timed for t in (p.start, p.end)} | {t for d in dip for t in (d.start, d.end)} \
        | {t for g in plan.gaps for t in (g.start, g.end)}
    fr = {t: round(start_frame + t * fps, 3) for t in times}
    del times
    phon = [{"symbol": p.symbol, "viseme": int(p.viseme), "start_frame": fr[p.start], "end_frame": fr[p.end]}
            for p in timed]
    diphones = [{"from": d.first, "to": d.second, "start_frame": fr[d.start], "end_frame": fr[d.end]} for d in dip]
    merged = [timed[i].symbol + f"@{fr[timed[i].start]}" for i in plan.merged]
    pauses = [{"start_frame": fr[g.start], "end_frame": fr[g.end], "rest": g.rests} for g in plan.gaps]
    del timed, plan, dip, fr
    frames = r["frames"]
    cls_w = r.pop("class_weights")
    frame_list = _frame_list(frames, cls_w) if weights else []
    del cls_w
    channels = dict(zip(targets.channels(), keys.all_channel_keys(frames, r.pop("values"), r.pop("mandatory"),
                                                                 c.tolerance)))
    return {
        "version": VERSION, "fps": _num(fps), "start_frame": start_frame, "channels": channels, "phonemes": phon,
        "frames": frame_list,
        # extras (consumers ignore what they don't know)
        "diphones": diphones,
        "controls": c.as_dict(),
        "merged": merged,
        "pauses": pauses,   # pauses between phonemes and whether they relax to rest (the report reads them)
    }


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


def _rounded_passes(timed, plan, ctx: FrameContext, c: Controls, weights: bool):
    """Pass 3 and 4 (as run_passes), their results kept rounded as the keys and frame weights read them:
    (values _Rounded, mandatory (frames, C) bool, class weights _Rounded or None). The float arrays are let go
    as soon as they are stored."""
    scaled = functools.partial(_scaled, controls=c)
    values, cls_w = dominance.blend(plan.segments, ctx=ctx, controls=c, target_of=scaled)
    fixed = constraints.apply(values, cls_w, ctx=ctx, timed=timed, plan=plan, controls=c, target_of=scaled)
    rows = slice(0, ctx.count)
    store = _Rounded(ctx.count, values.shape[1], keys.DECIMALS)
    store.put(rows, values)
    del values
    w_store = None
    if weights:
        w_store = _Rounded(ctx.count, cls_w.shape[1], 3)
        w_store.put(rows, cls_w)
    return store, fixed.mandatory, w_store


KEYS_TOGETHER = keys.BLOCK   # frames up to which all channels' keys are made in one call (tests lower it)


def _channel_pairs(frames, store: _Rounded, mandatory: np.ndarray, tolerance: float):
    """(channel name, keys) in channel order, computed a block of channels at a time: all of them at once for a
    short clip (all_channel_keys' own batches), one at a time for a long one (as all_channel_keys does itself)."""
    names = targets.channels()
    n = len(frames)
    per = len(names) if n <= KEYS_TOGETHER else 1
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


def animation_parts(analysis: dict, fps: float = 24.0, start_frame: int = 1, frames: str = "weights",
                    **controls) -> list[tuple[str, object]]:
    """animate()'s document as (key, value) pairs in its order, for a writer that encodes it a piece at a time
    (commands.write_json_line): the values of "channels" (an iterator of (name, keys) pairs), "phonemes",
    "frames" and "diphones" (iterators of items) are made while they are written. The same JSON as animate(),
    at a fraction of the memory: the per-frame results are kept rounded (uint16) and the keys made a channel at a
    time; a caller that passes the analysis without keeping it lets it go once it is read."""
    if frames not in ("weights", "none"):
        raise LafalInputError(f"frames must be 'weights' or 'none', not {frames!r}.")
    fps = check_fps(fps)
    start_frame = _check_start(start_frame)
    c = make_controls(**controls)
    with no_gc():
        timed = timings.read(analysis)
        total, long_pauses = timings.duration(analysis, timed), timings.long_pauses(analysis)
        del analysis
        plan = segments.plan(timed, total=total, controls=c, fps=fps, long_pauses=long_pauses)
        ctx = FrameContext.covering(plan.end_time, fps, start_frame)
        store, mandatory, w_store = _rounded_passes(timed, plan, ctx, c, frames == "weights")
    dip, gaps, merged_i = plan.diphones, plan.gaps, plan.merged
    del plan                                # the segments (the largest part of the plan) go
    fr = functools.partial(_frame_of, start_frame=start_frame, fps=fps)
    phon = ({"symbol": p.symbol, "viseme": int(p.viseme), "start_frame": fr(p.start), "end_frame": fr(p.end)}
            for p in timed)
    diphones = ({"from": d.first, "to": d.second, "start_frame": fr(d.start), "end_frame": fr(d.end)} for d in dip)
    merged = [timed[i].symbol + f"@{fr(timed[i].start)}" for i in merged_i]
    pauses = [{"start_frame": fr(g.start), "end_frame": fr(g.end), "rest": g.rests} for g in gaps]
    return [("version", VERSION), ("fps", _num(fps)), ("start_frame", start_frame),
            ("channels", _channel_pairs(ctx.frames, store, mandatory, c.tolerance)), ("phonemes", phon),
            ("frames", _weight_items(ctx.frames, w_store) if w_store is not None else []),
            ("diphones", diphones), ("controls", c.as_dict()), ("merged", merged), ("pauses", pauses)]


def _frame_of(t: float, *, start_frame: int, fps: float) -> float:
    return round(start_frame + t * fps, 3)   # as _animate's table of sound time -> frame
