"""Shape-key keys for a dialogue line: one action per line, placed as an NLA strip on the Key datablock.

How Lafal shares the Key with the user (also in README.md, "How keys are written"):
- Each line is an action ``Lafal: <line id>`` in its own NLA track of the same name (strip extrapolation NOTHING,
  so a line only acts during its own frames). The Key's active action — the user's own keys — is never touched
  and is evaluated on top of the NLA stack, so the user's keys on other channels survive and win where both key
  the same channel.
- Below the line tracks sits ``Lafal: rest``: one constant 0 key per channel any line drives. Without it, NLA
  evaluates a channel outside every strip to the RNA default of ``ShapeKey.value``, which is 1.0 (mouth wide open
  between lines).
- Lines blend ADD by default (Replace/Combine per line): a user's own track under the lines (a smile on a
  shared channel) stays visible while Lafal speaks. The rest track goes under the user's tracks (they are
  copied above it once, see _lift_tracks), so they mix over 0. A new line's track goes right above the topmost
  line track (the first on top of the stack), so user tracks added above Lafal's stay above.
- Regenerating a line removes that line's track and action only.
Keys are written in bulk: ``keyframe_points.add`` + ``foreach_set`` (Bézier, auto-clamped handles).
"""
from __future__ import annotations

import math

import bpy
import numpy as np

from . import compat, pages
# re-exported: writers and tests use keys.fill_fcurve & co (fill_fcurves below looks fill_fcurve up here)
from .fcurves import AUTO_CLAMPED, BEZIER, SMOOTHING_NONE, _enum_value, fill_fcurve  # noqa: F401

PREFIX = "Lafal: "
REST = "Lafal: rest"
from .tracks import LINE_PROP  # noqa: E402  (one definition, tracks.py)


def track_name(line_id: str) -> str:
    return PREFIX + str(line_id)


_PATHS: dict[str, str] = {}   # key name → data path (asked ~40 times a line when a run packs 10,000 lines)


def data_path(key_name: str) -> str:
    path = _PATHS.get(key_name)
    if path is None:
        if key_name.startswith('["'):   # a custom property of an Object owner (rigs, 2D mouths: blender/targets.py)
            path = key_name
        else:
            path = f'key_blocks["{bpy.utils.escape_identifier(key_name)}"].value'
        if len(_PATHS) < 4096:
            _PATHS[key_name] = path
    return path


from .tracks import (INDEX_PROP, LIFE_INDEX_PROP, NAME_BYTES, TOP_AT_PROP, TOP_PROP, _find_rest,  # noqa: F401
                     _fit_name, _index, _index_line, _is_page, _is_rest, _lafal_tracks, _line_of, _lines_of,
                     _owner_set, _rebuild_index, _top_at, _top_line_track, _track_action, _tracks_of, _unindex,
                     forget_index, slot, unique_track_name)


def _rest_is_lowest(ad, rest) -> bool:
    """No Lafal line track lies under the rest track."""
    for t in ad.nla_tracks:
        if t == rest:
            return True
        if _line_of(t):
            return False
    return False


def fill_fcurves(fcurves, items) -> list:
    """fill_fcurve for each of ``items`` = [(data path, array index, frames, values)]."""
    return [fill_fcurve(fcurves, path, frames, values, index) for path, index, frames, values in items]


def _remove_track(ad, track) -> None:
    actions = [s.action for s in track.strips if s.action]
    ad.nla_tracks.remove(track)
    for act in actions:
        if act.users == 0:   # nothing uses it: no need to search the file for users (do_unlink walks every ID)
            bpy.data.actions.remove(act, do_unlink=False)


def line_ids(key) -> list[str]:
    ad = key.animation_data
    return [line for t in (ad.nla_tracks if ad else ()) for line in _lines_of(t)]


def line_action(key, line_id: str):
    """The action that plays the line (for a packed line, its page's: other lines' keys are in it too)."""
    tracks = _tracks_of(key.animation_data, line_id)
    return _track_action(tracks[0]) if tracks else None


