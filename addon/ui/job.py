"""A generate run split into steps, so a long script can run from a timer/modal operator with progress and Esc.

No bpy UI here: ``step()`` plans and writes the next batch of lines; ``cancel(keep)`` keeps the lines written so
far or takes the run back. The whole run is one transaction (``blender/transaction.py``): the earlier versions of
its lines are parked before the first write and dropped only when the run ends well, so a failure in any line
(a refused write, a full disk, Ctrl-C) or an Esc that keeps nothing leaves the scene as it was before the run.
The operator's modal() only calls step() and reports.
"""
from __future__ import annotations

import time

from ..blender import cast, line, packing, staging, transaction
from ..core.errors import LafalError
from ..core import workers
from ..core.gcpause import no_gc

BATCH = 8   # lines per step: a step stays short enough for Esc to answer promptly
WORKERS_FROM = 256   # a run of this many lines to go plans them in worker processes (core/workers.py)
STEP_S = 0.5         # a long script's timer steps grow to about this long (Esc still answers within ~STEP_S):
STEP_MAX = 1024      # 8-line steps made 10,000 lines 1,250 steps, each planning and packing 8 lines alone
SUB = 512            # with workers a step goes this many lines at a time: each made there while the last is written
GROW_FROM = 256      # scripts of more lines than this get growing steps


def why(exc: BaseException) -> str:
    """The last line of an exception's message (Blender's are several lines), else its type."""
    return (str(exc).strip().splitlines() or [type(exc).__name__])[-1]


def failure(exc: BaseException) -> str:
    """The sentence for an operator's error: Lafal's own as it is; Blender refusing a write (a locked datablock,
    a full disk) as one sentence. The writes it guards are one run, so nothing was changed."""
    if isinstance(exc, LafalError):
        return str(exc)
    return f"Lafal could not write the line ({why(exc)}); nothing was changed."


