"""Runs of many lines are packed into pages (blender/pages.py, issue 9.11): the face must move exactly as with a
track per line, and every later change to one line (regenerate, clear, shrink the script, a failed run, Esc)
must work on packed lines as on lines of their own."""
from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from addon.blender import keys, pages  # noqa: E402
from conftest import channel_names, make_test_face  # noqa: E402

LIFE_KEYS = ["AU45_Blink", "AU1_InnerBrowRaiser", "AU2_OuterBrowRaiser", "AU4_BrowLowerer"]
TEXTS = ["mama memukul bebek", "apa kabar", "saya makan nasi di rumah", "ibu pergi ke pasar", "buku baru",
         "kami minum kopi pagi ini", "tolong buka pintu", "selamat pagi"]


@pytest.fixture
def ui():
    import addon
    bpy.ops.wm.read_homefile(use_empty=True)
    addon.register()
    yield
    addon.unregister()


@pytest.fixture
def packed(monkeypatch):
    monkeypatch.setattr(pages, "PACK_FROM", 2)
    monkeypatch.setattr(pages, "PAGE_LINES", 3)


def _face():
    return make_test_face("PageFace", keys=channel_names() + LIFE_KEYS)


def _generate(obj, texts):
    s = bpy.context.scene.lafal
    s.guide_voice = False
    txt = bpy.data.texts.get("script") or bpy.data.texts.new("script")
    txt.from_string("\n".join(texts) + "\n")
    s.text_source, s.text_block, s.line_id, s.target = "TEXT", txt, "sc", obj
    assert bpy.ops.lafal.generate() == {"FINISHED"}


def _values(obj, frames=None):
    sc = bpy.context.scene
    frames = frames or range(sc.frame_start, sc.frame_end + 1)
    out = []
    for f in frames:
        sc.frame_set(f)
        out.append([kb.value for kb in obj.data.shape_keys.key_blocks[1:]])   # not the basis
    return np.array(out)


def _pages(obj):
    return [t for t in obj.data.shape_keys.animation_data.nla_tracks if pages.is_page(t)]


def _unpacked_values(ui_texts):
    obj = _face()
    _generate(obj, ui_texts)
    assert not _pages(obj)
    return _values(obj)


def test_packed_lines_play_exactly_as_lines_on_their_own_tracks(ui, monkeypatch):
    alone = _unpacked_values(TEXTS)
    n_alone = len(bpy.data.objects["PageFace"].data.shape_keys.animation_data.nla_tracks)
    bpy.ops.wm.read_homefile(use_empty=True)
    monkeypatch.setattr(pages, "PACK_FROM", 2)
    monkeypatch.setattr(pages, "PAGE_LINES", 3)
    obj = _face()
    _generate(obj, TEXTS)
    key = obj.data.shape_keys
    assert len(_pages(obj)) == 3                       # 8 lines, 3 to a page
    assert len(key.animation_data.nla_tracks) < n_alone
    assert sorted(keys.line_ids(key)) == sorted(f"sc.{i + 1}" for i in range(len(TEXTS)))
    got = _values(obj)
    assert got.shape == alone.shape
    assert np.abs(got - alone).max() < 1e-5            # every frame, every shape key (mouth, blinks, brows)
    assert got.max() > 0.3                              # the face does move


def test_a_page_keeps_each_line_end_key_flat_like_an_end_key(ui, packed):
    obj = _face()
    _generate(obj, TEXTS[:4])
    act = _pages(obj)[0].strips[0].action
    rows = pages.lines(act)
    fc = next(f for f in act.layers[0].strips[0].channelbags[0].fcurves if "AU26" in f.data_path) \
        if hasattr(act, "layers") and len(act.layers) else act.fcurves[0]
    xs = [k.co[0] for k in fc.keyframe_points]
    for lid, first, last, *_ in rows:
        assert first - 1 in xs and last + 1 in xs       # the 0 keys around the line
        k = fc.keyframe_points[xs.index(first)]
        assert k.handle_right_type == "FREE" and abs(k.handle_right[1] - k.co[1]) < 1e-6


def test_regenerating_a_packed_script_replaces_its_pages(ui, packed):
    obj = _face()
    _generate(obj, TEXTS)
    before = _values(obj)
    tracks = len(obj.data.shape_keys.animation_data.nla_tracks)
    _generate(obj, TEXTS)
    key = obj.data.shape_keys
    assert len(key.animation_data.nla_tracks) == tracks
    assert len(keys.line_ids(key)) == len(TEXTS) == len(set(keys.line_ids(key)))
    assert not any("parked" in t.name for t in key.animation_data.nla_tracks)
    assert np.abs(_values(obj) - before).max() < 1e-6


