"""The head control of a face and the head motion's curves on it (blender/life.py writes them).

Found as: ``obj["lafal_head"]`` (an object name or ``ARMATURE:BONE``); else the nearest parent with the custom
properties Head_Pitch/Yaw/Roll (the bundled face's LafalRig); else the nearest Empty parent whose name contains
"head". The control's values before Lafal are stored once (BASE_PROP): the NLA overrides them afterwards.
"""
from __future__ import annotations

import bpy
import numpy as np

from ..core import tables

BASE_PROP = "lafal_head_base"


def _rows():
    return tables.load("life_channels")


HEAD_CHANNELS = ("Head_Pitch", "Head_Yaw", "Head_Roll")


def _prop_path(name: str) -> str:
    return f'["{bpy.utils.escape_identifier(name)}"]'


def head_control(obj):
    """The head control as (id_block, pose bone or None, [(channel, data path, index, sign)]), or None.

    Found as: ``obj["lafal_head"]`` (an object name or ``ARMATURE:BONE``); else the nearest parent that has the
    custom properties Head_Pitch/Yaw/Roll (the bundled face's LafalRig: they drive its head bone); else the
    nearest Empty parent whose name contains "head" (its rotation)."""
    if obj is None:
        return None
    axes = [(r["channel"], int(r["axis"]), float(r["sign"] or 1)) for r in _rows() if r["axis"]]

    def rotation(id_block, pb=None):
        base = f'pose.bones["{bpy.utils.escape_identifier(pb.name)}"].rotation_euler' if pb else "rotation_euler"
        return id_block, pb, [(ch, base, ax, sg) for ch, ax, sg in axes]

    def props(id_block):
        return id_block, None, [(ch, _prop_path(ch), 0, 1.0) for ch in HEAD_CHANNELS]

    ref = obj.get("lafal_head")
    if isinstance(ref, str) and ref:
        name, _, bone = ref.partition(":")
        target = bpy.data.objects.get(name)
        if target is not None and bone and target.type == "ARMATURE" and bone in target.pose.bones:
            return rotation(target, target.pose.bones[bone])
        if target is not None and not bone:
            return props(target) if all(c in target for c in HEAD_CHANNELS) else rotation(target)
    p = obj.parent
    while p is not None:
        if all(c in p for c in HEAD_CHANNELS):
            return props(p)
        if p.type == "EMPTY" and "head" in p.name.lower():
            return rotation(p)
        p = p.parent
    return None


def _current(id_block, pb, path, index) -> float:
    holder = pb if pb is not None else id_block
    if path.startswith('["'):
        return float(id_block[path[2:-2]])
    return float(holder.rotation_euler[index])


def _bases(id_block, pb, targets) -> list[float]:
    """The control's values before Lafal, stored once (the NLA overrides them afterwards)."""
    holder = pb if pb is not None else id_block
    if BASE_PROP not in holder:
        holder[BASE_PROP] = [_current(id_block, pb, path, i) for _, path, i, _ in targets]
    return [float(x) for x in holder[BASE_PROP]]


def head_parts(obj, channels: dict):
    """(id block, control name, curves {(path, index): (frames, values)}, bases) of the head channels on the
    head control, or None when there is none."""
    ctl = head_control(obj)
    if ctl is None:
        return None
    id_block, pb, targets = ctl
    base = _bases(id_block, pb, targets)
    curves, bases = {}, {}
    for (ch, path, index, sign), b in zip(targets, base):
        ks = channels.get(ch)
        if ks:
            curves[(path, index)] = (np.array([k[0] for k in ks], float), b + sign * np.array([k[1] for k in ks], float))
            bases[(path, index)] = b
    return id_block, (id_block.name if pb is None else f"{id_block.name}:{pb.name}"), curves, bases
