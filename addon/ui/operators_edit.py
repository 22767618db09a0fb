"""Operators of corrections that last (issue 12) and Replace Guide Voice (issue 8.7): gather values → core
(exchange.edits, exchange.formats, audio.align) → addon.blender.timings_store / line → report.

Each line's timings live in the Text ``Lafal: <character> <line id>.json``; every edit is saved there and the
line re-animated from it (no re-aligning); Update Line does the same after the text was edited by hand.
"""
from __future__ import annotations

import os

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty

from ..blender import line, mapping, scene as scene_mod, timings_store
from ..core import tables
from ..core.errors import LafalError, LafalInputError
from ..core.exchange import edits, files
from .job import failure

LEVEL_ITEMS = [("word", "Word", "A whole word"), ("syllable", "Syllable", "One syllable"),
               ("phoneme", "Phoneme", "One sound")]
VISEME_ITEMS = [("-1", "Own Class", "The phoneme's own viseme class")] + [
    (r["class"], f"{r['class']} {r['name']}", r["shape"]) for r in tables.load("visemes")]   # data/visemes.tsv
UNSET = -(2 ** 30)   # an IntProperty left at this is "not given"


# ---- plain values from the scene ------------------------------------------------------------------------------

def _target(context, name: str = ""):
    if name:
        return bpy.data.objects.get(name)
    s = getattr(context.scene, "lafal", None)
    return s.resolved_target(context) if s is not None else context.active_object


def _line_id(context, given: str = "") -> str:
    return given or getattr(getattr(context.scene, "lafal", None), "line_id", "") or "1"


def _markers(context) -> str:
    m = getattr(getattr(context.scene, "lafal", None), "markers", "NONE")
    return {"NONE": ""}.get(m, m.lower())


def _character_settings(context, obj):
    """(rows, controls, blend) of the character: its own settings (Object.lafal) or the panel's."""
    ch = getattr(obj, "lafal", None)
    src = ch if ch is not None and hasattr(ch, "mapping_rows") else context.scene.lafal
    names = obj.data.shape_keys.key_blocks.keys()
    rows = line.mapped_rows(obj, src.mapping_rows() or mapping.automap(names, src.preset))
    blend = getattr(context.scene.lafal, "blend", "ADD")
    return rows, src.controls(), blend


def _fps(context) -> float:
    return scene_mod.fps(context.scene)


