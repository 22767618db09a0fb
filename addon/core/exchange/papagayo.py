"""Papagayo-NG documents: .pg2 (its JSON, LipsyncDoc.save2 / open_json) and .pgo (the text format of Papagayo 1.x,
LipsyncDoc.save / open), written and read.

Both hold voices → phrases → words (text, start_frame, end_frame) → phonemes (text, frame): a phoneme lasts until
the next one, frames count from 0 at the sound's start. Lafal writes one voice (the character), one phrase per
sentence (split at long pauses), Preston Blair phoneme names (Papagayo's default set), and the Lafal symbol as an
extra "lafal" key of each phoneme (for people and scripts; Papagayo ignores keys it does not read). On reading,
the words' spans are what counts: Lafal re-analyses each word to Indonesian phonemes inside its span
(assemble.from_words), keeping the file's phoneme frames when the file has as many phonemes for the word as
Lafal's analysis.
"""
from __future__ import annotations

import json
import os

from ..coart import timings as _timings
from ..coart.controls import check_fps
from ..errors import LafalInputError
from . import files, shapes
from .assemble import WordSpan

NO_SOUND = "no_sound.wav"   # the sound path written when the line has none (see sound_name)


def _phrases(analysis: dict) -> list[list[dict]]:
    """Words grouped into sentences: a new phrase after each long pause."""
    longs = [a for a, _ in _timings.long_pauses(analysis)]
    out: list[list[dict]] = [[]]
    for w in analysis["words"]:
        if out[-1] and any(out[-1][-1]["end"] - 1e-6 <= a <= w["start"] + 1e-6 for a in longs):
            out.append([])
        out[-1].append(w)
    return [p for p in out if p]


def write_pg2(analysis: dict, fps: float = 24.0, voice: str = "Voice 1", sound_path: str = NO_SOUND) -> str:
    fps = check_fps(fps)
    _timings.read(analysis)   # one-sentence errors on malformed timings
    fr = lambda t: int(round(float(t) * fps))  # noqa: E731
    src = analysis.get("text") if isinstance(analysis.get("text"), str) else ""
    phrases, used, last_frame, count = [], [], -1, 0
    for pid, words in enumerate(_phrases(analysis)):
        wout = []
        for wid, w in enumerate(words):
            pout = []
            for s in w["syllables"]:
                for p in s["phonemes"]:
                    f = max(fr(p["start"]), last_frame + 1)   # Papagayo keeps one phoneme per frame
                    last_frame = f
                    name = shapes.shape(p["symbol"], p.get("viseme"), "preston_blair")
                    if name not in used:
                        used.append(name)
                    pout.append({"id": len(pout), "text": name, "frame": f, "tags": [], "lafal": p["symbol"]})
            start = pout[0]["frame"]
            end = max(fr(w["end"]) - 1, pout[-1]["frame"])
            wout.append({"id": wid, "text": w["text"], "start_frame": start, "end_frame": end, "tags": [],
                         "phonemes": pout})
            count += 1 + len(pout)
        text = " ".join(_shown(src, w) for w in words)
        phrases.append({"id": pid, "text": text, "start_frame": wout[0]["start_frame"],
                        "end_frame": wout[-1]["end_frame"], "tags": [], "words": wout})
        count += 1
    duration = max(int(round(float(analysis.get("duration", 0)) * fps)), phrases[-1]["end_frame"] + 1)
    doc = {"version": 2, "sound_path": sound_path or NO_SOUND, "fps": fps if fps != int(fps) else int(fps),
           "sound_duration": duration, "num_voices": 1,
           "voices": [{"name": voice, "start_frame": phrases[0]["start_frame"], "end_frame": phrases[-1]["end_frame"],
                       "text": "\n".join(p["text"] for p in phrases), "num_children": count, "phrases": phrases,
                       "used_phonemes": used}]}
    return json.dumps(doc, ensure_ascii=False, indent=1) + "\n"


def _shown(src: str, w: dict) -> str:
    s = w.get("source")
    if src and isinstance(s, list) and len(s) == 2 and 0 <= s[0] < s[1] <= len(src):
        return src[s[0]:s[1]]
    return w["text"]


def _words_of(phrases, fps: float) -> list[WordSpan]:
    """Word spans in seconds; a word ends at its end frame's end, but never after the next word starts."""
    flat = []
    for ph in phrases:
        for w in ph["words"]:
            text = w["text"]
            if not isinstance(text, str):
                raise LafalInputError(f"A word's text in the Papagayo file is not text ({files.show(text)}).")
            files.count(len(flat), "words")
            frames = [(files.frame(p["frame"], f"phoneme frame in {text!r}"), str(p["text"]))
                      for p in w.get("phonemes", [])]
            a = files.frame(w["start_frame"], f"start frame of {text!r}")
            b = files.frame(w["end_frame"], f"end frame of {text!r}")
            for f in [a, b] + [f for f, _ in frames]:
                files.seconds(max(f, 0) / fps, f"time of {text!r}")   # negative: the span check names it
            flat.append((text, a, b, frames))
    out = []
    for k, (text, a, b, frames) in enumerate(flat):
        end = (max(b, a) + 1) / fps
        if k + 1 < len(flat):
            end = min(end, max(flat[k + 1][1], a + 1) / fps)
        starts = [f / fps for f, name in frames if name != "rest"]
        out.append(WordSpan(text, a / fps, max(end, a / fps + 1 / fps), tuple(starts)))
    return out


