"""Write a line's life channels (core/life): blinks and brows on the face's shape keys, head motion on the head
control — each in NLA tracks of their own, so the user can mute them or key over them.

On each owner (the mesh's Key for the blink/brow keys of data/life_channels.tsv; the head control for the head,
see head_control) a line's life is the track ``Lafal life: <id>`` (REPLACE, nothing outside its strip) over one
``Lafal life: rest`` track (HOLD) that keeps each channel's value from before Lafal touched it — 0 for shape keys,
the control's pose for the head — since NLA evaluates a channel outside every strip to its RNA default (1.0 for a
shape key: the eyes would stay shut). Tracks are found by their action's ``lafal_life`` property (the line id;
"" for the rest), not by name, and are not mouth lines: keys.line_ids does not list them.
"""
from __future__ import annotations

import functools

import bpy
import numpy as np

from ..core import tables
from . import compat, keys, pages
# the head control lives in life_head.py (re-exported: transaction, packing and tests read them here)
from .life_head import BASE_PROP, HEAD_CHANNELS, _bases, _current, _prop_path, head_control, head_parts  # noqa: F401

TRACK_PREFIX = "Lafal life: "
REST_NAME = "Lafal life: rest"
LIFE_PROP_ACTION = "lafal_life"       # on the action: the line id ("" for the rest track)


def _rows():
    return tables.load("life_channels")


def shape_rows(key_names) -> list[tuple[str, str, float]]:
    """(channel, shape key, weight) for the life channels the mesh has keys for."""
    return list(_shape_rows(tuple(key_names)))


@functools.lru_cache(maxsize=64)   # asked for every line written: the same face, the same answer
def _shape_rows(key_names: tuple) -> tuple:
    return tuple(_find_shape_rows(key_names))


def _find_shape_rows(key_names) -> list[tuple[str, str, float]]:
    names = set(key_names)
    out = []
    for row in _rows():
        if not row["keys"]:
            continue
        for alt in (a.strip() for a in row["keys"].split("|")):
            ks = [k.strip() for k in alt.split("+") if k.strip()]
            if ks and all(k in names for k in ks):
                out += [(row["channel"], k, 1.0) for k in ks]
                break
    return out


INDEX_PROP = keys.LIFE_INDEX_PROP   # on the owner: {line id: track name} of every life line track (keys.py's scheme)


def _life_of(track):
    """The line id of a life track ("" for the rest), None for any other track."""
    act = track.strips[0].action if len(track.strips) else None
    lid = act.get(LIFE_PROP_ACTION) if act is not None else None
    return lid if isinstance(lid, str) else None


def _lives_of(track) -> list[str]:
    """The line ids whose life a track holds: one, several for a page (blender/life_pages.py), none for the rest."""
    lid = _life_of(track)
    if not lid:
        return []
    if lid == pages.PAGE_MARK:
        return pages.ids(track.strips[0].action)
    return [lid]


def _unpack(id_block, tracks) -> bool:
    found = False
    for t in tracks:
        if _life_of(t) == pages.PAGE_MARK:
            pages.unpack(id_block, t)
            found = True
    return found


def _tracks(id_block, line_id=None):
    """Life tracks on ``id_block``: all (line_id None, one pass), the rest ("") or one line's (by the index)."""
    ad = id_block.animation_data if id_block is not None else None
    if ad is None:
        return []
    if line_id is None:
        return [t for t in ad.nla_tracks if _life_of(t) is not None]
    if str(line_id) == "":
        rest = _rest(ad)
        return [rest] if rest is not None else []
    return _line_tracks(ad, str(line_id))


def _rest(ad):
    t = ad.nla_tracks.get(REST_NAME)
    if t is not None and _life_of(t) == "":
        return t
    return next((t for t in ad.nla_tracks if _life_of(t) == ""), None)   # renamed by the user


def _rebuild_index(ad) -> dict:
    return keys._rebuild_index(ad, INDEX_PROP, _lives_of)


def _index(ad):
    return keys._index(ad, INDEX_PROP, _lives_of)


