"""Bulk F-Curve writing: one curve of Bézier keys with Blender's plain auto-clamped handles, the way the core
simplified them (coart/keys.py), without queueing a notifier per curve (see fill_fcurve)."""
from __future__ import annotations

import bpy
import numpy as np


def _enum_value(struct, prop, ident) -> int:
    return struct.bl_rna.properties[prop].enum_items[ident].value


BEZIER = _enum_value(bpy.types.Keyframe, "interpolation", "BEZIER")
AUTO_CLAMPED = _enum_value(bpy.types.Keyframe, "handle_left_type", "AUTO_CLAMPED")
SMOOTHING_NONE = _enum_value(bpy.types.FCurve, "auto_smoothing", "NONE")


def fill_fcurve(fcurves, path: str, frames, values, index: int = 0):
    """One F-Curve with len(frames) Bézier keys, written in bulk.

    The core simplified the keys against Blender's plain auto-clamped handles (coart/keys.py): the default
    'CONT_ACCEL' smoothing would bend the curve between keys differently, so the curve gets 'NONE' — through
    foreach_set on the collection: ``fc.auto_smoothing = ...`` queues a notifier per action that headless Blender
    never clears, and every later removal of a datablock walks that queue (Clear All grew quadratic)."""
    fc = fcurves.new(path, index=index)
    ptr = fc.as_pointer()
    smooth = np.empty(len(fcurves), dtype=np.int32)
    fcurves.foreach_get("auto_smoothing", smooth)
    smooth[next(i for i, f in enumerate(fcurves) if f.as_pointer() == ptr)] = SMOOTHING_NONE
    fcurves.foreach_set("auto_smoothing", smooth)
    n = len(frames)
    kp = fc.keyframe_points
    kp.add(n)
    co = np.empty(2 * n, dtype=np.float32)
    co[0::2] = frames
    co[1::2] = values
    kp.foreach_set("co", co)
    if not _add_defaults_ok(kp):
        kp.foreach_set("interpolation", np.full(n, BEZIER, dtype=np.int32))
        kp.foreach_set("handle_left_type", np.full(n, AUTO_CLAMPED, dtype=np.int32))
        kp.foreach_set("handle_right_type", np.full(n, AUTO_CLAMPED, dtype=np.int32))
    fc.update()  # sorts and recomputes the auto-clamped handles
    return fc


# keyframe_points.add() makes Bézier keys with auto-clamped handles whatever the preferences say (ED_keyframes_add:
# "ignoring user-preference gives predictable results for API"), so the three enum columns (slow to set: one RNA
# call per key) are only set on a Blender that does otherwise — checked once, on the first curve written.
_ADD_DEFAULTS: list = []


def _add_defaults_ok(kp) -> bool:
    if not _ADD_DEFAULTS:
        _ADD_DEFAULTS.append(all(k.interpolation == "BEZIER" and k.handle_left_type == "AUTO_CLAMPED"
                                 and k.handle_right_type == "AUTO_CLAMPED" for k in kp))
    return _ADD_DEFAULTS[0]
