"""Issue 9, the exchange formats (core/exchange): every hostile file or value ends in one LafalInputError sentence
(never a RecursionError, OverflowError, ValueError traceback, a hang or silent acceptance of absurd times), and
what Lafal writes stays readable by the tools it is written for."""
from __future__ import annotations

import os
import signal
import stat
import xml.parsers.expat

import pytest

from addon.core import validate
from addon.core.analyze import analyze
from addon.core.errors import LafalInputError
from addon.core.exchange import files, formats, moho, papagayo, rhubarb

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

PG2_WORD = ('{{"fps": 24, {extra} "voices": [{{"name": "v", "phrases": [{{"words": [{{"text": {text}, '
            '"start_frame": {a}, "end_frame": {b}, "phonemes": []}}]}}]}}]}}')


def _pg2(text='"saya"', a="0", b="10", extra=""):
    return PG2_WORD.format(text=text, a=a, b=b, extra=extra)


def _import(tmp_path, name: str, data: bytes | str, **kw):
    p = tmp_path / name
    p.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
    return formats.import_file(str(p), **kw)


def _refused(tmp_path, name, data, needle="", **kw) -> str:
    with pytest.raises(LafalInputError) as exc:
        _import(tmp_path, name, data, **kw)
    msg = str(exc.value)
    assert needle in msg, msg
    assert "\n" not in msg and len(msg) < 400, msg
    return msg


# ---- nested and huge JSON ---------------------------------------------------------------------------------------
DEEP = "[" * 100_000 + "]" * 100_000


@pytest.mark.parametrize("name,data", [
    ("deep.json", '{"mouthCues": ' + DEEP + "}"),
    ("deep.pg2", '{"fps": 24, "voices": ' + DEEP + "}"),
    ("digits.json", '{"mouthCues": [{"start": 0, "end": 1' + "0" * 5000 + ', "value": "B"}]}'),
    ("digits.pg2", _pg2(b="1" + "0" * 5000)),
])
def test_deeply_nested_or_5000_digit_json_is_one_sentence(tmp_path, name, data):
    _refused(tmp_path, name, data)


def test_pg2_voices_of_a_deeply_nested_file_is_one_sentence():
    with pytest.raises(LafalInputError):
        papagayo.voice_names('{"voices": ' + DEEP + "}", "pg2")


# ---- XML: no DOCTYPE, no entities --------------------------------------------------------------------------------
LOL = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">' +
       "".join(f'<!ENTITY {c} "{("&" + p + ";") * 10}">' for p, c in zip("abcdef", "bcdefg")) +
       ']><rhubarbResult><mouthCues><mouthCue start="0" end="1">&g;</mouthCue></mouthCues></rhubarbResult>')
SMALL_ENTITY = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY b "B">]><rhubarbResult><mouthCues>'
                '<mouthCue start="0.00" end="0.50">&b;</mouthCue></mouthCues></rhubarbResult>')
EXTERNAL = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><rhubarbResult>'
            '<mouthCues><mouthCue start="0" end="1">&x;</mouthCue></mouthCues></rhubarbResult>')


@pytest.mark.parametrize("doc", [LOL, SMALL_ENTITY, EXTERNAL], ids=["billion-laughs", "small-entity", "external"])
def test_xml_with_a_doctype_is_refused_before_any_entity_is_expanded(doc):
    with pytest.raises(LafalInputError, match="DOCTYPE"):
        rhubarb.read_xml(doc)


def test_plain_rhubarb_xml_still_reads():
    text = rhubarb.write_xml(analyze("saya makan"), "a&b<c>.wav")
    cues = rhubarb.read_xml(text)
    assert cues[0].start == 0 and cues[-1].end > 0.5 and {c.value for c in cues} <= set("ABCDEFGHX")


def test_rhubarb_xml_sound_name_with_control_characters_stays_well_formed():
    text = rhubarb.write_xml(analyze("saya"), "a\x00b\x01c\x1f.wav")
    p = xml.parsers.expat.ParserCreate()
    p.Parse(text, True)          # raises ExpatError on a control character
    assert "abc.wav" in text


