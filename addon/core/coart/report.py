"""The lip-sync report: what a viewer would notice, measured on the curves of an ANIMATION dict.

Curves are evaluated at integer frames as Blender draws them (auto-clamped Bézier through the keys, keys.evaluate).
* closure hit rate: p/b/m whose closure rules (constraints.tsv) hold on at least one integer frame of the sound
  interval (the nearest frame for a phoneme shorter than a frame); the same for f/v and their labiodental target;
* holds: on every channel, the significant extrema (swing >= SWING x intensity to both neighbouring extrema) and
  their hold = width at half the smaller swing; shortest hold, and flickers = moments (channels within a frame of
  each other count once) with a hold shorter than FLICKER x min_hold (min_hold in whole frames, coart/hold.py);
  a short hold on the frames of a p/b/m closure or f/v contact that the timing left shorter than min_hold, or on the
  own frames of a vowel squeezed between two of them (coart/contacts.py: the same frames the constraints pass
  designed), is a designed contact, not a flicker: those are counted and listed apart, so nothing is hidden;
* largest per-frame change of any channel; lead: the setting, and the measured mean time from the first closed frame
  to the sound start of p/b/m; long pauses that reach rest, short pauses that hold.
"""
from __future__ import annotations

import math
from itertools import chain
from typing import NamedTuple

import numpy as np

from ..errors import LafalInputError
from ..phonemes import Viseme
from . import constraints, contacts, curve, hold, segments, targets, timings
from .controls import Controls, make_controls
from .tuning import FRAME_TOUCH

SWING = 0.1     # a change smaller than this (times intensity) is not a shape
FLICKER = 0.75  # a hold shorter than this fraction of min_hold is a flicker
TOL = 0.005     # closure / target check tolerance


def _controls(animation) -> Controls:
    raw = animation.get("controls") or {}
    return make_controls(**{k: v for k, v in raw.items() if k in Controls.__dataclass_fields__})


