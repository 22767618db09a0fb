"""Pass 2 — segments: timed phonemes → articulation segments and diphones, in seconds of *mouth* time.

* the mouth leads the sound by ``controls.anticipation`` (every segment is shifted earlier);
* diphthongs au/ai/oi glide between their two vowels (two halves);
* pauses longer than ``rest_pause`` become rest segments (relaxed by the constraints pass), shorter ones hold the
  previous shape; the animation starts and ends at rest;
* segments shorter than ``min_hold`` borrow time from longer neighbours, and if they cannot, are merged into the
  neighbour with the closest shape (never a bilabial or labiodental, which must stay visible);
* diphones (paper §4.8): "saya" → sil-s, s-a, a-y, y-a, a-sil; diphone k morphs into phoneme k over its frames.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from .. import phonemes
from . import hold, targets
from .timings import SIL, Timed

DIPHTHONGS = {"au": ("a", "u"), "ai": ("a", "i"), "oi": ("o", "i")}
CONSTRAINED = {2: "closure", 8: "labiodental"}
TAIL = 0.4  # seconds of rest after the last phoneme


@dataclass
class Segment:
    start: float           # mouth time, seconds
    end: float
    unit: str              # phoneme symbol whose target/dominance it uses ('sil' for rest)
    kind: str              # phone | glide | hold | rest
    viseme: int            # class for the ten-class frame weights
    phoneme: int = -1      # index into the timed phonemes (-1 for rest/hold)

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def constrained(self) -> bool:
        return self.kind == "phone" and self.viseme in CONSTRAINED


@dataclass
class Plan:
    segments: list[Segment]
    pauses: list[tuple[float, float]]   # long pauses (sound time) that relax to rest
    held: list[tuple[float, float]]     # short pauses that hold
    diphones: list[tuple[str, str, float, float]]  # (from, to, start, end) sound time
    end_time: float                     # sound time of the last frame
    merged: list[int] = field(default_factory=list)  # phoneme indices merged into a neighbour


def _phone_segments(i: int, p: Timed, lead: float) -> list[Segment]:
    s, e = p.start - lead, p.end - lead
    if p.symbol in DIPHTHONGS:
        a, b = DIPHTHONGS[p.symbol]
        m = s + 0.5 * (e - s)
        return [Segment(s, m, a, "glide", phonemes.viseme_of(a), i), Segment(m, e, b, "glide", phonemes.viseme_of(b), i)]
    return [Segment(s, e, p.symbol, "phone", p.viseme, i)]


def min_hold_seconds(controls, fps: float | None) -> float:
    """The shortest segment: min_hold, stretched to the whole frames of the hold pass (coart/hold.py) so a vowel
    between two closures keeps at least that many frames of its own."""
    m = controls.effective_min_hold
    if fps is None or m <= 0:
        return m
    return max(m, hold.frames_for(m, fps) / fps)


def plan(timed: list[Timed], total: float, controls, fps: float | None = None) -> Plan:
    lead = controls.anticipation
    segs: list[Segment] = []
    pauses, held = [], []
    seq = [SIL]  # phoneme sequence with the silences that show, for diphones
    seq_t = []
    first = timed[0].start
    segs.append(Segment(min(0.0, first) - lead - 1.0, first - lead, SIL, "rest", 0))
    if first > controls.rest_pause:
        pauses.append((0.0, first))
    for i, p in enumerate(timed):
        if i:
            gap = p.start - timed[i - 1].end
            if gap > controls.rest_pause:
                segs.append(Segment(timed[i - 1].end - lead, p.start - lead, SIL, "rest", 0))
                pauses.append((timed[i - 1].end, p.start))
                seq.append(SIL)
                seq_t.append((timed[i - 1].end, p.start))
            elif gap > 1e-6:
                prev = segs[-1]
                segs.append(Segment(timed[i - 1].end - lead, p.start - lead, prev.unit, "hold", prev.viseme))
                held.append((timed[i - 1].end, p.start))
        segs.extend(_phone_segments(i, p, lead))
        seq.append(p.symbol)
        seq_t.append((p.start, p.end))
    end_time = max(total, timed[-1].end) + TAIL
    segs.append(Segment(timed[-1].end - lead, end_time + 1.0, SIL, "rest", 0))
    pauses.append((timed[-1].end, end_time + 1.0))
    seq.append(SIL)
    seq_t.append((timed[-1].end, end_time))
    diphones = [(seq[k], seq[k + 1], seq_t[k][0], seq_t[k][1]) for k in range(len(seq) - 1)]
    merged = _enforce_min_hold(segs, min_hold_seconds(controls, fps))
    return Plan(segs, pauses, held, diphones, end_time, merged)


@functools.lru_cache(maxsize=None)
def _distance(a: str, b: str) -> float:
    return float(np.abs(targets.phoneme_target(a) - targets.phoneme_target(b)).sum())


def _enforce_min_hold(segs: list[Segment], min_hold: float) -> list[int]:
    """Lengthen short segments from long neighbours; merge what still is too short. Edits ``segs`` in place."""
    merged: list[int] = []
    if min_hold <= 0:
        return merged
    # only segments that start short need work: lending stops at min_hold and merging only lengthens
    dur = np.array([s.end - s.start for s in segs])
    for i in np.flatnonzero(dur[1:-1] < min_hold - 1e-9).tolist():
        i += 1
        s = segs[i]
        need = min_hold - s.duration
        if need <= 1e-9 or s.kind == "glide":
            continue
        left, right = segs[i - 1], segs[i + 1]
        spare_l = max(0.0, left.duration - min_hold) if left.kind != "glide" else 0.0
        spare_r = max(0.0, right.duration - min_hold) if right.kind != "glide" else 0.0
        take_l = min(spare_l, need / 2)
        take_r = min(spare_r, need - take_l)
        take_l = min(spare_l, need - take_r)
        left.end -= take_l
        s.start -= take_l
        right.start += take_r
        s.end += take_r
        if s.duration >= min_hold - 1e-9 or s.constrained or s.kind == "rest":
            continue
        # merge into the neighbour with the closer target; constrained neighbours absorb only if both are
        dl, dr = _distance(left.unit, s.unit), _distance(right.unit, s.unit)
        into_left = dl <= dr
        if left.kind == "glide" and right.kind != "glide":
            into_left = False
        elif right.kind == "glide" and left.kind != "glide":
            into_left = True
        if into_left:
            left.end = s.end
        else:
            right.start = s.start
        if s.phoneme >= 0:
            merged.append(s.phoneme)
        s.kind = "merged"  # dropped below; its neighbours now touch
        segs[i] = left if into_left else right
        segs[i - 1 if into_left else i + 1] = segs[i]
    segs[:] = [s for k, s in enumerate(segs) if k == 0 or s is not segs[k - 1]]
    return merged
