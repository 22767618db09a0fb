"""Issue 9 (1, 2, 7, 13): a generate run is all or nothing. When any line of a run fails while it is written (a
Blender write, the sound, the stored timings, Ctrl-C), or Esc asks for nothing to be kept, the scene is as before
the run: the earlier versions of the lines (tracks and actions, sound strips, markers, stored timings, life
tracks, captions) are back and nothing of the run is left. Esc keeping the lines done so far leaves each line
either new or as it was."""
from __future__ import annotations

import os
from types import SimpleNamespace

import pytest

bpy = pytest.importorskip("bpy")

from conftest import channel_names, make_test_face  # noqa: E402
from addon.blender import compat, keys, line, sound, timings_store  # noqa: E402
from addon.ui import job as job_mod, modal_gen  # noqa: E402

LIFE_KEYS = ["AU45_Blink_L", "AU45_Blink_R", "AU1_InnerBrowRaiser", "AU2_OuterBrowRaiser", "AU4_BrowLowerer"]
OLD = ["apa kabar", "baik sekali", "mama baca buku", "ibu pergi ke pasar", "kuku bibi"]
NEW = ["saya makan saté", "bapak membaca koran", "tolong buka pintu", "kita pergi sekarang", "mari minum teh"]


@pytest.fixture
def face(ui_registered, tmp_path):
    """A face with life keys and a head control, captions and word markers on, guide voices in tmp_path."""
    obj = make_test_face(keys=channel_names() + LIFE_KEYS)
    head = bpy.data.objects.new("Head control", None)
    bpy.context.scene.collection.objects.link(head)
    obj.parent = head
    scene = bpy.context.scene
    scene["lafal_captions"] = True
    s = scene.lafal
    s.guide_voice, s.audio_dir, s.markers, s.target = True, str(tmp_path / "voices"), "WORDS", obj
    s.text_source, s.line_id = "TEXT", "L"
    s.text_block = bpy.data.texts.new("script")
    return obj


def _script(lines):
    txt = bpy.context.scene.lafal.text_block
    txt.clear()
    txt.write("\n".join(lines))


def _tracks(idb):
    ad = idb.animation_data if idb is not None else None
    if ad is None:
        return None
    out = []
    for t in ad.nla_tracks:
        strips = []
        for s in t.strips:
            act = s.action
            fcs = sorted((fc.data_path, fc.array_index, len(fc.keyframe_points),
                          tuple(round(v, 4) for kp in list(fc.keyframe_points)[:3] for v in kp.co))
                         for fc in compat.action_fcurves(act)) if act else []
            strips.append((s.name, act.name if act else None, s.blend_type, s.extrapolation, s.frame_start,
                           s.frame_end, fcs))
        out.append((t.name, t.mute, strips))
    return out, ad.action and ad.action.name


def _strips(sc):
    if sc.sequence_editor is None:
        return None
    out = []
    for s in compat.strips(sc.sequence_editor):
        out.append((s.name, s.channel, compat.strip_span(s), s.mute, s.type, getattr(s, "text", None),
                    getattr(s, "sound", None) and s.sound.filepath,
                    tuple(sorted((k, str(s[k])) for k in s.keys()))))
    return sorted(out)


def snapshot(face) -> dict:
    """Everything a run writes, in enough detail that an old version and a new one differ."""
    scene = bpy.context.scene
    head = bpy.data.objects["Head control"]
    values = []
    for f in (1, 20, 45, 80, 130, 200, 300, 400):
        scene.frame_set(f)
        values.append(tuple(round(kb.value, 4) for kb in face.data.shape_keys.key_blocks)
                      + tuple(round(v, 4) for v in head.rotation_euler))
    vdir = scene.lafal.audio_dir
    return {
        "key": _tracks(face.data.shape_keys), "head": _tracks(head),
        "actions": sorted(a.name for a in bpy.data.actions), "sounds": sorted(s.name for s in bpy.data.sounds),
        "scenes": {sc.name: _strips(sc) for sc in bpy.data.scenes},
        "markers": sorted((m.name, m.frame) for m in scene.timeline_markers),
        "texts": {t.name: t.as_string() for t in bpy.data.texts if t.name.startswith("Lafal")},
        "range": (scene.frame_start, scene.frame_end), "sync": scene.sync_mode,
        "meshes": sorted(m.name for m in bpy.data.meshes), "shape_keys": sorted(k.name for k in bpy.data.shape_keys),
        "voices": sorted(os.listdir(vdir)) if os.path.isdir(vdir) else [],
        "values": values,
    }


