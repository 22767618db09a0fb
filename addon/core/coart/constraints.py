"""Pass 4 — constraints on the blended per-frame values.

* pauses longer than rest_pause relax to rest (a smooth gain to 0 inside the pause, in mouth time);
* every p/b/m reaches full closure on its closure frames, every f/v its labiodental target (constraints.tsv);
* values are clamped to [0, intensity] (blending a convex mix of clamped targets cannot overshoot; the clamp is
  only against rounding).

Closure frames (the same rule for f/v) and the frames a vowel keeps of its own: coart/contacts.py — the integer
frames inside the p/b/m's *sound* interval (extended backwards towards min_hold frames only where the previous
phoneme keeps min_hold frames of its own). A vowel's own frames are pulled toward its target until the opening is
visible (coart/openings.py), and the hold filter may not fill them away (they are re-imposed after it, as closures
are). apply() runs the steps in a fixed, numbered order (its docstring); the rules per class: constraints.tsv.
"""
from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from .. import tables
from ..errors import LafalDataError
from ..phonemes import Viseme
from . import contacts, hold, openings, targets
from .fastnp import clip as _clip   # np.clip's ufunc, without its wrapper
from .frames import FrameContext
from .tuning import FRAME_EPS, RELAX

RULES = ("at_most", "at_least", "exact")


class ChannelRule(NamedTuple):
    channel: int   # channel index (targets.channels())
    rule: str      # at_most | at_least | exact (relative to the phoneme's scaled target)


class Constraint(NamedTuple):
    name: str                       # closure | labiodental (constraints.tsv)
    rules: list[ChannelRule]


@functools.lru_cache(maxsize=None)
def rules() -> dict[Viseme, Constraint]:
    """Viseme class -> its constraint, from constraints.tsv (the classes listed there are the constrained ones)."""
    out: dict[Viseme, Constraint] = {}
    for r in tables.load("constraints"):
        if r["rule"] not in RULES:
            raise LafalDataError(f"constraints.tsv: unknown rule {r['rule']!r} (use {', '.join(RULES)}).")
        try:
            k = Viseme(int(r["class"]))
        except ValueError:
            raise LafalDataError(f"constraints.tsv: {r['class']!r} is not a viseme class.") from None
        out.setdefault(k, Constraint(r["constraint"], [])).rules.append(
            ChannelRule(targets.channel_index(r["channel"]), r["rule"]))
    return out


@functools.lru_cache(maxsize=None)
def constrained_classes() -> frozenset:
    """The viseme classes with a hard constraint (p/b/m closure, f/v contact): those listed in constraints.tsv."""
    return frozenset(rules())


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
    lo, hi = math.ceil(s_f - FRAME_EPS), math.floor(e_f + FRAME_EPS)
    if lo <= hi:
        return list(range(lo, hi + 1))
    return [int(math.floor(0.5 * (s_f + e_f) + 0.5))]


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
        up = _clip((tt - a) / r, 0, 1)      # 0 → 1 entering the pause
        down = _clip((b - tt) / r, 0, 1)    # 1 → 0 leaving it
        w = np.minimum(up, down)
        g[m] = np.minimum(g[m], 0.5 + 0.5 * np.cos(np.pi * w))
    return g


def relax_pauses(values: np.ndarray, class_weights: np.ndarray, *, ctx: FrameContext, pauses, lead: float):
    """Fade ``values`` and ``class_weights`` to rest inside the long pauses (in place; the rest class takes the
    weight the others lose). Returns the bool mask of the frames fully at rest. Pauses are sound time; the frames'
    times are mouth time, so the pauses move earlier by the lead."""
    gain = pause_gain(ctx.times, pauses, lead)
    values *= gain[:, None]
    class_weights *= gain[:, None]
    class_weights[:, Viseme.REST] += 1.0 - gain
    return gain == 0.0


class Pull(NamedTuple):
    """One class's constraint on its contact frames: rows (indices into the per-frame arrays), the scaled target of
    the phoneme each row belongs to (rows, C), and the channel rules."""
    viseme: Viseme
    rows: np.ndarray
    goal: np.ndarray
    rules: list[ChannelRule]


