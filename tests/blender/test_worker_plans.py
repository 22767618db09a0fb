"""Lines planned whole in worker processes (blender/jobs.py, staging.Ahead) are the plans of planning each line
here, one after the other: start frames, animation, curves, warnings, report, life and stored-timings JSON; the
batch with workers prints and writes what it does without them."""
from __future__ import annotations

import json

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from addon.blender import line, mapping, packing, staging, timings_store  # noqa: E402
from addon.core import workers  # noqa: E402
from addon.core.exchange.problems import report_lines  # noqa: E402
from conftest import channel_names, make_test_face  # noqa: E402

TEXTS = ["mama memukul bebek di kebun", "apa kabar?", "saya makan nasi", "ibu pergi ke pasar pagi-pagi",
         "buku baru itu mahal", "kami minum kopi", "tolong buka pintunya", "selamat pagi, Pak!", "ya", "tidak"]
LIFE = ["AU45_Blink", "AU1_InnerBrowRaiser", "AU2_OuterBrowRaiser", "AU4_BrowLowerer"]


@pytest.fixture(scope="module")
def pool():
    p = workers.Pool.start(2)
    if p is None:
        pytest.skip("no worker process could be started here")
    with p:
        yield p


def _face():
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_test_face("WorkFace", keys=channel_names() + LIFE)
    return obj, line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))


def _reqs():
    reqs = [line.LineRequest(f"w{i}", t, start_frame=None, strength=i % 3 != 0,
                             controls={"intensity": 0.8} if i % 4 == 1 else {}) for i, t in enumerate(TEXTS * 3)]
    reqs[5].start_frame = 40   # starts inside an earlier line: a warning
    return reqs


def test_lines_made_in_workers_are_the_lines_made_here(pool, monkeypatch):
    monkeypatch.setattr(staging, "ANALYSE_EVERY", 7)   # chunks that do not divide the script
    obj, rows = _face()
    here = line.plan_lines(_reqs(), 24.0, obj, rows, 1, staged=False)
    obj, rows = _face()
    there = line.plan_lines(_reqs(), 24.0, obj, rows, 1, pool=pool, report=True)
    assert len(here) == len(there) == 30
    lives = packing._lives([(obj, rows, p, c) for p, c in here], list(range(30)))
    for k, ((a, ca), (b, cb)) in enumerate(zip(here, there)):
        assert a.request.start_frame == b.request.start_frame
        assert json.dumps(a.animation, sort_keys=True) == json.dumps(b.animation, sort_keys=True)
        assert a.analysis == b.analysis and a.warnings == b.warnings and a.info == b.info
        assert sorted(ca) == sorted(cb)
        for name in ca:
            assert np.array_equal(ca[name][0], cb[name][0]) and np.array_equal(ca[name][1], cb[name][1])
        assert b.report == report_lines(a.analysis, a.animation)
        assert json.dumps(b.life, sort_keys=True) == json.dumps(lives[k], sort_keys=True)
        assert b.analysis_json == timings_store.dumps({"base": a.analysis})[len('{\n"base":'):-3]
    assert any("overlaps line" in w for w in there[5][0].warnings)


def test_plans_given_in_parts_are_the_plans_given_at_once(pool):
    obj, rows = _face()
    whole = line.stage_lines(_reqs(), 24.0, obj, rows, 1, pool=pool).done()
    obj, rows = _face()
    stage = line.stage_lines(_reqs(), 24.0, obj, rows, 1, pool=pool)
    parts = stage.done(4) + stage.done(17) + stage.done(17) + stage.done()
    assert [p.request.line_id for _, _, p, _ in parts] == [p.request.line_id for _, _, p, _ in whole]
    for (_, _, a, _), (_, _, b, _) in zip(whole, parts):
        assert json.dumps(a.animation, sort_keys=True) == json.dumps(b.animation, sort_keys=True)


def test_a_bad_line_fails_where_it_would_fail_here(pool):
    obj, rows = _face()
    reqs = _reqs()[:8] + [line.LineRequest("bad", "?!", start_frame=None)] + _reqs()[:3]
    with pytest.raises(Exception) as here:
        line.plan_lines([line.LineRequest(r.line_id, r.text, start_frame=None) for r in reqs], 24.0, obj, rows, 1,
                        staged=False)
    with pytest.raises(Exception) as there:
        line.stage_lines(reqs, 24.0, obj, rows, 1, pool=pool)
    assert type(here.value) is type(there.value) and str(here.value) == str(there.value)


def test_the_batch_with_workers_prints_and_writes_what_it_does_without(tmp_path, monkeypatch, capsys):
    from addon import batch
    shots = tmp_path / "shots.tsv"
    shots.write_text("id\ttext\n" + "".join(f"s{i}\t{t}\n" for i, t in enumerate(TEXTS * 2)), encoding="utf-8")
    monkeypatch.setattr(batch, "WORKERS_FROM", 2)
    monkeypatch.setattr(packing, "WRITE_EVERY", 6)
    started, real = [], workers.Pool.start
    monkeypatch.setattr(workers.Pool, "start", classmethod(lambda cls, n=None: started.append(real(n)) or started[-1]))
    said, values = [], []
    for n in ("0", "2"):
        monkeypatch.setenv("LAFAL_WORKERS", n)
        out = tmp_path / n / "out.blend"
        assert batch.main(["--shots", str(shots), "--out", str(out)]) == 0
        said.append(capsys.readouterr().out.replace(str(out), "OUT"))
        bpy.ops.wm.open_mainfile(filepath=str(out))
        obj = bpy.data.objects["LafalFace"]
        frames = range(bpy.context.scene.frame_start, bpy.context.scene.frame_end + 1)
        kbs = obj.data.shape_keys.key_blocks
        got = []
        for f in frames:
            bpy.context.scene.frame_set(f)
            got.append([kb.value for kb in kbs])
        values.append(np.array(got))
    assert started[0] is None and started[1] is not None   # the second run had workers
    assert said[0] == said[1] and "report s19" in said[0]
    assert values[0].shape == values[1].shape and np.abs(values[0] - values[1]).max() == 0.0


