"""Issue 9, the CLI commands added last session (export, import, captions, compare, speak, align): a hostile value
or path ends in exit 2 with exactly one `error:` line (never a traceback), output is valid UTF-8 with one JSON
document per line, and no partial or truncated output file is left behind."""
from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from addon.core.__main__ import main
from addon.core.exchange import files

ROOT = Path(__file__).resolve().parents[2]
BAD = "\udcff"           # what Python makes of a 0xff byte in a command-line argument (surrogateescape)


def _run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:          # argparse
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def _one_error(argv, needle: str = "") -> str:
    code, out, err = _run(argv)
    lines = [ln for ln in err.splitlines() if not ln.startswith("warning: ")]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("error: "), (code, err)
    assert needle in lines[0], lines[0]
    return lines[0]


def _valid_output(code: int, out: str, err: str) -> None:
    """exit 0 with UTF-8 output, or exit 2 with one error line."""
    if code == 0:
        out.encode("utf-8")                # raises on a lone surrogate
    else:
        lines = [ln for ln in err.splitlines() if not ln.startswith("warning: ")]
        assert code == 2 and len(lines) == 1 and lines[0].startswith("error: "), (code, err)


def _json_lines(out: str) -> list:
    assert "\u2028" not in out and "\u2029" not in out          # readers that split lines would cut a document
    docs = out.split("\n")
    assert docs[-1] == ""
    return [json.loads(d) for d in docs[:-1]]


# ---- export -o ---------------------------------------------------------------------------------------------------
def test_a_failing_export_leaves_the_existing_file_untouched(tmp_path):
    out = tmp_path / "out.json"
    out.write_text("precious")
    _valid_output(*_run(["export", "saya", "--format", "rhubarb-json", "--sound", BAD, "-o", str(out)]))
    assert out.read_text() == "precious"
    assert os.listdir(tmp_path) == ["out.json"]


def test_an_interrupted_export_leaves_no_temporary_file_and_the_old_file(tmp_path, monkeypatch):
    out = tmp_path / "out.srt"
    out.write_text("precious")

    def ctrl_c(*_):
        raise KeyboardInterrupt
    monkeypatch.setattr(files.os, "replace", ctrl_c)
    code, _, err = _run(["export", "saya makan", "--format", "srt", "-o", str(out)])
    assert code == 130 and err.strip() == "error: interrupted."
    assert out.read_text() == "precious" and os.listdir(tmp_path) == ["out.srt"]


@pytest.mark.parametrize("where", ["folder", "trailing-slash", "file-as-parent", "full-device"])
def test_export_to_an_unwritable_place_is_one_error(tmp_path, where):
    (tmp_path / "afile").write_text("x")
    target = {"folder": str(tmp_path), "trailing-slash": f"{tmp_path}/new/",
              "file-as-parent": f"{tmp_path}/afile/out.srt", "full-device": "/dev/full"}[where]
    _one_error(["export", "saya", "--format", "srt", "-o", target])
    assert sorted(os.listdir(tmp_path)) == ["afile"]


def test_export_to_an_empty_file_name_is_one_error_not_standard_output():
    code, out, err = _run(["export", "saya", "--format", "srt", "-o", ""])
    assert code == 2 and out == "" and err.startswith("error: "), (code, out, err)


def test_export_replaces_an_existing_file_whole(tmp_path):
    out = tmp_path / "out.srt"
    out.write_text("x" * 100_000)
    code, _, err = _run(["export", "saya", "--format", "srt", "-o", str(out)])
    assert code == 0, err
    assert out.read_text().startswith("1\n00:00:00,000 --> ") and len(out.read_text()) < 1000


# ---- bytes that are not UTF-8 in arguments -----------------------------------------------------------------------
@pytest.mark.parametrize("argv", [
    ["export", "saya", "--format", "rhubarb-json", "--sound", BAD],
    ["export", "saya", "--format", "rhubarb-xml", "--sound", BAD],
    ["export", "saya", "--format", "pg2", "--voice", BAD],
    ["export", "saya", "--format", "pgo", "--sound", f"a{BAD}.wav"],
])
def test_non_utf8_arguments_never_reach_the_output(argv):
    _valid_output(*_run(argv))


