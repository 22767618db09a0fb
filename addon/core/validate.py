"""Checks for the ANALYSIS and ANIMATION JSON contracts (docs/ARCHITECTURE.md) before anything is computed.

Documents from files are hostile until checked: a 1e308-second duration, a 5000-digit integer, a list where a
symbol goes or fps 0 must end in one sentence naming the field ("words[3].syllables[0].phonemes[2].end is not a
number"), never in a MemoryError, OverflowError or TypeError deep in the passes. Limits keep the work bounded:
at most 24 hours of sound and 10^6 phonemes. Extra keys are allowed (consumers ignore what they don't know).

    validate.analysis(doc, what="timings")      # raises LafalInputError
    validate.animation(doc, what="animation")
"""
from __future__ import annotations

import math

from .errors import LafalInputError

MAX_SECONDS = 24 * 3600          # one document: at most a day of sound
MAX_PHONEMES = 10 ** 6
MAX_FRAME = 2 ** 31 - 1          # frame numbers (Blender's own limit is checked by the add-on)
MAX_SPAN_FRAMES = MAX_SECONDS * 30  # frames one animation may span (24 h at 30 fps): bounds the report's arrays
MAX_FPS = 1000.0
MAX_VALUE = 1e6                  # a channel value (weights are 0..2 in practice)
MAX_STR = 10 ** 6                # characters of one string field


def _fail(what: str, field: str, problem: str):
    where = f"{field} " if field else "the document "
    raise LafalInputError(f"Invalid {what}: {where}{problem}.")


def _show(value) -> str:
    """A short, safe rendering of a bad value for the message (never a 5000-digit number or a huge list)."""
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, int):
        # str() of an integer of more than 4300 digits raises: count the digits from its bit length
        s = str(value) if abs(value) < 10 ** 15 else f"an integer of about {int(abs(value).bit_length() * 0.30103) + 1} digits"
        return s
    if isinstance(value, (list, dict)):
        return f"a {'list' if isinstance(value, list) else 'JSON object'}"
    s = repr(value)
    return s if len(s) <= 40 else s[:37] + "..."


