"""The animator's corrections of a line, kept apart from the timings they correct so they survive regenerating.

A *line record* (what Blender keeps in the Text datablock ``Lafal: <character> <line id>.json``):
    {"format": "lafal-line", "version": 1, "character", "line_id", "text", "base": ANALYSIS as generated
     (text timing, guide voice, aligned recording or import), "edits": [...], "analysis": base + edits}
Edits point at a word (and a syllable and phoneme inside it) by index, and remember the word's text:
  {"kind": "span", "level": "word"|"syllable"|"phoneme", "word", "syllable", "phoneme", "word_text",
   "start_delta", "end_delta"}   — seconds relative to the span before this level's edits, so a word moved
                                   "a little later" stays a little later when the base timing changes;
  {"kind": "viseme", ..., "viseme": 0-9}  — the phoneme is animated as that class (data/viseme_edit.tsv);
  {"kind": "hold", ..., "seconds": s}     — a closure or contact starts s seconds earlier (the release stays on
                                            the sound), taking the time from what precedes it.
Applying: word spans, then syllable spans, then phoneme spans (a moved unit's phonemes are scaled into its new
span; neighbours at the same level that would overlap are squeezed, never reordered), then holds, then classes.
``rebase`` carries the edits to a new base (the text changed): edits of words whose text is unchanged (matched
in order, difflib) are kept, the others dropped and named.
"""
from __future__ import annotations

import copy
import difflib
import functools

from .. import tables
from ..analyze import iter_phonemes, retime
from ..errors import LafalInputError

LEVELS = ("word", "syllable", "phoneme")
MIN_PHONEME = 0.01      # seconds: the shortest a phoneme may be squeezed to
FORMAT = "lafal-line"


def new_record(base: dict, character: str = "", line_id: str = "", **extra) -> dict:
    rec = {"format": FORMAT, "version": 1, "character": character, "line_id": str(line_id),
           "text": base.get("text", ""), "base": base, "edits": [], "analysis": copy.deepcopy(base)}
    rec.update(extra)
    return rec


def check_record(rec) -> dict:
    """``rec`` if it is a line record Lafal can work with, else one sentence naming what is wrong: the record lives
    in a Text datablock anyone can edit by hand, so its base, its edits and its numbers are checked like a file."""
    if not isinstance(rec, dict) or rec.get("format") != FORMAT or not isinstance(rec.get("base"), dict) \
            or not isinstance(rec.get("edits"), list):
        raise LafalInputError("The line's timings text is not a Lafal line record (format lafal-line with base "
                              "and edits); regenerate the line to rebuild it.")
    from .. import validate
    what = "line record"
    if not isinstance(rec["base"].get("words"), list):
        validate._fail(what, "base", "has no \"words\" list")
    validate.analysis(rec["base"], f"{what} base")
    if "start_frame" in rec:
        validate.number(rec["start_frame"], what, "start_frame", -validate.MAX_FRAME, validate.MAX_FRAME)
    for k in ("line_id", "text", "character", "sound"):
        if k in rec and not isinstance(rec[k], str):
            validate._fail(what, k, f"must be a string, not {validate._show(rec[k])}")
    for i, e in enumerate(rec["edits"]):
        _check_edit(e, f"edits[{i}]", rec["base"])
    return rec


def _check_edit(e, field: str, base: dict) -> None:
    from .. import validate
    what = "line record"
    if not isinstance(e, dict):
        validate._fail(what, field, f"must be a JSON object, not {validate._show(e)}")
    kind = e.get("kind")
    if kind not in ("span", "viseme", "hold"):
        validate._fail(what, f"{field}.kind", f"must be span, viseme or hold, not {validate._show(kind)}")
    level = e.get("level", "phoneme") if kind == "span" else "phoneme"
    if level not in LEVELS:
        validate._fail(what, f"{field}.level", f"must be word, syllable or phoneme, not {validate._show(level)}")
    for k in ("word", "syllable", "phoneme")[:LEVELS.index(level) + 1]:
        v = e.get(k)
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            validate._fail(what, f"{field}.{k}", f"must be an index (0, 1, 2 …), not {validate._show(v)}")
    unit(base, level, e["word"], e.get("syllable"), e.get("phoneme"))      # the unit exists
    if kind == "span":
        for k in ("start_delta", "end_delta"):
            validate.number(e.get(k), what, f"{field}.{k}", -validate.MAX_SECONDS, validate.MAX_SECONDS)
    elif kind == "viseme":
        v = e.get("viseme")
        if isinstance(v, bool) or not isinstance(v, int) or v not in _representatives():
            validate._fail(what, f"{field}.viseme", f"must be a viseme class 0-9, not {validate._show(v)}")
    else:
        validate.number(e.get("seconds"), what, f"{field}.seconds", 0.0, 2.0)