def _line_tracks(ad, lid: str) -> list:
    """A line's life track by the index, checked by its action's property; a stale entry rebuilds the index."""
    ix = _index(ad)
    if ix is None:
        return [t for t in ad.nla_tracks if lid in _lives_of(t)]
    name = ix.get(keys.slot(lid))
    if name is None:
        return []
    t = ad.nla_tracks.get(name)
    if t is not None and (_life_of(t) == lid or lid in _lives_of(t)):
        return [t]
    return _rebuild_index(ad).get(lid, [])


def _has_lines(ad) -> bool:
    ix = _index(ad)
    return bool(len(ix)) if ix is not None else any(_life_of(t) for t in ad.nla_tracks)


def forget_index(id_block) -> None:
    """Drop ``id_block``'s track indexes (keys.forget_index drops this one too)."""
    keys.forget_index(id_block)


def _remove_track(ad, track):
    acts = [s.action for s in track.strips if s.action]
    ad.nla_tracks.remove(track)
    for a in acts:
        if a.users == 0:
            bpy.data.actions.remove(a, do_unlink=False)


def _new_track(ad, name, act, slot, extrapolation, prev=None):
    track = ad.nla_tracks.new(prev=prev)
    track.name = name
    strip = track.strips.new(name, int(round(act.frame_range[0])), act)
    if getattr(strip, "action_slot", None) != slot:   # strips.new picks the action's slot (keys._add_track)
        compat.assign_strip_slot(strip, slot)
    strip.extrapolation = extrapolation
    strip.blend_type = "REPLACE"
    return track


def _sync_rest(id_block, targets, base) -> None:
    """The rest track holds every channel a life track drives at its base value (added channels appended)."""
    ad = id_block.animation_data or id_block.animation_data_create()
    rest = _rest(ad)
    if rest is None:
        act, slot = compat.new_action_for(id_block, REST_NAME)
        act[LIFE_PROP_ACTION] = ""
        # right above the mouth's rest track when there is one, under the user's tracks: they mix over it, and it
        # stays near the bottom, where a lookup by name (which walks from the bottom) finds it at once
        rest = _new_track(ad, REST_NAME, act, slot, "HOLD", prev=keys._find_rest(ad))
    act = rest.strips[0].action
    have = {(fc.data_path, fc.array_index) for fc in compat.action_fcurves(act)}
    fcs = compat.fcurve_collection(act, act.slots[0] if getattr(act, "slots", None) and len(act.slots) else None)
    keys.fill_fcurves(fcs, [(path, index, (0.0, 1.0), (b, b)) for (path, index), b in zip(targets, base)
                            if (path, index) not in have])


def write_track(id_block, line_id: str, curves: dict, base: dict) -> None:
    """Replace line ``line_id``'s life track on ``id_block``: curves = {(data path, index): (frames, values)},
    base = {(data path, index): value outside the line}."""
    clear_track(id_block, line_id, keep_rest=True)
    if not curves:
        clear_track(id_block, line_id)
        return
    _sync_rest(id_block, list(curves), [base[k] for k in curves])
    ad = id_block.animation_data
    act, slot = compat.new_action_for(id_block, TRACK_PREFIX + str(line_id))
    act[LIFE_PROP_ACTION] = str(line_id)
    fcs = compat.fcurve_collection(act, slot)
    keys.fill_fcurves(fcs, [(path, index, fr, v) for (path, index), (fr, v) in curves.items()])
    lo = min(float(np.min(fr)) for fr, _ in curves.values())
    hi = max(float(np.max(fr)) for fr, _ in curves.values())
    keys.set_whole_range(act, lo, hi)
    # a line "rest" is not named like the rest track, two long ids cut alike get .001: lookups by name stay right
    name = keys.unique_track_name(ad, TRACK_PREFIX + str(line_id), taken=REST_NAME)
    track = _new_track(ad, name, act, slot, "NOTHING")
    ix = _index(ad)
    if ix is not None:
        ix[keys.slot(line_id)] = track.name