def test_a_changed_line_of_a_packed_script_is_rewritten_and_the_rest_stay(ui, packed, monkeypatch):
    obj = _face()
    _generate(obj, TEXTS)
    changed = list(TEXTS)
    changed[4] = "bola merah"
    _generate(obj, changed)
    key = obj.data.shape_keys
    assert sorted(keys.line_ids(key)) == sorted(f"sc.{i + 1}" for i in range(len(TEXTS)))
    got = _values(obj)
    bpy.ops.wm.read_homefile(use_empty=True)
    monkeypatch.setattr(pages, "PACK_FROM", 10 ** 9)
    alone = _unpacked_values(changed)
    assert got.shape == alone.shape and np.abs(got - alone).max() < 1e-5


def test_one_packed_line_written_alone_unpacks_its_page(ui, packed):
    obj = _face()
    _generate(obj, TEXTS[:3])
    key = obj.data.shape_keys
    lo, hi = keys.line_frame_range(key, "sc.2")
    frames = list(range(1, int(hi) + 40))
    before = _values(obj, frames)
    keys.write_line(key, "sc.2", {"AU26_JawDrop": (np.array([lo, lo + 5.0, hi]), np.array([0.0, 0.9, 0.0]))})
    assert not _pages(obj)                              # the page's lines are on tracks of their own now
    assert sorted(keys.line_ids(key)) == ["sc.1", "sc.2", "sc.3"]
    after = _values(obj, frames)
    outside = [i for i, f in enumerate(frames) if not lo - 1 <= f <= hi + 1]
    assert np.abs(after[outside] - before[outside]).max() < 1e-5
    jaw = [kb.name for kb in key.key_blocks[1:]].index("AU26_JawDrop")
    assert abs(after[frames.index(int(lo) + 5), jaw] - 0.9) < 1e-4


def test_clearing_one_packed_line_leaves_the_others(ui, packed):
    obj = _face()
    _generate(obj, TEXTS[:3])
    key = obj.data.shape_keys
    lo, hi = keys.line_frame_range(key, "sc.2")
    before = _values(obj)
    assert bpy.ops.lafal.clear(line_id="sc.2") == {"FINISHED"}
    assert sorted(keys.line_ids(key)) == ["sc.1", "sc.3"]
    after = _values(obj)
    inside = slice(int(lo) - bpy.context.scene.frame_start, int(hi) - bpy.context.scene.frame_start + 1)
    assert np.abs(after[inside]).max() < 1e-6           # the cleared line's frames are at rest
    rest = np.ones(len(after), bool)
    rest[inside] = False
    assert np.abs(after[rest] - before[rest]).max() < 1e-5


def test_a_shrunk_packed_script_loses_its_stale_lines(ui, packed):
    obj = _face()
    _generate(obj, TEXTS)
    _generate(obj, TEXTS[:2])
    assert sorted(keys.line_ids(obj.data.shape_keys)) == ["sc.1", "sc.2"]


def test_clear_all_removes_pages(ui, packed):
    obj = _face()
    _generate(obj, TEXTS)
    assert bpy.ops.lafal.clear(all_lines=True) == {"FINISHED"}
    key = obj.data.shape_keys
    assert not keys.line_ids(key) and not (key.animation_data and len(key.animation_data.nla_tracks))
    assert not [a for a in bpy.data.actions if a.get(keys.LINE_PROP) == pages.PAGE_MARK]


def test_a_failed_rerun_of_a_packed_script_brings_the_pages_back(ui, packed, monkeypatch):
    from addon.blender import line
    obj = _face()
    _generate(obj, TEXTS)
    before = _values(obj)
    names = sorted(t.name for t in obj.data.shape_keys.animation_data.nla_tracks)
    real, calls = line._write, []

    def failing(*a, **k):
        calls.append(1)
        if len(calls) == 5:
            raise RuntimeError("disk full")
        return real(*a, **k)
    monkeypatch.setattr(line, "_write", failing)
    s = bpy.context.scene.lafal
    bpy.data.texts["script"].from_string("\n".join(reversed(TEXTS)) + "\n")
    with pytest.raises(RuntimeError, match="nothing was kept"):
        bpy.ops.lafal.generate()
    key = obj.data.shape_keys
    assert sorted(t.name for t in key.animation_data.nla_tracks) == names
    assert sorted(keys.line_ids(key)) == sorted(f"sc.{i + 1}" for i in range(len(TEXTS)))
    assert np.abs(_values(obj) - before).max() < 1e-6
    assert s.text_block is not None


