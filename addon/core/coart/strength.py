"""Strength from the voice (JALI's idea): per-syllable jaw/lip gain from loudness and pitch.

With a recording or the guide voice (the analysis's ``audio``, or ``audio=``): louder and higher syllables open
wider, a whisper smaller; loudness is absolute (dBFS), so a copy scaled in gain reads louder. Text-only lines use
stress and phrase position. Gains stay within 1 ± ``range`` (data/strength.tsv) around the user's jaw and lip
values, and every value stays within [0, intensity]; closure channels never follow (data/strength_channels.tsv).

    syllable_gains(analysis, audio=None, pro=None) -> {"source", "syllables": [[start, end, gain]], "jaw", "lips"}
    gain_curve(gains, times) -> per-time jaw gain
    frame_gains(gains, ctx, channels, anticipation) -> (frames, channels) multipliers for coart's blended values
    apply(animation, analysis, gains=None, audio=None) -> the animation re-made with the gains inside coart's
        passes (coart.animate(gains=...)) and a ``strength`` extra: source and the jaw/lip gain range used
"""
from __future__ import annotations

import functools
import os

import numpy as np

from .. import tables
from .fastnp import clip as _clip


@functools.lru_cache(maxsize=None)
def _params() -> dict[str, float]:
    return {r["name"]: float(r["value"]) for r in tables.load("strength")}


@functools.lru_cache(maxsize=None)
def _follows() -> dict[str, str]:
    return {r["channel"]: r["follows"] for r in tables.load("strength_channels")}


def _text_gains(syls) -> np.ndarray:
    p = _params()
    stressed, unstressed, start, end = (p[k] for k in ("text_stressed", "text_unstressed", "text_phrase_start",
                                                       "text_phrase_end"))
    out = []
    for s in syls:   # Python floats: the same sums as float64 element by element
        g = 1.0 + (stressed if s.stressed else unstressed)
        if s.first_in_phrase:
            g += start
        if s.last_in_phrase and s.mark != "?":
            g += end
        out.append(g)
    return np.array(out, dtype=float)


def _voice_gains(pro, syls) -> np.ndarray:
    from ..life.prosody import syllable_features
    p = _params()
    pitch, loud, voiced = syllable_features(pro, syls)
    g = 1.0 + (loud - p["ref_db"]) / p["db_per_unit"]
    rel = np.where(np.isfinite(pitch), pitch - np.nanmedian(pitch) if np.isfinite(pitch).any() else 0.0, 0.0)
    g += np.clip(p["st_gain"] * rel, -p["st_limit"], p["st_limit"])
    if float(np.mean(pro.voiced[pro.energy_db > pro.energy_db.max() - 30])) < p["whisper_voiced"]:
        g *= p["whisper_gain"]
    return g


def syllable_gains(analysis: dict, audio=None, pro=None) -> dict:
    from ..life import phrasing, prosody_of
    p = _params()
    syls = phrasing.syllables(analysis)
    path = audio or analysis.get("audio")
    if pro is None and not (path and os.path.isfile(str(path))):
        source, g = "text", _text_gains(syls)   # prosody_of's text contour: only its source is read here
    else:
        pro = pro if pro is not None else prosody_of(analysis, syls, audio)
        source = pro.source
        g = _text_gains(syls) if source == "text" else _voice_gains(pro, syls)
    g = _clip(g, 1 - p["range"], 1 + p["range"])
    lips = 1 + p["lip_share"] * (g - 1)
    rows = [[round(s.start, 4), round(s.end, 4), round(float(x), 3)] for s, x in zip(syls, g)]
    shut = [[round(a, 4), round(b, 4)] for s in syls for a, b in s.bilabial]
    return {"source": source, "syllables": rows, "closures": shut,
            "jaw": [round(float(g.min()), 3), round(float(g.max()), 3)],
            "lips": [round(float(lips.min()), 3), round(float(lips.max()), 3)]}


def gain_curve(gains: dict, times: np.ndarray) -> np.ndarray:
    """Jaw gain per time: linear between syllable centres, held before the first and after the last."""
    rows = gains["syllables"]
    if not rows:
        return np.ones(len(times))
    mid = np.array([(a + b) / 2 for a, b, _ in rows])
    val = np.array([x for _, _, x in rows])
    return np.interp(times, mid, val)


