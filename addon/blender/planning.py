"""Planning lines without touching the scene: timings, animation, curves, and where consecutive lines go.

``plan`` (one line whole), ``begin`` / ``with_animation`` (two phases, blender/staging.py), ``plan_lines`` (a
script on one face), ``curves_for`` (the per-shape-key curves). blender/line.py re-exports every name here, which
is how the rest of the add-on and the tests call them (``line.plan``).
"""
from __future__ import annotations

import math
import os

from ..core.errors import LafalAudioError, LafalInputError
from . import mapping, targets, timings_store
from .line import MAX_FRAME, LineRequest, Plan, check_line_id, check_start, guide_voice_name


def _animate(analysis, fps, start_frame, controls, frames="weights", strength=False):
    from ..core import coart
    kw = {k: v for k, v in controls.items() if v is not None}
    if strength:   # the gains inside one animation, not animate + re-animate (strength is on by default in the UI)
        from ..core.coart import strength as strength_mod
        return strength_mod.animate_with(analysis, fps=fps, start_frame=start_frame, frames=frames, **kw)
    return coart.animate(analysis, fps=fps, start_frame=start_frame, frames=frames, **kw)


def plan_from(req: LineRequest, analysis: dict, fps: float, sound_path: str = "", base: dict | None = None,
              edits: list | None = None, made_from: str = "edited timings") -> Plan:
    """A plan from given timings (Update Line, imports): no text analysis and no aligning; the sound, if any,
    is the one given (kept as it is)."""
    check_line_id(req.line_id)
    check_start(req.line_id, req.start_frame)
    animation = _animate(analysis, fps, req.start_frame, dict(req.controls), strength=bool(req.strength))
    warnings = list(analysis.get("warnings") or []) + list(animation.get("warnings") or [])
    return Plan(req, analysis, animation, fps, sound_path, [], list(dict.fromkeys(warnings)),
                base=base if base is not None else analysis, edits=list(edits or []), made_from=made_from)


def plan(req: LineRequest, fps: float, frames: str = "weights") -> Plan:
    """``frames="none"``: no per-frame class weights (only viseme:<class> mapping rows read them)."""
    p = timed(req, fps)
    animation = _animate(p.analysis, fps, req.start_frame, dict(req.controls), frames, strength=bool(req.strength))
    return with_animation(p, animation)


def with_animation(p: Plan, animation: dict) -> Plan:
    """The planned line with its animation (and the animation's warnings)."""
    p.animation = animation
    p.warnings = list(dict.fromkeys(p.warnings + list(animation.get("warnings") or [])))
    return p


def begin(req: LineRequest, fps: float, frames: str = "weights"):
    """plan() up to the animation's keys: (Plan without animation, coart.Pending); ``with_animation(p,
    coart.finish_many([...])[i])`` completes it (blender/cast.py plans a script this way: its keys together)."""
    from ..core import coart
    p = timed(req, fps)
    kw = {k: v for k, v in dict(req.controls).items() if v is not None}
    if req.strength:
        from ..core.coart import strength as strength_mod
        return p, strength_mod.begin_with(p.analysis, fps=fps, start_frame=req.start_frame, frames=frames, **kw)
    return p, coart.begin(p.analysis, fps=fps, start_frame=req.start_frame, frames=frames, **kw)