def line_frame_range(key, line_id: str):
    tracks = _tracks_of(key.animation_data, line_id)
    if not tracks:
        return None
    act = _track_action(tracks[0])
    if _is_page(tracks[0]):
        row = next(r for r in pages.lines(act) if r[0] == str(line_id))
        return (float(row[1]), float(row[2]))
    return tuple(act.frame_range)


def _unpack_pages(key, tracks) -> bool:
    """Unpack the pages among ``tracks`` (their lines on tracks of their own); True when there was one."""
    found = False
    for t in tracks:
        if _is_page(t):
            pages.unpack(key, t)
            found = True
    return found


def _driven_paths(ad) -> set[str]:
    paths = set()
    for t in _lafal_tracks(ad):
        if not _is_rest(t):
            paths.update(fc.data_path for fc in compat.action_fcurves(_track_action(t)))
    return paths


def _sync_rest(key, added: set[str] | None = None) -> None:
    """Make the rest track the lowest Lafal track and key every driven channel at 0 in it.

    ``added``: only these paths are new (a line was written): skip the full scan and the pruning."""
    ad = key.animation_data
    paths = set(added) if added is not None else _driven_paths(ad)
    rest = _find_rest(ad)
    if not paths:
        if rest:
            _remove_track(ad, rest)
        return
    if rest is None or not _rest_is_lowest(ad, rest):
        tracks = _lafal_tracks(ad)
        if added is not None:
            paths = _driven_paths(ad)
        # NLA tracks can only be appended on top: rebuild the Lafal stack (the actions stay).
        lines = [(t.name, _track_action(t), _track_blend(t)) for t in tracks if not _is_rest(t)]
        for t in tracks:
            if _is_rest(t):
                _remove_track(ad, t)
            else:
                ad.nla_tracks.remove(t)
        act, slot = compat.new_action_for(key, REST)
        act[LINE_PROP] = ""
        _add_track(ad, REST, act, slot, "HOLD")
        for name, line_act, blend in lines:
            if line_act:
                _add_track(ad, name, line_act, _first_slot(line_act), "NOTHING", blend)
        rest = _lafal_tracks(ad)[0]
    # a channel that a user track below the rest animates keeps the user's value as the base the lines add to
    paths -= _user_paths_below(ad, rest)
    act = _track_action(rest)
    have = {fc.data_path for fc in compat.action_fcurves(act)}
    fcurves = compat.fcurve_collection(act, _first_slot(act))
    fill_fcurves(fcurves, [(path, 0, (0.0, 1.0), (0.0, 0.0)) for path in sorted(paths - have)])
    if added is None:
        for fc in list(compat.action_fcurves(act)):
            if fc.data_path not in paths:
                fcurves.remove(fc)


def _first_slot(action):
    slots = getattr(action, "slots", None)
    return slots[0] if slots is not None and len(slots) else None


# How a line mixes with what lies below it (the rest track, the user's own tracks). ADD is the default: NLA's
# neutral value for ShapeKey.value is its RNA default 1.0, so COMBINE would add (value - 1) and REPLACE hides
# a user's smile on a shared channel while the line plays; ADD puts the speech on top of the smile.
BLEND_MODES = ("ADD", "REPLACE", "COMBINE")
DEFAULT_BLEND = "ADD"


def _track_blend(track) -> str:
    return track.strips[0].blend_type if len(track.strips) else DEFAULT_BLEND


def _user_paths_below(ad, rest) -> set[str]:
    """Data paths that non-Lafal tracks under the rest track animate."""
    out = set()
    for t in ad.nla_tracks:
        if t == rest:
            break
        if _line_of(t) is None:
            for s in t.strips:
                if s.action:
                    out.update(fc.data_path for fc in compat.action_fcurves(s.action))
    return out


