"""The bundled Lafal face (assets/face.blend, built by tools/build_face.py): locate and append it."""
from __future__ import annotations

from pathlib import Path

import bpy

FACE_OBJECT = "LafalFace"


def asset_path() -> Path:
    # addon/blender/face.py → <package root>/assets/face.blend (same layout in the repo and in the built zip).
    return Path(__file__).resolve().parents[2] / "assets" / "face.blend"


def available() -> bool:
    return asset_path().is_file()


def append_face(context=None):
    """Append every object of the face file into the scene (collection 'Lafal face'); return the face object."""
    path = asset_path()
    if not path.is_file():
        raise FileNotFoundError(f"The bundled face is missing ({path}).")
    scene = (context or bpy.context).scene
    with bpy.data.libraries.load(str(path), link=False) as (src, dst):
        dst.objects = list(src.objects)
    coll = bpy.data.collections.new("Lafal face")
    scene.collection.children.link(coll)
    face = None
    for obj in dst.objects:
        if obj is None:
            continue
        coll.objects.link(obj)
        if obj.name.startswith(FACE_OBJECT) and obj.type == "MESH" and face is None:
            face = obj
        if obj.type == "CAMERA" and scene.camera is None:
            scene.camera = obj
    if face is None:
        face = next((o for o in dst.objects if o and o.type == "MESH" and o.data.shape_keys), None)
    return face