def timed(req: LineRequest, fps: float) -> Plan:
    """The line's timings (text analysis, aligned recording or guide voice), its animation still None."""
    from ..core import analyze, audio
    text = checked_request(req)
    info, warnings = [], []
    sound_path = ""
    lexicon = None
    if req.lexicon:
        from ..core.lang.evowel import ELexicon
        lexicon = ELexicon(user_path=req.lexicon)   # LafalDataError with file and line when malformed
    if req.audio:
        path = os.path.abspath(req.audio)
        if not os.path.exists(path):
            raise LafalAudioError(f"The recording {req.audio} does not exist.")
        if not os.path.isfile(path):
            raise LafalAudioError(f"The recording {req.audio} is not a regular file (a folder, a pipe or a device).")
        analysis = audio.align(path, analyze.analyze(text, lexicon=lexicon))
        sound_path = path
    elif req.guide_voice:
        # speak() creates the folder and turns a failure into one LafalAudioError sentence
        sound_path = os.path.join(req.audio_dir or os.getcwd(), guide_voice_name(req))
        kw = {"rate": req.rate, "voice": req.voice}
        if req.pitch is not None:
            if not isinstance(req.pitch, (int, float)) or not 0 <= req.pitch <= 99:   # also nan and inf
                raise LafalInputError(f"The guide voice pitch must be between 0 and 99, not {req.pitch!r}.")
            kw["pitch"] = int(round(req.pitch))
        analysis = audio.speak(analyze.analyze(text, rate=req.rate, lexicon=lexicon), sound_path, **kw)
        info.append(f"Guide voice written to {sound_path}.")
    else:
        analysis = analyze.analyze(text, rate=req.rate, lexicon=lexicon)
        info.append("No recording and no guide voice: keys only, no sound strip.")
    warnings += list(analysis.get("warnings") or [])
    return Plan(req, analysis, None, fps, sound_path, info, list(dict.fromkeys(warnings)))


def checked_request(req: LineRequest) -> str:
    """The line's text, after the checks made before its timings (empty text, line id, start frame)."""
    text = (req.text or "").strip()
    if not text:
        raise LafalInputError("The dialogue text is empty; type the line to lip-sync.")
    check_line_id(req.line_id)
    check_start(req.line_id, req.start_frame)
    return text


def limits(obj) -> dict:
    return {kb.name: (kb.slider_min, kb.slider_max) for kb in obj.data.shape_keys.key_blocks}


def curves_for(obj, p: Plan, rows) -> dict:
    """The per-shape-key curves of a planned line (no scene change); error when the mapping yields nothing."""
    curves = targets.curves_for(obj, p, rows) if targets.is_other(obj) else \
        mapping.key_curves(p.animation, rows, limits(obj))
    return checked_curves(p, curves)


def frame_bounds(curves: dict) -> tuple[float, float]:
    """(first, last) key frame of ``curves`` {name: (frames, values)}: each curve's frames are its F-curve's keys,
    in increasing order (a line's 16 curves: 32 numpy reductions a line were a part of writing 10,000 lines)."""
    lo = min(float(f[0]) for f, _ in curves.values() if len(f))
    hi = max(float(f[-1]) for f, _ in curves.values() if len(f))
    return lo, hi


def checked_curves(p: Plan, curves: dict) -> dict:
    """``curves``, or a LafalInputError when the mapping gave none or they leave Blender's frame range."""
    if not curves:
        raise LafalInputError(f"The mapped channels give no curves for line {p.request.line_id}; check the mapping.")
    lo, hi = frame_bounds(curves)
    if lo < -MAX_FRAME or hi > MAX_FRAME:    # checked before anything is written
        raise LafalInputError(f"Line {p.request.line_id} would run to frames {lo:.0f}..{hi:.0f}, outside Blender's "
                              f"frame range (-{MAX_FRAME}..{MAX_FRAME}); start it earlier.")
    return curves


GAP_S = 0.5  # silence between consecutive lines that have no start frame of their own


def frames_for(rows) -> str:
    """The per-frame class weights only feed viseme:<class> rows; without them the animation is far smaller."""
    return "weights" if any(str(src).startswith(mapping.VISEME_PREFIX) for src, _, _ in rows) else "none"


