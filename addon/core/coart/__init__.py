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

animation_parts() gives the same document for a writer that encodes it a piece at a time (the CLI's
`animate --json`, issue 9.12): steps 3-4 run on chunks of frames (_Chunks: each chunk's kept frames are bit for
bit those of the whole clip), their results are kept rounded as step 5 and the frame weights read them (uint16),
and the keys are made a channel at a time while they are written; memory stays linear and a fraction of animate's.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from ..errors import LafalInputError
from ..gcpause import no_gc
from .. import phonemes
from . import constraints, dominance, hold, keys, leadin, segments, targets, timings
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
