"""Corrections that last (issue 12): each line's timings in its Text datablock, edits re-animate the line without
re-aligning, and survive saving, reopening, regenerating and (for unchanged words) a changed text."""
import json

import pytest

bpy = pytest.importorskip("bpy")

from conftest import make_test_face  # noqa: E402
from addon.blender import compat, keys, timings_store  # noqa: E402

TEXT = "Saya makan apel. Ibu pulang."
PRESSOR = keys.data_path("AU24_LipPressor")


@pytest.fixture
def face(ui_registered):
    obj = make_test_face()
    s = bpy.context.scene.lafal
    s.guide_voice = False
    s.target = None
    s.line_id = "1"
    assert bpy.ops.lafal.generate(text=TEXT, line_id="1", start_frame=1) == {"FINISHED"}
    return obj


def _record(obj, lid="1"):
    return timings_store.load(obj, lid)


def _curve(obj, path=PRESSOR, lid="1"):
    act = keys.line_action(obj.data.shape_keys, lid)
    fc = next(f for f in compat.action_fcurves(act) if f.data_path == path)
    return lambda frame: fc.evaluate(frame)


def _frame(rec, t):
    return 1 + t * 24


def _phoneme(rec, w, s=0, p=0):
    return rec["analysis"]["words"][w]["syllables"][s]["phonemes"][p]


def _closed_frames(obj, rec, w):
    """The frames near word ``w``'s m where the lips are pressed (the pressor past half its peak)."""
    m = _phoneme(rec, w)
    ev = _curve(obj)
    lo, hi = int(_frame(rec, m["start"])) - 6, int(_frame(rec, m["end"])) + 2
    vals = {f: ev(f) for f in range(lo, hi + 1)}
    peak = max(vals.values())
    return [f for f, v in vals.items() if v > 0.5 * peak]


def test_generating_keeps_the_timings_in_a_text_named_by_character_and_line(face):
    txt = bpy.data.texts.get("Lafal: TestFace 1.json")
    assert txt is not None and txt.use_fake_user
    assert txt.as_string().count("\n") > 5           # one key and one word per line, readable
    rec = json.loads(txt.as_string())
    assert rec["format"] == "lafal-line" and rec["character"] == "TestFace" and rec["line_id"] == "1"
    assert [w["text"] for w in rec["base"]["words"]] == ["saya", "makan", "apel", "ibu", "pulang"]
    assert rec["edits"] == [] and rec["made_from"] == "text"


def test_moving_a_word_moves_its_closure_in_the_keys(face):
    rec = _record(face)
    before = _closed_frames(face, rec, 1)
    w = rec["analysis"]["words"][1]
    assert bpy.ops.lafal.edit_span(level="word", word=1, start=_frame(rec, w["start"]) + 3,
                                   end=_frame(rec, w["end"]) + 3) == {"FINISHED"}
    rec = _record(face)
    assert rec["analysis"]["words"][1]["start"] == pytest.approx(w["start"] + 3 / 24, abs=1e-3)
    assert max(_closed_frames(face, rec, 1)) == max(before) + 3     # the release follows the sound


def test_a_forced_closure_closes_the_lips_on_a_vowel(face):
    rec = _record(face)
    a = _phoneme(rec, 2)                                    # the a of apel
    mid = _frame(rec, 0.5 * (a["start"] + a["end"]))
    assert _curve(face)(mid) < 0.2
    assert bpy.ops.lafal.set_viseme(word=2, syllable=0, phoneme=0, viseme="2") == {"FINISHED"}
    assert _curve(face)(round(mid)) > 0.5


def test_holding_a_closure_closes_the_lips_earlier(face):
    rec = _record(face)
    before = _closed_frames(face, rec, 1)
    assert bpy.ops.lafal.hold_closure(word=1, syllable=0, phoneme=0, frames=3) == {"FINISHED"}
    after = _closed_frames(face, _record(face), 1)
    assert min(after) <= min(before) - 2 and max(after) == max(before)


