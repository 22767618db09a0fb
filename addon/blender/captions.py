"""The learners' view in the scene: caption text strips and a close-up camera on the mouth.

Captions go into a video scene of their own, ``<scene> · captions``: a scene strip of the animated scene (camera
and sound) on channel 1, then per line the word (its é/e respelling, syllables dotted: ``té·ras``) and the
current syllable with its FSA pattern (``té  CV``), each a text strip at its sound's frames. Rendering that scene
gives the face with the captions burnt in. (A scene's own sequencer cannot show its own camera: text strips
there would replace the 3D render.)
"""
from __future__ import annotations

import math
import os

import bpy
import numpy as np
from mathutils import Euler, Matrix, Vector

from . import compat, scene as scene_mod
from .keys import LINE_PROP

SUFFIX = " · captions"
KIND_PROP = "lafal_caption"
WORD_CHANNEL, SYLLABLE_CHANNEL = 2, 3
WORD_COLOR = (1.0, 1.0, 1.0, 1.0)
SYLLABLE_COLOR = (1.0, 0.82, 0.2, 1.0)
CLOSEUP = "Lafal close-up"


def syllable_spellings(word: dict) -> list[str]:
    """The word's syllables written with its respelling (é where the e is /e/), e.g. te-ras → té, ras."""
    resp = word.get("respelling") or word["text"]
    out, pos = [], 0
    plain = resp.replace("-", "")
    for s in word["syllables"]:
        n = len(s["text"].replace("-", ""))
        piece = plain[pos:pos + n]
        out.append(piece if len(piece) == n else s["text"])
        pos += n
    return out


def _frames(a: float, b: float, start_frame: int, fps: float, last_end: int) -> tuple[int, int]:
    f0 = max(int(round(start_frame + a * fps)), last_end)
    return f0, max(f0 + 1, int(round(start_frame + b * fps)))


def caption_items(analysis: dict, start_frame: int, fps: float) -> list[dict]:
    """Plain values: one item per word and per syllable, {kind, text, frame_start, frame_end} (end exclusive)."""
    items, w_end, s_end = [], -math.inf, -math.inf
    for w in analysis.get("words", []):
        sp = syllable_spellings(w)
        f0, f1 = _frames(w["start"], w["end"], start_frame, fps, w_end)
        w_end = f1
        items.append({"kind": "word", "text": "·".join(sp), "frame_start": f0, "frame_end": f1})
        for s, text in zip(w["syllables"], sp):
            g0, g1 = _frames(s["start"], s["end"], start_frame, fps, s_end)
            s_end = g1
            items.append({"kind": "syllable", "text": f"{text}  {s.get('pattern', '')}".rstrip(),
                          "syllable": text, "pattern": s.get("pattern", ""), "frame_start": g0, "frame_end": g1})
    return items


def video_scene(scene, create: bool = True):
    name = scene.name + SUFFIX
    vid = bpy.data.scenes.get(name)
    if vid is None and create:
        vid = bpy.data.scenes.new(name)
        vid.render.engine = scene.render.engine
        vid.sequence_editor_create()
    if vid is not None:
        r, v = scene.render, vid.render
        v.resolution_x, v.resolution_y, v.resolution_percentage = r.resolution_x, r.resolution_y, \
            r.resolution_percentage
        v.fps, v.fps_base = r.fps, r.fps_base
        vid.view_settings.view_transform = scene.view_settings.view_transform   # the face looks as in the scene
        vid.view_settings.look = scene.view_settings.look
        vid.frame_start, vid.frame_end = scene.frame_start, scene.frame_end
        # a scene strip's content is the scene's frame range when the strip was made (past it, the last frame is
        # held): when the range changed (a line was added), a new strip
        coll = compat.strips(vid.sequence_editor)
        # the scene strip is found by its recorded name (a pass over every strip per line written made many
        # lines with captions quadratic); not recorded or not found: one pass
        hit = coll.get(vid.get(SCENE_STRIP_PROP) or "")
        old = [hit] if hit is not None and hit.type == "SCENE" and hit.scene == scene else \
            [s for s in coll if s.type == "SCENE" and s.scene == scene]
        if [compat.strip_span(s) for s in old] != [(scene.frame_start, scene.frame_end + 1)]:
            for s in old:
                coll.remove(s)
            strip = coll.new_scene(scene.name, scene, 1, scene.frame_start)
            strip[LINE_PROP] = ""
            strip.scene_camera = scene.camera
            strip.volume = 0.0     # the lines' sounds are strips of this scene (a scene strip's audio does not mix
            #                        down headless); a scene strip that also played it would double them
            vid[SCENE_STRIP_PROP] = strip.name
    return vid


