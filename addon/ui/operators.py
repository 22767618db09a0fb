"""Operators: gather plain values from the panel/properties → core → addon.blender writers → report."""
from __future__ import annotations

import re

import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty, StringProperty

from ..blender import bake, cast, face, keys, line, mapping, scene as scene_mod, sound, targets
from ..core.errors import LafalError, LafalInputError
from . import prefs, props
from .i18n import fmt, report, tr
from .job import BATCH, GenerateJob

UNSET_FRAME = -(2 ** 30)


def _has_settings(context) -> bool:
    return context.scene is not None and hasattr(context.scene, "lafal")


def _settings(context):
    return context.scene.lafal


def _target(context, name: str = ""):
    """The object named by an operator's ``target`` (scripts), else the panel's target or the active mesh."""
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise LafalInputError(fmt("There is no object called {name!r} in this file.", name=name))
        return obj
    return _settings(context).resolved_target(context)


def _target_problem(context, name: str = "") -> str | None:
    try:
        line.validate_target(_target(context, name))
    except LafalError as exc:
        return str(exc)
    return None


def _poll_target(cls, context) -> bool:
    """Poll of the operators that need a usable target; says why when it is not."""
    if not _has_settings(context):
        return False
    problem = _target_problem(context)
    if problem:
        cls.poll_message_set(tr(problem))
        return False
    return True


def _any_face() -> bool:
    """Any object Lafal can animate: a mesh with shape keys, a rig with poses, a 2D mouth (targets.kind)."""
    return any(targets.kind(o) is not None for o in bpy.data.objects)


def _poll_generate(cls, context) -> bool:
    """Generate also runs with another selection when a script names its ``target``: it only needs a face
    somewhere in the file."""
    if not _has_settings(context):
        return False
    problem = _target_problem(context)
    if problem and not _any_face():
        cls.poll_message_set(tr(problem))
        return False
    return True


def _script_lines(settings, text_override: str) -> list[str]:
    if text_override:
        return [text_override]
    if settings.text_source == "TEXT":
        if settings.text_block is None:
            return []
        rows = [ln.body.strip() for ln in settings.text_block.lines]
        return [r for r in rows if r and not r.startswith("#")]
    return [settings.text] if settings.text.strip() else []


def character_rows(obj, preset: str = "") -> list:
    """The character's mapping rows (its own list, else auto-matched with ``preset`` or its own preset)."""
    ch = obj.lafal
    preset = preset or ch.preset
    if targets.is_other(obj):   # a rig's poses, a 2D mouth's drawings (D2, blender/targets.py)
        return line.mapped_rows(obj, (not preset_given(preset, ch) and ch.mapping_rows()) or
                                targets.rows_for(obj, preset))
    names = obj.data.shape_keys.key_blocks.keys()
    return line.mapped_rows(obj, (not preset_given(preset, ch) and ch.mapping_rows()) or
                            mapping.automap(names, preset))


def preset_given(preset: str, ch) -> bool:
    """A preset named by the script (not the character's own) overrides the character's mapping list."""
    return bool(preset) and preset != ch.preset


def _run_all(job) -> None:
    """Every line at once, as one transaction (issue 9.1/9.7): all lines are planned before the first write, and
    a line failing while it is written (Blender refusing a write, a full disk) takes the run back — the earlier
    versions of its lines return — and becomes one sentence in ``job.error``, not a traceback."""
    job.step(n=max(job.total, 1))


