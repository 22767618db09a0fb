"""The fast lip-sync report (issue 9.11: all channels sampled in one pass, holds on Python floats, flat channels
skipped) gives exactly the dict of the report before the speed work (tests/core/report_reference.py): every key,
every value, the same types (round() of a numpy float rounds differently) and the same float bits."""
from __future__ import annotations

import copy
import importlib.util

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from addon.core.analyze import analyze
from addon.core.coart import animate, report as coart_report, strength
from addon.core.coart.curve import evaluate, evaluate_frames, evaluate_many
from addon.core.coart.report import report_many as coart_report_many, sample
from addon.core.coart.report_curves import holds_many
from addon.core.errors import LafalInputError
from addon.core.phonemes import Viseme
from addon.core.exchange import problems
from addon.core.life import add_life
from tests.core import report_reference as ref
from tests.helpers import ROOT

_spec = importlib.util.spec_from_file_location("script_lines", ROOT / "benchmarks" / "script_lines.py")
script_lines = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(script_lines)


def _both(animation, analysis=None):
    got = coart_report(copy.deepcopy(animation), copy.deepcopy(analysis))
    ref.assert_exact(got, ref.report(animation, analysis))
    return got


LINES = script_lines.distinct_lines(120)
CONTROLS = [{}, {"intensity": 0.5}, {"intensity": 1.7, "smoothing": 0.0}, {"anticipation": 0.0, "min_hold": 0.0},
            {"min_hold": 0.3, "style": "clear"}, {"jaw": 0.2, "lips": 2.0, "smoothing": 1.0}]
FPS = [24, 25, 30, 12, 60, 23.976]


