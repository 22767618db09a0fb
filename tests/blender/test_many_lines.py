"""Many lines on one face (issue 9.11): the per-line lookups (track indexes, records) find the right tracks whatever
the ids or the user did to the tracks, and Clear All removes everything of every line and nothing of the user's."""
from __future__ import annotations

import pytest

bpy = pytest.importorskip("bpy")

import numpy as np  # noqa: E402

from addon.blender import captions, keys, life, line, mapping, sound  # noqa: E402

LIFE_KEYS = ["AU45_Blink", "AU1_InnerBrowRaiser", "AU2_OuterBrowRaiser", "AU4_BrowLowerer"]


@pytest.fixture
def face():
    from conftest import channel_names, make_test_face
    return make_test_face("Face", keys=channel_names() + LIFE_KEYS)


@pytest.fixture
def wav(tmp_path):
    import soundfile as sf
    path = tmp_path / "take.wav"
    sf.write(str(path), np.zeros(24000, dtype=np.float32), 24000)
    return str(path)


def _rows(obj):
    return line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys(), mapping.AUTO))


def _write(obj, lid, text="pasar itu ramai", start=1, sound_path="", **kw):
    kw.setdefault("life", True)
    p = line.plan(line.LineRequest(lid, text, start_frame=start, **kw), 24.0)
    p.sound_path = sound_path
    return line.write(bpy.context.scene, obj, p, _rows(obj))


def _mouth(obj, lid):
    ad = obj.data.shape_keys.animation_data
    return [t for t in ad.nla_tracks if len(t.strips) and t.strips[0].action.get(keys.LINE_PROP) == lid]


def _life(obj, lid):
    ad = obj.data.shape_keys.animation_data
    return [t for t in ad.nla_tracks if len(t.strips) and t.strips[0].action.get(life.LIFE_PROP_ACTION) == lid]


@pytest.mark.parametrize("lid", ["rest", "Lafal life: rest", "Lafal: rest"])
def test_a_line_named_like_a_rest_track_is_replaced_not_duplicated_on_regenerate(face, lid):
    for text in ("pasar itu ramai", "ibu membaca koran", "bibi sedang mencuci"):
        _write(face, lid, text)
    assert len(_mouth(face, lid)) == 1 and len(_life(face, lid)) == 1
    assert len(_mouth(face, "")) == 1 and len(_life(face, "")) == 1      # the two rest tracks, once each
    assert keys.line_ids(face.data.shape_keys) == [lid]
    assert life.line_ids(face.data.shape_keys) == [lid]
    _write(face, "other", start=200)
    assert line.clear(bpy.context.scene, face, lid) == 1
    assert not _mouth(face, lid) and not _life(face, lid)
    assert len(_mouth(face, "")) == 1 and len(_life(face, "")) == 1      # "other" still needs them


def test_two_long_ids_cut_alike_keep_a_track_each(face):
    a, b = "x" * 70 + "a", "x" * 70 + "b"
    for _ in range(2):
        _write(face, a)
        _write(face, b, start=100)
    assert sorted(keys.line_ids(face.data.shape_keys)) == [a, b]
    assert sorted(life.line_ids(face.data.shape_keys)) == [a, b]
    assert line.clear(bpy.context.scene, face, a) == 1
    assert keys.line_ids(face.data.shape_keys) == [b] and life.line_ids(face.data.shape_keys) == [b]


def test_a_renamed_lafal_track_is_found_and_replaced_on_regenerate(face):
    _write(face, "L1")
    _write(face, "L2", start=100)
    _mouth(face, "L1")[0].name = "my take"
    _life(face, "L1")[0].name = "my blinks"
    _write(face, "L1", "ibu membaca koran")
    names = [t.name for t in face.data.shape_keys.animation_data.nla_tracks]
    assert "my take" not in names and "my blinks" not in names
    assert len(_mouth(face, "L1")) == 1 and len(_life(face, "L1")) == 1
    assert keys.line_action(face.data.shape_keys, "L1") == _mouth(face, "L1")[0].strips[0].action
    _mouth(face, "L2")[0].name = "second"
    assert line.clear(bpy.context.scene, face, "L2") == 1 and not _mouth(face, "L2") and not _life(face, "L2")