def plan_lines(reqs, fps: float, obj, rows, first_start: int, progress=None, staged: bool = True,
               pool=None, slim: bool = False, report: bool = False) -> list[tuple[Plan, dict]]:
    """Plan several lines (no scene change). A request whose ``start_frame`` is None follows the previous line
    after GAP_S seconds; ``progress(i)`` is called after each line. ``staged``: in two phases
    (blender/staging.py), the same plans as one line at a time (``staged=False``)."""
    if staged:
        return [(p, c) for _, _, p, c in stage_lines(reqs, fps, obj, rows, first_start, progress, pool, slim,
                                                     report).done()]
    frames = frames_for(rows)
    plans, next_start, spans = [], first_start, []
    for i, req in enumerate(reqs):
        if req.start_frame is None:
            req.start_frame = next_start
        p = plan(req, fps, frames)
        timings_store.carry_edits(obj, p)   # the animator's stored edits onto the new timings (issue 12)
        curves = curves_for(obj, p, rows)
        end = max(float(f.max()) for f, _ in curves.values())
        next_start = _placed(spans, i, req, end, p.analysis.get("duration", 0), fps)
        plans.append((p, curves))
        if progress is not None:
            progress(i + 1)
    _warn_overlaps(spans, [p.request for p, _ in plans], lambda i, text: plans[i][0].warnings.append(text))
    return plans


def stage_lines(reqs, fps: float, obj, rows, first_start: int, progress=None, pool=None, slim: bool = False,
                report: bool = False):
    """plan_lines (staged) up to placing the lines: the staging.Stager, whose ``done()`` gives the plans in
    order (``done(n)``: the first n; with a pool the rest are still being made in the workers meanwhile)."""
    from . import staging
    stage = staging.Stager(fps, pool, slim, report, place_first=True)
    stage.analyse_ahead(reqs)
    next_start, spans = first_start, []
    for i, req in enumerate(reqs):
        if req.start_frame is None:
            req.start_frame = next_start
        end, duration = stage.add(req, obj, rows)
        next_start = _placed(spans, i, req, end, duration, fps)
        if progress is not None:
            progress(i + 1)
    _warn_overlaps(spans, reqs, stage.warn)
    return stage


def _placed(spans, i, req, end, duration, fps) -> int:
    """Record line i's span; the start frame of a line that follows it."""
    dur_end = req.start_frame + duration * fps
    spans.append((req.start_frame, dur_end, i))
    return int(math.ceil(max(end, dur_end) + GAP_S * fps))


def _warn_overlaps(spans, reqs, warn) -> None:
    """An explicit start inside another line: both tracks play there (``warn(i, sentence)`` for line i). Sorted
    by start, each line is checked against the earlier-starting line that reaches furthest (n log n, not all
    pairs: 10,000 shots)."""
    reach = None   # (end, index) of the furthest-reaching line so far
    for a, b, i in sorted(spans):
        if reach is not None and a < reach[0]:
            j = reach[1]
            later, other = (i, j) if i > j else (j, i)
            oa, ob, _ = spans[other]
            req = reqs[later]
            warn(later, overlap_warning(req, reqs[other].line_id, oa, ob, req.blend))
        if reach is None or b > reach[0]:
            reach = (b, i)


# What two lines do where both play depends on the blend of the later one (its track lies above the other's):
# ADD (the default) adds both lines' shape-key values, REPLACE shows only the later line, COMBINE combines them.
_OVERLAP = {"ADD": "with Add blending both lines' shapes add up where both play.",
            "REPLACE": "with Replace blending the later line's track wins where both play.",
            "COMBINE": "with Combine blending both lines' shapes combine where both play."}


def overlap_warning(req: LineRequest, other_id, a: float, b: float, blend: str) -> str:
    """The sentence for line ``req`` starting inside line ``other_id`` (frames ``a``–``b``), true for ``blend``
    (data/translations_id.tsv has a row per blend mode)."""
    return (f"Line {req.line_id} (from frame {req.start_frame}) overlaps line {other_id} (frames {a:.0f}–{b:.0f}); "
            + _OVERLAP.get(blend, _OVERLAP["ADD"]))
