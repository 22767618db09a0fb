"""Issue 9 fuzz of the import formats (the pattern of test_fuzz_json.py): any Papagayo .pg2/.pgo, Rhubarb
TSV/JSON/XML, Moho or Audacity file — mostly well-formed, with hostile numbers, labels, line breaks, truncation
and bytes mixed in — gives exit 0 with one valid ANALYSIS JSON line whose times pass the contract (at most a day),
or exit 2 with one `error:` line; never a traceback. And the other way: any timings JSON (test_fuzz_json's
strategy) exported to the word-by-word formats gives output or one error."""
from __future__ import annotations

import contextlib
import io
import json
import os

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from addon.core import validate
from addon.core.__main__ import main
from addon.core.exchange.shapes import PRESTON_BLAIR, RHUBARB_SHAPES
from tests.core import test_fuzz_json as fuzz_json

EXAMPLES = int(os.environ.get("LAFAL_HYPOTHESIS_EXAMPLES", "20"))    # per format: < 20 s for the whole file
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])

NUMBERS = st.one_of(st.sampled_from(["nan", "inf", "-inf", "1e308", "-1", "0", "1" * 5000, "\u00b25", "\u0661",
                                     "0x10", "1_0", " 3", "", "1e-320", "86401", "99999999999"]),
                    st.floats(0, 5).map(lambda x: f"{x:.2f}"), st.integers(-5, 200).map(str))
LABELS = st.one_of(st.sampled_from(["saya", "makan", "", "sil", "SIL", "a", "m", "p", "ə", "X", "\u2028",
                                    "sa\u2028ya", "a\x0cb", "<&>", "\ufeff", "\x00", "rest", "etc"]),
                   st.text(max_size=6))
JUNK = st.sampled_from(["\r\n", "\r", "\u2028", "\x85", "\ufeff", "\x00", "\udcff", "\t", "{", "<", "]]", "&lol;"])


@st.composite
def mutated(draw, lines):
    """Join ``lines`` and mutate: a junk piece inserted, the text truncated, CRLF line ends or a BOM."""
    text = "\n".join(lines) + "\n"
    if draw(st.integers(0, 3)) == 0 and text:
        k = draw(st.integers(0, len(text)))
        text = text[:k] + draw(JUNK) + text[k:]
    if draw(st.integers(0, 5)) == 0:
        text = text[:draw(st.integers(0, len(text)))]
    if draw(st.integers(0, 5)) == 0:
        text = text.replace("\n", "\r\n")
    if draw(st.integers(0, 7)) == 0:
        text = "\ufeff" + text
    return text


def _time(draw, t):
    return draw(st.one_of(st.just(f"{t:.2f}"), NUMBERS)) if draw(st.integers(0, 6)) == 0 else f"{t:.2f}"


@st.composite
def rhubarb_tsv(draw):
    t, rows = 0.0, []
    for _ in range(draw(st.integers(0, 8))):
        t += draw(st.floats(0, 0.4))
        shape = draw(st.sampled_from(RHUBARB_SHAPES)) if draw(st.integers(0, 8)) else draw(LABELS)
        rows.append(f"{_time(draw, t)}\t{shape}")
    return "rhubarb-tsv", ".tsv", draw(mutated(rows))


@st.composite
def rhubarb_json(draw):
    t, cues = 0.0, []
    for _ in range(draw(st.integers(0, 6))):
        a = t
        t += draw(st.floats(0, 0.4))
        shape = json.dumps(draw(st.sampled_from(RHUBARB_SHAPES))) if draw(st.integers(0, 8)) else \
            draw(st.sampled_from(['["B"]', "null", "5", '"Q"', '""']))
        cues.append(f'{{"start": {_time(draw, a)}, "end": {_time(draw, t)}, "value": {shape}}}')
    doc = '{"metadata": {"duration": %.2f}, "mouthCues": [%s]}' % (t, ", ".join(cues))
    return "rhubarb-json", ".json", draw(mutated([doc]))


@st.composite
def rhubarb_xml(draw):
    t, cues = 0.0, []
    for _ in range(draw(st.integers(0, 6))):
        a = t
        t += draw(st.floats(0, 0.4))
        shape = draw(st.sampled_from(RHUBARB_SHAPES)) if draw(st.integers(0, 8)) else draw(LABELS)
        cues.append(f'<mouthCue start="{_time(draw, a)}" end="{_time(draw, t)}">{shape}</mouthCue>')
    head = draw(st.sampled_from(['<?xml version="1.0"?>', "", '<!DOCTYPE r [<!ENTITY b "B">]>']))
    return "rhubarb-xml", ".xml", draw(mutated([head + "<rhubarbResult><mouthCues>" + "".join(cues) +
                                                "</mouthCues></rhubarbResult>"]))