# ---- numbers: NaN, inf, 1e308, 5000 digits, negative, beyond a day ----------------------------------------------
BEYOND = validate.MAX_SECONDS + 1


@pytest.mark.parametrize("name,data", [
    ("big.tsv", "0\tB\n1e308\tX\n"),
    ("day.tsv", f"0\tB\n{BEYOND}\tX\n"),
    ("big.json", '{"mouthCues": [{"start": 0, "end": 1e308, "value": "B"}]}'),
    ("big.xml", '<rhubarbResult><mouthCues><mouthCue start="0" end="1e308">B</mouthCue></mouthCues></rhubarbResult>'),
    ("huge.dat", "MohoSwitch1\n1 AI\n99999999999 rest\n"),
    ("day.txt", f"0\t{BEYOND}\tsaya\n"),
    ("huge.pgo", "lipsync version 1\nx.wav\n24\n100\n1\n\tV\n\tsaya\n\t1\n\t\tsaya\n\t\t0\n\t\t10\n\t\t1\n"
                 "\t\t\tsaya 0 999999999 0\n"),
    ("huge.pg2", _pg2(b="9999999999999")),
    ("float.pg2", _pg2(a="1e308")),
    ("duration.pg2", _pg2(extra='"sound_duration": 1e300,')),
])
def test_times_beyond_a_day_are_refused_not_animated(tmp_path, name, data):
    _refused(tmp_path, name, data)


@pytest.mark.parametrize("name,data", [
    ("inf.pg2", _pg2(a="Infinity")), ("nan.pg2", _pg2(b="NaN")), ("bool.pg2", _pg2(a="true")),
    ("list.pg2", _pg2(a="[0]")),
    ("digits.dat", "MohoSwitch1\n1 AI\n" + "9" * 5000 + " rest\n"),
    ("super.dat", "MohoSwitch1\n1 AI\n\u00b25 rest\n"),
    ("arabic.dat", "MohoSwitch1\n\u0661 AI\n5 rest\n"),
])
def test_frames_that_are_not_plain_numbers_are_one_sentence(tmp_path, name, data):
    _refused(tmp_path, name, data)


def test_a_moho_file_with_only_its_header_is_one_sentence(tmp_path):     # found by the import fuzz
    _refused(tmp_path, "head.dat", "\ufeffMohoSwitch1\r\n", "no switch keys")


def test_moho_frames_going_back_in_time_are_refused(tmp_path):
    _refused(tmp_path, "back.dat", "MohoSwitch1\n10 AI\n2 E\n20 rest\n", "frame")


@pytest.mark.parametrize("name,data", [
    ("digits.tsv", "0\tB\n" + "1" * 5000 + "\tX\n"),
    ("digits.txt", "0\t" + "1" * 5000 + "\tsaya\n"),
    ("inf.txt", "0\t1e309\tsaya\n"),
])
def test_a_bad_value_is_shown_short_in_the_message(tmp_path, name, data):
    msg = _refused(tmp_path, name, data)
    assert len(msg) < 200 and "1" * 60 not in msg, msg


@pytest.mark.parametrize("text", ['["saya"]', "5", "null", '{"a": 1}'])
def test_pg2_word_text_that_is_not_a_string_is_refused(tmp_path, text):
    _refused(tmp_path, "w.pg2", _pg2(text=text), "text")


def test_pg2_errors_of_their_own_are_not_hidden_behind_a_generic_message(tmp_path):
    doc = papagayo.write_pg2(analyze("saya makan"))
    _refused(tmp_path, "v.pg2", doc, "no voice named 'Nobody'", voice="Nobody")
    _refused(tmp_path, "f.pg2", doc.replace('"fps": 24', '"fps": -3'), "frame rate")


# ---- line breaks --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("sep", ["\u2028", "\x0c", "\x1c", "\x85"])
def test_only_newlines_end_a_line_of_a_label_track(tmp_path, sep):
    out = _import(tmp_path, "l.txt", f"0\t0.5\tsa{sep}ya\n0.5\t1\tmakan\n")
    assert len(out["words"]) >= 2 and out["words"][-1]["text"] == "makan"