@pytest.mark.parametrize("k", range(len(LINES)))
def test_report_of_distinct_lines_is_exactly_the_reference(k):
    a = analyze(LINES[k])
    fps, ctl = FPS[k % len(FPS)], CONTROLS[(k // 2) % len(CONTROLS)]
    start = (1, 100, -37, 0)[k % 4]
    an = animate(a, fps=fps, start_frame=start, frames="none", **ctl)
    _both(an, a)
    _same_holds(an)
    _both(an)                                    # without the analysis: the animation's own phonemes and pauses
    if k % 10 == 0:
        _both(animate(a, fps=fps, start_frame=start, **ctl), a)     # with the per-frame weights
    if k % 6 == 0:
        _both(strength.animate_with(a, fps=fps, start_frame=start, frames="none", **ctl), a)
    if k % 15 == 0:   # with the life channels (head, eyes ...): not sampled, but in the frame range and keys
        _both(add_life(copy.deepcopy(an), a, seed=k), a)


def test_report_of_long_lines_with_pauses_is_exactly_the_reference():
    text = ". ".join(script_lines.SENTENCES[:6]) + ", lalu... " + " ".join(LINES[:12])
    a = analyze(text)
    for fps in (24, 30):
        an = animate(a, fps=fps, frames="none")
        rep = _both(an, a)
        assert rep["phonemes"] > 100 and rep["long_pauses"] + rep["short_pauses"] > 0
        _both(an)


def _chan(pairs):
    return [[float(f), float(v)] for f, v in pairs]


def _hand(channels, **extra):
    an = {"fps": 24, "start_frame": 1, "channels": channels, "phonemes": [], "controls": {}}
    an.update(extra)
    return an


def test_degenerate_animations_give_exactly_the_reference():
    a = analyze("bapak memukul fafa")
    base = animate(a, fps=24, frames="none")
    names = list(base["channels"])
    one = copy.deepcopy(base)                      # one key per channel
    for n in names:
        one["channels"][n] = one["channels"][n][:1]
    _both(one, a)
    _both(one)
    flat = copy.deepcopy(base)                     # flat channels (a constant, zeros, -0.0)
    for i, n in enumerate(names):
        v = (0.0, -0.0, 0.3, 1.0)[i % 4]
        flat["channels"][n] = _chan([(1, v), (9, v), (30, v)])
    _both(flat, a)
    _both(flat)
    few = copy.deepcopy(base)                      # some channels missing, one unknown channel kept
    for n in names[::3]:
        del few["channels"][n]
    few["channels"]["head_turn"] = _chan([(-5, 0.2), (80, -0.4)])
    _both(few, a)
    _both(few)
    # zig-zags: many significant extrema (flickers, short holds), sub-frame keys, negative values
    rng = np.random.default_rng(7)
    for trial in range(40):
        chans = {}
        for n in names[: 1 + trial % len(names)]:
            m = int(rng.integers(1, 30))
            x = np.cumsum(rng.uniform(0.4, 6, m)) - 3
            if trial % 2:
                x = np.round(x) + np.arange(m)
            y = rng.choice([0.0, 0.05, 0.2, 0.9, -0.1], m) if trial % 3 else rng.uniform(-0.2, 1.2, m)
            chans[n] = _chan(zip(x, y))
        an = _hand(chans, fps=float(rng.choice([24, 25, 30, 8])),
                   controls={"intensity": float(rng.choice([1.0, 0.3, 2.0, 0.0])),
                             "min_hold": float(rng.choice([1 / 12, 0.0, 0.3]))},
                   phonemes=copy.deepcopy(base["phonemes"]), pauses=copy.deepcopy(base.get("pauses", [])))
        _both(an)
        _both(an, a)


def test_huge_frame_numbers_and_odd_phonemes_give_exactly_the_reference():
    far = 1e16   # frame numbers no longer exact in float64: sampled channel by channel, as before
    an = _hand({"AU25_LipsPart": _chan([(far, 0.0), (far + 4, 0.9), (far + 8, 0.1), (far + 12, 0.7)]),
                "AU26_JawDrop": _chan([(far + 2, 0.3)])})
    _both(an)
    assert coart_report_many([an, an])[1] == ref.report(an)
    bilabial = int(Viseme.BILABIAL)
    for sym in (["p"], "zz", "p"):
        an = _hand({"AU25_LipsPart": _chan([(1, 0.0), (5, 1.0)]), "AU24_LipPressor": _chan([(1, 0.0), (5, 1.0)])},
                   phonemes=[{"symbol": sym, "viseme": bilabial, "start_frame": 1, "end_frame": 3},
                             {"symbol": "a", "viseme": 1, "start_frame": 3, "end_frame": 6}])
        try:
            want = ref.report(an)
        except Exception as e:       # the same exception, the same message
            with pytest.raises(type(e)) as got:
                coart_report(an)
            assert str(got.value) == str(e)
        else:
            ref.assert_exact(coart_report(an), want)


def test_all_channels_sampled_at_once_equal_each_curve_bit_for_bit():
    rng = np.random.default_rng(3)
    x = np.arange(-40, 140, dtype=float)
    for _ in range(300):
        curves = []
        for _ in range(int(rng.integers(1, 18))):
            n = int(rng.integers(1, 12))
            kx = np.cumsum(rng.uniform(1.0, 9, n)) + rng.uniform(-20, 20)
            if rng.random() < 0.4:     # keys on whole frames
                kx = np.round(kx)
            ky = rng.choice([0.0, -0.0, 0.5, 1.0, -0.3], n) if rng.random() < .5 else rng.uniform(-1, 1, n)
            curves.append((kx, ky))
        for mode in ("bezier", "linear"):
            want = np.stack([evaluate(kx, ky, x, mode) for kx, ky in curves])
            assert evaluate_many(curves, x, mode).tobytes() == want.tobytes()
        laid = [(kx, ky) for kx, ky in curves if len(kx) > 1]
        if laid:   # each curve at the integer frames of a range around its keys (the report's sampling)
            first = [int(np.floor(kx[0])) - int(rng.integers(0, 4)) for kx, _ in laid]
            last = [int(np.ceil(kx[-1])) + int(rng.integers(0, 4)) for kx, _ in laid]
            want = np.concatenate([evaluate(kx, ky, np.arange(f, e + 1))
                                   for (kx, ky), f, e in zip(laid, first, last)])
            got = evaluate_frames(np.concatenate([kx for kx, _ in laid]), np.concatenate([ky for _, ky in laid]),
                                  np.array([len(kx) for kx, _ in laid]), np.array(first),
                                  np.array(last) - np.array(first) + 1)
            assert got.tobytes() == want.tobytes()


def test_sample_is_exactly_the_reference_sample():
    for k in range(0, 120, 7):
        a = analyze(LINES[k])
        an = animate(a, fps=FPS[k % len(FPS)], frames="none")
        f1, v1 = sample(an)
        f0, v0 = ref.sample(an)
        assert f1.tobytes() == f0.tobytes() and f1.dtype == f0.dtype
        assert v1.tobytes() == v0.tobytes()


def test_channels_in_other_forms_give_exactly_the_reference():
    """The keys converted in one array only for lists of [frame, value] lists; other forms channel by channel."""
    a = analyze("bapak memukul fafa")
    base = animate(a, fps=24, frames="none")
    forms = [lambda kl: [tuple(p) for p in kl], lambda kl: [x for p in kl for x in p], lambda kl: np.array(kl),
             lambda kl: [[int(f), v] for f, v in kl], lambda kl: [[str(f), str(v)] for f, v in kl],
             lambda kl: [[f, bool(v)] for f, v in kl]]
    for form in forms:
        for every in (1, 2):
            an = copy.deepcopy(base)
            for n in list(an["channels"])[::every]:
                an["channels"][n] = form(an["channels"][n])
            _both(an, a)


@pytest.mark.parametrize("bad", [
    {"fps": 24, "start_frame": 1},
    {"fps": 24, "start_frame": 1, "channels": {}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0], [1, 0.5]]}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0], [2, float("nan")]]}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0]], "AU26_JawDrop": "x"}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": []}},
    {"fps": "x", "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0]]}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0], [3, 1]],
                                               "AU26_JawDrop": [[2, 0.0], [2, 1]]}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0], [3, 1]], "AU26_JawDrop": [[2, 0.0, 1]]}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0], [3, 1]], "AU26_JawDrop": [[2, "a"]]}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0], [3, 1]], "AU26_JawDrop": [[2, [1]]]}},
    {"fps": 24, "start_frame": 1, "channels": {"AU25_LipsPart": [[1, 0.0], [3, float("inf")]], "x": None}},
])
def test_bad_animations_fail_with_the_same_message(bad):
    with pytest.raises(LafalInputError) as want:
        ref.report(bad)
    with pytest.raises(LafalInputError) as got:
        coart_report(bad)
    assert str(got.value) == str(want.value)


