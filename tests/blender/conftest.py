"""Shared fixtures for the bpy tests: skip without bpy, reset the file between tests, a test face, and
stand-ins for core modules that are not built yet (used only when the real one cannot be imported)."""
from __future__ import annotations

import importlib
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SENTENCES = ROOT / "tests" / "data" / "table5_sentences.txt"

try:
    import bpy  # noqa: F401
except ImportError:  # core tests still run without bpy
    bpy = None

# Modules that need bpy start with ``bpy = pytest.importorskip("bpy")``; the manifest test runs without it.


def _real(name: str):
    try:
        return importlib.import_module(f"addon.core.{name}")
    except Exception:
        return None


# --- stand-ins (only if the real module is missing) -------------------------------------------------------------------
_VIS = {**{c: 2 for c in "pbm"}, **{c: 1 for c in "ah"}, **{c: 3 for c in "dtnlr"}, **{c: 4 for c in "ouw"},
        **{c: 5 for c in "kg"}, **{c: 6 for c in "cjsiz"}, **{c: 7 for c in "y"}, **{c: 8 for c in "fv"}, "e": 9}


def _fake_analyze(text, rate=1.0, lexicon=None):
    from addon.core.errors import LafalInputError
    words_txt = [w for w in text.lower().split() if any(ch.isalpha() for ch in w)]
    if not words_txt:
        raise LafalInputError("There is nothing to speak in the text.")
    t, words = 0.1, []
    for w in words_txt:
        phs = []
        for ch in w:
            if ch.isalpha():
                d = 0.08 / rate
                phs.append({"symbol": ch, "viseme": _VIS.get(ch, 3), "start": t, "end": t + d})
                t += d
        words.append({"text": w, "source": [0, len(w)], "start": phs[0]["start"], "end": phs[-1]["end"],
                      "syllables": [{"text": w, "pattern": "CV", "start": phs[0]["start"], "end": phs[-1]["end"],
                                     "phonemes": phs}]})
        t += 0.05
    return {"text": text, "duration": t + 0.1, "words": words, "pauses": []}


def _fake_animate(analysis, fps=24, start_frame=1, **controls):
    from addon.core import tables
    chans = [r["channel"] for r in tables.load("channels")]
    phs = [p for w in analysis["words"] for s in w["syllables"] for p in s["phonemes"]]
    out = {c: [[float(start_frame), 0.0]] for c in chans}
    frames = []
    for p in phs:
        f = start_frame + (p["start"] + p["end"]) / 2 * fps
        jaw = {1: 0.8, 2: 0.05, 4: 0.3}.get(p["viseme"], 0.3) * controls.get("jaw", 1.0)
        press = 1.0 if p["viseme"] == 2 else 0.0
        for c in chans:
            v = jaw if c == "AU26_JawDrop" else press if c in ("AU24_LipPressor", "AU23_LipTightener") else \
                0.4 if (c == "AU25_LipsPart" and p["viseme"] != 2) else 0.1 if c == "AU12_LipCornerPuller" else 0.0
            out[c].append([f, v])
        w = [0.0] * 10
        w[p["viseme"]] = 1.0
        frames.append({"frame": int(round(f)), "weights": w})
    end = start_frame + analysis["duration"] * fps
    for c in chans:
        out[c].append([end, 0.0])
    return {"fps": fps, "start_frame": start_frame, "channels": out,
            "phonemes": [{"symbol": p["symbol"], "viseme": p["viseme"], "start_frame": start_frame + p["start"] * fps,
                          "end_frame": start_frame + p["end"] * fps} for p in phs], "frames": frames}


def install_core_standins():
    import addon.core as core
    if _real("analyze") is None or not hasattr(_real("analyze"), "analyze"):
        mod = types.ModuleType("addon.core.analyze")
        mod.analyze = _fake_analyze
        mod.LAFAL_STANDIN = True
        sys.modules["addon.core.analyze"] = mod
        core.analyze = mod
    if _real("coart") is None or not hasattr(_real("coart"), "animate"):
        mod = types.ModuleType("addon.core.coart")
        mod.animate = _fake_animate
        mod.LAFAL_STANDIN = True
        sys.modules["addon.core.coart"] = mod
        core.coart = mod


@pytest.fixture(scope="session", autouse=True)
def _core_standins():
    install_core_standins()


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