def clear_track(id_block, line_id: str | None = None, keep_rest: bool = False) -> int:
    """Remove one line's (or every) life track; the rest track goes with the last line."""
    if id_block is None or id_block.animation_data is None:
        return 0
    if line_id is None:
        return clear_tracks(id_block, None, keep_rest)
    ad = id_block.animation_data
    if _unpack(id_block, _line_tracks(ad, str(line_id))):   # a packed line: its page's lines on their own tracks
        ad = id_block.animation_data
    gone = _line_tracks(ad, str(line_id))
    for t in gone:
        _remove_track(ad, t)
    ix = ad.id_data.get(INDEX_PROP)
    if gone and ix is not None and hasattr(ix, "keys"):
        ix.pop(keys.slot(line_id), None)
    if gone and not keep_rest and not _has_lines(ad):
        rest = _rest(ad)
        if rest is not None:
            _remove_track(ad, rest)
    return len(gone)


def clear_tracks(id_block, line_ids=None, keep_rest: bool = False) -> int:
    """Remove the life tracks of ``line_ids`` (all when None) in one pass over the tracks; the rest track goes
    with the last line."""
    ad = id_block.animation_data if id_block is not None else None
    if ad is None:
        return 0
    wanted = None if line_ids is None else {str(i) for i in line_ids}
    gone, rests, acts = [], [], []
    if wanted is not None:   # a page keeping some of its lines: those on tracks of their own first
        _unpack(id_block, [t for t in ad.nla_tracks if _life_of(t) == pages.PAGE_MARK
                           and wanted & set(_lives_of(t)) and not set(_lives_of(t)) <= wanted])
    for t in ad.nla_tracks:
        lid = _life_of(t)
        if lid == "":
            rests.append(t)
        elif lid is not None and (wanted is None or set(_lives_of(t)) <= wanted):
            gone += [(i, t) for i in _lives_of(t)]
    for t in dict.fromkeys(t for _, t in gone):
        acts += [s.action for s in t.strips if s.action]
        ad.nla_tracks.remove(t)
    if wanted is None:
        forget_index(id_block)
    else:
        ix = id_block.get(INDEX_PROP)
        if ix is not None and hasattr(ix, "keys"):
            for lid, _ in gone:
                ix.pop(keys.slot(lid), None)
    if not keep_rest and (wanted is None or not _has_lines(ad)):
        for t in rests:
            acts += [s.action for s in t.strips if s.action]
            ad.nla_tracks.remove(t)
    unused = [a for a in dict.fromkeys(acts) if a.users == 0]
    if unused:
        bpy.data.batch_remove(unused)
    return len(gone)


def line_ids(id_block) -> list[str]:
    return [lid for t in _tracks(id_block) for lid in _lives_of(t)]


def write_head(obj, line_id: str, channels: dict) -> str | None:
    """The head channels on the head control; returns the control's name (None when there is none)."""
    parts = head_parts(obj, channels)
    if parts is None:
        return None
    id_block, name, curves, bases = parts
    write_track(id_block, line_id, curves, bases)
    return name


def clear_head(obj, line_id: str | None = None) -> int:
    ctl = head_control(obj)
    return clear_track(ctl[0], line_id) if ctl is not None else 0


def shape_curves(obj, life: dict) -> dict:
    """The blink/brow curves of ``life`` on the face's shape keys: {(data path, 0): (frames, values)}."""
    ch = life["channels"]
    key = obj.data.shape_keys
    curves = {}
    for src, key_name, w in (shape_rows(key.key_blocks.keys()) if key else []):
        ks = ch.get(src)
        if ks:
            curves[(keys.data_path(key_name), 0)] = (np.array([k[0] for k in ks], float),
                                                     w * np.array([k[1] for k in ks], float))
    return curves


def write(obj, line_id: str, life: dict, on_key: bool = True, head: str | None = None) -> dict:
    """Write ``life`` (core.life.life(...)) for the line: returns a summary (shape keys, head control, blinks).
    ``on_key=False``: the blink/brow keys are in the line's page already (blender/pages.py), only the head goes."""
    key = obj.data.shape_keys
    rows = shape_rows(key.key_blocks.keys()) if key else []
    if key is not None and on_key:
        curves = shape_curves(obj, life)
        if curves and key.animation_data is None:
            key.animation_data_create()
        write_track(key, line_id, curves, {k: 0.0 for k in curves})
    else:   # the keys are in a page already: only which shape keys they are (shape_curves' keys)
        curves = {(keys.data_path(k), 0) for src, k, _ in rows if life["channels"].get(src)}
    head = head or write_head(obj, line_id, life["channels"])   # head: packed already (the control's name)
    info = [] if head else ["No head control (set the face's \"lafal_head\" property): no head motion."]
    if not curves:
        info.append("The face has no blink or brow shape keys: no blinks or brows.")
    return {"shape_keys": sorted(k for _, k, _ in rows if (keys.data_path(k), 0) in curves), "head": head,
            "blinks": len(life["events"]["blinks"]), "info": info}