def test_non_utf8_text_of_an_import_is_one_error(tmp_path):
    p = tmp_path / "a.tsv"
    p.write_text("0.00\tB\n0.30\tX\n")
    _one_error(["import", str(p), "--text", f"saya{BAD}"], "UTF-8")


def test_non_utf8_voice_of_an_import_is_one_error(tmp_path):
    p = tmp_path / "a.pg2"
    _run(["export", "saya", "--format", "pg2", "-o", str(p)])
    _one_error(["import", str(p), "--voice", BAD], "UTF-8")


# ---- numbers -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("offset", ["nan", "inf", "-inf", "1e300", "-5"])
def test_captions_offset_that_is_not_a_sensible_time_is_one_error(offset):
    _one_error(["captions", "saya makan", f"--offset={offset}"], "offset")


def test_captions_offset_within_a_day_still_works():
    code, out, _ = _run(["captions", "saya", "--offset", "3600"])
    assert code == 0 and "01:00:00," in out


def test_export_refuses_a_negative_max_chars_as_captions_does():
    _one_error(["export", "saya", "--format", "srt", "--max-chars", "-5"], "--max-chars")


# ---- one JSON document per line (U+2028) ------------------------------------------------------------------------
LS = "saya\u2028makan"


def test_speak_json_is_one_line_without_raw_line_separators(tmp_path):
    code, out, err = _run(["speak", LS, "-o", str(tmp_path / "s.wav"), "--json"])
    assert code == 0, err
    (doc,) = _json_lines(out)
    assert doc["words"]


def test_align_json_is_one_line_without_raw_line_separators(tmp_path):
    wav = tmp_path / "s.wav"
    assert _run(["speak", "saya makan", "-o", str(wav)])[0] == 0
    code, out, err = _run(["align", str(wav), LS, "--json"])
    assert code == 0, err
    (doc,) = _json_lines(out)
    assert len(doc["words"]) == 2


def test_compare_json_is_one_line_without_raw_line_separators(tmp_path):
    wav = tmp_path / "s.wav"
    assert _run(["speak", "saya makan", "-o", str(wav)])[0] == 0
    code, out, err = _run(["compare", LS, str(wav), "--json"])
    assert code == 0, err
    (doc,) = _json_lines(out)
    assert doc["summary"]["words"] == 2


def test_import_json_is_one_line_without_raw_line_separators(tmp_path):
    p = tmp_path / "w.pg2"
    _run(["export", "saya makan", "--format", "pg2", "-o", str(p)])
    p.write_text(p.read_text().replace('"text": "saya"', '"text": "sa\u2028ya"'), encoding="utf-8")
    code, out, err = _run(["import", str(p), "--json"])
    assert code == 0, err
    _json_lines(out)


def test_align_text_file_errors_are_a_plain_sentence(tmp_path):
    wav = tmp_path / "s.wav"
    assert _run(["speak", "saya", "-o", str(wav)])[0] == 0
    msg = _one_error(["align", str(wav), "--file", str(tmp_path)])
    assert "Errno" not in msg and "folder" in msg


# ---- import from a pipe (process substitution) ----------------------------------------------------------------
def test_import_reads_a_pipe_as_the_shell_gives_it(tmp_path):
    fifo = tmp_path / "cues.tsv"
    os.mkfifo(fifo)
    writer = subprocess.Popen(["sh", "-c", f"printf '0.00\\tB\\n0.30\\tD\\n0.50\\tX\\n' > '{fifo}'"])
    code, out, err = _run(["import", str(fifo), "--json"])
    writer.wait(timeout=30)
    assert code == 0, err
    assert _json_lines(out)[0]["duration"] == pytest.approx(0.5)


def test_import_of_a_device_is_one_error():
    _one_error(["import", "/dev/zero"], "not a regular file")


# ---- a closed pipe -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv", [["export", "-", "--format", "audacity"], ["captions", "-"],
                                  ["export", "-", "--format", "animation"]])
def test_a_reader_that_goes_away_gets_no_traceback(argv):
    text = ("saya makan nasi goreng di rumah. " * 400 + "\n") * 3
    p = subprocess.Popen([sys.executable, "-m", "addon.core", *argv], cwd=ROOT, stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdin.write(text.encode())
    p.stdin.close()
    p.stdout.read(10)
    p.stdout.close()                                        # `| head -c 10`
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) in (0, 141) and "Traceback" not in err, err


