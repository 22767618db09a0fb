"""Rhubarb Lip Sync's result formats (its exporters tsv/json/xml), written from and read into mouth cues.

* TSV: one "start<TAB>shape" line per cue, then "end<TAB>X" (the closed mouth at the end of the range);
* JSON: {"metadata": {"soundFile", "duration"}, "mouthCues": [{"start", "end", "value"}, ...]};
* XML: <rhubarbResult><metadata><soundFile/><duration/></metadata><mouthCues><mouthCue start end>V</mouthCue>…
Times are seconds with two decimals, as Rhubarb's formatDuration writes them. Shapes: data/mouth_shapes.tsv;
``extended`` lists the optional shapes G, H, X the artist drew (Rhubarb's --extendedShapes, default all).
"""
from __future__ import annotations

import json
import re
import xml.parsers.expat
from xml.sax.saxutils import escape

from ..errors import LafalInputError
from . import files
from .cues import MouthCue, mouth_cues
from .shapes import RHUBARB_SHAPES, restrict


def _t(x: float) -> str:
    return f"{x:.2f}"


def write_tsv(analysis: dict, extended: str = "GHX") -> str:
    cues = mouth_cues(analysis, extended=extended)
    lines = [f"{_t(c.start)}\t{c.value}" for c in cues]
    lines.append(f"{_t(cues[-1].end)}\t{restrict('X', extended)}")
    return "\n".join(lines) + "\n"


def write_json(analysis: dict, sound_file: str = "", extended: str = "GHX") -> str:
    cues = mouth_cues(analysis, extended=extended)
    body = ",\n".join(f'    {{ "start": {_t(c.start)}, "end": {_t(c.end)}, "value": "{c.value}" }}' for c in cues)
    return ("{\n  \"metadata\": {\n    \"soundFile\": " + json.dumps(sound_file, ensure_ascii=False) + ",\n"
            f"    \"duration\": {_t(cues[-1].end)}\n  }},\n  \"mouthCues\": [\n{body}\n  ]\n}}\n")


# characters XML 1.0 does not allow at all (not even escaped): a sound name with them would make the file unreadable
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff\ud800-\udfff]")


def write_xml(analysis: dict, sound_file: str = "", extended: str = "GHX") -> str:
    cues = mouth_cues(analysis, extended=extended)
    sound_file = _NOT_XML.sub("", sound_file)
    rows = "\n".join(f'    <mouthCue start="{_t(c.start)}" end="{_t(c.end)}">{c.value}</mouthCue>' for c in cues)
    return ('<?xml version="1.0" encoding="utf-8"?>\n<rhubarbResult>\n  <metadata>\n'
            f"    <soundFile>{escape(sound_file)}</soundFile>\n    <duration>{_t(cues[-1].end)}</duration>\n"
            f"  </metadata>\n  <mouthCues>\n{rows}\n  </mouthCues>\n</rhubarbResult>\n")


def _num(v, what: str) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError, OverflowError):
        raise LafalInputError(f"The Rhubarb file has a non-numeric {what} ({files.show(v)}).") from None
    return files.seconds(x, what)


def _check(cues: list[MouthCue]) -> list[MouthCue]:
    last = 0.0
    for c in cues:
        if c.value not in RHUBARB_SHAPES:
            raise LafalInputError(f"Unknown Rhubarb mouth shape {files.show(c.value)} at {c.start:g} s; "
                                  "expected A–H or X.")
        if c.end < c.start or c.start < last - 0.005:
            raise LafalInputError(f"The Rhubarb cues must follow each other in time (at {c.start:g} s).")
        last = c.end
    return cues


def read_tsv(text: str) -> list[MouthCue]:
    rows = []
    for n, line in enumerate(files.lines(text), 1):
        if not line.strip():
            continue
        files.count(len(rows), "mouth cues")
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) < 2:
            raise LafalInputError(f"Line {n} of the Rhubarb TSV is not 'time<TAB>shape'.")
        rows.append((_num(parts[0], f"time on line {n}"), parts[1].strip()))
    if not rows:
        raise LafalInputError("The Rhubarb TSV file has no cues.")
    cues = [MouthCue(a, b, v) for (a, v), (b, _) in zip(rows, rows[1:])]
    if len(rows) == 1:
        cues = [MouthCue(rows[0][0], rows[0][0], rows[0][1])]
    return _check(cues)


def read_json(text: str) -> list[MouthCue]:
    data = files.loads_json(text, "Rhubarb JSON")
    cues = data.get("mouthCues") if isinstance(data, dict) else None
    if not isinstance(cues, list):
        raise LafalInputError("The Rhubarb JSON has no \"mouthCues\" list.")
    files.count(len(cues), "mouth cues")
    out = []
    for c in cues:
        if not isinstance(c, dict):
            raise LafalInputError("Every Rhubarb mouth cue must be an object with start, end and value.")
        value = c.get("value")
        if not isinstance(value, str):
            raise LafalInputError(f"A Rhubarb mouth cue's value must be a shape letter, not {files.show(value)}.")
        out.append(MouthCue(_num(c.get("start"), "cue start"), _num(c.get("end"), "cue end"), value))
    return _check(out)


def _refuse_dtd(*_args):
    # no DOCTYPE, so no entities: neither a billion laughs nor an external file can be expanded (Rhubarb writes none)
    raise LafalInputError("The Rhubarb XML has a DOCTYPE (entity declarations); Rhubarb's results have none, "
                          "so it is refused.")


def _xml_cues(text: str) -> list[tuple[dict, str]]:
    """[(attributes, text)] of the <mouthCue> elements, parsed by expat with DOCTYPE and entities refused."""
    found: list[tuple[dict, list]] = []
    open_cue: list = []

    def start(name, attrs):
        if name == "mouthCue":
            files.count(len(found), "mouth cues")
            found.append((attrs, []))
            open_cue.append(True)

    def end(name):
        if name == "mouthCue" and open_cue:
            open_cue.pop()

    def chars(data):
        if open_cue:
            found[-1][1].append(data)

    p = xml.parsers.expat.ParserCreate()
    p.StartDoctypeDeclHandler = _refuse_dtd
    p.EntityDeclHandler = _refuse_dtd
    p.ExternalEntityRefHandler = _refuse_dtd
    p.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    p.StartElementHandler, p.EndElementHandler, p.CharacterDataHandler = start, end, chars
    try:
        p.Parse(text.encode("utf-8", "replace") if isinstance(text, str) else text, True)
    except xml.parsers.expat.ExpatError as exc:
        raise LafalInputError(f"The Rhubarb XML is not valid XML ({xml.parsers.expat.errors.messages[exc.code]}, "
                              f"line {exc.lineno}).") from None
    return [(a, "".join(t)) for a, t in found]


def read_xml(text: str) -> list[MouthCue]:
    out = [MouthCue(_num(a.get("start"), "cue start"), _num(a.get("end"), "cue end"), t.strip())
           for a, t in _xml_cues(text)]
    if not out:
        raise LafalInputError("The Rhubarb XML has no <mouthCue> elements.")
    return _check(out)


__all__ = ["write_tsv", "write_json", "write_xml", "read_tsv", "read_json", "read_xml"]
