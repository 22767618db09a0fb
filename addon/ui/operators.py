"""Operators: gather plain values from the panel/properties → core → addon.blender writers → report."""
from __future__ import annotations


import bpy
from bpy.props import BoolProperty, IntProperty, StringProperty

from ..blender import face, line, mapping, sound
from ..core.errors import LafalError



def _has_settings(context) -> bool:
    return context.scene is not None and hasattr(context.scene, "lafal")


def _poll_target(cls, context) -> bool:
    """Poll of the operators that need a usable target; says why when it is not."""
    if not _has_settings(context):
        return False
    problem = _target_problem(context)
    if problem:
        cls.poll_message_set(problem)
        return False
    return True


def _settings(context):
    return context.scene.lafal


def _target_problem(context) -> str | None:
    obj = _settings(context).resolved_target(context)
    try:
        line.validate_target(obj)
    except LafalError as exc:
        return str(exc)
    return None


def _texts(settings, text_override: str) -> list[str]:
    if text_override:
        return [text_override]
    if settings.text_source == "TEXT":
        if settings.text_block is None:
            return []
        rows = [ln.body.strip() for ln in settings.text_block.lines]
        return [r for r in rows if r and not r.startswith("#")]
    return [settings.text] if settings.text.strip() else []


class LAFAL_OT_generate(bpy.types.Operator):
    """Generate lip-sync keys (and a sound strip) for the dialogue line on the target's shape keys"""
    bl_idname = "lafal.generate"
    bl_label = "Generate Lip Sync"
    bl_options = {"REGISTER", "UNDO"}

    text: StringProperty(name="Text", description="Dialogue line (empty: the panel's text)", options={"SKIP_SAVE"})
    audio: StringProperty(name="Recording", subtype="FILE_PATH", description="Recording (empty: the panel's)",
                          options={"SKIP_SAVE"})
    start_frame: IntProperty(name="Start Frame", default=-(2 ** 30), description="Start (unset: the panel's)",
                             options={"SKIP_SAVE"})
    line_id: StringProperty(name="Line", description="Line id (empty: the panel's)", options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return _poll_target(cls, context)

    def _requests(self, context) -> list[line.LineRequest]:
        s = _settings(context)
        texts = _texts(s, self.text)
        if not texts:
            raise line.LafalInputError("There is no dialogue text; type a line or choose a Text block.")
        start = self.start_frame if self.start_frame != -(2 ** 30) else s.start_frame
        base_id = self.line_id or s.line_id
        audio = bpy.path.abspath(self.audio or s.audio) if (self.audio or s.audio) else ""
        if audio and len(texts) > 1:
            texts = [" ".join(texts)]  # one recording = one line
        audio_dir = bpy.path.abspath(s.audio_dir) if s.audio_dir else sound.default_audio_dir(__package__)
        reqs = []
        for i, text in enumerate(texts):
            reqs.append(line.LineRequest(
                line_id=base_id if len(texts) == 1 else f"{base_id}.{i + 1}", text=text, start_frame=start,
                audio=audio, guide_voice=s.guide_voice and not audio, voice=s.voice, pitch=s.pitch, rate=s.rate,
                audio_dir=audio_dir, controls=s.controls(), markers={'NONE': ''}.get(s.markers, s.markers.lower()),
                lexicon=bpy.path.abspath(s.lexicon) if s.lexicon else ""))
        return reqs

    def execute(self, context):
        scene, s = context.scene, _settings(context)
        obj = s.resolved_target(context)
        wm = context.window_manager
        try:
            line.validate_target(obj)
            key_names = obj.data.shape_keys.key_blocks.keys()
            rows = line.mapped_rows(obj, s.mapping_rows() or mapping.automap(key_names, s.preset))
            reqs = self._requests(context)
            fps = scene.render.fps / scene.render.fps_base
            wm.progress_begin(0, 2 * len(reqs))
            first = reqs[0].start_frame
            for req in reqs:
                req.start_frame = None   # a Text block's lines follow each other
            # everything that can fail happens before the first write
            plans = line.plan_lines(reqs, fps, obj, rows, first, progress=wm.progress_update)
        except LafalError as exc:
            wm.progress_end()
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        results = []
        for i, (p, curves) in enumerate(plans):
            results.append(line.write(scene, obj, p, rows, curves))
            wm.progress_update(len(reqs) + i + 1)
        wm.progress_end()
        if not s.mapping:
            s.set_mapping(rows)
        if s.target is None:
            s.target = obj
        for r in results:
            for w in r["warnings"]:
                self.report({"WARNING"}, w)
        for msg in dict.fromkeys(m for r in results for m in r["info"]):
            self.report({"INFO"}, msg)
        n_keys = sum(r["keys"] for r in results)
        first, last = results[0]["frames"][0], results[-1]["frames"][1]
        self.report({"INFO"}, f"Lafal: {len(results)} line(s), {n_keys} keys on {results[0]['shape_keys']} shape "
                              f"keys of {obj.name}, frames {first:.0f}–{last:.0f}.")
        return {"FINISHED"}


class LAFAL_OT_clear(bpy.types.Operator):
    """Remove Lafal's keys, sound strip and markers of the current line (or of every line)"""
    bl_idname = "lafal.clear"
    bl_label = "Clear Lip Sync"
    bl_options = {"REGISTER", "UNDO"}

    all_lines: BoolProperty(name="All Lines", default=False, description="Clear every Lafal line of the target")
    line_id: StringProperty(name="Line", options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        if not _has_settings(context):
            return False
        obj = _settings(context).resolved_target(context)
        if obj is None:
            cls.poll_message_set("Select the face mesh or set a target in the Lafal panel.")
            return False
        return True

    def execute(self, context):
        s = _settings(context)
        obj = s.resolved_target(context)
        lid = None if self.all_lines else (self.line_id or s.line_id)
        n = line.clear(context.scene, obj, lid)
        self.report({"INFO"}, f"Lafal: cleared {n} line(s) from {obj.name}." if n else
                    f"Lafal: {obj.name} has no Lafal line {lid!r}." if lid else f"Lafal: nothing to clear on {obj.name}.")
        return {"FINISHED"}


class LAFAL_OT_add_face(bpy.types.Operator):
    """Append Lafal's face (shape keys named by FACS action units) and make it the target"""
    bl_idname = "lafal.add_face"
    bl_label = "Add Lafal Face"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _has_settings(context):
            return False
        if not face.available():
            cls.poll_message_set("The bundled face (assets/face.blend) is missing from this installation.")
            return False
        return True

    def execute(self, context):
        obj = face.append_face(context)
        if obj is None:
            self.report({"ERROR"}, "The bundled face file has no mesh with shape keys.")
            return {"CANCELLED"}
        s = _settings(context)
        s.target = obj
        s.set_mapping(mapping.automap(obj.data.shape_keys.key_blocks.keys(), s.preset))
        if context.view_layer is not None:
            for o in context.view_layer.objects:
                o.select_set(False)
            obj.select_set(True)
            context.view_layer.objects.active = obj
        self.report({"INFO"}, f"Lafal: added {obj.name}.")
        return {"FINISHED"}


class LAFAL_OT_automap(bpy.types.Operator):
    """Match every Lafal channel to the target's shape keys (FACS names, ARKit aliases, or the chosen rig preset)"""
    bl_idname = "lafal.automap"
    bl_label = "Auto-map Channels"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_target(cls, context)

    def execute(self, context):
        s = _settings(context)
        obj = s.resolved_target(context)
        try:
            rows = mapping.automap(obj.data.shape_keys.key_blocks.keys(), s.preset)
        except LafalError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        s.set_mapping(rows)
        keys = {k for _, k, _ in rows}
        level = {"INFO"} if rows else {"WARNING"}
        self.report(level, f"Lafal: {len(rows)} mapping(s) onto {len(keys)} shape keys of {obj.name}." if rows else
                    f"Lafal: no shape key of {obj.name} matched; pick keys in the list or choose a rig preset.")
        return {"FINISHED"}


classes = (LAFAL_OT_generate, LAFAL_OT_clear, LAFAL_OT_add_face, LAFAL_OT_automap)
