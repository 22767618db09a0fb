"""Idle life that follows the speech: blinks, brows, head motion (no bpy).

    life(analysis, fps=24, start_frame=1, seed=0, audio=None, frames=None, channels=None)
        -> {"channels", "events", "source", "seed"}
    life_many(analyses, fps=24, start_frames=1, seeds=0, channels=None) -> [life(...) for each analysis]
    add_life(animation, analysis, seed=0, audio=None) -> the animation with the life channels added

Channels: AU45_Blink, AU1_InnerBrowRaiser, AU2_OuterBrowRaiser, AU4_BrowLowerer in [0, 1]; Head_Pitch, Head_Yaw,
Head_Roll in radians (Blender rotations of a head looking along -Y: pitch + = chin down, yaw + = toward the
character's left, roll about the view axis; the same convention as the bundled face's LafalRig). The prosody comes from the recording or guide voice when the
analysis names one (``audio``), otherwise from the text (stress, phrase position, "?"). Same seed → same output.
``channels``: only these channels are computed and returned (a face without a head control needs no head
channels); the others' keys and the events are the same as with all seven.
Parameters: data/life.tsv; word cues: data/life_cues.tsv.
"""
from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass

import numpy as np

from ..coart import keys as keymod
from ..coart import manykeys
from ..errors import LafalInputError
from ..gcpause import no_gc
from . import blinks, brows, head, phrasing, prosody

__all__ = ["life", "life_many", "add_life", "LIFE_CHANNELS", "HEAD_CHANNELS", "prosody_of"]

LIFE_CHANNELS = ("AU45_Blink", "AU1_InnerBrowRaiser", "AU2_OuterBrowRaiser", "AU4_BrowLowerer",
                 "Head_Pitch", "Head_Yaw", "Head_Roll")
HEAD_CHANNELS = LIFE_CHANNELS[4:]
BROW_CHANNELS = LIFE_CHANNELS[1:4]
TOLERANCE = {"Head_Pitch": 0.002, "Head_Yaw": 0.002, "Head_Roll": 0.002}   # radians; the others 0.01
MAX_COPIES = 4   # copies of a small job's channels worth simplifying to pool it (see _finish)
CHUNK = 1000   # lines life_many plans and finishes together (their prosody and curves are held until the keys)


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


def _wanted(channels) -> tuple:
    if channels is None:
        return LIFE_CHANNELS
    want = set(channels) if not isinstance(channels, str) else {channels}
    unknown = sorted(str(c) for c in want - set(LIFE_CHANNELS))
    if unknown:
        raise LafalInputError(f"Unknown life channel {unknown[0]!r}: the life channels are {', '.join(LIFE_CHANNELS)}.")
    return tuple(n for n in LIFE_CHANNELS if n in want)


@functools.lru_cache(maxsize=256)
def _seed_sequence(seed: int) -> np.random.SeedSequence:
    # np.random.default_rng(seed) is Generator(PCG64(SeedSequence(seed))); the SeedSequence is never changed by
    # seeding a PCG64 from it, so one per seed serves every line (its hashing was ~1/3 of default_rng's cost)
    return np.random.SeedSequence(seed)


@dataclass
class _Line:
    """One line between planning (Python, per line) and the parts done for many lines at once."""
    fr: np.ndarray
    t: np.ndarray
    pro: prosody.Prosody
    rng: np.random.Generator
    blinks: list
    moves: list
    per: dict
    out: dict


def _plan(analysis: dict, fps, start_frame, seed, audio, frames, pro, names: tuple) -> _Line:
    rng = np.random.Generator(np.random.PCG64(_seed_sequence(_seed(seed))))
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
    text_only = pro.source == "text"
    prom = None                       # brows.plan reads the syllables' prominence for a voice only
    if not text_only:
        pitch, loud, _ = prosody.syllable_features(pro, syls)
        prom = brows.prominence(pitch, loud)
    moves = brows.plan(syls, prom, text_only)
    per = {}
    if "AU45_Blink" in names:
        per["AU45_Blink"] = blinks.curve(bl, t)
    if any(n in names for n in BROW_CHANNELS):
        per.update(brows.curves(moves, t))
    out = {"source": pro.source,
           "events": {"blinks": [{"start_frame": round(start_frame + b.start * fps, 3),
                                  "end_frame": round(start_frame + (b.start + b.duration) * fps, 3),
                                  "at_pause": b.at_pause} for b in bl],
                      "brows": [{"start_frame": round(start_frame + m.start * fps, 3),
                                 "end_frame": round(start_frame + m.end * fps, 3),
                                 "amount": round(m.amount, 3), "channel": m.channel, "why": m.why} for m in moves]},
           "seed": int(seed)}
    return _Line(fr, t, pro, rng, bl, moves, per, out)


