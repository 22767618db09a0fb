"""coart.begin without strength gains and without frame weights (the batch path) defers its blend and constraints
to finish_many, which blends many lines at once (coart/manyblend.py): the same dicts as animate line by line. A
line with a long silent lead-in, which run_passes computes only around its gap (coart/leadin.py), is not deferred
and still comes out as animate makes it."""
from __future__ import annotations

import json

import pytest

from addon.core import analyze, coart
from addon.core.coart import manyblend
from tests.helpers import late_analysis

TEXTS = ["halo", "aku mendapat kiriman kado ulang tahun dari ibu", "bibi mama papa", "pagi, bapak! apa kabar?",
         "ayah membaca koran setiap pagi sebelum berangkat kerja", "mama memukul bebek di kebun", "ya", "sudah"]


def _late(a: dict, seconds: float) -> dict:
    return late_analysis(a, seconds)


def _js(docs) -> list[str]:
    return [json.dumps(d) for d in docs]


@pytest.mark.parametrize("fps,controls", [(24.0, {}), (25.0, {"style": "clear", "min_hold": 0.08, "jaw": 1.3})])
def test_lines_without_gains_wait_for_finish_many_and_come_out_as_animate_makes_them(fps, controls, monkeypatch):
    analyses = [analyze.analyze(t) for t in TEXTS]
    pend = [coart.begin(a, fps, 1 + 30 * i, "none", **controls) for i, a in enumerate(analyses)]
    assert all(p.later is not None and p.values is None for p in pend)
    calls = []
    real = manyblend.blend_many
    monkeypatch.setattr(manyblend, "blend_many", lambda lines, **kw: calls.append(len(lines)) or real(lines, **kw))
    got = coart.finish_many(pend)
    assert calls == [len(TEXTS)]   # one batched blend for all the lines
    want = [coart.animate(a, fps, 1 + 30 * i, "none", **controls) for i, a in enumerate(analyses)]
    assert _js(got) == _js(want)


@pytest.mark.parametrize("seconds", [80.0, 90.0, 600.0])   # about at, and well beyond, leadin.MIN_GAP frames
def test_a_line_with_a_long_silent_lead_in_finishes_as_animate_makes_it(seconds):
    a = _late(analyze.analyze("saya makan nasi, bapak pergi"), seconds)
    p = coart.begin(a, 24.0, 1, "none")
    if seconds == 600.0:
        assert p.later is None   # computed around the gap right away (run_passes' lead-in shortcut)
    assert _js(coart.finish_many([p])) == _js([coart.animate(a, 24.0, 1, "none")])


def test_frame_weights_are_not_deferred():
    p = coart.begin(analyze.analyze(TEXTS[1]), 24.0, 1, "weights")
    assert p.later is None and p.values is not None


@pytest.mark.parametrize("stack", [None, 100])   # 100 frames: a batch of a line or two
@pytest.mark.parametrize("controls", [{}, {"min_hold": 0.0}, {"min_hold": 0.2, "intensity": 0.6}])
def test_constraints_of_many_lines_at_once_equal_one_line_at_a_time(stack, controls, monkeypatch):
    import numpy as np

    from addon.core.coart import animation, constraints, dominance, manyconstraints
    if stack is not None:
        monkeypatch.setattr(manyconstraints, "STACK", stack)
    c = coart.make_controls(**controls)
    scaled = animation._target_of(c)
    lines = []
    for i, t in enumerate(TEXTS + ["a", "mm"]):
        fps = (24.0, 25.0, 60.0)[i % 3]
        timed, plan, ctx = animation._front(analyze.analyze(t), fps, 1 + 7 * i, c)
        v, w = dominance.blend(plan.segments, ctx=ctx, controls=c, target_of=scaled)
        lines.append((v, w, ctx, timed, plan))
    one = [(v.copy(), w.copy()) for v, w, *_ in lines]
    want = [constraints.apply(v, w, ctx=ctx, timed=timed, plan=plan, controls=c, target_of=scaled)
            for (v, w), (_, _, ctx, timed, plan) in zip(one, lines)]
    # with class weights (line by line), and without (the lines' rows stacked: coart/manyconstraints.py)
    plain = [(v.copy(), None, *rest) for v, _, *rest in lines]
    got = constraints.apply_many(lines, controls=c, target_of=scaled)
    stacked = constraints.apply_many(plain, controls=c, target_of=scaled)
    for (v1, w1), r1, (v2, w2, *_), r2, (v3, *_), r3 in zip(one, want, lines, got, plain, stacked):
        assert v1.tobytes() == v2.tobytes() == v3.tobytes() and w1.tobytes() == w2.tobytes()
        for r in (r2, r3):
            assert r.mandatory.dtype == bool and np.array_equal(r1.mandatory, r.mandatory)
            assert r1.closure_frames == r.closure_frames


@pytest.mark.parametrize("gains", [False, True])
def test_a_line_begun_from_its_measured_front_finishes_as_without_it(gains):
    """coart.begin / strength.begin_with(front=_front(analysis, fps, 0, controls)): the timings and segments do not
    depend on the start frame, so a caller that measured the line at frame 0 reuses them at its real start."""
    from addon.core.coart import animation, strength
    analyses = [analyze.analyze(t) for t in TEXTS] + [_late(analyze.analyze("saya makan"), 600.0)]
    controls = {"jaw": 1.2, "style": "clear"}
    c = coart.make_controls(**controls)
    for fps in (24.0, 30.0):
        if gains:
            def beg(a, **kw):
                return strength.begin_with(a, fps=fps, start_frame=41, frames="none", **controls, **kw)
        else:
            def beg(a, **kw):
                return coart.begin(a, fps, 41, "none", **controls, **kw)
        fronts = [animation._front(a, fps, 0, c) for a in analyses]
        pend = [beg(a, front=f) for a, f in zip(analyses, fronts)]
        assert all(p.later[1] is f[1] for p, f in zip(pend[:-1], fronts))   # reused, not made again
        got = coart.finish_many(pend)
        want = coart.finish_many([beg(a) for a in analyses])
        assert _js(got) == _js(want)