class GenerateJob:
    def __init__(self, scene, items, fps: float, first_start: int):
        self.scene, self.items, self.fps = scene, items, fps
        self.next_start = first_start
        self.pos = 0
        self.results: list[dict] = []
        self.written: list[tuple] = []     # (obj, line id)
        self.error: str | None = None
        self.run = transaction.Run(scene, [req for req, _, _ in items])
        self._begun = False
        self.current = None                # the line being written
        self.pool = None                   # core.workers.Pool of a big step (its keys and life made on every core)
        self.step_size = BATCH             # lines per timer step (grows for long scripts: STEP_S)
        self.counts: dict[str, int] = {}   # object name → lines the run writes on it (runs of many are packed)
        for _, obj, _ in items:
            self.counts[obj.name] = self.counts.get(obj.name, 0) + 1
        self.tried_pool = False
        self.ahead = None                  # staging.Ahead: the run's plain lines analysed in the workers
        self.next = None                   # (position, lines, Stager) of the next step, placed during this one
        seen, self.again = set(), set()    # positions of lines whose (face, id) came earlier in the run
        for i, (req, obj, _) in enumerate(items):
            k = (obj.name, str(req.line_id))
            if k in seen:
                self.again.add(i)
            seen.add(k)

    @property
    def total(self) -> int:
        return len(self.items)

    @property
    def done(self) -> bool:
        return self.pos >= self.total or self.error is not None

    def step(self, n: int | None = None) -> bool:
        """Plan and write the next ``n`` lines. Returns True when the run is over (finished or failed); a
        finished run is committed, a failed one taken back (``error`` holds the sentence).

        The garbage collector waits until the step ends: the core pauses it while it builds each line, and
        every time it came back on it walked every plan held so far (all lines are planned before the first
        write): 0.6 ms a line at 2,000 lines, growing with the script (core/gcpause.py)."""
        if n is None:
            n = self.step_size
            t0 = time.perf_counter()
            over = self.step(n)
            if self.total > GROW_FROM:   # the next step as long as STEP_S at this step's pace
                took = max(time.perf_counter() - t0, 1e-3)
                self.step_size = max(BATCH, min(STEP_MAX, int(n * STEP_S / took)))
            return over
        with no_gc():
            # by the lines still to go, not this step's: a timer step stays short (Esc), ~0.5 s of lines
            if not self.tried_pool and self.total - self.pos >= WORKERS_FROM:
                self.tried_pool = True
                self.pool = workers.Pool.start()   # None: one core, LAFAL_WORKERS=0, or no interpreter to start
                if self.pool is not None:   # every plain line of the rest of the run analysed ahead
                    self.ahead = staging.Ahead(self.pool, self.fps)
                    self.ahead.submit([req for req, _, _ in self.items[self.pos:]])
            try:
                end, over = self.pos + n, False
                while not over and self.pos < end:   # with workers: SUB lines at a time, each placed during the
                    k = min(end - self.pos, SUB) if self.pool is not None else end - self.pos   # last one's write
                    over = self._step(k, min(end - self.pos - k, SUB) or self.step_size)
            except BaseException:
                self._close_pool()
                raise
            if over:
                self._close_pool()
            return over

    def _close_pool(self) -> None:
        self.next = None
        if self.pool is not None:
            self.pool.close()
            self.pool = None

    def _place_next(self, at: int, first_start: int, n: int) -> None:
        """With workers: the lines of the next step placed now, so the workers make them while this step's
        lines are written. Only plain-text lines seen first in the run (placing reads a line's stored edits,
        which the write of an earlier line of the same id would change; a guide voice is not spoken ahead)."""
        batch = self.items[at:at + n]
        if self.pool is None or not batch or any(
                req.audio or req.guide_voice for req, _, _ in batch) or self.again.intersection(
                range(at, at + len(batch))):
            return
        stage = cast.place_cast(batch, self.fps, first_start, pool=self.pool, slim=True, ahead=self.ahead)
        self.next = (at, len(batch), stage)

    def _step(self, n: int, after: int) -> bool:
        """The next ``n`` lines; with workers, the ``after`` lines that follow are placed before they are written."""
        try:
            if self.next is not None and self.next[0] == self.pos:   # placed during the last step
                _, n, stage = self.next
                self.next = None
                planned = stage.done()
            else:   # slim: the operator writes from the curves; 10,000 lines' per-channel keys need not wait
                planned = cast.plan_cast(self.items[self.pos:self.pos + n], self.fps, self.next_start,
                                         pool=self.pool, slim=True, ahead=self.ahead)
            batch = self.items[self.pos:self.pos + n]
            if not self._begun:   # after the first plans (bad input fails there), before the first write
                self._begun = True
                self.run.begin([(obj, req.line_id) for req, obj, _ in self.items])
            next_start = self.next_start
            for _, _, p, curves in planned:
                next_start = int(cast.line_end(p, curves, self.fps) + line.GAP_S * self.fps + 0.999999)
            self._place_next(self.pos + len(batch), next_start, after)
            self.current = planned[0][2].request.line_id if planned else None
            results = packing.write_planned(self.scene, planned, self.run, self.counts, pool=self.pool)
            self.current = None
            for (obj, rows, p, curves), res in zip(planned, results):
                self.results.append(res)
                self.written.append((obj, p.request.line_id))
            self.next_start = next_start
        except LafalError as exc:
            self.error = str(exc)
        except Exception as exc:   # a refused write, a full disk, a removed datablock: one sentence
            self.current = self.run.failed_line or self.current
            self.error = f"Lafal could not write line {self.current} ({why(exc)}); nothing was kept." \
                if self.current is not None else f"Lafal could not write the lines ({why(exc)}); nothing was kept."
        except BaseException:      # Ctrl-C: the scene as before, then on up
            self.cancel(keep=False)
            raise
        if self.error:
            self.cancel(keep=False)
            return True
        self.pos += len(batch)
        if self.done:
            try:
                self.run.commit()
            except Exception as exc:   # every line is written; some earlier versions may still be there (muted)
                if self.results:   # a warning, not an error: the run finishes as one undo step
                    self.results[-1]["warnings"].append(
                        f"Lafal wrote the lines but could not remove all their earlier versions ({why(exc)}); "
                        "Undo takes the run back.")
        return self.done

    def run_all(self) -> None:
        while not self.done:
            self.step()

    def cancel(self, keep: bool) -> None:
        """Stop: ``keep`` keeps the lines written so far (the others stay as they were), else the scene goes
        back to how it was before the run."""
        self._close_pool()
        try:
            if keep:
                self.run.commit(done=self.written)
            else:
                self.run.rollback()
        except Exception as exc:   # never a traceback; say that the scene may not be as it was
            self.error = (f"{self.error} " if self.error else "") + \
                f"Lafal could not take the run back completely ({why(exc)}); the scene may be partly changed."
        if not keep:
            self.written.clear()
            self.results.clear()