def _add_track(ad, name, action, slot, extrapolation, blend="REPLACE", prev=None):
    # prev: the track to insert above (None: on top of the stack)
    track = ad.nla_tracks.new(prev=prev)
    track.name = name
    strip = track.strips.new(name, int(round(action.frame_range[0])), action)
    if getattr(strip, "action_slot", None) != slot:   # strips.new picks the action's slot; assigning walks all strips
        compat.assign_strip_slot(strip, slot)
    strip.extrapolation = extrapolation
    strip.blend_type = blend
    return track


def _ensure_rest(key) -> None:
    """Create the rest track before the first line, so it sits under every line track — and under the user's
    own tracks: they then mix over 0, not over NLA's neutral 1.0 (a REPLACE smile at influence 0.6 shows 0.6)."""
    ad = key.animation_data
    if _find_rest(ad) is None and _top_line_track(ad) is None:
        act, slot = compat.new_action_for(key, REST)
        act[LINE_PROP] = ""
        users = list(ad.nla_tracks)
        rest = _add_track(ad, REST, act, slot, "HOLD")
        if users:
            _lift_tracks(ad, users, rest)


# Plain action strips can be copied exactly; anything else (meta, transition, sound strips, animated influence
# or time) stays where it is and the rest track skips its channels instead (_user_paths_below).
_STRIP_COPY = ("action_frame_start", "action_frame_end", "scale", "repeat", "frame_start", "frame_end",
               "blend_in", "blend_out", "use_auto_blend", "blend_type", "extrapolation", "influence",
               "use_reverse", "use_sync_length", "mute")


def _liftable(track) -> bool:
    return all(s.type == "CLIP" and s.action is not None and not s.use_animated_influence
               and not s.use_animated_time and not len(s.fcurves) for s in track.strips)


def _lift_tracks(ad, tracks, rest) -> None:
    """NLA tracks cannot be moved from Python: copy the user's ``tracks`` above ``rest`` and remove the originals,
    when every strip copies exactly; otherwise leave them all alone."""
    if not all(_liftable(t) for t in tracks):
        return
    made, prev = [], rest
    try:
        for t in tracks:
            new = ad.nla_tracks.new(prev=prev)
            made.append(new)
            new.name, new.mute, new.lock = t.name, t.mute, t.lock
            for s in t.strips:
                c = new.strips.new(s.name, int(s.frame_start), s.action)
                compat.assign_strip_slot(c, getattr(s, "action_slot", None))
                for prop in _STRIP_COPY:
                    setattr(c, prop, getattr(s, prop))
                if any(abs(getattr(c, p) - getattr(s, p)) > 1e-4 for p in ("frame_start", "frame_end",
                                                                              "action_frame_start", "scale")):
                    raise ValueError("strip did not copy exactly")
            prev = new
    except (ValueError, TypeError, RuntimeError):
        for n in made:
            ad.nla_tracks.remove(n)
        return
    solo = [t.name for t in tracks if t.is_solo]
    for t in tracks:
        ad.nla_tracks.remove(t)
    for n in made:
        if n.name in solo:
            n.is_solo = True