@functools.lru_cache(maxsize=None)
def _representatives() -> dict[int, str]:
    return {int(r["class"]): r["phoneme"] for r in tables.load("viseme_edit")}


# ---- addressing ------------------------------------------------------------------------------------------------

def _ranges(analysis: dict, level: str) -> list[tuple[tuple, int, int]]:
    """[(address, first phoneme index, last phoneme index + 1)] of every unit of ``level`` in order."""
    out, k = [], 0
    for wi, w in enumerate(analysis["words"]):
        w0 = k
        for si, s in enumerate(w["syllables"]):
            s0 = k
            for pi, _ in enumerate(s["phonemes"]):
                if level == "phoneme":
                    out.append(((wi, si, pi), k, k + 1))
                k += 1
            if level == "syllable":
                out.append(((wi, si, None), s0, k))
        if level == "word":
            out.append(((wi, None, None), w0, k))
    return out


def _address(edit) -> tuple:
    lvl = edit.get("level", "phoneme")
    return (edit["word"], edit.get("syllable") if lvl != "word" else None,
            edit.get("phoneme") if lvl == "phoneme" else None)


def unit(analysis: dict, level: str, word: int, syllable: int | None = None, phoneme: int | None = None) -> dict:
    """The word / syllable / phoneme dict at that address (LafalInputError when there is none)."""
    for v in (word, syllable, phoneme)[:LEVELS.index(level) + 1] if level in LEVELS else ():
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:      # -1 would be the last one
            raise LafalInputError(f"The line has no {level} at word {word}, syllable {syllable}, "
                                  f"phoneme {phoneme}.")
    try:
        w = analysis["words"][word]
        if level == "word":
            return w
        s = w["syllables"][syllable]
        return s if level == "syllable" else s["phonemes"][phoneme]
    except (IndexError, KeyError, TypeError):
        raise LafalInputError(f"The line has no {level} at word {word}, syllable {syllable}, phoneme {phoneme}.") \
            from None


# ---- applying --------------------------------------------------------------------------------------------------

def _set_span(iv: list[list[float]], ranges, idx: int, a: float, b: float) -> None:
    """Move unit ``idx`` (of ``ranges``) to [a, b] in the phoneme intervals ``iv``, squeezing its neighbours."""
    _, lo, hi = ranges[idx]
    n = hi - lo
    if b - a < MIN_PHONEME * n - 1e-9:
        raise LafalInputError(f"The span {a:.3f}–{b:.3f} s is too short for its {n} phoneme(s).")
    if a < 0:
        raise LafalInputError("A span cannot start before the line's start (0 s).")
    if idx > 0:
        _, plo, phi = ranges[idx - 1]
        if iv[plo][0] + MIN_PHONEME * (phi - plo) > a + 1e-9:
            raise LafalInputError(f"Cannot start at {a:.3f} s: the unit before it starts at {iv[plo][0]:.3f} s.")
        if iv[phi - 1][1] > a:
            _remap(iv, plo, phi, iv[plo][0], a)
    if idx + 1 < len(ranges):
        _, nlo, nhi = ranges[idx + 1]
        if iv[nhi - 1][1] - MIN_PHONEME * (nhi - nlo) < b - 1e-9:
            raise LafalInputError(f"Cannot end at {b:.3f} s: the unit after it ends at {iv[nhi - 1][1]:.3f} s.")
        if iv[nlo][0] < b:
            _remap(iv, nlo, nhi, b, iv[nhi - 1][1])
    _remap(iv, lo, hi, a, b)


def _remap(iv, lo: int, hi: int, a: float, b: float) -> None:
    """Scale the phonemes lo..hi-1 into [a, b] keeping their proportions (equal shares when all were empty)."""
    a0, b0 = iv[lo][0], iv[hi - 1][1]
    n = hi - lo
    for k in range(lo, hi):
        if b0 - a0 > 1e-9:
            x, y = ((iv[k][0] - a0) / (b0 - a0), (iv[k][1] - a0) / (b0 - a0))
        else:
            x, y = (k - lo) / n, (k - lo + 1) / n
        iv[k] = [a + x * (b - a), a + y * (b - a)]


def _spans(analysis: dict) -> list[list[float]]:
    return [[p["start"], p["end"]] for p in iter_phonemes(analysis)]


