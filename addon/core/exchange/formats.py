"""The registry of exchange formats: ``export(analysis, fmt, ...) -> str`` and ``import_file(path, ...) -> dict``."""
from __future__ import annotations

import json
import os

from ..errors import LafalInputError
from . import assemble, audacity, captions, files, moho, papagayo, rhubarb

EXPORTS = ("rhubarb-tsv", "rhubarb-json", "rhubarb-xml", "moho", "pg2", "pgo", "srt", "vtt", "audacity", "analysis",
           "animation")
EXTENSIONS = {"rhubarb-tsv": ".tsv", "rhubarb-json": ".json", "rhubarb-xml": ".xml", "moho": ".dat", "pg2": ".pg2", "pgo": ".pgo",
              "srt": ".srt", "vtt": ".vtt", "audacity": ".txt", "analysis": ".json", "animation": ".json"}
IMPORTS = ("pg2", "pgo", "rhubarb-tsv", "rhubarb-json", "rhubarb-xml", "moho", "audacity")


def export(analysis: dict, fmt: str, fps: float = 24.0, unit: str = "words", max_chars: int = 0,
           voice: str = "Voice 1", sound_file: str = "", controls: dict | None = None, extended: str = "GHX") -> str:
    """The text of ``analysis`` in format ``fmt`` (one of EXPORTS)."""
    if fmt in _BY_WORD:
        analysis = with_spans(analysis)
    if fmt == "rhubarb-tsv":
        return rhubarb.write_tsv(analysis, extended)
    if fmt == "rhubarb-json":
        return rhubarb.write_json(analysis, sound_file, extended)
    if fmt == "rhubarb-xml":
        return rhubarb.write_xml(analysis, sound_file, extended)
    if fmt == "moho":
        return moho.write(analysis, fps)
    if fmt == "pg2":
        return papagayo.write_pg2(analysis, fps, voice, papagayo.sound_name(sound_file))
    if fmt == "pgo":
        return papagayo.write_pgo(analysis, fps, voice, papagayo.sound_name(sound_file))
    if fmt == "srt":
        return captions.srt(analysis, unit, max_chars)
    if fmt == "vtt":
        return captions.vtt(analysis, unit, max_chars)
    if fmt == "audacity":
        return audacity.write(analysis, unit)
    if fmt == "analysis":
        return json.dumps(analysis, ensure_ascii=False) + "\n"
    if fmt == "animation":
        from ..coart import animate
        kw = {k: v for k, v in (controls or {}).items() if v is not None}
        return json.dumps(animate(analysis, fps=fps, **kw), ensure_ascii=False, separators=(",", ":")) + "\n"
    raise LafalInputError(f"Unknown export format {fmt!r}; choose one of {', '.join(EXPORTS)}.")


_BY_WORD = ("pg2", "pgo", "srt", "vtt", "audacity")     # the writers that walk words and syllables


def with_spans(analysis: dict) -> dict:
    """A shallow copy in which every word and syllable has a start and end (from its phonemes when missing: the
    contract leaves them optional) and words or syllables without phonemes are left out (they have no time)."""
    words = []
    for w in analysis.get("words") or []:
        syls = []
        for sy in w.get("syllables") or []:
            phs = sy.get("phonemes") or []
            if phs:
                syls.append({**sy, "start": sy.get("start", phs[0]["start"]), "end": sy.get("end", phs[-1]["end"])})
        if syls:
            words.append({**w, "syllables": syls, "start": w.get("start", syls[0]["start"]),
                          "end": w.get("end", syls[-1]["end"]), "text": w.get("text", "".join(
                              sy.get("text", "") or "".join(p["symbol"] for p in sy["phonemes"]) for sy in syls))})
    if not words:
        raise LafalInputError("The timings have no words with phonemes (the JSON of analyze, align or import has "
                              "them); this format is written word by word.")
    return {**analysis, "words": words}


