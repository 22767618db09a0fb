"""coart.keys emulates Blender's auto-clamped Bézier F-curves (issue 3 item 6). Check it against real F-curves:
write each channel's keys as Bézier keys with auto-clamped handles and compare ``fcurve.evaluate(f)`` with the
per-frame curve the keys were simplified from: within the stated tolerance (exact on closure frames) and never
outside [0, intensity]."""
import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from addon.core.analyze import analyze  # noqa: E402
from addon.core.coart import animate, keys, make_controls, run_passes, targets  # noqa: E402

SENTENCES = ["ibu membuatkan susu buat adik setiap pagi dan malam", "fakta video favorit",
             "bibi sedang mencuci baju di kamar mandi"]


def _key_owner():
    """A mesh with one shape key per channel; the F-curve collection of its Key's action (via the compat module)."""
    mesh = bpy.data.meshes.new("M")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
    obj = bpy.data.objects.new("M", mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.shape_key_add(name="Basis")
    for ch in targets.channels():
        obj.shape_key_add(name=ch, from_mix=False).value = 0.0
    key = mesh.shape_keys
    from addon.blender import compat  # 4.5 LTS and 5.0 differ here
    act, slot = compat.new_action_for(key, "coart")
    compat.assign_action(key.animation_data_create(), act, slot)
    return compat.fcurve_collection(act, slot)


def _fcurve(cb, name, kl):
    """The add-on's own bulk writer, so the test checks what users get."""
    from addon.blender.keys import fill_fcurve
    kl = np.asarray(kl, np.float64)
    return fill_fcurve(cb, f'key_blocks["{name}"].value', kl[:, 0], kl[:, 1])


@pytest.mark.parametrize("fps", (24.0, 30.0))
@pytest.mark.parametrize("intensity", (1.0, 0.6))
@pytest.mark.parametrize("text", SENTENCES)
def test_blender_bezier_matches_per_frame_curve(text, fps, intensity):
    an = analyze(text)
    c = make_controls(intensity=intensity)
    anim = animate(an, fps=fps, intensity=intensity)
    r = run_passes(an, fps, 1, c)
    frames, values, mandatory = r["frames"], np.round(r["values"], keys.DECIMALS), r["mandatory"]
    cb = _key_owner()
    worst = 0.0
    for j, name in enumerate(targets.channels()):
        kl = anim["channels"][name]
        fc = _fcurve(cb, name, kl)
        kp = fc.keyframe_points[len(kl) // 2]
        assert kp.handle_left_type == 'AUTO_CLAMPED' and kp.interpolation == 'BEZIER'
        got = np.array([fc.evaluate(float(f)) for f in frames])
        tol = np.where(mandatory[:, j], 1e-4, c.tolerance) + 1e-5  # float32 keys
        err = np.abs(got - values[:, j])
        worst = max(worst, float(err.max()))
        assert (err <= tol).all(), (name, int(frames[np.argmax(err - tol)]), float(err.max()))
        # between the frames too: no overshoot anywhere on the drawn curve
        fine = np.array([fc.evaluate(float(f)) for f in np.arange(frames[0], frames[-1], 0.25)])
        assert fine.min() >= -1e-5 and fine.max() <= intensity + 1e-5, name
        # and our emulation agrees with Blender's curve
        emu = keys.evaluate(np.array(kl)[:, 0], np.array(kl)[:, 1], frames.astype(float))
        assert np.abs(emu - got).max() <= 1e-4, (name, float(np.abs(emu - got).max()))
    print(f"{text[:20]} fps={fps:g} I={intensity}: largest |Blender - per-frame| = {worst:.4f}")