def _intervals(base: dict, edits: list, levels=LEVELS, holds: bool = True) -> list[list[float]]:
    """The phoneme intervals of ``base`` after the span edits of ``levels`` (in that order) and the holds; the
    structure never changes, so every level addresses the same phoneme ranges (one pass, no copies)."""
    iv = _spans(base)
    for level in levels:
        mine = [e for e in edits if e.get("kind") == "span" and e.get("level") == level]
        if not mine:
            continue
        ranges = _ranges(base, level)
        where = {addr: i for i, (addr, _, _) in enumerate(ranges)}
        for e in mine:
            i = where.get(_address(e))
            if i is None:
                raise LafalInputError(f"An edit points at a {level} the line does not have ({e.get('word_text')}).")
            _, lo, hi = ranges[i]
            _set_span(iv, ranges, i, iv[lo][0] + float(e["start_delta"]), iv[hi - 1][1] + float(e["end_delta"]))
    marks = [e for e in edits if e.get("kind") == "hold"] if holds else []
    if marks:
        ranges = _ranges(base, "phoneme")
        where = {addr: i for i, (addr, _, _) in enumerate(ranges)}
        for e in marks:
            i = where.get(_address({**e, "level": "phoneme"}))
            if i is None:
                raise LafalInputError(f"A hold points at a phoneme the line does not have ({e.get('word_text')}).")
            a, b = iv[i]
            _set_span(iv, ranges, i, max(0.0, a - float(e["seconds"]), _earliest(iv, i)), b)
    return iv


def apply(base: dict, edits: list) -> dict:
    """A copy of ``base`` with ``edits`` applied (see the module doc). Unknown or stale addresses raise."""
    cur = retime(base, _intervals(base, edits), base.get("duration")) if edits else copy.deepcopy(base)
    reps = _representatives()
    for e in edits:
        if e.get("kind") == "viseme":
            ph = unit(cur, "phoneme", e["word"], e["syllable"], e["phoneme"])
            v = int(e["viseme"])
            ph.setdefault("spoken", ph["symbol"])
            ph["symbol"], ph["viseme"] = reps[v], v
    return cur


def _earliest(iv, i: int) -> float:
    """The earliest a phoneme may start: the one before it keeps MIN_PHONEME."""
    return iv[i - 1][0] + MIN_PHONEME if i > 0 else 0.0


# ---- making edits ----------------------------------------------------------------------------------------------

def _replace(rec: dict, edit: dict) -> dict:
    key = (edit["kind"], edit.get("level"), _address(edit) if edit["kind"] == "span" else
           _address({**edit, "level": "phoneme"}))
    keep = [e for e in rec["edits"] if (e["kind"], e.get("level"),
                                        _address(e) if e["kind"] == "span" else
                                        _address({**e, "level": "phoneme"})) != key]
    out = dict(rec)
    out["edits"] = keep + [edit]
    out["analysis"] = apply(rec["base"], out["edits"])
    return out


def set_span(rec: dict, level: str, word: int, syllable: int | None, phoneme: int | None,
             start: float, end: float) -> dict:
    """A new record in which the unit starts at ``start`` and ends at ``end`` (seconds of the line)."""
    check_record(rec)
    if level not in LEVELS:
        raise LafalInputError(f"A span edit is of a word, syllable or phoneme, not {level!r}.")
    from ..validate import MAX_SECONDS
    for t in (start, end):
        if not 0 <= t <= MAX_SECONDS:        # also NaN and infinity
            raise LafalInputError(f"A time of {t:.6g} s is outside the line (0 s to 24 hours).")
    if not end >= start:
        raise LafalInputError(f"The end ({end:.3f} s) must not come before the start ({start:.3f} s).")
    w = unit(rec["base"], "word", word)
    unit(rec["base"], level, word, syllable, phoneme)          # the address exists
    edit = {"kind": "span", "level": level, "word": word, "syllable": syllable if level != "word" else None,
            "phoneme": phoneme if level == "phoneme" else None, "word_text": w["text"]}
    # the unit's span before this level's edits: deltas are relative to it
    iv = _intervals(rec["base"], rec["edits"], LEVELS[:LEVELS.index(level)], holds=False)
    where = {addr: (lo, hi) for addr, lo, hi in _ranges(rec["base"], level)}
    lo, hi = where[_address(edit)]
    edit["start_delta"] = round(float(start) - iv[lo][0], 4)
    edit["end_delta"] = round(float(end) - iv[hi - 1][1], 4)
    return _replace(rec, edit)


