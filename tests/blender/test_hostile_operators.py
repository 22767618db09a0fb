"""Issue 9, the operators added last session (edit timings, import/export, learners' view): hostile values, files
and hand-edited line records give one report sentence (no traceback) and leave the scene, the keys, the line's
Text and any existing output file as they were."""
import contextlib
import json
import os
import resource
import signal

import pytest

bpy = pytest.importorskip("bpy")

from conftest import make_test_face  # noqa: E402
from addon.blender import compat, keys, timings_store  # noqa: E402

TEXT = "Saya makan apel."
PRESSOR = keys.data_path("AU24_LipPressor")


@pytest.fixture
def face(ui_registered):
    obj = make_test_face()
    s = bpy.context.scene.lafal
    s.guide_voice = False
    s.target = None
    s.line_id = "1"
    s.text = TEXT
    assert bpy.ops.lafal.generate(text=TEXT, line_id="1", start_frame=1) == {"FINISHED"}
    return obj


def _keys(obj):
    act = keys.line_action(obj.data.shape_keys, "1")
    return sorted((f.data_path, tuple(round(v, 5) for k in f.keyframe_points for v in k.co))
                  for f in compat.action_fcurves(act))


def _error(op, **kw) -> str:
    with pytest.raises(RuntimeError) as err:
        op(**kw)
    msg = str(err.value).strip()
    assert "Traceback" not in msg and msg.startswith("Error: "), msg
    assert len(msg.splitlines()) == 1, msg
    return msg


@pytest.fixture
def no_hang():
    def stuck(*_):
        raise TimeoutError("the operator blocked")
    old = signal.signal(signal.SIGALRM, stuck)
    signal.alarm(5)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


@contextlib.contextmanager
def disk_full():
    """Inside the block, writes beyond 64 bytes of a regular file fail with EFBIG, as a full disk fails mid-write
    (SIGXFSZ ignored). Kept to the operator call: pytest's own report files must not hit the limit."""
    old_sig = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    old = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (64, old[1]))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, old)
        signal.signal(signal.SIGXFSZ, old_sig)


# ---- a line record edited by hand ---------------------------------------------------------------------------------
def _bad_edit(rec):
    rec["edits"] = ["x"]


def _bad_class(rec):
    rec["edits"] = [{"kind": "viseme", "word": 0, "syllable": 0, "phoneme": 0, "viseme": 42}]


def _bad_start(rec):
    rec["base"]["words"][0]["syllables"][0]["phonemes"][0]["start"] = "soon"


def _bad_index(rec):
    rec["edits"] = [{"kind": "span", "level": "word", "word": [0], "start_delta": 0, "end_delta": 0}]


def _bad_delta(rec):
    rec["edits"] = [{"kind": "span", "level": "word", "word": 0, "start_delta": "x", "end_delta": 0}]


@pytest.mark.parametrize("spoil", [_bad_edit, _bad_class, _bad_start, _bad_index, _bad_delta],
                         ids=["edit-a-string", "class-42", "start-a-string", "index-a-list", "delta-a-string"])
def test_a_hand_edited_record_is_one_error_for_every_edit_operator_and_nothing_changes(face, spoil):
    txt = timings_store.find(face, "1")
    rec = json.loads(txt.as_string())
    spoil(rec)
    txt.clear()
    txt.write(json.dumps(rec))
    body, before = txt.as_string(), _keys(face)
    ops = bpy.ops.lafal
    for op, kw in [(ops.update_line, {}), (ops.hold_closure, {"word": 1}), (ops.set_viseme, {"viseme": "2"}),
                   (ops.edit_span, {"word": 1, "start": 8, "end": 14}), (ops.check_line, {}),
                   (ops.clear_edits, {})]:
        _error(op, **kw)
        assert _keys(face) == before and txt.as_string() == body, op


# ---- times and frames -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("start,end", [(8.0, float("inf")), (float("nan"), 14.0), (8.0, 1e30), (-1e9, 14.0),
                                       (8.0, 1.5e6)])   # 17 h: inside a day, beyond Blender's last frame
def test_moving_a_word_to_impossible_frames_is_one_error(face, start, end):
    before = _keys(face)
    _error(bpy.ops.lafal.edit_span, level="word", word=2, start=start, end=end)
    assert _keys(face) == before


