"""life_many (issue 9.11): many lines at once give exactly the dicts of life() line by line; ``channels`` leaves
out channels without changing the others; the pieces computed for many lines at once (the head filter as numpy
columns, the text contour as array operations) give the floats of the one-at-a-time loops bit for bit."""
from __future__ import annotations

import json

import numpy as np
import pytest

from addon.core import life as lifemod
from addon.core.analyze import analyze
from addon.core.errors import LafalInputError
from addon.core.life import head, phrasing, prosody

# several lines of the same length (pooled into one key simplification), a question, a negation, a long line
LINES = ["halo", "saya", "kamu", "saya makan", "kamu minum", "Apa kabar? Baik, terima kasih.",
         "Saya tidak mau pergi!", "aku mendapat kiriman kado ulang tahun dari ibu",
         " ".join(["saya makan nasi goreng di rumah makan padang"] * 6)]   # 370 frames: not pooled (keys.LEAD_IN)


@pytest.fixture(scope="module")
def analyses():
    return [analyze(t) for t in LINES]


def _json(d):
    return json.dumps(d, sort_keys=True)


@pytest.mark.parametrize("fps", [24.0, 25, 30.0])
def test_life_many_gives_the_dicts_of_life_line_by_line(analyses, fps):
    starts = [1 + 97 * i for i in range(len(analyses))]
    seeds = [i % 4 for i in range(len(analyses))]
    many = lifemod.life_many(analyses, fps=fps, start_frames=np.array(starts), seeds=seeds)
    one = [lifemod.life(a, fps=fps, start_frame=s, seed=d) for a, s, d in zip(analyses, starts, seeds)]
    assert [_json(d) for d in many] == [_json(d) for d in one]


def test_life_many_in_chunks_of_lines_is_the_same(analyses, monkeypatch):
    whole = lifemod.life_many(analyses, fps=24.0, start_frames=7, seeds=1)
    monkeypatch.setattr(lifemod, "CHUNK", 2)
    assert [_json(d) for d in lifemod.life_many(analyses, fps=24.0, start_frames=7, seeds=1)] == \
        [_json(d) for d in whole]


def test_life_many_with_one_value_for_all_lines_and_frames_before_zero(analyses):
    many = lifemod.life_many(analyses * 2, fps=24.0, start_frames=-40, seeds=3)
    one = [lifemod.life(a, fps=24.0, start_frame=-40, seed=3) for a in analyses * 2]
    assert [_json(d) for d in many] == [_json(d) for d in one]


@pytest.mark.parametrize("keep", [lifemod.LIFE_CHANNELS[:4], lifemod.HEAD_CHANNELS, ("AU45_Blink",), ("Head_Yaw",),
                                  ()])
def test_leaving_out_channels_changes_nothing_else(analyses, keep):
    full = lifemod.life_many(analyses, fps=24.0, start_frames=1, seeds=5)
    part = lifemod.life_many(analyses, fps=24.0, start_frames=1, seeds=5, channels=keep)
    alone = lifemod.life(analyses[5], fps=24.0, start_frame=1, seed=5, channels=keep)
    for f, p in zip(full, part):
        assert list(p["channels"]) == list(keep)
        assert p["channels"] == {k: f["channels"][k] for k in keep}
        assert {k: v for k, v in p.items() if k != "channels"} == {k: v for k, v in f.items() if k != "channels"}
    assert _json(alone) == _json(part[5])


def test_life_many_refuses_unknown_channels_and_mismatched_lists(analyses):
    with pytest.raises(LafalInputError, match="Head_Tilt"):
        lifemod.life_many(analyses, channels=["Head_Tilt"])
    with pytest.raises(LafalInputError, match="3 seeds for 9 lines"):
        lifemod.life_many(analyses, seeds=[0, 1, 2])
    with pytest.raises(LafalInputError, match="seed"):
        lifemod.life_many(analyses, seeds=[0] * 8 + [-1])
    assert lifemod.life_many([]) == []


def test_life_many_of_a_voice_line_is_life_of_it(tmp_path, analyses):
    from addon.core import audio
    voiced = audio.speak(analyze("Apa kabar? Saya baik."), tmp_path / "g.wav")
    many = lifemod.life_many([voiced, analyses[1], voiced], fps=24.0, start_frames=[1, 50, 100], seeds=2)
    assert many[0]["source"] == "voice"
    one = [lifemod.life(a, fps=24.0, start_frame=s, seed=2) for a, s in zip([voiced, analyses[1], voiced],
                                                                             [1, 50, 100])]
    assert [_json(d) for d in many] == [_json(d) for d in one]


def _odd_series():
    rng = np.random.default_rng(4)
    xs = [rng.normal(size=n) * s for n in (0, 1, 2, 3, 17, 300) for s in (1e-3, 1.0, 1e4)]
    xs += [np.array([np.nan, 1.0, np.inf, -np.inf, 0.0, -0.0, 5.0]), (rng.normal(size=9)).astype(np.float32)]
    alphas = [head._alpha(float(rng.uniform(0.001, 0.05)), float(rng.uniform(0.0, 1.0))) for _ in xs]
    return xs, alphas


