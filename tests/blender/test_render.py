"""A 64×64 Workbench render: the mouth region differs between a bilabial frame and an open-vowel frame."""
import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from conftest import make_test_face  # noqa: E402
from addon.blender import compat, face as face_mod  # noqa: E402


def _scene_with_face():
    if face_mod.available():
        bpy.ops.wm.open_mainfile(filepath=str(face_mod.asset_path()))
        obj = bpy.data.objects.get(face_mod.FACE_OBJECT)
        if obj is not None and bpy.context.scene.camera is not None:
            return obj
        bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_test_face("LafalFace")
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(cam)
    cam.location, cam.rotation_euler = (0, -4, 0), (1.5708, 0, 0)
    bpy.context.scene.camera = cam
    return obj


def mouth_box(obj, res):
    """Pixel box (x0, x1, y0, y1) around the vertices the jaw shape key moves, seen from the scene camera."""
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector
    kb = obj.data.shape_keys.key_blocks
    n = len(obj.data.vertices)
    base, jaw = np.empty(3 * n), np.empty(3 * n)
    kb["Basis"].data.foreach_get("co", base)
    kb["AU26_JawDrop"].data.foreach_get("co", jaw)
    moved = np.linalg.norm((jaw - base).reshape(-1, 3), axis=1) > 1e-4
    pts = []
    scene = bpy.context.scene
    for i in np.flatnonzero(moved)[::max(1, moved.sum() // 400)]:
        for co in (base.reshape(-1, 3)[i], jaw.reshape(-1, 3)[i]):
            p = world_to_camera_view(scene, scene.camera, obj.matrix_world @ Vector(co))
            pts.append((p.x, p.y))
    pts = np.clip(np.array(pts), 0, 1) * (res - 1)
    x0, y0 = np.floor(pts.min(0)).astype(int)
    x1, y1 = np.ceil(pts.max(0)).astype(int) + 1
    return x0, x1, y0, y1


def _render(frame, path, res=64):
    scene = bpy.context.scene
    scene.frame_set(frame)
    scene.render.engine = compat.resolve_engine(scene, "workbench")
    scene.render.resolution_x = scene.render.resolution_y = res
    scene.render.resolution_percentage = 100
    compat.set_image_output(scene, str(path))
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(str(path))
    px = np.empty(res * res * img.channels, np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    return px.reshape(res, res, -1)[..., :3]  # rows bottom-up, like camera-view y


def test_mouth_differs_between_bilabial_and_open_vowel(ui_registered, tmp_path):
    from addon.blender import line
    obj = _scene_with_face()
    scene = bpy.context.scene
    s = scene.lafal
    s.guide_voice, s.target = False, obj
    # reuse the operator's own plan to find phoneme frames
    req = line.LineRequest(line_id="r", text="mama baca", start_frame=1)
    plan = line.plan(req, scene.render.fps)
    assert bpy.ops.lafal.generate(text="mama baca", line_id="r", start_frame=1) == {"FINISHED"}
    # the mouth leads the sound: look for the closed frame of the first m and the widest frame of an a
    jaw_curve = dict(map(tuple, plan.animation["channels"]["AU26_JawDrop"]))
    lead = plan.animation.get("controls", {}).get("anticipation", 0.04) * scene.render.fps
    def frames(viseme):
        return [f for p in plan.animation["phonemes"] if p["viseme"] == viseme
                for f in range(int(p["start_frame"] - lead), int(p["end_frame"]) + 1) if f in jaw_curve]
    b_frame = min(frames(2)[:3], key=jaw_curve.get)     # first m
    a_frame = max(frames(1), key=jaw_curve.get)         # the widest a
    b = _render(b_frame, tmp_path / "b.png")
    a = _render(a_frame, tmp_path / "a.png")
    x0, x1, y0, y1 = mouth_box(obj, 64)
    diff = np.abs(a[y0:y1, x0:x1] - b[y0:y1, x0:x1]).max(axis=2)
    assert diff.size and (diff > 0.05).mean() > 0.02, (b_frame, a_frame, (x0, x1, y0, y1))
    jaw = obj.data.shape_keys.key_blocks["AU26_JawDrop"]
    scene.frame_set(a_frame)
    open_jaw = jaw.value
    scene.frame_set(b_frame)
    assert open_jaw > jaw.value
