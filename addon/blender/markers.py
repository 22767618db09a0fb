"""Optional word timeline markers, named ``<line id>:<word>`` so a line's own markers can be replaced."""
from __future__ import annotations


def _prefix(line_id: str) -> str:
    return f"{line_id}:"


def remove_line(scene, line_id: str) -> int:
    mine = [m for m in scene.timeline_markers if m.name.startswith(_prefix(line_id))]
    for m in mine:
        scene.timeline_markers.remove(m)
    return len(mine)


def add_words(scene, line_id: str, words) -> int:
    """``words``: [(text, frame), ...]."""
    remove_line(scene, line_id)
    for text, frame in words:
        scene.timeline_markers.new(f"{line_id}:{text}", frame=int(round(frame)))
    return len(words)
