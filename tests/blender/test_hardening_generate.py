"""Issue 9, operator side: any line id works, linked faces are refused or overridden (never FINISHED-and-lost),
frames outside Blender's range are refused before a write, stale script lines go, replaced guide voices go."""
import os

import pytest

bpy = pytest.importorskip("bpy")

from conftest import make_test_face  # noqa: E402
from addon.blender import keys, line, mapping, sound  # noqa: E402


@pytest.fixture
def face(ui_registered):
    obj = make_test_face()
    s = bpy.context.scene.lafal
    s.guide_voice = False
    s.target = None
    return obj


def _snapshot():
    out = {"actions": sorted(a.name for a in bpy.data.actions), "markers": len(bpy.context.scene.timeline_markers),
           "range": (bpy.context.scene.frame_start, bpy.context.scene.frame_end),
           "se": bpy.context.scene.sequence_editor is not None, "meshes": sorted(m.name for m in bpy.data.meshes)}
    for k in bpy.data.shape_keys:
        ad = k.animation_data
        out[k.name] = None if ad is None else ([t.name for t in ad.nla_tracks], ad.action and ad.action.name)
    return out


def _error(**kw) -> str:
    with pytest.raises(RuntimeError) as err:
        bpy.ops.lafal.generate(**kw)
    msg = str(err.value)
    assert "Traceback" not in msg, msg
    return msg


def _jaw(obj, frame):
    bpy.context.scene.frame_set(frame)
    return obj.data.shape_keys.key_blocks["AU26_JawDrop"].value


# 9.1 -----------------------------------------------------------------------------------------------------------
IDS = ["rest", "Lafal: rest", "\u200b", "会話 é", "x" * 70 + "1", "x" * 70 + "2", 'say "hi" \\ now']


def test_any_line_id_works_and_the_mouth_rests_between_lines(face):
    for i, lid in enumerate(IDS):
        assert bpy.ops.lafal.generate(text="bapak makan", line_id=lid, start_frame=1 + 100 * i) == {"FINISHED"}
    assert bpy.ops.lafal.generate(text="ibu makan", line_id="rest", start_frame=1) == {"FINISHED"}  # again
    key = face.data.shape_keys
    assert sorted(keys.line_ids(key)) == sorted(IDS)
    for i in range(len(IDS)):
        assert _jaw(face, 70 + 100 * i) == pytest.approx(0.0), IDS[i]
    assert _jaw(face, 100 * len(IDS) + 300) == pytest.approx(0.0)
    assert max(_jaw(face, f) for f in range(1, 25)) > 0.2
    assert bpy.ops.lafal.clear(line_id="rest") == {"FINISHED"}
    assert "rest" not in keys.line_ids(key) and "Lafal: rest" in keys.line_ids(key)
    assert _jaw(face, 50) == pytest.approx(0.0)


def test_a_blank_line_id_is_one_sentence(face):
    before = _snapshot()
    assert "line id" in _error(text="ayah", line_id="   ")
    assert _snapshot() == before


# 9.2 -----------------------------------------------------------------------------------------------------------
def _linked_face(tmp_path):
    make_test_face("LinkedFace")
    lib = tmp_path / "lib.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(lib))
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(str(lib), link=True) as (_, dst):
        dst.objects = ["LinkedFace"]
    obj = dst.objects[0]
    bpy.context.scene.collection.objects.link(obj)
    return obj


def test_a_linked_face_is_refused_with_what_to_do(ui_registered, tmp_path):
    obj = _linked_face(tmp_path)
    bpy.context.scene.lafal.target = obj
    before = _snapshot()
    msg = _error(text="ayah membaca")
    assert "library override" in msg
    assert _snapshot() == before


def test_a_library_override_keeps_its_lip_sync_after_save_and_reopen(ui_registered, tmp_path):
    obj = _linked_face(tmp_path).override_create(remap_local_usages=True)
    bpy.context.scene.lafal.guide_voice = False
    bpy.context.scene.lafal.target = obj
    assert bpy.ops.lafal.generate(text="ayah membaca koran", line_id="1") == {"FINISHED"}
    shot = tmp_path / "shot.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(shot))
    bpy.ops.wm.open_mainfile(filepath=str(shot))
    obj = bpy.data.objects["LinkedFace"]
    assert obj.override_library is not None
    assert keys.line_ids(obj.data.shape_keys) == ["1"]
    assert max(_jaw(obj, f) for f in range(1, 40)) > 0.2


# 9.7 -----------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("start", [2 ** 31 - 1, -(2 ** 30) + 1, 1048570])
def test_start_frames_outside_blenders_range_change_nothing(face, start):
    assert bpy.ops.lafal.generate(text="ayah", line_id="keep") == {"FINISHED"}
    before = _snapshot()
    msg = _error(text="ayah membaca koran setiap pagi", line_id="far", start_frame=start)
    assert "frame range" in msg
    assert _snapshot() == before


def test_a_failing_write_leaves_no_empty_track_or_action(face, monkeypatch):
    assert bpy.ops.lafal.generate(text="ayah", line_id="keep") == {"FINISHED"}
    before = _snapshot()

    def broken(*a, **k):
        raise RuntimeError("disk on fire")
    monkeypatch.setattr(keys, "fill_fcurve", broken)
    _error(text="ibu makan", line_id="new", start_frame=100)
    assert _snapshot() == before


