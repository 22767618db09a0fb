"""Issue 9 (1, 3, 5, 7, 13), the batch and the writers' other users: a shot list failing while it is written (or
Ctrl-C) exits with one line and saves nothing; a start frame past Blender's range is refused before any write; a
rig's run is all or nothing too; the overlap warning says what the line's blend mode does."""
from __future__ import annotations

import os

import pytest

bpy = pytest.importorskip("bpy")

from conftest import make_test_face  # noqa: E402
from addon import batch  # noqa: E402
from addon.blender import keys, line, sound, timings_store  # noqa: E402
from test_transactions import FAILURES, NEW, OLD, _on_third, _tracks, face  # noqa: E402,F401 (face: the fixture)


# the batch ------------------------------------------------------------------------------------------------------
@pytest.fixture
def shots(tmp_path):
    make_test_face("LafalFace")
    path = tmp_path / "face.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    tsv = tmp_path / "shots.tsv"
    tsv.write_text("id\ttext\n" + "".join(f"s{i}\t{t}\n" for i, t in enumerate(NEW, 1)), encoding="utf-8")
    return path, tsv


def _batch_fails(capsys, argv, code=2) -> str:
    assert batch.main(argv) == code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: "), err
    return err[0]


@pytest.mark.parametrize("failure", ["fill_fcurve", "sound.add_line", "timings_store.remember", "ctrl-c"])
def test_a_batch_failing_on_shot_3_exits_with_one_line_and_saves_nothing(shots, tmp_path, capsys, monkeypatch,
                                                                         failure):
    blend, tsv = shots
    out = tmp_path / "out" / "o.blend"
    if failure == "ctrl-c":
        _on_third(monkeypatch, sound, "add_line", KeyboardInterrupt())
    else:
        FAILURES[failure](monkeypatch)
    msg = _batch_fails(capsys, ["--shots", str(tsv), "--blend", str(blend), "--out", str(out), "--guide-voice"],
                       130 if failure == "ctrl-c" else 2)
    assert failure == "ctrl-c" or ("s3" in msg and "nothing was saved" in msg), msg
    assert not out.exists()
    assert not [f for f in os.listdir(tmp_path / "out" / "lafal_audio")] if (tmp_path / "out" /
                                                                              "lafal_audio").exists() else True
    # in this process the scene is as the input file had it
    obj = bpy.data.objects["LafalFace"]
    assert obj.data.shape_keys.animation_data is None or not len(obj.data.shape_keys.animation_data.nla_tracks)


def test_a_batch_start_overflow_on_shot_3_is_refused_before_any_write(shots, tmp_path, capsys, monkeypatch):
    blend, tsv = shots
    tsv.write_text("id\ttext\tstart\n" + "".join(f"s{i}\t{t}\t{2 ** 31 - 1 if i == 3 else ''}\n"
                                                 for i, t in enumerate(NEW, 1)), encoding="utf-8")
    writes = []
    real = keys.write_line
    monkeypatch.setattr(keys, "write_line", lambda *a, **k: writes.append(1) or real(*a, **k))
    out = tmp_path / "o.blend"
    msg = _batch_fails(capsys, ["--shots", str(tsv), "--blend", str(blend), "--out", str(out)])
    assert "frame range" in msg and "s3" in msg
    assert writes == [] and not out.exists()


# the overlap warning says what the blend mode does -------------------------------------------------------------
@pytest.mark.parametrize("blend, words", [("ADD", "add up"), ("REPLACE", "later line"), ("COMBINE", "combine")])
def test_the_overlap_warning_tells_what_the_blend_mode_does(face, blend, words):
    reqs = [line.LineRequest("a", "apa kabar", start_frame=1, blend=blend),
            line.LineRequest("b", "baik sekali", start_frame=5, blend=blend)]
    from addon.blender import mapping
    rows = line.mapped_rows(face, mapping.automap(face.data.shape_keys.key_blocks.keys()))
    plans = line.plan_lines(reqs, 24.0, face, rows, 1)
    warns = [w for p, _ in plans for w in p.warnings if "overlaps" in w]
    assert len(warns) == 1 and words in warns[0], warns
    if blend == "ADD":
        assert "wins" not in warns[0]


def test_the_overlap_warning_has_its_indonesian_translation():
    from addon.core import tables
    from addon.ui import i18n
    reqs = [line.LineRequest("a", "apa kabar", start_frame=1), line.LineRequest("b", "baik sekali", start_frame=5)]
    msgids = {r["msgid"] for r in tables.load("translations_id")}
    assert not any(m.endswith("(frames {a}–{b}); the later line's track wins where both play.") for m in msgids)
    i18n.set_locale_override("id_ID")
    try:
        for mode in ("ADD", "REPLACE", "COMBINE"):
            msg = line.overlap_warning(reqs[1], "a", 1, 30, mode)
            assert i18n.tr(msg) != msg, mode
    finally:
        i18n.set_locale_override(None)


def test_a_bone_rig_run_failing_part_way_keeps_the_rigs_earlier_lines(ui_registered, monkeypatch):
    from test_bone_rig import CHANNEL_POSES, make_rig, record
    from addon.blender import targets, transaction
    obj = make_rig()
    for source, moves in CHANNEL_POSES.items():
        record(obj, source, moves)
    rows = line.mapped_rows(obj, targets.rows_for(obj))
    scene = bpy.context.scene

    def run(texts):
        reqs = [line.LineRequest(f"r{i}", t, start_frame=None, guide_voice=False) for i, t in enumerate(texts)]
        planned = [(obj, rows, p, c) for p, c in line.plan_lines(reqs, 24.0, obj, rows, 1)]
        return transaction.write_lines(scene, planned)

    def state():
        out = []
        for f in (1, 15, 30, 60, 90):
            scene.frame_set(f)
            out.append(tuple(round(v, 4) for pb in obj.pose.bones for v in (*pb.matrix.to_translation(),
                                                                             *pb.matrix.to_euler())))
        return out, _tracks(obj), sorted(a.name for a in bpy.data.actions), \
            sorted((k, round(float(obj[k]), 4)) for k in obj.keys() if isinstance(obj[k], float))

    run(OLD[:3])
    before = state()
    _on_third(monkeypatch, timings_store, "remember")
    with pytest.raises(RuntimeError):
        run(NEW[:3])
    assert state() == before