class _LineOp:
    """Properties and helpers shared by the operators that act on one stored line."""
    bl_options = {"REGISTER", "UNDO"}
    line_id: StringProperty(name="Line", description="Line id (empty: the panel's)", options={"SKIP_SAVE"})
    target: StringProperty(name="Target", description="Object name (empty: the panel's target)",
                           options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        obj = _target(context)
        if obj is None or obj.type != "MESH":
            cls.poll_message_set("Select the face mesh or set a target in the Lafal panel.")
            return False
        return True

    def _obj_and_record(self, context):
        obj = _target(context, self.target)
        line.validate_target(obj)
        lid = _line_id(context, self.line_id)
        rec = timings_store.load(obj, lid)
        if rec is None:
            raise LafalInputError(f"Line {lid} of {obj.name} has no stored timings; generate it first.")
        return obj, rec

    def _rewrite(self, context, obj, rec, made_from=None, new_sound=False, start_frame=None) -> dict:
        rows, controls, blend = _character_settings(context, obj)
        result = timings_store.rewrite(context.scene, obj, rec, rows, controls, _markers(context), blend, made_from,
                                       start_frame=start_frame, new_sound=new_sound)
        for w in result["warnings"]:
            self.report({"WARNING"}, w)
        return result

    def _run(self, context, change, start_frame=None) -> set:
        """Load the record, ``change(rec) -> (rec, message)``, re-animate and store it; everything that can fail
        does so before the first write, so an error leaves the keys and the record as they were."""
        try:
            obj, rec = self._obj_and_record(context)
            checked = "check" in rec
            rec, message = change(rec)
            result = self._rewrite(context, obj, rec, start_frame=start_frame)   # stores the record once written
            if checked:      # the panel showed a report: keep it current
                rec = timings_store.load(obj, rec["line_id"])
                _, controls, _ = _character_settings(context, obj)
                rec["check"] = timings_store.check(rec, controls, _fps(context))
                timings_store.save(obj, rec)
        except Exception as exc:   # noqa: BLE001 — one sentence, never a traceback
            self.report({"ERROR"}, failure(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Lafal: {message} Line {result['line']}: {result['keys']} keys.")
        return {"FINISHED"}


class LAFAL_OT_update_line(_LineOp, bpy.types.Operator):
    """Re-animate the line from its stored, edited timings (its Text datablock) without analysing or aligning again"""
    bl_idname = "lafal.update_line"
    bl_label = "Update Line"

    start_frame: IntProperty(name="Start Frame", default=UNSET, options={"SKIP_SAVE"},
                             description="Move the line to start here (unset: where it is)")

    def execute(self, context):
        start = None if self.start_frame == UNSET else self.start_frame
        return self._run(context, lambda rec: (rec, f"updated from {len(rec['edits'])} edit(s)."), start)


class LAFAL_OT_edit_span(_LineOp, bpy.types.Operator):
    """Move a word's, syllable's or phoneme's start and end (frames of the scene); neighbours make room"""
    bl_idname = "lafal.edit_span"
    bl_label = "Move Timing"

    level: EnumProperty(name="Level", items=LEVEL_ITEMS, default="word")
    word: IntProperty(name="Word", min=0)
    syllable: IntProperty(name="Syllable", min=0)
    phoneme: IntProperty(name="Phoneme", min=0)
    start: FloatProperty(name="Start Frame", description="New start (scene frame)")
    end: FloatProperty(name="End Frame", description="New end (scene frame)")

    def invoke(self, context, event):
        try:
            _, rec = self._obj_and_record(context)
            u = edits.unit(rec["analysis"], self.level, self.word, self.syllable, self.phoneme)
        except LafalError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        fps = _fps(context)
        self.start = round(timings_store.frame_of(rec, u["start"], fps), 2)
        self.end = round(timings_store.frame_of(rec, u["end"], fps), 2)
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        fps = _fps(context)

        def change(rec):
            a, b = timings_store.seconds_of(rec, self.start, fps), timings_store.seconds_of(rec, self.end, fps)
            rec = edits.set_span(rec, self.level, self.word, self.syllable, self.phoneme, a, b)
            return rec, f"{self.level} moved to frames {self.start:.1f}–{self.end:.1f}."
        return self._run(context, change)


class LAFAL_OT_set_viseme(_LineOp, bpy.types.Operator):
    """Show a phoneme as another viseme class (e.g. force the mouth closed)"""
    bl_idname = "lafal.set_viseme"
    bl_label = "Set Viseme Class"

    word: IntProperty(name="Word", min=0)
    syllable: IntProperty(name="Syllable", min=0)
    phoneme: IntProperty(name="Phoneme", min=0)
    viseme: EnumProperty(name="Class", items=VISEME_ITEMS, default="-1")

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        v = int(self.viseme)

        def change(rec):
            rec = edits.set_viseme(rec, self.word, self.syllable, self.phoneme, None if v < 0 else v)
            return rec, "phoneme shown as its own class." if v < 0 else f"phoneme shown as class {v}."
        return self._run(context, change)


class LAFAL_OT_hold_closure(_LineOp, bpy.types.Operator):
    """Hold a closure (p b m) or lip-teeth contact (f v) longer: the lips meet earlier, the release stays on the sound"""
    bl_idname = "lafal.hold_closure"
    bl_label = "Hold Longer"

    word: IntProperty(name="Word", min=0)
    syllable: IntProperty(name="Syllable", min=0)
    phoneme: IntProperty(name="Phoneme", min=0)
    frames: FloatProperty(name="Extra Frames", default=2.0, min=0.0, max=48.0,
                          description="How many frames longer (0: as timed)")

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        secs = self.frames / _fps(context)

        def change(rec):
            return edits.set_hold(rec, self.word, self.syllable, self.phoneme, secs), \
                f"closure held {self.frames:g} frame(s) longer."
        return self._run(context, change)


class LAFAL_OT_clear_edits(_LineOp, bpy.types.Operator):
    """Forget the line's edits and re-animate it from its timings as generated"""
    bl_idname = "lafal.clear_edits"
    bl_label = "Clear Edits"

    def execute(self, context):
        return self._run(context, lambda rec: (edits.clear(rec), "edits cleared."))


class LAFAL_OT_apply_markers(_LineOp, bpy.types.Operator):
    """Read the line's word or syllable markers you dragged in the timeline and move those words or syllables"""
    bl_idname = "lafal.apply_markers"
    bl_label = "Apply Marker Moves"

    def execute(self, context):
        fps, scene = _fps(context), context.scene

        def change(rec):
            obj = _target(context, self.target)
            moves = timings_store.marker_moves(scene, obj, rec)
            if not moves:
                raise LafalInputError("None of the line's markers was moved (markers need Words or Syllables "
                                      "on when generating).")
            for level, addr, old_f, new_f in moves:
                u = edits.unit(rec["analysis"], level, *addr)
                d = (new_f - old_f) / fps
                rec = edits.set_span(rec, level, *addr, u["start"] + d, u["end"] + d)
            return rec, f"{len(moves)} marker move(s) applied."
        return self._run(context, change)


class LAFAL_OT_jump_to_frame(bpy.types.Operator):
    """Go to the frame of this problem"""
    bl_idname = "lafal.jump_to_frame"
    bl_label = "Jump to Frame"
    bl_options = {"REGISTER"}

    frame: IntProperty(name="Frame")

    def execute(self, context):
        context.scene.frame_set(self.frame)
        return {"FINISHED"}


class LAFAL_OT_check_line(_LineOp, bpy.types.Operator):
    """Measure the line's lip sync (closures, lip-teeth contacts, holds, flickers, lead, doubtful words) for the panel"""
    bl_idname = "lafal.check_line"
    bl_label = "Check Line"

    def execute(self, context):
        try:
            obj, rec = self._obj_and_record(context)
            _, controls, _ = _character_settings(context, obj)
            result = timings_store.check(rec, controls, _fps(context))
            rec["check"] = result
            timings_store.save(obj, rec)
        except LafalError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        n = len(result["problems"])
        self.report({"INFO"} if n == 0 else {"WARNING"},
                    f"Lafal: line {rec['line_id']}: " + ("no problems." if n == 0 else f"{n} problem(s)."))
        return {"FINISHED"}


class LAFAL_OT_replace_voice(_LineOp, bpy.types.Operator):
    """Replace the line's guide voice with a recording of the same line: align it, swap the sound strip and keys"""
    bl_idname = "lafal.replace_voice"
    bl_label = "Replace Guide Voice with Recording"

    filepath: StringProperty(subtype="FILE_PATH", options={"SKIP_SAVE"})
    filter_glob: StringProperty(default="*.wav;*.flac;*.ogg;*.mp3", options={"HIDDEN"})

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        s = getattr(context.scene, "lafal", None)
        try:
            obj, rec = self._obj_and_record(context)
            lexicon = bpy.path.abspath(s.lexicon) if s is not None and getattr(s, "lexicon", "") else ""
            path = files.check_input(bpy.path.abspath(self.filepath), "the recording")   # a folder is no "missing"
            rec, notes = timings_store.aligned_record(rec, path, lexicon)
            result = self._rewrite(context, obj, rec, made_from="recording", new_sound=True)
        except Exception as exc:   # noqa: BLE001 — one sentence, never a traceback
            self.report({"ERROR"}, failure(exc))
            return {"CANCELLED"}
        for msg in notes:
            self.report({"WARNING"}, msg)
        self.report({"INFO"}, f"Lafal: line {result['line']} now plays {os.path.basename(self.filepath)}: "
                              f"{result['keys']} keys.")
        return {"FINISHED"}


classes = (LAFAL_OT_update_line, LAFAL_OT_edit_span, LAFAL_OT_set_viseme, LAFAL_OT_hold_closure,
           LAFAL_OT_clear_edits, LAFAL_OT_apply_markers, LAFAL_OT_jump_to_frame, LAFAL_OT_check_line,
           LAFAL_OT_replace_voice)
