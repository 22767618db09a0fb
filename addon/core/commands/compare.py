"""Feedback on a learner's recording: timing per word and syllable against the guide voice, confidence, e/é.

``compare(text, recording)`` (also used by the Blender panel):
1. the text is analysed; the recording is aligned to it (audio.align) and so is the guide voice (audio.speak,
   or a guide recording of your own with ``guide=``);
2. durations are compared after removing the overall tempo (a learner who speaks slower throughout is not "too
   long" everywhere): ratio = (learner duration / learner speech) / (guide duration / guide speech);
3. e/é: each word with an e or é is spoken alone by the guide voices (female and male) as written and with its
   e/é swapped; the learner's word (its aligned stretch) is matched to each by DTW on MFCCs, scoring only the
   frames matched to the e vowels. A word much closer to the swapped reading (cost ratio EVOWEL_RATIO) was said
   with the other vowel — the e/é mistake the paper's "teras" shows;
4. per syllable: too short (missing?) or too long, and vowels held much longer or shorter than the guide's.
"""
from __future__ import annotations

import argparse
import os
import tempfile

from ..errors import LafalInputError
from . import json_line

# Duration ratios (tempo removed) beyond which timing is noted: just outside what one native speaker's correct
# readings reach (benchmarks/bench_compare_human.py: 99.5th percentiles word 1.71, syllable 1.91, vowel 2.52;
# 0.5th: word 0.71, syllable 0.56, vowel 0.41) — tuned on those 24 recordings, no held-out set.
LONG, SHORT = 1.8, 0.6            # word
SYL_LONG, SYL_SHORT = 2.1, 0.4    # syllable
VOWEL_LONG, VOWEL_SHORT = 2.6, 0.38
UNCLEAR = 0.4                     # word confidence under this: "does not sound like the text"
EVOWEL_RATIO = 1.5               # e-vowel cost as written / with e and é swapped, from which the vowel is noted
EVOWEL_VOICES = ("female", "male")
PAD_S = 0.03                      # around a word's aligned stretch
HOP_S = 0.01
SWAP = {"e": ("E", 7), "E": ("e", 9)}
NAMES = {"e": "e (schwa, as in 'beras')", "E": "é (as in 'saté')"}


def _speech(an: dict) -> float:
    return sum(w["end"] - w["start"] for w in an["words"]) or 1e-6


def _ratio(d_learner: float, d_guide: float, tempo: float) -> float:
    return round((d_learner / tempo) / max(d_guide, 1e-3), 3)


def _note(kind: str, message: str) -> dict:
    return {"kind": kind, "message": message}


def _vowel(syl: dict):
    return next((p for p in syl["phonemes"] if p["symbol"] in ("a", "e", "E", "i", "o", "u", "au", "ai", "oi")), None)


def _syllables(lw: dict, gw: dict, tempo: float) -> list[dict]:
    out = []
    for ls, gs in zip(lw["syllables"], gw["syllables"]):
        r = _ratio(ls["end"] - ls["start"], gs["end"] - gs["start"], tempo)
        notes = []
        lv, gv = _vowel(ls), _vowel(gs)
        vr = _ratio(lv["end"] - lv["start"], gv["end"] - gv["start"], tempo) if lv and gv else None
        if r < SYL_SHORT:
            notes.append(_note("missing", f"'{ls['text']}' is very short ({r:.2f}× the guide): said at all?"))
        elif vr is not None and vr > VOWEL_LONG and r > 1.2:
            # the syllable is long because its vowel is: say so (vowel length is what the learner controls)
            notes.append(_note("vowel_long", f"the vowel of '{ls['text']}' is held long ({vr:.2f}× the guide); "
                                             "Indonesian vowels are short and even."))
        elif r > SYL_LONG:
            notes.append(_note("too_long", f"'{ls['text']}' is drawn out ({r:.2f}× the guide)."))
        elif vr is not None and vr < VOWEL_SHORT:
            notes.append(_note("vowel_short", f"the vowel of '{ls['text']}' is clipped ({vr:.2f}× the guide)."))
        out.append({"text": ls["text"], "pattern": ls.get("pattern"), "start": round(ls["start"], 3),
                    "end": round(ls["end"], 3), "guide_duration": round(gs["end"] - gs["start"], 3),
                    "duration_ratio": r, "vowel_ratio": vr, "notes": notes})
    return out


def _vowel_cost(F_rec, syllables, voice) -> float:
    """Mean DTW distance of the learner's word to the guide voice's reading, on the frames of its e vowels."""
    import numpy as np
    from ..audio import dtw, features as feat
    from ..audio.voice import speak_words
    sp = speak_words([syllables], [None], voice=voice)
    sr = sp.sample_rate
    off = max(0.0, sp.intervals[0][0] - PAD_S)
    F_ref = feat.features(sp.samples, sr, HOP_S, start=int(off * sr), stop=int((sp.intervals[-1][1] + PAD_S) * sr))
    _, cols, cost = dtw.full(F_rec, F_ref)
    vowel = np.zeros(len(F_ref), bool)
    for sym, (a, b) in zip(sp.symbols, sp.intervals):
        if sym in SWAP:
            vowel[int((a - off) / HOP_S):int(np.ceil((b - off) / HOP_S))] = True
    on = vowel[np.clip(cols, 0, len(vowel) - 1)]
    return float(cost[on].mean() if on.any() else cost.mean())


