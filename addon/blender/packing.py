"""Writing a run's lines, packed into pages where that keeps them exact (blender/pages.py, issue 9.11).

``write_planned`` is what a run (ui/job.py, transaction.write_lines) calls instead of line.write per line. A line
is packed when the run writes at least pages.PACK_FROM lines onto its Key, it blends ADD, it has no track on the
Key now (the run has parked its earlier version), and its keys (and its life's blink/brow keys) each cover their
group's whole frame range; every other line is written by line.write as before. Results come back in the order of
``planned``.
"""
from __future__ import annotations

from . import keys, life as life_mod, line, pages, scene as scene_mod, targets


def _packable(obj, p, curves, life):
    """(first, last, mouth curves, life curves) for a line that can go in a page, else None."""
    if p.request.blend != "ADD" or obj.type != "MESH" or targets.is_other(obj) or not curves:
        return None
    key = obj.data.shape_keys
    if key is None or keys._tracks_of(key.animation_data, p.request.line_id):
        return None
    mouth = pages.span(curves)
    if mouth is None:
        return None
    lcurves = {}
    if life is not None:
        lcurves = {path: fv for (path, _), fv in life_mod.shape_curves(obj, life).items()}
        if lcurves and pages.span(lcurves) is None:
            return None
        if {keys.data_path(k) for k in curves} & set(lcurves):
            return None
    ends = [mouth] + ([pages.span(lcurves)] if lcurves else [])
    return min(a for a, _ in ends), max(b for _, b in ends), curves, lcurves


def write_planned(scene, planned, run, counts: dict, pool=None) -> list[dict]:
    """``planned`` = [(obj, rows, plan, curves)]; ``counts`` {object name: lines the whole run writes on it}."""
    out: list = [None] * len(planned)
    packs: dict[str, list] = {}
    seen: dict[tuple, int] = {}
    for obj, _, p, _ in planned:
        k = (obj.name, str(p.request.line_id))
        seen[k] = seen.get(k, 0) + 1
    cand = [i for i, (obj, rows, p, curves) in enumerate(planned)
            if run is not None and counts.get(obj.name, 0) >= pages.PACK_FROM
            and seen[(obj.name, str(p.request.line_id))] == 1]
    lives = _lives(planned, [i for i in cand if planned[i][0].type == "MESH"
                             and life_mod.wants_life(planned[i][0], planned[i][2].request)], pool)
    for i in cand:
        obj, rows, p, curves = planned[i]
        life = lives.get(i)
        got = _packable(obj, p, curves, life)
        if got is not None:
            packs.setdefault(obj.name, []).append((i, got, life))
    packed_at = {i for items in packs.values() for i, _, _ in items}
    for i, (obj, rows, p, curves) in enumerate(planned):   # the others first, in order, as line.write does
        if i not in packed_at:
            run_line(run, p)
            out[i] = line.write(scene, obj, p, rows, curves, run=run)
    for items in packs.values():
        obj = planned[items[0][0]][0]
        key = obj.data.shape_keys
        char = scene_mod.character_id(obj)
        at = {str(planned[i][2].request.line_id): (i, got, life) for i, got, life in items}
        rows = [(planned[i][2].request.line_id, got[2], got[3], (got[0], got[1])) for i, got, _ in items]
        heads = _pack_heads(obj, [(planned[i][2].request.line_id, life) for i, _, life in items])
        for group in pages.groups(rows):
            act = pages.place(key, group, action_name=f"{keys.PREFIX}{group[0][0]} … ({char})")
            for lid, *_ in group:
                i, got, life = at[str(lid)]
                o, r, p, c = planned[i]
                run_line(run, p)
                out[i] = line._write(scene, o, p, r, c, run.before_write(o, p),
                                     packed=(act, (got[0], got[1]), life, heads.get(str(lid))))
    if run is not None:
        run.failed_line = None
    return out


WRITE_EVERY = 512   # lines of a staged run written at a time (blender/staging.py: the workers make the next ones)


