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
    life: dict | None = None       # its life, when made with the keys in a worker (blender/jobs.py; packing reads it)
    analysis_json: str = ""        # the JSON of its analysis, made there too (timings_store stores it)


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


# Planning (no scene change) is in planning.py; its names are this module's too (line.plan, line.GAP_S…), read
# on first use so that either module may be imported first.
_PLANNING = frozenset(['GAP_S', '_OVERLAP', '_animate', '_warn_overlaps', 'begin', 'checked_curves', 'checked_request', 'frame_bounds', 'curves_for', 'frames_for', 'limits', 'overlap_warning', 'plan', 'plan_from', 'plan_lines', 'stage_lines', 'timed', 'with_animation'])


def __getattr__(name):
    if name in _PLANNING:
        from . import planning
        return getattr(planning, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")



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
    from .planning import curves_for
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