SCENE_STRIP_PROP = "lafal_scene_strip"


def _line_strips(vid, line_id=None):
    if vid is None or vid.sequence_editor is None:
        return []
    return [s for s in compat.strips(vid.sequence_editor)
            if s.get(KIND_PROP) and (line_id is None or s.get(LINE_PROP) == str(line_id))]


def _free_channels(vid, items) -> int:
    """The lowest channel pair (word, syllable) from WORD_CHANNEL that no other line's captions use over this line's
    frames (overlapping lines get their own rows instead of overlapping strips)."""
    if not items:
        return WORD_CHANNEL
    a, b = min(i["frame_start"] for i in items), max(i["frame_end"] for i in items)
    coll = compat.strips(vid.sequence_editor)
    cols = {}
    for attr in (compat.STRIP_START, compat.STRIP_END, "channel"):   # one C loop each, not a Python pass
        cols[attr] = np.empty(len(coll), dtype=np.int32)
        coll.foreach_get(attr, cols[attr])
    over = (cols[compat.STRIP_START] < b) & (cols[compat.STRIP_END] > a)
    busy = set(cols["channel"][over].tolist())   # any strip there (the scene strip is on 1, under the rows)
    ch = WORD_CHANNEL
    while ch in busy or ch + 1 in busy:
        ch += 2
    return ch


def clear(scene, line_id: str | None = None) -> int:
    vid = bpy.data.scenes.get(scene.name + SUFFIX)   # not video_scene(): no settings to copy to clear a line
    strips = _line_strips(vid, line_id)
    for s in strips:
        compat.strips(vid.sequence_editor).remove(s)
    return len(strips)


def clear_lines(scene, line_ids) -> int:
    """The caption strips of ``line_ids`` in one pass over the captions scene (not one pass per line)."""
    vid = bpy.data.scenes.get(scene.name + SUFFIX)
    if vid is None or vid.sequence_editor is None or not line_ids:
        return 0
    wanted = {str(i) for i in line_ids}
    coll = compat.strips(vid.sequence_editor)
    mine = [s for s in coll if s.get(KIND_PROP) and s.get(LINE_PROP) in wanted]
    sounds = [s.sound for s in mine if getattr(s, "sound", None) is not None]
    for s in mine:
        coll.remove(s)
    unused = [snd for snd in dict.fromkeys(sounds) if snd.users == 0]
    if unused:
        bpy.data.batch_remove(unused)
    return len(mine)