def test_keeping_part_of_a_stopped_run_splits_the_parked_pages(ui, packed):
    from addon.ui.job import GenerateJob
    from addon.blender import line, scene as scene_mod
    obj = _face()
    _generate(obj, TEXTS[:6])
    from addon.blender import mapping
    rows = line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))
    reqs = [(line.LineRequest(f"sc.{i + 1}", t, start_frame=None), obj, rows) for i, t in enumerate(TEXTS[:6])]
    job = GenerateJob(bpy.context.scene, reqs, scene_mod.fps(bpy.context.scene), 1)
    job.step(n=2)
    job.cancel(keep=True)
    key = obj.data.shape_keys
    ids = keys.line_ids(key)
    assert sorted(ids) == sorted(f"sc.{i + 1}" for i in range(6)) and len(ids) == len(set(ids))
    assert not any(t.mute for t in key.animation_data.nla_tracks)


def _bundled(monkeypatch=None):
    from pathlib import Path
    bpy.ops.wm.open_mainfile(filepath=str(Path(__file__).resolve().parents[2] / "assets" / "face.blend"))
    return next(o for o in bpy.data.objects if o.type == "MESH" and o.data.shape_keys
                and len(o.data.shape_keys.key_blocks) > 10)


def _head_values(rig, frames):
    sc = bpy.context.scene
    out = []
    for f in frames:
        sc.frame_set(f)
        out.append([float(rig[c]) for c in ("Head_Pitch", "Head_Yaw", "Head_Roll")])
    return np.array(out)


def test_head_motion_of_packed_lines_plays_as_on_its_own_tracks(ui, monkeypatch):
    from addon.blender import life
    obj = _bundled()
    _generate(obj, TEXTS)
    rig = life.head_control(obj)[0]
    frames = list(range(bpy.context.scene.frame_start, bpy.context.scene.frame_end + 1))
    alone, n_alone = _head_values(rig, frames), len(rig.animation_data.nla_tracks)
    face_alone = _values(obj, frames)
    monkeypatch.setattr(pages, "PACK_FROM", 2)
    monkeypatch.setattr(pages, "PAGE_LINES", 3)
    obj = _bundled()
    _generate(obj, TEXTS)
    rig = life.head_control(obj)[0]
    assert len(rig.animation_data.nla_tracks) < n_alone
    assert sorted(life.line_ids(rig)) == sorted(f"sc.{i + 1}" for i in range(len(TEXTS)))
    got = _head_values(rig, frames)
    assert np.abs(got).max() > 1e-3                      # the head does move
    assert np.abs(got - alone).max() < 1e-5
    assert np.abs(_values(obj, frames) - face_alone).max() < 1e-5
    _generate(obj, TEXTS[:2] + ["bola merah"] + TEXTS[3:])   # a changed line: its head page is split
    assert sorted(life.line_ids(rig)) == sorted(f"sc.{i + 1}" for i in range(len(TEXTS)))
    assert bpy.ops.lafal.clear(all_lines=True) == {"FINISHED"}
    assert not life.line_ids(rig) and not len(rig.animation_data.nla_tracks)


def test_a_run_with_worker_processes_writes_the_same_keys(ui, packed, monkeypatch):
    from addon.ui import job
    monkeypatch.setattr(job, "WORKERS_FROM", 2)
    texts = TEXTS * 3
    monkeypatch.setenv("LAFAL_WORKERS", "0")
    obj = _face()
    _generate(obj, texts)
    here = _values(obj)
    bpy.ops.wm.read_homefile(use_empty=True)
    monkeypatch.setenv("LAFAL_WORKERS", "2")
    started = []
    real = job.workers.Pool.start
    monkeypatch.setattr(job.workers.Pool, "start", classmethod(lambda cls, n=None: started.append(real(n)) or started[-1]))
    obj = _face()
    _generate(obj, texts)
    assert started and started[0] is not None       # the workers did run
    assert np.abs(_values(obj) - here).max() == 0.0


def test_a_bad_line_among_many_fails_the_same_with_worker_processes(ui, monkeypatch):
    from addon.ui import job
    monkeypatch.setattr(job, "WORKERS_FROM", 2)
    texts = TEXTS * 2 + ["?!"] + TEXTS
    said = []
    for n in ("0", "2"):
        monkeypatch.setenv("LAFAL_WORKERS", n)
        bpy.ops.wm.read_homefile(use_empty=True)
        obj = _face()
        with pytest.raises(RuntimeError) as err:
            _generate(obj, texts)
        said.append(str(err.value))
        assert not keys.line_ids(obj.data.shape_keys)          # nothing was written
    assert said[0] == said[1] and "punctuation" in said[0]