def write_staged(scene, stage, run, pool=None, every: int = WRITE_EVERY) -> tuple[list, list]:
    """The lines placed on ``stage`` (staging.Stager) written as one run, as transaction.write_lines: every
    line, or on any failure (Ctrl-C included) none and the scene as before (the exception is raised again).
    They are written ``every`` at a time as they are made. Returns (planned, results)."""
    counts: dict[str, int] = {}
    for o in stage.out:
        counts[o[0].name] = counts.get(o[0].name, 0) + 1
    planned, out = [], []
    try:
        run.begin([(o[0], req.line_id) for o, req in zip(stage.out, stage.reqs)])
        while len(planned) < len(stage.out):
            chunk = stage.done(len(planned) + every)
            planned += chunk
            out += write_planned(scene, chunk, run, counts, pool=pool)   # run.failed_line: the line being written
    except BaseException:
        run.rollback()
        raise
    run.commit()
    return planned, out


def run_line(run, p) -> None:
    if run is not None:
        run.failed_line = p.request.line_id


def _pack_heads(obj, lives) -> dict:
    """The head motion of packed lines [(line id, life)] in pages on the head control (blender/life_pages.py);
    returns {line id: control name} of the lines packed (the others' life.write writes a track of their own)."""
    from . import life_pages
    rows, name, block = [], None, None
    for lid, life in lives:
        parts = life_mod.head_parts(obj, life["channels"]) if life is not None else None
        if parts is None:
            continue
        block, name, curves, bases = parts
        span = pages.span(curves)
        if span is None or (block.animation_data is not None and life_mod._line_tracks(block.animation_data, str(lid))):
            continue   # not packable, or an earlier version still there (a run parks them first)
        rows.append((lid, curves, bases, span))
    done = {}
    for group in pages.groups(rows):
        life_pages.place(block, group, f"{group[0][0]} … {group[-1][0]}")
        done.update({str(lid): name for lid, *_ in group})
    return done


LIFE_EVERY = 256   # lines whose life is made in one core call (core.life.life_many)


def _lives(planned, at, pool=None) -> dict:
    """{index: the line's life} for the lines ``at``, made together (the same dicts as life.make one by one), only
    the channels the face can show (no head control: no head channels; no blink/brow keys: none of those)."""
    from ..core import life as core_life
    out, jobs = {}, []
    made = [i for i in at if planned[i][2].life is not None]   # made with the keys (blender/jobs.py)
    out.update((i, planned[i][2].life) for i in made)
    if made:
        at = [i for i in at if planned[i][2].life is None]
    for j in range(0, len(at), LIFE_EVERY):
        chunk = at[j:j + LIFE_EVERY]
        by_obj = {}
        for i in chunk:
            by_obj.setdefault(planned[i][0].name, []).append(i)
        for idx in by_obj.values():
            obj = planned[idx[0]][0]
            channels = life_channels(obj)
            ps = [planned[i][2] for i in idx]
            args = ([p.analysis for p in ps],)
            kw = dict(fps=ps[0].fps, start_frames=[p.request.start_frame for p in ps],
                      seeds=[life_mod.life_seed(obj, p.request) for p in ps], channels=channels)
            if pool is not None:   # in a worker (core/workers.py): the same dicts
                jobs.append((idx, pool.submit("core.life:life_many", *args, **kw)))
            else:
                out.update(zip(idx, core_life.life_many(*args, **kw)))
    for idx, job in jobs:
        out.update(zip(idx, pool.result(job)))
    return out


def life_channels(obj) -> list[str]:
    """The life channels ``obj`` can show: head ones with a head control, blink/brow ones it has keys for."""
    from ..core import life as core_life
    key = obj.data.shape_keys
    shapes = {src for src, _, _ in life_mod.shape_rows(key.key_blocks.keys())} if key else set()
    head = life_mod.head_control(obj) is not None
    return [c for c in core_life.LIFE_CHANNELS if (c in core_life.HEAD_CHANNELS and head)
            or (c not in core_life.HEAD_CHANNELS and c in shapes)]
