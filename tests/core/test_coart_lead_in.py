"""A line that starts late in its sound (a long silent lead-in) is animated without computing the lead-in frame by
frame (coart/leadin.py for the per-frame passes, keys._lead_in for the keys): the same output as computing it.
Speed: benchmarks/bench_plan.py ("lead-in" rows)."""
from __future__ import annotations

import copy
import io

import numpy as np
import pytest

from addon.core import coart
from addon.core.analyze import analyze
from addon.core.coart import keys, leadin, make_controls, run_passes
from addon.core.commands import json_line, write_json_line
from addon.core.commands.animate import lazy_channels

CONTROLS = [{}, {"style": "clear"}, {"smoothing": 0.9, "anticipation": 0.08, "min_hold": 0.12},
            {"smoothing": 0.1, "intensity": 0.7, "jaw": 1.4, "lips": 0.6, "min_hold": 0.0, "tolerance": 0.005}]
TEXTS = ["saya makan", "bapak pergi ke pasar", "mama", "pulau kerbau, foto video", "Tunggu... Apa? Ya!"]


def shifted(analysis: dict, seconds: float) -> dict:
    """The analysis with every start/end (and the duration) moved ``seconds`` later."""
    out = copy.deepcopy(analysis)

    def walk(o):
        if isinstance(o, dict):
            for k, v in o.items():
                if k in ("start", "end") and isinstance(v, (int, float)) and not isinstance(v, bool):
                    o[k] = v + seconds
                else:
                    walk(v)
        elif isinstance(o, list):
            for v in o:
                walk(v)
    walk(out)
    if isinstance(out.get("duration"), (int, float)):
        out["duration"] += seconds
    return out


@pytest.fixture
def computed_in_full(monkeypatch):
    """Switch both shortcuts off: the lead-in computed frame by frame, as before."""
    def off():
        monkeypatch.setattr(leadin, "MIN_GAP", 10 ** 12)
        monkeypatch.setattr(keys, "LEAD_IN", 10 ** 12)
    return off


@pytest.mark.parametrize("fps", [23.976, 24, 60])
@pytest.mark.parametrize("controls", CONTROLS)
def test_passes_skipping_the_lead_in_give_the_whole_clips_arrays(fps, controls):
    c = make_controls(**controls)
    for text in TEXTS:
        a = shifted(analyze(text), 200.0)
        whole = run_passes(a, fps, 1, c, keep_blended=True)     # keep_blended: always the whole clip
        skip = run_passes(a, fps, 1, c, keep_blended=False)
        assert leadin.gap(skip["plan"], skip["context"], c, 8) is not None
        for k in ("values", "class_weights", "mandatory"):
            assert np.array_equal(whole[k], skip[k]), (text, k)
        assert whole["closure_frames"] == skip["closure_frames"]


@pytest.mark.parametrize("fps", [23.976, 25, 60])
@pytest.mark.parametrize("controls", CONTROLS)
def test_keys_leaving_the_lead_in_out_are_the_keys_of_every_frame(fps, controls, monkeypatch):
    c = make_controls(**controls)
    for text in TEXTS:
        for lead in (30.0, 333.3):
            r = run_passes(shifted(analyze(text), lead), fps, 1, c, keep_blended=True)
            got = keys.all_channel_keys(r["frames"], r["values"], r["mandatory"], c.tolerance)
            assert keys._lead_in(r["frames"], r["values"], r["mandatory"])[3] is not None
            monkeypatch.setattr(keys, "LEAD_IN", 10 ** 12)
            assert got == keys.all_channel_keys(r["frames"], r["values"], r["mandatory"], c.tolerance), (text, lead)
            monkeypatch.undo()


@pytest.mark.parametrize("frames", ["weights", "none"])
def test_animation_of_a_late_line_is_the_one_computed_frame_by_frame(frames, computed_in_full):
    a = shifted(analyze("saya makan nasi, bapak pergi"), 500.0)
    fast = json_line(coart.animate(a, fps=30, frames=frames), compact=True) + "\n"
    out = io.StringIO()
    write_json_line(out, lazy_channels(coart.animation_parts(a, fps=30, frames=frames, chunk_frames=1000)))
    streamed = out.getvalue()
    computed_in_full()
    want = json_line(coart.animate(a, fps=30, frames=frames), compact=True) + "\n"
    assert fast == want
    assert streamed == want


def test_a_line_keys_the_same_whatever_its_lead_in():
    """Shifted by 40 s or by 400 s (whole frames at 25 fps): the same keys, moved, after the first frame's."""
    base = analyze("bapak makan mangga")
    near = coart.animate(shifted(base, 40.0), fps=25, frames="none")
    far = coart.animate(shifted(base, 400.0), fps=25, frames="none")
    for ch, k_near in near["channels"].items():
        k_far = far["channels"][ch]
        assert k_far[0] == k_near[0]
        assert k_far[1:] == [[f + 9000.0, v] for f, v in k_near[1:]], ch
