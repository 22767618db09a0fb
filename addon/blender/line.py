"""One dialogue line from plain values to the scene: plan (core only, no scene change) then write (bpy).

Operators and the batch front end both go through ``plan`` → ``write``. Everything that can fail on bad input
fails in ``validate_target`` or ``plan``, before the scene is touched.
"""
from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass, field

from ..core.errors import LafalAudioError, LafalError, LafalInputError
import bpy

from . import compat, keys, life as life_mod, mapping, markers, scene as scene_mod, sound, targets, timings_store



@dataclass
class LineRequest:
    line_id: str
    text: str
    start_frame: int | None = 1    # None: right after the previous line (plan_lines)
    audio: str = ""                # a recording of the line (aligned to the text)
    guide_voice: bool = False      # no recording: speak the line with the guide voice
    voice: str = "female"
    pitch: float | None = None
    rate: float = 1.0
    audio_dir: str = ""            # where the guide voice WAV goes
    controls: dict = field(default_factory=dict)
    markers: str = ""              # "" (none), "words" or "syllables" (True means "words")
    lexicon: str = ""              # a user lexicon TSV (word<TAB>respelling) over the built-in one
    blend: str = "ADD"             # how the line's NLA strip mixes: ADD (default), REPLACE, COMBINE (keys.py)
    pack_sound: bool = False       # pack the line's sound into the .blend
    # F (issue 13); None = the character's / scene's setting (blender/life.py wants_life, wants_captions)
    life: bool | None = None       # blinks, brows, head motion on their own tracks
    life_seed: int | None = None
    strength: bool = False         # jaw/lip strength per syllable from the voice (core/coart/strength.py)
    captions: bool | None = None   # caption strips in the "<scene> · captions" video scene (blender/captions.py)


@dataclass
class Plan:
    request: LineRequest
    analysis: dict
    animation: dict
    fps: float
    sound_path: str = ""
    info: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    base: dict | None = None       # the timings before the animator's edits (timings_store keeps both)
    edits: list = field(default_factory=list)
    made_from: str = ""            # "text", "guide voice", "recording", "import: pg2", "edited timings"…
    report: list | None = None     # the lip-sync report lines, when made with the keys (blender/staging.py)


def validate_target(obj) -> None:
    """Raise LafalInputError with a sentence when ``obj`` cannot receive lip sync."""
    if obj is None:
        raise LafalInputError("Choose a target object: select the face mesh or set it in the Lafal panel.")
    if targets.is_other(obj):   # D2: armatures, Grease Pencil and image-set mouths (blender/targets.py)
        return
    if obj.type != "MESH":
        raise LafalInputError(f"The target {obj.name!r} is a {obj.type.lower()}, not a mesh with shape keys.")
    sk = obj.data.shape_keys
    if sk is None or len(sk.key_blocks) < 2:
        raise LafalInputError(f"The mesh {obj.name!r} has no shape keys to animate; add Lafal's face or a rig "
                              "with mouth shape keys.")
    if obj.library is not None:   # linked as it is: nothing written here would be saved
        raise LafalInputError(f"The face {obj.name!r} is linked from {obj.library.filepath} and cannot be animated "
                              "in this file; make a library override (Object > Library Override > Make) and "
                              "generate again.")
    if not sk.is_editable and obj.data.library is None:
        raise LafalInputError(f"The shape keys of {obj.name!r} cannot be edited in this file; make the mesh local "
                              "(Object > Relations > Make Local) and generate again.")


def make_editable(obj) -> str | None:
    """A face whose object is local or a library override but whose mesh is still linked: override the mesh too,
    so its shape keys (and Lafal's NLA tracks on them) can be edited and are saved with this file. Returns a note
    for the user, or None when nothing had to change. Call once, after planning, before the first write."""
    if obj.type != "MESH" or obj.data.library is None:
        return None
    lib = obj.data.library.filepath
    try:
        obj.data = obj.data.override_create(remap_local_usages=True)
    except (RuntimeError, AttributeError, TypeError):
        pass
    if obj.data.library is not None or not obj.data.shape_keys.is_editable:
        raise LafalInputError(f"The mesh of {obj.name!r} is linked from {lib} and could not be overridden; make "
                              "it local (Object > Relations > Make Local) and generate again.")
    return f"The mesh of {obj.name} was linked from {lib}: Lafal made it a library override so its shape keys " \
           "can be animated and saved in this file."


def undo_editable(obj, mesh) -> None:
    """Take back make_editable: ``obj`` shows the linked ``mesh`` again and the override (with its Key) goes."""
    made = obj.data
    if made is not None and made != mesh:
        made.user_remap(mesh)
        bpy.data.meshes.remove(made)