def read_pg2(text: str, voice: str | None = None) -> tuple[list[WordSpan], float, float]:
    """(word spans, fps, sound duration in seconds) of a .pg2 document's voice (the first, or the one named)."""
    doc = files.loads_json(text, "Papagayo .pg2 file")
    try:
        fps = check_fps(float(doc["fps"]))
        voices = doc["voices"]
        v = _pick(voices, voice, lambda x: x["name"])
        spans = _words_of(v["phrases"], fps)
        duration = files.seconds(float(doc.get("sound_duration", 0)) / fps, "sound duration")
    except LafalInputError:      # a sentence of its own (a LafalInputError is also a ValueError)
        raise
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError):
        raise LafalInputError("The Papagayo .pg2 file lacks fps, voices, phrases, words or phoneme frames.") \
            from None
    return _nonempty(spans), fps, duration


def _pick(voices, name, key):
    if not voices:
        raise LafalInputError("The Papagayo file has no voice.")
    if name is None:
        return voices[0]
    for v in voices:
        if key(v) == name:
            return v
    raise LafalInputError(f"The Papagayo file has no voice named {name!r}.")


def _nonempty(spans):
    if not spans:
        raise LafalInputError("The Papagayo file has no words.")
    return spans


def read_pgo(text: str, voice: str | None = None) -> tuple[list[WordSpan], float, float]:
    """(word spans, fps, duration) of a .pgo document ("lipsync version 1")."""
    lines = iter(files.lines(text))
    nxt = lambda: next(lines).strip()  # noqa: E731
    try:
        if not nxt().startswith("lipsync version"):
            raise LafalInputError("A Papagayo .pgo file starts with 'lipsync version 1'.")
        nxt()                                   # sound path
        fps = check_fps(float(nxt()))
        duration = files.seconds(files.frame(nxt(), "sound duration") / fps, "sound duration")
        voices = []
        for _ in range(int(nxt())):
            name, _text = nxt(), nxt()
            phrases = []
            for _ in range(int(nxt())):
                ptext, a, b = nxt(), int(nxt()), int(nxt())
                words = []
                for _ in range(int(nxt())):
                    parts = nxt().split()
                    wtext, wa, wb, n = " ".join(parts[:-3]), int(parts[-3]), int(parts[-2]), int(parts[-1])
                    phs = []
                    for _ in range(n):
                        f, ptxt = nxt().split(None, 1)
                        phs.append({"frame": int(f), "text": ptxt.strip()})
                    words.append({"text": wtext, "start_frame": wa, "end_frame": wb, "phonemes": phs})
                phrases.append({"text": ptext, "start_frame": a, "end_frame": b, "words": words})
            voices.append({"name": name, "phrases": phrases})
    except StopIteration:
        raise LafalInputError("The Papagayo .pgo file ends too early.") from None
    except LafalInputError:
        raise
    except (ValueError, IndexError):
        raise LafalInputError("The Papagayo .pgo file has a malformed line (a count or frame is not a number).") \
            from None
    v = _pick(voices, voice, lambda x: x["name"])
    return _nonempty(_words_of(v["phrases"], fps)), fps, duration


def sound_name(path: str) -> str:
    """The sound as the document names it: the file's name (Papagayo looks for it beside the document). Without a
    sound, a name that does not exist: Papagayo then opens the timings without audio, whereas an empty path
    would make it try to play the document's folder."""
    return os.path.basename(path) if path else NO_SOUND


def voice_names(text: str, fmt: str) -> list[str]:
    """The voices (characters) of a .pg2 or .pgo document, in order."""
    if fmt == "pg2":
        try:
            return [str(v["name"]) for v in files.loads_json(text, "Papagayo .pg2 file")["voices"]]
        except (KeyError, TypeError, AttributeError):
            raise LafalInputError("The Papagayo .pg2 file lacks its voices.") from None
    lines = files.lines(text)
    try:
        n, k, names = int(lines[4]), 5, []
        for _ in range(n):
            names.append(lines[k].strip())
            k += 3
            for _ in range(int(lines[k - 1])):     # phrases: text, start, end, word count, words…
                k += 4
                for _ in range(int(lines[k - 1])):
                    k += 1 + int(lines[k].split()[-1])
        return names
    except (IndexError, ValueError):
        raise LafalInputError("The Papagayo .pgo file has a malformed voice list.") from None


def write_pgo(analysis: dict, fps: float = 24.0, voice: str = "Voice 1", sound_path: str = NO_SOUND) -> str:
    """The same document in Papagayo 1.x's text format (LipsyncDoc.save): tab-indented voice, phrases, words
    ("text start end count") and phonemes ("frame name"). The format stores whole frames per second."""
    doc = json.loads(write_pg2(analysis, fps, voice, sound_path))
    if float(doc["fps"]) != int(doc["fps"]):
        raise LafalInputError(f"A .pgo file stores whole frames per second; {fps:g} fps needs .pg2.")
    v = doc["voices"][0]
    # a line break inside a name or text would end its field early (only \n and \r end a line when reading)
    one = lambda t: " ".join(str(t).replace("\r", "\n").split("\n")).strip() or "-"  # noqa: E731
    out = ["lipsync version 1", one(doc["sound_path"]), str(int(doc["fps"])), str(doc["sound_duration"]), "1",
           f"\t{one(v['name'])}", "\t" + one(v["text"].replace("\n", "|")), f"\t{len(v['phrases'])}"]
    for ph in v["phrases"]:
        out += [f"\t\t{one(ph['text'])}", f"\t\t{ph['start_frame']}", f"\t\t{ph['end_frame']}",
                f"\t\t{len(ph['words'])}"]
        for w in ph["words"]:
            out.append(f"\t\t\t{one(w['text'])} {w['start_frame']} {w['end_frame']} {len(w['phonemes'])}")
            out += [f"\t\t\t\t{p['frame']} {p['text']}" for p in w["phonemes"]]
    return "\n".join(out) + "\n"