# 9.10 ----------------------------------------------------------------------------------------------------------
def test_lines_that_left_the_text_block_are_removed(face):
    s = bpy.context.scene.lafal
    txt = bpy.data.texts.new("script")
    txt.write("\n".join(["ayah membaca koran", "ibu makan", "bapak tidur", "adik main", "kakak pergi"]) + "\n")
    s.text_source, s.text_block, s.line_id = "TEXT", txt, "sc"
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    assert len(keys.line_ids(face.data.shape_keys)) == 5
    txt.clear()
    txt.write("ayah membaca koran\nibu makan\n")
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    assert sorted(keys.line_ids(face.data.shape_keys)) == ["sc.1", "sc.2"]
    s.text_source = "FIELD"


# 9.12 ----------------------------------------------------------------------------------------------------------
def test_the_addon_plans_without_per_frame_weights_unless_a_viseme_row_needs_them(face):
    names = face.data.shape_keys.key_blocks.keys()
    rows = line.mapped_rows(face, mapping.automap(names, mapping.AUTO))
    (p, _), = line.plan_lines([line.LineRequest("a", "ayah membaca")], 24.0, face, rows, 1)
    assert p.animation["frames"] == []
    vis = rows + [(mapping.VISEME_PREFIX + mapping.viseme_names()[1], rows[0][1], 0.5)]
    (p, _), = line.plan_lines([line.LineRequest("a", "ayah membaca")], 24.0, face, vis, 1)
    assert len(p.animation["frames"]) > 10


# 9.13 ----------------------------------------------------------------------------------------------------------
def test_a_replaced_guide_voice_is_removed_unless_another_strip_plays_it(face, tmp_path):
    s = bpy.context.scene.lafal
    s.guide_voice, s.audio_dir = True, str(tmp_path / "voices")
    assert bpy.ops.lafal.generate(text="ayah makan", line_id="g") == {"FINISHED"}
    first = set(os.listdir(tmp_path / "voices"))
    assert len(first) == 1
    for text in ("ibu makan", "bapak makan", "adik makan"):
        assert bpy.ops.lafal.generate(text=text, line_id="g") == {"FINISHED"}
    assert len(os.listdir(tmp_path / "voices")) == 1
    # a strip of the user's own that plays the current voice keeps it when the line is replaced
    current = os.path.join(tmp_path / "voices", os.listdir(tmp_path / "voices")[0])
    se = bpy.context.scene.sequence_editor_create()
    se.strips.new_sound("mine", current, 5, 500)
    assert bpy.ops.lafal.generate(text="kakak makan", line_id="g") == {"FINISHED"}
    assert os.path.isfile(current) and len(os.listdir(tmp_path / "voices")) == 2
    s.guide_voice, s.audio_dir = False, ""


# 9.8 (the operator side) -----------------------------------------------------------------------------------------
def test_an_unwritable_guide_voice_folder_is_one_sentence(face, tmp_path):
    s = bpy.context.scene.lafal
    blocker = tmp_path / "file"
    blocker.write_text("not a folder", encoding="utf-8")
    s.guide_voice, s.audio_dir = True, str(blocker / "voices")
    before = _snapshot()
    _error(text="ayah makan", line_id="u")
    assert _snapshot() == before
    s.guide_voice, s.audio_dir = False, ""


# 9.11 (linear, not quadratic: what the benchmark measures, checked here by its structure) ------------------------
def test_clear_all_syncs_the_rest_track_once_not_per_line(face, monkeypatch):
    for i in range(30):
        assert bpy.ops.lafal.generate(text="bapak", line_id=f"n{i}", start_frame=1 + 40 * i) == {"FINISHED"}
    calls = []
    real = keys._sync_rest
    monkeypatch.setattr(keys, "_sync_rest", lambda *a, **k: (calls.append(1), real(*a, **k))[1])
    assert bpy.ops.lafal.clear(all_lines=True) == {"FINISHED"}
    assert len(calls) <= 1 and keys.line_ids(face.data.shape_keys) == []
    assert not [a for a in bpy.data.actions if a.name.startswith("Lafal")]


def test_overlapping_shots_are_found_by_one_sorted_sweep():
    reqs = [line.LineRequest(f"s{i}", "a", start_frame=s) for i, s in enumerate([100, 1, 50, 300])]
    plans = [(line.Plan(r, {}, {}, 24.0), {}) for r in reqs]
    spans = [(r.start_frame, r.start_frame + 60.0, i) for i, r in enumerate(reqs)]
    line._warn_overlaps(spans, [p.request for p, _ in plans], lambda i, t: plans[i][0].warnings.append(t))
    warned = {p.request.line_id: p.warnings for p, _ in plans}
    # 50 lies inside 1..61 and 100 inside 50..110: the later line of each pair (in script order) is told
    assert len(warned["s2"]) == 2 and "line s1 " in warned["s2"][0] and "line s0 " in warned["s2"][1]
    assert not warned["s0"] and not warned["s1"] and not warned["s3"]


def test_the_guide_voice_folder_of_an_unsaved_file_is_the_users_own(tmp_path, monkeypatch):
    """Issue 9.4: not a shared folder of a predictable name (/tmp/lafal_audio), where a link could be planted."""
    import os
    import stat
    from addon.blender import sound
    bpy.ops.wm.read_homefile(use_empty=True)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    got = sound.default_audio_dir("addon")
    assert got == str(tmp_path / "cache" / "lafal" / "lafal_audio")
    assert stat.S_IMODE(os.stat(got).st_mode) == 0o700
    planted = tmp_path / "elsewhere"
    planted.mkdir()
    (tmp_path / "cache2" / "lafal").mkdir(parents=True)
    os.symlink(planted, tmp_path / "cache2" / "lafal" / "lafal_audio")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache2"))
    other = sound.default_audio_dir("addon")
    assert "cache2" not in other and os.path.isdir(other) and stat.S_IMODE(os.stat(other).st_mode) == 0o700
    os.rmdir(other)
