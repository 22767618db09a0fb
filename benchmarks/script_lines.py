"""Distinct dialogue lines for the many-lines benchmarks (no bpy: bench_plan.py and bench_life.py use it too).

``distinct_lines(n)``: n different lines, each a 1-8 word piece of a Table-5 sentence plus the line's own counter
word (CV syllables of its index), so that no two lines are equal and no cache answers for another line.
"""
from __future__ import annotations

from pathlib import Path

TABLE5 = Path(__file__).resolve().parents[1] / "tests" / "data" / "table5_sentences.txt"
SENTENCES = [s.strip() for s in TABLE5.read_text(encoding="utf-8").splitlines() if s.strip() and not s.startswith("#")]
SYLLABLES = ["ba", "ku", "di", "lo", "me", "sa", "ta", "ri", "no", "pe"]   # CV: a counter word reads unambiguously


def counter_word(i: int) -> str:
    return "".join(SYLLABLES[int(d)] for d in str(i))


def distinct_lines(n: int) -> list[str]:
    words = [s.split() for s in SENTENCES]
    out = []
    for i in range(n):
        w = words[i % len(words)]
        k = 1 + (i * 7) % 8
        j = (i // len(words)) % max(1, len(w) - k + 1) if k < len(w) else 0
        out.append(" ".join(w[j:j + k] + [counter_word(i)]))
    assert len(set(out)) == n
    return out