def _checked_channel(name, kl) -> np.ndarray:
    try:
        arr = np.asarray(kl, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        raise LafalInputError(f"The channel {name} must be a list of [frame, value] pairs.") from None
    if len(arr) == 0 or not np.all(np.isfinite(arr)) or np.any(np.diff(arr[:, 0]) <= 0):
        raise LafalInputError(f"The channel {name} needs keys with increasing frames and finite values.")
    return arr


def _all_keys(chans: dict):
    """(keys (N, 2), first row of each channel, key count of each) of channels that are all lists of [frame,
    value] lists with increasing frames and finite values, their numbers converted in one np.array (each number
    as it converts in its channel's array); None for anything else, which _checked_channel then takes channel by
    channel (and names the first bad one)."""
    flat, sizes = [], []
    for kl in chans.values():
        if type(kl) is not list or not kl:
            return None
        flat += kl
        sizes.append(len(kl))
    if set(map(type, flat)) != {list} or set(map(len, flat)) != {2}:
        return None
    try:   # a flat list of the numbers: numpy converts it several times faster than the nested one
        arr = np.array(list(chain.from_iterable(flat)), dtype=float)
    except (TypeError, ValueError):
        return None
    if arr.shape != (2 * len(flat),) or not np.isfinite(arr).all():
        return None
    arr = arr.reshape(-1, 2)
    sizes = np.array(sizes)
    start = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    rising = np.diff(arr[:, 0]) > 0
    rising[start[1:] - 1] = True          # the step from one channel's last key to the next one's first
    return (arr, start, sizes) if rising.all() else None


def sample(animation: dict):
    """(frames, values (n, C)) at integer frames over the animation's range (each value bit for bit what
    keys.evaluate gives the channel alone: curve.evaluate_frames)."""
    chans = animation.get("channels")
    if not isinstance(chans, dict) or not chans:
        raise LafalInputError("The animation has no \"channels\"; expected the JSON of animate.")
    names = targets.channels()
    got = _all_keys(chans)
    if got is None:
        arrs = [_checked_channel(name, kl) for name, kl in chans.items()]
        sizes = np.array([len(a) for a in arrs])
        arr, start = np.concatenate(arrs), np.concatenate(([0], np.cumsum(sizes)[:-1]))
    else:
        arr, start, sizes = got
    frames = np.arange(math.floor(arr[start, 0].min()), math.ceil(arr[start + sizes - 1, 0].max()) + 1)
    values = np.zeros((len(frames), len(names)))
    where = {name: k for k, name in enumerate(chans)}
    cols, rows = [], []
    for j, name in enumerate(names):
        k = where.get(name)
        if k is None:
            continue
        if sizes[k] == 1:
            values[:, j] = arr[start[k], 1]
        else:
            cols.append(j)
            rows.append(k)
    if cols:
        st, sz = start[rows], sizes[rows]
        idx = np.repeat(st - np.concatenate(([0], np.cumsum(sz)[:-1])), sz) + np.arange(sz.sum())
        values[:, cols] = curve.evaluate_frames(arr[idx, 0], arr[idx, 1], sz, frames).T
    return frames, values


def _pivots(y: list[float], swing: float, first: int) -> list[int]:
    """The alternating significant extrema (indices) of y: a zig-zag with hysteresis ``swing``, starting with 0.
    ``first``: the first index at least ``swing`` from y[0] (before it the zig-zag has no direction and records
    nothing). ``y`` is a list of Python floats: the same IEEE operations as on numpy scalars, several times
    faster."""
    piv = [0]
    ext, top = first, y[first]
    up = top > y[0]
    for i in range(first + 1, len(y)):
        v = y[i]
        if up:
            if v >= top:
                ext, top = i, v
            elif top - v >= swing:        # = abs(v - top): IEEE subtraction is exact up to the sign
                piv.append(ext)
                up, ext, top = False, i, v
        elif v <= top:
            ext, top = i, v
        elif v - top >= swing:
            piv.append(ext)
            up, ext, top = True, i, v
    return piv


def _segments(lo: np.ndarray, count: np.ndarray):
    """(segment of each element, index lo[s] + position) of consecutive index runs lo[s] .. lo[s] + count[s] - 1."""
    seg = np.repeat(np.arange(len(lo)), count)
    starts = np.concatenate(([0], np.cumsum(count)[:-1]))
    return seg, np.arange(len(seg)) - starts[seg] + lo[seg], starts


def _widths(Y: np.ndarray, a: np.ndarray, k: np.ndarray, b: np.ndarray, base: np.ndarray):
    """Hold width at each extremum k between its neighbouring extrema a < k < b (indices into Y): the width at
    half the smaller swing, its crossings interpolated. All the extrema at once, elementwise the same operations
    as walking out from k sample by sample (min/max/copysign of numpy scalars are numpy's): the left end is the
    last sample in [a, k) not beyond the half level, + 1 (a if there is none), the right end the first in (k, b],
    - 1 (b if none). (widths, True where both ends are whole frames a and b: the width is then the int b - a)."""
    ya, yk, yb = Y[a], Y[k], Y[b]
    prom = np.minimum(np.abs(yk - ya), np.abs(yk - yb))
    level = yk - np.copysign(prom / 2, yk - ya)
    sgn = np.where(yk > ya, 1.0, -1.0)
    seg, i, starts = _segments(a, k - a)
    left = np.maximum.reduceat(np.where(sgn[seg] * (Y[i] - level[seg]) > 0, a[seg], i + 1), starts)
    seg, i, starts = _segments(k + 1, b - k)
    right = np.minimum.reduceat(np.where(sgn[seg] * (Y[i] - level[seg]) > 0, b[seg], i - 1), starts)
    # interpolate the half-level crossings, at the index within the extremum's own channel (``base``: where its
    # channel starts in Y), as the width always was: fr - fl of larger numbers would round differently
    at_l, at_r = left - base, right - base
    fl = at_l - (sgn * (Y[left] - level)) / np.maximum(sgn * (Y[left] - Y[left - 1]), 1e-12)
    fl = np.where(left > a, fl, at_l)
    nxt = np.minimum(right + 1, len(Y) - 1)
    fr = at_r + (sgn * (Y[right] - level)) / np.maximum(sgn * (Y[right] - Y[nxt]), 1e-12)
    fr = np.where(right < b, fr, at_r)
    return fr - fl, (left == a) & (right == b)


def channel_holds(V: np.ndarray, names, frames: np.ndarray, swing: float) -> list[tuple[float, str, int]]:
    """(hold width in frames, channel, frame) of the significant extrema of every channel (columns of V), channel
    by channel in order. A channel none of whose values is ``swing`` from its first has none (the zig-zag never
    gets a direction): skipped. A width is a numpy.float64, as the report always had it (round() of a numpy
    float rounds differently), or an int when both its ends are whole frames."""
    if len(V) < 2:
        return []
    away = np.abs(V[1:] - V[0]) >= swing
    first = away.argmax(axis=0) + 1
    live = np.flatnonzero(away.any(axis=0)).tolist()
    cols = V[:, live].T
    n = len(V)
    a, k, b, chan = [], [], [], []
    for c, (j, y) in enumerate(zip(live, cols.tolist())):
        piv = _pivots(y, swing, int(first[j]))
        if len(piv) >= 3:
            a += [c * n + p for p in piv[:-2]]
            k += [c * n + p for p in piv[1:-1]]
            b += [c * n + p for p in piv[2:]]
            chan += [names[j]] * (len(piv) - 2)
    if not k:
        return []
    a, k, b = np.array(a), np.array(k), np.array(b)
    width, whole = _widths(cols.ravel(), a, k, b, k - k % n)
    at = (k % n + int(frames[0])).tolist()
    span = (b - a).tolist()
    return [(sp if wh else w, name, f) for w, wh, sp, name, f in zip(width, whole.tolist(), span, chan, at)]


class SoundFrames(NamedTuple):
    """A phoneme's sound interval in frames (absolute, start_frame included), as the report measures it."""
    symbol: str
    viseme: Viseme
    start: float
    end: float


def _moments(holds):
    """One event per moment: short holds on several channels within a frame of each other are one shape."""
    return [h for k, h in enumerate(holds) if k == 0 or h[2] - holds[k - 1][2] > 1]


def designed_frames(ph: list[SoundFrames], window: int) -> set[int]:
    """Frames of the designed short contacts: the same frames the constraints pass designed (coart/contacts.py
    computes them for both)."""
    if window <= 1 or not ph:
        return set()
    sounds = contacts.SoundSpans.of([p.symbol for p in ph], [p.viseme for p in ph], [p.start for p in ph],
                                    [p.end for p in ph], constraints.constrained_classes())
    closures = contacts.contact_frames(sounds, window)
    return contacts.designed_frames(sounds, closures, contacts.vowel_frames(sounds, closures))


def _rest_rule(animation, analysis, c, fps, start_frame):
    """(start frame, end frame) of a pause -> should it be at rest? The animation's own "pauses" say so when it has
    them; otherwise the rule of the segments pass (length, and the sentence pauses of the analysis if given)."""
    marked = animation.get("pauses")
    if isinstance(marked, list) and marked and analysis is None:
        spans = sorted((float(p["start_frame"]), float(p["end_frame"])) for p in marked
                       if isinstance(p, dict) and p.get("rest") is True)
        return lambda a, b: any(sa - 1e-3 <= 0.5 * (a + b) <= sb + 1e-3 for sa, sb in spans)
    longs = [(start_frame + x * fps, start_frame + y * fps) for x, y in timings.long_pauses(analysis or {})]
    return lambda a, b: segments.rests((b - a) / fps, any(x < b - FRAME_TOUCH and y > a + FRAME_TOUCH
                                                          for x, y in longs), c)


def report(animation: dict, analysis: dict | None = None) -> dict:
    if not isinstance(animation, dict):
        raise LafalInputError("The animation must be a JSON object (the output of animate).")
    try:
        fps = float(animation["fps"])
        start_frame = float(animation["start_frame"])
    except (KeyError, TypeError, ValueError):
        raise LafalInputError("The animation needs numeric \"fps\" and \"start_frame\".") from None
    c = _controls(animation)
    frames, V = sample(animation)
    names = targets.channels()
    if analysis is not None:
        ph = [SoundFrames(p.symbol, p.viseme, start_frame + p.start * fps, start_frame + p.end * fps)
              for p in timings.read(analysis)]
    else:
        ph = [SoundFrames(p["symbol"], int(p["viseme"]), float(p["start_frame"]), float(p["end_frame"]))
              for p in animation.get("phonemes", [])]
    rl = constraints.rules()
    counts = {k: [0, 0] for k in rl}
    leads, misses = [], []
    closed = {}   # (symbol, class) -> per frame: do the class's rules hold for the symbol's target?
    f0, f1 = int(frames[0]), int(frames[-1])
    for sym, vis, s_f, e_f in ph:
        if vis not in rl:
            continue
        ok = closed.get((sym, vis))
        if ok is None:   # on all frames at once: elementwise the same comparisons as on a phoneme's own frames
            tgt = targets.scale(targets.phoneme_target(sym), c)
            ok = closed[sym, vis] = constraints.satisfied(V, tgt, rl[vis].rules, TOL).tolist()
        counts[vis][0] += 1
        hit = next((f - f0 for f in constraints.candidate_frames(s_f, e_f) if f0 <= f <= f1 and ok[f - f0]), None)
        if hit is not None:
            counts[vis][1] += 1
            if vis == Viseme.BILABIAL:   # the closure lead: from the first closed frame to the sound start
                k = hit
                while k > 0 and ok[k - 1]:
                    k -= 1
                leads.append((s_f - frames[k]) / fps * 1000)
        else:
            misses.append(f"{sym}@{s_f:.1f}")
    holds = channel_holds(V, names, frames, SWING * c.intensity)
    # min_hold in the whole frames the hold pass works in (coart/hold.py): 2 frames at 25 fps, not 2.08
    w = hold.frames_for(c.effective_min_hold, fps)
    min_hold_f = w if w > 1 else c.effective_min_hold * fps
    designed = designed_frames(ph, w)
    short = sorted((h for h in holds if h[0] < FLICKER * min_hold_f), key=lambda h: h[2])
    flickers = [h for h in short if h[2] not in designed]
    contacts_1f = [h for h in short if h[2] in designed]
    events, d_events = _moments(flickers), _moments(contacts_1f)
    shortest = min((h for h in holds if h[2] not in designed or h[0] >= FLICKER * min_hold_f), default=None)
    shortest_d = min(contacts_1f, default=None)
    d = np.abs(np.diff(V, axis=0)) if len(V) > 1 else np.zeros((1, len(names)))
    fi, cj = np.unravel_index(int(np.argmax(d)), d.shape)
    rest = np.all(V <= 1e-3, axis=1)
    long_p, long_ok, short_p, short_ok = 0, 0, 0, 0
    should_rest = _rest_rule(animation, analysis, c, fps, start_frame)
    for p0, p1 in zip(ph, ph[1:]):
        e0, s1 = p0.end, p1.start
        if s1 - e0 <= FRAME_TOUCH:
            continue
        inside = (frames > e0) & (frames < s1)
        if should_rest(e0, s1):
            long_p += 1
            long_ok += bool(rest[inside].any())
        else:
            short_p += 1
            short_ok += not bool(rest[inside].any())
    rate = lambda k: (counts[k][1] / counts[k][0]) if counts[k][0] else None  # noqa: E731
    return {
        "fps": fps, "frames": int(len(frames)), "phonemes": len(ph),
        "bilabials": counts[Viseme.BILABIAL][0], "bilabial_closure_rate": rate(Viseme.BILABIAL),
        "labiodentals": counts[Viseme.LABIODENTAL][0], "labiodental_rate": rate(Viseme.LABIODENTAL),
        "misses": misses,
        "shortest_hold_frames": round(shortest[0], 2) if shortest else None,
        "shortest_hold_ms": round(shortest[0] / fps * 1000, 1) if shortest else None,
        "shortest_hold_at": f"{shortest[1]}@{shortest[2]}" if shortest else None,
        "flicker_count": len(events), "flicker_threshold_ms": round(FLICKER * min_hold_f / fps * 1000, 1),
        "flickers": [f"{n}@{f} ({w:.2f} frames)" for w, n, f in flickers[:20]],
        "designed_contacts": len(d_events),
        "designed_contacts_at": [f"{n}@{f} ({w:.2f} frames)" for w, n, f in contacts_1f[:20]],
        "shortest_designed_hold_frames": round(shortest_d[0], 2) if shortest_d else None,
        "largest_change": round(float(d[fi, cj]), 4), "largest_change_at": f"{names[cj]}@{int(frames[fi])}",
        "lead_ms_setting": round(c.anticipation * 1000, 1),
        "closure_lead_ms_measured": round(float(np.mean(leads)), 1) if leads else None,
        "long_pauses": long_p, "long_pauses_at_rest": long_ok, "short_pauses": short_p, "short_pauses_held": short_ok,
        "keys": int(sum(len(v) for v in animation["channels"].values())),
    }


def closure_timing(rep: dict) -> str:
    """The measured closure lead in words. Closures sit on the frames of their sound while the other shapes lead
    it, so the lips may close a little before or after the p/b/m sound starts (the JSON keeps the signed number:
    positive = before)."""
    v = rep["closure_lead_ms_measured"]
    if v is None:
        return "n/a (no p/b/m in the text)"
    ms = round(abs(v))
    when = "as the p/b/m sound starts" if ms == 0 else \
        f"{ms:.0f} ms {'before' if v > 0 else 'after'} the p/b/m sound starts"
    return (f"lips close {when}, on average (the closure is on its sound frames; "
            f"shapes lead by {rep['lead_ms_setting']:.0f} ms)")


def format_report(rep: dict) -> str:
    pct = lambda r: "n/a (none in the text)" if r is None else f"{100 * r:.0f} %"  # noqa: E731
    lines = [
        f"Lip-sync report — {rep['phonemes']} phonemes, {rep['frames']} frames at {rep['fps']:g} fps, {rep['keys']} keys",
        f"  lips close on p/b/m:        {pct(rep['bilabial_closure_rate'])} of {rep['bilabials']}",
        f"  lip to teeth on f/v:        {pct(rep['labiodental_rate'])} of {rep['labiodentals']}",
    ]
    if rep["misses"]:
        lines.append(f"    missed: {', '.join(rep['misses'][:10])}")
    if rep["shortest_hold_frames"] is not None:
        lines.append(f"  shortest hold of a shape:   {rep['shortest_hold_frames']:.2f} frames "
                     f"({rep['shortest_hold_ms']:.0f} ms, {rep['shortest_hold_at']})")
    lines += [
        f"  flickers (< {rep['flicker_threshold_ms']:.0f} ms):        {rep['flicker_count']}",
        f"  designed short contacts:    {rep['designed_contacts']} (closures, lip-teeth contacts and vowel openings "
        "the timing leaves shorter than the minimum hold)",
        f"  largest change per frame:   {rep['largest_change']:.2f} ({rep['largest_change_at']})",
        f"  mouth leads the sound by:   {rep['lead_ms_setting']:.0f} ms (setting)",
        f"  lip closure timing:         {closure_timing(rep)}",
        f"  pauses:                     {rep['long_pauses_at_rest']}/{rep['long_pauses']} long ones at rest, "
        f"{rep['short_pauses_held']}/{rep['short_pauses']} short ones held",
    ]
    return "\n".join(lines)