def number(value, what: str, field: str, lo: float, hi: float) -> float:
    """``value`` as a float if it is a JSON number (not a bool) in [lo, hi]; else one sentence naming ``field``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(what, field, f"is not a number ({_show(value)})")
    if isinstance(value, int) and not -10 ** 300 < value < 10 ** 300:   # float() of it would overflow
        _fail(what, field, f"is out of range ({_show(value)})")
    x = float(value)
    if not math.isfinite(x):
        _fail(what, field, f"is not a finite number ({_show(value)})")
    if not lo <= x <= hi:
        _fail(what, field, f"is {_show(value)}, outside {lo:g}..{hi:g}")
    return x


def _time(value, what, field) -> float:
    return number(value, what, field, 0.0, MAX_SECONDS)


def _list(value, what, field) -> list:
    if not isinstance(value, list):
        _fail(what, field, f"must be a list, not {_show(value)}")
    return value


def _obj(value, what, field) -> dict:
    if not isinstance(value, dict):
        _fail(what, field, f"must be a JSON object, not {_show(value)}")
    return value


def _string(value, what, field) -> str:
    if not isinstance(value, str):
        _fail(what, field, f"must be a string, not {_show(value)}")
    if len(value) > MAX_STR:
        _fail(what, field, f"is longer than {MAX_STR} characters")
    return value


def _symbol(value, what, field, inventory) -> None:
    _string(value, what, field)
    if value not in inventory:
        _fail(what, field, f"is an unknown phoneme symbol {_show(value)}")


def _optional_span(d: dict, what: str, field: str) -> None:
    for k in ("start", "end"):
        if k in d:
            _time(d[k], what, f"{field}.{k}")


def analysis(doc, what: str = "timings") -> dict:
    """Check an ANALYSIS dict (words → syllables → phonemes, or a flat "phonemes" list); returns it."""
    from .phonemes import inventory
    inv = inventory()
    _obj(doc, what, "")
    count = 0

    def phoneme(p, field):
        nonlocal count
        count += 1
        if count > MAX_PHONEMES:
            _fail(what, "", f"has more than {MAX_PHONEMES:,} phonemes")
        _obj(p, what, field)
        if "symbol" not in p:
            _fail(what, field, "has no \"symbol\"")
        _symbol(p["symbol"], what, f"{field}.symbol", inv)
        for k in ("start", "end"):
            if k not in p:
                _fail(what, field, f"has no \"{k}\"")
            _time(p[k], what, f"{field}.{k}")

    if "text" in doc:
        _string(doc["text"], what, "text")
    if "words" in doc:
        for i, w in enumerate(_list(doc["words"], what, "words")):
            wf = f"words[{i}]"
            _obj(w, what, wf)
            if "text" in w:
                _string(w["text"], what, f"{wf}.text")
            _optional_span(w, what, wf)
            if "syllables" not in w:
                _fail(what, wf, "has no \"syllables\" list")
            for j, s in enumerate(_list(w["syllables"], what, f"{wf}.syllables")):
                sf = f"{wf}.syllables[{j}]"
                _obj(s, what, sf)
                _optional_span(s, what, sf)
                if "phonemes" not in s:
                    _fail(what, sf, "has no \"phonemes\" list")
                for k, p in enumerate(_list(s["phonemes"], what, f"{sf}.phonemes")):
                    phoneme(p, f"{sf}.phonemes[{k}]")
    elif "phonemes" in doc:
        for k, p in enumerate(_list(doc["phonemes"], what, "phonemes")):
            phoneme(p, f"phonemes[{k}]")
    else:
        _fail(what, "", "has neither \"words\" nor \"phonemes\" (expected the JSON of analyze)")
    if count == 0:
        _fail(what, "", "has no phonemes to animate")
    if "duration" in doc:
        _time(doc["duration"], what, "duration")
    if "pauses" in doc:
        for i, p in enumerate(_list(doc["pauses"], what, "pauses")):
            _obj(p, what, f"pauses[{i}]")
            _optional_span(p, what, f"pauses[{i}]")
    return doc


def analyses(doc, what: str = "timings") -> list[dict]:
    """A file of timings: one ANALYSIS object or a non-empty list of them."""
    if isinstance(doc, list):
        if not doc:
            _fail(what, "", "is an empty list; expected the JSON of analyze (an object or a list of them)")
        for i, a in enumerate(doc):
            try:
                analysis(a, what)
            except LafalInputError as exc:
                raise LafalInputError(f"Document {i + 1} of {len(doc)}: {exc}") from None
        return doc
    return [analysis(doc, what)]


def _frame(value, what, field) -> float:
    return number(value, what, field, -MAX_FRAME, MAX_FRAME)


def animation(doc, what: str = "animation") -> dict:
    """Check an ANIMATION dict (fps, start_frame, channels of [frame, value] keys; optional phonemes, pauses,
    controls); returns it."""
    from .phonemes import inventory
    inv = inventory()
    _obj(doc, what, "")
    for k in ("fps", "start_frame", "channels"):
        if k not in doc:
            _fail(what, "", f"has no \"{k}\" (expected the JSON of animate)")
    fps = number(doc["fps"], what, "fps", 0.0, MAX_FPS)
    if fps <= 0:
        _fail(what, "fps", f"must be above 0, not {_show(doc['fps'])}")
    _frame(doc["start_frame"], what, "start_frame")
    chans = _obj(doc["channels"], what, "channels")
    if not chans:
        _fail(what, "channels", "is empty")
    lo, hi, n_keys = math.inf, -math.inf, 0
    for name, keys in chans.items():
        cf = f"channels.{name}"
        if not _list(keys, what, cf):
            _fail(what, cf, "has no keys")
        last = -math.inf
        for i, kv in enumerate(keys):
            n_keys += 1
            if n_keys > MAX_PHONEMES * 10:
                _fail(what, "channels", f"have more than {MAX_PHONEMES * 10:,} keys")
            if not isinstance(kv, list) or len(kv) != 2:
                _fail(what, f"{cf}[{i}]", f"must be a [frame, value] pair, not {_show(kv)}")
            f = _frame(kv[0], what, f"{cf}[{i}][0]")
            number(kv[1], what, f"{cf}[{i}][1]", -MAX_VALUE, MAX_VALUE)
            if f <= last:
                _fail(what, f"{cf}[{i}][0]", f"({f:g}) is not after the previous key's frame ({last:g})")
            last = f
        lo, hi = min(lo, float(keys[0][0])), max(hi, last)
    if hi - lo > min(MAX_SECONDS * fps, MAX_SPAN_FRAMES):
        _fail(what, "channels", f"span {hi - lo:.0f} frames, more than 24 hours of animation")
    if "phonemes" in doc:
        phs = _list(doc["phonemes"], what, "phonemes")
        if len(phs) > MAX_PHONEMES:
            _fail(what, "phonemes", f"has more than {MAX_PHONEMES:,} entries")
        for i, p in enumerate(phs):
            pf = f"phonemes[{i}]"
            _obj(p, what, pf)
            for k in ("symbol", "viseme", "start_frame", "end_frame"):
                if k not in p:
                    _fail(what, pf, f"has no \"{k}\"")
            _symbol(p["symbol"], what, f"{pf}.symbol", inv)
            v = p["viseme"]
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 99:
                _fail(what, f"{pf}.viseme", f"must be a viseme class number, not {_show(v)}")
            _frame(p["start_frame"], what, f"{pf}.start_frame")
            _frame(p["end_frame"], what, f"{pf}.end_frame")
    if "pauses" in doc:
        for i, p in enumerate(_list(doc["pauses"], what, "pauses")):
            pf = f"pauses[{i}]"
            _obj(p, what, pf)
            for k in ("start_frame", "end_frame"):
                if k not in p:
                    _fail(what, pf, f"has no \"{k}\"")
                _frame(p[k], what, f"{pf}.{k}")
            if "rest" in p and not isinstance(p["rest"], bool):
                _fail(what, f"{pf}.rest", f"must be true or false, not {_show(p['rest'])}")
    if "controls" in doc and doc["controls"] is not None:
        from .coart.controls import Controls   # only the controls the report reads back; others are extras
        for k, v in _obj(doc["controls"], what, "controls").items():
            if k == "style":
                _string(v, what, "controls.style")
            elif k in Controls.__dataclass_fields__ and v is not None:
                number(v, what, f"controls.{k}", -MAX_VALUE, MAX_VALUE)
    return doc
