"""A line's timings kept with the .blend: the Text datablock ``Lafal: <character> <line id>.json``.

It holds the line record of ``core.exchange.edits`` (the timings as generated, the animator's edits and the
result) plus what Update Line needs to re-animate without re-aligning: the start frame, the fps, the sound.
Written whenever a line is written (``line.write`` calls ``remember``); before a line is planned again
(``line.plan_lines`` calls ``carry_edits``) the stored edits are carried onto the new timings — edits of words
whose text changed are dropped and named in the line's warnings. Clear Lip Sync leaves the Text in place, so
generating the line again brings its edits back; delete the Text (or Clear Edits) to forget them.
"""
from __future__ import annotations

import hashlib
import json

import bpy

from ..core.analysis_json import analysis_json as _analysis_json, encode as _encode
from ..core.errors import LafalInputError
from ..core.exchange import edits as edits_mod
from . import markers, scene as scene_mod

SUFFIX = ".json"


MAX_NAME = 63   # bytes of an ID name in Blender 4.5 (5.0 allows 255) and of an ID-property key in both


def _fit(name: str, limit: int, keep_end: str = "") -> str:
    """``name`` if it fits in ``limit`` UTF-8 bytes, else its start, "~" and a hash of the whole (then
    ``keep_end``): two long names never share a Text or an index entry."""
    if len((name + keep_end).encode("utf-8")) <= limit:
        return name + keep_end
    tag = "~" + hashlib.sha1(name.encode("utf-8")).hexdigest()[:8]
    room = limit - len((tag + keep_end).encode("utf-8"))
    head = name.encode("utf-8")[:room].decode("utf-8", errors="ignore")
    return head + tag + keep_end


def text_name(character: str, line_id: str) -> str:
    """``Lafal: <character> <line id>.json``; a name longer than Blender keeps is shortened with a hash."""
    return _fit(f"Lafal: {character} {line_id}", MAX_NAME, SUFFIX)


def _index_key(line_id) -> str:
    return _fit(str(line_id), MAX_NAME)


def character_of(obj, assign: bool = False) -> str:
    return scene_mod.character_id(obj, assign=assign)


INDEX_PROP = "lafal_texts"   # on the character's Key: {line id: Text} (bpy.data.texts.get is linear in the texts)


def _key(obj):
    return obj.data.shape_keys if obj is not None and obj.type == "MESH" and obj.data is not None else None


def find(obj, line_id: str):
    """The Text datablock of ``obj``'s line (None when the line has none). The Key's index is only a shortcut:
    the Text's name decides (a copied face, whose Key carries the original's index, does not find its texts)."""
    name = text_name(character_of(obj), str(line_id))
    key = _key(obj)
    index = key.get(INDEX_PROP) if key is not None else None
    hit = index.get(_index_key(line_id)) if index is not None and hasattr(index, "get") else None
    if isinstance(hit, bpy.types.Text) and hit.name == name:
        return hit
    if index is not None and hit is None:
        return None          # every record is indexed when saved: no need for the linear search by name
    txt = bpy.data.texts.get(name)
    if txt is not None:
        _remember_index(key, line_id, txt)
    return txt


def _remember_index(key, line_id, txt) -> None:
    if key is None or getattr(key, "library", None) is not None:
        return
    if key.get(INDEX_PROP) is None or not hasattr(key[INDEX_PROP], "keys"):
        key[INDEX_PROP] = {}
    key[INDEX_PROP][_index_key(line_id)] = txt


def load(obj, line_id: str) -> dict | None:
    txt = find(obj, line_id)
    if txt is None:
        return None
    return parse(txt.as_string(), txt.name)


def parse(body: str, name: str = "the line's text") -> dict:
    """The record in a Text's string (LafalInputError with a sentence when it is not one)."""
    try:
        rec = json.loads(body)
    except json.JSONDecodeError as exc:
        raise LafalInputError(f"The text {name!r} is not valid JSON any more ({exc.msg}, line {exc.lineno}); "
                              "undo the change to it or regenerate the line.") from None
    except RecursionError:
        raise LafalInputError(f"The text {name!r} is nested too deeply to be a line's record; undo the change to "
                              "it or regenerate the line.") from None
    except ValueError as exc:   # an integer of more than 4300 digits
        raise LafalInputError(f"The text {name!r} is not valid JSON any more ({str(exc).split(';')[0]}); undo the "
                              "change to it or regenerate the line.") from None
    rec = edits_mod.check_record(rec)
    if not isinstance(rec.get("analysis"), dict):   # stored only when edits make it differ from the base
        rec["analysis"] = rec["base"]
    return rec


