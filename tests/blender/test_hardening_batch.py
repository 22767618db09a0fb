"""Issue 9, batch side: hostile shot lists and paths get one sentence and leave nothing broken."""
import os
import subprocess
import sys
import tempfile

import pytest

bpy = pytest.importorskip("bpy")

from conftest import ROOT, make_test_face  # noqa: E402
from addon import batch  # noqa: E402
from addon.blender import keys  # noqa: E402


@pytest.fixture
def face_blend(tmp_path):
    make_test_face("LafalFace")
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam
    path = tmp_path / "face.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def _one_error(capsys, argv) -> str:
    assert batch.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: "), err
    return err[0]


def _value_at(obj, name, frame):
    bpy.context.scene.frame_set(frame)
    return obj.data.shape_keys.key_blocks[name].value


# 9.1 -----------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("ids", [["rest", "A"], ["Lafal: rest", "rest"], ["\u200b", "x" * 80 + "1", "x" * 80 + "2"],
                                 ["ucapan é", "会話", "rest "]])
def test_any_shot_id_rests_between_and_after_the_lines(face_blend, tmp_path, ids):
    shots = tmp_path / "shots.tsv"
    rows = "".join(f"{sid}\tbapak makan\t\t{1 + 100 * i}\n" for i, sid in enumerate(ids))
    shots.write_text("id\ttext\taudio\tstart\n" + rows, encoding="utf-8")
    out = tmp_path / "o.blend"
    assert batch.main(["--shots", str(shots), "--blend", str(face_blend), "--out", str(out)]) == 0
    bpy.ops.wm.open_mainfile(filepath=str(out))
    obj = bpy.data.objects["LafalFace"]
    key = obj.data.shape_keys
    assert sorted(keys.line_ids(key)) == sorted(s.strip() for s in ids)
    for sid in ids:
        assert keys.line_action(key, sid.strip()) is not None
    for frame in [60 + 100 * i for i in range(len(ids))] + [100 * len(ids) + 200]:   # between and after
        assert _value_at(obj, "AU26_JawDrop", frame) == pytest.approx(0.0), frame
    assert max(_value_at(obj, "AU26_JawDrop", f) for f in range(1, 30)) > 0.2


# 9.5 -----------------------------------------------------------------------------------------------------------
def test_out_must_be_a_blend_and_a_text_file_is_left_alone(face_blend, tmp_path, capsys):
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes", encoding="utf-8")
    err = _one_error(capsys, ["--text", "ayah", "--blend", str(face_blend), "--out", str(notes)])
    assert ".blend" in err
    assert notes.read_text(encoding="utf-8") == "my notes"


def test_out_onto_a_device_is_refused(face_blend, tmp_path, capsys):
    fifo = tmp_path / "pipe.blend"
    os.mkfifo(fifo)
    err = _one_error(capsys, ["--text", "ayah", "--blend", str(face_blend), "--out", str(fifo)])
    assert "not a regular file" in err
    assert _one_error(capsys, ["--text", "ayah", "--out", "/dev/null"])


def test_render_over_an_existing_file_needs_overwrite(face_blend, tmp_path, capsys):
    video = tmp_path / "take.mp4"
    video.write_bytes(b"precious")
    err = _one_error(capsys, ["--text", "ayah", "--blend", str(face_blend), "--render", str(video),
                              "--resolution", "16"])
    assert "--overwrite" in err
    assert video.read_bytes() == b"precious"


# 9.8 (the batch side) --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_a_folder_or_pipe_as_audio_is_named_for_what_it_is(face_blend, tmp_path, capsys, kind):
    odd = tmp_path / "odd.wav"
    odd.mkdir() if kind == "folder" else os.mkfifo(odd)
    shots = tmp_path / "s.tsv"
    shots.write_text(f"id\ttext\taudio\nA\tayah\t{odd}\n", encoding="utf-8")
    err = _one_error(capsys, ["--shots", str(shots), "--blend", str(face_blend)])
    assert "not a regular file" in err and "does not exist" not in err
    err = _one_error(capsys, ["--text", "ayah", "--audio", str(odd), "--blend", str(face_blend)])
    assert "not a regular file" in err


def test_an_unwritable_guide_voice_folder_is_one_sentence(face_blend, tmp_path, capsys):
    out = tmp_path / "o" / "line.blend"
    out.parent.mkdir()
    (out.parent / "lafal_audio").write_text("a file where the folder goes", encoding="utf-8")
    err = _one_error(capsys, ["--text", "ayah", "--blend", str(face_blend), "--guide-voice", "--out", str(out)])
    assert "Traceback" not in err and not out.exists()


# 9.13 ----------------------------------------------------------------------------------------------------------
def test_a_run_without_out_leaves_no_temp_folder(face_blend, monkeypatch, tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    assert batch.main(["--text", "ayah", "--blend", str(face_blend)]) == 0
    assert batch.main(["--text", "ayah", "--blend", str(face_blend), "--guide-voice"]) == 0
    assert os.listdir(tmp) == []


def test_ctrl_c_exits_130_without_a_traceback(face_blend, monkeypatch, capsys):
    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(batch.line, "stage_lines", interrupted)
    assert batch.main(["--text", "ayah", "--blend", str(face_blend)]) == 130
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 1


def test_usage_errors_are_one_line():
    r = subprocess.run([sys.executable, "-m", "addon.batch", "--text", "a", "--fps", "fast"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: "), r.stderr


@pytest.mark.parametrize("pitch", ["nan", "inf", "-5", "150"])
def test_a_pitch_that_is_no_number_is_one_sentence(face_blend, capsys, pitch):
    err = _one_error(capsys, ["--text", "ayah", "--blend", str(face_blend), "--guide-voice", "--pitch", pitch])
    assert "pitch" in err


def test_a_start_frame_beyond_blenders_range_is_one_sentence(face_blend, capsys):
    err = _one_error(capsys, ["--text", "ayah", "--blend", str(face_blend), "--start-frame", str(2 ** 31 - 1)])
    assert "frame range" in err