def _error(**kw) -> str:
    with pytest.raises(RuntimeError) as err:
        bpy.ops.lafal.generate(**kw)
    msg = str(err.value)
    assert "Traceback" not in msg and len(msg.strip().splitlines()) == 1, msg
    return msg


def _on_third(monkeypatch, module, name, exc=RuntimeError("disk on fire")):
    """``module.name`` raises ``exc`` on its third call (the third line of the run)."""
    real, calls = getattr(module, name), []

    def wrapper(*a, **k):
        calls.append(1)
        if len(calls) == 3:
            raise exc
        return real(*a, **k)
    monkeypatch.setattr(module, name, wrapper)
    return calls


def _fill_fails_on_third_line(monkeypatch):
    """keys.fill_fcurve raises inside the third line's keys (its first F-Curve)."""
    real_write, real_fill, n = keys.write_line, keys.fill_fcurve, []

    def write_line(*a, **k):
        n.append(1)
        return real_write(*a, **k)

    def fill(*a, **k):
        if len(n) == 3:
            raise RuntimeError("Blender refused the F-Curve")
        return real_fill(*a, **k)
    monkeypatch.setattr(keys, "write_line", write_line)
    monkeypatch.setattr(keys, "fill_fcurve", fill)


FAILURES = {
    "fill_fcurve": _fill_fails_on_third_line,
    "sound.add_line": lambda mp: _on_third(mp, sound, "add_line"),
    "timings_store.remember": lambda mp: _on_third(mp, timings_store, "remember", OSError(28, "No space left")),
    "keys_valueerror": lambda mp: _on_third(mp, keys, "write_line", ValueError("odd value")),
}


@pytest.mark.parametrize("failure", list(FAILURES))
def test_a_line_failing_part_way_leaves_every_earlier_version_in_place(face, monkeypatch, failure):
    _script(OLD)
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    before = snapshot(face)
    assert len(keys.line_ids(face.data.shape_keys)) == 5 and before["markers"] and before["sounds"]
    _script(NEW)
    FAILURES[failure](monkeypatch)
    msg = _error()
    assert "line L.3" in msg and "nothing was kept" in msg, msg       # which line, and that nothing changed
    assert snapshot(face) == before


@pytest.mark.parametrize("failure", ["fill_fcurve", "sound.add_line", "timings_store.remember"])
def test_a_first_run_failing_part_way_leaves_the_scene_as_it_was(face, monkeypatch, failure):
    _script(NEW)
    before = snapshot(face)
    FAILURES[failure](monkeypatch)
    _error()
    assert snapshot(face) == before
    assert not face.data.shape_keys.animation_data or not len(face.data.shape_keys.animation_data.nla_tracks)


def test_ctrl_c_in_a_run_takes_back_the_run_and_is_raised(face, monkeypatch):
    _script(OLD)
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    before = snapshot(face)
    _script(NEW)
    _on_third(monkeypatch, sound, "add_line", KeyboardInterrupt())
    fake = SimpleNamespace(text="", target="", line_id="", audio="", preset="", blend="ADD", step=1,
                           properties=SimpleNamespace(is_property_set=lambda name: False))
    job = job_mod.GenerateJob(bpy.context.scene, bpy.types.LAFAL_OT_generate._items(fake, bpy.context), 24.0, 1)
    with pytest.raises(KeyboardInterrupt):
        job.step(n=job.total)
    assert snapshot(face) == before


def test_a_failure_while_the_earlier_versions_are_set_aside_loses_none_of_them(face, monkeypatch):
    from addon.blender import transaction
    _script(OLD)
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    before = snapshot(face)
    _script(NEW)
    monkeypatch.setattr(transaction.Run, "_park_strips", lambda self: (_ for _ in ()).throw(MemoryError()))
    _error()
    assert snapshot(face) == before


def test_a_commit_that_fails_still_finishes_the_run_with_a_warning(face, monkeypatch):
    from addon.blender import transaction
    _script(OLD)
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    _script(NEW)
    monkeypatch.setattr(transaction.Run, "commit", lambda self, done=None: (_ for _ in ()).throw(ValueError("x")))
    assert bpy.ops.lafal.generate() == {"FINISHED"}             # one undo step holds the run
    recs = [timings_store.load(face, f"L.{i}")["text"] for i in range(1, 6)]
    assert recs == NEW


