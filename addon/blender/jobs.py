"""The worker side of planning many lines (blender/staging.py, core/workers.py): nothing here imports bpy.

A chunk of plain-text lines costs two jobs on one worker:
1. ``extents``: each line's analysis, kept in the worker, and its extent (frames from its start to its last key,
   and its duration), all the main process needs to place the next line;
2. ``plan_chunk``: once the lines have start frames, everything else a line needs before it is written: its
   animation (coart.begin + finish_many, as planning.begin), its per-shape-key curves (mapping.finish_mapped), its
   life (core.life.life_many, the channels the face can show) and the JSON of its stored timings.
The analyses stay in the worker between the two (sending them back and forth cost more than making them), so
the main process only places lines and writes them. Results are the core's pure functions of the same input:
the same as planning here.
"""
from __future__ import annotations

from ..core.gcpause import no_gc

_KEPT: dict[int, dict[int, tuple]] = {}   # token → {line index in its chunk → (analysis, its front)} (this worker's)


def extents(token: int, items, fps: float) -> list[tuple]:
    """[(True, (frames from the start to the last key, duration s)) or (False, the exception)] for
    [(text, rate, lexicon path or "", controls)]; the analyses are kept for ``plan_chunk(token, ...)``."""
    with no_gc():   # the collector re-walking every kept analysis after each line (core/gcpause.py)
        return _extents(token, items, fps)


def _extents(token: int, items, fps: float) -> list[tuple]:
    from ..core.analyze import analyze
    from ..core.coart.animation import _front
    from ..core.coart.controls import make_controls
    from ..core.lang.evowel import ELexicon
    kept, out = _KEPT.setdefault(token, {}), []
    for k, (text, rate, lexicon, controls) in enumerate(items):
        try:
            lex = _lexicon(lexicon, ELexicon) if lexicon else None
            analysis = analyze(text, rate=rate, lexicon=lex)
            timed, plan, ctx = _front(analysis, fps, 0, make_controls(**controls))   # not the start's either
            kept[k] = (analysis, (timed, plan))   # coart.begin(front=...) takes them up again
            out.append((True, (ctx.count - 1, float(analysis.get("duration", 0)))))
        except Exception as exc:   # noqa: BLE001 — raised by the caller when it reaches the line
            out.append((False, exc))
    return out


_LEXICONS: dict[tuple, object] = {}   # a user lexicon read once per worker (while its file is unchanged)


def _lexicon(path: str, ELexicon):
    import os
    try:
        st = os.stat(path)
        key = (path, st.st_mtime_ns, st.st_size)
    except OSError:
        return ELexicon(user_path=path)   # its error, as the main process would say it
    lex = _LEXICONS.get(key)
    if lex is None:
        lex = _LEXICONS[key] = ELexicon(user_path=path)
    return lex


def plan_chunk(token: int, lines, fps: float, faces: dict, report: bool, last: bool = True) -> tuple:
    """[(True, (analysis, animation, curves, report lines or None, life or None, timings JSON)) or (False, the
    exception)] for ``lines`` = [(index in the chunk, start frame, controls, strength, frames, face, life seed or
    None)]; ``faces`` {face: (rows, limits, slim, life channels)}, packed by ``pack_curves``. Forgets those lines'
    analyses (``last``: the chunk's, all of them)."""
    with no_gc():
        return _plan_chunk(token, lines, fps, faces, report, last)


def _plan_chunk(token: int, lines, fps: float, faces: dict, report: bool, last: bool) -> tuple:
    from ..core.analysis_json import analysis_json
    from ..core.coart import begin
    from ..core.coart.strength import begin_with
    from ..core.life import life_many
    from .mapping import finish_mapped
    kept = _KEPT.get(token, {})
    out: list = [None] * len(lines)
    by_face: dict = {}
    for j, (k, start, controls, strength, frames, face, _) in enumerate(lines):
        try:
            a, front = kept.pop(k)
            pend = (begin_with if strength else begin)(a, fps=fps, start_frame=start, frames=frames, front=front,
                                                       **controls)
            by_face.setdefault(face, []).append((j, a, pend))
        except Exception as exc:   # noqa: BLE001
            out[j] = (False, exc)
    if last or not kept:
        _KEPT.pop(token, None)
    for face, group in by_face.items():
        rows, limits, slim, channels = faces[face]
        made = finish_mapped([pend for _, _, pend in group], rows, limits, slim,
                             [a for _, a, _ in group] if report else None)
        alive = [(j, a) for j, a, _ in group if lines[j][6] is not None]
        lives = dict(zip((j for j, _ in alive), life_many(
            [a for _, a in alive], fps=fps, start_frames=[lines[j][1] for j, _ in alive],
            seeds=[lines[j][6] for j, _ in alive], channels=channels))) if alive else {}
        for (j, a, _), (doc, curves, rep) in zip(group, made):
            out[j] = (True, (a, doc, curves, rep, lives.get(j), analysis_json(a)))
    return pack_curves(out)


def forget(token: int) -> None:
    """The chunk's analyses are not wanted (its lines were planned in the main process)."""
    _KEPT.pop(token, None)


# A line's curves are 2 small arrays for each of its ~16 shape keys: pickled one by one they cost more to send
# than all the rest of the line (0.45 ms a line); a chunk's curves go as two arrays and come back as views.
def pack_curves(out: list) -> tuple:
    """plan_chunk's results with every line's curves laid end to end: (results with curves as (names, lengths),
    frames, values)."""
    import numpy as np
    frames, values, packed = [], [], []
    for item in out:
        if item[0]:
            a, doc, curves, rep, life, ajson = item[1]
            names = tuple(curves)
            frames.extend(curves[n][0] for n in names)
            values.extend(curves[n][1] for n in names)
            item = (True, (a, doc, (names, tuple(len(curves[n][0]) for n in names)), rep, life, ajson))
        packed.append(item)
    cat = (lambda xs: np.concatenate(xs) if xs else np.zeros(0))  # noqa: E731
    return packed, cat(frames), cat(values)


def unpack_curves(got: tuple) -> list:
    """pack_curves undone: each line's {name: (frames, values)} (views of the two arrays)."""
    packed, frames, values = got
    out, at = [], 0
    for item in packed:
        if item[0]:
            a, doc, (names, lens), rep, life, ajson = item[1]
            curves = {}
            for n, k in zip(names, lens):
                curves[n] = (frames[at:at + k], values[at:at + k])
                at += k
            item = (True, (a, doc, curves, rep, life, ajson))
        out.append(item)
    return out
