"""Lafal: Indonesian text to lip sync on FACS-named shape keys (Blender extension).

``import addon.core`` works without bpy; the Blender UI is imported only by ``register()``.
"""


def register():
    from . import ui
    ui.register()


def unregister():
    from . import ui
    ui.unregister()
