"""Operators of the learners' view: life switch, slow-mode variant, close-up camera, captions, learner feedback."""
from __future__ import annotations

import json
import os

import bpy
from bpy.props import EnumProperty, FloatProperty, StringProperty

from ..blender import captions, life as life_mod, line, scene as scene_mod, sound, timings_store, transaction
from ..core.errors import LafalError, LafalInputError
from . import prefs
from .job import failure
from .i18n import report

REPORT_TEXT = "Lafal: learner report.json"
SLOW_SUFFIX = " slow"


def _settings(context):
    return context.scene.lafal


def _target(context):
    obj = _settings(context).resolved_target(context)
    if obj is None or obj.type != "MESH":
        raise LafalInputError("Select the face mesh or set a target in the Lafal panel.")
    return obj


def _text(context) -> str:
    s = _settings(context)
    if s.text_source == "TEXT" and s.text_block is not None:
        rows = [ln.body.strip() for ln in s.text_block.lines if ln.body.strip() and not ln.body.startswith("#")]
        return rows[0] if rows else ""
    return s.text.strip()


def _poll(cls, context) -> bool:
    if context.scene is None or not hasattr(context.scene, "lafal"):
        return False
    obj = _settings(context).resolved_target(context)
    if obj is None or obj.type != "MESH":
        cls.poll_message_set("Select the face mesh or set a target in the Lafal panel.")
        return False
    return True


class LAFAL_OT_toggle_life(bpy.types.Operator):
    """Turn blinks, brows and head motion on or off for the target's lines (applies when a line is generated)"""
    bl_idname = "lafal.toggle_life"
    bl_label = "Toggle Life"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll(cls, context)

    def execute(self, context):
        obj = _target(context)
        obj[life_mod.LIFE_PROP] = not life_mod.wants_life(obj)
        report(self, {"INFO"}, "Lafal: life {state} for {name}; generate the line again to apply it.",
               state="on" if obj[life_mod.LIFE_PROP] else "off", name=obj.name)
        return {"FINISHED"}


class LAFAL_OT_toggle_captions(bpy.types.Operator):
    """Caption strips (word, syllable and its pattern) for the lines generated from now on"""
    bl_idname = "lafal.toggle_captions"
    bl_label = "Toggle Captions"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        sc = context.scene
        sc[life_mod.CAPTIONS_PROP] = not life_mod.wants_captions(sc)
        report(self, {"INFO"}, "Lafal: captions {state}; they appear in the scene {name} when a line is generated.",
               state="on" if sc[life_mod.CAPTIONS_PROP] else "off", name=sc.name + captions.SUFFIX)
        return {"FINISHED"}


class LAFAL_OT_slow_mode(bpy.types.Operator):
    """Make a slow copy of the line for learners: guide voice at a slow rate, clear mouth, after the last line"""
    bl_idname = "lafal.slow_mode"
    bl_label = "Slow Mode Variant"
    bl_options = {"REGISTER", "UNDO"}

    rate: FloatProperty(name="Rate", default=0.6, min=0.5, max=0.7, description="Speaking rate of the slow copy")

    @classmethod
    def poll(cls, context):
        return _poll(cls, context)

    def execute(self, context):
        from .operators import character_rows
        s, scene = _settings(context), context.scene
        try:
            obj = _target(context)
            text = _text(context)
            if not text:
                raise LafalInputError("There is no dialogue text; type a line or choose a Text block.")
            voice, pitch = prefs.voice_and_pitch(s, context)
            fps = scene_mod.fps(scene)
            req = line.LineRequest(
                line_id=f"{s.line_id}{SLOW_SUFFIX}", text=text, start_frame=int(scene.frame_end + fps * line.GAP_S),
                guide_voice=True, voice=voice, pitch=pitch, rate=self.rate,
                audio_dir=prefs.audio_dir(s, sound.default_audio_dir(__package__), context),
                controls={**obj.lafal.controls(), "style": "clear"},
                lexicon=bpy.path.abspath(s.lexicon) if s.lexicon else "")
            rows = character_rows(obj)
            p = line.plan(req, fps)
            res = transaction.write_lines(scene, [(obj, rows, p, line.curves_for(obj, p, rows))])[0]   # one run
        except Exception as exc:   # noqa: BLE001 — one sentence, never a traceback
            report(self, {"ERROR"}, failure(exc))
            return {"CANCELLED"}
        for w in res["warnings"]:
            report(self, {"WARNING"}, w)
        report(self, {"INFO"}, "Lafal: slow copy {line} at rate {rate:.2f}, frames {a:.0f}–{b:.0f}.",
               line=req.line_id, rate=self.rate, a=res["frames"][0], b=res["frames"][1])
        return {"FINISHED"}


class LAFAL_OT_closeup(bpy.types.Operator):
    """Add a camera close on the mouth (front or side) and make it the scene's camera"""
    bl_idname = "lafal.closeup"
    bl_label = "Mouth Close-up"
    bl_options = {"REGISTER", "UNDO"}

    side: EnumProperty(name="Side", items=[("front", "Front", "From the front"),
                                           ("side", "Side", "From the character's left")], default="front")

    @classmethod
    def poll(cls, context):
        return _poll(cls, context)

    def execute(self, context):
        try:
            cam = captions.closeup_camera(context.scene, _target(context), self.side)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        report(self, {"INFO"}, "Lafal: camera {name} frames the mouth ({side}).", name=cam.name, side=self.side)
        return {"FINISHED"}


