"""Helpers shared by the core tests (no bpy): the repository root, the paper's Table-5 sentences, running the CLI,
and short readings of a text (its spoken words, a word's phonemes, a word's syllables)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from addon.core.analyze import analyze
from addon.core.lang.normalize import normalize

ROOT = Path(__file__).resolve().parents[1]
TABLE5 = ROOT / "tests" / "data" / "table5_sentences.txt"   # the paper's ten test sentences
TABLE5_SENTENCES = [s for s in TABLE5.read_text(encoding="utf-8").splitlines() if s.strip() and not s.startswith("#")]


def run_cli(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    """``python -m addon.core ARGS`` from the repository root, text in and out."""
    return subprocess.run([sys.executable, "-m", "addon.core", *args], cwd=ROOT, input=stdin,
                          capture_output=True, text=True, timeout=300)


def spoken_words(text: str) -> str:
    """The normalised words of ``text``, space-separated (numbers, dates, acronyms … read out)."""
    return " ".join(t.text for t in normalize(text).tokens if t.kind == "word")


def phoneme_string(word: str) -> str:
    """The phoneme symbols analyze gives ``word``, space-separated."""
    w = analyze(word)["words"]
    return " ".join(p["symbol"] for x in w for s in x["syllables"] for p in s["phonemes"])


def syllable_split(word: str) -> str:
    """The syllables of one word, joined with '-'."""
    (w,) = analyze(word)["words"]
    return "-".join(s["text"] for s in w["syllables"])


def late_analysis(a: dict, seconds: float) -> dict:
    """The analysis with every time moved ``seconds`` later: a long silent lead-in (coart/leadin.py)."""
    def walk(o):
        if isinstance(o, dict):
            return {k: (v + seconds if k in ("start", "end") and isinstance(v, (int, float)) else walk(v))
                    for k, v in o.items()}
        return [walk(v) for v in o] if isinstance(o, list) else o
    out = walk(a)
    out["duration"] = a["duration"] + seconds
    return out