def test_a_start_frame_overflow_on_line_3_is_refused_before_any_write(face, monkeypatch):
    _script(OLD)
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    before = snapshot(face)
    _script(NEW)
    writes = []
    real = keys.write_line
    monkeypatch.setattr(keys, "write_line", lambda *a, **k: writes.append(1) or real(*a, **k))
    # lines follow each other: line 3 of 5 is the first to start past Blender's last frame
    msg = _error(start_frame=line.MAX_FRAME - 60)
    assert "frame range" in msg
    assert writes == []
    assert snapshot(face) == before


def _override_with_linked_mesh(tmp_path):
    make_test_face("LinkedFace")
    lib = tmp_path / "lib.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(lib))
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(str(lib), link=True) as (_, dst):
        dst.objects = ["LinkedFace"]
    bpy.context.scene.collection.objects.link(dst.objects[0])
    obj = dst.objects[0].override_create(remap_local_usages=True)
    assert obj.data.library is not None
    return obj


def test_a_lone_write_that_fails_takes_its_mesh_override_back(ui_registered, tmp_path, monkeypatch):
    from addon.blender import mapping
    obj = _override_with_linked_mesh(tmp_path)
    meshes = sorted((m.name, m.library is not None) for m in bpy.data.meshes)
    rows = line.mapped_rows(obj, mapping.automap(obj.data.shape_keys.key_blocks.keys()))
    p = line.plan(line.LineRequest("u", "apa kabar"), 24.0)
    monkeypatch.setattr(timings_store, "remember", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("no")))
    with pytest.raises(RuntimeError):
        line.write(bpy.context.scene, obj, p, rows)
    assert obj.data.library is not None
    assert sorted((m.name, m.library is not None) for m in bpy.data.meshes) == meshes


def test_make_editable_is_undone_when_a_later_step_fails(ui_registered, tmp_path, monkeypatch):
    make_test_face("LinkedFace")
    lib = tmp_path / "lib.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(lib))
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(str(lib), link=True) as (_, dst):
        dst.objects = ["LinkedFace"]
    bpy.context.scene.collection.objects.link(dst.objects[0])
    obj = dst.objects[0].override_create(remap_local_usages=True)
    assert obj.data.library is not None
    s = bpy.context.scene.lafal
    s.guide_voice, s.target = False, obj
    meshes = sorted((m.name, m.library is not None) for m in bpy.data.meshes)
    keys_before = sorted(k.name for k in bpy.data.shape_keys)
    _on_third(monkeypatch, timings_store, "remember")
    s.text_source, s.line_id, s.text_block = "TEXT", "L", bpy.data.texts.new("script")
    _script(NEW)
    _error()
    assert obj.data.library is not None                       # the mesh is the linked one again
    assert sorted((m.name, m.library is not None) for m in bpy.data.meshes) == meshes
    assert sorted(k.name for k in bpy.data.shape_keys) == keys_before


def _scene_state():
    """Every character's tracks, the strips, markers, stored timings and sounds (for runs over several faces)."""
    scene = bpy.context.scene
    return {"keys": {k.name: _tracks(k) for k in bpy.data.shape_keys},
            "actions": sorted(a.name for a in bpy.data.actions), "sounds": sorted(s.name for s in bpy.data.sounds),
            "scenes": {sc.name: _strips(sc) for sc in bpy.data.scenes},
            "markers": sorted((m.name, m.frame) for m in scene.timeline_markers),
            "texts": {t.name: t.as_string() for t in bpy.data.texts if t.name.startswith("Lafal")},
            "range": (scene.frame_start, scene.frame_end)}


def test_one_line_regenerated_and_failing_keeps_its_earlier_version(face, monkeypatch):
    bpy.context.scene.lafal.text_source = "FIELD"
    assert bpy.ops.lafal.generate(text="apa kabar", line_id="one") == {"FINISHED"}
    before = snapshot(face)
    monkeypatch.setattr(timings_store, "remember", lambda *a, **k: (_ for _ in ()).throw(OSError(28, "disk full")))
    assert "disk full" in _error(text="baik sekali hari ini", line_id="one")
    assert snapshot(face) == before


def test_a_script_of_two_speakers_failing_part_way_leaves_both_as_they_were(face, monkeypatch):
    siti, budi = make_test_face("Siti"), make_test_face("Budi")
    bpy.context.scene.lafal.target = siti
    _script([f"{'Siti' if i % 2 else 'Budi'}: {t}" for i, t in enumerate(OLD)])
    assert bpy.ops.lafal.generate() == {"FINISHED"}
    assert keys.line_ids(siti.data.shape_keys) and keys.line_ids(budi.data.shape_keys)
    before = _scene_state()
    _script([f"{'Siti' if i % 2 else 'Budi'}: {t}" for i, t in enumerate(NEW)])
    _on_third(monkeypatch, sound, "add_line")
    _error()
    assert _scene_state() == before