@functools.lru_cache(maxsize=None)
def _columns(rule_list: tuple):
    """(channels, at_most mask, at_least mask) of a class's rules, or None when a channel has two rules (then
    they apply one after the other)."""
    cols = [j for j, _ in rule_list]
    if len(set(cols)) != len(cols):
        return None
    return (np.array(cols), np.array([r == "at_most" for _, r in rule_list]),
            np.array([r == "at_least" for _, r in rule_list]))


def pull(values: np.ndarray, p: Pull, amount=None) -> None:
    """Apply the rules of ``p`` on its rows, in place; ``amount`` (per row) pulls only part of the way."""
    both = _columns(tuple(p.rules)) if amount is None else None
    if both is not None:   # all the rules' channels at once: per element the same min / max / goal
        cols, at_most, at_least = both
        at = (p.rows[:, None], cols)   # np.ix_(p.rows, cols), without its checks
        now, goal = values[at], p.goal[:, cols]
        values[at] = np.where(at_most, np.minimum(now, goal), np.where(at_least, np.maximum(now, goal), goal))
        return
    for j, rule in p.rules:
        now = values[p.rows, j]
        goal = p.goal[:, j]
        new = np.minimum(now, goal) if rule == "at_most" else np.maximum(now, goal) if rule == "at_least" else goal
        values[p.rows, j] = new if amount is None else now + amount * (new - now)


def contact_pulls(closures: contacts.ContactFrames, timed, *, ctx: FrameContext, target_of):
    """The Pull of every constrained class on the closure/contact frames inside the clip, and the frames per
    phoneme index (absolute) for the report and the tests."""
    if len(closures.ids) <= contacts.SMALL:
        return _contact_pulls_small(closures, timed, ctx, target_of)
    first, last = ctx.rows(closures.first, closures.last)
    inside = first <= last
    ids, first, last = closures.ids[inside], first[inside], last[inside]
    vis = np.array([timed[i].viseme for i in ids.tolist()], dtype=np.int64)
    pulls = []
    for k, constraint in rules().items():
        of_k = vis == k
        if not of_k.any():
            continue
        goal = np.stack([target_of(timed[i].symbol) for i in ids[of_k].tolist()])
        rows, owner = contacts.ranges(first[of_k], last[of_k])
        pulls.append(Pull(k, rows, goal[owner], constraint.rules))
    f0 = ctx.first_frame
    frames = {i: list(range(a + f0, b + f0 + 1)) for i, a, b in zip(ids.tolist(), first.tolist(), last.tolist())}
    return pulls, frames


def _contact_pulls_small(closures: contacts.ContactFrames, timed, ctx: FrameContext, target_of):
    """contact_pulls on Python ints (the same Pulls and frames)."""
    f0, top = ctx.first_frame, ctx.count - 1
    spans = []                                   # (phoneme index, first row, last row) inside the clip
    for i, a, b in zip(closures.ids.tolist(), closures.first.tolist(), closures.last.tolist()):
        a, b = max(a, f0) - f0, min(b - f0, top)
        if a <= b:
            spans.append((i, a, b))
    return pulls_of(spans, timed, f0, target_of)


def pulls_of(spans: list, timed, f0: int, target_of):
    """The Pulls and closure frames of contact_pulls from (phoneme index, first row, last row) inside the clip."""
    pulls = []
    for k, constraint in rules().items():
        rows, goal = [], []
        for i, a, b in spans:
            if timed[i].viseme == k:
                rows.extend(range(a, b + 1))
                goal.extend([target_of(timed[i].symbol)] * (b - a + 1))
        if rows:
            pulls.append(Pull(k, np.array(rows, dtype=np.int64), np.stack(goal), constraint.rules))
    frames = {i: list(range(a + f0, b + f0 + 1)) for i, a, b in spans}
    return pulls, frames


def mark_contacts(class_weights: np.ndarray, mandatory: np.ndarray, pulls) -> None:
    """On contact frames the class weights are all the contact's class, and the constrained channels must come out
    exact through the keys (in place)."""
    for p in pulls:
        class_weights[p.rows] = 0.0
        class_weights[p.rows, p.viseme] = 1.0
        mandatory[p.rows[:, None], [j for j, _ in p.rules]] = True   # np.ix_ of the two


