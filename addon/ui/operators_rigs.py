"""Operators for characters that are not shape-key meshes: bone rigs (record poses, Rigify preset) and 2D mouths
(Grease Pencil starter mouth, image sets). Plain values → addon.blender writers → one report sentence."""
from __future__ import annotations

import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from ..blender import bones, gpencil, images, mapping, rigify, targets
from ..core.errors import LafalError
from .i18n import report

_SOURCE_ITEMS: list = []


def _source_items(self, context):
    _SOURCE_ITEMS[:] = [(c, c, f"Lafal channel {c}") for c in mapping.channels()]
    _SOURCE_ITEMS.extend((mapping.VISEME_PREFIX + v, f"class {v}", f"Viseme class {v} (paper Table 4)")
                         for v in mapping.viseme_names())
    return _SOURCE_ITEMS


def _armature(context, name: str = ""):
    obj = bpy.data.objects.get(name) if name else context.active_object
    return obj if obj is not None and obj.type == "ARMATURE" else None


def _select(context, obj) -> None:
    if context.view_layer is None:
        return
    for o in context.view_layer.objects:
        o.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj


class LAFAL_OT_record_pose(bpy.types.Operator):
    """Store the armature's current pose as the pose of a Lafal channel or viseme class (the bones go back to rest)"""
    bl_idname = "lafal.record_pose"
    bl_label = "Record Pose"
    bl_options = {"REGISTER", "UNDO"}

    source: EnumProperty(name="For", items=_source_items, description="The channel or class this pose shows")
    target: StringProperty(name="Armature", description="Armature name (empty: the active one)",
                           options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        if _armature(context) is None:
            cls.poll_message_set("Select the armature whose mouth you posed.")
            return False
        return True

    def execute(self, context):
        arm = _armature(context, self.target)
        if arm is None:
            report(self, {"ERROR"}, "Lafal: {name!r} is not an armature.", name=self.target)
            return {"CANCELLED"}
        try:
            bones.record_pose(arm, self.source)
        except (ValueError, LafalError) as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        report(self, {"INFO"}, "Lafal: recorded the {source} pose of {name}.", source=self.source, name=arm.name)
        return {"FINISHED"}


class LAFAL_OT_pose_from_action(bpy.types.Operator):
    """Use one frame of a pose action (or pose asset) as the pose of a Lafal channel or viseme class"""
    bl_idname = "lafal.pose_from_action"
    bl_label = "Pose from Action"
    bl_options = {"REGISTER", "UNDO"}

    source: EnumProperty(name="For", items=_source_items)
    action: StringProperty(name="Action", description="The pose action or pose asset")
    frame: IntProperty(name="Frame", default=-(2 ** 30), description="Frame of the pose (unset: its last key)",
                       options={"SKIP_SAVE"})
    target: StringProperty(name="Armature", options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return _armature(context) is not None

    def execute(self, context):
        arm = _armature(context, self.target)
        act = bpy.data.actions.get(self.action)
        if arm is None or act is None:
            report(self, {"ERROR"}, "Lafal: choose an armature and an action of its pose.")
            return {"CANCELLED"}
        pose = bones.pose_of_action(arm, act, None if self.frame == -(2 ** 30) else self.frame)
        if not pose:
            report(self, {"ERROR"}, "Lafal: the action {action!r} moves no bone of {name}.", action=act.name,
                   name=arm.name)
            return {"CANCELLED"}
        bones.set_pose(arm, self.source, pose)
        report(self, {"INFO"}, "Lafal: {source} of {name} uses {action!r}.", source=self.source, name=arm.name,
               action=act.name)
        return {"FINISHED"}


class LAFAL_OT_clear_poses(bpy.types.Operator):
    """Remove Lafal's poses, constraints and properties from the armature (its own bones and keys stay)"""
    bl_idname = "lafal.clear_poses"
    bl_label = "Clear Lafal Poses"
    bl_options = {"REGISTER", "UNDO"}

    source: StringProperty(name="For", description="One channel or class (empty: every pose)",
                           options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return _armature(context) is not None

    def execute(self, context):
        arm = _armature(context)
        n = int(bones.remove_pose(arm, self.source)) if self.source else bones.clear_rig(arm)
        report(self, {"INFO"}, "Lafal: removed {n} pose(s) from {name}.", n=n, name=arm.name)
        return {"FINISHED"}


class LAFAL_OT_rigify_preset(bpy.types.Operator):
    """Give a generated Rigify rig Lafal's poses for every channel (moves of jaw_master, lip.T/B, lips.L/R)"""
    bl_idname = "lafal.rigify_preset"
    bl_label = "Apply Rigify Preset"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not rigify.is_rigify(_armature(context)):
            cls.poll_message_set("Select a rig generated by Rigify (with its face).")
            return False
        return True

    def execute(self, context):
        arm = _armature(context)
        try:
            done = rigify.apply(arm)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        report(self, {"INFO"}, "Lafal: {n} channel poses on {name} from the Rigify preset.", n=len(done),
               name=arm.name)
        return {"FINISHED"}


class LAFAL_OT_add_2d_mouth(bpy.types.Operator):
    """Add a Grease Pencil mouth with ten drawn mouths, one per viseme class (LafalMouth2D)"""
    bl_idname = "lafal.add_2d_mouth"
    bl_label = "Add 2D Mouth"
    bl_options = {"REGISTER", "UNDO"}

    step: IntProperty(name="Step", default=1, min=1, max=2, description="1 = on ones, 2 = on twos")

    def execute(self, context):
        obj = gpencil.add_2d_mouth(context, step=self.step)
        _select(context, obj)
        if hasattr(context.scene, "lafal"):
            try:
                context.scene.lafal.target = obj
            except (TypeError, ValueError, AttributeError):   # the panel's target may only take meshes
                pass
        report(self, {"INFO"}, "Lafal: added {name} (ten drawings, a drawing every {step} frame(s)).", name=obj.name,
               step=self.step)
        return {"FINISHED"}


class LAFAL_OT_add_image_mouth(bpy.types.Operator):
    """Add a 2D mouth from a folder of mouth images named by class, Rhubarb (A–H, X) or Preston Blair names"""
    bl_idname = "lafal.add_image_mouth"
    bl_label = "Add Image Mouth"
    bl_options = {"REGISTER", "UNDO"}

    directory: StringProperty(name="Folder", subtype="DIR_PATH")
    step: IntProperty(name="Step", default=1, min=1, max=2)

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        import os
        from ..core.exchange import files
        try:
            folder = bpy.path.abspath(self.directory)
            if os.path.isdir(folder):      # every image checked before the first object is made
                for f in sorted(os.listdir(folder)):
                    if f.lower().endswith(images.EXTENSIONS):
                        files.check_image(os.path.join(folder, f))
            obj = images.add_image_mouth(context, folder, step=self.step)
        except LafalError as exc:
            report(self, {"ERROR"}, str(exc))
            return {"CANCELLED"}
        _select(context, obj)
        table = targets.drawing_table(obj)
        report(self, {"INFO"}, "Lafal: {name} shows {n} images for {m} of the ten classes.", name=obj.name,
               n=len(obj.children), m=len(table))
        return {"FINISHED"}


class LAFAL_OT_set_step(bpy.types.Operator):
    """Draw the 2D mouth on ones or on twos (takes effect when the line is generated again)"""
    bl_idname = "lafal.set_step"
    bl_label = "Ones or Twos"
    bl_options = {"REGISTER", "UNDO"}

    step: IntProperty(name="Step", default=1, min=1, max=2)
    target: StringProperty(name="Mouth", options={"SKIP_SAVE"})

    def execute(self, context):
        obj = bpy.data.objects.get(self.target) if self.target else context.active_object
        if targets.kind(obj) not in (targets.GPENCIL, targets.IMAGES):
            report(self, {"ERROR"}, "Lafal: choose a 2D mouth (Grease Pencil or image set).")
            return {"CANCELLED"}
        obj[targets.STEP_PROP] = self.step
        return {"FINISHED"}


classes = (LAFAL_OT_record_pose, LAFAL_OT_pose_from_action, LAFAL_OT_clear_poses, LAFAL_OT_rigify_preset,
           LAFAL_OT_add_2d_mouth, LAFAL_OT_add_image_mouth, LAFAL_OT_set_step)