def test_old_mac_line_endings_still_read(tmp_path):
    out = _import(tmp_path, "cr.tsv", "0.00\tB\r0.30\tD\r0.50\tX\r")
    assert out["duration"] == pytest.approx(0.5)


# ---- files that are not regular files, or too big --------------------------------------------------------------
@pytest.fixture
def no_hang():
    """Turn a blocking open (a FIFO without a writer) into a test failure after 3 s instead of a hang."""
    def stuck(*_):
        raise TimeoutError("blocked")
    old = signal.signal(signal.SIGALRM, stuck)
    signal.alarm(3)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path, no_hang):
    fifo = tmp_path / "pipe.tsv"
    os.mkfifo(fifo)
    with pytest.raises(LafalInputError, match="not a regular file"):
        formats.read_text(str(fifo))


def test_a_device_is_refused_as_not_a_regular_file(no_hang):
    # /dev/null stands in for /dev/zero or /dev/urandom, which an unguarded read() would read forever
    with pytest.raises(LafalInputError, match="not a regular file"):
        formats.read_text("/dev/null")


def test_a_file_bigger_than_the_limit_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(files, "MAX_BYTES", 1000)
    p = tmp_path / "big.tsv"
    p.write_text("0\tB\n" * 500)
    with pytest.raises(LafalInputError, match="too big"):
        formats.read_text(str(p))


def test_more_cues_than_the_limit_are_refused_before_any_analysis(tmp_path, monkeypatch):
    monkeypatch.setattr(files, "MAX_ITEMS", 50)
    _refused(tmp_path, "many.tsv", "".join(f"{k / 100:.2f}\t{'BC'[k % 2]}\n" for k in range(60)), "more than")


# ---- what Lafal writes reads back ------------------------------------------------------------------------------
def test_pgo_with_line_breaks_in_the_voice_name_reads_back(tmp_path):
    doc = papagayo.write_pgo(analyze("saya makan"), voice="Ibu\nGuru\tA")
    spans, _, _ = papagayo.read_pgo(doc)
    assert [s.text for s in spans] == ["saya", "makan"]
    assert papagayo.voice_names(doc, "pgo") == ["Ibu Guru\tA"]
    assert "my  song.wav" in papagayo.write_pgo(analyze("saya"), sound_path="my  song.wav")   # names kept as given


def test_moho_write_then_read_gives_the_same_shapes():
    text = moho.write(analyze("saya makan nasi"), 24)
    assert moho.read(text, 24)[0].value == text.splitlines()[1].split()[1]


# ---- writing files -----------------------------------------------------------------------------------------------
def test_a_failed_write_leaves_the_existing_file_as_it_was(tmp_path):
    p = tmp_path / "out.json"
    p.write_text("precious")
    with pytest.raises(LafalInputError):
        files.write_text(str(p), "bad \udcff text")
    assert p.read_text() == "precious"
    assert os.listdir(tmp_path) == ["out.json"]          # no temporary file left


def test_writing_replaces_the_file_whole_and_keeps_its_mode(tmp_path):
    p = tmp_path / "out.srt"
    p.write_text("old " * 1000)
    os.chmod(p, 0o640)
    files.write_text(str(p), "new\n")
    assert p.read_text() == "new\n" and stat.S_IMODE(os.stat(p).st_mode) == 0o640
    assert os.listdir(tmp_path) == ["out.srt"]


@pytest.mark.parametrize("make", ["folder", "slash", "file-parent", "missing-parent"])
def test_unwritable_targets_are_one_sentence_and_leave_nothing(tmp_path, make):
    (tmp_path / "afile").write_text("x")
    target = {"folder": tmp_path, "slash": f"{tmp_path}/new/", "file-parent": tmp_path / "afile" / "o.srt",
              "missing-parent": tmp_path / "no" / "o.srt"}[make]
    with pytest.raises(LafalInputError) as exc:
        files.write_text(str(target), "text\n")
    assert str(target).rstrip("/") in str(exc.value)
    assert sorted(os.listdir(tmp_path)) == ["afile"]


def test_a_full_device_is_one_sentence():
    with pytest.raises(LafalInputError, match="No space"):
        files.write_text("/dev/full", "text\n")


def test_a_device_is_written_in_place_not_replaced():
    files.write_text("/dev/null", "text\n")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


