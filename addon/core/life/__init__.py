"""Idle life that follows the speech: blinks, brows, head motion (no bpy).

    life(analysis, fps=24, start_frame=1, seed=0, audio=None, frames=None) -> {"channels", "events", "source"}
    add_life(animation, analysis, seed=0, audio=None) -> the animation with the life channels added

Channels: AU45_Blink, AU1_InnerBrowRaiser, AU2_OuterBrowRaiser, AU4_BrowLowerer in [0, 1]; Head_Pitch, Head_Yaw,
Head_Roll in radians (Blender rotations of a head looking along -Y: pitch + = chin down, yaw + = toward the
character's left, roll about the view axis; the same convention as the bundled face's LafalRig). The prosody comes from the recording or guide voice when the
analysis names one (``audio``), otherwise from the text (stress, phrase position, "?"). Same seed → same output.
Parameters: data/life.tsv; word cues: data/life_cues.tsv.
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..coart import keys as keymod
from ..errors import LafalInputError
from . import blinks, brows, head, phrasing, prosody

__all__ = ["life", "add_life", "LIFE_CHANNELS", "prosody_of"]

LIFE_CHANNELS = ("AU45_Blink", "AU1_InnerBrowRaiser", "AU2_OuterBrowRaiser", "AU4_BrowLowerer",
                 "Head_Pitch", "Head_Yaw", "Head_Roll")
TOLERANCE = {"Head_Pitch": 0.002, "Head_Yaw": 0.002, "Head_Roll": 0.002}   # radians; the others 0.01


def prosody_of(analysis: dict, syls=None, audio=None) -> prosody.Prosody:
    """The voice's prosody when a recording is given or named by the analysis, else the text's contour."""
    path = audio or analysis.get("audio")
    if path and os.path.isfile(str(path)):
        return prosody.from_file(path)
    syls = syls if syls is not None else phrasing.syllables(analysis)
    return prosody.from_syllables(syls, float(analysis.get("duration") or syls[-1].end))


def _seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise LafalInputError(f"The life seed must be a whole number from 0, not {seed!r}.")
    return int(seed)


def life(analysis: dict, fps: float = 24.0, start_frame: int = 1, seed: int = 0, audio=None,
         frames: tuple | None = None, pro: prosody.Prosody | None = None) -> dict:
    rng = np.random.default_rng(_seed(seed))
    if not analysis.get("words"):
        raise LafalInputError("The timings have no words to bring to life.")
    syls = phrasing.syllables(analysis)
    pro = pro if pro is not None else prosody_of(analysis, syls, audio)
    duration = float(analysis.get("duration") or syls[-1].end)
    first, last = frames if frames else (start_frame, start_frame + int(math.ceil(duration * fps)))
    fr = np.arange(int(first), int(last) + 1)
    t = (fr - start_frame) / fps

    pauses = [(float(p["start"]), float(p["end"])) for p in analysis.get("pauses", [])]
    bil = [iv for s in syls for iv in s.bilabial]
    bl = blinks.plan(duration, pauses, phrasing.phrase_starts(syls), bil, rng)
    pitch, loud, _ = prosody.syllable_features(pro, syls)
    moves = brows.plan(syls, brows.prominence(pitch, loud), pro.source == "text")
    per = {"AU45_Blink": blinks.curve(bl, t), **brows.curves(moves, t), **head.curves(pro, t, rng)}

    # all seven channels in one simplification, each with its own tolerance (one call per channel cost ~x1.8)
    y = np.round(np.stack([per[name] for name in LIFE_CHANNELS], axis=1), keymod.DECIMALS)
    ks = keymod.all_channel_keys(fr, y, np.zeros(y.shape, bool), [TOLERANCE.get(n, 0.01) for n in LIFE_CHANNELS])
    channels = dict(zip(LIFE_CHANNELS, ks))
    return {"channels": channels, "source": pro.source,
            "events": {"blinks": [{"start_frame": round(start_frame + b.start * fps, 3),
                                   "end_frame": round(start_frame + (b.start + b.duration) * fps, 3),
                                   "at_pause": b.at_pause} for b in bl],
                       "brows": [{"start_frame": round(start_frame + m.start * fps, 3),
                                  "end_frame": round(start_frame + m.end * fps, 3),
                                  "amount": round(m.amount, 3), "channel": m.channel, "why": m.why} for m in moves]},
            "seed": int(seed)}


def add_life(animation: dict, analysis: dict, seed: int = 0, audio=None) -> dict:
    """Adds the life channels to an ANIMATION dict (same frame range) and a ``life`` extra (events, source)."""
    fps, start = animation["fps"], animation["start_frame"]
    frames = animation.get("frames") or []
    rng = (frames[0]["frame"], frames[-1]["frame"]) if frames else None
    out = life(analysis, fps=fps, start_frame=start, seed=seed, audio=audio, frames=rng)
    animation["channels"].update(out.pop("channels"))
    animation["life"] = out
    return animation
