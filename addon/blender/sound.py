"""The dialogue line's sound strip in the sequencer (data API; the operator fails headless)."""
from __future__ import annotations

import os

import bpy

from . import compat

PREFIX = "Lafal: "
LINE_PROP = "lafal_line"


def strip_name(line_id: str) -> str:
    return PREFIX + str(line_id)


def _free_channel(se, frame_start: int, frame_end: int) -> int:
    busy = set()
    for s in compat.strips(se):
        if s.frame_final_start < frame_end and s.frame_final_end > frame_start:
            busy.add(s.channel)
    ch = 1
    while ch in busy:
        ch += 1
    return ch


def remove_line(scene, line_id: str) -> bool:
    se = scene.sequence_editor
    if se is None:
        return False
    found = False
    for s in list(compat.strips(se)):
        if s.name == strip_name(line_id) or s.get(LINE_PROP) == str(line_id):
            sound = getattr(s, "sound", None)
            compat.strips(se).remove(s)
            if sound is not None and sound.users == 0:
                bpy.data.sounds.remove(sound)
            found = True
    return found


def add_line(scene, line_id: str, filepath: str, frame_start: int, duration_s: float | None = None):
    """Replace the line's sound strip: ``filepath`` at ``frame_start``. Returns the strip."""
    remove_line(scene, line_id)
    se = scene.sequence_editor_create()
    fps = scene.render.fps / scene.render.fps_base
    guess = int(round((duration_s or 1.0) * fps)) + 1
    channel = _free_channel(se, frame_start, frame_start + guess)
    strip = compat.strips(se).new_sound(strip_name(line_id), os.path.abspath(filepath), channel, int(frame_start))
    strip[LINE_PROP] = str(line_id)
    if getattr(strip, "sound", None) is not None:
        strip.sound.use_memory_cache = True
    scene.sync_mode = "AUDIO_SYNC"
    return strip


def default_audio_dir(package: str | None = None) -> str:
    """Where the guide voice goes: beside the saved .blend, else the extension's user folder, else a temp folder.

    Never the add-on's own folder (it is replaced on upgrade and may be read-only)."""
    if bpy.data.filepath:
        return os.path.join(os.path.dirname(bpy.path.abspath(bpy.data.filepath)), "lafal_audio")
    if package and package.startswith("bl_ext."):
        base = ".".join(package.split(".")[:3])
        try:
            return bpy.utils.extension_path_user(base, path="audio", create=True)
        except (ValueError, OSError):
            pass
    import tempfile
    return os.path.join(tempfile.gettempdir(), "lafal_audio")
