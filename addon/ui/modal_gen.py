"""The long-script run of lafal.generate: a window timer drives ``GenerateJob.step``; Esc stops.

modal() holds no logic: it calls one step, updates the progress, and finishes. One undo step: the operator
returns FINISHED once at the end (also when Esc keeps the lines done so far).

What Esc means (the panel's On Cancel): KEEP keeps the lines written so far — each is complete, their earlier
versions are dropped — and every line not reached yet stays exactly as it was before the run (its earlier
version, if it had one); the report names the lines written. Otherwise the run is taken back as a whole: the
scene is as before the run (CANCELLED). An error part-way always takes the run back (job.py).
"""
from __future__ import annotations

from .i18n import fmt, report

_jobs: dict[int, object] = {}


def start(op, context, job):
    wm = context.window_manager
    _jobs[id(op)] = (job, wm.event_timer_add(0.01, window=context.window))
    wm.progress_begin(0, job.total)
    wm.modal_handler_add(op)
    _status(context, job)
    return {"RUNNING_MODAL"}


def _status(context, job):
    if context.workspace is not None:
        context.workspace.status_text_set(fmt("Lafal: line {done} of {total} (Esc stops)", done=job.pos,
                                              total=job.total))


def _end(op, context):
    job, timer = _jobs.pop(id(op))
    wm = context.window_manager
    wm.event_timer_remove(timer)
    wm.progress_end()
    if context.workspace is not None:
        context.workspace.status_text_set(None)
    return job


def modal(op, context, event):
    job, _ = _jobs[id(op)]
    if event.type == "ESC":
        keep = context.scene.lafal.on_cancel == "KEEP"
        _end(op, context)
        job.cancel(keep=keep)
        if not job.results:
            report(op, {"INFO"}, "Lafal: stopped; no line was kept.")
            return {"CANCELLED"}
        ids = [str(lid) for _, lid in job.written]
        shown = ids[0] if len(ids) == 1 else f"{ids[0]} … {ids[-1]}" if len(ids) > 3 else ", ".join(ids)
        report(op, {"WARNING"}, "Lafal: stopped after {n} of {total} lines; lines {ids} were written, the others "
                                "are as they were.", n=len(job.results), total=job.total, ids=shown)
        return op._finish(context, job)
    if event.type != "TIMER":
        return {"PASS_THROUGH"}
    try:
        over = job.step()
    except BaseException:   # Ctrl-C: the job took the run back; the timer and progress go before it goes on
        _end(op, context)
        raise
    if over:
        _end(op, context)
        return op._finish(context, job)
    context.window_manager.progress_update(job.pos)
    _status(context, job)
    return {"RUNNING_MODAL"}
