"""Several characters in one script: each line is planned on its speaker's face, on one timeline for all.

A dialogue line may name its speaker (``Siti: apa kabar``) when Siti is an object of the file; a line whose
prefix names no object keeps its colon as text ("Catatan: ..." stays dialogue).
"""
from __future__ import annotations

import math
import re

from . import line, staging

_SPEAKER = re.compile(r"^\s*([^:\n]{1,63}?)\s*:\s+(\S.*)$")


def split_speaker(text: str, objects) -> tuple[object | None, str]:
    """(object or None, dialogue) for a script line; ``objects`` is a name → object mapping (bpy.data.objects)."""
    m = _SPEAKER.match(text)
    if not m:
        return None, text.strip()
    name = m.group(1)
    obj = objects.get(name)
    if obj is None:
        low = name.casefold()
        obj = next((o for o in objects if o.name.casefold() == low), None)
    return (obj, m.group(2).strip()) if obj is not None else (None, text.strip())


def line_end(p, curves, fps: float) -> float:
    end = line.frame_bounds(curves)[1]
    return max(end, p.request.start_frame + p.analysis.get("duration", 0) * fps)


def plan_cast(items, fps: float, first_start: int, progress=None, pool=None, slim: bool = False,
              report: bool = False, ahead=None) -> list[tuple]:
    """``items``: [(LineRequest, obj, rows)]. Returns [(obj, rows, plan, curves)] (no scene change).

    A request without a start frame follows the previous line of the script (whoever spoke it) after
    ``line.GAP_S``; characters may talk over each other, but a character's own lines that overlap get a
    warning. Planned in two phases (blender/staging.py): the same plans as one line at a time."""
    return place_cast(items, fps, first_start, progress, pool, slim, report, ahead).done()


def place_cast(items, fps: float, first_start: int, progress=None, pool=None, slim: bool = False,
               report: bool = False, ahead=None, place_first: bool = False):
    """plan_cast up to placing the lines: the staging.Stager, whose ``done()`` gives plan_cast's result (with a
    pool the lines are being made in the workers meanwhile; ``ahead``: a run's staging.Ahead; ``place_first``:
    every line is placed before any is written, the batch)."""
    stage = staging.Stager(fps, pool, slim, report, ahead, place_first)
    stage.analyse_ahead([req for req, _, _ in items])
    next_start, last_end = first_start, {}
    for i, (req, obj, rows) in enumerate(items):
        if req.start_frame is None:
            req.start_frame = next_start
        pos = len(stage.out)
        last, duration = stage.add(req, obj, rows)
        end = max(last, req.start_frame + duration * fps)
        prev = last_end.get(obj.name)
        if prev is not None and req.start_frame < prev[1]:
            stage.warn(pos, f"Line {req.line_id} of {obj.name} (from frame {req.start_frame}) starts before "
                            f"{obj.name}'s line {prev[0]} ends (frame {prev[1]:.0f}); both play there.")
        if prev is None or end > prev[1]:
            last_end[obj.name] = (req.line_id, end)
        next_start = int(math.ceil(end + line.GAP_S * fps))
        if progress is not None:
            progress(i + 1)
    return stage
