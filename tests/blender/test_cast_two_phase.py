"""A script is planned in two phases (blender/cast.py: each line placed as soon as its end is known, the keys of
many lines made together): the plans must be those of planning each line whole, one after the other."""
from __future__ import annotations

import json

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from addon.blender import cast, line, mapping, staging  # noqa: E402
from conftest import channel_names, make_test_face  # noqa: E402

TEXTS = ["mama memukul bebek di kebun", "apa kabar?", "saya makan nasi", "ibu pergi ke pasar pagi-pagi",
         "buku baru itu mahal", "kami minum kopi", "tolong buka pintunya", "selamat pagi, Pak!", "ya", "tidak"]


def _plans(monkeypatch, whole: bool, every: int):
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_test_face("CastFace", keys=channel_names())
    rows = line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))
    items = [(line.LineRequest(f"l{i}", t, start_frame=None, strength=i % 3 != 0), obj, rows)
             for i, t in enumerate(TEXTS * 3)]
    items[4][0].start_frame = 30          # starts inside line l3: a warning
    monkeypatch.setattr(staging, "FINISH_EVERY", every)
    if whole:
        monkeypatch.setattr(staging, "has_edits", lambda obj, lid: True)   # every line planned whole
    return cast.plan_cast(items, 24.0, 1)


@pytest.mark.parametrize("every", [1, 4, 128])
def test_two_phase_planning_gives_the_plans_of_whole_lines(monkeypatch, every):
    whole = _plans(monkeypatch, True, every)
    staged = _plans(monkeypatch, False, every)
    assert len(whole) == len(staged) == 30
    for (_, _, a, ca), (_, _, b, cb) in zip(whole, staged):
        assert a.request.start_frame == b.request.start_frame
        assert json.dumps(a.animation, sort_keys=True) == json.dumps(b.animation, sort_keys=True)
        assert a.warnings == b.warnings
        assert ca.keys() == cb.keys()
        for k in ca:
            assert np.array_equal(ca[k][0], cb[k][0]) and np.array_equal(ca[k][1], cb[k][1])
    assert any("starts before" in w for w in staged[4][2].warnings)


def test_one_face_planned_in_two_phases_gives_the_plans_of_whole_lines(monkeypatch):
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_test_face("CastFace", keys=channel_names())
    rows = line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))
    monkeypatch.setattr(staging, "FINISH_EVERY", 3)

    def reqs():
        out = [line.LineRequest(f"s{i}", t, start_frame=None, strength=i % 2 == 0) for i, t in enumerate(TEXTS * 2)]
        out[6].start_frame, out[7].blend = 20, "REPLACE"   # an explicit start inside earlier lines: warnings
        return out
    whole = line.plan_lines(reqs(), 24.0, obj, rows, 1, staged=False)
    staged = line.plan_lines(reqs(), 24.0, obj, rows, 1)
    assert len(whole) == len(staged) == 20
    for (a, ca), (b, cb) in zip(whole, staged):
        assert a.request.start_frame == b.request.start_frame
        assert json.dumps(a.animation, sort_keys=True) == json.dumps(b.animation, sort_keys=True)
        assert a.warnings == b.warnings
        for k in ca:
            assert np.array_equal(ca[k][0], cb[k][0]) and np.array_equal(ca[k][1], cb[k][1])
    assert any("overlaps" in w for p, _ in staged for w in p.warnings)


def test_reports_made_with_the_keys_are_the_reports_of_the_whole_plans(monkeypatch):
    from addon.core.exchange.problems import report_lines
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_test_face("CastFace", keys=channel_names())
    rows = line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))
    monkeypatch.setattr(staging, "FINISH_EVERY", 4)
    reqs = lambda: [line.LineRequest(f"s{i}", t, start_frame=None) for i, t in enumerate(TEXTS)]  # noqa: E731
    whole = line.plan_lines(reqs(), 24.0, obj, rows, 1, staged=False)
    slim = line.plan_lines(reqs(), 24.0, obj, rows, 1, slim=True, report=True)
    for (a, _), (b, _) in zip(whole, slim):
        assert b.report == report_lines(a.analysis, a.animation) and b.report
        assert "channels" not in b.animation and b.animation["fps"] == a.animation["fps"]
