"""Blender UI of Lafal: properties, operators, sidebar panel, menus, preferences, translations.
Registered by ``addon.register()``."""
from __future__ import annotations

import bpy

from . import i18n, operators, operators_edit, operators_learn, panel, panel_edit, panel_learn, prefs, props
from . import operators_rigs, panel_rigs   # D2 (issue 11): bone rigs and 2D mouths
from . import operators_exchange
from ..blender import sound

classes = prefs.classes + props.classes + operators.classes + panel.classes + operators_edit.classes + operators_exchange.classes + \
    panel_edit.classes + operators_learn.classes + panel_learn.classes + operators_rigs.classes + panel_rigs.classes

_MENUS = (("VIEW3D_MT_object_animation", panel.draw_menu_entry),
          ("VIEW3D_MT_mesh_add", panel.draw_add_mesh_entry))


@bpy.app.handlers.persistent
def _save_pre(filepath, *_):
    sound.on_save_pre(filepath)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    props.register_props()
    panel_edit.register_props()
    for menu, fn in _MENUS:
        getattr(bpy.types, menu).append(fn)
    if _save_pre not in bpy.app.handlers.save_pre:
        bpy.app.handlers.save_pre.append(_save_pre)
    i18n.register(prefs.base_package())
    p = prefs.get()
    if p is not None and p.category and p.category != "Lafal":
        panel.set_category(p.category)


def unregister():
    i18n.unregister(prefs.base_package())
    if _save_pre in bpy.app.handlers.save_pre:
        bpy.app.handlers.save_pre.remove(_save_pre)
    for menu, fn in reversed(_MENUS):
        getattr(bpy.types, menu).remove(fn)
    panel_edit.unregister_props()
    props.unregister_props()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
