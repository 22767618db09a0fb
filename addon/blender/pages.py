"""Pages: many lines of one run in one action, one NLA track and one strip (issue 9.11).

Why: Blender's cost of a new NLA track or strip grows with the tracks and strips already on the datablock (each
``nla_tracks.new`` / ``strips.new`` walks them all, and a strip's name check hashes every strip name): with one
track per line, 5,000 lines on a face cost ~20 ms a line in those two calls alone, 10,000 lines were quadratic.
A run that writes at least PACK_FROM new lines onto one Key packs them PAGE_LINES to a page instead, so the
tracks grow by one per page.

A page keeps every line exactly as its own track would play it, at every whole frame:
- each line's keys are its own (the core's simplified keys, auto-clamped handles between them);
- around each line, on every channel it drives, a 0 key one frame before its first and one after its last frame:
  between lines the page adds nothing (ADD blending over the rest track, as a line's own strip outside its frames);
- a line's first and last key get FREE handles placed where Blender puts an end key's auto-clamped handles (flat,
  1/2.5614 of the interval to its one neighbour, checked in tests/blender/test_pages.py), since the 0 key next to it
  would otherwise bend its auto handle and the curve inside the line.
Only lines that can be packed exactly are: ADD blending (the default), every channel of a group keyed over the
group's whole frame range, at least GAP frames between lines. The blink and brow keys of a packed line's life ride
in the page too (their own frame range; a line alone has them on a life track of its own).

The page's action says which lines it holds (PAGE_PROP: JSON [[line id, first, last, life first, life last]])
and carries keys.LINE_PROP = PAGE_MARK, so keys.py sees a Lafal line track. Anything that changes one line of a
page (regenerating it alone, Update Line, clearing it, a run that rewrites only some of its lines) first unpacks
the page: each of its lines goes back on a track of its own (``unpack``), with the same keys.
"""
from __future__ import annotations

import json

import bpy
import numpy as np

from . import compat
from .fcurves import AUTO_CLAMPED, SMOOTHING_NONE, _enum_value

PAGE_MARK = "\x1fpage"     # keys.LINE_PROP of a page's action (no line id a user types starts with \x1f)
PAGE_PROP = "lafal_page"   # JSON [[line id, first, last, life first, life last], ...]
LIFE_PATHS_PROP = "lafal_page_life"   # JSON [data path, ...]: the page's channels that are life, not mouth
PAGE_LINES = 64            # lines per page: unpacking one page (a one-line change) stays cheap
PACK_FROM = 64             # a run packs an owner's lines from this many on (smaller runs: a track per line)
GAP = 3                    # frames from one line's last frame to the next one's first (room for two 0 keys)
HANDLE = 2.5614            # Blender: an auto handle reaches 1/2.5614 of its interval in x (as coart/keys.py)
FREE = _enum_value(bpy.types.Keyframe, "handle_left_type", "FREE")


def kind(track) -> str | None:
    """"mouth" for a page of mouth keys on a Key, "life" for a page of head motion (blender/life_pages.py)."""
    act = track.strips[0].action if len(track.strips) else None
    if act is None:
        return None
    if act.get("lafal_line") == PAGE_MARK:
        return "mouth"
    if act.get("lafal_life") == PAGE_MARK:
        return "life"
    return None


def is_page(track) -> bool:
    return kind(track) == "mouth"


def lines(act) -> list[list]:
    """[[line id, first, last, life first, life last]] of a page's action ([] for any other action)."""
    try:
        rows = json.loads(act.get(PAGE_PROP) or "[]")
    except (TypeError, ValueError):
        return []
    return [r for r in rows if isinstance(r, list) and len(r) == 5 and isinstance(r[0], str)]


def ids(act) -> list[str]:
    return [r[0] for r in lines(act)]


def span(curves: dict):
    """(first, last) whole frames when every channel of ``curves`` {name: (frames, values)} is keyed from the
    first to the last frame of the group (at least two keys), else None."""
    if not curves:
        return None
    ends = {(float(f[0]), float(f[-1])) for f, _ in curves.values() if len(f) >= 2}
    if len(ends) != 1 or any(len(f) < 2 for f, _ in curves.values()):
        return None
    a, b = next(iter(ends))
    return (a, b) if a == int(a) and b == int(b) and b > a else None