@st.composite
def moho(draw):
    f, rows = 1, ["MohoSwitch1"]
    for _ in range(draw(st.integers(0, 8))):
        f += draw(st.integers(-2, 6))
        frame = str(f) if draw(st.integers(0, 6)) else draw(NUMBERS)
        rows.append(f"{frame} {draw(st.sampled_from(PRESTON_BLAIR + RHUBARB_SHAPES)) if draw(st.integers(0, 8)) else draw(LABELS)}")
    return "moho", ".dat", draw(mutated(rows))


@st.composite
def audacity(draw):
    t, rows = 0.0, []
    for _ in range(draw(st.integers(0, 6))):
        a = t
        t += draw(st.floats(0, 0.5))
        rows.append(f"{_time(draw, a)}\t{_time(draw, t)}\t{draw(LABELS)}")
    return "audacity", ".txt", draw(mutated(rows))


@st.composite
def pgo(draw):
    words = []
    f = 0
    for _ in range(draw(st.integers(0, 3))):
        a = f
        f += draw(st.integers(0, 12))
        frame = (lambda x: str(x) if draw(st.integers(0, 6)) else draw(NUMBERS))
        phs = [f"\t\t\t\t{frame(a + k)} {draw(st.sampled_from(PRESTON_BLAIR))}" for k in range(draw(st.integers(0, 2)))]
        words.append(f"\t\t\t{draw(LABELS) or 'saya'} {frame(a)} {frame(f)} {len(phs)}")
        words += phs
    n = sum(1 for w in words if w.startswith("\t\t\t") and not w.startswith("\t\t\t\t"))
    lines = ["lipsync version 1", "x.wav", draw(st.sampled_from(["24", "0", "nan", "25"])), str(f + 10), "1",
             "\tVoice", "\ttext", "\t1", "\t\tphrase", "\t\t0", f"\t\t{f}", f"\t\t{n}"] + words
    return "pgo", ".pgo", draw(mutated(lines))


@st.composite
def pg2(draw):
    words = []
    f = 0
    for _ in range(draw(st.integers(0, 3))):
        a = f
        f += draw(st.integers(0, 12))
        val = (lambda x: str(x) if draw(st.integers(0, 6)) else
               draw(st.sampled_from(["NaN", "Infinity", "1e308", "-5", "true", "null", '"3"', "[1]", "1" * 5000])))
        text = json.dumps(draw(LABELS) or "saya") if draw(st.integers(0, 8)) else draw(st.sampled_from(["5", "null"]))
        words.append(f'{{"text": {text}, "start_frame": {val(a)}, "end_frame": {val(f)}, '
                     f'"phonemes": [{{"text": "AI", "frame": {val(a)}}}]}}')
    doc = ('{"version": 2, "fps": %s, "sound_duration": %d, "voices": [{"name": "V", "phrases": [{"words": [%s]}]}]}'
           % (draw(st.sampled_from(["24", "0", "-1", "NaN", '"24"', "1e308"])), f + 10, ", ".join(words)))
    return "pg2", ".pg2", draw(mutated([doc]))


FORMATS = {"rhubarb-tsv": rhubarb_tsv, "rhubarb-json": rhubarb_json, "rhubarb-xml": rhubarb_xml, "moho": moho,
           "audacity": audacity, "pgo": pgo, "pg2": pg2}


def _run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _check(code: int, out: str, err: str) -> None:
    errors = [ln for ln in err.splitlines() if not ln.startswith("warning: ")]
    if code == 0:
        assert out.endswith("\n") and out.count("\n") == 1 and "\u2028" not in out, out[:200]
        out.encode("utf-8")
        doc = json.loads(out, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
        validate.analysis(doc, "imported timings")        # every time within the contract (≤ 24 h)
        assert not errors, err
    else:
        assert code == 2 and len(errors) == 1 and errors[0].startswith("error: "), (code, err)
        assert len(errors[0]) < 400, errors[0]


@pytest.mark.parametrize("fmt_name", FORMATS)
@FUZZ
@given(data=st.data(), detect=st.booleans())
def test_any_import_file_is_valid_timings_or_one_error(tmp_path_factory, fmt_name, data, detect):
    fmt, ext, text = data.draw(FORMATS[fmt_name]())
    path = tmp_path_factory.mktemp("imp") / f"f{ext}"
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    _check(*_run(["import", str(path), "--json"] + ([] if detect else ["--format", fmt])))


@pytest.mark.parametrize("fmt", ["pg2", "pgo", "audacity", "vtt"])
@settings(FUZZ, max_examples=max(1, EXAMPLES // 2))
@given(doc=fuzz_json.analyses())
def test_any_timings_json_exports_or_is_one_error(tmp_path_factory, fmt, doc):
    path = fuzz_json._write(tmp_path_factory, doc)
    code, out, err = _run(["export", "--format", fmt, "--timings", path])
    errors = [ln for ln in err.splitlines() if not ln.startswith("warning: ")]
    if code == 0:
        assert out.strip() and not errors, err
    else:
        assert code == 2 and len(errors) == 1 and errors[0].startswith("error: "), (code, err)
