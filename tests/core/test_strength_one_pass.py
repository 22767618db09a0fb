"""Strength from the voice in one animation (coart.strength.animate_with) gives exactly what animate + apply gave:
the add-on has strength on by default, and planning each line twice was half of its core time."""
import json

import pytest

from addon.core import analyze, coart
from addon.core.coart import strength

CASES = ["ayah membaca koran setiap pagi sebelum berangkat kerja", "halo", "pagi, bapak! apa kabar?",
         "mama memukul bebek di kebun"]


@pytest.mark.parametrize("text", CASES)
@pytest.mark.parametrize("fps,frames,controls", [(24.0, "none", {}), (23.976, "weights", {}),
                                                  (30.0, "none", {"jaw": 0.7, "lips": 1.2, "smoothing": 0.8}),
                                                  (60.0, "weights", {"style": "clear"})])
def test_one_pass_strength_equals_animate_then_apply(text, fps, frames, controls):
    a = analyze.analyze(text)
    two = strength.apply(coart.animate(a, fps=fps, start_frame=7, frames=frames, **controls), a)
    one = strength.animate_with(a, fps=fps, start_frame=7, frames=frames, **controls)
    assert json.dumps(one, sort_keys=True) == json.dumps(two, sort_keys=True)
    assert one["strength"]["source"] == "text"


def test_one_pass_strength_changes_the_mouth():
    a = analyze.analyze(CASES[0])
    plain = coart.animate(a, fps=24.0, start_frame=1, frames="none")
    strong = strength.animate_with(a, fps=24.0, start_frame=1, frames="none")
    assert strong["channels"] != plain["channels"] and "strength" not in plain