def dumps(rec: dict) -> str:
    """The record as JSON with one key, and one word, per line: quick to write (Blender's Text is slow with very
    long lines, Python's json slow with indent) and still readable in the Text Editor."""
    parts = []
    for k, v in rec.items():
        if k in ("base", "analysis") and isinstance(v, dict) and isinstance(v.get("words"), list):
            if k == "analysis" and v is rec.get("base"):
                continue                      # no edits: the result is the base itself
            made = rec.get("base_json") if k == "base" else None   # made with the line in a worker (jobs.py)
            parts.append(json.dumps(k) + ":" + (made or _analysis_json(v)))
        elif k == "base_json":
            continue
        else:
            parts.append(json.dumps(k) + ":" + _encode(v))
    return "{\n" + ",\n".join(parts) + "\n}\n"


def save(obj, rec: dict):
    """Write ``rec`` into the line's Text datablock (created with a fake user so it is saved even when no editor
    shows it). Returns the Text."""
    name = text_name(rec.get("character") or character_of(obj), rec["line_id"])
    txt = find(obj, rec["line_id"]) if name == text_name(character_of(obj), rec["line_id"]) else None
    if txt is None:
        txt = bpy.data.texts.new(name)
        if txt.name != name:          # a Text of that name exists but is not indexed (made elsewhere): use it
            bpy.data.texts.remove(txt)
            txt = bpy.data.texts[name]
        _remember_index(_key(obj), rec["line_id"], txt)
    txt.use_fake_user = True
    # one call, and no notifier: clear() + write() queue one per Text, which headless Blender never clears and
    # every later removal of a datablock walks (Clear All of 10,000 lines grew quadratic)
    txt.from_string(dumps(rec))
    return txt


def remove(obj, line_id: str) -> bool:
    txt = find(obj, line_id)
    if txt is None:
        return False
    index = _key(obj).get(INDEX_PROP) if _key(obj) is not None else None
    if index is not None and _index_key(line_id) in index:
        del index[_index_key(line_id)]
    bpy.data.texts.remove(txt)
    return True


def carry_edits(obj, p) -> None:
    """Before writing a regenerated line: apply the line's stored edits to the new timings (in place on the Plan:
    analysis and animation). Plans made from a given analysis (Update Line, imports) are left alone."""
    if getattr(p, "base", None) is not None or obj is None:
        return
    p.base = p.analysis
    try:
        rec = load(obj, p.request.line_id)
    except LafalInputError as exc:
        p.warnings.append(str(exc))
        return
    if rec is None or not rec["edits"]:
        return
    new, notes = edits_mod.rebase(rec, p.analysis)
    p.edits = new["edits"]
    p.warnings.extend(notes)
    if new["edits"]:
        from . import line
        # through plan_from, so whatever plan() adds to an animation (e.g. strength) is added here too
        q = line.plan_from(p.request, new["analysis"], p.fps, p.sound_path, base=p.analysis, edits=new["edits"])
        p.analysis, p.animation = q.analysis, q.animation
        p.warnings.extend(w for w in q.warnings if w not in p.warnings)
        p.info.append(f"Line {p.request.line_id}: {len(new['edits'])} edit(s) of yours applied to the new timings.")


def remember(obj, p) -> None:
    """After a line is written: store its timings (base, edits, result) and how it was made."""
    character = character_of(obj)
    base = getattr(p, "base", None) or p.analysis
    rec = {"format": edits_mod.FORMAT, "version": 1, "character": character, "line_id": str(p.request.line_id),
           "base": base, "edits": list(getattr(p, "edits", None) or []),
           "analysis": p.analysis if getattr(p, "edits", None) else base}   # serialised, never copied
    if getattr(p, "analysis_json", "") and base is p.analysis:
        rec["base_json"] = p.analysis_json
    rec.update({"text": p.request.text or base.get("text", ""), "start_frame": p.request.start_frame,
                "fps": p.fps, "sound": p.sound_path or "", "object": obj.name,
                "made_from": getattr(p, "made_from", "") or ("recording" if p.request.audio else
                                                             "guide voice" if p.sound_path else "text")})
    save(obj, rec)


def request_for(rec: dict, controls: dict, markers: str = "", blend: str = "ADD", start_frame: int | None = None):
    """The LineRequest that re-animates a stored line as it was made (its sound stays as it is)."""
    from . import line
    made = rec.get("made_from", "")
    return line.LineRequest(line_id=rec["line_id"], text=rec.get("text", ""),
                            start_frame=int(rec.get("start_frame", 1) if start_frame is None else start_frame),
                            audio=rec.get("sound", "") if made == "recording" else "",
                            guide_voice=made == "guide voice", controls=dict(controls), markers=markers, blend=blend)


def rewrite(scene, obj, rec: dict, rows, controls: dict, markers: str = "", blend: str = "ADD",
            made_from: str | None = None, start_frame: int | None = None, new_sound: bool = False) -> dict:
    """Re-animate ``obj``'s line from the record's (edited) timings — no analysis, no aligning — and write it.
    Everything that can fail does so before the scene is touched, and the write is one run (all or nothing,
    blender/transaction.py). Returns line.write's summary."""
    from ..core import validate
    from . import line, scene as _scene, transaction
    validate.analysis(rec["analysis"], "line timings")     # a hand-edited Text: one sentence naming the field
    req = request_for(rec, controls, markers, blend, start_frame)
    path = rec.get("sound", "") if new_sound else current_sound(scene, obj, rec)
    p = line.plan_from(req, rec["analysis"], _scene.fps(scene), path, base=rec["base"],
                       edits=rec["edits"], made_from=made_from or rec.get("made_from", "") or "edited timings")
    curves = line.curves_for(obj, p, rows)
    return transaction.write_lines(scene, [(obj, rows, p, curves)])[0]


