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

report_many() reports many lines at once (the batch's shots): the same dicts, the numpy work of all of them done
together (coart/report_curves.py samples the curves and finds the holds; tests/core/test_report_exact.py checks
both against the report as it was before, kept in tests/core/report_reference.py).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import LafalInputError
from ..gcpause import no_gc
from ..phonemes import Viseme
from . import constraints, contacts, hold, segments, targets, timings
from .report_curves import holds_block, sample, sample_block, sample_many, stacked  # noqa: F401  (sample)
from .controls import Controls, make_controls
from .tuning import FRAME_TOUCH

SWING = 0.1     # a change smaller than this (times intensity) is not a shape
FLICKER = 0.75  # a hold shorter than this fraction of min_hold is a flicker
TOL = 0.005     # closure / target check tolerance


def _controls(animation) -> Controls:
    raw = animation.get("controls") or {}
    return make_controls(**{k: v for k, v in raw.items() if k in Controls.__dataclass_fields__})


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


def _numpy_width(hold: tuple | None) -> tuple | None:
    return (np.float64(hold[0]),) + hold[1:] if hold and isinstance(hold[0], float) else hold


def _head(animation) -> tuple[float, float, Controls]:
    if not isinstance(animation, dict):
        raise LafalInputError("The animation must be a JSON object (the output of animate).")
    try:
        fps = float(animation["fps"])
        start_frame = float(animation["start_frame"])
    except (KeyError, TypeError, ValueError):
        raise LafalInputError("The animation needs numeric \"fps\" and \"start_frame\".") from None
    return fps, start_frame, _controls(animation)


def report(animation: dict, analysis: dict | None = None) -> dict:
    with no_gc():
        return _reports([animation], [analysis])[0]


def report_many(animations, analyses=None) -> list[dict]:
    """[report(animation, analysis)] of many lines (the batch reports every shot): the same dicts, with the
    sampling and the hold widths of all the lines done together (report_curves.py). Raises what reporting them
    one by one raises first (on any error the lines are taken again one by one)."""
    animations = list(animations)
    analyses = [None] * len(animations) if analyses is None else list(analyses)
    if len(analyses) != len(animations):
        raise LafalInputError(f"{len(animations)} animations but {len(analyses)} analyses.")
    try:
        with no_gc():   # its many small lists and tuples would start collections that walk the whole heap (~5 %)
            return _reports(animations, analyses)
    except Exception:
        if len(animations) < 2:
            raise
        return [report(an, a) for an, a in zip(animations, analyses)]


def _reports(animations: list, analyses: list) -> list[dict]:
    if not animations:
        return []
    heads = [_head(an) for an in animations]
    swings = [SWING * c.intensity for _, _, c in heads]
    block = sample_block(animations)
    if block is None:    # frame numbers too large to be exact in float64: sampled line by line
        block = stacked(sample_many(animations))
    holds = holds_block(block, swings)
    rl = constraints.rules()
    closed: dict = {}   # (symbol, class, controls) -> per row of the block: do the class's rules hold?

    def closure(sym, vis, c, s, n) -> list[bool]:
        """On all the lines at once: elementwise the same comparisons as on a phoneme's own frames."""
        ok = closed.get((sym, vis, c))
        if ok is None:
            tgt = targets.scale(targets.phoneme_target(sym), c)
            ok = closed[sym, vis, c] = constraints.satisfied(block.values, tgt, rl[vis].rules, TOL).tolist()
        return ok[s:s + n]

    return [_report(an, a, *h, *fv, hl, rl, lambda sym, vis, c, _s=s, _n=n: closure(sym, vis, c, _s, _n))
            for an, a, h, fv, hl, s, n in zip(animations, analyses, heads, block.lines(), holds,
                                             block.starts.tolist(), block.counts.tolist())]


def _report(animation: dict, analysis: dict | None, fps: float, start_frame: float, c: Controls,
            frames: np.ndarray, V: np.ndarray, holds: list, rl: dict, closure) -> dict:
    names = targets.channels()
    if analysis is not None:
        ph = [SoundFrames(p.symbol, p.viseme, start_frame + p.start * fps, start_frame + p.end * fps)
              for p in timings.read(analysis)]
    else:
        ph = [SoundFrames(p["symbol"], int(p["viseme"]), float(p["start_frame"]), float(p["end_frame"]))
              for p in animation.get("phonemes", [])]
    counts = {k: [0, 0] for k in rl}
    leads, misses = [], []
    closed = {}   # (symbol, class) -> per frame of the line: do the class's rules hold for the symbol's target?
    f0, f1 = int(frames[0]), int(frames[-1])
    for sym, vis, s_f, e_f in ph:
        if vis not in rl:
            continue
        ok = closed.get((sym, vis))
        if ok is None:
            ok = closed[sym, vis] = closure(sym, vis, c)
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
    # widths come as Python floats (or ints); the report always rounded a float width as a numpy.float64, whose
    # round() is not Python's (2.675 -> 2.68), so it still does
    shortest, shortest_d = _numpy_width(shortest), _numpy_width(shortest_d)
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
