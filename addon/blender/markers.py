"""Optional word timeline markers of a line.

Markers are scene-wide and cannot carry custom properties, so the owner of a line's markers (the character's
shape-key datablock) records their names and frames in ``owner["lafal_markers"][line id]`` (a hash for ids over
63 bytes); a line's markers are found by that record, never by a name prefix — two characters with the same
line id, or ids such as "1" and "1:", never touch each other's markers. The name shown is
``<character>/<line id>:<word>``.
"""
from __future__ import annotations

import hashlib

RECORD = "lafal_markers"


def marker_name(character: str, line_id: str, word: str) -> str:
    return f"{character}/{line_id}:{word}" if character else f"{line_id}:{word}"


def _records(owner):
    return owner.get(RECORD) if owner is not None else None


def _slot(line_id) -> str:
    # ID-property names stop at 63 bytes: the id itself when it fits, else "#" + a hash of it
    raw = str(line_id)
    return raw if len(raw.encode("utf-8")) <= 63 else "#" + hashlib.sha1(raw.encode("utf-8")).hexdigest()[:20]


def recorded(owner, line_id) -> list:
    """The line's recorded markers: [{"name": ..., "frame": ...}] (timings_store compares them with the scene)."""
    rec = _records(owner)
    return list(rec.get(_slot(line_id)) or []) if rec is not None else []


def remove_line(scene, owner, line_id: str) -> int:
    return remove_lines(scene, owner, [line_id])


def remove_lines(scene, owner, line_ids) -> int:
    """remove_line for many lines in one pass over the scene's markers (Clear All of 10,000 lines)."""
    rec = _records(owner)
    if rec is None:
        return 0
    slots = [s for s in dict.fromkeys(_slot(i) for i in line_ids) if s in rec]
    if not slots:
        return 0
    wanted = {}
    for slot in slots:
        for r in rec[slot]:
            k = (str(r["name"]), int(r["frame"]))
            wanted[k] = wanted.get(k, 0) + 1
    mine = []
    for m in scene.timeline_markers:
        k = (m.name, m.frame)
        if wanted.get(k):
            wanted[k] -= 1
            mine.append(m)
    for m in mine:
        scene.timeline_markers.remove(m)
    for slot in slots:
        del rec[slot]
    return len(mine)


def add_words(scene, owner, line_id: str, words, character: str = "") -> int:
    """``words``: [(text, frame), ...]; ``owner``: the ID that records them (the character's Key)."""
    remove_line(scene, owner, line_id)
    made = []
    for text, frame in words:
        m = scene.timeline_markers.new(marker_name(character, line_id, text), frame=int(round(frame)))
        made.append({"name": m.name, "frame": m.frame})
    if owner.get(RECORD) is None:
        owner[RECORD] = {}
    owner[RECORD][_slot(line_id)] = made
    return len(made)