def test_edits_survive_save_reopen_and_regenerating(face, tmp_path):
    rec = _record(face)
    w = rec["analysis"]["words"][4]
    bpy.ops.lafal.edit_span(level="word", word=4, start=_frame(rec, w["start"]) + 2, end=_frame(rec, w["end"]) + 2)
    bpy.ops.lafal.hold_closure(word=1, syllable=0, phoneme=0, frames=2)
    edited = _record(face)
    keys_edited = _curve(face)
    samples = [keys_edited(f) for f in range(1, 60)]
    path = str(tmp_path / "edited.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects["TestFace"]
    bpy.context.scene.lafal.guide_voice = False
    assert _record(obj)["edits"] == edited["edits"]
    assert bpy.ops.lafal.update_line(target="TestFace", line_id="1") == {"FINISHED"}
    assert [_curve(obj)(f) for f in range(1, 60)] == pytest.approx(samples, abs=1e-4)
    # regenerate the keys from the same text: the edits are applied again
    assert bpy.ops.lafal.generate(text=TEXT, line_id="1", start_frame=1, target="TestFace") == {"FINISHED"}
    assert _record(obj)["edits"] == edited["edits"]
    assert [_curve(obj)(f) for f in range(1, 60)] == pytest.approx(samples, abs=1e-4)


def test_a_changed_text_keeps_edits_of_unchanged_words_and_reports_the_others(face, capsys):
    bpy.ops.lafal.hold_closure(word=1, syllable=0, phoneme=0, frames=2)       # makan
    bpy.ops.lafal.set_viseme(word=2, syllable=0, phoneme=0, viseme="2")       # apel
    assert bpy.ops.lafal.generate(text="Saya makan jeruk. Ibu pulang.", line_id="1", start_frame=1) \
        == {"FINISHED"}
    rec = _record(face)
    assert [(e["kind"], e["word_text"]) for e in rec["edits"]] == [("hold", "makan")]
    cap = capsys.readouterr()
    assert "'apel'" in cap.out + cap.err


def test_update_line_reads_a_hand_edited_text(face):
    txt = timings_store.find(face, "1")
    rec = json.loads(txt.as_string())
    assert "analysis" not in rec            # no edits yet: the timings are the base
    rec["base"]["words"][2]["syllables"][0]["phonemes"][0].update(symbol="m", viseme=2)
    txt.clear()
    txt.write(json.dumps(rec))
    a = rec["base"]["words"][2]["syllables"][0]["phonemes"][0]
    mid = round(_frame(rec, 0.5 * (a["start"] + a["end"])))
    assert _curve(face)(mid) < 0.2
    assert bpy.ops.lafal.update_line() == {"FINISHED"}
    assert _curve(face)(mid) > 0.5


def test_a_broken_text_is_one_error_and_the_keys_stay(face):
    txt = timings_store.find(face, "1")
    txt.clear()
    txt.write("{ not json")
    before = [_curve(face)(f) for f in range(1, 40)]
    with pytest.raises(RuntimeError, match="not valid JSON"):
        bpy.ops.lafal.update_line()
    assert [_curve(face)(f) for f in range(1, 40)] == before


def test_dragged_word_markers_move_their_words(face):
    bpy.context.scene.lafal.markers = "WORDS"
    assert bpy.ops.lafal.generate(text=TEXT, line_id="1", start_frame=1) == {"FINISHED"}
    rec = _record(face)
    m = next(m for m in bpy.context.scene.timeline_markers if m.name.endswith(":makan"))
    m.frame += 2
    assert bpy.ops.lafal.apply_markers() == {"FINISHED"}
    rec2 = _record(face)
    assert rec2["analysis"]["words"][1]["start"] == pytest.approx(rec["analysis"]["words"][1]["start"] + 2 / 24,
                                                                 abs=1e-3)


def test_export_and_import_through_the_operators(face, tmp_path):
    out = tmp_path / "line.pg2"
    assert bpy.ops.lafal.export_timings(filepath=str(out), format="pg2") == {"FINISHED"}
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert doc["voices"][0]["name"] == "TestFace"
    assert bpy.ops.lafal.import_timings(filepath=str(out), line_id="2", start_frame=100) == {"FINISHED"}
    rec = _record(face, "2")
    assert rec["made_from"] == "import: pg2" and rec["start_frame"] == 100
    act = keys.line_action(face.data.shape_keys, "2")
    assert act is not None and act.frame_range[0] >= 99


def test_check_line_lists_problems_with_frames_and_jumps(face):
    rec = _record(face)
    rec["analysis"]["words"][3]["confidence"] = 0.1          # as the aligner marks a doubtful word
    timings_store.save(face, rec)
    assert bpy.ops.lafal.check_line() == {"FINISHED"}
    chk = _record(face)["check"]
    assert any(ln.startswith("Lips close on p/b/m: 100 %") for ln in chk["summary"])
    doubt = [p for p in chk["problems"] if p["kind"] == "confidence"]
    assert doubt and doubt[0]["frame"] == round(_frame(rec, rec["analysis"]["words"][3]["start"]))
    assert bpy.ops.lafal.jump_to_frame(frame=doubt[0]["frame"]) == {"FINISHED"}
    assert bpy.context.scene.frame_current == doubt[0]["frame"]


def test_the_panels_draw_with_and_without_a_record(face):
    from addon.ui import panel_edit
    for level in ("word", "syllable", "phoneme"):
        bpy.context.scene.lafal_edit.level = level
        obj, rec = panel_edit._record(bpy.context)
        assert rec is not None and len(list(panel_edit._units(rec["analysis"], level))) >= 5


def test_a_papagayo_file_with_two_voices_animates_each_character(ui_registered, tmp_path):
    from addon.core.analyze import analyze
    from addon.core.exchange import papagayo
    budi, siti = make_test_face("Budi"), make_test_face("Siti")
    a = json.loads(papagayo.write_pg2(analyze("Apa kabar?"), 24, voice="Budi"))
    b = json.loads(papagayo.write_pg2(analyze("Baik sekali."), 24, voice="Siti"))
    a["voices"] += b["voices"]
    a["num_voices"] = 2
    path = tmp_path / "scene.pg2"
    path.write_text(json.dumps(a), encoding="utf-8")
    bpy.context.scene.lafal.target = budi
    assert bpy.ops.lafal.import_timings(filepath=str(path), line_id="7", start_frame=1) == {"FINISHED"}
    assert [w["text"] for w in timings_store.load(budi, "7")["analysis"]["words"]] == ["apa", "kabar"]
    assert [w["text"] for w in timings_store.load(siti, "7")["analysis"]["words"]] == ["baik", "sekali"]
    assert keys.line_action(siti.data.shape_keys, "7") is not None


def test_a_copied_face_keeps_its_own_timings(face):
    bpy.ops.lafal.hold_closure(word=1, syllable=0, phoneme=0, frames=2)
    twin = face.copy()
    twin.data = face.data.copy()        # the Key, its character name and its index of texts are copied too
    bpy.context.scene.collection.objects.link(twin)
    assert bpy.ops.lafal.generate(text="Ibu pulang.", line_id="1", start_frame=1, target=twin.name) \
        == {"FINISHED"}
    mine, theirs = _record(twin), _record(face)
    assert mine["character"] != theirs["character"] and mine["edits"] == []
    assert [e["kind"] for e in theirs["edits"]] == ["hold"]
    assert timings_store.find(face, "1").name == "Lafal: TestFace 1.json"


def test_an_edit_keeps_a_shown_report_current(face):
    assert bpy.ops.lafal.check_line() == {"FINISHED"}
    assert bpy.ops.lafal.set_viseme(word=2, syllable=0, phoneme=0, viseme="2") == {"FINISHED"}
    chk = _record(face)["check"]
    assert chk["summary"][0] == "Lips close on p/b/m: 100 % of 5"   # m p b p and the forced closure


class _Layout:
    """Stands in for a UILayout: records labels and operator buttons (draw code runs headless)."""
    def __init__(self, log):
        self.log, self.scale_y, self.use_property_split, self.active = log, 1.0, False, True

    def _child(self, *a, **k):
        return _Layout(self.log)
    row = column = box = _child

    def separator(self, **k):
        pass

    def label(self, text="", **k):
        self.log.append(("label", text))

    def prop(self, data, name, **k):
        assert hasattr(data, name), name
        self.log.append(("prop", name))

    def operator(self, idname, **k):
        op = type("Op", (), {})()
        self.log.append(("op", idname, op))
        return op


def _draw(panel_cls):
    log = []
    panel = type("P", (), {"layout": _Layout(log)})()
    panel_cls.draw(panel, bpy.context)
    return log


def test_the_panels_draw_rows_with_buttons_pointing_at_units_and_problems(face):
    from addon.ui import panel_edit
    bpy.context.scene.lafal_edit.level = "phoneme"
    log = _draw(panel_edit.LAFAL_PT_edit)
    spans = [e[2] for e in log if e[0] == "op" and e[1] == "lafal.edit_span"]
    n = sum(len(s["phonemes"]) for w in _record(face)["analysis"]["words"] for s in w["syllables"])
    assert len(spans) == min(n, panel_edit.PAGE) and spans[0].level == "phoneme" and spans[0].target == "TestFace"
    assert any(e[1] == "lafal.hold_closure" for e in log if e[0] == "op")     # the m of makan
    rec = _record(face)
    rec["analysis"]["words"][3]["confidence"] = 0.1
    timings_store.save(face, rec)
    bpy.ops.lafal.check_line()
    log = _draw(panel_edit.LAFAL_PT_check)
    jumps = [e[2].frame for e in log if e[0] == "op" and e[1] == "lafal.jump_to_frame"]
    assert jumps == [round(_frame(rec, rec["analysis"]["words"][3]["start"]))]
    bpy.context.scene.lafal.line_id = "nothing"
    assert ("label", "Generate or import the line to edit its timings.") in _draw(panel_edit.LAFAL_PT_edit)


def test_long_line_ids_get_texts_of_their_own(ui_registered):
    obj = make_test_face()
    bpy.context.scene.lafal.guide_voice = False
    a, b = "adegan 12 " + "x" * 70 + " satu", "adegan 12 " + "x" * 70 + " dua"
    for lid, text in ((a, "Saya makan."), (b, "Ibu pulang.")):
        assert bpy.ops.lafal.generate(text=text, line_id=lid, start_frame=1) == {"FINISHED"}
    ta, tb = timings_store.find(obj, a), timings_store.find(obj, b)
    assert ta is not None and tb is not None and ta != tb
    assert len(ta.name.encode()) <= timings_store.MAX_NAME and ta.name.startswith("Lafal: TestFace adegan 12 ")
    assert [w["text"] for w in timings_store.load(obj, b)["base"]["words"]] == ["ibu", "pulang"]
    assert timings_store.text_name("TestFace", "1") == "Lafal: TestFace 1.json"


def test_an_impossible_edit_is_one_error_and_changes_nothing(face):
    rec = _record(face)
    before = [_curve(face)(f) for f in range(1, 40)]
    w0, w2 = rec["analysis"]["words"][0], rec["analysis"]["words"][2]
    with pytest.raises(RuntimeError, match="Cannot start"):          # over the whole word before it
        bpy.ops.lafal.edit_span(level="word", word=1, start=_frame(rec, w0["start"]), end=_frame(rec, w2["start"]))
    assert _record(face)["edits"] == [] and [_curve(face)(f) for f in range(1, 40)] == before


def test_update_line_can_move_the_line_without_reanalysing(face):
    bpy.ops.lafal.hold_closure(word=1, syllable=0, phoneme=0, frames=2)
    before = [_curve(face)(f) for f in range(1, 60)]
    assert bpy.ops.lafal.update_line(start_frame=101) == {"FINISHED"}
    rec = _record(face)
    assert rec["start_frame"] == 101 and [e["kind"] for e in rec["edits"]] == ["hold"]
    assert [_curve(face)(f + 100) for f in range(1, 60)] == pytest.approx(before, abs=1e-4)


def test_update_line_that_blender_refuses_to_write_is_one_sentence_and_changes_nothing(monkeypatch):
    """A write Blender refuses part-way (here: after the keys) leaves the line as it was, with one sentence."""
    from addon.blender import line as line_mod
    import addon
    bpy.ops.wm.read_homefile(use_empty=True)
    addon.register()
    try:
        obj = make_test_face()
        bpy.context.scene.lafal.guide_voice = False
        assert bpy.ops.lafal.generate(text="mama makan", target=obj.name, line_id="u1") == {"FINISHED"}
        key = obj.data.shape_keys
        before = [(t.name, [s.action.name for s in t.strips]) for t in key.animation_data.nla_tracks]
        real = line_mod.life_mod.after_write

        def refused(*a, **k):
            real(*a, **k)
            raise RuntimeError("Error: datablock is locked\nmore")
        monkeypatch.setattr(line_mod.life_mod, "after_write", refused)
        bpy.context.scene.lafal.line_id = "u1"
        with pytest.raises(RuntimeError, match="could not write the line \\(more\\); nothing was changed"):
            bpy.ops.lafal.update_line(line_id="u1")
        assert [(t.name, [s.action.name for s in t.strips]) for t in key.animation_data.nla_tracks] == before
    finally:
        addon.unregister()