def frame_gains(gains: dict, ctx, channels, anticipation: float) -> np.ndarray:
    """Per-frame gain (ctx.count, len(channels)) for the blended values, before the constraints pass: the hook for
    coart's passes (the constraints then re-impose closures, so p/b/m stay shut). ``ctx``: coart.frames.FrameContext."""
    p = _params()
    t = (np.asarray(ctx.frames, float) - ctx.start_frame) / ctx.fps + anticipation   # mouth time -> sound time
    g = _capped(gains, t, gain_curve(gains, t))
    jaw, lips = _followers(tuple(channels))
    out = np.ones((len(t), len(channels)))
    out[:, jaw] = g[:, None]
    out[:, lips] = (1 + p["lip_share"] * (g - 1))[:, None]
    return out


@functools.lru_cache(maxsize=16)
def _followers(channels: tuple) -> tuple[list[int], list[int]]:
    """Columns of ``channels`` that follow the jaw gain, and those that follow the lip gain."""
    follows = _follows()
    return ([j for j, n in enumerate(channels) if follows.get(n, "no") == "jaw"],
            [j for j, n in enumerate(channels) if follows.get(n, "no") == "lips"])


def _capped(gains: dict, t: np.ndarray, g: np.ndarray) -> np.ndarray:
    """No gain above 1 inside a p/b/m (sound time): a loud voice must not open the jaw during a closure."""
    shut = gains.get("closures") or []
    if not shut:
        return g
    a, b = np.array(shut, float).T
    k = np.searchsorted(a, t, side="right") - 1
    inside = (k >= 0) & (t <= b[np.maximum(k, 0)] + 1e-9)
    return np.where(inside, np.minimum(g, 1.0), g)


def apply(animation: dict, analysis: dict, gains: dict | None = None, audio=None) -> dict:
    """Re-animate ``animation``'s mouth channels with the gains inside coart's passes (coart.animate(gains=...):
    scaled before the constraints, which re-impose closures and clamp to the intensity; keys simplified on the
    scaled curves) and add the ``strength`` extra. Other channels (life) and extras are kept."""
    from . import animate
    from .controls import Controls
    gains = gains or syllable_gains(analysis, audio=audio)
    ctl = {k: v for k, v in (animation.get("controls") or {}).items() if k in Controls.__dataclass_fields__}
    new = animate(analysis, fps=animation["fps"], start_frame=animation["start_frame"],
                  frames="weights" if animation.get("frames") else "none", gains=gains, **ctl)
    animation["channels"].update(new["channels"])
    animation["strength"] = {"source": gains["source"], "jaw": gains["jaw"], "lips": gains["lips"]}
    return animation


def animate_with(analysis: dict, *, fps: float, start_frame: int, frames: str = "weights", audio=None,
                 **controls) -> dict:
    """``apply(animate(analysis, ...), analysis)`` in ONE animation instead of two: the same dict (tests compare
    them). The add-on has strength on by default, so each line was co-articulated twice, the first time for nothing."""
    from . import animate
    gains = syllable_gains(analysis, audio=audio)
    out = animate(analysis, fps=fps, start_frame=start_frame, frames=frames, gains=gains, **controls)
    out["strength"] = {"source": gains["source"], "jaw": gains["jaw"], "lips": gains["lips"]}
    return out


def begin_with(analysis: dict, *, fps: float, start_frame: int, frames: str = "weights", audio=None, front=None,
               **controls):
    """animate_with up to its keys (coart.begin): a coart.Pending, its ``last_frame`` known; coart.finish_many of
    several is [animate_with(...), ...], their keys made together. ``front``: as coart.begin's."""
    from . import begin
    gains = syllable_gains(analysis, audio=audio)
    p = begin(analysis, fps=fps, start_frame=start_frame, frames=frames, gains=gains, front=front, **controls)
    p.doc["strength"] = {"source": gains["source"], "jaw": gains["jaw"], "lips": gains["lips"]}
    return p


def animate_many_with(analyses, *, fps: float, start_frames, frames: str = "weights", **controls) -> list[dict]:
    """[animate_with(a, fps=fps, start_frame=s, frames=frames, **controls) for a, s in zip(analyses, start_frames)]
    (``start_frames``: one per line, or one for all), the same dicts; the keys of all lines made together."""
    from . import finish_many
    analyses = list(analyses)
    starts = [start_frames] * len(analyses) if isinstance(start_frames, (int, float)) else list(start_frames)
    from ..gcpause import no_gc
    with no_gc():   # once for the batch, as coart.animate_many
        return finish_many([begin_with(a, fps=fps, start_frame=s, frames=frames, **controls)
                            for a, s in zip(analyses, starts, strict=True)])


def format_range(strength: dict) -> str:
    return (f"strength from the {strength['source']}: jaw x{strength['jaw'][0]:.2f}–{strength['jaw'][1]:.2f}, "
            f"lips x{strength['lips'][0]:.2f}–{strength['lips'][1]:.2f}")