def _cast_values(n_workers, monkeypatch):
    monkeypatch.setenv("LAFAL_WORKERS", n_workers)
    bpy.ops.wm.read_homefile(use_empty=True)
    faces = [make_test_face(name, keys=channel_names() + LIFE) for name in ("Siti", "Budi")]
    s = bpy.context.scene.lafal
    s.guide_voice = False
    txt = bpy.data.texts.new("script")
    txt.from_string("".join(f"{('Siti', 'Budi')[i % 3 == 0]}: {t}\n" for i, t in enumerate(TEXTS * 4)))
    s.text_source, s.text_block, s.line_id, s.target = "TEXT", txt, "sc", faces[0]
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    sc = bpy.context.scene
    out = []
    for f in range(sc.frame_start, sc.frame_end + 1):
        sc.frame_set(f)
        out.append([kb.value for o in faces for kb in o.data.shape_keys.key_blocks[1:]])
    return np.array(out), [sorted(line.keys.line_ids(o.data.shape_keys)) for o in faces]


def test_a_cast_written_in_parts_with_workers_is_the_cast_written_without(ui_registered, monkeypatch):
    from addon.ui import job
    monkeypatch.setattr(job, "WORKERS_FROM", 2)
    monkeypatch.setattr(job, "SUB", 7)                 # parts of 7 lines, each placed while the last is written
    monkeypatch.setattr(staging, "ANALYSE_EVERY", 5)   # chunks that straddle the parts
    monkeypatch.setattr(packing.pages, "PACK_FROM", 2)
    monkeypatch.setattr(packing.pages, "PAGE_LINES", 3)
    placed, real = [], job.cast.place_cast
    monkeypatch.setattr(job.cast, "place_cast", lambda *a, **k: placed.append(k.get("pool", a[4] if len(a) > 4 else None)) or real(*a, **k))
    here, ids_here = _cast_values("0", monkeypatch)
    assert placed and all(p is None for p in placed)   # no workers
    placed.clear()
    there, ids_there = _cast_values("2", monkeypatch)
    assert len(placed) == 6 and all(p is not None for p in placed)   # 40 lines: 6 parts, 5 placed ahead
    assert ids_here == ids_there and len(ids_here[0]) + len(ids_here[1]) == 40
    assert here.shape == there.shape and np.abs(here - there).max() == 0.0


def test_lines_planned_here_among_lines_made_in_workers(pool, monkeypatch):
    """Lines with stored edits are planned whole here: a whole chunk of them, and some inside other chunks."""
    monkeypatch.setattr(staging, "ANALYSE_EVERY", 7)
    here_ids = {f"w{i}" for i in list(range(7, 14)) + [2, 20]}
    obj, rows = _face()
    want = line.plan_lines(_reqs(), 24.0, obj, rows, 1, staged=False)
    monkeypatch.setattr(staging, "has_edits", lambda o, lid: lid in here_ids)
    obj, rows = _face()
    got = line.plan_lines(_reqs(), 24.0, obj, rows, 1, pool=pool)
    assert [p.request.start_frame for p, _ in got] == [p.request.start_frame for p, _ in want]
    for (a, _), (b, _) in zip(want, got):
        assert json.dumps(a.animation, sort_keys=True) == json.dumps(b.animation, sort_keys=True)
    assert pool.result(pool.submit("core.workers:ping")) is True   # the pool goes on


def test_a_user_lexicon_reads_the_same_in_the_workers(pool, tmp_path):
    from pathlib import Path
    lex = str(Path(__file__).resolve().parents[2] / "examples" / "lexicon.tsv")
    reqs = lambda: [line.LineRequest(f"x{i}", t, start_frame=None, lexicon=lex if i % 2 else "")  # noqa: E731
                    for i, t in enumerate(["teras rumah", "apel merah", "mereka senang"] * 8)]
    obj, rows = _face()
    here = line.plan_lines(reqs(), 24.0, obj, rows, 1, staged=False)
    obj, rows = _face()
    there = line.plan_lines(reqs(), 24.0, obj, rows, 1, pool=pool)
    assert [json.dumps(p.analysis, sort_keys=True) for p, _ in here] == \
        [json.dumps(p.analysis, sort_keys=True) for p, _ in there]
    assert here[0][0].analysis != here[3][0].analysis   # "teras rumah" with and without the lexicon differ
    bad = tmp_path / "bad.tsv"
    bad.write_text("word\trespelling\nbebek\tb?b?k?\n", encoding="utf-8")
    said = []
    for kw in ({"staged": False}, {"pool": pool}):
        obj, rows = _face()
        with pytest.raises(Exception) as err:
            line.plan_lines([line.LineRequest("b1", "bebek", start_frame=None, lexicon=str(bad))], 24.0, obj, rows,
                            1, **kw)
        said.append((type(err.value), str(err.value)))
    assert said[0] == said[1]


def test_the_workers_never_import_bpy(pool):
    """Blender's own Python cannot import bpy outside Blender: a worker that did would fail there (the venv's bpy
    module would hide it here)."""
    obj, rows = _face()
    line.plan_lines(_reqs()[:10], 24.0, obj, rows, 1, pool=pool, report=True)
    assert not any(pool.result(pool.submit("core.workers:loaded", "bpy", after=j))
                   for j in [pool.submit("core.workers:pid") for _ in pool.procs])