def write_line(key, line_id: str, curves: dict, blend: str = DEFAULT_BLEND,
               action_name: str | None = None) -> "bpy.types.Action":
    """Replace line ``line_id`` on Key ``key`` with ``curves`` = {shape key name: (frames, values)}.
    ``action_name``: the action's name (actions are file-wide: line.py adds the character's name).

    The line's track goes right above the topmost Lafal track, so user tracks above Lafal's stay above."""
    if blend not in BLEND_MODES:
        raise ValueError(f"blend must be one of {', '.join(BLEND_MODES)}, not {blend!r}")
    had_ad = key.animation_data is not None
    ad = key.animation_data or key.animation_data_create()
    old = _tracks_of(ad, line_id)   # replaced only once the new line is complete: all or nothing
    if _unpack_pages(key, old):     # a packed line: its page's lines first go on tracks of their own
        old = _tracks_of(ad, line_id)
    had_rest = _find_rest(ad) is not None
    name = unique_track_name(ad, track_name(line_id), taken=REST)
    act = track = None
    try:
        _ensure_rest(key)
        act, slot = compat.new_action_for(key, action_name or name)
        act[LINE_PROP] = str(line_id)
        fcurves = compat.fcurve_collection(act, slot)
        fill_fcurves(fcurves, [(data_path(k), 0, f, v) for k, (f, v) in curves.items()])
        lo = min((float(np.min(f)) for f, _ in curves.values()), default=0.0)
        hi = max((float(np.max(f)) for f, _ in curves.values()), default=0.0)
        if curves:
            set_whole_range(act, lo, hi)
        # above the topmost line track; the first line goes on top of the stack (over the user's existing layers)
        top, top_at = _top_at(ad)
        track = _add_track(ad, name, act, slot, "NOTHING", blend, prev=top)
    except BaseException:
        if track is not None:
            ad.nla_tracks.remove(track)
        if act is not None and act.users == 0:
            bpy.data.actions.remove(act, do_unlink=False)
        rest = None if had_rest else _find_rest(ad)
        if rest is not None:
            _remove_track(ad, rest)
        if not had_ad and not len(ad.nla_tracks) and ad.action is None:
            key.animation_data_clear()
        raise
    for t in old:
        _remove_track(ad, t)
    _sync_rest(key, {data_path(k) for k in curves})
    # the new track's index follows from the old top's when nothing below it moved (the usual new line)
    _index_line(ad, line_id, track, top_at + 1 if top_at is not None and not old and had_rest else None)
    return act


def set_whole_range(act, lo: float, hi: float) -> None:
    """A whole-frame range for the action, so its NLA strip starts exactly where the action does (no time shift):
    the keys' own range when it is whole already (the usual case), else a manual one. Setting the manual range
    queues a notifier per action that headless Blender never clears, and every later removal of any datablock
    walks that queue: Clear All of 10,000 lines took 39 s for it."""
    a, b = math.floor(lo), max(math.ceil(hi), math.floor(lo) + 1)
    if (a, b) != (lo, hi):
        act.use_frame_range = True
        act.frame_start, act.frame_end = a, b


def clear_line(key, line_id: str, sync: bool = True) -> bool:
    ad = key.animation_data
    _unpack_pages(key, _tracks_of(ad, line_id))
    found = False
    for t in _tracks_of(ad, line_id):
        _remove_track(ad, t)
        found = True
    if found:
        _unindex(ad, [line_id])
    if found and sync:
        _sync_rest(key)
    return found


def clear_lines(key, line_ids=None) -> list[str]:
    """Remove several lines (every line when ``line_ids`` is None) in one pass; returns the ids removed.
    Clearing 10,000 lines one by one re-synced the rest track and removed actions one at a time (quadratic)."""
    ad = key.animation_data
    wanted = None if line_ids is None else {str(i) for i in line_ids}
    gone, actions = [], []
    if wanted is not None:   # a page that keeps some of its lines: those go on tracks of their own first
        split = [t for t in _lafal_tracks(ad) if _is_page(t) and wanted & set(_lines_of(t))
                 and not set(_lines_of(t)) <= wanted]
        _unpack_pages(key, split)
    for t in _lafal_tracks(ad):
        ids = _lines_of(t)
        if ids and (wanted is None or set(ids) <= wanted):
            actions.extend(s.action for s in t.strips if s.action)
            ad.nla_tracks.remove(t)
            gone.extend(ids)
    unused = [a for a in dict.fromkeys(actions) if a.users == 0]
    if unused:
        bpy.data.batch_remove(unused)
    if wanted is None:
        forget_index(key)         # no line left: an empty index is rebuilt for free
    else:
        _unindex(ad, gone)
    if gone:
        _sync_rest(key)
    return gone


def user_overlap(key, curves: dict) -> list[str]:
    """Shape keys Lafal is about to drive that the Key's own (user) action also keys: the user's keys win there."""
    ad = key.animation_data
    act = ad.action if ad else None
    if act is None or act.get(LINE_PROP) is not None:
        return []
    keyed = {fc.data_path for fc in compat.action_fcurves(act)}
    return sorted(k for k in curves if data_path(k) in keyed)
