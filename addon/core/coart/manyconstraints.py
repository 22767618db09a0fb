"""Pass 4 for many lines at once (issue 9.11): constraints.apply's steps on a batch of dialogue lines' rows stacked
end to end, for lines whose class weights are not wanted (frames="none": coart.finish_many).

    apply_many(lines, controls=, target_of=) == [constraints.apply(values, w, ctx=, timed=, plan=, ...) for ...]
    (the same values, in place, and the same mandatory masks and closure frames)

What is worked out per line stays per line and is the same code: the pause gains (constraints.pause_gain), the
sound spans, closure and vowel frames (coart/contacts.py), the Pulls (constraints.contact_pulls), the vowel rows
and goals (openings.vowel_rows). What is done to the values is elementwise, or within a row, or within a vowel
span (openings.pull_open's per-span count), so it runs once over all lines' rows with each line's rows moved by
its offset in the stack: the gains, the pulls (a class's rows of all lines as one Pull: the rows of two lines
never meet, and different classes never share a frame: contacts._separate), the vowel pull, the re-imposed
rest / pulls / squeezed vowels, the clamp. The hold filters run on the stack (hold.Stacked), each line padded with
its own edges. In each step a line's rows are written in the order the line alone writes them.
tests/core/test_coart_defer.py compares with constraints.apply line by line.
"""
from __future__ import annotations

import numpy as np

from . import constraints, contacts, hold, openings, targets
from .fastnp import clip as _clip
from .linespans import line_spans

STACK = 1 << 15   # frames stacked at a time (bounds the temporaries)


def apply_many(lines, *, controls, target_of) -> list:
    """``lines``: (values, class_weights or None, ctx, timed, plan). Lines with class weights, a min-hold window
    of 1 frame or fewer than 2 or more than hold.WHOLE frames go through constraints.apply one by one."""
    out: list = [None] * len(lines)
    groups: dict[int, list] = {}
    for i, (values, cls_w, ctx, timed, plan) in enumerate(lines):
        w = hold.frames_for(controls.effective_min_hold, ctx.fps)
        if cls_w is None and w > 1 and 2 <= len(values) <= hold.WHOLE:
            groups.setdefault(w, []).append(i)
        else:
            if cls_w is None:
                cls_w = np.zeros((ctx.count, targets.N_CLASSES))
            out[i] = constraints.apply(values, cls_w, ctx=ctx, timed=timed, plan=plan, controls=controls,
                                       target_of=target_of)
    for w, lines_w in groups.items():
        for batch in _batches(lines_w, [len(lines[i][0]) for i in lines_w]):
            _stacked(lines, batch, w, out, controls, target_of)
    return out


def _line(timed, ctx, w: int, target_of):
    """(Pulls, closure frames, vowel rows or None) of one line: constraints' own steps 2-3 on its phonemes."""
    if len(timed) <= contacts.SMALL:
        return line_spans(timed, ctx, w, target_of)
    sounds = contacts.SoundSpans.of([p.symbol for p in timed], [p.viseme for p in timed],
                                    ctx.frame_of(np.array([p.start for p in timed])),
                                    ctx.frame_of(np.array([p.end for p in timed])), constraints.constrained_classes())
    closures = contacts.contact_frames(sounds, w)
    pulls, frames = constraints.contact_pulls(closures, timed, ctx=ctx, target_of=target_of)
    v = openings.vowel_rows(ctx=ctx, sounds=sounds, closures=closures,
                            vowels=contacts.vowel_frames(sounds, closures), window=w, target_of=target_of)
    return pulls, frames, v


def _batches(items: list, sizes: list) -> list[list]:
    out, now, size = [], [], 0
    for it, n in zip(items, sizes):
        if now and size + n > STACK:
            out.append(now)
            now, size = [], 0
        now.append(it)
        size += n
    return out + [now] if now else out


def _stacked(lines, batch: list, w: int, out: list, controls, target_of) -> None:
    vals = [lines[i][0] for i in batch]
    ns = [len(v) for v in vals]
    bounds = np.cumsum([0] + ns).tolist()
    y = np.concatenate(vals)
    # 1. pauses relax to rest
    gain = np.concatenate([constraints.pause_gain(lines[i][2].times, lines[i][4].pauses, controls.anticipation)
                           for i in batch])
    y *= gain[:, None]
    rest = gain == 0.0
    mandatory = np.zeros(y.shape, dtype=bool)
    mandatory[rest] = True
    # 2.-3. per line: the contact Pulls and the vowel rows, moved to the line's rows in the stack
    rules = constraints.rules()
    by_class: dict = {k: ([], []) for k in rules}
    vowel_parts = []
    n_spans = 0
    frames_of = []
    for i, a in zip(batch, bounds):
        _, _, ctx, timed, _ = lines[i]
        pulls, frames, v = _line(timed, ctx, w, target_of)
        frames_of.append(frames)
        for p in pulls:
            rows, goal = by_class[p.viseme]
            rows.append(p.rows + a)
            goal.append(p.goal)
        if v is not None:
            rows, owner, span, goal, least, most = v
            vowel_parts.append((rows + a, owner + n_spans, span, goal, least, most))
            n_spans += len(span)
    pulls = [constraints.Pull(k, np.concatenate(by_class[k][0]), np.concatenate(by_class[k][1]), c.rules)
             for k, c in rules.items() if by_class[k][0]]
    for p in pulls:   # mark_contacts without class weights
        mandatory[p.rows[:, None], [j for j, _ in p.rules]] = True
    for p in pulls:
        constraints.pull(y, p)
    squeezed = None
    if vowel_parts:
        squeezed = openings.pull_open(y, mandatory, *(np.concatenate(part) for part in zip(*vowel_parts)), w)
    # 4. the min-hold filter; 5. rest, the pulls and the squeezed vowels re-imposed
    stack = hold.Stacked(ns, w)
    y = stack.closing(stack.opening(y))
    y[rest] = 0.0
    for p in pulls:
        constraints.pull(y, p)
    if squeezed is not None:
        y[squeezed.rows] = squeezed.values
    # 6. the settling filter on the frames no constraint fixed; 7. the clamp
    np.copyto(y, stack.opening(stack.closing(y)), where=~(mandatory | rest[:, None]))
    _clip(y, 0.0, controls.intensity, out=y)
    for i, v, a, b, frames in zip(batch, vals, bounds, bounds[1:], frames_of):
        v[...] = y[a:b]
        out[i] = constraints.Result(mandatory[a:b], frames)
