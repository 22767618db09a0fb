"""core/workers.py: the core's batch work in worker processes gives what it gives here, in order; a failing job
is one WorkerError; LAFAL_WORKERS=0 means no workers."""
from __future__ import annotations

import json

import pytest

from addon.core import analyze, coart, workers
from addon.core.coart import strength
from addon.core.life import life_many

TEXTS = ["mama memukul bebek", "apa kabar?", "saya makan nasi di rumah", "ibu pergi ke pasar", "ya"] * 8


def _pending():
    return [strength.begin_with(analyze.analyze(t), fps=24.0, start_frame=1 + 90 * i, frames="none")
            for i, t in enumerate(TEXTS)]


def test_keys_and_life_made_in_workers_are_the_same_in_the_same_order():
    pool = workers.Pool.start(2)
    if pool is None:
        pytest.skip("no worker process could be started here")
    with pool:
        jobs = [pool.submit("core.coart:finish_many", chunk) for chunk in (_pending()[:13], _pending()[13:])]
        remote = [d for j in jobs for d in pool.result(j)]
        analyses = [analyze.analyze(t) for t in TEXTS]
        lives = pool.result(pool.submit("core.life:life_many", analyses, fps=24.0, start_frames=5, seeds=3))
    assert json.dumps(remote, sort_keys=True) == json.dumps(coart.finish_many(_pending()), sort_keys=True)
    assert json.dumps(lives, sort_keys=True) == json.dumps(life_many(analyses, fps=24.0, start_frames=5, seeds=3),
                                                           sort_keys=True)


def test_a_failing_job_is_one_worker_error_and_the_pool_goes_on():
    pool = workers.Pool.start(1)
    if pool is None:
        pytest.skip("no worker process could be started here")
    with pool:
        with pytest.raises(workers.WorkerError, match="AttributeError"):
            pool.result(pool.submit("core.coart:finish_many", ["not a pending line"]))
        assert pool.result(pool.submit("core.workers:ping")) is True


def test_no_workers_when_asked_for_none(monkeypatch):
    monkeypatch.setenv("LAFAL_WORKERS", "0")
    assert workers.wanted() == 0 and workers.Pool.start() is None
    monkeypatch.setenv("LAFAL_WORKERS", "3")
    assert workers.wanted() == 3


def test_an_interpreter_that_does_not_answer_gives_no_pool(monkeypatch):
    monkeypatch.setattr(workers.sys, "executable", "/bin/true")
    assert workers.Pool.start(2) is None


def test_an_interpreter_that_hangs_gives_no_pool_in_time(monkeypatch, tmp_path):
    hang = tmp_path / "hang"
    hang.write_text("#!/bin/sh\nexec sleep 30\n")
    hang.chmod(0o755)
    monkeypatch.setattr(workers.sys, "executable", str(hang))
    monkeypatch.setattr(workers, "PING_S", 0.5)
    assert workers.Pool.start(1) is None


def test_a_blender_binary_as_the_interpreter_gives_no_pool(monkeypatch):
    monkeypatch.setattr(workers.sys, "executable", "/opt/blender/blender")
    assert workers.Pool.start(2) is None


def test_a_job_sent_after_another_runs_on_that_jobs_worker():
    pool = workers.Pool.start(2)
    if pool is None:
        pytest.skip("no worker process could be started here")
    with pool:
        firsts = [pool.submit("core.workers:pid") for _ in range(4)]
        pids = [pool.result(j) for j in firsts]
        assert len(set(pids)) == 2                      # spread over both workers
        for j, p in zip(firsts, pids):
            assert {pool.result(pool.submit("core.workers:pid", after=j, urgent=u)) for u in (False, True)} == {p}


def test_closing_does_not_wait_for_a_job_nobody_wants():
    import time
    pool = workers.Pool.start(1)
    if pool is None:
        pytest.skip("no worker process could be started here")
    long_text = " ".join(["mama memukul bebek di kebun"] * 40000)   # tens of seconds of analysis
    pool.submit("blender.jobs:extents", 1, [(long_text, 1.0, "", {})], 24.0)
    time.sleep(0.5)                                                  # the worker is busy with it now
    t0 = time.perf_counter()
    pool.close()
    assert time.perf_counter() - t0 < 5 * workers.CLOSE_S + 1.0
    assert all(p.poll() is not None for p in pool.procs)            # the worker is gone
