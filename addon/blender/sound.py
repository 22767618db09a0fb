"""The dialogue line's sound strip in the sequencer (data API; the operator fails headless).

A strip belongs to one character and one line: it carries ``lafal_character`` and ``lafal_line`` custom
properties and is found by them (its name is only for people), so two faces with the same line id never touch
each other's sound. Paths are stored relative to the .blend once it is saved; guide voices (``lafal_guide``)
are copied into ``lafal_audio/`` beside the .blend when it is saved somewhere new (see ``on_save_pre``).
"""
from __future__ import annotations

import hashlib
import os
import shutil

import bpy
import numpy as np

from . import compat, scene as scene_mod
from .keys import LINE_PROP, PREFIX

CHAR_PROP = "lafal_character"
GUIDE_PROP = "lafal_guide"
AUDIO_FOLDER = "lafal_audio"
RECORD = "lafal_strips"   # on the scene: {hash of character + line: strip name, "complete": every strip recorded}


def strip_name(line_id: str, character: str = "") -> str:
    return f"{PREFIX}{character}: {line_id}" if character else PREFIX + str(line_id)


def _free_channel(se, frame_start: int, frame_end: int) -> int:
    coll = compat.strips(se)
    n = len(coll)
    if not n:
        return 1
    cols = {}
    for attr in (compat.STRIP_START, compat.STRIP_END, "channel"):   # one C loop each, not n Python reads
        cols[attr] = np.empty(n, dtype=np.int32)
        coll.foreach_get(attr, cols[attr])
    over = (cols[compat.STRIP_START] < frame_end) & (cols[compat.STRIP_END] > frame_start)
    busy = set(cols["channel"][over].tolist())
    ch = 1
    while ch in busy:
        ch += 1
    return ch


def _mine(strip, line_id, character) -> bool:
    if strip.get(LINE_PROP) != str(line_id):
        return False
    # strips written before characters existed carry no character: they match any
    return character is None or strip.get(CHAR_PROP) in (None, character)


def _record_key(line_id, character) -> str:
    # ID-property names stop at 63 bytes; ids may be longer
    return hashlib.sha1(f"{character}\x1f{line_id}".encode("utf-8")).hexdigest()[:20]


def line_strips(scene, line_id: str, character: str | None = None) -> list:
    """The line's strips: through the scene's record (name by character + line) when it holds, else a scan."""
    se = scene.sequence_editor
    if se is None:
        return []
    coll = compat.strips(se)
    rec = scene.get(RECORD)
    if character is not None and rec is not None:
        name = rec.get(_record_key(line_id, character))
        hit = coll.get(name) if name else None
        if hit is not None and _mine(hit, line_id, character):
            return [hit]
        if name is None and rec.get("complete"):   # every Lafal strip of this scene is recorded: none
            return []
    return [s for s in coll if _mine(s, line_id, character)]


def _ensure_record(scene) -> None:
    """A file whose Lafal strips predate the record (or lost it): record them all in one pass, so the lookups of
    line_strips stop scanning every strip per line. Strips from before characters existed (no character) match
    any character and cannot be recorded: the record then stays incomplete and lookups scan, as before."""
    se = scene.sequence_editor
    rec = scene.get(RECORD)
    if se is None or (rec is not None and rec.get("complete")):
        return
    found, complete = {}, True
    for s in compat.strips(se):
        lid, ch = s.get(LINE_PROP), s.get(CHAR_PROP)
        if lid is None:
            continue
        if ch is None:
            complete = False
        else:
            found[_record_key(lid, ch)] = s.name
    if complete:
        try:
            scene[RECORD] = dict(found, complete=True)
        except (TypeError, AttributeError, RuntimeError):   # linked scene: keep scanning
            pass


def _remember(scene, strip, line_id, character) -> None:
    rec = scene.get(RECORD)
    if rec is None:
        scene[RECORD] = {"complete": not any(s.get(LINE_PROP) is not None for s in compat.strips(scene.sequence_editor)
                                             if s != strip)}
        rec = scene[RECORD]
    rec[_record_key(line_id, character)] = strip.name


def forget(scene, line_id, character) -> None:
    """Drop the record entry of a strip removed elsewhere (line.py's one-pass removal)."""
    rec = scene.get(RECORD)
    if rec is not None and character is not None:
        rec.pop(_record_key(line_id, character), None)


_forget = forget


def remove_line(scene, line_id: str, character: str | None = None) -> bool:
    """Remove the strip(s) of ``character``'s line ``line_id`` (any character's when None)."""
    _ensure_record(scene)
    found = False
    for s in line_strips(scene, line_id, character):
        sound = getattr(s, "sound", None)
        compat.strips(scene.sequence_editor).remove(s)
        if sound is not None and sound.users == 0:
            bpy.data.sounds.remove(sound)
        found = True
    _forget(scene, line_id, character)
    return found


