"""coart.animate: the passes (run_passes) and the ANIMATION JSON of one line; animate_many: of many lines, their
keys made together (coart/manykeys.py). Split out of coart/__init__.py (whose docstring describes the passes)."""
from __future__ import annotations

import functools
import math

import numpy as np

from ..errors import LafalInputError
from ..gcpause import no_gc
from . import constraints, dominance, keys, leadin, segments, targets, timings
from .chunks import _Chunks
from .controls import Controls, check_fps, make_controls
from .frames import FrameContext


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


@functools.lru_cache(maxsize=64)
def _target_table(controls: Controls) -> dict:
    return {}


def _target_of(controls: Controls):
    """unit -> _scaled(unit, controls) through a plain dict per controls: the passes ask for targets a few dozen
    times a line, and each lru_cache look-up with the controls as key hashes all of their fields."""
    table = _target_table(controls)

    def target_of(unit: str) -> np.ndarray:
        out = table.get(unit)
        if out is None:
            out = table[unit] = _scaled(unit, controls)
        return out
    return target_of


def run_passes(analysis: dict, fps: float, start_frame: int, controls: Controls, keep_blended: bool = True, *,
               gains: dict | None = None) -> dict:
    """All passes; returns the intermediate results (for tests and the report; "blended", the values before the
    constraints, is None unless ``keep_blended``). ``gains``: strength.syllable_gains(...) (F, issue 13)."""
    timed, plan, ctx = _front(analysis, fps, start_frame, controls)
    scaled = _target_of(controls)
    if gains is None and not keep_blended:   # a long silent lead-in is not computed (coart/leadin.py, S)
        margin = _Chunks(timed, plan, ctx, controls, 0).margin
        g = leadin.gap(plan, ctx, controls, margin)
        if g is not None:
            def run(sub):
                v, w = dominance.blend(plan.segments, ctx=sub, controls=controls, target_of=scaled)
                return v, w, constraints.apply(v, w, ctx=sub, timed=timed, plan=plan, controls=controls,
                                               target_of=scaled)
            values, cls_w, mandatory, closure_frames = leadin.passes(ctx, g, margin, run)
            return {"timed": timed, "plan": plan, "context": ctx, "frames": ctx.frames, "values": values,
                    "blended": None, "class_weights": cls_w, "mandatory": mandatory,
                    "closure_frames": closure_frames}
    values, cls_w = dominance.blend(plan.segments, ctx=ctx, controls=controls, target_of=scaled)
    if gains is not None:   # strength from the voice: before the constraints, which re-impose closures and clamp
        values *= _frame_gains(gains, ctx, controls)
    blended = values.copy() if keep_blended else None
    fixed = constraints.apply(values, cls_w, ctx=ctx, timed=timed, plan=plan, controls=controls, target_of=scaled)
    return {"timed": timed, "plan": plan, "context": ctx, "frames": ctx.frames, "values": values,
            "blended": blended, "class_weights": cls_w, "mandatory": fixed.mandatory,
            "closure_frames": fixed.closure_frames}


def _front(analysis: dict, fps: float, start_frame: int, controls: Controls):
    """Passes 0-1 and the frames: (timed, plan, ctx)."""
    timed = timings.read(analysis)
    plan = segments.plan(timed, total=timings.duration(analysis, timed), controls=controls, fps=fps,
                         long_pauses=timings.long_pauses(analysis))
    return timed, plan, FrameContext.covering(plan.end_time, fps, start_frame)


def _frame_gains(gains: dict, ctx: FrameContext, controls: Controls) -> np.ndarray:
    from .strength import frame_gains
    return frame_gains(gains, ctx, targets.channels(), controls.anticipation)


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


def checked(fps, start_frame, frames: str, controls: dict):
    """(fps, start frame, Controls) of an animate/begin call, or the LafalInputError of the first bad one."""
    if frames not in ("weights", "none"):
        raise LafalInputError(f"frames must be 'weights' or 'none', not {frames!r}.")
    return check_fps(fps), _check_start(start_frame), make_controls(**controls)


def animate(analysis: dict, fps: float = 24.0, start_frame: int = 1, frames: str = "weights", *,
            gains: dict | None = None, **controls) -> dict:
    """ANIMATION JSON for an ANALYSIS dict (docs/ARCHITECTURE.md). Controls: see coart.controls.Controls.
    ``frames="none"`` leaves the per-frame class weights out ("frames": []): most of the size of a long clip."""
    fps, start_frame, c = checked(fps, start_frame, frames, controls)
    with no_gc():  # building ~10^6 small lists for an hour of dialogue (see core/gcpause.py)
        return _animate(analysis, fps, start_frame, c, frames == "weights", gains)


def _animate(analysis: dict, fps: float, start_frame: int, c: Controls, weights: bool = True,
             gains: dict | None = None) -> dict:
    p = _begin(analysis, fps, start_frame, c, weights, gains)
    return p.finish(keys.all_channel_keys(p.frames, p.values, p.mandatory, p.tolerance))


