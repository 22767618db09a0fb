"""life() simplifies its seven channels in one keys.all_channel_keys call with a tolerance per channel: the same
keys as simplifying each channel on its own with its tolerance (what it did before); and the head's smoothing filter
in Python floats gives the numpy loop's floats."""
from __future__ import annotations

import numpy as np
import pytest

from addon.core import life as lifemod
from addon.core.analyze import analyze
from addon.core.coart import keys

LINES = ["halo", "saya makan", "Apa kabar? Baik, terima kasih.", "aku mendapat kiriman kado ulang tahun dari ibu",
         " ".join(["saya makan nasi goreng di rumah makan padang"] * 5)]


def _one_channel_at_a_time(monkeypatch, analysis, **kw):
    """life() with keys.all_channel_keys answering each channel of a call by a call of its own."""
    real = keys.all_channel_keys
    calls = []

    def split(frames, values, mandatory, tolerance):
        tol = np.broadcast_to(np.asarray(tolerance, float), (values.shape[1],))
        calls.append(values.shape[1])
        return [real(frames, values[:, j:j + 1], mandatory[:, j:j + 1], float(tol[j]))[0]
                for j in range(values.shape[1])]
    monkeypatch.setattr(keys, "all_channel_keys", split)
    try:
        return lifemod.life(analysis, **kw), calls
    finally:
        monkeypatch.setattr(keys, "all_channel_keys", real)


@pytest.mark.parametrize("fps", [23.976, 24, 30, 60])
@pytest.mark.parametrize("seed", [0, 7, 123])
def test_life_keys_in_one_call_are_those_of_one_call_per_channel(fps, seed, monkeypatch):
    for text in LINES:
        a = analyze(text)
        together = lifemod.life(a, fps=fps, seed=seed)
        apart, calls = _one_channel_at_a_time(monkeypatch, a, fps=fps, seed=seed)
        assert calls == [len(lifemod.LIFE_CHANNELS)]      # one call, all channels
        assert together == apart, (text, fps, seed)


def test_each_life_channel_keeps_its_own_tolerance():
    """The head rotations (0.002 rad) get more keys than they would at the brows' 0.01."""
    a = analyze(" ".join(["saya makan nasi goreng di rumah makan padang"] * 3))
    out = lifemod.life(a, fps=24, seed=3)
    fr = np.arange(out["channels"]["Head_Yaw"][0][0], out["channels"]["Head_Yaw"][-1][0] + 1)
    got = len(out["channels"]["Head_Yaw"])
    # the same curve evaluated through its own keys at 0.01 would need fewer keys
    y = keys.evaluate(*np.array(out["channels"]["Head_Yaw"]).T, fr, "linear")
    coarse = keys.all_channel_keys(fr, np.round(y, 4)[:, None], np.zeros((len(fr), 1), bool), 0.01)[0]
    assert len(coarse) < got


def test_head_smoothing_in_python_floats_is_the_numpy_scalar_loop_bit_for_bit():
    from addon.core.life import head
    rng = np.random.default_rng(0)
    for n in (1, 2, 7, 300):
        for scale in (1e-3, 1.0, 1e3):
            x = rng.normal(size=n) * scale
            dt, tau = float(rng.uniform(0.001, 0.05)), float(rng.uniform(0.0, 1.0))
            a = 1.0 - np.exp(-dt / max(tau, 1e-6))
            assert np.array_equal(head.smooth(x, dt, tau), head._smooth_array(x.copy(), a))
