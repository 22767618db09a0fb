"""Headless front end: python -m addon.batch / tools/lafal_blender.py."""
import subprocess
import sys

import pytest

bpy = pytest.importorskip("bpy")

from conftest import ROOT, make_test_face  # noqa: E402
from addon import batch  # noqa: E402
from addon.blender import compat, keys  # noqa: E402


@pytest.fixture
def face_blend(tmp_path):
    obj = make_test_face("LafalFace")
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(cam)
    cam.location = (0, -4, 0)
    cam.rotation_euler = (1.5708, 0, 0)
    bpy.context.scene.camera = cam
    path = tmp_path / "face.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    assert obj.name == "LafalFace"
    return path


def test_text_to_blend(face_blend, tmp_path):
    out = tmp_path / "out" / "line.blend"
    assert batch.main(["--text", "ayah membaca koran", "--blend", str(face_blend), "--out", str(out),
                       "--fps", "30", "--start-frame", "10", "--markers"]) == 0
    assert out.is_file()
    bpy.ops.wm.open_mainfile(filepath=str(out))
    scene = bpy.context.scene
    assert scene.render.fps == 30 and scene.frame_start == 10
    key = bpy.data.objects["LafalFace"].data.shape_keys
    assert keys.line_ids(key) == ["1"]
    assert keys.line_frame_range(key, "1")[0] == 10
    assert len(scene.timeline_markers) == 3


def test_shot_list(face_blend, tmp_path):
    shots = tmp_path / "shots.tsv"
    shots.write_text("# shots\nid\ttext\taudio\tstart\nA\tayah membaca koran\t\t1\nB\tibu membuatkan susu\t\t\n"
                     "C\tbibi sedang mencuci baju\t\t400\n", encoding="utf-8")
    out = tmp_path / "shots.blend"
    assert batch.main(["--shots", str(shots), "--blend", str(face_blend), "--out", str(out)]) == 0
    bpy.ops.wm.open_mainfile(filepath=str(out))
    key = bpy.data.objects["LafalFace"].data.shape_keys
    assert keys.line_ids(key) == ["A", "B", "C"]
    a, b, c = (keys.line_frame_range(key, i) for i in "ABC")
    assert a[0] == 1 and b[0] > a[1] and c[0] == 400
    assert bpy.context.scene.frame_end >= c[1]


@pytest.mark.parametrize("argv, words", [
    (["--text", "   "], "empty"),
    (["--text", "ayah", "--blend", "/nope/x.blend"], "does not exist"),
    (["--text", "ayah", "--resolution", "big"], "resolution"),
    (["--text", "ayah", "--render", "x.gif"], ".mp4"),
    (["--text", "ayah", "--audio", "/nope.wav"], "does not exist"),
    (["--shots", "/nope/shots.tsv"], "does not exist"),
    (["--text", "ayah", "--engine", "povray", "--blend", "{blend}"], "engine"),
    (["--text", "ayah", "--target", "Ghost", "--blend", "{blend}"], "Ghost"),
    (["--text", "ayah", "--preset", "nope", "--blend", "{blend}"], "preset"),
    (["--text", "ayah", "--anticipation", "9", "--blend", "{blend}"], "anticipation"),
])
def test_bad_input_exit_2_one_sentence(face_blend, capsys, argv, words):
    argv = [a.replace("{blend}", str(face_blend)) for a in argv]
    assert batch.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and words in err[0], err


def test_shot_list_errors(tmp_path, capsys):
    bad = tmp_path / "bad.tsv"
    bad.write_text("id\ttext\tstart\nA\tayah\tnext\n", encoding="utf-8")
    assert batch.main(["--shots", str(bad)]) == 2
    assert "start frame" in capsys.readouterr().err
    dup = tmp_path / "dup.tsv"
    dup.write_text("id\ttext\nA\tayah\nA\tibu\n", encoding="utf-8")
    assert batch.main(["--shots", str(dup)]) == 2
    assert "twice" in capsys.readouterr().err