def detect(path: str, text: str) -> str:
    """The import format of a file, from its extension and first bytes."""
    ext = os.path.splitext(path)[1].lower()
    head = text.lstrip()[:200]
    if ext == ".pg2" or head.startswith("{") and '"voices"' in text[:20000]:
        return "pg2"
    if ext == ".pgo" or head.startswith("lipsync version"):
        return "pgo"
    if head.startswith(moho.HEADER):
        return "moho"
    if head.startswith("{"):
        return "rhubarb-json"
    if head.startswith("<"):
        return "rhubarb-xml"
    first = next((ln for ln in files.lines(text) if ln.strip()), "")
    cells = first.split("\t")
    if len(cells) >= 3:
        return "audacity"
    if len(cells) == 2:
        return "rhubarb-tsv"
    raise LafalInputError(f"Cannot tell the format of {path}: expected a Papagayo .pg2/.pgo, a Rhubarb TSV/JSON/XML "
                          "result, a Moho switch file or an Audacity label track.")


def read_text(path: str, pipes: bool = False) -> str:
    """The file's text: UTF-8 (a byte-order mark is skipped), else Windows-1252 — what Papagayo 1.x on Windows
    and old tools write; a binary file (a NUL byte) is refused."""
    raw = files.read_bytes(path, pipes)     # regular files (and FIFOs if pipes), at most files.MAX_BYTES
    if b"\0" in raw[:4096]:
        raise LafalInputError(f"{path} is not a text file (a sound or a project of another kind?).")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("cp1252", errors="replace")


def import_text(text: str, fmt: str, words_text: str | None = None, lexicon=None, voice: str | None = None,
                fps: float = 24.0) -> dict:
    """ANALYSIS JSON from a file's text in format ``fmt`` (one of IMPORTS); ``fps`` is the frame rate of a Moho
    switch file (the other formats carry their own times)."""
    if fmt in ("pg2", "pgo"):
        spans, _fps, duration = (papagayo.read_pg2 if fmt == "pg2" else papagayo.read_pgo)(text, voice)
        out = assemble.from_words(_relabel(spans, words_text), duration or None, lexicon)
    elif fmt.startswith("rhubarb-"):
        reader = {"rhubarb-tsv": rhubarb.read_tsv, "rhubarb-json": rhubarb.read_json,
                  "rhubarb-xml": rhubarb.read_xml}[fmt]
        out = assemble.from_cues(reader(text), words_text, lexicon)
    elif fmt == "moho":
        out = assemble.from_cues(moho.read_as_rhubarb(text, fps), words_text, lexicon)
    elif fmt == "audacity":
        spans = audacity.read(text)
        if audacity.labels_are_phonemes(spans):
            out = assemble.from_phonemes(spans, words_text, None, lexicon)
        else:
            out = assemble.from_words(_relabel(spans, words_text), None, lexicon)
    else:
        raise LafalInputError(f"Unknown import format {fmt!r}; choose one of {', '.join(IMPORTS)}.")
    out["imported_from"] = fmt
    return out


def _relabel(spans, words_text: str | None):
    """With --text, the text's words replace the file's labels when there are as many of them (one per span)."""
    if not words_text:
        return spans
    words = [w for w in words_text.split() if w.strip()]
    speech = [s for s in spans if not assemble.is_silence(s.text)]
    if len(words) != len(speech):
        raise LafalInputError(f"The text has {len(words)} words but the file has {len(speech)}; give the text "
                              "word for word, or leave --text out to use the file's words.")
    it = iter(words)
    return [s._replace(text=next(it)) if not assemble.is_silence(s.text) else s for s in spans]


def import_file(path: str, words_text: str | None = None, fmt: str | None = None, lexicon=None,
                voice: str | None = None, fps: float = 24.0, pipes: bool = False) -> dict:
    """ANALYSIS of a file (``pipes``: a FIFO may be read too — the CLI; never in Blender)."""
    text = read_text(path, pipes)
    return import_text(text, fmt or detect(path, text), words_text, lexicon, voice, fps)


def voices(path: str) -> tuple[str, list[str]]:
    """(format, voice names) of a file: Papagayo documents may hold several characters; others hold one ("")."""
    text = read_text(path)
    fmt = detect(path, text)
    return fmt, (papagayo.voice_names(text, fmt) if fmt in ("pg2", "pgo") else [""])
