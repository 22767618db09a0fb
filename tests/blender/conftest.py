"""Shared fixtures for the bpy tests: skip without bpy, reset the file between tests, a test face."""
from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SENTENCES = ROOT / "tests" / "data" / "table5_sentences.txt"

try:
    import bpy  # noqa: F401
except ImportError:  # core tests still run without bpy
    bpy = None

# Modules that need bpy start with ``bpy = pytest.importorskip("bpy")``; the manifest test runs without it.


@pytest.fixture(autouse=True)
def empty_file():
    if bpy is not None:
        bpy.ops.wm.read_homefile(use_empty=True)
    yield


@pytest.fixture
def ui_registered():
    import addon
    addon.register()
    yield
    addon.unregister()


def channel_names():
    from addon.core import tables
    return [r["channel"] for r in tables.load("channels")]


def make_test_face(name="TestFace", keys=None):
    """A 10×10 grid in XZ (facing -Y) with one shape key per channel: the lower half drops for the jaw channels,
    the middle rows close for pressor/tightener, the corners move for the rest."""
    import bmesh
    from mathutils import Matrix
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=10, y_segments=10, size=1.0)
    bmesh.ops.rotate(bm, verts=bm.verts, cent=(0, 0, 0), matrix=Matrix.Rotation(1.5708, 3, "X"))
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.shape_key_add(name="Basis")
    for ch in (keys if keys is not None else channel_names()):
        kb = obj.shape_key_add(name=ch, from_mix=False)
        kb.value = 0.0
        for v in kb.data:
            x, z = v.co.x, v.co.z
            if ch in ("AU26_JawDrop", "AU27_MouthStretch", "jawOpen") and z < 0:
                v.co.z -= 0.6 * (1 - abs(x))
            elif ch in ("AU24_LipPressor", "AU23_LipTightener") and abs(z) < 0.3:
                v.co.z *= 0.2
            elif abs(x) > 0.6:
                v.co.x *= 1.05
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def sentences():
    return [s.strip() for s in SENTENCES.read_text(encoding="utf-8").splitlines()
            if s.strip() and not s.startswith("#")]