def groups(items, limit: int | None = None) -> list[list]:
    """Consecutive packable items [(line id, mouth curves, life curves, (first, last))] cut into pages: a new page
    when the next line starts less than GAP frames after the last one ends (or before it), or the page is full."""
    limit = limit or PAGE_LINES
    out, cur, end = [], [], None
    for it in items:
        first, last = it[3]
        if cur and (len(cur) >= limit or first < end + GAP):
            out.append(cur)
            cur = []
        cur.append(it)
        end = last
    if cur:
        out.append(cur)
    return out


ZERO, FIRST, LAST = 1, 2, 3   # kinds of keys whose handles a page sets itself (0: auto-clamped)


def _channel_arrays(segments, zeros: bool = True):
    """One channel's keys over the page: each line's keys (at least two), between a 0 key before and after it
    (``zeros``); returns (x, y, kind) with kind ZERO / FIRST / LAST for the keys whose handles are set here."""
    lens = np.array([len(f) for f, _ in segments])
    fx = np.concatenate([np.asarray(f, float) for f, _ in segments])
    fy = np.concatenate([np.asarray(v, float) for _, v in segments])
    pad = 2 if zeros else 0
    at = np.concatenate([[0], np.cumsum(lens + pad)[:-1]]) + pad // 2   # where each line's first key goes
    first_in = np.concatenate([[0], np.cumsum(lens)[:-1]])              # ... and where it is in fx
    n = len(fx) + pad * len(segments)
    x, y, kind = np.empty(n), np.zeros(n), np.zeros(n, np.int8)
    idx = np.arange(len(fx)) + np.repeat(at - first_in, lens)
    x[idx], y[idx] = fx, fy
    kind[at], kind[at + lens - 1] = FIRST, LAST
    if zeros:
        x[at - 1], x[at + lens] = fx[first_in] - 1.0, fx[first_in + lens - 1] + 1.0
        kind[at - 1] = kind[at + lens] = ZERO
    return x, y, kind


def _free_handles(x, y, kind):
    """Left and right handles: flat; a line's end key reaches 1/HANDLE of the interval to its one neighbour
    inside the line (Blender's auto-clamped end key, both sides alike), a 0 key 1/HANDLE of a frame."""
    n = len(x)
    gap = np.ones(n)
    d = x[1:] - x[:-1]
    length = np.full(n, 1.0 / HANDLE)
    first, last = np.flatnonzero(kind == FIRST), np.flatnonzero(kind == LAST)
    gap[:-1] = d
    length[first] = gap[first] / HANDLE
    gap[1:] = d
    length[last] = gap[last] / HANDLE
    return np.stack([x - length, y], axis=1), np.stack([x + length, y], axis=1)


def _fill(fc, x, y, kind):
    """The keys of one page channel: auto-clamped handles, FREE ones (set here) on the ``kind`` keys; one
    update() computes the auto-clamped handles and leaves the free ones as they are."""
    n = len(x)
    free = kind != 0
    kp = fc.keyframe_points
    kp.add(n)
    co = np.empty((n, 2), dtype=np.float32)
    co[:, 0], co[:, 1] = x, y
    kp.foreach_set("co", co.ravel())
    hl, hr = _free_handles(x, y, kind)
    hl[~free], hr[~free] = co[~free], co[~free]          # placeholders: update() sets the auto ones
    types = np.where(free, FREE, AUTO_CLAMPED).astype(np.int32)
    kp.foreach_set("handle_left_type", types)
    kp.foreach_set("handle_right_type", types)
    kp.foreach_set("handle_left", hl.astype(np.float32).ravel())
    kp.foreach_set("handle_right", hr.astype(np.float32).ravel())
    fc.update()
    return fc


def write(key, items, name: str, action_name: str | None = None):
    """One page on Key ``key`` for ``items`` = [(line id, mouth curves {shape key: (frames, values)}, life
    curves {data path: (frames, values)}, (first, last))] (from ``groups``). Returns (action, slot); keys.py
    places the track."""
    from . import keys
    chans: dict[str, list] = {}
    life_paths = set()
    rows = []
    for lid, mouth, life, (first, last) in items:
        for k, fv in mouth.items():
            chans.setdefault(keys.data_path(k), []).append(fv)
        lspan = span(life) if life else None
        for path, fv in (life or {}).items():
            chans.setdefault(path, []).append(fv)
            life_paths.add(path)
        rows.append([str(lid), first, last, *(lspan or (None, None))])
    act, slot = compat.new_action_for(key, action_name or name)
    act["lafal_line"] = PAGE_MARK
    act[PAGE_PROP] = json.dumps(rows, ensure_ascii=False)
    act[LIFE_PATHS_PROP] = json.dumps(sorted(life_paths))
    fcurves = compat.fcurve_collection(act, slot)
    made = [fcurves.new(path, index=0) for path in sorted(chans)]
    # before the first handles are computed; through the collection (fcurves.fill_fcurve: no notifier per curve)
    fcurves.foreach_set("auto_smoothing", np.full(len(fcurves), SMOOTHING_NONE, dtype=np.int32))
    for fc, path in zip(made, sorted(chans)):
        _fill(fc, *_channel_arrays(chans[path]))
    lo = min(float(fc.keyframe_points[0].co[0]) for fc in made)
    hi = max(float(fc.keyframe_points[-1].co[0]) for fc in made)
    keys.set_whole_range(act, lo, hi)
    return act, slot


