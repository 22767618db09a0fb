"""The short-clip key path (coart/smallkeys.py, plain Python floats) keeps exactly the keys of the numpy path
(keys.simplify_all), so a dialogue line's keys do not depend on which path its length picked."""
from __future__ import annotations

import numpy as np
import pytest

from addon.core.analyze import analyze
from addon.core.coart import keys, make_controls, run_passes
from addon.core.coart.smallkeys import simplify_channel


def _random_channel(rng, kind: int, n: int) -> np.ndarray:
    if kind == 0:
        y = rng.random(n)
    elif kind == 1:                     # smooth
        y = np.convolve(rng.random(n + 6), np.ones(7) / 7, "valid")
    elif kind == 2:                     # flat runs (holds)
        y = np.repeat(rng.random(n // 3 + 1), 3)[:n]
    else:                               # a random walk clipped to [0, 1] (long flat stretches at 0 and 1)
        y = np.clip(np.cumsum(rng.normal(0, 0.05, n)), 0, 1)
    return np.round(y * rng.choice([1.0, 0.3, 1.4]), keys.DECIMALS)


def test_python_path_keeps_the_same_keys_as_numpy_on_random_channels():
    rng = np.random.default_rng(7)
    for trial in range(600):
        n = int(rng.integers(3, 90))
        y = _random_channel(rng, trial % 4, n)
        mand = rng.random(n) < rng.choice([0.0, 0.1, 0.5])
        tol = float(rng.choice([0.002, 0.005, 0.01, 0.05]))
        want = np.flatnonzero(keys.simplify_all(y[None], mand[None], tol)[0]).tolist()
        assert simplify_channel(y.tolist(), mand.tolist(), tol) == want, (trial, y.tolist(), mand.tolist(), tol)


@pytest.mark.parametrize("text", ["halo", "aku mendapat kiriman kado ulang tahun dari ibu", "bibi mama papa"])
@pytest.mark.parametrize("fps", [24, 60])
def test_all_channel_keys_are_the_same_on_either_path(monkeypatch, text, fps):
    c = make_controls(tolerance=0.005) if fps == 60 else make_controls()
    r = run_passes(analyze(text), float(fps), 1, c, keep_blended=False)
    args = (r["frames"], r["values"], r["mandatory"], c.tolerance)
    monkeypatch.setattr(keys, "SMALL", 0)
    numpy_path = keys.all_channel_keys(*args)
    monkeypatch.setattr(keys, "SMALL", 10 ** 9)
    python_path = keys.all_channel_keys(*args)
    assert python_path == numpy_path
    assert [type(v) for ch in python_path for k in ch for v in k] == [float] * (2 * sum(map(len, python_path)))


def test_the_few_sample_rounds_in_python_keep_the_same_keys(monkeypatch):
    rng = np.random.default_rng(11)
    for trial in range(120):
        c, n = int(rng.integers(1, 17)), int(rng.integers(3, 120))
        y = np.stack([_random_channel(rng, (trial + k) % 4, n) for k in range(c)])
        mand = rng.random((c, n)) < 0.1
        tol = float(rng.choice([0.002, 0.01, 0.05]))
        monkeypatch.setattr(keys, "FEW", -1)
        want = keys.simplify_all(y, mand, tol)
        monkeypatch.setattr(keys, "FEW", 10 ** 9)
        assert (keys.simplify_all(y, mand, tol) == want).all(), trial


def test_a_single_channel_with_values_outside_the_table_keeps_the_same_keys_on_either_path(monkeypatch):
    # life's head channels are single channels that go below 0: the short path must give rounded_floats' floats
    rng = np.random.default_rng(5)
    for trial in range(40):
        n = int(rng.integers(3, 700))
        y = np.cumsum(rng.normal(0, 0.05, n)) * rng.choice([1.0, -1.0, 3.0])
        mand = rng.random(n) < 0.05
        args = (np.arange(n) + 1, y[:, None], mand[:, None], 0.01)
        monkeypatch.setattr(keys, "SMALL", 0)
        monkeypatch.setattr(keys, "SMALL_ONE", 0)
        numpy_path = keys.all_channel_keys(*args)
        monkeypatch.setattr(keys, "SMALL_ONE", 10 ** 9)
        assert repr(keys.all_channel_keys(*args)) == repr(numpy_path), trial   # repr: -0.0 is not 0.0


def test_the_error_pass_in_blocks_keeps_the_same_keys(monkeypatch):
    rng = np.random.default_rng(9)
    y = np.stack([_random_channel(rng, k % 4, 400) for k in range(6)])
    mand = rng.random(y.shape) < 0.05
    want = keys.simplify_all(y, mand, 0.005)
    monkeypatch.setattr(keys, "EBLOCK", 37)
    assert (keys.simplify_all(y, mand, 0.005) == want).all()