def write(scene, line_id: str, analysis: dict, start_frame: int, fps: float | None = None) -> dict:
    """Caption strips for a line (replacing its old ones); returns {"scene", "words", "syllables"}."""
    fps = fps or scene_mod.fps(scene)
    clear(scene, line_id)
    items = caption_items(analysis, start_frame, fps)
    end = max((it["frame_end"] for it in items), default=scene.frame_end)
    if end > scene.frame_end:
        scene.frame_end = end
    vid = video_scene(scene)
    coll = compat.strips(vid.sequence_editor)
    base = _free_channels(vid, items)
    size = max(10.0, 0.05 * scene.render.resolution_y)
    n = {"word": 0, "syllable": 0}
    for it in items:
        word = it["kind"] == "word"
        st = compat.new_effect(coll, f"{line_id} {it['kind'][0]}{n[it['kind']]}", type="TEXT",
                               channel=base if word else base + 1, start=it["frame_start"], end=it["frame_end"])
        n[it["kind"]] += 1
        st.text = it["text"]
        st.font_size = size if word else 1.15 * size
        st.color = WORD_COLOR if word else SYLLABLE_COLOR
        lift = 0.16 * ((base - WORD_CHANNEL) // 2)      # a second line playing at once: a row higher
        st.location = (0.5, (0.085 if word else 0.012) + lift)   # under the mouth of a head-and-shoulders shot
        st.anchor_x, st.anchor_y = "CENTER", "BOTTOM"
        st.use_box = word
        st.box_color = (0.0, 0.0, 0.0, 0.55)
        st.use_shadow = not word
        st[LINE_PROP], st[KIND_PROP] = str(line_id), it["kind"]
    n_sounds = _copy_sounds(scene, vid, line_id, base)
    return {"scene": vid.name, "words": n["word"], "syllables": n["syllable"], "sounds": n_sounds}


SOUND_CHANNEL = 30   # the lines' sounds in the video scene, above the caption rows


def _copy_sounds(scene, vid, line_id, base) -> int:
    """The line's sound strips (recording or guide voice) copied into the video scene at the same frames."""
    from . import sound
    coll = compat.strips(vid.sequence_editor)
    n = 0
    for src in sound.line_strips(scene, line_id):
        snd = getattr(src, "sound", None)
        if snd is None:
            continue
        path = bpy.path.abspath(snd.filepath)
        if not os.path.isfile(path):      # a packed sound without its file: the video has no copy of it
            continue
        start, end = compat.strip_span(src)
        st = coll.new_sound(f"{line_id} sound {n}", path, SOUND_CHANNEL + base, int(start))
        setattr(st, compat.STRIP_END, end)
        st[LINE_PROP], st[KIND_PROP] = str(line_id), "sound"
        n += 1
    return n


# --- close-up camera -------------------------------------------------------------------------------------------

def mouth_center(obj):
    """World-space centre and width of the lips: the vertices a lip key (pucker, funnel; the jaw otherwise) moves
    by more than half its largest move; the object's bounds when it has none of those keys."""
    sk = obj.data.shape_keys
    kb = sk.key_blocks if sk else {}
    key = next((kb[n] for n in ("AU18_LipPucker", "mouthPucker", "AU22_LipFunneler", "mouthFunnel",
                                "AU26_JawDrop", "jawOpen") if n in kb), None)
    pts = []
    if key is not None:
        base = sk.reference_key.data
        moves = [(key.data[i].co - base[i].co).length for i in range(len(base))]
        top = max(moves, default=0.0)
        if top > 1e-6:
            pts = [obj.matrix_world @ base[i].co for i, m in enumerate(moves) if m > 0.5 * top]
    if not pts:
        pts = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = Vector((min(p.x for p in pts), min(p.y for p in pts), min(p.z for p in pts)))
    hi = Vector((max(p.x for p in pts), max(p.y for p in pts), max(p.z for p in pts)))
    return (lo + hi) / 2, max(hi.x - lo.x, 1e-3)


def closeup_camera(scene, obj, side: str = "front", make_active: bool = True):
    """A camera framing the mouth, from the front (the face looks along its -Y) or its right side."""
    if side not in ("front", "side"):
        raise ValueError("side must be 'front' or 'side'")
    centre, width = mouth_center(obj)
    cam = bpy.data.objects.get(CLOSEUP)
    if cam is None or cam.type != "CAMERA":
        cam = bpy.data.objects.new(CLOSEUP, bpy.data.cameras.new(CLOSEUP))
    if cam.name not in scene.collection.all_objects:
        scene.collection.objects.link(cam)
    cam.data.lens = 85.0
    frame_w = 2.0 * width                      # the moving region fills half the picture, the lips a third
    dist = frame_w * cam.data.lens / cam.data.sensor_width
    rot = obj.matrix_world.to_3x3().normalized()
    if side == "front":
        offset, euler = Vector((0, -dist, 0)), (math.pi / 2, 0, 0)
    else:
        offset, euler = Vector((dist, 0, 0)), (math.pi / 2, 0, math.pi / 2)
    cam.matrix_world = Matrix.Translation(centre + rot @ offset) @ \
        (rot.to_4x4() @ _euler(euler).to_matrix().to_4x4())
    cam.data.clip_start = dist / 50
    cam["lafal_side"] = side
    if make_active:
        if scene.camera is not None and scene.camera != cam:
            scene["lafal_prev_camera"] = scene.camera.name
        scene.camera = cam
        vid = video_scene(scene, create=False)
        for st in (compat.strips(vid.sequence_editor) if vid is not None and vid.sequence_editor else ()):
            if st.type == "SCENE" and st.scene == scene:
                st.scene_camera = cam      # the video too (and a new camera drops its cached frames)
    return cam


def _euler(xyz):
    return Euler(xyz, "XYZ")


def render_video(scene, filepath: str, frames: tuple[int, int] | None = None) -> str:
    """Render the captions video scene of ``scene`` (face, captions, sound) to an H.264/AAC .mp4."""
    vid = video_scene(scene)
    vid.render.engine = scene.render.engine
    compat.set_video_output(vid, filepath, with_audio=True)
    old = vid.frame_start, vid.frame_end
    if frames:
        vid.frame_start, vid.frame_end = frames
    try:
        with bpy.context.temp_override(scene=vid):
            bpy.ops.render.render(animation=True)
    finally:
        vid.frame_start, vid.frame_end = old
    return bpy.path.abspath(filepath)
