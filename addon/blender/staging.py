"""Planning many lines in two phases, the same plans as planning each line whole (issue 9.11).

A line's end is known before its keys are made (coart.Pending.last_frame), so the next line can be placed at
once; the keys of FINISH_EVERY lines are then made together (coart.finish_many), which costs a fraction of making
them line by line. Rigs, 2D mouths and lines with the animator's stored edits (applied after the timings: the
end may move) are planned whole. Used by line.plan_lines (one face) and cast.plan_cast (a cast of faces).

With worker processes (core/workers.py) a plain-text line is planned there whole, in two jobs per chunk of
ANALYSE_EVERY lines on one worker (blender/jobs.py): its extent first, so the next line can be placed here, then,
with its start frame, its animation, curves, life and stored-timings JSON. This process only places and writes.
"""
from __future__ import annotations

import itertools

from ..core.errors import LafalInputError
from . import targets, timings_store

FINISH_EVERY = 128   # lines whose keys are made together (a pending line holds its per-frame arrays until then)
ANALYSE_EVERY = 64   # lines to a worker chunk
_TOKENS = itertools.count()   # a chunk's name in its worker (unique in the process: a pool outlives a Stager)
NO_SOUND = "No recording and no guide voice: keys only, no sound strip."   # planning.timed's note


def has_edits(obj, line_id) -> bool:
    if timings_store.find(obj, line_id) is None:
        return False
    try:
        rec = timings_store.load(obj, line_id)
    except LafalInputError:
        return True
    return bool(rec and rec["edits"])


def _controls(req) -> dict:
    return {k: v for k, v in dict(req.controls).items() if v is not None}


class Ahead:
    """The worker chunks of plain-text lines, analysed ahead of their placing (blender/jobs.py ``extents``); one
    for a whole run, so that the lines of later steps are analysed while this one is written (ui/job.py)."""
    def __init__(self, pool, fps: float, place_first: bool = False):
        # place_first (a batch, which places every line before it writes): the extents go before the plans;
        # else (a run placing a step ahead) the plans of the lines placed go first
        self.pool, self.fps, self.place_first = pool, fps, place_first
        self.where: dict[int, tuple] = {}   # id(request) → (token, index in its chunk)
        self.chunks: dict[int, dict] = {}   # token → {"job": extents job, "left": lines to place, "lines": [...]}
        self.got: dict[int, list] = {}      # token → the extents job's result

    def submit(self, reqs) -> None:
        plain = [r for r in reqs if not r.audio and not r.guide_voice and (r.text or "").strip()
                 and id(r) not in self.where]
        for j in range(0, len(plain), ANALYSE_EVERY):
            chunk, token = plain[j:j + ANALYSE_EVERY], next(_TOKENS)
            job = self.pool.submit("blender.jobs:extents", token,
                                   [((r.text or "").strip(), r.rate, r.lexicon or "", _controls(r)) for r in chunk],
                                   self.fps, urgent=self.place_first)
            self.chunks[token] = {"job": job, "left": len(chunk), "lines": []}
            for k, r in enumerate(chunk):
                self.where[id(r)] = (token, k)

    def extent(self, token: int, k: int):
        if token not in self.got:
            self.got[token] = self.pool.result(self.chunks[token]["job"])
        return self.got[token][k]


