"""Planning many lines in two phases, the same plans as planning each line whole (issue 9.11).

A line's end is known before its keys are made (coart.Pending.last_frame), so the next line can be placed at
once; the keys of FINISH_EVERY lines are then made together (coart.finish_many), which costs a fraction of making
them line by line. Rigs, 2D mouths and lines with the animator's stored edits (applied after the timings: the
end may move) are planned whole. Used by line.plan_lines (one face) and cast.plan_cast (a cast of faces).
"""
from __future__ import annotations

from ..core.errors import LafalInputError
from . import targets, timings_store

FINISH_EVERY = 128   # lines whose keys are made together (a pending line holds its per-frame arrays until then)
ANALYSE_EVERY = 64   # lines analysed to a worker job


def has_edits(obj, line_id) -> bool:
    if timings_store.find(obj, line_id) is None:
        return False
    try:
        rec = timings_store.load(obj, line_id)
    except LafalInputError:
        return True
    return bool(rec and rec["edits"])


class Stager:
    """``add`` plans a line (whole, or up to its keys) and returns its last key's frame; ``out`` holds
    [obj, rows, plan, curves] (curves None until finished); ``done()`` finishes the rest.

    ``pool`` (core.workers.Pool): the keys of each chunk are made in a worker while the next lines are placed
    here; the results are the same (the core's pure functions), taken in order. ``slim``: a face's plan keeps its
    animation without the per-channel keys once its curves are made (the writers read the curves; 10,000 lines
    held ~1 GB of key lists until the write)."""
    def __init__(self, fps: float, pool=None, slim: bool = False, report: bool = False):
        self.fps, self.out, self.pending, self.late, self.slim = fps, [], [], {}, slim
        self.report = report   # each line's report lines made with its keys (Plan.report: the batch prints them)
        self.pool, self.jobs, self.got = pool, [], {}

    def add(self, req, obj, rows) -> float:
        from . import line
        if targets.is_other(obj) or has_edits(obj, req.line_id):
            (p, curves), = line.plan_lines([req], self.fps, obj, rows, req.start_frame, staged=False)
            self.out.append([obj, rows, p, curves])
            return max(float(f.max()) for f, _ in curves.values())
        p, pend = line.begin(req, self.fps, line.frames_for(rows), self._analysed(req))
        last = pend.last_frame   # read now: a finished Pending lets go of its arrays
        self.pending.append((len(self.out), pend))
        self.out.append([obj, rows, p, None])
        if len(self.pending) >= FINISH_EVERY:
            self.finish()
        return last

    def analyse_ahead(self, reqs) -> None:
        """With a pool: the analyses of the plain-text lines ``reqs`` (no recording, no guide voice) are made in
        the workers, ANALYSE_EVERY to a job, before the lines are placed here."""
        if self.pool is None:
            return
        self.ahead, self.ahead_jobs = {}, []
        plain = [r for r in reqs if not r.audio and not r.guide_voice and (r.text or "").strip()]
        for j in range(0, len(plain), ANALYSE_EVERY):
            chunk = plain[j:j + ANALYSE_EVERY]
            job = self.pool.submit("core.workers:analyze_texts",
                                   [((r.text or "").strip(), r.rate, r.lexicon or "") for r in chunk])
            for k, r in enumerate(chunk):
                self.ahead[id(r)] = (job, k)

    def _analysed(self, req):
        """None, or a function giving the line's analysis from its worker job (raising the line's error)."""
        hit = getattr(self, "ahead", {}).get(id(req))
        if hit is None:
            return None
        job, k = hit

        def get():
            if job not in self.got:
                self.got[job] = self.pool.result(job)
            ok, value = self.got[job][k]
            if not ok:
                raise value
            return value
        return get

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
        from . import line
        for j, (doc, curves, report) in zip(at, made):
            obj, rows, p, _ = self.out[j]
            line.with_animation(p, doc)
            p.report = report
            timings_store.carry_edits(obj, p)   # no edits here (those lines are planned whole): records the base
            self.out[j][3] = line.checked_curves(p, curves)
            p.warnings += self.late.pop(j, [])

    def done(self) -> list[tuple]:
        self.finish()
        for at, job in self.jobs:
            self._finished(at, self.pool.result(job))
        self.jobs = []
        return [tuple(o) for o in self.out]