def _same(a, b):
    return a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))


@pytest.mark.parametrize("many,cells", [(1, 1 << 19), (10 ** 6, 1 << 19), (1, 40)])
def test_head_filter_of_many_series_is_the_numpy_scalar_loop_bit_for_bit(monkeypatch, many, cells):
    """As numpy columns (MANY=1), in Python floats (MANY huge) and in small batches of columns (CELLS=40), every
    series as head._smooth_array gives it."""
    monkeypatch.setattr(head, "MANY", many)
    monkeypatch.setattr(head, "CELLS", cells)
    xs, alphas = _odd_series()
    got = head.smooth_many(xs, alphas)
    for x, a, y in zip(xs, alphas, got):
        ref = head._smooth_array(x.copy(), a) if len(x) else x
        assert _same(ref, y), (len(x), x.dtype)


def test_head_curves_of_many_lines_are_those_of_one_line_at_a_time(analyses, monkeypatch):
    items = []
    for k, a in enumerate(analyses):
        syls = phrasing.syllables(a)
        pro = prosody.from_syllables(syls, a["duration"])
        items.append((pro, np.arange(int(a["duration"] * 30) + 2) / 30.0, k))
    monkeypatch.setattr(head, "MANY", 1)      # the columns even for few series
    many = head.curves_many([(p, t, np.random.default_rng(k)) for p, t, k in items])
    monkeypatch.setattr(head, "MANY", 10 ** 6)
    for (p, t, k), m in zip(items, many):
        one = head.curves(p, t, np.random.default_rng(k))
        assert one.keys() == m.keys() and all(_same(one[c], m[c]) for c in one)


def test_text_contour_at_once_is_the_syllable_loop(analyses, monkeypatch):
    syls = [phrasing.syllables(a) for a in analyses]
    # odd syllables too: overlapping ranges and phrases out of order take the loop, with the same result
    odd = [phrasing.Syl(**{**vars(s), "start": s.start + 0.03 * (i % 3), "phrase": (i * 7) % 3})
           for i, s in enumerate(syls[-1])]
    fast = [prosody.from_syllables(s, a["duration"]) for s, a in zip(syls + [odd], analyses + [analyses[-1]])]
    monkeypatch.setattr(prosody, "_contour_at_once", lambda *a: False)
    slow = [prosody.from_syllables(s, a["duration"]) for s, a in zip(syls + [odd], analyses + [analyses[-1]])]
    for f, s in zip(fast, slow):
        assert all(_same(getattr(f, k), getattr(s, k)) for k in ("times", "f0", "energy_db"))


def test_fast_median_and_z_scores_are_numpys_floats():
    """prosody.median_finite is np.median and head._z uses np.mean/np.std's floats (odd and even counts)."""
    rng = np.random.default_rng(11)
    for n in list(range(1, 40)) + [255, 256, 1001]:
        for scale in (1e-4, 1.0, 1e5):
            x = rng.normal(size=n) * scale + (150.0 if n % 3 else 0.0)
            if n % 4 == 0:
                x = np.round(x, 1)                  # ties
            med = prosody.median_finite(x)
            assert med == np.median(x) and type(med) is type(np.median(x))
            mask = rng.random(n) < 0.7
            ref = np.zeros_like(x) if mask.sum() < 2 else \
                (x - np.mean(x[mask])) / (np.std(x[mask]) if np.std(x[mask]) > 1e-6 else 1.0)
            assert _same(head._z(x, mask), ref)


def test_a_shared_seed_sequence_draws_what_default_rng_draws():
    for seed in (0, 1, 7, 2 ** 40, 2 ** 130):
        for _ in range(2):                      # the cached SeedSequence, a second time
            g = np.random.Generator(np.random.PCG64(lifemod._seed_sequence(seed)))
            assert np.array_equal(g.uniform(size=6), np.random.default_rng(seed).uniform(size=6))


def test_a_short_line_alone_in_its_length_is_pooled_through_copies_with_the_same_keys(monkeypatch):
    from addon.core.coart import manykeys
    lines = [analyze(t) for t in ("halo", "saya makan", "aku")]
    seen = []
    real = manykeys.many_channel_keys

    def spy(jobs):
        seen.extend(job[1].shape[1] for job in jobs)
        return real(jobs)
    monkeypatch.setattr(manykeys, "many_channel_keys", spy)
    many = lifemod.life_many(lines, fps=24.0, start_frames=[1, 40, 90], seeds=4)
    assert any(c > len(lifemod.LIFE_CHANNELS) for c in seen)          # channels copied to pass keys.SMALL
    one = [lifemod.life(a, fps=24.0, start_frame=s, seed=4) for a, s in zip(lines, [1, 40, 90])]
    assert [_json(d) for d in many] == [_json(d) for d in one]