class Stager:
    """``add`` places a line and returns (its last key's frame, its duration); ``out`` holds [obj, rows, plan,
    curves] (None until made); ``done()`` makes the rest and returns them.

    ``pool`` (core.workers.Pool): plain-text lines are planned in the workers (``analyse_ahead`` first), the
    others' keys made there while the next lines are placed here; the results are the same (the core's pure
    functions), taken in order. ``slim``: a face's plan keeps its animation without the per-channel keys once its
    curves are made (the writers read the curves; 10,000 lines held ~1 GB of key lists until the write)."""
    def __init__(self, fps: float, pool=None, slim: bool = False, report: bool = False, ahead: Ahead | None = None,
                 place_first: bool = False):
        self.fps, self.out, self.pending, self.late, self.slim = fps, [], [], {}, slim
        self.report = report   # each line's report lines made with its keys (Plan.report: the batch prints them)
        self.pool, self.jobs = pool, []
        self.ahead = ahead if ahead is not None or pool is None else Ahead(pool, fps, place_first)
        self.mine: set[int] = set()          # tokens of the chunks this Stager placed lines of
        self.planned: list[tuple] = []       # (plan_chunk job, [(position, request)])
        self.taken = 0                       # plans given by done(upto) so far
        self.reqs: list = []                 # the requests placed, in order

    def add(self, req, obj, rows) -> tuple[float, float]:
        from . import line
        self.reqs.append(req)
        hit = self.ahead.where.get(id(req)) if self.ahead is not None else None
        if targets.is_other(obj) or has_edits(obj, req.line_id):
            if hit is not None:
                self._placed(hit[0])
            (p, curves), = line.plan_lines([req], self.fps, obj, rows, req.start_frame, staged=False)
            self.out.append([obj, rows, p, curves])
            return max(float(f.max()) for f, _ in curves.values()), p.analysis.get("duration", 0)
        if hit is not None:
            return self._add_ahead(hit, req, obj, rows)
        p, pend = line.begin(req, self.fps, line.frames_for(rows))
        last = pend.last_frame   # read now: a finished Pending lets go of its arrays
        self.pending.append((len(self.out), pend))
        self.out.append([obj, rows, p, None])
        if len(self.pending) >= FINISH_EVERY:
            self.finish()
        return last, p.analysis.get("duration", 0)

    def analyse_ahead(self, reqs) -> None:
        """With a pool: the plain-text lines of ``reqs`` (no recording, no guide voice) are analysed in the
        workers, ANALYSE_EVERY to a chunk, before they are placed here (blender/jobs.py)."""
        if self.ahead is not None:
            self.ahead.submit(reqs)

    def _add_ahead(self, hit, req, obj, rows) -> tuple[float, float]:
        from . import planning
        planning.checked_request(req)   # what planning.timed checks before it analyses, in its order
        token, k = hit
        ok, value = self.ahead.extent(token, k)
        if not ok:
            raise value   # the line's analysis error, raised where it would have been made here
        span, duration = value
        self.ahead.chunks[token]["lines"].append((len(self.out), k, req, obj, rows))
        self.out.append([obj, rows, None, None])
        self._placed(token)
        return req.start_frame + span, duration

    def _placed(self, token: int, now: bool = False) -> None:
        """One more line of chunk ``token`` placed (or planned here); after its last one (or ``now``: a step
        ends inside the chunk), the lines placed are sent to its worker (plan_chunk), ahead of queued extents."""
        ch = self.ahead.chunks[token]
        if not now:
            ch["left"] -= 1
            self.mine.add(token)
            if ch["left"] > 0:
                return
        from . import life as life_mod, line, packing
        faces, items = {}, []
        for _, k, req, obj, rows in ch["lines"]:
            face = f"{obj.name}\x1f{id(rows)}"
            if face not in faces:
                faces[face] = (rows, line.limits(obj), self.slim,
                               packing.life_channels(obj) if obj.type == "MESH" else [])
            seed = life_mod.life_seed(obj, req) if obj.type == "MESH" and life_mod.wants_life(obj, req) else None
            items.append((k, req.start_frame, _controls(req), bool(req.strength), line.frames_for(rows), face, seed))
        if items:
            job = self.pool.submit("blender.jobs:plan_chunk", token, items, self.fps, faces, self.report,
                                   ch["left"] <= 0, after=ch["job"], urgent=not self.ahead.place_first)
            self.planned.append((job, [(pos, req) for pos, _, req, _, _ in ch["lines"]]))
        elif ch["left"] <= 0:   # every line of the chunk was planned here: its worker forgets the analyses
            self.pool.submit("blender.jobs:forget", token, after=ch["job"])
        ch["lines"] = []
        if ch["left"] <= 0:
            del self.ahead.chunks[token]
            self.ahead.got.pop(token, None)

    def warn(self, i: int, text: str) -> None:
        """A warning for line ``i`` said after its animation's own (as when the line is planned whole)."""
        if self.out[i][3] is not None:
            self.out[i][2].warnings.append(text)
        else:
            self.late.setdefault(i, []).append(text)

    def finish(self) -> None:
        """The keys and curves of the pending lines (one job per face: its mapping and limits)."""
        from . import line, mapping
        if not self.pending:
            return
        by_face = {}
        for j, pend in self.pending:
            by_face.setdefault(self.out[j][0].name, []).append((j, pend))
        for group in by_face.values():
            obj, rows = self.out[group[0][0]][:2]
            args = ([pend for _, pend in group], rows, line.limits(obj), self.slim,
                    [self.out[j][2].analysis for j, _ in group] if self.report else None)
            at = [j for j, _ in group]
            if self.pool is not None:   # the curves come back, not the key lists: far less to send
                self.jobs.append((at, self.pool.submit("blender.mapping:finish_mapped", *args)))
            else:
                self._finished(at, mapping.finish_mapped(*args))
        self.pending = []

    def _finished(self, at, made) -> None:
        for j, (doc, curves, report) in zip(at, made):
            self._made(j, self.out[j][2], doc, curves, report)

    def _made(self, j, p, doc, curves, report) -> None:
        from . import line
        line.with_animation(p, doc)
        p.report = report
        timings_store.carry_edits(self.out[j][0], p)   # no edits here (those are planned whole): records the base
        self.out[j][3] = line.checked_curves(p, curves)
        p.warnings += self.late.pop(j, [])

    def _collect(self, end: int) -> None:
        """The plans of the lines made in the workers before position ``end``, in order (a line's error raised at
        its turn)."""
        from . import jobs, line
        while self.planned and self.planned[0][1][0][0] < end:
            job, at = self.planned.pop(0)
            for (pos, req), (ok, value) in zip(at, jobs.unpack_curves(self.pool.result(job))):
                if not ok:
                    raise value
                analysis, doc, curves, report, life, ajson = value
                p = line.Plan(req, analysis, None, self.fps, "", [NO_SOUND],
                              list(dict.fromkeys(analysis.get("warnings") or [])), life=life, analysis_json=ajson)
                self.out[pos][2] = p
                self._made(pos, p, doc, curves, report)

    def done(self, upto: int | None = None) -> list[tuple]:
        """The plans, in order, once every line is placed: all of them, or (``upto``) those before that
        position not given yet (a writer may start on them while the workers make the rest)."""
        end = len(self.out) if upto is None else min(upto, len(self.out))
        if self.pending and self.pending[0][0] < end:
            self.finish()
        for token in self.mine:   # chunks whose other lines are placed later (another step) or never
            ch = self.ahead.chunks.get(token)
            if ch is not None and ch["lines"]:
                self._placed(token, now=True)
        self.mine = set()
        while self.jobs and self.jobs[0][0][0] < end:
            at, job = self.jobs.pop(0)
            self._finished(at, self.pool.result(job))
        self._collect(end)
        start, self.taken = self.taken, end
        return [tuple(o) for o in self.out[start:end]]