def test_a_negative_word_index_is_refused_not_read_as_the_last_word(face):
    # IntProperty(min=0) guards the UI; a script or a stored edit can still say -1
    from addon.core.errors import LafalInputError
    from addon.core.exchange import edits
    with pytest.raises(LafalInputError):
        edits.set_span(timings_store.load(face, "1"), "word", -1, None, None, 0.5, 0.9)


# ---- export: files ------------------------------------------------------------------------------------------------
EXPORTS = [("export_timings", {"format": "srt"}), ("export_captions", {})]


@pytest.mark.parametrize("name,kw", EXPORTS, ids=[n for n, _ in EXPORTS])
def test_an_export_that_fails_mid_write_leaves_the_old_file(face, tmp_path, name, kw):
    out = tmp_path / "line.srt"
    out.write_text("precious")
    with disk_full():
        with pytest.raises(RuntimeError) as err:
            getattr(bpy.ops.lafal, name)(filepath=str(out), **kw)
    msg = str(err.value).strip()
    assert "Traceback" not in msg and msg.startswith("Error: ") and len(msg.splitlines()) == 1, msg
    assert "line.srt" in msg or "captions" in msg
    assert out.read_text() == "precious" and os.listdir(tmp_path) == ["line.srt"]


@pytest.mark.parametrize("name,kw", EXPORTS, ids=[n for n, _ in EXPORTS])
def test_an_export_to_a_fifo_is_refused_without_blocking_blender(face, tmp_path, no_hang, name, kw):
    fifo = tmp_path / "pipe.srt"
    os.mkfifo(fifo)
    assert "not a regular file" in _error(getattr(bpy.ops.lafal, name), filepath=str(fifo), **kw)


@pytest.mark.parametrize("name,kw", EXPORTS, ids=[n for n, _ in EXPORTS])
def test_an_export_without_a_file_name_is_refused(face, tmp_path, monkeypatch, name, kw):
    monkeypatch.chdir(tmp_path)               # an unnamed export used to land in Blender's working folder
    _error(getattr(bpy.ops.lafal, name), filepath="", **kw)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("name,kw", EXPORTS, ids=[n for n, _ in EXPORTS])
def test_an_export_replaces_an_existing_file_whole(face, tmp_path, name, kw):
    out = tmp_path / "line.srt"
    out.write_text("x" * 50_000)
    assert getattr(bpy.ops.lafal, name)(filepath=str(out), **kw) == {"FINISHED"}
    assert out.read_text().startswith("1\n00:00:00,") and len(out.read_text()) < 5000
    assert os.listdir(tmp_path) == ["line.srt"]


# ---- import and learner: what a path is ------------------------------------------------------------------------
def test_a_folder_given_as_the_sound_of_an_import_is_called_a_folder(face, tmp_path):
    tsv = tmp_path / "a.tsv"
    tsv.write_text("0.00\tB\n0.30\tD\n0.50\tX\n")
    msg = _error(bpy.ops.lafal.import_timings, filepath=str(tsv), line_id="2", audio=str(tmp_path))
    assert "folder" in msg and "does not exist" not in msg
    assert timings_store.find(face, "2") is None


@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_a_learner_recording_that_is_a_folder_or_fifo_is_called_so(face, tmp_path, no_hang, kind):
    path = tmp_path / "rec.wav"
    path.mkdir() if kind == "folder" else os.mkfifo(path)
    msg = _error(bpy.ops.lafal.compare, filepath=str(path))
    assert "does not exist" not in msg and ("folder" in msg or "not a regular file" in msg), msg
    assert bpy.data.texts.get("Lafal: learner report.json") is None


def test_hostile_timings_files_through_the_import_operator_change_nothing(face, tmp_path):
    bomb = tmp_path / "bomb.xml"
    bomb.write_text('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;">]>'
                    '<rhubarbResult><mouthCues><mouthCue start="0" end="1">&b;</mouthCue></mouthCues>'
                    '</rhubarbResult>')
    deep = tmp_path / "deep.pg2"
    deep.write_text('{"fps": 24, "voices": ' + "[" * 50_000 + "]" * 50_000 + "}")
    huge = tmp_path / "huge.tsv"
    huge.write_text("0\tB\n1e308\tX\n")
    texts, actions = len(bpy.data.texts), len(bpy.data.actions)
    for p in (bomb, deep, huge):
        _error(bpy.ops.lafal.import_timings, filepath=str(p), line_id="9")
    assert (len(bpy.data.texts), len(bpy.data.actions)) == (texts, actions)


