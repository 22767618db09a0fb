"""Many lines planned in one call (coart.animate_many, strength.animate_many_with: their keys made together in
coart/manykeys.py, and with strength and no frame weights their dominance blends in coart/manyblend.py) give
exactly the dicts of one call per line, whatever path each line's keys take (short clip, long silent lead-in,
pooled), so the add-on's batch of 10,000 lines keys as the lines would one by one."""
from __future__ import annotations

import json

import numpy as np
import pytest

from addon.core import analyze, coart
from addon.core.coart import keys, manyblend, manykeys, strength
from tests.helpers import late_analysis

TEXTS = ["halo", "aku mendapat kiriman kado ulang tahun dari ibu", "bibi mama papa", "pagi, bapak! apa kabar?",
         "ayah membaca koran setiap pagi sebelum berangkat kerja", "mama memukul bebek di kebun", "ya",
         "saya makan nasi goreng di rumah makan padang", "sudah"]


def _js(docs) -> list[str]:
    return [json.dumps(d, sort_keys=True) for d in docs]


def _late(a: dict, seconds: float) -> dict:
    return late_analysis(a, seconds)


@pytest.mark.parametrize("pool", [None, 700])   # 700: batches of a line or two
@pytest.mark.parametrize("fps,frames,controls", [(24.0, "none", {}), (30.0, "weights", {"jaw": 0.7, "lips": 1.2}),
                                                  (60.0, "none", {"style": "clear", "tolerance": 0.002})])
def test_many_lines_in_one_call_equal_one_call_per_line(monkeypatch, pool, fps, frames, controls):
    if pool is not None:
        monkeypatch.setattr(manykeys, "POOL", pool)
        monkeypatch.setattr(manyblend, "PAIRS", pool)
    analyses = [analyze.analyze(t) for t in TEXTS] + [_late(analyze.analyze("saya makan"), 600.0)]
    starts = [1 + 40 * i for i in range(len(analyses))]
    one = [strength.animate_with(a, fps=fps, start_frame=s, frames=frames, **controls)
           for a, s in zip(analyses, starts)]
    assert _js(strength.animate_many_with(analyses, fps=fps, start_frames=starts, frames=frames, **controls)) \
        == _js(one)
    plain = [coart.animate(a, fps, 5, frames, **controls) for a in analyses]
    assert _js(coart.animate_many(analyses, fps, 5, frames, **controls)) == _js(plain)


def test_a_pending_line_knows_its_last_key_frame_before_its_keys():
    a = analyze.analyze(TEXTS[1])
    p = strength.begin_with(a, fps=24.0, start_frame=11, frames="none")
    last = p.last_frame
    (doc,) = coart.finish_many([p])
    assert {k[-1][0] for k in doc["channels"].values()} == {last}


def test_pooled_keys_equal_all_channel_keys_on_random_channels():
    """Channels of random lengths and shapes, per-channel tolerances, mandatory frames, flat channels, and values
    outside the shared floats (negative: plain floats, -0.0 kept) — pooled as they come."""
    rng = np.random.default_rng(11)
    jobs = []
    for trial in range(60):
        n, c = int(rng.integers(3, 200)), int(rng.choice([1, 3, 16, 16]))
        y = np.clip(np.cumsum(rng.normal(0, 0.06, (n, c)), axis=0), 0, 1.3)
        y[:, rng.random(c) < 0.3] = 0.25                    # flat channels
        if trial % 7 == 0:
            y -= 0.1                                        # below 0: rounded_floats' plain floats
        if trial % 11 == 0:
            y[0, 0] = -0.0
        mand = rng.random((n, c)) < rng.choice([0.0, 0.05, 0.3])
        tol = rng.choice([0.002, 0.005, 0.01], c) if trial % 2 else 0.005
        jobs.append((np.arange(n, dtype=float) + trial, y, mand, tol))
    want = [keys.all_channel_keys(*j) for j in jobs]
    assert repr(manykeys.many_channel_keys(jobs)) == repr(want)   # repr: -0.0 is not 0.0


def test_keys_outside_the_shared_floats_keep_each_channels_own_rounding():
    """A block (or a pool of lines) with some values below 0 (life's head rotations): each channel's key values are
    rounded_floats of its own kept values, as when the channels were written one by one — np.round's floats for a
    channel with a value outside the table (a -0.0 stays), the table's for the others (a -0.0 there is 0.0)."""
    rng = np.random.default_rng(5)
    jobs = []
    for trial in range(8):
        n, c = 40 + 7 * trial, 16
        y = np.clip(np.cumsum(rng.normal(0, 0.06, (n, c)), axis=0), 0, 1.3)
        y[:3, 0] = -0.0                                   # in the table: -0.0 comes out as 0.0
        y[:, 1] -= 0.2 if trial % 2 else 0.0              # below 0 on one channel of every other line
        y[:4, 1] = -0.0                                   # ... and -0.0 there stays -0.0 when the row is off
        jobs.append((np.arange(n, dtype=float), y, np.zeros((n, c), bool), 0.005))
    for got_all in ([keys.all_channel_keys(*j) for j in jobs], manykeys.many_channel_keys(jobs)):
        for (frames, y, _, _), got in zip(jobs, got_all):
            for j, kl in enumerate(got):
                idx = np.searchsorted(frames, [f for f, _ in kl])
                kept = np.round(y[:, j], keys.DECIMALS)[idx]
                want = keys.rounded_floats(kept, keys.DECIMALS, 2 * 10 ** keys.DECIMALS)
                assert repr([v for _, v in kl]) == repr(want)


@pytest.mark.parametrize("frames", ["none", "weights"])
def test_pending_lines_finish_the_same_after_a_pickle(frames):
    """The add-on finishes pending lines in a worker process (blender/staging.py): a pickled Pending (its deferred
    passes too, frames="none") finishes to the same dict."""
    import pickle
    analyses = [analyze.analyze(t) for t in TEXTS[:5]]
    want = [strength.animate_with(a, fps=24.0, start_frame=3, frames=frames) for a in analyses]
    pend = [strength.begin_with(a, fps=24.0, start_frame=3, frames=frames) for a in analyses]
    got = coart.finish_many(pickle.loads(pickle.dumps(pend, protocol=pickle.HIGHEST_PROTOCOL)))
    assert _js(got) == _js(want)