def current_sound(scene, obj, rec: dict) -> str:
    """The sound the line plays now: its strip's file (saving may have moved a guide voice beside the .blend and
    made the path relative), else the recorded one."""
    from . import sound
    for strip in sound.line_strips(scene, rec["line_id"], character_of(obj)):
        snd = getattr(strip, "sound", None)
        if snd is not None and snd.filepath:
            return bpy.path.abspath(snd.filepath)
    return rec.get("sound", "")


def frame_of(rec: dict, seconds: float, fps: float) -> float:
    """The scene frame of a time of the line (seconds from its start)."""
    return float(rec.get("start_frame", 1)) + float(seconds) * float(fps)


def seconds_of(rec: dict, frame: float, fps: float) -> float:
    return (float(frame) - float(rec.get("start_frame", 1))) / float(fps)


def marker_moves(scene, obj, rec) -> list:
    """[(level, (word, syllable, phoneme), recorded frame, current frame)] of the line's markers that moved.
    Markers are matched to the record kept on the Key by name, in order (a repeated word keeps its place)."""
    key = obj.data.shape_keys
    recorded = (key.get(markers.RECORD) or {}).get(rec["line_id"])
    if not recorded:
        return []
    rows = [(r["name"], int(r["frame"])) for r in recorded]
    words = rec["analysis"]["words"]
    sylls = [(wi, si) for wi, w in enumerate(words) for si, _ in enumerate(w["syllables"])]
    if len(rows) == len(words):
        level, addrs = "word", [(wi, None, None) for wi in range(len(words))]
    elif len(rows) == len(sylls):
        level, addrs = "syllable", [(wi, si, None) for wi, si in sylls]
    else:
        return []
    by_name: dict[str, list[int]] = {}
    for m in sorted(scene.timeline_markers, key=lambda m: m.frame):
        by_name.setdefault(m.name, []).append(m.frame)
    seen: dict[str, int] = {}
    moves = []
    for (name, old_f), addr in zip(rows, addrs):
        k = seen.get(name, 0)
        seen[name] = k + 1
        now = by_name.get(name, [])
        if k < len(now) and now[k] != old_f:
            moves.append((level, addr, float(old_f), float(now[k])))
    return moves


def check(rec: dict, controls: dict, fps: float) -> dict:
    """The lip-sync report of the stored line as drawn (its edited timings, the character's controls)."""
    from ..core.coart import animate
    from ..core.exchange import problems
    kw = {k: v for k, v in controls.items() if v is not None}
    anim = animate(rec["analysis"], fps=fps, start_frame=int(rec.get("start_frame", 1)), **kw)
    return problems.check(rec["analysis"], anim)


def aligned_record(rec: dict, path: str, lexicon: str = "") -> tuple[dict, list[str]]:
    """The record of the same line aligned to the recording ``path`` (issue 8.7): the text is the line's own;
    class and hold edits are kept, timing edits (made on the guide voice) dropped and named."""
    import os
    from ..core import analyze, audio
    from ..core.errors import LafalAudioError
    if not os.path.isfile(path):
        raise LafalAudioError(f"The recording {path or '(none)'} does not exist.")
    text = rec.get("text") or rec["base"].get("text", "")
    if not str(text).strip():
        raise LafalInputError("The line has no text to align the recording to.")
    lex = None
    if lexicon:
        from ..core.lang.evowel import ELexicon
        lex = ELexicon(user_path=lexicon)
    aligned = audio.align(path, analyze.analyze(text, lexicon=lex))
    new, notes = edits_mod.rebase(rec, aligned, keep_spans=False)
    new.update({"sound": os.path.abspath(path), "made_from": "recording", "text": text})
    new.pop("check", None)
    return new, notes + list(aligned.get("warnings") or [])


def cast_voices(path: str, default_obj) -> tuple[list[tuple], list[str]]:
    """([(object, voice name or None)], warnings) for importing ``path``: a Papagayo file's voices go to the face
    objects of the same name (each character its own line); otherwise, or when no voice names a face, the first
    voice goes to ``default_obj``."""
    from ..core.exchange import formats
    from . import line
    fmt, names = formats.voices(path)
    cast, notes = [], []
    if len(names) > 1:
        for name in names:
            o = bpy.data.objects.get(name)
            if o is not None and o.type == "MESH" and o.data.shape_keys is not None:
                cast.append((o, name))
            else:
                notes.append(f"Voice {name!r} has no face object of that name; not imported.")
    if not cast:
        line.validate_target(default_obj)
        cast = [(default_obj, names[0] if fmt in ("pg2", "pgo") else None)]
    return cast, notes