def test_problems_check_carries_the_exact_report():
    for k in range(0, 120, 11):
        a = analyze(LINES[k])
        an = animate(a, fps=24, start_frame=50, frames="none")
        chk = problems.check(a, an)
        ref.assert_exact(chk["report"], ref.report(an, a))


def _animations():
    """Varied lines (fps, controls, start frames) and degenerate ones, with and without their analysis."""
    out = []
    for k in range(0, 120, 3):
        a = analyze(LINES[k])
        fps, ctl = FPS[k % len(FPS)], CONTROLS[(k // 2) % len(CONTROLS)]
        an = animate(a, fps=fps, start_frame=(1, 100, -37, 0)[k % 4], frames="none", **ctl)
        out.append((an, a if k % 2 else None))
    out.append((_hand({"AU25_LipsPart": _chan([(4, 0.5)]), "AU26_JawDrop": _chan([(4, 0.2)])}), None))  # 1 frame
    out.append((_hand({"AU25_LipsPart": _chan([(1, 0.0), (3, 0.9), (5, 0.0), (7, 0.8), (9, 0.1)])},
                      controls={"intensity": 0.0}), None))                        # swing 0: every wiggle counts
    one = copy.deepcopy(out[0][0])
    one["channels"] = {n: kl[:1] for n, kl in one["channels"].items()}
    out.insert(5, (one, None))
    few = copy.deepcopy(out[1][0])
    few["channels"] = dict(list(few["channels"].items())[::4])
    out.insert(9, (few, None))
    return out


def test_many_reports_at_once_are_exactly_each_reference():
    lines = _animations()
    got = coart_report_many([an for an, _ in lines], [a for _, a in lines])
    assert len(got) == len(lines)
    for rep, (an, a) in zip(got, lines):
        ref.assert_exact(rep, ref.report(an, a))
    odd = copy.deepcopy(lines[:4])            # a channel in another form: the keys line by line
    odd[2][0]["channels"]["AU26_JawDrop"] = [tuple(p) for p in odd[2][0]["channels"]["AU26_JawDrop"]]
    for rep, (an, a) in zip(coart_report_many([an for an, _ in odd], [a for _, a in odd]), odd):
        ref.assert_exact(rep, ref.report(an, a))


def test_many_reports_raise_what_the_first_bad_line_raises():
    lines = _animations()[:6]
    bad_channels = copy.deepcopy(lines[4][0])
    bad_channels["channels"]["AU25_LipsPart"] = [[1, 0.0], [1, 1.0]]
    bad_analysis = dict(lines[1][1] or analyze(LINES[3]), words="x")
    for animations, analyses in [
            ([an for an, _ in lines[:4]] + [bad_channels], [a for _, a in lines[:5]]),
            ([lines[0][0], lines[1][0], bad_channels], [None, bad_analysis, None]),
            ([lines[0][0], "x", bad_channels], [None, None, None])]:
        with pytest.raises(Exception) as want:
            for an, a in zip(animations, analyses):
                ref.report(an, a)
        with pytest.raises(Exception) as got:
            coart_report_many(animations, analyses)
        assert type(got.value) is type(want.value) and str(got.value) == str(want.value)


def test_report_lines_of_many_shots_are_each_lines_report():
    lines = [(an, a) for an, a in _animations() if a is not None][:12]
    many = problems.report_lines_many([a for _, a in lines], [an for an, _ in lines], limit=3)
    assert many == [problems.report_lines(a, an, limit=3) for an, a in lines]
    assert [c["report"] for c in problems.check_many([a for _, a in lines], [an for an, _ in lines])] == \
        [coart_report(an, a) for an, a in lines]


_NAMES = list(__import__("addon.core.coart.targets", fromlist=["channels"]).channels())
_VALUES = st.sampled_from([0.0, -0.0, 1e-4, 0.001, 0.0011, 0.05, 0.1, 0.0999, 0.1001, 0.25, 0.5, 0.9, 1.0, 1.3])


def _same_holds(an):
    """Every extremum and hold width (not only the report's shortest and flickers) is the reference's."""
    frames, V = ref.sample(an)
    swing = ref.SWING * ref._controls(an).intensity
    want = [(w, name, int(frames[k])) for j, name in enumerate(_NAMES) for w, k in ref._holds(V[:, j], swing)]
    got = holds_many([(frames, V, swing)])[0]
    assert [(type(w) is int, repr(float(w)), n, f) for w, n, f in got] == \
        [(type(w) is int, repr(float(w)), n, f) for w, n, f in want]


@st.composite
def _random_animation(draw):
    """Hand-made animations: any channels, keys on whole or fractional frames, values around the swing, the
    rest and the closure tolerances, phonemes anywhere (also outside the keys' range), marked pauses or none."""
    chans = {}
    for name in draw(st.lists(st.sampled_from(_NAMES + ["head_turn"]), min_size=1, max_size=8, unique=True)):
        steps = draw(st.lists(st.sampled_from([0.5, 1.0, 1.0, 2.0, 3.0, 7.25]), min_size=0, max_size=25))
        x0 = draw(st.sampled_from([-3.0, 0.0, 1.0, 2.5, 100.0]))
        xs = [x0 + sum(steps[:i]) for i in range(len(steps) + 1)]
        chans[name] = [[x, draw(_VALUES)] for x in xs]
    n = draw(st.integers(0, 12))
    t = draw(st.sampled_from([-2.0, 0.0, 1.0, 4.5]))
    phonemes = []
    for _ in range(n):
        d = draw(st.sampled_from([0.3, 1.0, 2.5, 4.0]))
        t += draw(st.sampled_from([0.0, 0.0, 0.5, 6.0]))
        sym, vis = draw(st.sampled_from([("p", 7), ("b", 7), ("m", 7), ("f", 8), ("v", 8), ("a", 1), ("i", 2),
                                         ("u", 3), ("s", 5), ("k", 6)]))
        phonemes.append({"symbol": sym, "viseme": vis, "start_frame": t, "end_frame": t + d})
        t += d
    an = {"fps": draw(st.sampled_from([24, 25, 30, 12, 8])), "start_frame": 1, "channels": chans,
          "phonemes": phonemes, "controls": {"intensity": draw(st.sampled_from([1.0, 0.5, 2.0, 0.0])),
                                             "min_hold": draw(st.sampled_from([1 / 12, 0.0, 0.3, 0.15]))}}
    if draw(st.booleans()):
        an["pauses"] = [{"start_frame": p["end_frame"], "end_frame": p["end_frame"] + 3, "rest": draw(st.booleans())}
                        for p in phonemes[::3]]
    return an


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_random_animation(), min_size=1, max_size=4))
def test_random_hand_made_animations_give_exactly_the_reference(animations):
    want = [ref.report(an) for an in animations]
    for an, w in zip(animations, want):
        ref.assert_exact(coart_report(an), w)
        _same_holds(an)
    for got, w in zip(coart_report_many(animations), want):
        ref.assert_exact(got, w)