def mapped_rows(obj, rows) -> list[tuple[str, str, float]]:
    """Rows whose key exists on the mesh; error when none remain."""
    names = set(targets.mapped_names(obj) if targets.is_other(obj) else obj.data.shape_keys.key_blocks.keys())
    ok = [(s, k, w) for s, k, w in rows if k in names]
    if not ok:
        raise LafalInputError(f"No Lafal channel is mapped to a shape key of {obj.name!r}; run Auto-match or "
                              "pick a rig preset.")
    return ok


def guide_voice_name(req: LineRequest) -> str:
    """A file name of its own for the line's guide voice: the readable id plus a hash of everything that makes
    the sound (id, text, voice, pitch, rate, lexicon), so two lines, two shots or two .blend files writing into
    one folder never share or overwrite a WAV ("sc 1" and "sc_1" differ too)."""
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in str(req.line_id))[:40]
    key = "\x1f".join(map(str, (req.line_id, req.text, req.voice, req.pitch, req.rate, req.lexicon)))
    return f"lafal_{safe}_{hashlib.sha1(key.encode('utf-8')).hexdigest()[:10]}.wav"


# Blender's frame range (MAXFRAME / MINAFRAME in DNA_scene_types.h): keys beyond it cannot be placed
MAX_FRAME = 1048574


def check_line_id(line_id) -> str:
    """Any id a user types is fine (Lafal finds its tracks by a property, not by name) except a blank one."""
    lid = str(line_id)
    if not lid.strip():
        raise LafalInputError("The line id is empty; give the line a name (any text).")
    return lid


def check_start(line_id, start_frame) -> None:
    if start_frame is not None and not -MAX_FRAME <= start_frame <= MAX_FRAME:
        raise LafalInputError(f"Line {line_id} starts at frame {start_frame}, outside Blender's frame range "
                              f"(-{MAX_FRAME}..{MAX_FRAME}).")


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


def begin(req: LineRequest, fps: float, frames: str = "weights", analysed=None):
    """plan() up to the animation's keys: (Plan without animation, coart.Pending); ``with_animation(p,
    coart.finish_many([...])[i])`` completes it (blender/cast.py plans a script this way: its keys together)."""
    from ..core import coart
    p = timed(req, fps, analysed)
    kw = {k: v for k, v in dict(req.controls).items() if v is not None}
    if req.strength:
        from ..core.coart import strength as strength_mod
        return p, strength_mod.begin_with(p.analysis, fps=fps, start_frame=req.start_frame, frames=frames, **kw)
    return p, coart.begin(p.analysis, fps=fps, start_frame=req.start_frame, frames=frames, **kw)


def timed(req: LineRequest, fps: float, analysed=None) -> Plan:
    """The line's timings (text analysis, aligned recording or guide voice), its animation still None.
    ``analysed``: a function giving the text's analysis made already (in a worker process, blender/staging.py),
    called where the analysis would be made here (a bad line fails at the same point)."""
    from ..core import analyze, audio
    text = (req.text or "").strip()
    if not text:
        raise LafalInputError("The dialogue text is empty; type the line to lip-sync.")
    check_line_id(req.line_id)
    check_start(req.line_id, req.start_frame)
    info, warnings = [], []
    sound_path = ""
    lexicon = None
    if req.lexicon and analysed is None:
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
        analysis = analysed() if analysed is not None else analyze.analyze(text, rate=req.rate, lexicon=lexicon)
        info.append("No recording and no guide voice: keys only, no sound strip.")
    warnings += list(analysis.get("warnings") or [])
    return Plan(req, analysis, None, fps, sound_path, info, list(dict.fromkeys(warnings)))


def limits(obj) -> dict:
    return {kb.name: (kb.slider_min, kb.slider_max) for kb in obj.data.shape_keys.key_blocks}


def curves_for(obj, p: Plan, rows) -> dict:
    """The per-shape-key curves of a planned line (no scene change); error when the mapping yields nothing."""
    curves = targets.curves_for(obj, p, rows) if targets.is_other(obj) else \
        mapping.key_curves(p.animation, rows, limits(obj))
    return checked_curves(p, curves)