# ---- export of timings the contract allows but Lafal never writes (found by fuzzing export) -------------------
SPARSE = {   # words and syllables without start/end (optional in the contract), a word without syllables
    "no word spans": {"words": [{"syllables": [{"phonemes": [{"symbol": "s", "start": 0.0, "end": 0.1},
                                                             {"symbol": "a", "start": 0.1, "end": 0.25}]}]}]},
    "a word without syllables": {"words": [{"text": "x", "start": 0, "end": 0.1, "syllables": []},
                                           {"text": "a", "start": 0.1, "end": 0.3, "syllables": [
                                               {"phonemes": [{"symbol": "a", "start": 0.1, "end": 0.3}]}]}]},
    "a syllable without phonemes": {"words": [{"syllables": [{"phonemes": []}, {"phonemes": [
        {"symbol": "a", "start": 0.0, "end": 0.2}]}]}]},
    "flat phonemes": {"phonemes": [{"symbol": "a", "start": 0.0, "end": 0.2}]},
}


@pytest.mark.parametrize("fmt", ["pg2", "pgo", "audacity", "srt", "vtt", "rhubarb-tsv", "moho"])
@pytest.mark.parametrize("case", SPARSE, ids=list(SPARSE))
def test_export_of_sparse_timings_is_output_or_one_error(tmp_path, case, fmt):
    p = tmp_path / "t.json"
    p.write_text(json.dumps(SPARSE[case]))
    code, out, err = _run(["export", "--format", fmt, "--timings", str(p)])
    _valid_output(code, out, err)
    if code == 0:
        assert out.strip()


# ---- analyze --names FILE|LIST: a path that is not a readable file ----------------------------------------------
@pytest.mark.parametrize("spec", ["folder", "/dev/null", "missing"])
def test_names_given_as_a_path_that_is_not_a_file_is_one_error(tmp_path, spec):
    path = {"folder": str(tmp_path), "/dev/null": "/dev/null", "missing": str(tmp_path / "names.txt")}[spec]
    _one_error(["analyze", "saya", "--names", path], path)


def test_names_as_a_list_and_as_a_file_still_work(tmp_path):
    f = tmp_path / "names.txt"
    f.write_text("# cast\nEddy\n", encoding="utf-8")
    for spec in ("Eddy,Helena", str(f)):
        code, out, err = _run(["analyze", "Eddy makan", "--names", spec, "--json"])
        assert code == 0, err


# ---- findings in files of other owners (NOTES.md): strict xfail until fixed there -------------------------------
@pytest.mark.parametrize("cmd", [["animate", "saya", "--json"], ["export", "saya", "--format", "animation"]])
def test_an_absurdly_low_frame_rate_is_one_error(cmd):
    _one_error(cmd + ["--fps", "1e-300"], "frame rate")


def _limited(argv):
    """The CLI in a child with 1.5 GB of address space (so an unbounded read fails fast instead of eating RAM)."""
    import resource

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (1500 * 2 ** 20, resource.RLIM_INFINITY))
    return subprocess.run([sys.executable, "-m", "addon.core", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=120, preexec_fn=cap)


@pytest.mark.parametrize("cmd", [["export", "--format", "srt"], ["captions"]])
def test_timings_from_a_device_are_refused_without_reading_it(cmd):
    r = _limited(cmd + ["--timings", "/dev/zero"])
    assert r.returncode == 2 and "not a regular file" in r.stderr, r.stderr


@pytest.mark.parametrize("cmd", [["analyze", "--file", "/dev/zero"], ["speak", "--file", "/dev/zero", "-o", "x.wav"],
                                 ["align", "x.wav", "--file", "/dev/zero"], ["export", "--file", "/dev/zero",
                                                                              "--format", "srt"]])
def test_text_files_that_are_devices_are_refused_without_reading_them(cmd):
    r = _limited(cmd)
    assert r.returncode == 2 and "not a regular file" in r.stderr, r.stderr


@pytest.mark.parametrize("cmd", [["animate"], ["report"]])
def test_animate_timings_from_a_device_are_refused_without_reading_it(cmd):
    r = _limited(cmd + ["--timings", "/dev/zero"])
    assert r.returncode == 2 and "not a regular file" in r.stderr, r.stderr
