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
from . import hold, targets

RULES = ("at_most", "at_least", "exact")
RELAX = 0.12  # seconds to relax into / out of a long pause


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


def closure_spans(s_f, e_f, seg_lo, seg_hi):
    """Vectorised ``closure_frames``: first and last closure frame (inclusive) of every phoneme (arrays in frames)."""
    lo_i, hi_i = np.ceil(s_f - 1e-9), np.floor(e_f + 1e-9)
    near = np.floor(0.5 * (s_f + e_f) + 0.5)
    empty = lo_i > hi_i
    lo_i, hi_i = np.where(empty, near, lo_i), np.where(empty, near, hi_i)
    m_lo, m_hi = np.ceil(seg_lo - 1e-9), np.floor(seg_hi + 1e-9)
    b_lo, b_hi = np.maximum(lo_i, m_lo), np.minimum(hi_i, m_hi)
    last = np.where(b_lo <= b_hi, b_hi, lo_i)          # the last closed frame before the release
    first = np.where((m_lo <= m_hi) & (m_lo <= last), m_lo, last)
    return first.astype(np.int64), last.astype(np.int64)


def _separate(first: np.ndarray, last: np.ndarray):
    """Constrained phonemes in a row ("mf", "mb") must not share a frame (the later one would undo the earlier one):
    the later span starts after the earlier one ends; if nothing would be left of it, the earlier one ends a frame
    before the later one's last frame instead. Spans in phoneme order (arrays of frames, inclusive)."""
    first, last = first.copy(), last.copy()
    for k in np.flatnonzero(first[1:] <= last[:-1]).tolist():
        if first[k + 1] > last[k]:      # already fixed by an earlier step
            continue
        if last[k] + 1 <= last[k + 1]:
            first[k + 1] = last[k] + 1
        elif last[k + 1] - 1 >= first[k]:
            last[k], first[k + 1] = last[k + 1] - 1, last[k + 1]
    return first, last


def _ranges(first: np.ndarray, last: np.ndarray):
    """Concatenated integer ranges first..last (inclusive) and the index of the range each element belongs to."""
    counts = np.maximum(last - first + 1, 0)
    owner = np.repeat(np.arange(len(first)), counts)
    offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    return first[owner] + offs, owner


def _pull(values, idx, tgt, rule_list, w=None):
    """Apply the rules on rows ``idx`` (targets ``tgt`` per row); ``w`` pulls only part of the way."""
    for j, rule in rule_list:
        v = values[idx, j]
        t = tgt[:, j]
        new = np.minimum(v, t) if rule == "at_most" else np.maximum(v, t) if rule == "at_least" else t
        values[idx, j] = new if w is None else v + w * (new - v)
    return values


def apply(values, cls_w, frames, start_frame, fps, timed, plan, controls, scaled_target):
    """Run every constraint in place. Returns (mandatory key mask (frames, C), closure frames per phoneme)."""
    n_f = len(frames)
    f0 = int(frames[0])
    t = (frames - start_frame) / fps
    g = pause_gain(t, plan.pauses, controls.anticipation)  # pauses are sound time, t is mouth time
    values *= g[:, None]
    cls_w *= g[:, None]
    cls_w[:, 0] += 1.0 - g
    rest = g == 0.0
    mandatory = np.zeros(values.shape, dtype=bool)
    mandatory[rest] = True  # rest inside long pauses must come out exact through the keys
    rl = rules()
    seg_of = {sg.phoneme: sg for sg in plan.segments if sg.kind == "phone" and sg.constrained}
    ids = np.array([i for i, p in enumerate(timed) if p.viseme in rl], dtype=np.int64)
    s_f = np.array([start_frame + timed[i].start * fps for i in ids])
    e_f = np.array([start_frame + timed[i].end * fps for i in ids])
    seg = [seg_of.get(i) for i in ids.tolist()]
    lo_f = np.array([start_frame + sg.start * fps if sg else s for sg, s in zip(seg, s_f)])
    hi_f = np.array([start_frame + sg.end * fps if sg else e for sg, e in zip(seg, e_f)])
    first, last = _separate(*closure_spans(s_f, e_f, lo_f, hi_f))
    first, last = np.maximum(first, f0) - f0, np.minimum(last, f0 + n_f - 1) - f0
    ok = first <= last
    ids, first, last = ids[ok], first[ok], last[ok]
    vis = np.array([timed[i].viseme for i in ids.tolist()], dtype=np.int64)
    closures = []  # (frame indices, rows of targets, rule list) per class, re-imposed after the hold pass
    for k, (_, rule_list) in rl.items():
        m_k = vis == k
        if not m_k.any():
            continue
        fk, lk = first[m_k], last[m_k]
        T = np.stack([scaled_target(timed[i].symbol) for i in ids[m_k].tolist()])
        idx, owner = _ranges(fk, lk)
        closures.append((idx, T[owner], rule_list))
        cls_w[idx] = 0.0
        cls_w[idx, k] = 1.0
        for j, _ in rule_list:
            mandatory[idx, j] = True
    for idx, T, rule_list in closures:
        _pull(values, idx, T, rule_list)
    hits = {i: list(range(a + f0, b + f0 + 1)) for i, a, b in zip(ids.tolist(), first.tolist(), last.tolist())}
    hold.apply(values, hold.frames_for(controls.effective_min_hold, fps))
    values[rest] = 0.0
    for idx, T, rule_list in closures:  # the hold pass may not undo a closure or a labiodental contact
        _pull(values, idx, T, rule_list)
    np.clip(values, 0.0, controls.intensity, out=values)
    return mandatory, hits