def test_a_track_the_user_deleted_or_another_module_retagged_does_not_confuse_the_index(face):
    key = face.data.shape_keys
    _write(face, "L1")
    _write(face, "L2", start=100)
    ad = key.animation_data
    ad.nla_tracks.remove(_mouth(face, "L1")[0])                   # the user deletes a track in the NLA editor
    _write(face, "L1", "ibu membaca koran")
    assert len(_mouth(face, "L1")) == 1
    t = _mouth(face, "L2")[0]                                      # retagged and renamed, as a parked line is
    t.strips[0].action[keys.LINE_PROP] = "parked L2"
    t.name = "parked"
    keys.forget_index(key)
    _write(face, "L2", start=100)
    assert len(_mouth(face, "L2")) == 1 and len(_mouth(face, "parked L2")) == 1
    t.strips[0].action[keys.LINE_PROP] = "L3"                      # ... and tagged back under another id
    t.name = "Lafal: L3"
    keys.forget_index(key)
    _write(face, "L3", start=300)
    assert len(_mouth(face, "L3")) == 1


def test_the_next_line_goes_above_the_topmost_line_track_also_when_life_tracks_lie_above(face):
    for i in range(4):
        _write(face, f"L{i}", start=1 + 60 * i)
    names = [t.name for t in face.data.shape_keys.animation_data.nla_tracks]
    lines = [n for n in names if n.startswith("Lafal: L")]
    assert lines == [f"Lafal: L{i}" for i in range(4)]
    assert names.index("Lafal: L3") < names.index("Lafal life: L0")   # life tracks stay above the mouth lines
    line.clear(bpy.context.scene, face, "L0")                          # the tracks below the top move down
    _write(face, "L4", start=400)
    _write(face, "L2", start=121)                                      # regenerated: goes on top too
    names = [t.name for t in face.data.shape_keys.animation_data.nla_tracks]
    assert [n for n in names if n.startswith("Lafal: L")] == ["Lafal: L1", "Lafal: L3", "Lafal: L4", "Lafal: L2"]
    assert names.index("Lafal: L2") < names.index("Lafal life: L1")


def test_line_and_life_curves_are_written_without_auto_smoothing(face):
    from addon.blender import compat
    _write(face, "L1")
    acts = [t.strips[0].action for t in face.data.shape_keys.animation_data.nla_tracks]
    curves = [fc for a in acts for fc in compat.action_fcurves(a)]
    assert len(acts) == 4 and len(curves) > 20
    assert {fc.auto_smoothing for fc in curves} == {"NONE"}
    assert {k.interpolation for fc in curves for k in fc.keyframe_points} == {"BEZIER"}
    assert {k.handle_left_type for fc in curves for k in fc.keyframe_points} == {"AUTO_CLAMPED"}


def _user_things(scene, obj, wav):
    key = obj.data.shape_keys
    act = bpy.data.actions.new("my smile")
    from addon.blender import compat
    act2, slot = compat.new_action_for(key, "my smile keys")
    keys.fill_fcurve(compat.fcurve_collection(act2, slot), keys.data_path("AU12_LipCornerPuller"),
                     np.array([1.0, 20.0]), np.array([0.0, 0.8]))
    ad = key.animation_data or key.animation_data_create()
    track = ad.nla_tracks.new()
    track.name = "my layer"
    strip = track.strips.new("my layer", 1, act2)
    compat.assign_strip_slot(strip, slot)
    se = scene.sequence_editor_create()
    compat.strips(se).new_sound("my music", wav, 5, 1)
    scene.timeline_markers.new("my marker", frame=7)
    return act


def test_clear_all_removes_every_thing_of_every_line_and_nothing_of_the_users(face, wav):
    scene = bpy.context.scene
    ids = [f"sc.{i}" for i in range(6)] + ["rest"]
    for i, lid in enumerate(ids):
        _write(face, lid, ["pasar itu ramai", "ibu membaca koran"][i % 2], start=1 + 80 * i, sound_path=wav,
               markers="words", captions=True)
    user_act = _user_things(scene, face, wav)
    key = face.data.shape_keys
    assert len(keys.line_ids(key)) == len(ids) and len(life.line_ids(key)) == len(ids)
    vid = captions.video_scene(scene, create=False)
    assert any(s.get(captions.KIND_PROP) for s in compat_strips(vid))
    assert line.clear(scene, face, None) == len(ids)
    tracks = [t.name for t in key.animation_data.nla_tracks]
    assert tracks == ["my layer"]                                  # no line, life or rest track left
    lafal_acts = [a.name for a in bpy.data.actions
                  if a.get(keys.LINE_PROP) is not None or a.get(life.LIFE_PROP_ACTION) is not None]
    assert lafal_acts == []
    assert user_act.name in bpy.data.actions and "my smile keys" in bpy.data.actions
    assert [m.name for m in scene.timeline_markers] == ["my marker"]
    assert [s.name for s in compat_strips(scene)] == ["my music"]
    assert not [s for s in compat_strips(vid) if s.get(captions.KIND_PROP)]
    assert not any(lid for lid in (key.get("lafal_markers") or {}))
    rec = scene.get(sound.RECORD)
    assert not [k for k in (rec or {}) if k != "complete"]       # no stale strip record
    _write(face, "sc.1", start=1, markers="words", captions=True)   # and a line written again is whole
    assert len(_mouth(face, "sc.1")) == 1 and len(_life(face, "sc.1")) == 1 and len(_mouth(face, "")) == 1