class LAFAL_OT_export_captions(bpy.types.Operator):
    """Save the current line's captions as SubRip (.srt) or WebVTT (.vtt)"""
    bl_idname = "lafal.export_captions"
    bl_label = "Export Captions"

    filepath: StringProperty(subtype="FILE_PATH", options={"SKIP_SAVE"})
    format: EnumProperty(name="Format", items=[("srt", "SubRip (.srt)", ""), ("vtt", "WebVTT (.vtt)", "")],
                         default="srt")
    unit: EnumProperty(name="Cues", items=[("words", "Words", ""), ("syllables", "Syllables", "")], default="words")

    @classmethod
    def poll(cls, context):
        return _poll(cls, context)

    def invoke(self, context, event):
        if not self.filepath:
            self.filepath = bpy.path.abspath(f"//lafal_{_settings(context).line_id}.{self.format}")
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        from ..core.exchange import captions as cap, files
        s = context.scene.lafal
        try:
            obj = _target(context)
            rec = timings_store.load(obj, s.line_id)
            if rec is None:
                raise LafalInputError(f"Line {s.line_id} has no stored timings; generate it first.")
            offset = (rec.get("start_frame", 1) - context.scene.frame_start) / scene_mod.fps(context.scene)
            fn = cap.vtt if self.format == "vtt" else cap.srt
            out = fn(rec["analysis"], unit=self.unit, offset=max(0.0, offset))
            path = bpy.path.abspath(self.filepath)
            files.write_text(path, out, devices=False)     # replaced whole, or left as it was
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        report(self, {"INFO"}, "Lafal: captions written to {path}.", path=path)
        return {"FINISHED"}


class LAFAL_OT_render_learner_video(bpy.types.Operator):
    """Render the captions scene (the face, its captions and the lines' sound) to an MP4 video"""
    bl_idname = "lafal.render_learner_video"
    bl_label = "Render Learner Video"

    filepath: StringProperty(subtype="FILE_PATH", options={"SKIP_SAVE"})

    def invoke(self, context, event):
        if not self.filepath:
            self.filepath = bpy.path.abspath("//lafal_learn.mp4")
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        if captions.video_scene(context.scene, create=False) is None:
            report(self, {"ERROR"}, "There are no captions yet; turn Captions on and generate the line.")
            return {"CANCELLED"}
        path = bpy.path.abspath(self.filepath) or os.path.abspath("lafal_learn.mp4")
        if os.path.exists(path) and not os.path.isfile(path) and not os.path.isdir(path):
            # a FIFO or device: Blender's movie writer would open it and wait (for ever, for a FIFO)
            report(self, {"ERROR"}, "Cannot render to {path}: it is not a regular file (a device, pipe or "
                   "socket).", path=path)
            return {"CANCELLED"}
        try:
            out = captions.render_video(context.scene, path)
        except (RuntimeError, OSError) as exc:
            report(self, {"ERROR"}, f"The video could not be rendered ({str(exc).strip().splitlines()[-1]}).")
            return {"CANCELLED"}
        report(self, {"INFO"}, "Lafal: learner video written to {path}.", path=out)
        return {"FINISHED"}


class LAFAL_OT_compare(bpy.types.Operator):
    """Compare a learner's recording of the line with the guide voice: timing per word and syllable, e/é, clarity"""
    bl_idname = "lafal.compare"
    bl_label = "Check a Learner's Recording"

    filepath: StringProperty(name="Recording", subtype="FILE_PATH", options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return context.scene is not None and hasattr(context.scene, "lafal")

    def invoke(self, context, event):
        if self.filepath:
            return self.execute(context)
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        from ..core.commands.compare import compare
        from ..core.exchange import files
        s = _settings(context)
        text = _text(context)
        path = bpy.path.abspath(self.filepath)
        try:
            if not text:
                raise LafalInputError("There is no dialogue text; type the line the learner read.")
            files.check_input(path, "the recording")
            voice, _ = prefs.voice_and_pitch(s, context)
            rep = compare(text, path, voice=voice)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        txt = bpy.data.texts.get(REPORT_TEXT) or bpy.data.texts.new(REPORT_TEXT)
        txt.clear()
        txt.write(json.dumps(rep, ensure_ascii=False, indent=1))
        sm = rep["summary"]
        report(self, {"INFO"}, "Lafal: {n} of {m} words to work on; tempo {t:.2f}× the guide (details in the "
               "Learn panel and the text {name}).", n=sm["flagged_words"], m=sm["words"], t=sm["tempo"],
               name=REPORT_TEXT)
        return {"FINISHED"}


classes = (LAFAL_OT_toggle_life, LAFAL_OT_toggle_captions, LAFAL_OT_slow_mode, LAFAL_OT_closeup,
           LAFAL_OT_export_captions, LAFAL_OT_render_learner_video, LAFAL_OT_compare)