def checked_curves(p: Plan, curves: dict) -> dict:
    """``curves``, or a LafalInputError when the mapping gave none or they leave Blender's frame range."""
    if not curves:
        raise LafalInputError(f"The mapped channels give no curves for line {p.request.line_id}; check the mapping.")
    lo = min(float(f.min()) for f, _ in curves.values())
    hi = max(float(f.max()) for f, _ in curves.values())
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
    from . import staging
    frames = frames_for(rows)
    stage = staging.Stager(fps, pool, slim, report) if staged else None
    if stage is not None:
        stage.analyse_ahead(reqs)
    plans, next_start, spans = [], first_start, []
    for i, req in enumerate(reqs):
        if req.start_frame is None:
            req.start_frame = next_start
        if stage is not None:
            end = stage.add(req, obj, rows)
            p = stage.out[-1][2]
        else:
            p = plan(req, fps, frames)
            timings_store.carry_edits(obj, p)   # the animator's stored edits onto the new timings (issue 12)
            curves = curves_for(obj, p, rows)
            end = max(float(f.max()) for f, _ in curves.values())
            plans.append((p, curves))
        dur_end = req.start_frame + p.analysis.get("duration", 0) * fps
        spans.append((req.start_frame, dur_end, i))
        next_start = int(math.ceil(max(end, dur_end) + GAP_S * fps))
        if progress is not None:
            progress(i + 1)
    if stage is not None:
        plans = [(p, c) for _, _, p, c in stage.done()]
    _warn_overlaps(plans, spans)
    return plans


def _warn_overlaps(plans, spans) -> None:
    """An explicit start inside another line: both tracks play there. Sorted by start, each line is checked
    against the earlier-starting line that reaches furthest (n log n, not all pairs: 10,000 shots)."""
    reach = None   # (end, index) of the furthest-reaching line so far
    for a, b, i in sorted(spans):
        if reach is not None and a < reach[0]:
            j = reach[1]
            later, other = (i, j) if i > j else (j, i)
            oa, ob, _ = spans[other]
            p = plans[later][0]
            p.warnings.append(overlap_warning(p.request, plans[other][0].request.line_id, oa, ob,
                                              p.request.blend))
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


def write(scene, obj, p: Plan, rows, curves: dict | None = None, run=None) -> dict:
    """Write a planned line: keys, sound strip, markers, frame range. Returns a summary.

    ``run``: the ``transaction.Run`` of a run of lines (generate, the batch): its ``begin`` parked the line's
    earlier version (and made a linked mesh editable), so a failure of any later line can bring the whole scene
    back (``transaction.write_lines``). Without one, the line replaces its earlier version at once (only its keys
    are all or nothing) and a mesh override made for it goes again if the write fails."""
    if run is not None:
        return _write(scene, obj, p, rows, curves, run.before_write(obj, p))
    mesh = obj.data
    note = make_editable(obj)   # a linked mesh under an override: override it first (nothing written yet)
    try:
        return _write(scene, obj, p, rows, curves, note)
    except BaseException:
        if note:
            undo_editable(obj, mesh)
        raise


def _write(scene, obj, p: Plan, rows, curves, note, packed=None) -> dict:
    """``packed``: (page action, (first, last), life or None, head control name or None) of a line a run packed
    (blender/packing.py): its keys (and head motion) are written already."""
    if note:
        p.info.append(note)
    key = targets.owner(obj)    # the mesh's Key; the object itself for rigs and 2D mouths (D2)
    curves = curves if curves is not None else curves_for(obj, p, rows)
    warnings = list(p.warnings)
    clash = keys.user_overlap(key, curves)
    if clash:
        warnings.append(f"Your own action on {key.name} also keys {', '.join(clash)}; your keys win there.")
    char = scene_mod.character_id(obj)   # strips and markers are found by character + line
    if packed is not None:
        act, (first, last) = packed[0], packed[1]
    else:
        act = targets.write_line(obj, p, rows, curves) if key is obj else \
            keys.write_line(key, p.request.line_id, curves, blend=p.request.blend,
                            action_name=f"{keys.track_name(p.request.line_id)} ({char})")   # actions are file-wide
        first, last = act.frame_range
    strip = None
    old_voices = _guide_voices(scene, p.request.line_id, char)
    if p.sound_path:
        strip = sound.add_line(scene, p.request.line_id, p.sound_path, p.request.start_frame,
                               p.analysis.get("duration"), character=char,
                               guide=bool(p.request.guide_voice and not p.request.audio), pack=p.request.pack_sound)
        last = max(last, compat.strip_span(strip)[1])   # 5.1: right_handle
    else:
        sound.remove_line(scene, p.request.line_id, char)
    _drop_unused_voices(old_voices - {os.path.abspath(p.sound_path)} if p.sound_path else old_voices)
    n_markers = 0
    kind = "words" if p.request.markers is True else (p.request.markers or "")
    if kind:
        at = lambda t: p.request.start_frame + t * p.fps  # noqa: E731
        words = p.analysis.get("words", [])
        if kind == "syllables":
            items = [(s["text"], at(s["start"])) for w in words for s in w["syllables"]]
        else:
            items = [(w["text"], at(w["start"])) for w in words]
        n_markers = markers.add_words(scene, key, p.request.line_id, items, char)
    else:
        markers.remove_line(scene, key, p.request.line_id)
    scene_mod.extend_range(scene, first, last)
    timings_store.remember(obj, p)   # the line's timings and edits, kept in the .blend (issue 12)
    learn = life_mod.after_write(scene, obj, p, packed[2] if packed else None,
                                 packed[3] if packed and len(packed) > 3 else None)   # life, captions (issue 13)
    n_keys = sum(len(f) for f, _ in curves.values())
    return {"line": p.request.line_id, "action": act.name, "frames": (first, last), "keys": n_keys,
            "shape_keys": len(curves), "strip": strip.name if strip else None, "markers": n_markers,
            "warnings": warnings, "info": list(p.info) + learn.pop("info"), **learn}