def stored_path(filepath: str) -> str:
    """``filepath`` as Lafal stores it: relative to the .blend once it is saved (a farm can move the folder)."""
    path = os.path.abspath(bpy.path.abspath(filepath))
    if bpy.data.filepath:
        try:
            return bpy.path.relpath(path)
        except ValueError:   # another drive (Windows): it cannot be relative
            pass
    return path


def add_line(scene, line_id: str, filepath: str, frame_start: int, duration_s: float | None = None,
             character: str = "", guide: bool = False, pack: bool = False):
    """Replace the line's sound strip: ``filepath`` at ``frame_start``. Returns the strip."""
    remove_line(scene, line_id, character)
    se = scene.sequence_editor_create()
    fps = scene_mod.fps(scene)
    guess = int(round((duration_s or 1.0) * fps)) + 1
    channel = _free_channel(se, frame_start, frame_start + guess)
    strip = compat.strips(se).new_sound(strip_name(line_id, character), os.path.abspath(filepath), channel,
                                        int(frame_start))
    strip[LINE_PROP] = str(line_id)
    strip[CHAR_PROP] = str(character)
    strip[GUIDE_PROP] = bool(guide)
    _remember(scene, strip, line_id, character)
    snd = getattr(strip, "sound", None)
    if snd is not None:
        snd.filepath = stored_path(filepath)
        snd.use_memory_cache = True
        if pack:
            snd.pack()
    scene.sync_mode = "AUDIO_SYNC"
    return strip


def lafal_sounds() -> list:
    """(strip, sound) of every Lafal strip in every scene."""
    out = []
    for sc in bpy.data.scenes:
        if sc.sequence_editor is None:
            continue
        out.extend((s, s.sound) for s in compat.strips(sc.sequence_editor)
                   if s.get(LINE_PROP) is not None and getattr(s, "sound", None) is not None)
    return out


def pack_all() -> int:
    n = 0
    for _, snd in lafal_sounds():
        if snd.packed_file is None:
            snd.pack()
            n += 1
    return n


def on_save_pre(filepath: str) -> None:
    """Before a save to ``filepath``: guide voices move into ``lafal_audio/`` beside it (copied; the old file
    stays for other .blend files), and Lafal's paths become relative. For a saved file we store them relative to
    the current .blend — Blender's save remaps relative paths to the new place; an unsaved file's first save
    makes every absolute path relative by itself."""
    if not filepath:
        return
    dest = os.path.join(os.path.dirname(os.path.abspath(filepath)), AUDIO_FOLDER)
    done = set()
    for strip, snd in lafal_sounds():
        if snd.packed_file is not None or snd.name in done:
            continue
        done.add(snd.name)
        path = os.path.abspath(bpy.path.abspath(snd.filepath))
        if strip.get(GUIDE_PROP) and os.path.isfile(path) and os.path.dirname(path) != dest:
            try:
                os.makedirs(dest, exist_ok=True)
                target = os.path.join(dest, os.path.basename(path))
                if not os.path.exists(target):
                    shutil.copy2(path, target)
                path = target
            except OSError:   # a read-only project folder: keep the voice where it is
                pass
        snd.filepath = stored_path(path)


def default_audio_dir(package: str | None = None) -> str:
    """Where the guide voice goes: beside the saved .blend, else the extension's user folder, else (the add-on
    run from its source, e.g. under the bpy module) the user's own cache folder.

    Never the add-on's own folder (it is replaced on upgrade and may be read-only), never a shared folder of a
    predictable name (another user could plant links there: issue 9.4)."""
    if bpy.data.filepath:
        return os.path.join(os.path.dirname(bpy.path.abspath(bpy.data.filepath)), AUDIO_FOLDER)
    if package and package.startswith("bl_ext."):
        base = ".".join(package.split(".")[:3])
        try:
            return bpy.utils.extension_path_user(base, path="audio", create=True)
        except (ValueError, OSError):
            pass
    return user_cache_dir()


def user_cache_dir() -> str:
    """$XDG_CACHE_HOME/lafal/audio (~/.cache/…), only the user's (0700); a fresh private temp folder when the home
    folder cannot be written."""
    import tempfile
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    path = os.path.join(home, "lafal", AUDIO_FOLDER)
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
        st = os.lstat(path)
        mine = getattr(os, "getuid", None) is None or st.st_uid == os.getuid()   # no uids on Windows
        if os.path.isdir(path) and not os.path.islink(path) and mine and os.access(path, os.W_OK):
            return path
    except OSError:
        pass
    return tempfile.mkdtemp(prefix="lafal_audio_")