# ---- a line record edited by hand (the Text datablock ``Lafal: <character> <line>.json``) ------------------------
def _record():
    from addon.core.exchange import edits
    return edits.new_record(analyze("saya makan apel"), "Face", "1")


def _edit(**kw):
    e = {"kind": "span", "level": "word", "word": 0, "syllable": None, "phoneme": None, "word_text": "saya",
         "start_delta": 0.0, "end_delta": 0.0}
    e.update(kw)
    return e


BAD_RECORDS = {
    "edit not an object": lambda r: r["edits"].append("x"),
    "edit without kind": lambda r: r["edits"].append({}),
    "unknown kind": lambda r: r["edits"].append(_edit(kind="zzz")),
    "span without word": lambda r: r["edits"].append({"kind": "span", "level": "word"}),
    "word as a list": lambda r: r["edits"].append(_edit(word=[0])),
    "word -1": lambda r: r["edits"].append(_edit(word=-1)),
    "word 99": lambda r: r["edits"].append(_edit(word=99)),
    "delta a string": lambda r: r["edits"].append(_edit(start_delta="x")),
    "delta 1e308": lambda r: r["edits"].append(_edit(word=2, end_delta=1e308)),
    "viseme a string": lambda r: r["edits"].append({"kind": "viseme", "word": 0, "syllable": 0, "phoneme": 0,
                                                    "viseme": "x"}),
    "viseme 42": lambda r: r["edits"].append({"kind": "viseme", "word": 0, "syllable": 0, "phoneme": 0,
                                              "viseme": 42}),
    "viseme of 5000 digits": lambda r: r["edits"].append({"kind": "viseme", "word": 0, "syllable": 0,
                                                          "phoneme": 0, "viseme": 10 ** 5000}),
    "hold a string": lambda r: r["edits"].append({"kind": "hold", "word": 0, "syllable": 0, "phoneme": 0,
                                                  "seconds": "x"}),
    "base words a string": lambda r: r["base"].__setitem__("words", "x"),
    "base phoneme start a string": lambda r: r["base"]["words"][0]["syllables"][0]["phonemes"][0]
    .__setitem__("start", "x"),
    "start frame a string": lambda r: r.__setitem__("start_frame", "abc"),
    "start frame 1e308": lambda r: r.__setitem__("start_frame", 1e308),
}


@pytest.mark.parametrize("case", BAD_RECORDS, ids=list(BAD_RECORDS))
def test_a_hand_edited_record_is_one_sentence_for_every_use(case):
    from addon.core.exchange import edits
    rec = _record()
    BAD_RECORDS[case](rec)
    for use in (edits.check_record, lambda r: edits.set_hold(r, 1, 0, 0, 0.05),
                lambda r: edits.rebase(r, analyze("saya makan apel")), edits.clear,
                lambda r: edits.set_span(r, "word", 1, None, None, 0.3, 0.7)):
        with pytest.raises(LafalInputError) as exc:
            use(rec)
            edits.check_record(rec)            # clear() need not look at the edits; the next load does
        assert "\n" not in str(exc.value) and len(str(exc.value)) < 300


@pytest.mark.parametrize("start,end", [(float("nan"), 1.0), (0.6, float("inf")), (0.6, 1e308), (-1.0, 0.2)])
def test_a_span_edit_outside_the_line_is_one_sentence(start, end):
    from addon.core.exchange import edits
    with pytest.raises(LafalInputError):
        edits.set_span(_record(), "word", 2, None, None, start, end)


def test_a_negative_index_does_not_address_the_last_word():
    from addon.core.exchange import edits
    with pytest.raises(LafalInputError, match="no word at word -1"):
        edits.set_span(_record(), "word", -1, None, None, 0.0, 0.2)


def test_records_lafal_makes_still_pass_the_check():
    from addon.core.exchange import edits
    rec = edits.set_span(_record(), "word", 1, None, None, 0.35, 0.8)
    rec = edits.set_viseme(rec, 0, 0, 0, 3)
    rec = edits.set_hold(rec, 1, 0, 0, 0.05)
    assert edits.check_record(rec) is rec and len(rec["edits"]) == 3
