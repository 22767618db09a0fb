"""Issue 9.12: `animate --json` on a long text streams the same document it printed before, a piece at a time.

Memory is measured by benchmarks/bench_animate_memory.py, not here."""
from __future__ import annotations

import contextlib
import io
import json

import pytest

from addon.core import coart
from addon.core.__main__ import main
from addon.core.analyze import analyze
from addon.core.commands import LazyObject, json_line, write_json_line
from addon.core.commands.animate import lazy_channels
from tests.helpers import TABLE5_SENTENCES

MIXED = ("Tunggu... Apa? Ya! Baik, kita pergi sekarang; lalu pulang. Harganya Rp 25.000, tanggal 17 Agustus. "
         "Pulau kerbau sungai santai amboi -- foto video fasilitas: bibi mama papa, maaf saat itu!")


def _streamed(analysis, **kw) -> str:
    out = io.StringIO()
    write_json_line(out, lazy_channels(coart.animation_parts(analysis, **kw)))
    return out.getvalue()


@pytest.mark.parametrize("fps", [23.976, 24, 60])
@pytest.mark.parametrize("frames", ["weights", "none"])
def test_streamed_animation_is_byte_identical_to_json_line_of_animate(fps, frames):
    for text, controls in [(MIXED, {}), (" ".join(TABLE5_SENTENCES), {"style": "clear", "min_hold": 0.12}),
                           ("bapak rakyat makmur", {"smoothing": 0.1, "intensity": 0.7, "tolerance": 0.005})]:
        a = analyze(text)
        want = json_line(coart.animate(a, fps=fps, start_frame=5, frames=frames, **controls), compact=True) + "\n"
        assert _streamed(a, fps=fps, start_frame=5, frames=frames, **controls) == want


def test_writer_gives_json_dumps_of_the_same_document_with_lazy_parts():
    doc = {"a": 1, "ch": {"x": [[1, 0.5], [2, 0.25]], "y\u2028": []}, "items": [{"k": i / 3} for i in range(5000)],
           "empty": [], "s": "é\u2029", "f": 2.5, "n": None, "t": True}
    out = io.StringIO()
    write_json_line(out, [("a", 1), ("ch", LazyObject(iter(doc["ch"].items()))), ("items", iter(doc["items"])),
                          ("empty", iter([])), ("s", doc["s"]), ("f", 2.5), ("n", None), ("t", True)])
    assert out.getvalue() == json_line(doc, compact=True) + "\n"
    assert json.loads(out.getvalue()) == doc


def test_cli_animate_json_prints_the_library_document_for_each_line(tmp_path):
    path = tmp_path / "texts.txt"
    path.write_text("saya makan nasi.\nApa kabar, Bapak?\n", encoding="utf-8")
    for frames in ("none", "weights"):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["animate", "--json", "--frames", frames, "--fps", "25", "--file", str(path)]) == 0
        want = "".join(json_line(coart.animate(analyze(t), fps=25, frames=frames), compact=True) + "\n"
                       for t in ("saya makan nasi.", "Apa kabar, Bapak?"))
        assert buf.getvalue() == want


def test_keys_made_one_channel_at_a_time_are_those_of_all_channels_together(monkeypatch):
    a = analyze(MIXED + " " + " ".join(TABLE5_SENTENCES))
    want = json_line(coart.animate(a, frames="none"), compact=True) + "\n"
    monkeypatch.setattr(coart, "KEYS_TOGETHER", 0)   # what a clip longer than keys.BLOCK frames does
    assert _streamed(a, frames="none") == want