def _remove_stale_lines(op, context, job) -> None:
    """A Text block that lost lines: the lines it no longer has (``<line>.<n>`` not written this time) are
    removed, so a script shrunk from 500 lines to 2 does not leave 498 animating (issue 9.10)."""
    s = _settings(context)
    if op.text or s.text_source != "TEXT" or job.error or len(job.written) < job.total:
        return
    pattern = re.compile(re.escape(op.line_id or s.line_id) + r"\.\d+")
    written = {(o.name, lid) for o, lid in job.written}
    removed = []
    for obj in bpy.data.objects:
        key = obj.data.shape_keys if obj.type == "MESH" else None
        if key is None or key.animation_data is None:
            continue
        stale = [lid for lid in keys.line_ids(key) if pattern.fullmatch(lid) and (obj.name, lid) not in written]
        if stale:
            line.clear_lines(context.scene, obj, stale)
            removed += stale
    if removed:
        shown = ", ".join(removed[:5]) + (", …" if len(removed) > 5 else "")
        report(op, {"INFO"}, "Lafal: removed {n} line(s) no longer in the script ({ids}).", n=len(removed),
               ids=shown)


class LAFAL_OT_generate(bpy.types.Operator):
    """Generate lip-sync keys (and a sound strip) for the dialogue line on the target's shape keys"""
    bl_idname = "lafal.generate"
    bl_label = "Generate Lip Sync"
    bl_options = {"REGISTER", "UNDO"}

    text: StringProperty(name="Text", description="Dialogue line (empty: the panel's text)", options={"SKIP_SAVE"})
    target: StringProperty(name="Target", description="Object name (empty: the panel's target)",
                           options={"SKIP_SAVE"})
    audio: StringProperty(name="Recording", subtype="FILE_PATH", description="Recording (empty: the panel's)",
                          options={"SKIP_SAVE"})
    start_frame: IntProperty(name="Start Frame", default=UNSET_FRAME, description="Start (unset: the panel's)",
                             options={"SKIP_SAVE"})
    line_id: StringProperty(name="Line", description="Line id (empty: the panel's)", options={"SKIP_SAVE"})
    blend: EnumProperty(name="Blend", items=props.BLEND_ITEMS, default="ADD", options={"SKIP_SAVE"},
                        description="How the line mixes with the character's other layers (unset: the panel's)")
    preset: StringProperty(name="Rig Preset", options={"SKIP_SAVE"},
                           description="Rig preset for this run (auto, arkit, rigify, …; empty: the character's)")
    step: IntProperty(name="Step", default=1, min=1, max=2, options={"SKIP_SAVE"},
                      description="2D mouths: 1 = a drawing per frame, 2 = on twos")

    @classmethod
    def poll(cls, context):
        return _poll_generate(cls, context)

    def _items(self, context) -> list[tuple]:
        """[(LineRequest, obj, rows)] for every line to generate; raises LafalError on bad input."""
        s = _settings(context)
        default_obj = _target(context, self.target)
        texts = _script_lines(s, self.text)
        if not texts:
            raise LafalInputError(tr("There is no dialogue text; type a line or choose a Text block."))
        audio = bpy.path.abspath(self.audio or s.audio) if (self.audio or s.audio) else ""
        if audio and len(texts) > 1:
            texts = [" ".join(texts)]  # one recording = one line
        base_id = self.line_id or s.line_id
        blend = self.blend if self.properties.is_property_set("blend") else s.blend
        voice, pitch = prefs.voice_and_pitch(s, context)
        audio_dir = prefs.audio_dir(s, sound.default_audio_dir(__package__), context)
        lexicon = bpy.path.abspath(s.lexicon) if s.lexicon else ""
        rows_of, items = {}, []
        for i, raw in enumerate(texts):
            speaker, text = cast.split_speaker(raw, bpy.data.objects) if len(texts) > 1 or not self.text \
                else (None, raw)
            obj = speaker or default_obj
            line.validate_target(obj)
            if obj.name not in rows_of:
                if self.properties.is_property_set("step") and targets.is_other(obj):
                    obj[targets.STEP_PROP] = self.step
                rows_of[obj.name] = character_rows(obj, self.preset)
            req = line.LineRequest(
                line_id=base_id if len(texts) == 1 else f"{base_id}.{i + 1}", text=text, start_frame=None,
                audio=audio, guide_voice=s.guide_voice and not audio, voice=voice, pitch=pitch, rate=s.rate,
                audio_dir=audio_dir, controls=obj.lafal.controls(), lexicon=lexicon, blend=blend,
                markers={'NONE': ''}.get(s.markers, s.markers.lower()), pack_sound=s.pack_sounds,
                strength=s.strength)
            items.append((req, obj, rows_of[obj.name]))
        return items

    def _job(self, context):
        s = _settings(context)
        start = self.start_frame if self.start_frame != UNSET_FRAME else s.start_frame
        scene = context.scene
        return GenerateJob(scene, self._items(context), scene_mod.fps(scene), start)

    def _finish(self, context, job) -> set:
        if job.error:
            report(self, {"ERROR"}, job.error)
            return {"CANCELLED"}
        s = _settings(context)
        for obj, rows in {o.name: (o, r) for _, o, r in job.items}.values():
            if not obj.lafal.mapping:
                obj.lafal.set_mapping(rows)
        if s.target is None and job.items:
            s.target = job.items[0][1]
        _remove_stale_lines(self, context, job)
        res = job.results
        if not res:
            report(self, {"INFO"}, "Lafal: no line was kept.")
            return {"CANCELLED"}
        for r in res:
            for w in r["warnings"]:
                report(self, {"WARNING"}, w)
        for msg in dict.fromkeys(m for r in res for m in r["info"]):
            report(self, {"INFO"}, msg)
        names = ", ".join(dict.fromkeys(o.name for o, _ in job.written))
        report(self, {"INFO"}, "Lafal: {n} line(s), {keys} keys on {names}, frames {first:.0f}–{last:.0f}.",
               n=len(res), keys=sum(r["keys"] for r in res), names=names,
               first=min(r["frames"][0] for r in res), last=max(r["frames"][1] for r in res))
        return {"FINISHED"}

    def execute(self, context):
        try:
            job = self._job(context)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        _run_all(job)   # plans every line before the first write: all or nothing
        return self._finish(context, job)

    # a long script from the UI: steps on a timer, progress in the status bar, Esc stops (modal_gen.py)
    def invoke(self, context, event):
        from . import modal_gen
        try:
            job = self._job(context)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        if job.total <= BATCH or context.window is None:
            _run_all(job)
            return self._finish(context, job)
        return modal_gen.start(self, context, job)

    def modal(self, context, event):
        from . import modal_gen
        return modal_gen.modal(self, context, event)


