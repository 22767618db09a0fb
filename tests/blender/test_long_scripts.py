"""Long scripts: generate runs in steps (a timer drives them from the UI), Esc keeps the lines done so far or none,
an error part-way removes what the run wrote."""
from types import SimpleNamespace

import pytest

bpy = pytest.importorskip("bpy")

from addon.blender import keys  # noqa: E402
from addon.ui import job as job_mod, modal_gen  # noqa: E402
from conftest import make_test_face  # noqa: E402

WORDS = ["apa kabar", "baik sekali", "mama baca buku", "ibu pergi ke pasar", "kuku bibi"]


@pytest.fixture
def script(ui_registered):
    obj = make_test_face()
    txt = bpy.data.texts.new("long")
    txt.write("\n".join(WORDS[i % len(WORDS)] for i in range(20)))
    s = bpy.context.scene.lafal
    s.guide_voice, s.text_source, s.text_block, s.line_id, s.target = False, "TEXT", txt, "L", obj
    return obj


class FakeWM:
    def __init__(self):
        self.progress = []

    def progress_update(self, v):
        self.progress.append(v)

    def event_timer_remove(self, timer):
        self.removed = timer

    def progress_end(self):
        pass


class FakeOp:
    """The operator's properties as a script leaves them (all unset) and its reports."""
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


def _run(obj, events, on_cancel="KEEP"):
    """Drive modal() as Blender would: timer events, perhaps an Esc."""
    ctx = SimpleNamespace(window_manager=FakeWM(), workspace=None, scene=bpy.context.scene)
    ctx.scene.lafal.on_cancel = on_cancel
    fake = FakeOp()
    job = job_mod.GenerateJob(ctx.scene, bpy.types.LAFAL_OT_generate._items(fake, bpy.context), 24.0, 1)
    modal_gen._jobs[id(fake)] = (job, "timer")
    result = None
    for ev in events:
        result = modal_gen.modal(fake, ctx, SimpleNamespace(type=ev))
        if result != {"RUNNING_MODAL"} and result != {"PASS_THROUGH"}:
            break
    return job, fake, ctx, result


def test_timer_steps_run_every_line_with_progress(script):
    job, op, ctx, result = _run(script, ["TIMER"] * 10)
    assert result == {"FINISHED"}
    assert len(keys.line_ids(script.data.shape_keys)) == 20
    assert ctx.window_manager.progress == [8, 16]     # one update per step of BATCH lines
    assert id(op) not in modal_gen._jobs


def test_esc_keeps_the_lines_done_so_far(script):
    job, op, ctx, result = _run(script, ["TIMER", "MOUSEMOVE", "TIMER", "ESC"])
    assert result == {"FINISHED"}                     # one undo step holds the kept lines
    assert keys.line_ids(script.data.shape_keys) == [f"L.{i}" for i in range(1, 17)]
    assert any("16 of 20" in m for _, m in op.reports)


def test_esc_can_keep_nothing(script):
    job, op, ctx, result = _run(script, ["TIMER", "TIMER", "ESC"], on_cancel="NONE")
    assert result == {"CANCELLED"}
    assert keys.line_ids(script.data.shape_keys) == []


def test_an_error_part_way_removes_what_the_run_wrote(script):
    txt = bpy.context.scene.lafal.text_block
    txt.clear()
    txt.write("\n".join(["apa kabar"] * 10 + ["!!! ???"] + ["baik"] * 5))   # line 11 has nothing to say
    job, op, ctx, result = _run(script, ["TIMER"] * 5)
    assert result == {"CANCELLED"} and op.reports[0][0] == "ERROR"
    assert keys.line_ids(script.data.shape_keys) == []


def test_invoke_without_a_window_runs_at_once(script):
    assert bpy.ops.lafal.generate("INVOKE_DEFAULT") == {"FINISHED"}
    assert len(keys.line_ids(script.data.shape_keys)) == 20


@pytest.fixture
def with_workers(monkeypatch):
    from addon.core import workers
    monkeypatch.setattr(job_mod, "WORKERS_FROM", 2)
    monkeypatch.setenv("LAFAL_WORKERS", "2")
    probe = workers.Pool.start(1)
    if probe is None:
        pytest.skip("no worker process could be started here")
    probe.close()


def _key_values(obj):
    sc = bpy.context.scene
    out = []
    for f in range(sc.frame_start, sc.frame_end + 1):
        sc.frame_set(f)
        out.append([kb.value for kb in obj.data.shape_keys.key_blocks[1:]])
    return out


def test_timer_steps_with_workers_write_what_they_write_without(script, with_workers, monkeypatch):
    job, op, ctx, result = _run(script, ["TIMER"] * 10)
    assert result == {"FINISHED"} and job.ahead is not None and job.pool is None   # it had workers, now closed
    assert len(keys.line_ids(script.data.shape_keys)) == 20
    got = _key_values(script)
    assert bpy.ops.lafal.clear(all_lines=True) == {"FINISHED"}
    monkeypatch.setenv("LAFAL_WORKERS", "0")
    job, op, ctx, result = _run(script, ["TIMER"] * 10)
    assert result == {"FINISHED"} and job.ahead is None
    assert _key_values(script) == got


def test_esc_with_workers_keeps_the_lines_done_so_far_and_stops_them(script, with_workers):
    job, op, ctx, result = _run(script, ["TIMER", "MOUSEMOVE", "TIMER", "ESC"])
    assert result == {"FINISHED"} and job.pool is None and job.next is None
    assert keys.line_ids(script.data.shape_keys) == [f"L.{i}" for i in range(1, 17)]
