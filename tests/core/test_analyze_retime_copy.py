"""analyze.retime copies only the skeleton it rewrites (words, syllables, phonemes) instead of deep-copying the
whole analysis: the same result as from a deep copy, and the input stays untouched and unshared."""
from __future__ import annotations

import copy
import json

import pytest

from addon.core import analyze as an_mod
from addon.core.analyze import analyze, iter_phonemes, retime


def _intervals(a, stretch=1.3, offset=0.25):
    return [(p["start"] * stretch + offset, p["end"] * stretch + offset) for p in iter_phonemes(a)]


def _retime_via_deepcopy(monkeypatch, a, iv, duration):
    monkeypatch.setattr(an_mod, "_skeleton_copy", copy.deepcopy)
    try:
        return retime(a, iv, duration)
    finally:
        monkeypatch.undo()


@pytest.mark.parametrize("text", ["halo", "Apa kabar? Baik, terima kasih.", "Harganya Rp 25.000, jam 10.30.",
                                  "pulau kerbau sungai santai amboi"])
def test_retime_gives_what_it_gave_from_a_deep_copy(text, monkeypatch):
    a = analyze(text)
    a["extra"] = {"nested": [1, 2, {"x": 3}]}          # keys retime does not know travel along, copied
    before = json.dumps(a, sort_keys=True)
    iv = _intervals(a)
    got = retime(a, iv, duration=iv[-1][1] + 0.5)
    want = _retime_via_deepcopy(monkeypatch, a, iv, iv[-1][1] + 0.5)
    assert json.dumps(got, sort_keys=True) == json.dumps(want, sort_keys=True)
    assert json.dumps(a, sort_keys=True) == before       # the input is not retimed


def test_the_retimed_copy_shares_nothing_mutable_with_its_input():
    a = analyze("saya makan nasi")
    a["extra"] = {"nested": [1]}
    out = retime(a, _intervals(a))
    out["words"][0]["source"].append("changed")
    out["words"][0]["syllables"][0]["phonemes"][0]["symbol"] = "zz"
    out["extra"]["nested"].append(2)
    assert "changed" not in a["words"][0]["source"]
    assert a["words"][0]["syllables"][0]["phonemes"][0]["symbol"] != "zz"
    assert a["extra"]["nested"] == [1]