def _finish(lines: list, names: tuple) -> list[dict]:
    """The head curves of all lines at once, then the keys: the channels of all lines of one frame count side by
    side as one job, the jobs through coart.manykeys (each channel is simplified on its own, so the keys are
    those of one keys.all_channel_keys call per line)."""
    if any(n in names for n in HEAD_CHANNELS):
        for ln, hc in zip(lines, head.curves_many([(ln.pro, ln.t, ln.rng) for ln in lines])):
            ln.per.update(hc)
    for ln in lines:
        ln.pro = ln.t = None            # not needed any more: freed as the keys are made
    if not names:
        return [{"channels": {}, **ln.out} for ln in lines]
    tol = [TOLERANCE.get(n, 0.01) for n in names]
    ys = []
    for ln in lines:
        ys.append(np.round(np.stack([ln.per[n] for n in names], axis=1), keymod.DECIMALS))
        ln.per = None
    groups: dict[int, list[int]] = {}
    # the lead-in shortcut looks at whole rows (all channels of a call): only lines too short for it are pooled
    lead_in = getattr(keymod, "LEAD_IN", 0)
    for i, ln in enumerate(lines):
        n = len(ln.fr)
        groups.setdefault(n if len(lines) > 1 and 0 < n < lead_in else -1 - i, []).append(i)
    jobs = []
    small = getattr(keymod, "SMALL", 0)
    for n, idx in groups.items():
        if n < 0:
            i = idx[0]
            jobs.append((lines[i].fr, ys[i], np.zeros(ys[i].shape, bool), tol))
            continue
        y = np.concatenate([ys[i] for i in idx], axis=1) if len(idx) > 1 else ys[idx[0]]
        # a job this small would be simplified in Python floats, several times slower per channel than pooled
        # with the others: copies of its channels (each simplified on its own, the copies' keys left unread)
        # lift it over keys.SMALL
        copies = small // y.size + 1 if y.size <= small else 1
        if 1 < copies <= MAX_COPIES:
            y = np.tile(y, (1, copies))
        jobs.append((np.arange(n), y, np.zeros(y.shape, bool), tol * (y.shape[1] // len(names))))
    del ys
    many = getattr(manykeys, "many_channel_keys", None) if len(jobs) > 1 else None
    done = many(jobs) if many else [keymod.all_channel_keys(*job) for job in jobs]
    ks: list = [None] * len(lines)
    c = len(names)
    for (n, idx), got in zip(groups.items(), done):
        if n < 0:
            ks[idx[0]] = got
            continue
        for k, i in enumerate(idx):
            off = float(lines[i].fr[0])      # keys at frame positions 0..n-1: moved to the line's own frames
            row = got[k * c:(k + 1) * c]
            ks[i] = [[[f + off, v] for f, v in ch] for ch in row] if off else row
    return [{"channels": dict(zip(names, k)), **ln.out} for ln, k in zip(lines, ks)]


def life(analysis: dict, fps: float = 24.0, start_frame: int = 1, seed: int = 0, audio=None,
         frames: tuple | None = None, pro: prosody.Prosody | None = None, channels=None) -> dict:
    names = _wanted(channels)
    return _finish([_plan(analysis, fps, start_frame, seed, audio, frames, pro, names)], names)[0]


def _each(value, n: int, what: str) -> list:
    if isinstance(value, (list, tuple, range, np.ndarray)):
        if len(value) != n:
            raise LafalInputError(f"life_many: {len(value)} {what} for {n} lines.")
        # a numpy array as its Python numbers (round() of a numpy float rounds otherwise than Python's)
        return value.tolist() if isinstance(value, np.ndarray) else list(value)
    return [value] * n


def life_many(analyses, fps=24.0, start_frames=1, seeds=0, channels=None) -> list[dict]:
    """[life(a, fps=f, start_frame=s, seed=d, channels=channels) for each line], the same dicts, computed
    together (the head filter and the key simplification for all lines at once: several times faster per line).
    ``fps``, ``start_frames``, ``seeds``: one value for all lines or a list (tuple, range, numpy array: read as
    Python numbers) with one per line."""
    analyses = list(analyses)
    n = len(analyses)
    names = _wanted(channels)
    fps, starts, seeds = _each(fps, n, "fps"), _each(start_frames, n, "start frames"), _each(seeds, n, "seeds")
    out: list[dict] = []
    with no_gc():   # thousands of lines' keys alive at once (see core/gcpause.py)
        for c in range(0, n, CHUNK):
            lines = [_plan(a, f, s, d, None, None, None, names)
                     for a, f, s, d in zip(analyses[c:c + CHUNK], fps[c:c + CHUNK], starts[c:c + CHUNK],
                                           seeds[c:c + CHUNK])]
            out += _finish(lines, names)
    return out


def add_life(animation: dict, analysis: dict, seed: int = 0, audio=None) -> dict:
    """Adds the life channels to an ANIMATION dict (same frame range) and a ``life`` extra (events, source)."""
    fps, start = animation["fps"], animation["start_frame"]
    frames = animation.get("frames") or []
    rng = (frames[0]["frame"], frames[-1]["frame"]) if frames else None
    out = life(analysis, fps=fps, start_frame=start, seed=seed, audio=audio, frames=rng)
    animation["channels"].update(out.pop("channels"))
    animation["life"] = out
    return animation