def test_module_cli_bad_input_no_traceback():
    r = subprocess.run([sys.executable, "-m", "addon.batch", "--text", ""], cwd=ROOT, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert lines[-1].startswith("error: ") and "Traceback" not in r.stderr


def test_blender_script_parses_args_after_dashdash(face_blend, tmp_path, monkeypatch):
    out = tmp_path / "script.blend"
    monkeypatch.setattr(sys, "argv", ["blender", "-b", str(face_blend), "--python", "tools/lafal_blender.py", "--",
                                      "--text", "ayah", "--blend", str(face_blend), "--out", str(out)])
    import runpy
    runpy.run_path(str(ROOT / "tools" / "lafal_blender.py"), run_name="__main__")
    assert out.is_file()
    assert len(compat.strips(bpy.context.scene.sequence_editor)) == 0 if bpy.context.scene.sequence_editor else True


def test_guide_voice_sound_is_relative_to_the_saved_blend(face_blend, tmp_path):
    out = tmp_path / "shot" / "line.blend"
    assert batch.main(["--text", "bapak makan", "--blend", str(face_blend), "--out", str(out),
                       "--guide-voice"]) == 0
    assert not (tmp_path / "shot" / "line.blend1").exists()
    moved = tmp_path / "moved"
    (tmp_path / "shot").rename(moved)          # the folder travels as a whole
    bpy.ops.wm.open_mainfile(filepath=str(moved / "line.blend"))
    snd = bpy.data.sounds[0]
    assert snd.filepath.startswith("//lafal_audio/")
    import os
    assert os.path.isfile(bpy.path.abspath(snd.filepath))


def test_the_example_shot_list_and_lexicon_run(tmp_path):
    out = tmp_path / "shots.blend"
    assert batch.main(["--shots", str(ROOT / "examples" / "shots.tsv"), "--lexicon",
                       str(ROOT / "examples" / "lexicon.tsv"), "--out", str(out)]) == 0
    bpy.ops.wm.open_mainfile(filepath=str(out))
    key = bpy.data.objects["LafalFace"].data.shape_keys
    assert keys.line_ids(key) == ["sc1_01", "sc1_02", "sc1_03"]
    assert keys.line_frame_range(key, "sc1_03")[0] == 200


def test_guide_voice_files_never_collide(face_blend, tmp_path):
    from addon.blender import line
    a = line.guide_voice_name(line.LineRequest("sc 1", "ayah membaca koran"))
    b = line.guide_voice_name(line.LineRequest("sc_1", "ayah membaca koran"))
    c = line.guide_voice_name(line.LineRequest("sc 1", "ibu membuatkan susu"))
    assert len({a, b, c}) == 3 and all(n.startswith("lafal_sc_1_") and n.endswith(".wav") for n in (a, b, c))
    # two runs into one folder keep their own sound
    out = tmp_path / "o"
    for name, text in (("a", "ayah membaca koran"), ("b", "ibu membuatkan susu buat adik setiap pagi")):
        assert batch.main(["--text", text, "--blend", str(face_blend), "--guide-voice",
                           "--out", str(out / f"{name}.blend")]) == 0
    lengths = []
    for name in ("a", "b"):
        bpy.ops.wm.open_mainfile(filepath=str(out / f"{name}.blend"))
        snd = bpy.data.sounds[0]
        lengths.append((snd.filepath, compat.strips(bpy.context.scene.sequence_editor)[0].frame_final_duration))
    assert lengths[0][0] != lengths[1][0] and lengths[0][1] < lengths[1][1]


@pytest.mark.parametrize("args,needle", [
    (["--blend", "NOT_A_BLEND"], "not a .blend"),
    (["--out", "A_FOLDER"], "is a folder"),
    (["--preset", "vrchat"], "matches none"),
    (["--fps", "0"], "outside 1"),
])
def test_batch_bad_input_is_one_sentence(face_blend, tmp_path, capsys, args, needle):
    junk = tmp_path / "junk.dat"
    junk.write_bytes(b"\x00\x01 not a blend")
    (tmp_path / "dir").mkdir()
    args = [str(junk) if a == "NOT_A_BLEND" else str(tmp_path / "dir") if a == "A_FOLDER" else a for a in args]
    base = ["--text", "ayah membaca koran"] + ([] if "--blend" in args else ["--blend", str(face_blend)])
    assert batch.main(base + args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err


def test_shot_list_saved_with_a_byte_order_mark(face_blend, tmp_path):
    shots = tmp_path / "bom.tsv"
    shots.write_bytes("\ufeffid\ttext\r\nsc1\tayah membaca koran\r\n".encode("utf-8"))
    assert batch.main(["--shots", str(shots), "--blend", str(face_blend), "--out", str(tmp_path / "o.blend")]) == 0


def test_overlapping_shots_warn(face_blend, tmp_path, capsys):
    shots = tmp_path / "ov.tsv"
    shots.write_text("id\ttext\tstart\nA\tayah membaca koran setiap pagi\t1\nB\tibu membuatkan susu\t5\n",
                     encoding="utf-8")
    assert batch.main(["--shots", str(shots), "--blend", str(face_blend)]) == 0
    err = capsys.readouterr().err
    assert "overlaps line A" in err
