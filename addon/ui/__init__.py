"""Blender UI of Lafal: scene settings, operators, sidebar panel. Registered by ``addon.register()``."""
from __future__ import annotations

import bpy

from . import operators, panel, props

classes = props.classes + operators.classes + panel.classes


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    props.register_props()
    bpy.types.VIEW3D_MT_object.append(panel.draw_menu_entry)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(panel.draw_menu_entry)
    props.unregister_props()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
