"""coart/contacts.py works on Python numbers for a dialogue line's few dozen phonemes (contacts.SMALL) and on numpy
arrays beyond: both give the same arrays (values and dtypes) — closure and contact frames, vowel frames, the
limits a vowel span may grow to, the ranges — on random sound intervals and on real lines."""
from __future__ import annotations

import numpy as np
import pytest

from addon.core import analyze
from addon.core.coart import constraints, contacts, hold, make_controls, timings


def _same(a, b):
    for x, y in zip(a, b, strict=True):
        x, y = np.asarray(x), np.asarray(y)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()


def _all(sounds, window):
    cf = contacts.contact_frames(sounds, window)
    vf = contacts.vowel_frames(sounds, cf)
    lim = contacts.span_limits(vf.first, vf.last, vf.ids, sounds.constrained, cf.first, cf.last)
    return [*cf[:3], *vf, *lim, *contacts.ranges(cf.first, cf.last), *contacts.ranges(vf.first, vf.last)]


def _random_sounds(rng, n):
    symbols = list(rng.choice(["a", "i", "u", "e", "o", "au", "b", "m", "p", "f", "v", "t", "s", "k", "n", "l"], n))
    d = rng.choice([0.02, 0.04, 0.06, 0.09, 0.13, 0.2], n) * rng.uniform(0.5, 1.5, n)
    t = np.concatenate([[0.0], np.cumsum(d)]) + rng.uniform(0, 0.3)
    t[1:] += np.where(rng.random(n) < 0.1, rng.uniform(0, 0.5, n), 0).cumsum()   # some pauses
    fps = rng.choice([24.0, 25.0, 30.0, 60.0])
    start = int(rng.integers(-20, 200))
    vis = [int(v) for v in (0 if s in "aiueo" or s == "au" else 3 if s in "bmp" else 4 if s in "fv" else 7
                            for s in symbols)]
    return contacts.SoundSpans.of(symbols, vis, start + t[:-1] * fps, start + t[1:] * fps, {3, 4})


@pytest.mark.parametrize("seed", range(40))
def test_python_and_numpy_spans_are_the_same_arrays(seed, monkeypatch):
    rng = np.random.default_rng(seed)
    sounds = _random_sounds(rng, int(rng.integers(0, 60)))
    for window in (1, 2, 3, 5):
        small = _all(sounds, window)
        monkeypatch.setattr(contacts, "SMALL", -1)
        big = _all(sounds, window)
        monkeypatch.setattr(contacts, "SMALL", 64)
        _same(small, big)


@pytest.mark.parametrize("text", ["mama memukul bebek di kebun", "bibi, papa! ambil mbak", "ya", "fifa vivi afwan",
                                  "saya makan nasi goreng di rumah makan padang"])
def test_real_lines_give_the_same_spans_and_constraints(text, monkeypatch):
    a = analyze.analyze(text)
    timed = timings.read(a)
    c = make_controls()
    sounds = contacts.SoundSpans.of([p.symbol for p in timed], [p.viseme for p in timed],
                                    np.array([1 + 24 * p.start for p in timed]), np.array([1 + 24 * p.end for p in timed]),
                                    constraints.constrained_classes())
    small = _all(sounds, hold.frames_for(c.effective_min_hold, 24))
    monkeypatch.setattr(contacts, "SMALL", -1)
    _same(small, _all(sounds, hold.frames_for(c.effective_min_hold, 24)))


@pytest.mark.parametrize("fps,controls", [(24.0, {}), (60.0, {"min_hold": 0.15}), (30.0, {"min_hold": 0.0})])
def test_constraints_on_python_numbers_equal_those_on_arrays(fps, controls, monkeypatch):
    from addon.core.coart import animation, dominance
    c = make_controls(**controls)
    scaled = animation._target_of(c)
    for text in ["mama memukul bebek di kebun", "bibi, papa! ambil mbak", "fifa vivi afwan", "halo", "au"]:
        timed, plan, ctx = animation._front(analyze.analyze(text), fps, 3, c)
        runs = []
        for small in (64, -1):
            monkeypatch.setattr(contacts, "SMALL", small)
            v, w = dominance.blend(plan.segments, ctx=ctx, controls=c, target_of=scaled)
            r = constraints.apply(v, w, ctx=ctx, timed=timed, plan=plan, controls=c, target_of=scaled)
            runs.append((v.tobytes(), w.tobytes(), r.mandatory.tobytes(), r.closure_frames))
        assert runs[0] == runs[1]


@pytest.mark.parametrize("fps,controls", [(24.0, {}), (60.0, {"min_hold": 0.15}), (25.0, {"anticipation": 0.0})])
def test_a_lines_spans_on_python_numbers_equal_the_constraints_own(fps, controls):
    """linespans.line_spans (what constraints.apply_many reads of a short line) == contact_frames +
    contact_pulls + vowel_rows on numpy arrays."""
    from addon.core.coart import animation, linespans, openings
    c = make_controls(**controls)
    scaled = animation._target_of(c)
    w = hold.frames_for(c.effective_min_hold, fps)
    texts = ["mama memukul bebek di kebun", "bibi, papa! ambil mbak", "fifa vivi afwan", "halo", "au", "pagi, bapak!",
             "saya makan nasi goreng di rumah makan padang", "ibu membeli mangga dan pepaya"]
    for i, text in enumerate(texts):
        timed, _, ctx = animation._front(analyze.analyze(text), fps, -5 + 9 * i, c)
        pulls, frames, rows = linespans.line_spans(timed, ctx, w, scaled)
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(contacts, "SMALL", -1)
            sounds = contacts.SoundSpans.of([p.symbol for p in timed], [p.viseme for p in timed],
                                            ctx.frame_of(np.array([p.start for p in timed])),
                                            ctx.frame_of(np.array([p.end for p in timed])),
                                            constraints.constrained_classes())
            closures = contacts.contact_frames(sounds, w)
            want_pulls, want_frames = constraints.contact_pulls(closures, timed, ctx=ctx, target_of=scaled)
            want_rows = openings.vowel_rows(ctx=ctx, sounds=sounds, closures=closures,
                                            vowels=contacts.vowel_frames(sounds, closures), window=w,
                                            target_of=scaled)
        assert frames == want_frames
        assert [(p.viseme, p.rules) for p in pulls] == [(p.viseme, p.rules) for p in want_pulls]
        for p, q in zip(pulls, want_pulls):
            _same([p.rows, p.goal], [q.rows, q.goal])
        assert (rows is None) == (want_rows is None)
        if rows is not None:
            _same(rows, want_rows)
