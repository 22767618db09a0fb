"""Co-articulation: timed phonemes (ANALYSIS JSON) → per-channel FACS curves (ANIMATION JSON). No bpy.

Passes, each a module with a testable function, in the spirit of Rhubarb's animation passes:
  targets      viseme class / phoneme → per-channel weights            (targets.phoneme_target, targets.scale)
  segments     phonemes → mouth-time segments, lead, pauses, min hold, diphones         (segments.plan)
  dominance    Cohen–Massaro blending per channel at integer frames                     (dominance.blend)
  constraints  pauses relax, p/b/m closure, f/v labiodental, clamp                      (constraints.apply)
  keys         few [frame, value] keys per channel, no Bézier overshoot                 (keys.all_channel_keys)
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..errors import LafalInputError
from ..gcpause import no_gc
from . import constraints, dominance, keys, segments, targets, timings
from .controls import Controls, check_fps, make_controls
from .report import format_report, report

__all__ = ["animate", "report", "format_report", "Controls", "make_controls", "run_passes"]


def _check_start(start_frame) -> int:
    if isinstance(start_frame, bool) or not isinstance(start_frame, (int, float)) \
            or not math.isfinite(start_frame) or float(start_frame) != int(start_frame):
        raise LafalInputError(f"The start frame must be a whole number, not {start_frame!r}.")
    return int(start_frame)


@functools.lru_cache(maxsize=4096)
def _scaled(unit: str, controls: Controls) -> np.ndarray:
    """A phoneme's target after the controls (cached across calls: a batch of lines shares its controls)."""
    out = targets.scale(targets.phoneme_target(unit), controls)
    out.setflags(write=False)
    return out


def run_passes(analysis: dict, fps: float, start_frame: int, controls: Controls) -> dict:
    """All passes; returns the intermediate results (for tests and the report)."""
    timed = timings.read(analysis)
    plan = segments.plan(timed, timings.duration(analysis, timed), controls, fps)
    n = int(math.ceil(plan.end_time * fps)) + 1
    frames = np.arange(start_frame, start_frame + n)

    scaled = functools.partial(_scaled, controls=controls)
    units = [s.unit for s in plan.segments]
    names = list(dict.fromkeys(units))
    where = {u: k for k, u in enumerate(names)}
    seg_targets = np.stack([scaled(u) for u in names])[[where[u] for u in units]]
    values, cls_w = dominance.blend(plan.segments, frames, start_frame, fps, controls, seg_targets)
    blended = values.copy()
    mandatory, hits = constraints.apply(values, cls_w, frames, start_frame, fps, timed, plan, controls, scaled)
    return {"timed": timed, "plan": plan, "frames": frames, "values": values, "blended": blended,
            "class_weights": cls_w, "mandatory": mandatory, "closure_frames": hits}


def _num(x: float):
    return int(x) if float(x).is_integer() else x


def animate(analysis: dict, fps: float = 24.0, start_frame: int = 1, **controls) -> dict:
    """ANIMATION JSON for an ANALYSIS dict (docs/ARCHITECTURE.md). Controls: see coart.controls.Controls."""
    fps = check_fps(fps)
    start_frame = _check_start(start_frame)
    c = make_controls(**controls)
    with no_gc():  # building ~10^6 small lists for an hour of dialogue (see core/gcpause.py)
        return _animate(analysis, fps, start_frame, c)


def _animate(analysis: dict, fps: float, start_frame: int, c: Controls) -> dict:
    r = run_passes(analysis, fps, start_frame, c)
    frames, values, mandatory = r["frames"], r["values"], r["mandatory"]
    channels = dict(zip(targets.channels(), keys.all_channel_keys(frames, values, mandatory, c.tolerance)))
    timed, dip = r["timed"], r["plan"].diphones
    # sound time -> frame, once per distinct time (phoneme boundaries repeat as diphone boundaries)
    times = {t for p in timed for t in (p.start, p.end)} | {t for d in dip for t in d[2:]}
    fr = {t: round(start_frame + t * fps, 3) for t in times}
    phon = [{"symbol": p.symbol, "viseme": p.viseme, "start_frame": fr[p.start], "end_frame": fr[p.end]}
            for p in timed]
    w = np.round(r["class_weights"], 3).tolist()
    return {
        "fps": _num(fps), "start_frame": start_frame, "channels": channels, "phonemes": phon,
        "frames": [{"frame": f, "weights": row} for f, row in zip(frames.tolist(), w)],
        # extras (consumers ignore what they don't know)
        "diphones": [{"from": a, "to": b, "start_frame": fr[s], "end_frame": fr[e]} for a, b, s, e in dip],
        "controls": c.as_dict(),
        "merged": [timed[i].symbol + f"@{fr[timed[i].start]}" for i in r["plan"].merged],
    }