def _path_name(path: str) -> str:
    """The shape key of ``key_blocks["…"].value``."""
    inner = path[len('key_blocks["'):-len('"].value')]
    return inner.replace('\\"', '"').replace("\\\\", "\\")


def line_curves(act, row) -> tuple[dict, dict]:
    """A page line's own keys back: (mouth {shape key: (frames, values)}, life {data path: (frames, values)})."""
    lid, first, last, lfirst, llast = row
    life_paths = set(json.loads(act.get(LIFE_PATHS_PROP) or "[]"))
    mouth, life = {}, {}
    for fc in compat.action_fcurves(act):
        n = len(fc.keyframe_points)
        co = np.empty(2 * n, dtype=np.float32)
        fc.keyframe_points.foreach_get("co", co)
        x, y = co[0::2].astype(float), co[1::2].astype(float)
        is_life = fc.data_path in life_paths
        a, b = (lfirst, llast) if is_life else (first, last)
        if a is None:
            continue
        m = (x >= a - 1e-3) & (x <= b + 1e-3)
        if m.sum() < 2:
            continue
        if is_life:
            life[fc.data_path] = (x[m], y[m])
        else:
            mouth[_path_name(fc.data_path)] = (x[m], y[m])
    return mouth, life


def unpack(key, track, action_name=None) -> list[str]:
    """Every line of the page ``track`` back on a track of its own (life keys on a life track), the page gone."""
    from . import keys, life as life_mod
    if kind(track) == "life":
        from . import life_pages
        return life_pages.unpack(key, track)
    act = track.strips[0].action
    rows = lines(act)
    ad = key.animation_data
    parts = [(row, *line_curves(act, row)) for row in rows]
    keys._remove_track(ad, track)
    keys.forget_index(key)
    for row, mouth, life in parts:
        if mouth:
            keys.write_line(key, row[0], mouth, blend="ADD",
                            action_name=action_name(row[0]) if action_name else None)
        if life:
            life_mod.write_track(key, row[0], {(p, 0): fv for p, fv in life.items()}, {(p, 0): 0.0 for p in life})
    return [r[0] for r in rows]


def retag(act, mapping) -> None:
    """Rename the page's line ids with ``mapping`` (old → new; transactions park lines under another id)."""
    rows = lines(act)
    for r in rows:
        r[0] = mapping(r[0])
    act[PAGE_PROP] = json.dumps(rows, ensure_ascii=False)


def remove_actions(actions) -> None:
    unused = [a for a in dict.fromkeys(actions) if a is not None and a.users == 0]
    if unused:
        bpy.data.batch_remove(unused)


def place(key, items, action_name: str | None = None):
    """Write a page (``write``) and put its track where a line's own track would go: right above the topmost
    Lafal track, over the rest track. The lines must not be on ``key`` already. Returns the page's action."""
    from . import keys
    ad = key.animation_data or key.animation_data_create()
    first, last = str(items[0][0]), str(items[-1][0])
    name = keys.unique_track_name(ad, keys.track_name(first if len(items) == 1 else f"{first} … {last}"),
                                  taken=keys.REST)
    act = track = None
    try:
        keys._ensure_rest(key)
        act, slot = write(key, items, name, action_name)
        top, _ = keys._top_at(ad)
        track = keys._add_track(ad, name, act, slot, "NOTHING", "ADD", prev=top)
    except BaseException:
        if track is not None:
            ad.nla_tracks.remove(track)
        if act is not None and act.users == 0:
            bpy.data.actions.remove(act, do_unlink=False)
        raise
    keys._sync_rest(key, {fc.data_path for fc in compat.action_fcurves(act)})
    ix = keys._index(ad)
    if ix is not None:
        for lid, *_ in items:
            ix[keys.slot(lid)] = track.name
    keys._owner_set(key, keys.TOP_PROP, track.name)
    keys._owner_set(key, keys.TOP_AT_PROP, ad.nla_tracks.find(track.name))
    return act