# ---- findings in files of other owners (NOTES.md): strict xfail until fixed there -------------------------------
@pytest.mark.parametrize("body", ['{"a": 1' + "0" * 5000 + "}", "[" * 100_000 + "]" * 100_000],
                         ids=["5000-digits", "deep"])
def test_a_text_with_a_giant_integer_or_deep_nesting_is_one_error(face, body):
    txt = timings_store.find(face, "1")
    txt.clear()
    txt.write(body)
    before = _keys(face)
    _error(bpy.ops.lafal.update_line)
    assert _keys(face) == before


# ---- rigs: a folder of mouth images with files that are not images --------------------------------------------
@pytest.mark.parametrize("bad", ["text-as-png", "empty-png", "fifo-png"])
def test_a_mouth_image_that_is_not_an_image_is_one_error_and_adds_nothing(ui_registered, tmp_path, no_hang, bad):
    import base64
    folder = tmp_path / "mouths"
    folder.mkdir()
    png = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==")
    (folder / "X.png").write_bytes(png)
    target = folder / "A.png"
    if bad == "fifo-png":
        os.mkfifo(target)
    else:
        target.write_bytes(b"" if bad == "empty-png" else b"not a picture")
    objects, images = len(bpy.data.objects), len(bpy.data.images)
    msg = _error(bpy.ops.lafal.add_image_mouth, directory=str(folder))
    assert "A.png" in msg
    assert (len(bpy.data.objects), len(bpy.data.images)) == (objects, images)


def test_a_folder_of_real_mouth_images_still_works(ui_registered, tmp_path):
    import base64
    png = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==")
    for n in ("A.png", "X.png"):
        (tmp_path / n).write_bytes(png)
    assert bpy.ops.lafal.add_image_mouth(directory=str(tmp_path)) == {"FINISHED"}


@pytest.mark.parametrize("kind", ["folder", "fifo", "empty"])
def test_replacing_the_guide_voice_with_a_folder_or_fifo_says_what_it_is(face, tmp_path, no_hang, kind):
    path = tmp_path / "rec.wav"
    if kind == "folder":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    before = _keys(face)
    msg = _error(bpy.ops.lafal.replace_voice, filepath="" if kind == "empty" else str(path))
    assert "does not exist" not in msg, msg
    assert _keys(face) == before


def test_rendering_the_learner_video_into_a_fifo_is_refused_without_blocking(face, tmp_path, no_hang):
    from addon.blender import life
    bpy.context.scene[life.CAPTIONS_PROP] = True
    assert bpy.ops.lafal.generate(text=TEXT, line_id="1", start_frame=1) == {"FINISHED"}
    fifo = tmp_path / "learn.mp4"
    os.mkfifo(fifo)                   # Blender's movie writer opens it and waits for a reader
    assert "not a regular file" in _error(bpy.ops.lafal.render_learner_video, filepath=str(fifo))


# ---- import of several characters: all or nothing ------------------------------------------------------------
def test_a_two_voice_import_that_fails_on_the_second_character_writes_neither(ui_registered, tmp_path, monkeypatch):
    from addon.blender import line
    from addon.core.analyze import analyze
    from addon.core.errors import LafalInputError
    from addon.core.exchange import papagayo
    budi, siti = make_test_face("Budi"), make_test_face("Siti")
    a = json.loads(papagayo.write_pg2(analyze("Apa kabar?"), 24, voice="Budi"))
    a["voices"] += json.loads(papagayo.write_pg2(analyze("Baik sekali."), 24, voice="Siti"))["voices"]
    path = tmp_path / "scene.pg2"
    path.write_text(json.dumps(a), encoding="utf-8")
    bpy.context.scene.lafal.target = budi
    real, calls = line._write, []

    def second_fails(scene, obj, *args, **kw):
        calls.append(obj.name)
        if len(calls) == 2:
            raise LafalInputError("The disk is on fire.")
        return real(scene, obj, *args, **kw)
    monkeypatch.setattr(line, "_write", second_fails)
    _error(bpy.ops.lafal.import_timings, filepath=str(path), line_id="7", start_frame=1)
    assert calls == ["Budi", "Siti"]
    for face in (budi, siti):
        assert timings_store.find(face, "7") is None and keys.line_action(face.data.shape_keys, "7") is None
