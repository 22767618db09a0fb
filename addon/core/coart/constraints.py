"""Pass 4 — constraints on the blended per-frame values.

* pauses longer than rest_pause relax to rest (a smooth gain to 0 inside the pause, in mouth time);
* every p/b/m reaches full closure on its closure frames, every f/v its labiodental target (constraints.tsv);
* values are clamped to [0, intensity] (blending a convex mix of clamped targets cannot overshoot; the clamp is
  only against rounding).

Closure frames (the same rule for f/v): the integer frames of the mouth interval [start-lead, end-lead] that are not
after the release; at least one frame inside the *sound* interval [start, end] (or, for a phoneme shorter than a
frame that contains no integer frame, the frame nearest its middle); extended backwards to min_hold frames, not
into the previous phoneme's sound start.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .. import tables
from ..errors import LafalDataError
from . import targets

RULES = ("at_most", "at_least", "exact")
RELAX = 0.12  # seconds to relax into / out of a long pause
RAMP = 0.03   # seconds over which frames next to a closure are partly pulled toward it (no one-frame jumps)


@functools.lru_cache(maxsize=None)
def rules() -> dict[int, tuple[str, list[tuple[int, str]]]]:
    """class -> (constraint name, [(channel index, rule), ...])."""
    out: dict[int, tuple[str, list]] = {}
    for r in tables.load("constraints"):
        if r["rule"] not in RULES:
            raise LafalDataError(f"constraints.tsv: unknown rule {r['rule']!r} (use {', '.join(RULES)}).")
        k = int(r["class"])
        name, lst = out.setdefault(k, (r["constraint"], []))
        lst.append((targets.channel_index(r["channel"]), r["rule"]))
    return out


def apply_rule(values: np.ndarray, target: np.ndarray, rule_list) -> None:
    """Force ``values`` (frames, C) in place to satisfy ``rule_list`` against ``target`` (C,)."""
    for j, rule in rule_list:
        if rule == "at_most":
            np.minimum(values[:, j], target[j], out=values[:, j])
        elif rule == "at_least":
            np.maximum(values[:, j], target[j], out=values[:, j])
        else:
            values[:, j] = target[j]


def satisfied(values: np.ndarray, target: np.ndarray, rule_list, tol: float) -> np.ndarray:
    """Per frame: does every rule hold within ``tol``? (values (frames, C))."""
    ok = np.ones(len(values), dtype=bool)
    for j, rule in rule_list:
        v = values[:, j]
        if rule == "at_most":
            ok &= v <= target[j] + tol
        elif rule == "at_least":
            ok &= v >= target[j] - tol
        else:
            ok &= np.abs(v - target[j]) <= tol
    return ok


def candidate_frames(s_f: float, e_f: float) -> list[int]:
    """Integer frames inside the sound interval [s_f, e_f] (frames); the nearest one if there is none."""
    lo, hi = math.ceil(s_f - 1e-9), math.floor(e_f + 1e-9)
    if lo <= hi:
        return list(range(lo, hi + 1))
    return [int(math.floor(0.5 * (s_f + e_f) + 0.5))]


def closure_frames(s_f: float, e_f: float, seg_lo: float, seg_hi: float) -> list[int]:
    """Frames that carry the full closure of one phoneme (see module doc). Arguments in frames: the sound
    interval [s_f, e_f] and the phoneme's mouth segment [seg_lo, seg_hi] (lead and min-hold already applied)."""
    inside = candidate_frames(s_f, e_f)
    mouth = list(range(math.ceil(seg_lo - 1e-9), math.floor(seg_hi + 1e-9) + 1))
    both = [f for f in mouth if f in inside]
    last = both[-1] if both else inside[0]   # the last closed frame before the release
    first = min([f for f in mouth if f <= last] or [last])
    return list(range(first, last + 1))


def pause_gain(t: np.ndarray, pauses, lead: float) -> np.ndarray:
    """Gain per frame (mouth time t): 0 inside long pauses, cosine ramps of RELAX seconds at their edges."""
    g = np.ones_like(t)
    for ps, pe in pauses:
        a, b = ps - lead, pe - lead
        r = min(RELAX, (b - a) / 3)
        if r <= 0:
            continue
        m = slice(int(np.searchsorted(t, a, side="right")), int(np.searchsorted(t, b, side="left")))
        tt = t[m]
        up = np.clip((tt - a) / r, 0, 1)      # 0 → 1 entering the pause
        down = np.clip((b - tt) / r, 0, 1)    # 1 → 0 leaving it
        w = np.minimum(up, down)
        g[m] = np.minimum(g[m], 0.5 + 0.5 * np.cos(np.pi * w))
    return g


def apply(values, cls_w, frames, start_frame, fps, timed, plan, controls, scaled_target):
    """Run every constraint in place. Returns (mandatory key mask (frames, C), closure frames per phoneme)."""
    n_f = len(frames)
    f0 = int(frames[0])
    t = (frames - start_frame) / fps
    g = pause_gain(t, plan.pauses, controls.anticipation)  # pauses are sound time, t is mouth time
    values *= g[:, None]
    cls_w *= g[:, None]
    cls_w[:, 0] += 1.0 - g
    mandatory = np.zeros(values.shape, dtype=bool)
    mandatory[g == 0.0] = True  # rest inside long pauses must come out exact through the keys
    rl = rules()
    seg_of = {sg.phoneme: sg for sg in plan.segments if sg.kind == "phone"}
    hits: dict[int, list[int]] = {}
    for i, p in enumerate(timed):
        if p.viseme not in rl:
            continue
        s_f, e_f = start_frame + p.start * fps, start_frame + p.end * fps
        sg = seg_of.get(i)
        lo_f, hi_f = (start_frame + sg.start * fps, start_frame + sg.end * fps) if sg else (s_f, e_f)
        fr = [f for f in closure_frames(s_f, e_f, lo_f, hi_f) if f0 <= f < f0 + n_f]
        if not fr:
            continue
        idx = np.array(fr) - f0
        tgt = scaled_target(p.symbol)
        ramp = RAMP * fps
        near = np.arange(max(0, idx[0] - int(ramp)), min(n_f, idx[-1] + int(ramp) + 1))
        dist = np.maximum(idx[0] - near, near - idx[-1]).clip(0)
        w = np.clip(1.0 - dist / ramp, 0.0, 1.0) if ramp > 0 else (dist == 0).astype(float)
        sub = values[near].copy()
        apply_rule(sub, tgt, rl[p.viseme][1])
        values[near] += w[:, None] * (sub - values[near])
        cls_w[idx] = 0.0
        cls_w[idx, p.viseme] = 1.0
        for j, _ in rl[p.viseme][1]:
            mandatory[idx, j] = True
        hits[i] = fr
    np.clip(values, 0.0, controls.intensity, out=values)
    return mandatory, hits