class Pending:
    """A line's ANIMATION JSON before its keys (pass 5): ``doc`` (its "channels" still None), and what the keys are
    made from. ``last_frame``: the frame of every channel's last key (a channel's first and last frames are always
    keys), known before the keys are made, so a caller can place the next line before finishing this one."""
    __slots__ = ("doc", "frames", "values", "mandatory", "tolerance", "later")

    def __init__(self, doc, frames, values, mandatory, tolerance, later=None):
        self.doc, self.frames, self.values, self.mandatory, self.tolerance = doc, frames, values, mandatory, tolerance
        self.later = later   # (timed, plan, ctx, controls, gains): passes 3-4 still to run (finish_many batches them)

    @property
    def last_frame(self) -> float:
        return float(self.frames[-1])

    def finish(self, channel_keys: list) -> dict:
        """The document with the channels' keys (keys.all_channel_keys of this line); lets the arrays go."""
        self.doc["channels"] = dict(zip(targets.channels(), channel_keys))
        self.frames = self.values = self.mandatory = None
        return self.doc


def _begin(analysis: dict, fps: float, start_frame: int, c: Controls, weights: bool = True,
           gains: dict | None = None, defer: bool = False, front=None) -> Pending:
    later = None
    if defer and not weights:   # passes 3-4 wait for finish_many, which blends many lines at once
        if front is not None:   # (timed, plan) of _front for this analysis, fps and controls: they do not depend
            timed, plan = front[:2]   # on the start frame, only the frames do
            ctx = FrameContext.covering(plan.end_time, fps, start_frame)
        else:
            timed, plan, ctx = _front(analysis, fps, start_frame, c)
        # without gains, run_passes skips a long silent lead-in (leadin.gap): such a line is not deferred (gap()
        # with margin 0 is None whenever it is None with run_passes' margin, which only narrows the gap)
        if gains is None and leadin.gap(plan, ctx, c, 0) is not None:
            r = run_passes(analysis, fps, start_frame, c, keep_blended=False)
        else:
            r = {"timed": timed, "plan": plan, "frames": ctx.frames, "values": None, "mandatory": None,
                 "class_weights": None}
            later = (timed, plan, ctx, c, gains)
    else:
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
    doc = {
        "version": VERSION, "fps": _num(fps), "start_frame": start_frame, "channels": None, "phonemes": phon,
        "frames": frame_list,
        # extras (consumers ignore what they don't know)
        "diphones": diphones,
        "controls": c.as_dict(),
        "merged": merged,
        "pauses": pauses,   # pauses between phonemes and whether they relax to rest (the report reads them)
    }
    return Pending(doc, frames, r.pop("values"), r.pop("mandatory"), c.tolerance, later)


def begin(analysis: dict, fps: float = 24.0, start_frame: int = 1, frames: str = "weights", *,
          gains: dict | None = None, front: tuple | None = None, **controls) -> Pending:
    """animate() up to its keys: ``finish_many([begin(...), ...])`` is ``[animate(...), ...]``, the keys of all the
    lines made together (coart/manykeys.py). Same arguments and errors as animate(). ``front``: (timed, plan) of
    ``_front(analysis, fps, any start frame, controls)`` for this same analysis, fps and controls, made already
    (a caller that measured the line first): not made again (used with frames="none")."""
    fps, start_frame, c = checked(fps, start_frame, frames, controls)
    with no_gc():
        return _begin(analysis, fps, start_frame, c, frames == "weights", gains, defer=True, front=front)


def finish_many(pending: list) -> list[dict]:
    """The ANIMATION dicts of begin()'s results, in order, their keys made in a few batches for all of them."""
    from .manykeys import many_channel_keys
    with no_gc():
        _later_passes([p for p in pending if p.later is not None])
        done = many_channel_keys([(p.frames, p.values, p.mandatory, p.tolerance) for p in pending])
        return [p.finish(k) for p, k in zip(pending, done)]


def _later_passes(pending: list) -> None:
    """Passes 3-4 of the deferred lines (begin with no frame weights): their dominance blends in batches
    of lines sharing controls (coart/manyblend.py), then each line's gains and constraints, as run_passes."""
    from .manyblend import blend_many
    by_controls: dict = {}
    for p in pending:
        by_controls.setdefault(p.later[3], []).append(p)
    for c, group in by_controls.items():
        scaled = _target_of(c)
        blended = blend_many([(p.later[1].segments, p.later[2]) for p in group], controls=c, target_of=scaled)
        lines = []
        for p, values in zip(group, blended):
            timed, plan, ctx, _, gains = p.later
            if gains is not None:
                values *= _frame_gains(gains, ctx, c)
            lines.append((values, None, ctx, timed, plan))   # no class weights: not wanted (frames="none")
        for p, (values, *_), fixed in zip(group, lines, constraints.apply_many(lines, controls=c, target_of=scaled)):
            p.values, p.mandatory, p.later = values, fixed.mandatory, None


def animate_many(analyses, fps: float = 24.0, start_frames=1, frames: str = "weights", **controls) -> list[dict]:
    """[animate(a, fps, s, frames, **controls) for a, s in zip(analyses, start_frames)] (``start_frames``: one
    per line, or one for all), the same dicts, made faster: the keys of all lines together."""
    analyses = list(analyses)
    starts = [start_frames] * len(analyses) if isinstance(start_frames, (int, float)) else list(start_frames)
    with no_gc():   # once for the batch (the collector re-enabled after each line runs over all lines before it)
        return finish_many([begin(a, fps, s, frames, **controls) for a, s in zip(analyses, starts, strict=True)])
