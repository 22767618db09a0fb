"""Import Timings and Export Timings (issue 12): other tools' timing files (exchange.formats) in and out of a
line's stored timings. Split out of operators_edit.py, whose helpers (the target, the line, the fps) they use."""
from __future__ import annotations

import os

import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from ..blender import line, timings_store
from ..core.errors import LafalError
from ..core.exchange import edits, files, formats
from .job import failure
from .operators_edit import UNSET, _LineOp, _character_settings, _fps, _line_id, _markers, _target

EXPORT_ITEMS = [(f, f, f"Write {f}") for f in formats.EXPORTS]


def _write_all(context, planned) -> list[dict]:
    """The imported lines of every character as one run (transaction.write_lines): all, or on any failure none
    and the scene as before — a second character failing must not leave the first one's line behind."""
    from ..blender import transaction
    from ..core import validate
    fps, runs = _fps(context), []
    for obj, _, rec in planned:
        rows, controls, blend = _character_settings(context, obj)
        validate.analysis(rec["analysis"], "imported timings")
        req = timings_store.request_for(rec, controls, _markers(context), blend)
        p = line.plan_from(req, rec["analysis"], fps, rec.get("sound", ""), base=rec["base"], edits=rec["edits"],
                           made_from=rec["made_from"])
        runs.append((obj, rows, p, line.curves_for(obj, p, rows)))
    return transaction.write_lines(context.scene, runs)


class LAFAL_OT_import_timings(bpy.types.Operator):
    """Animate a line from timings made elsewhere: Papagayo-NG .pg2/.pgo, Rhubarb TSV/JSON/XML, Moho .dat, Audacity
    labels"""
    bl_idname = "lafal.import_timings"
    bl_label = "Import Timings"
    bl_options = {"REGISTER", "UNDO"}

    filepath: StringProperty(subtype="FILE_PATH", options={"SKIP_SAVE"})
    filter_glob: StringProperty(default="*.pg2;*.pgo;*.tsv;*.json;*.xml;*.dat;*.txt", options={"HIDDEN"})
    text: StringProperty(name="Text", description="Indonesian text for files with only mouth shapes or phonemes "
                                                  "(empty: the panel's text when the file has no words)")
    line_id: StringProperty(name="Line", options={"SKIP_SAVE"})
    target: StringProperty(name="Target", options={"SKIP_SAVE"})
    start_frame: IntProperty(name="Start Frame", default=UNSET, options={"SKIP_SAVE"})
    audio: StringProperty(name="Sound", subtype="FILE_PATH", description="The recording the timings belong to "
                                                                         "(optional: a sound strip)")

    @classmethod
    def poll(cls, context):
        return _LineOp.poll.__func__(cls, context)

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        s = getattr(context.scene, "lafal", None)
        try:
            path = bpy.path.abspath(self.filepath)
            lid = _line_id(context, self.line_id)
            start = self.start_frame if self.start_frame != UNSET else getattr(s, "start_frame", 1)
            sound_file = bpy.path.abspath(self.audio) if self.audio else ""
            if sound_file:
                files.check_input(sound_file, "the sound")
            planned = []       # everything is read before the first line is written
            cast, notes = timings_store.cast_voices(path, _target(context, self.target))
            for msg in notes:
                self.report({"WARNING"}, msg)
            for obj, voice in cast:
                line.validate_target(obj)
                analysis = formats.import_file(path, self.text or None, voice=voice, fps=_fps(context))
                made = "recording" if sound_file else f"import: {analysis['imported_from']}"
                planned.append((obj, analysis, edits.new_record(
                    analysis, timings_store.character_of(obj, assign=True), lid, text=analysis.get("text", ""),
                    start_frame=start, sound=sound_file, made_from=made)))
            results = _write_all(context, planned)
        except Exception as exc:   # noqa: BLE001 — one sentence, never a traceback
            self.report({"ERROR"}, failure(exc))
            return {"CANCELLED"}
        notes = [w for _, a, _ in planned for w in a.get("warnings", [])] + [w for r in results for w in r["warnings"]]
        for w in notes:
            self.report({"WARNING"}, w)
        who = ", ".join(o.name for o, _, _ in planned)
        self.report({"INFO"}, f"Lafal: imported {os.path.basename(path)} ({planned[0][1]['imported_from']}) as "
                              f"line {lid} of {who}: {sum(r['keys'] for r in results)} keys.")
        return {"FINISHED"}


class LAFAL_OT_export_timings(_LineOp, bpy.types.Operator):
    """Write the line's (edited) timings for another tool: Rhubarb, Moho, Papagayo-NG, SRT/WebVTT, Lafal JSON"""
    bl_idname = "lafal.export_timings"
    bl_label = "Export Timings"
    bl_options = {"REGISTER"}

    filepath: StringProperty(subtype="FILE_PATH", options={"SKIP_SAVE"})
    format: EnumProperty(name="Format", items=EXPORT_ITEMS, default="rhubarb-tsv")
    unit: EnumProperty(name="Unit", description="Captions and Audacity labels of words, syllables or phonemes",
                       items=[("words", "Words", ""), ("syllables", "Syllables", ""),
                              ("phonemes", "Phonemes", "Audacity labels only")])
    extended_shapes: StringProperty(name="Extended Shapes", default="GHX",
                                    description="Rhubarb: the optional shapes you drew (of G H X); the others "
                                                "become basic shapes")

    def invoke(self, context, event):
        if not self.filepath:
            self.filepath = f"lafal_{_line_id(context, self.line_id)}{formats.EXTENSIONS[self.format]}"
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        try:
            obj, rec = self._obj_and_record(context)
            text = formats.export(rec["analysis"], self.format, fps=_fps(context), unit=self.unit,
                                  voice=timings_store.character_of(obj), sound_file=rec.get("sound", ""),
                                  extended=self.extended_shapes.upper())
            path = bpy.path.abspath(self.filepath)
            files.write_text(path, text, devices=False)     # replaced whole, or left as it was
        except LafalError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Lafal: wrote {path} ({self.format}).")
        return {"FINISHED"}


classes = (LAFAL_OT_import_timings, LAFAL_OT_export_timings)
