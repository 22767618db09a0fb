"""Pages of head motion: the life of a run's packed lines on the head control, many lines to one track
(blender/pages.py has the why and the mouth's pages; issue 9.11).

A line's own life track is REPLACE over the life rest track and plays nothing outside its frames. A page does the
same with one strip: REPLACE, and the strip's influence keyed (constant) 1 on each line's frames and 0 from the
frame after, so between lines the rest track (the control's pose) shows. Each line's keys are its own, with FREE
end handles where Blender puts an end key's auto-clamped ones (pages._fill), so the head moves exactly as on the
line's own track. The blink and brow keys of a packed line ride in the mouth's page instead (they are shape keys).
"""
from __future__ import annotations

import json

import bpy
import numpy as np

from . import compat, pages
from .fcurves import SMOOTHING_NONE, _enum_value

BASES_PROP = "lafal_page_bases"   # JSON [[data path, index, base]]: each channel's value outside the lines
CONSTANT = _enum_value(bpy.types.Keyframe, "interpolation", "CONSTANT")


def place(id_block, items, label: str):
    """One page on ``id_block`` for ``items`` = [(line id, curves {(path, index): (frames, values)}, bases
    {(path, index): value}, (first, last))], in frame order with room between lines (pages.groups)."""
    from . import keys, life
    chans: dict[tuple, list] = {}
    bases: dict[tuple, float] = {}
    rows = []
    for lid, curves, base, (first, last) in items:
        for k, fv in curves.items():
            chans.setdefault(k, []).append(fv)
            bases[k] = base[k]
        rows.append([str(lid), first, last, None, None])
    order = sorted(chans)
    life._sync_rest(id_block, order, [bases[k] for k in order])
    ad = id_block.animation_data
    name = keys.unique_track_name(ad, life.TRACK_PREFIX + label, taken=life.REST_NAME)
    act, slot = compat.new_action_for(id_block, name)
    act[life.LIFE_PROP_ACTION] = pages.PAGE_MARK
    act[pages.PAGE_PROP] = json.dumps(rows, ensure_ascii=False)
    act[BASES_PROP] = json.dumps([[p, i, bases[(p, i)]] for p, i in order])
    fcurves = compat.fcurve_collection(act, slot)
    made = [fcurves.new(p, index=i) for p, i in order]
    fcurves.foreach_set("auto_smoothing", np.full(len(fcurves), SMOOTHING_NONE, dtype=np.int32))
    for fc, k in zip(made, order):
        pages._fill(fc, *pages._channel_arrays(chans[k], zeros=False))
    keys.set_whole_range(act, min(r[1] for r in rows), max(r[2] for r in rows))
    track = life._new_track(ad, name, act, slot, "NOTHING")
    _key_influence(track.strips[0], rows)
    ix = life._index(ad)
    if ix is not None:
        for r in rows:
            ix[keys.slot(r[0])] = track.name
    return act


def _key_influence(strip, rows) -> None:
    strip.use_animated_influence = True
    fc = strip.fcurves.find("influence")
    kp = fc.keyframe_points
    while len(kp):
        kp.remove(kp[0])
    co = []
    for _, first, last, _, _ in rows:
        co += [first, 1.0, last + 1.0, 0.0]
    kp.add(len(co) // 2)
    kp.foreach_set("co", np.array(co, dtype=np.float32))
    kp.foreach_set("interpolation", np.full(len(kp), CONSTANT, dtype=np.int32))
    fc.update()


def unpack(id_block, track) -> list[str]:
    """Every line of the head page ``track`` back on a life track of its own, the page gone."""
    from . import keys, life
    act = track.strips[0].action
    rows = pages.lines(act)
    bases = {(p, int(i)): float(b) for p, i, b in json.loads(act.get(BASES_PROP) or "[]")}
    parts = []
    for lid, first, last, _, _ in rows:
        curves = {}
        for fc in compat.action_fcurves(act):
            n = len(fc.keyframe_points)
            co = np.empty(2 * n, dtype=np.float32)
            fc.keyframe_points.foreach_get("co", co)
            x, y = co[0::2].astype(float), co[1::2].astype(float)
            m = (x >= first - 1e-3) & (x <= last + 1e-3)
            if m.sum() >= 2:
                curves[(fc.data_path, fc.array_index)] = (x[m], y[m])
        parts.append((lid, curves))
    ad = id_block.animation_data
    ad.nla_tracks.remove(track)
    if act.users == 0:
        bpy.data.actions.remove(act, do_unlink=False)
    keys.forget_index(id_block)
    for lid, curves in parts:
        if curves:
            life.write_track(id_block, lid, curves, {k: bases.get(k, 0.0) for k in curves})
    return [r[0] for r in rows]
