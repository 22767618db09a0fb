"""Which NLA track is whose, and finding a line's track without walking them all (blender/keys.py's lookups).

A Lafal track is known by its action's ``lafal_line`` property: the line id, "" for the rest track, or
pages.PAGE_MARK for a page of several lines (blender/pages.py); any other track is the user's.
"""
from __future__ import annotations

import hashlib

from . import pages

LINE_PROP = "lafal_line"


def _track_action(track):
    return track.strips[0].action if len(track.strips) else None


def _line_of(track):
    """The line id of a Lafal line track, "" for the rest track, None for a track of the user's.

    Read from the action's ``lafal_line`` property, never from the track name: names stop at 63 bytes (two long
    ids would share one) and a line may well be called "rest" or "Lafal: rest"."""
    act = _track_action(track)
    line = act.get(LINE_PROP) if act is not None else None
    return line if isinstance(line, str) else None


def _lines_of(track) -> list[str]:
    """Every line id a track holds: one for a line's own track, several for a page (blender/pages.py)."""
    lid = _line_of(track)
    if not lid:
        return []
    if lid == pages.PAGE_MARK:
        return pages.ids(_track_action(track))
    return [lid]


def _is_page(track) -> bool:
    return _line_of(track) == pages.PAGE_MARK


def _is_rest(track) -> bool:
    return _line_of(track) == ""


def _lafal_tracks(ad):
    return [t for t in ad.nla_tracks if _line_of(t) is not None] if ad else []


# Writing or clearing one line must not walk every track: a script of 10,000 lines would be quadratic. The owner
# keeps an index {line id: track name} of every line track (written by write_line, kept by the clears); a line is
# looked up by that name in C (collection.get) and checked by the action's property. An id missing from the index
# has no track; an entry that does not check out (the user renamed or deleted the track, another module retagged
# it) makes one pass over the tracks rebuild the index. Code that adds or retags line tracks behind these
# functions' back calls forget_index(owner). The topmost line track (where the next line goes) is recorded too.
NAME_BYTES = 63   # Blender keeps at most 63 bytes of a name, cut at a character boundary
INDEX_PROP = "lafal_tracks"
TOP_PROP = "lafal_top_track"
TOP_AT_PROP = "lafal_top_track_at"
LIFE_INDEX_PROP = "lafal_life_tracks"   # life.py's index of life tracks, same scheme (dropped by forget_index too)


def _fit_name(name: str, limit: int = NAME_BYTES) -> str:
    raw = name.encode("utf-8")
    return name if len(raw) <= limit else raw[:limit].decode("utf-8", "ignore")


def slot(line_id) -> str:
    """An ID-property key for a line id: the id itself when it fits in 63 bytes, else "#" + a hash of it."""
    raw = str(line_id)
    return raw if len(raw.encode("utf-8")) <= NAME_BYTES else "#" + hashlib.sha1(raw.encode("utf-8")).hexdigest()[:20]


def unique_track_name(ad, name: str, taken: str | None = None) -> str:
    """``name``, or ``name.001``… when it is ambiguous: cut at 63 bytes (two long ids cut alike) or equal to
    ``taken`` (a line "rest" is "Lafal: rest" like the rest track). Blender 5 does not make NLA track names unique;
    lookups by name then still find the right track."""
    fitted = _fit_name(name)
    if fitted == name and fitted != taken:
        return fitted
    base = _fit_name(name, NAME_BYTES - 4)
    for n in range(1, 1000):
        cand = f"{base}.{n:03d}"
        if ad.nla_tracks.get(cand) is None:
            return cand
    return fitted


def forget_index(owner) -> None:
    """Drop the owner's track indexes, mouth and life (rebuilt in one pass on the next lookup): call after adding,
    renaming back or retagging Lafal line or life tracks other than through keys.py / life.py."""
    for prop in (INDEX_PROP, TOP_PROP, TOP_AT_PROP, LIFE_INDEX_PROP):
        if owner is not None and owner.get(prop) is not None:
            try:
                del owner[prop]
            except (TypeError, KeyError, AttributeError, RuntimeError):
                pass


def _owner_set(owner, prop, value) -> None:
    try:
        owner[prop] = value
    except (TypeError, AttributeError, RuntimeError):   # linked data: no index, lookups scan
        pass


def _rebuild_index(ad, prop: str = INDEX_PROP, tag=None) -> dict:
    """One pass: {line id: [tracks]}; the owner's index ``prop`` is rewritten from it. ``tag``: a track's line id
    or None (default: mouth line tracks; life.py passes its own for the life tracks)."""
    found = {}
    for t in (ad.nla_tracks if ad else ()):
        got = _lines_of(t) if tag is None else tag(t)
        for lid in (got if isinstance(got, list) else [got]):
            if lid:
                found.setdefault(lid, []).append(t)
    if ad is not None:
        _owner_set(ad.id_data, prop, {slot(lid): ts[-1].name for lid, ts in found.items()})
    return found


def _index(ad, prop: str = INDEX_PROP, tag=None):
    ix = ad.id_data.get(prop)
    if ix is None or not hasattr(ix, "keys"):
        _rebuild_index(ad, prop, tag)
        ix = ad.id_data.get(prop)
    return ix if ix is not None and hasattr(ix, "keys") else None


def _tracks_of(ad, line_id) -> list:
    """The track(s) of line ``line_id``."""
    if ad is None:
        return []
    lid = str(line_id)
    ix = _index(ad)
    if ix is None:     # the index cannot be kept (linked data)
        return [t for t in ad.nla_tracks if lid in _lines_of(t)]
    name = ix.get(slot(lid))
    if name is None:
        return []
    t = ad.nla_tracks.get(name)
    if t is not None and (_line_of(t) == lid or (_is_page(t) and lid in _lines_of(t))):
        return [t]
    return _rebuild_index(ad).get(lid, [])   # renamed, removed or retagged behind our back


def _index_line(ad, line_id, track, at=None) -> None:
    """Record the line's new track, which is now the topmost line track (at index ``at`` when known)."""
    ix = _index(ad)
    if ix is not None:
        ix[slot(line_id)] = track.name
    _owner_set(ad.id_data, TOP_PROP, track.name)
    _owner_set(ad.id_data, TOP_AT_PROP, at if at is not None else ad.nla_tracks.find(track.name))


def _unindex(ad, line_ids) -> None:
    ix = ad.id_data.get(INDEX_PROP) if ad is not None else None
    if ix is None or not hasattr(ix, "keys"):
        return
    for lid in line_ids:
        ix.pop(slot(lid), None)


def _find_rest(ad):
    for t in (ad.nla_tracks if ad else ()):
        if _is_rest(t):
            return t
    return None


def _top_line_track(ad, skip=()):
    return _top_at(ad, skip)[0]


def _top_at(ad, skip=()) -> tuple:
    """(topmost line track, its index or None). The record holds its name and index: ``tracks[i]`` only follows
    links (no name compares over every track, as get() does), the name checks it."""
    if ad is None:
        return None, None
    owner, tracks = ad.id_data, ad.nla_tracks
    name, at = owner.get(TOP_PROP), owner.get(TOP_AT_PROP)
    if isinstance(name, str):
        if isinstance(at, int) and at >= 0:
            try:
                t = tracks[at]
            except IndexError:
                t = None
            if t is not None and t.name == name and _line_of(t) and t not in skip:
                return t, at
        t = tracks.get(name)
        if t is not None and _line_of(t) and t not in skip:
            return t, None
    top = None   # not recorded or stale: one pass from the bottom (indexing from the top is linear per step)
    for t in tracks:
        if _line_of(t) and t not in skip:
            top = t
    return top, None
