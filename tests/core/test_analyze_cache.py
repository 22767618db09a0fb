"""analyze() keeps word structures and durations across calls (a batch of lines repeats its words): a text's
analysis must not depend on what was analysed before it, nor a user lexicon's readings leak into the default."""
from __future__ import annotations

import json

from addon.core import analyze as an
from addon.core.lang.evowel import ELexicon


def _fresh(text, **kw):
    an._STRUCTURES.clear()
    an._durations.cache_clear()
    return json.dumps(an.analyze(text, **kw), sort_keys=True)


def test_an_analysis_is_the_same_after_other_texts_and_rates():
    text = "Bapak Sutomo membeli sate di pasar, lalu pulang."
    want = _fresh(text)
    for other in ("pasar itu ramai sekali", "Bapak pulang.", "sate sate sate"):
        an.analyze(other)
        an.analyze(other, rate=1.7)
    assert json.dumps(an.analyze(text), sort_keys=True) == want
    assert json.dumps(an.analyze(text, rate=0.8), sort_keys=True) == _fresh(text, rate=0.8)


def test_a_user_lexicon_reading_stays_with_that_lexicon(tmp_path):
    f = tmp_path / "lex.tsv"
    f.write_text("word\trespelling\nsenang\tsénang\n", encoding="utf-8")
    user = ELexicon(user_path=f)
    default = _fresh("saya senang")
    mine = json.loads(json.dumps(an.analyze("saya senang", lexicon=user)))
    assert mine["words"][1]["respelling"] == "sénang"
    assert json.dumps(an.analyze("saya senang"), sort_keys=True) == default
    assert json.loads(default)["words"][1]["respelling"] != "sénang"


def test_the_warnings_of_a_text_are_reported_every_time_it_is_analysed():
    first = an.analyze("korps korps halo")      # a simplified consonant cluster: a warning from the structure
    again = an.analyze("korps halo")
    assert first.get("warnings") and again.get("warnings") == first["warnings"]
