"""Moho switch data ("MohoSwitch1", the .dat files Papagayo and Rhubarb write for Moho and OpenToonz).

The first line is ``MohoSwitch1``; then one "frame name" line per change, frames counted from 1 (Moho's first
frame) as Rhubarb's DatExporter does: frame = 1 + floor(seconds × fps); a shape that lands on the frame of the one
before it is skipped, and the last line is the rest shape at the end (one frame later if it would collide).
Names: the Preston Blair set by default (Papagayo's and most Moho mouth switch layers), or Rhubarb's A–H/X.
"""
from __future__ import annotations

import functools
import math
import re

from .. import tables
from ..coart.controls import check_fps
from ..errors import LafalInputError
from . import files
from .cues import MouthCue, mouth_cues
from .shapes import PRESTON_BLAIR, RHUBARB_SHAPES

HEADER = "MohoSwitch1"
_FRAME = re.compile(r"[0-9]{1,12}")     # ASCII digits only: str.isdigit also takes '²' and '١', int() then fails


def frame_of(seconds: float, fps: float) -> int:
    return 1 + int(math.floor(seconds * fps + 1e-9))


def write(analysis: dict, fps: float = 24.0, names: str = "preston_blair") -> str:
    fps = check_fps(fps)
    cues = mouth_cues(analysis, names, step=0)
    lines, last = [HEADER], 0
    for c in cues:
        f = frame_of(c.start, fps)
        if f == last:
            continue
        lines.append(f"{f} {c.value}")
        last = f
    end = frame_of(cues[-1].end, fps)
    lines.append(f"{end + 1 if end == last else end} {PRESTON_BLAIR[-1] if names == 'preston_blair' else 'X'}")
    return "\n".join(lines) + "\n"


def read(text: str, fps: float = 24.0) -> list[MouthCue]:
    """Switch keys → cues in seconds (each lasts until the next key; the last is zero-length)."""
    fps = check_fps(fps)
    rows = [ln.split() for ln in files.lines(text) if ln.strip()]
    if not rows or rows[0] != [HEADER]:
        raise LafalInputError("A Moho switch file starts with the line MohoSwitch1.")
    files.count(len(rows) - 1, "switch keys")
    keys, last = [], 0
    for n, r in enumerate(rows[1:], 2):
        if len(r) != 2 or not _FRAME.fullmatch(r[0]):
            raise LafalInputError(f"Line {n} of the Moho switch file is not 'frame name' (a frame of 1 to 12 "
                                  "digits 0-9, a space, a mouth name).")
        if r[1] not in PRESTON_BLAIR and r[1] not in RHUBARB_SHAPES:
            raise LafalInputError(f"Unknown mouth {files.show(r[1])} on line {n} of the Moho switch file.")
        f = int(r[0])
        if f < last:
            raise LafalInputError(f"Line {n} of the Moho switch file goes back to frame {f} after frame {last}; "
                                  "the frames must increase.")
        last = f
        keys.append((files.seconds(max(f - 1, 0) / fps, f"time of frame {f} (line {n})"), r[1]))
    if not keys:
        raise LafalInputError("The Moho switch file has no switch keys (frame name lines) after MohoSwitch1.")
    return [MouthCue(a, b, v) for (a, v), (b, _) in zip(keys, keys[1:] + [keys[-1]])]


@functools.lru_cache(maxsize=None)
def _to_rhubarb() -> dict[str, str]:
    return {r["preston_blair"]: r["rhubarb"] for r in tables.load("preston_blair_shapes")}


def read_as_rhubarb(text: str, fps: float = 24.0) -> list[MouthCue]:
    """Switch keys → Rhubarb-shape cues (Preston Blair names through data/preston_blair_shapes.tsv)."""
    conv = _to_rhubarb()
    return [MouthCue(c.start, c.end, conv.get(c.value, c.value)) for c in read(text, fps)]