def clear(scene, obj, line_id: str | None = None) -> int:
    """Remove one line (or every Lafal line when ``line_id`` is None) from ``obj`` and the scene."""
    key = obj.data.shape_keys if obj is not None and obj.type == "MESH" else \
        (obj if targets.is_other(obj) else None)
    if line_id is None:   # Clear All: one pass over each collection (tracks, strips, markers, captions)
        ids = keys.clear_lines(key) if key is not None else []
        _clear_rest(scene, obj, key, ids, every=True)
        return len(ids)
    n = int(keys.clear_line(key, line_id)) if key is not None else 0
    char = scene_mod.character_id(obj, assign=False) if key is not None else None
    _remove_strips(scene, [line_id], char)
    markers.remove_line(scene, key, line_id)
    life_mod.after_clear(scene, obj, line_id)   # issue 13
    if key is not None and key is obj:
        targets.after_clear(obj)   # D2: rig / 2D-mouth properties no track drives go back to rest
    return n


def clear_lines(scene, obj, ids) -> int:
    """Remove the lines ``ids`` of ``obj`` (keys, life, strips, markers, captions) in one pass per collection;
    returns how many were there."""
    key = obj.data.shape_keys if obj is not None and obj.type == "MESH" else \
        (obj if targets.is_other(obj) else None)
    if key is None or not ids:
        return 0
    gone = keys.clear_lines(key, ids)
    _clear_rest(scene, obj, key, gone, every=False)
    return len(gone)


def _clear_rest(scene, obj, key, ids, every: bool) -> None:
    """Everything of the cleared lines ``ids`` but their mouth tracks, one pass per collection."""
    if key is None:
        return
    char = scene_mod.character_id(obj, assign=False)
    _remove_strips(scene, ids, char)
    markers.remove_lines(scene, key, ids)
    life_mod.after_clear_lines(scene, obj, ids, every=every)   # every: all life tracks go with Clear All
    if key is obj:
        targets.after_clear(obj)


def _guide_voices(scene, line_id, char) -> set[str]:
    """The guide-voice WAVs the line's strips play now (never a recording of the user's)."""
    return {os.path.abspath(bpy.path.abspath(s.sound.filepath)) for s in sound.line_strips(scene, line_id, char)
            if s.get(sound.GUIDE_PROP) and getattr(s, "sound", None) is not None and s.sound.packed_file is None}


def _drop_unused_voices(paths) -> None:
    """A replaced line's guide voice is deleted unless a sound of this file still plays it (60 regenerations
    left 60 WAVs). Only Lafal's own files (lafal_*.wav) are ever deleted."""
    if not paths:
        return
    used = {os.path.abspath(bpy.path.abspath(snd.filepath)) for snd in bpy.data.sounds}
    for path in paths:
        name = os.path.basename(path)
        if path not in used and name.startswith("lafal_") and name.endswith(".wav"):
            try:
                os.remove(path)
            except OSError:
                pass


def _remove_strips(scene, ids, char) -> None:
    """Every strip of ``ids`` in one pass over the sequencer (not one pass per line)."""
    se = scene.sequence_editor
    if se is None or not ids:
        return
    if len(ids) == 1:
        sound.remove_line(scene, ids[0], char)
        return
    wanted = {str(i) for i in ids}
    strips = compat.strips(se)
    mine = [s for s in strips if s.get(sound.LINE_PROP) in wanted
            and (char is None or s.get(sound.CHAR_PROP) in (None, char))]
    sounds = [s.sound for s in mine if getattr(s, "sound", None) is not None]
    for s in mine:
        sound.forget(scene, s.get(sound.LINE_PROP), s.get(sound.CHAR_PROP) or char)   # no stale record entry
        strips.remove(s)
    unused = [snd for snd in dict.fromkeys(sounds) if snd.users == 0]
    if unused:
        bpy.data.batch_remove(unused)


__all__ = ["LineRequest", "Plan", "validate_target", "mapped_rows", "plan", "plan_lines", "write", "clear",
           "LafalError"]