def clear(obj, line_id: str | None = None) -> int:
    """Remove the life of one line (or of all lines)."""
    key = obj.data.shape_keys if obj is not None and obj.type == "MESH" else None
    return clear_track(key, line_id) + clear_head(obj, line_id)


def clear_lines(obj, line_ids) -> int:
    """Remove the life of the lines ``line_ids`` (every line when None): one pass over each owner's tracks."""
    key = obj.data.shape_keys if obj is not None and obj.type == "MESH" else None
    ctl = head_control(obj)
    return clear_tracks(key, line_ids) + (clear_tracks(ctl[0], line_ids) if ctl is not None else 0)


# --- hooks called by line.py (plan → write → clear) ------------------------------------------------------------

LIFE_PROP, SEED_PROP, CAPTIONS_PROP = "lafal_life", "lafal_life_seed", "lafal_captions"


def wants_life(obj, req=None) -> bool:
    """The line's switch: the request's, else the character's ``obj["lafal_life"]``, else on when the face has
    life keys or a head control (the bundled face does)."""
    if req is not None and getattr(req, "life", None) is not None:
        return bool(req.life)
    if LIFE_PROP in obj:
        return bool(obj[LIFE_PROP])
    sk = obj.data.shape_keys if obj.type == "MESH" else None
    return bool((sk and shape_rows(sk.key_blocks.keys())) or head_control(obj))


def life_seed(obj, req=None) -> int:
    seed = getattr(req, "life_seed", None) if req is not None else None
    return int(seed if seed is not None else obj.get(SEED_PROP, 0))


def wants_captions(scene, req=None) -> bool:
    if req is not None and getattr(req, "captions", None) is not None:
        return bool(req.captions)
    return bool(scene.get(CAPTIONS_PROP, False))


def make(obj, p) -> dict:
    """The line's life (core.life.life) with the character's seed."""
    from ..core.life import life as make_life
    return make_life(p.analysis, fps=p.fps, start_frame=p.request.start_frame, seed=life_seed(obj, p.request))


def after_write(scene, obj, p, packed: dict | None = None, head: str | None = None) -> dict:
    """Life tracks and caption strips of a written line, as its request (or the character/scene) asks; returns
    summary extras. ``packed``: the line's life, whose blink/brow keys are in its page already (and its head
    motion when ``head`` names the control)."""
    from . import captions
    req, out, info = p.request, {}, []
    if obj.type == "MESH" and (packed is not None or wants_life(obj, req)):
        data = packed if packed is not None else make(obj, p)
        s = write(obj, req.line_id, data, on_key=packed is None, head=head)
        info += s.pop("info")
        out["life"] = s
    elif obj.type == "MESH":
        clear(obj, req.line_id)
    if wants_captions(scene, req):
        out["captions"] = captions.write(scene, req.line_id, p.analysis, req.start_frame, p.fps)
    else:
        captions.clear(scene, req.line_id)
    if p.animation.get("strength"):
        from ..core.coart.strength import format_range
        info.append(format_range(p.animation["strength"]).capitalize() + ".")
    out["info"] = info
    return out


def after_clear(scene, obj, line_id: str) -> None:
    from . import captions
    if obj is not None and obj.type == "MESH":
        clear(obj, line_id)
    captions.clear(scene, line_id)


def after_clear_lines(scene, obj, line_ids, every: bool = False) -> None:
    """after_clear for many lines in one pass per collection; ``every``: all of ``obj``'s life tracks go (Clear
    All), not only those of ``line_ids``. Captions belong to a line id: those of ``line_ids`` go."""
    from . import captions
    if obj is not None and obj.type == "MESH":
        clear_lines(obj, None if every else line_ids)
    if line_ids:
        captions.clear_lines(scene, line_ids)