def set_viseme(rec: dict, word: int, syllable: int, phoneme: int, viseme: int | None) -> dict:
    """Animate the phoneme as class ``viseme`` (None: back to its own class)."""
    check_record(rec)
    ph = unit(rec["base"], "phoneme", word, syllable, phoneme)
    if viseme is None or int(viseme) == ph["viseme"]:
        return _drop(rec, "viseme", (word, syllable, phoneme))
    if int(viseme) not in _representatives():
        raise LafalInputError(f"There is no viseme class {viseme}; the classes are 0-9.")
    return _replace(rec, {"kind": "viseme", "word": word, "syllable": syllable, "phoneme": phoneme,
                          "word_text": rec["base"]["words"][word]["text"], "viseme": int(viseme)})


def set_hold(rec: dict, word: int, syllable: int, phoneme: int, seconds: float) -> dict:
    """Hold the phoneme (a closure or contact) ``seconds`` longer (0: no extra hold)."""
    check_record(rec)
    unit(rec["base"], "phoneme", word, syllable, phoneme)
    if not 0 <= float(seconds) <= 2.0:
        raise LafalInputError("A hold is between 0 and 2 seconds longer.")
    if float(seconds) == 0:
        return _drop(rec, "hold", (word, syllable, phoneme))
    return _replace(rec, {"kind": "hold", "word": word, "syllable": syllable, "phoneme": phoneme,
                          "word_text": rec["base"]["words"][word]["text"], "seconds": round(float(seconds), 4)})


def _drop(rec, kind, address) -> dict:
    out = dict(rec)
    out["edits"] = [e for e in rec["edits"] if not (e["kind"] == kind and _address({**e, "level": "phoneme"})
                                                    == address)]
    out["analysis"] = apply(rec["base"], out["edits"])
    return out


def clear(rec: dict) -> dict:
    out = dict(rec)
    out["edits"] = []
    out["analysis"] = copy.deepcopy(rec["base"])
    return out


# ---- a new base ------------------------------------------------------------------------------------------------

def _structure(w: dict) -> tuple:
    return tuple(len(s["phonemes"]) for s in w["syllables"])


def rebase(rec: dict, new_base: dict, keep_spans: bool = True) -> tuple[dict, list[str]]:
    """(record on ``new_base`` with the edits that still apply, sentences naming the dropped ones). An edit is kept
    when its word is matched to an unchanged word of the new base (same text and same syllable/phoneme counts)."""
    check_record(rec)
    old = [w["text"] for w in rec["base"]["words"]]
    new = [w["text"] for w in new_base["words"]]
    where: dict[int, int] = {}
    for tag, i1, i2, j1, _ in difflib.SequenceMatcher(a=old, b=new, autojunk=False).get_opcodes():
        if tag == "equal":
            where.update({i1 + k: j1 + k for k in range(i2 - i1)})
    kept, dropped = [], []
    for e in rec["edits"]:
        j = where.get(e["word"])
        ok = j is not None and _structure(rec["base"]["words"][e["word"]]) == _structure(new_base["words"][j])
        if ok and (keep_spans or e["kind"] != "span"):
            kept.append({**e, "word": j})
        else:
            dropped.append(e)
    out = new_record(new_base, rec.get("character", ""), rec.get("line_id", ""))
    for k, v in rec.items():
        if k not in out:
            out[k] = v
    out["edits"] = kept
    try:
        out["analysis"] = apply(new_base, kept)
    except LafalInputError:      # the kept edits do not fit the new timing (e.g. a far shorter recording)
        dropped, kept = dropped + kept, []
        out["edits"], out["analysis"] = [], copy.deepcopy(new_base)
    notes = []
    if dropped:
        names = ", ".join(dict.fromkeys(f"'{e.get('word_text', '?')}'" for e in dropped))
        notes.append(f"{len(dropped)} edit(s) dropped because their words changed or their timing no longer "
                     f"fits: {names}.")
    return out, notes


def describe(edit: dict) -> str:
    """One line for the panel's list of edits."""
    where = edit.get("word_text", "?")
    if edit["kind"] == "span":
        return f"{edit['level']} of '{where}': start {edit['start_delta']:+.3f} s, end {edit['end_delta']:+.3f} s"
    if edit["kind"] == "viseme":
        return f"phoneme in '{where}' shown as class {edit['viseme']}"
    return f"closure in '{where}' held {edit['seconds']:.3f} s longer"


def phoneme_rows(analysis: dict) -> list[tuple[tuple[int, int, int], dict]]:
    """[((word, syllable, phoneme), phoneme dict)] in order (the panel's list)."""
    return [((wi, si, pi), p) for wi, w in enumerate(analysis["words"]) for si, s in enumerate(w["syllables"])
            for pi, p in enumerate(s["phonemes"])]


__all__ = ["new_record", "check_record", "apply", "set_span", "set_viseme", "set_hold", "clear", "rebase",
           "describe", "unit", "phoneme_rows", "LEVELS"]