def test_clear_lines_removes_only_those_lines(face, wav):
    scene = bpy.context.scene
    for i in range(4):
        _write(face, f"L{i}", start=1 + 80 * i, sound_path=wav, markers="words", captions=True)
    assert line.clear_lines(scene, face, ["L1", "L3"]) == 2
    key = face.data.shape_keys
    assert sorted(keys.line_ids(key)) == ["L0", "L2"] and sorted(life.line_ids(key)) == ["L0", "L2"]
    assert sorted(s.get(keys.LINE_PROP) for s in compat_strips(scene)) == ["L0", "L2"]
    vid = captions.video_scene(scene, create=False)
    assert {s.get(keys.LINE_PROP) for s in compat_strips(vid) if s.get(captions.KIND_PROP)} == {"L0", "L2"}
    assert all(m.name.split("/", 1)[1].startswith(("L0:", "L2:")) for m in scene.timeline_markers)
    assert sorted(key["lafal_markers"].keys()) == ["L0", "L2"]
    _write(face, "L1", start=81)
    assert len(_mouth(face, "L1")) == 1 and len(_life(face, "L1")) == 1


def compat_strips(scene):
    from addon.blender import compat
    return list(compat.strips(scene.sequence_editor)) if scene is not None and scene.sequence_editor else []


def test_a_users_own_blink_layer_shows_outside_the_lines_and_the_life_rest_stays_at_the_bottom(face):
    from addon.blender import compat
    key = face.data.shape_keys
    act, slot = compat.new_action_for(key, "my blink")
    keys.fill_fcurve(compat.fcurve_collection(act, slot), keys.data_path("AU45_Blink"), (1.0, 900.0), (0.5, 0.5))
    ad = key.animation_data_create()
    track = ad.nla_tracks.new()
    track.name = "my blink"
    strip = track.strips.new("my blink", 1, act)
    compat.assign_strip_slot(strip, slot)
    for i in range(3):
        _write(face, f"L{i}", start=1 + 80 * i)
    names = [t.name for t in ad.nla_tracks]
    assert names[:3] == ["Lafal: rest", "Lafal life: rest", "my blink"]
    scene = bpy.context.scene
    scene.frame_set(600)                                   # after every line: only the user's layer plays
    assert key.key_blocks["AU45_Blink"].value == pytest.approx(0.5, abs=1e-4)


def test_strips_from_before_the_strip_record_are_recorded_once_and_replaced_not_duplicated(face, wav):
    scene = bpy.context.scene
    for i in range(3):
        _write(face, f"L{i}", start=1 + 80 * i, sound_path=wav)
    del scene[sound.RECORD]                                 # a file from before the record
    _write(face, "L1", "ibu membaca koran", start=81, sound_path=wav)
    lids = sorted(s.get(keys.LINE_PROP) for s in compat_strips(scene))
    assert lids == ["L0", "L1", "L2"]
    rec = scene[sound.RECORD]
    assert rec["complete"] and len([k for k in rec.keys() if k != "complete"]) == 3
    from addon.blender import scene as scene_mod
    assert len(sound.line_strips(scene, "L2", scene_mod.character_id(face, assign=False))) == 1


def test_the_captions_scene_keeps_one_scene_strip_that_follows_the_range(face):
    scene = bpy.context.scene
    for i in range(3):
        _write(face, f"L{i}", start=1 + 80 * i, captions=True)
        if i == 1:                                          # the user renames it: still found, still one
            next(s for s in compat_strips(captions.video_scene(scene, create=False)) if s.type == "SCENE").name = "x"
    vid = captions.video_scene(scene, create=False)
    shots = [s for s in compat_strips(vid) if s.type == "SCENE"]
    assert len(shots) == 1 and shots[0].scene == scene
    from addon.blender import compat
    assert compat.strip_span(shots[0]) == (scene.frame_start, scene.frame_end + 1)
