"""Issue 9.12: `animate --json` on a long text streams the same document it printed before, a piece at a time.

Memory is measured by benchmarks/bench_animate_memory.py, not here."""
from __future__ import annotations

import contextlib
import dataclasses
import functools
import io
import json

import numpy as np
import pytest

from addon.core import coart
from addon.core.__main__ import main
from addon.core.analyze import analyze
from addon.core.commands import LazyObject, json_line, write_json_line
from addon.core.coart import constraints, dominance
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
    monkeypatch.setattr(coart, "KEYS_APART", 3)       # blocks of 3: the last one short (16 channels)
    assert _streamed(a, frames="none") == want


def _long_text(words: int) -> str:
    out, n, i = [], 0, 0
    while n < words:
        out.append(TABLE5_SENTENCES[i % len(TABLE5_SENTENCES)])
        n += len(out[-1].split())
        i += 1
    return " ".join(out)


def _chunk_mismatches(analysis, fps, start, controls, chunk_frames, margin=None):
    """Run the per-frame passes chunk by chunk (coart._Chunks) and count the chunks whose kept frames differ in any
    bit from the whole clip's run_passes (values, class weights, mandatory); and the number of chunks."""
    c = coart.make_controls(**controls)
    whole = coart.run_passes(analysis, fps, start, c, keep_blended=False)
    chunks = coart._Chunks(whole["timed"], whole["plan"], whole["context"], c, chunk_frames)
    if margin is not None:
        chunks.margin = margin
    scaled = functools.partial(coart._scaled, controls=c)
    bad = n = 0
    for sub, segs, phon, pauses, keep in chunks:
        n += 1
        values, cls_w = dominance.blend(segs, ctx=sub, controls=c, target_of=scaled)
        fixed = constraints.apply(values, cls_w, ctx=sub, timed=phon, controls=c, target_of=scaled,
                                  plan=dataclasses.replace(whole["plan"], pauses=pauses))
        rows = slice(sub.first_frame - start + keep.start, sub.first_frame - start + keep.stop)
        bad += not (np.array_equal(values[keep], whole["values"][rows])
                    and np.array_equal(cls_w[keep], whole["class_weights"][rows])
                    and np.array_equal(fixed.mandatory[keep], whole["mandatory"][rows]))
    return bad, n


LONG = _long_text(1000)   # ~5,200 segments: more than one batch of dominance.CHUNK


@pytest.mark.parametrize("text,fps,start,controls", [
    (LONG, 24, 1, {}),
    (LONG, 60, 0, {"min_hold": 0.12, "style": "clear"}),
    ((MIXED + " ") * 12, 23.976, 100, {"smoothing": 0.1, "min_hold": 0.0}),
    ((MIXED + " ") * 12, 30, 7, {"anticipation": 0.08, "min_hold": 0.2, "rest_pause": 0.1}),
])
def test_per_frame_passes_in_chunks_give_the_whole_clips_arrays_bit_for_bit(text, fps, start, controls):
    bad, n = _chunk_mismatches(analyze(text), fps, start, controls, chunk_frames=250)
    assert n > 10 and bad == 0


def test_chunks_without_their_margin_would_differ():
    # the comparison above sees a chunk edge's effect: with no margin of frames computed beyond the kept ones
    # (the hold filter's padding, vowels cut by the edge) chunks come out different
    bad, n = _chunk_mismatches(analyze(LONG), 60, 1, {"min_hold": 0.12}, chunk_frames=250, margin=0)
    assert bad > n // 2


@pytest.mark.parametrize("frames", ["weights", "none"])
def test_chunked_streamed_animation_is_byte_identical_to_the_unchunked_document(frames):
    for text in (LONG, (MIXED + " ") * 12):
        a = analyze(text)
        want = json_line(coart.animate(a, fps=25, frames=frames), compact=True) + "\n"
        assert _streamed(a, fps=25, frames=frames, chunk_frames=400) == want


def test_a_clip_starting_before_frame_zero_is_not_cut():
    # the chunks' window rows are exact only for start frames >= 0 (see coart._Chunks)
    a = analyze(LONG)
    c = coart.make_controls()
    whole = coart.run_passes(a, 24, -50, c, keep_blended=False)
    chunks = list(coart._Chunks(whole["timed"], whole["plan"], whole["context"], c, 250))
    assert len(chunks) == 1
    assert _streamed(a, start_frame=-50, chunk_frames=250) == json_line(coart.animate(a, start_frame=-50),
                                                                        compact=True) + "\n"


def test_rounded_store_gives_np_round_also_for_values_outside_its_codes():
    x = np.random.default_rng(3).random((50, 4)) * 2
    store = coart._Rounded(100, 4, 4)
    store.put(slice(0, 50), x)
    assert store.data.dtype == np.uint16 and np.array_equal(store.rounded(slice(1, 3))[:50], np.round(x[:, 1:3], 4))
    y = x.copy()
    y[3, 2], y[7, 0] = 7.25, -0.5          # beyond uint16 codes: the store turns into the rounded floats
    store.put(slice(50, 100), y)
    assert np.array_equal(store.rounded(), np.round(np.concatenate([x, y]), 4))


def _random_timings(seed: int, n: int) -> dict:
    """A flat ANALYSIS of ``n`` random phonemes: lengths 0-0.4 s (some zero), gaps up to 2.5 s (most none)."""
    from addon.core import phonemes
    rng = np.random.default_rng(seed)
    symbols = sorted(s for s in phonemes.inventory() if s != phonemes.SILENCE)
    out, t = [], 0.3
    for _ in range(n):
        gap = 0.0 if rng.random() < 0.8 else float(rng.choice([0.05, 0.2, 0.35, 1.0, 2.5]) * rng.random())
        length = 0.0 if rng.random() < 0.03 else float(rng.random() * 0.4)
        t += gap
        out.append({"symbol": str(rng.choice(symbols)), "start": t, "end": t + length})
        t += length
    return {"phonemes": out, "duration": t + 0.5}


@pytest.mark.parametrize("seed,fps", [(1, 24), (2, 60), (3, 29.97)])
def test_chunks_are_exact_on_random_timings_with_odd_lengths_and_pauses(seed, fps):
    bad, n = _chunk_mismatches(_random_timings(seed, 2500), fps, 1, {"min_hold": 0.1}, chunk_frames=300)
    assert n > 10 and bad == 0