# the modal run (a long script from the UI) ---------------------------------------------------------------------
class _WM:
    def progress_update(self, v):
        pass

    def event_timer_remove(self, timer):
        pass

    def progress_end(self):
        pass


class _Op:
    text = target = line_id = audio = preset = ""
    blend = "ADD"
    step = 1
    properties = SimpleNamespace(is_property_set=lambda name: False)

    def __init__(self):
        self.reports = []

    def report(self, level, msg):
        self.reports.append((next(iter(level)), msg))

    def _finish(self, context, job):
        return bpy.types.LAFAL_OT_generate._finish(self, context, job)


def _modal(events, on_cancel):
    ctx = SimpleNamespace(window_manager=_WM(), workspace=None, scene=bpy.context.scene)
    ctx.scene.lafal.on_cancel = on_cancel
    op = _Op()
    job = job_mod.GenerateJob(ctx.scene, bpy.types.LAFAL_OT_generate._items(op, bpy.context), 24.0, 1)
    modal_gen._jobs[id(op)] = (job, "timer")
    result = None
    for ev in events:
        result = modal_gen.modal(op, ctx, SimpleNamespace(type=ev))
        if result not in ({"RUNNING_MODAL"}, {"PASS_THROUGH"}):
            break
    return op, result


def _long(words, n=20):
    return [words[i % len(words)] + (" lagi" * (i // len(words))) for i in range(n)]


@pytest.fixture
def long_face(face):
    bpy.context.scene.lafal.guide_voice = False
    _script(_long(OLD))
    assert bpy.ops.lafal.generate() == {"FINISHED"}      # no window: at once
    return face


def test_esc_keeping_nothing_brings_back_the_earlier_versions(long_face):
    before = snapshot(long_face)
    _script(_long(NEW))
    op, result = _modal(["TIMER", "TIMER", "ESC"], "NONE")
    assert result == {"CANCELLED"}
    assert snapshot(long_face) == before


def test_an_error_part_way_through_a_modal_run_brings_back_the_earlier_versions(long_face, monkeypatch):
    before = snapshot(long_face)
    _script(_long(NEW))
    _on_third(monkeypatch, timings_store, "remember")
    op, result = _modal(["TIMER"] * 5, "KEEP")
    assert result == {"CANCELLED"} and op.reports[0][0] == "ERROR"
    assert len([r for r in op.reports if r[0] == "ERROR"]) == 1
    assert snapshot(long_face) == before


def test_ctrl_c_in_a_modal_run_takes_it_back_and_ends_the_timer(long_face, monkeypatch):
    before = snapshot(long_face)
    _script(_long(NEW))
    _on_third(monkeypatch, timings_store, "remember", KeyboardInterrupt())
    with pytest.raises(KeyboardInterrupt):
        _modal(["TIMER"] * 5, "KEEP")
    assert not modal_gen._jobs
    assert snapshot(long_face) == before


def test_esc_keeping_the_lines_done_leaves_each_line_new_or_as_it_was(long_face):
    key = long_face.data.shape_keys
    old_text = {lid: timings_store.load(long_face, lid)["text"] for lid in keys.line_ids(key)}
    old_markers = sorted((m.name, m.frame) for m in bpy.context.scene.timeline_markers if m.name.split(":")[0]
                         in {f"TestFace/L.{i}" for i in range(17, 21)})
    _script(_long(NEW))
    op, result = _modal(["TIMER", "TIMER", "ESC"], "KEEP")
    assert result == {"FINISHED"}
    assert sorted(keys.line_ids(key)) == sorted(f"L.{i}" for i in range(1, 21))
    new = _long(NEW)
    for i in range(1, 21):
        rec = timings_store.load(long_face, f"L.{i}")
        assert rec["text"] == (new[i - 1] if i <= 16 else old_text[f"L.{i}"]), i
    # one track per line, none muted, no parked leftovers
    tracks = [t for t in key.animation_data.nla_tracks if t.name.startswith("Lafal: L.")]
    assert len(tracks) == 20 and not any(t.mute for t in tracks)
    assert len({a.name for a in bpy.data.actions if a.get(keys.LINE_PROP, "").startswith("L.")}) == 20
    assert old_markers and all(m in {(m.name, m.frame) for m in bpy.context.scene.timeline_markers}
                               for m in old_markers)
    msg = " ".join(m for _, m in op.reports)
    assert "16 of 20" in msg and "L.1" in msg and "L.16" in msg
