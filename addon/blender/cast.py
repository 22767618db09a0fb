"""Several characters in one script: each line is planned on its speaker's face, on one timeline for all.

A dialogue line may name its speaker (``Siti: apa kabar``) when Siti is an object of the file; a line whose
prefix names no object keeps its colon as text ("Catatan: ..." stays dialogue).
"""
from __future__ import annotations

import math
import re

from ..core.errors import LafalInputError
from . import line, targets, timings_store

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
    end = max(float(f.max()) for f, _ in curves.values())
    return max(end, p.request.start_frame + p.analysis.get("duration", 0) * fps)


FINISH_EVERY = 128   # lines whose keys are made together (a pending line holds its per-frame arrays until then)


def _has_edits(obj, line_id) -> bool:
    """The animator's stored edits for the line (they are applied after the timings: the line's end may move)."""
    if timings_store.find(obj, line_id) is None:
        return False
    try:
        rec = timings_store.load(obj, line_id)
    except LafalInputError:
        return True
    return bool(rec and rec["edits"])


def plan_cast(items, fps: float, first_start: int, progress=None) -> list[tuple]:
    """``items``: [(LineRequest, obj, rows)]. Returns [(obj, rows, plan, curves)] (no scene change).

    A request without a start frame follows the previous line of the script (whoever spoke it) after
    ``line.GAP_S``; characters may talk over each other, but a character's own lines that overlap get a
    warning.

    Two phases, the same plans as one line.plan_lines call per line: a line's end is known before its keys are
    made (coart.Pending.last_frame), so the next line is placed at once and the keys of FINISH_EVERY lines are made
    together (coart.finish_many). Rigs, 2D mouths and lines with stored edits are planned whole, one by one."""
    out, next_start, last_end, pending = [], first_start, {}, []
    late = {}   # out index → warnings said after the animation's (as when a line is planned whole)
    for i, (req, obj, rows) in enumerate(items):
        if req.start_frame is None:
            req.start_frame = next_start
        if targets.is_other(obj) or _has_edits(obj, req.line_id):
            (p, curves), = line.plan_lines([req], fps, obj, rows, req.start_frame)
            end = line_end(p, curves, fps)
        else:
            p, pend = line.begin(req, fps, line.frames_for(rows))
            curves = None
            pending.append((len(out), pend))
            end = max(pend.last_frame, req.start_frame + p.analysis.get("duration", 0) * fps)
        prev = last_end.get(obj.name)
        if prev is not None and req.start_frame < prev[1]:
            (p.warnings if curves is not None else late.setdefault(len(out), [])).append(f"Line {req.line_id} of {obj.name} (from frame {req.start_frame}) starts before "
                              f"{obj.name}'s line {prev[0]} ends (frame {prev[1]:.0f}); both play there.")
        if prev is None or end > prev[1]:
            last_end[obj.name] = (req.line_id, end)
        next_start = int(math.ceil(end + line.GAP_S * fps))
        out.append((obj, rows, p, curves))
        if len(pending) >= FINISH_EVERY:
            _finish(out, pending, late)
        if progress is not None:
            progress(i + 1)
    _finish(out, pending, late)
    return out


def _finish(out, pending, late) -> None:
    """Make the keys of the pending lines together and their curves (as plan_lines does after plan)."""
    from ..core import coart
    if not pending:
        return
    docs = coart.finish_many([pend for _, pend in pending])
    for (j, _), doc in zip(pending, docs):
        obj, rows, p, _ = out[j]
        line.with_animation(p, doc)
        p.warnings += late.pop(j, [])
        timings_store.carry_edits(obj, p)
        out[j] = (obj, rows, p, line.curves_for(obj, p, rows))
    pending.clear()