class Result(NamedTuple):
    mandatory: np.ndarray            # (frames, C) bool: values the keys must hit exactly
    closure_frames: dict             # phoneme index -> its closure/contact frames inside the clip (absolute)


def apply(values: np.ndarray, class_weights: np.ndarray, *, ctx: FrameContext, timed, plan, controls,
          target_of) -> Result:
    """Run every constraint on the blended ``values`` (frames, C) and ``class_weights`` (frames, N_CLASSES), in
    place, in this order (each step sees what the ones before it did):

    1. relax to rest inside the long pauses (``plan.pauses``), values and class weights;
    2. the frames each p/b/m/f/v covers (contacts.contact_frames, from the sound intervals and the min-hold
       window), their class weights set to the contact's class, their values pulled to the constraint (Pulls);
    3. every vowel pulled to a visible opening on its own frames (openings.open_vowels), which returns the rows
       of the vowels squeezed between two contacts;
    4. the min-hold filter (hold.apply) over everything;
    5. re-imposed after it: rest in the pauses, the Pulls of step 2, the squeezed vowel rows of step 3;
    6. one more filter, only on frames no constraint fixed (hold.settle: the dips a re-imposed closure leaves);
    7. clamp to [0, intensity].
    """
    st = _steps_1_3(values, class_weights, ctx=ctx, timed=timed, plan=plan, controls=controls, target_of=target_of)
    hold.apply(values, st.window)
    _step_5(values, st)
    # Re-imposing a closure can leave a one-frame dip or peak right beside it (AU23 0.44 at the closure, 0.12, then
    # the vowel's 0.23): filter once more, closing first so the fixed frames count as they are, and change only the
    # frames no constraint fixed.
    if st.window > 1:
        hold.settle(values, st.window, st.mandatory | st.rest[:, None])
    _clip(values, 0.0, controls.intensity, out=values)
    return Result(st.mandatory, st.closure_frames)


class _State(NamedTuple):
    """What steps 1-3 leave for the steps after the hold filter."""
    rest: np.ndarray
    mandatory: np.ndarray
    window: int
    pulls: list
    squeezed: object
    closure_frames: dict


def _steps_1_3(values, class_weights, *, ctx, timed, plan, controls, target_of) -> _State:
    rest = relax_pauses(values, class_weights, ctx=ctx, pauses=plan.pauses, lead=controls.anticipation)
    mandatory = np.zeros(values.shape, dtype=bool)
    mandatory[rest] = True  # rest inside long pauses must come out exact through the keys
    window = hold.frames_for(controls.effective_min_hold, ctx.fps)
    sounds = contacts.SoundSpans.of([p.symbol for p in timed], [p.viseme for p in timed],
                                    ctx.frame_of(np.array([p.start for p in timed])),
                                    ctx.frame_of(np.array([p.end for p in timed])), constrained_classes())
    closures = contacts.contact_frames(sounds, window)
    pulls, closure_frames = contact_pulls(closures, timed, ctx=ctx, target_of=target_of)
    mark_contacts(class_weights, mandatory, pulls)
    for p in pulls:
        pull(values, p)
    squeezed = openings.open_vowels(values, mandatory, ctx=ctx, sounds=sounds, closures=closures,
                                    vowels=contacts.vowel_frames(sounds, closures), window=window,
                                    target_of=target_of)
    return _State(rest, mandatory, window, pulls, squeezed, closure_frames)


def _step_5(values, st: _State) -> None:
    values[st.rest] = 0.0
    for p in st.pulls:                  # the hold pass may not undo a closure or a labiodental contact
        pull(values, p)
    if st.squeezed is not None:         # nor fill away a vowel's own frames between them
        values[st.squeezed.rows] = st.squeezed.values


def apply_many(lines, *, controls, target_of) -> list[Result]:
    """[apply(values, class_weights, ctx=ctx, timed=timed, plan=plan, ...) for (values, class_weights, ctx, timed,
    plan) in lines]: the same values (in place), mandatory masks and closure frames; lines without class weights
    (None) have their steps run over their rows stacked (coart/manyconstraints.py)."""
    from .manyconstraints import apply_many as many
    return many(lines, controls=controls, target_of=target_of)