class LAFAL_OT_clear(bpy.types.Operator):
    """Remove Lafal's keys, sound strip and markers of the current line (or of every line) of the target"""
    bl_idname = "lafal.clear"
    bl_label = "Clear Lip Sync"
    bl_options = {"REGISTER", "UNDO"}

    all_lines: BoolProperty(name="All Lines", default=False, description="Clear every Lafal line of the target")
    line_id: StringProperty(name="Line", options={"SKIP_SAVE"})
    target: StringProperty(name="Target", description="Object name (empty: the panel's target)",
                           options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        if not _has_settings(context):
            return False
        # a script may name the target: any object with shape keys in the file will do
        if _settings(context).resolved_target(context) is None and not _any_face():
            cls.poll_message_set(tr("Select the face mesh or set a target in the Lafal panel."))
            return False
        return True

    def execute(self, context):
        s = _settings(context)
        try:
            obj = _target(context, self.target)
            if obj is None:
                raise LafalInputError(tr("Select the face mesh or set a target in the Lafal panel."))
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        lid = None if self.all_lines else (self.line_id or s.line_id)
        n = line.clear(context.scene, obj, lid)
        if n:
            report(self, {"INFO"}, "Lafal: cleared {n} line(s) from {name}.", n=n, name=obj.name)
        elif lid:
            report(self, {"INFO"}, "Lafal: {name} has no Lafal line {lid!r}.", name=obj.name, lid=lid)
        else:
            report(self, {"INFO"}, "Lafal: nothing to clear on {name}.", name=obj.name)
        return {"FINISHED"}


class LAFAL_OT_add_face(bpy.types.Operator):
    """Append Lafal's face (shape keys named by FACS action units) and make it the target"""
    bl_idname = "lafal.add_face"
    bl_label = "Lafal Face"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _has_settings(context):
            return False
        if not face.available():
            cls.poll_message_set(tr("The bundled face (assets/face.blend) is missing from this installation."))
            return False
        return True

    def execute(self, context):
        obj = face.append_face(context)
        if obj is None:
            report(self, {"ERROR"}, "The bundled face file has no mesh with shape keys.")
            return {"CANCELLED"}
        s = _settings(context)
        s.target = obj
        obj.lafal.set_mapping(mapping.automap(obj.data.shape_keys.key_blocks.keys(), obj.lafal.preset))
        if context.view_layer is not None:
            for o in context.view_layer.objects:
                o.select_set(False)
            obj.select_set(True)
            context.view_layer.objects.active = obj
        report(self, {"INFO"}, "Lafal: added {name}.", name=obj.name)
        return {"FINISHED"}


class LAFAL_OT_automap(bpy.types.Operator):
    """Match every Lafal channel to the target's shape keys (FACS names, ARKit aliases, or the chosen rig preset)"""
    bl_idname = "lafal.automap"
    bl_label = "Auto-match Channels"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_target(cls, context)

    def execute(self, context):
        obj = _settings(context).resolved_target(context)
        chosen = None
        try:
            if targets.is_other(obj):      # a rig's poses, a 2D mouth's drawings
                rows = targets.rows_for(obj, obj.lafal.preset)
            elif obj.lafal.preset == mapping.AUTO:   # every preset tried; the report names the one that fits
                chosen, rows = mapping.automatch(obj.data.shape_keys.key_blocks.keys())
            else:
                rows = mapping.automap(obj.data.shape_keys.key_blocks.keys(), obj.lafal.preset)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        obj.lafal.set_mapping(rows)
        if rows and chosen:
            report(self, {"INFO"}, "Lafal: {n} mapping(s) onto {k} shape keys of {name} (preset {preset}).",
                   n=len(rows), k=len({k for _, k, _ in rows}), name=obj.name, preset=chosen)
        elif rows:
            report(self, {"INFO"}, "Lafal: {n} mapping(s) onto {k} shape keys of {name}.", n=len(rows),
                   k=len({k for _, k, _ in rows}), name=obj.name)
        else:
            report(self, {"WARNING"}, "Lafal: no shape key of {name} matched; pick keys in the list or choose a "
                                      "rig preset.", name=obj.name)
        return {"FINISHED"}


class LAFAL_OT_bake(bpy.types.Operator):
    """Bake the layers that move the target's shape keys into one plain action over the scene range, for export"""
    bl_idname = "lafal.bake"
    bl_label = "Bake Lines"
    bl_options = {"REGISTER", "UNDO"}

    target: StringProperty(name="Target", description="Object name (empty: the panel's target)",
                           options={"SKIP_SAVE"})
    keep_lines: BoolProperty(name="Keep Lines", default=True,
                             description="Keep Lafal's line tracks (muted) after baking, to edit and bake again")

    @classmethod
    def poll(cls, context):
        return _poll_generate(cls, context)

    def execute(self, context):
        try:
            obj = _target(context, self.target)
            line.validate_target(obj)
            res = bake.bake(context.scene, obj, keep_lines=self.keep_lines)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        report(self, {"INFO"}, "Lafal: baked {name} into {action}, frames {first}–{last}, {n} shape keys.",
               name=obj.name, action=res["action"], first=res["frames"][0], last=res["frames"][1],
               n=res["channels"])
        return {"FINISHED"}


classes = (LAFAL_OT_generate, LAFAL_OT_clear, LAFAL_OT_add_face, LAFAL_OT_automap, LAFAL_OT_bake)