def _evowel_ratio(samples, sr, word: dict) -> float | None:
    """Cost as written over cost with e/é swapped (the best guide voice for each); None without an e."""
    syl = [[p.get("allophone") or p["symbol"] for p in s["phonemes"]] for s in word["syllables"]]
    if not any(p in SWAP for s in syl for p in s):
        return None
    from ..audio import features as feat
    a = int(max(0.0, word["start"] - PAD_S) * sr)
    b = int(min(len(samples) / sr, word["end"] + PAD_S) * sr)
    if b - a < int(0.06 * sr):
        return None
    F_rec = feat.features(samples, sr, HOP_S, start=a, stop=b)
    swapped = [[SWAP[p][0] if p in SWAP else p for p in s] for s in syl]
    written = min(_vowel_cost(F_rec, syl, v) for v in EVOWEL_VOICES)
    other = min(_vowel_cost(F_rec, swapped, v) for v in EVOWEL_VOICES)
    return written / max(other, 1e-6)


def _evowel_note(word: dict, ratio: float | None):
    if ratio is None or ratio < EVOWEL_RATIO:
        return None
    syms = [p["symbol"] for s in word["syllables"] for p in s["phonemes"] if p["symbol"] in SWAP]
    want = word.get("respelling", word["text"])
    said = "".join("ê" if c == "é" else "é" if c == "e" else c for c in want)
    return _note("e_vowel", f"'{word['text']}' sounds like '{said}': say {NAMES[syms[0]]} — '{want}' "
                            f"(the other e matches {ratio:.1f}× better).")


def compare(text: str, recording, guide=None, voice: str = "female", lexicon=None) -> dict:
    """The learner report (see the module doc); JSON-ready."""
    from .. import audio
    from ..analyze import analyze
    if not str(text or "").strip():
        raise LafalInputError("Give the text the learner read.")
    expected = analyze(text, lexicon=lexicon)
    learner = audio.align(recording, expected, voice=voice)
    if guide:
        guide_an = audio.align(guide, expected, voice=voice)
    else:
        with tempfile.TemporaryDirectory(prefix="lafal_guide_") as d:
            guide_an = audio.speak(expected, os.path.join(d, "guide.wav"), voice=voice)
    from ..audio import audio_io
    sr = audio_io.WORK_RATE
    samples = audio_io.load(recording, sr)
    tempo = _speech(learner) / _speech(guide_an)

    words = []
    for lw, gw in zip(learner["words"], guide_an["words"]):
        r = _ratio(lw["end"] - lw["start"], gw["end"] - gw["start"], tempo)
        conf = float(lw.get("confidence", 1.0))
        notes = []
        ev_ratio = _evowel_ratio(samples, sr, lw)
        ev = _evowel_note(lw, ev_ratio)
        if ev:
            notes.append(ev)
        elif conf < UNCLEAR:
            notes.append(_note("unclear", f"'{lw['text']}' does not sound like the text (confidence {conf:.2f})."))
        if r > LONG:
            notes.append(_note("too_long", f"'{lw['text']}' is too long ({r:.2f}× the guide)."))
        elif r < SHORT:
            notes.append(_note("too_short", f"'{lw['text']}' is too short ({r:.2f}× the guide)."))
        syls = _syllables(lw, gw, tempo)
        words.append({"text": lw["text"], "respelling": lw.get("respelling", lw["text"]),
                      "start": round(lw["start"], 3), "end": round(lw["end"], 3),
                      "guide_duration": round(gw["end"] - gw["start"], 3), "duration_ratio": r,
                      "confidence": round(conf, 3),
                      "e_ratio": None if ev_ratio is None else round(ev_ratio, 2),   # > 1: the other e fits better
                      "notes": notes, "syllables": syls})
    flagged = [w for w in words if w["notes"] or any(s["notes"] for s in w["syllables"])]
    summary = {"words": len(words), "flagged_words": len(flagged),
               "notes": sum(len(w["notes"]) + sum(len(s["notes"]) for s in w["syllables"]) for w in words),
               "tempo": round(tempo, 3),
               "mean_confidence": round(sum(w["confidence"] for w in words) / max(1, len(words)), 3),
               "guide": "recording" if guide else f"guide voice ({voice})",
               "warnings": list(learner.get("warnings", []))}
    return {"text": text, "recording": str(recording), "words": words, "summary": summary}


def format_report(rep: dict) -> str:
    s = rep["summary"]
    lines = [f"{s['words']} words, {s['flagged_words']} to work on; tempo {s['tempo']:.2f}× the guide, "
             f"mean confidence {s['mean_confidence']:.2f}"]
    for w in rep["words"]:
        mark = "!" if w["notes"] or any(x["notes"] for x in w["syllables"]) else " "
        # the syllables of the respelling (é = /e/, e = schwa), as `analyze` shows them: same letters, same slices
        resp, cuts, pos = w.get("respelling", w["text"]).replace("-", ""), [], 0
        for x in w["syllables"]:
            cuts.append(resp[pos:pos + len(x["text"])])
            pos += len(x["text"])
        syl = "-".join(cuts)
        lines.append(f"{mark} {w['start']:6.2f}  {w['text']:<14} {syl:<16} ×{w['duration_ratio']:.2f}  "
                     f"conf {w['confidence']:.2f}")
        for n in w["notes"] + [n for x in w["syllables"] for n in x["notes"]]:
            lines.append(f"      - {n['message']}")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("text", help="the text the learner read")
    parser.add_argument("recording", help="the learner's recording (WAV, FLAC, OGG, MP3)")
    parser.add_argument("--guide", metavar="FILE", help="a guide recording of the same text (default: the guide voice)")
    parser.add_argument("--voice", choices=("female", "male"), default="female", help="the guide voice")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    rep = compare(args.text, args.recording, guide=args.guide, voice=args.voice)
    print(json_line(rep) if args.json else format_report(rep))
    return 0
