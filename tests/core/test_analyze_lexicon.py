"""The shipped e/é lexicon is read without its per-row checks (evowel.bundled_lexicon: every worker process reads
it once): that is only right while every row is stored as the checked reader returns it, which this test checks
row by row (a row that is not would make the two differ; the checked reader also raises on a malformed one)."""
from __future__ import annotations

from addon.core import tables
from addon.core.lang import evowel


def test_the_bundled_lexicon_reads_the_same_without_its_row_checks():
    text = tables.read_data_text("lexicon_e.tsv")
    fast = evowel.bundled_lexicon(text)
    checked = evowel.read_lexicon(text, "lexicon_e.tsv")
    assert len(fast) > 40000
    assert list(fast.items()) == list(checked.items())


def test_a_lexicon_not_in_the_stored_form_is_read_with_the_checks():
    text = "word\trespelling\tkind\nBECAK\tbécak\t\n"   # three cells, upper case: the checked reader's job
    assert evowel.bundled_lexicon(text) == evowel.read_lexicon(text, "x") == {"becak": "bécak"}
