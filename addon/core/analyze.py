"""Text → words → phonemes → syllables → timed visemes: the ANALYSIS JSON (docs/ARCHITECTURE.md).

Stages, each its own module: normalize (text → word/pause tokens with source spans), evowel (e vs é),
g2p (letters → phonemes), syllables (FSA patterns), durations (text-only timing).
"""
from __future__ import annotations

import copy
import functools
import weakref
from typing import Iterable, NamedTuple, Sequence

from .lang import durations
from .errors import LafalInputError
from .lang.evowel import ELexicon, default_lexicon
from .lang.g2p import phonemize_part
from .gcpause import no_gc
from .lang.normalize import Token, normalize
from .phonemes import inventory
from .lang.syllables import syllabify

ROUND = 4  # decimals of a second in the JSON (0.1 ms)
# The ANALYSIS JSON's "version": bumped when the format changes incompatibly (docs/ARCHITECTURE.md). Additive
# keys do not bump it (consumers ignore what they don't know).
VERSION = 1


class Phone(NamedTuple):
    symbol: str
    allophone: str = ""   # what is said instead, e.g. "ʔ" for the glottal stop written k ("" = the symbol itself)


class SyllablePlan(NamedTuple):
    text: str                 # the syllable as written (a slice of the word)
    pattern: str              # CV pattern (syllables.py)
    phones: tuple[Phone, ...]


class WordStructure(NamedTuple):
    """One normalised word, before timing (cached per distinct word)."""
    respelling: str                     # the word with e/é resolved (evowel)
    syllables: tuple[SyllablePlan, ...]
    warnings: tuple[str, ...]


class WordEntry(NamedTuple):
    token: Token
    structure: WordStructure


class PauseEntry(NamedTuple):
    strength: str             # short | long (normalize.py)


def _word_structure(word: str, lex: ELexicon, name: bool = False) -> WordStructure:
    """Respelling, syllables with their phones (the allophone a field of each phone) and warnings of one word."""
    resolved = lex.resolve(word, name)   # name: the token is read as a name (lang/names.py)
    sylls: list[SyllablePlan] = []
    warnings: list[str] = []
    for part, shown in zip(resolved.split("-"), word.split("-")):
        phones = phonemize_part(part)
        parts, warns = syllabify(phones, part)
        warnings.extend(f"{w} (in '{word}')" for w in warns)
        for syl in parts:
            sylls.append(SyllablePlan(shown[syl.start:syl.end], syl.pattern,
                                      tuple(Phone(p.symbol, p.allophone or "") for p in syl.phones)))
    return WordStructure(resolved, tuple(sylls), tuple(warnings))


def analyze(text: str, rate: float = 1.0, lexicon: ELexicon | None = None) -> dict:
    """The ANALYSIS JSON dict for one text (text-only timing)."""
    with no_gc():
        return _analyze(text, rate, lexicon)


# Word structures across calls, per lexicon (a batch of dialogue lines repeats most of its words; a lexicon
# resolves a word the same way every time, it caches that itself). WordStructure is immutable.
_STRUCTURES: "weakref.WeakKeyDictionary[ELexicon, dict]" = weakref.WeakKeyDictionary()
MAX_STRUCTURES = 200_000


def _structure(word: str, lex: ELexicon, name: bool) -> WordStructure:
    known = _STRUCTURES.get(lex)
    if known is None:
        known = _STRUCTURES[lex] = {}
    out = known.get((word, name))
    if out is None:
        out = _word_structure(word, lex, name)
        if len(known) < MAX_STRUCTURES:
            known[(word, name)] = out
    return out


@functools.lru_cache(maxsize=65536)
def _durations(syllables: tuple, before_pause: bool, rate: float) -> tuple:
    """durations.word_durations, cached (a pure function of the symbols, the phrase position and the rate)."""
    return tuple(map(tuple, durations.word_durations([list(s) for s in syllables], before_pause, rate)))


def _entries(norm, lex: ELexicon, warnings: list[str]) -> list[WordEntry | PauseEntry]:
    """The normalised tokens as words with their structure and pauses; words without a vowel are skipped."""
    cache: dict[tuple[str, bool], WordStructure] = {}   # this text's words: their warnings are reported once
    entries: list[WordEntry | PauseEntry] = []
    for tok in norm.tokens:
        if tok.kind == "pause":
            entries.append(PauseEntry(tok.strength))
            continue
        struct = cache.get((tok.text, tok.name))
        if struct is None:
            struct = cache[(tok.text, tok.name)] = _structure(tok.text, lex, tok.name)
            warnings.extend(struct.warnings)
        if not struct.syllables:
            warnings.append(f"skipped '{tok.text}': it has no vowel to speak")
            continue
        entries.append(WordEntry(tok, struct))
    return entries


def _analyze(text: str, rate: float, lexicon: ELexicon | None) -> dict:
    if not isinstance(text, str):
        raise LafalInputError("The text must be a string.")
    rate = durations.check_rate(rate)
    lex = lexicon or default_lexicon()
    norm = normalize(text, names=lex.marked_names())   # a user lexicon's rows of kind "name"
    warnings = list(norm.warnings)
    entries = _entries(norm, lex, warnings)
    if not any(isinstance(e, WordEntry) for e in entries):
        raise LafalInputError("The text has no word Lafal can speak.")

    inv = inventory()
    words, pauses = [], []
    t = 0.0
    seen_word = False
    dur_cache: dict[tuple[str, bool], list[list[float]]] = {}
    for idx, entry in enumerate(entries):
        if isinstance(entry, PauseEntry):
            if not seen_word:
                continue  # no pause before the first word
            end = t + durations.pause_seconds(entry.strength, rate)
            if pauses and abs(pauses[-1]["end"] - round(t, ROUND)) < 1e-9:
                pauses[-1]["end"] = round(end, ROUND)   # consecutive pauses merge
                if entry.strength == "long":
                    pauses[-1]["strength"] = "long"
            else:
                pauses.append({"start": round(t, ROUND), "end": round(end, ROUND), "strength": entry.strength})
            t = end
            continue
        seen_word = True
        tok, struct = entry
        before_pause = not (idx + 1 < len(entries) and isinstance(entries[idx + 1], WordEntry))
        key = (tok.text, before_pause)
        secs = dur_cache.get(key)
        if secs is None:
            plain = tuple(tuple(ph.symbol for ph in syl.phones) for syl in struct.syllables)
            secs = dur_cache[key] = _durations(plain, before_pause, rate)
        w_start = round(t, ROUND)
        syl_out = []
        for syl, ds in zip(struct.syllables, secs):
            s_start = round(t, ROUND)
            ph_out = []
            for phone, d in zip(syl.phones, ds):
                a = round(t, ROUND)
                t += d
                ph = {"symbol": phone.symbol, "viseme": int(inv[phone.symbol].viseme), "start": a,
                      "end": round(t, ROUND)}
                if phone.allophone:
                    ph["allophone"] = phone.allophone
                ph_out.append(ph)
            syl_out.append({"text": syl.text, "pattern": syl.pattern, "start": s_start, "end": ph_out[-1]["end"],
                            "phonemes": ph_out})
        words.append({"text": tok.text, "source": list(tok.source), "respelling": struct.respelling,
                      "start": w_start, "end": syl_out[-1]["end"], "syllables": syl_out})
    result = {"version": VERSION, "text": text, "duration": round(t, ROUND), "words": words, "pauses": pauses}
    if warnings:
        result["warnings"] = warnings
    return result


def round_times(analysis: dict) -> dict:
    """Round every time in place to ROUND decimals (keeps JSON small and stable)."""
    r = lambda x: round(float(x), ROUND)  # noqa: E731
    analysis["duration"] = r(analysis["duration"])
    for w in analysis["words"]:
        w["start"], w["end"] = r(w["start"]), r(w["end"])
        for s in w["syllables"]:
            s["start"], s["end"] = r(s["start"]), r(s["end"])
            for p in s["phonemes"]:
                p["start"], p["end"] = r(p["start"]), r(p["end"])
    for p in analysis["pauses"]:
        p["start"], p["end"] = r(p["start"]), r(p["end"])
    return analysis


def iter_phonemes(analysis: dict) -> Iterable[dict]:
    for w in analysis["words"]:
        for s in w["syllables"]:
            yield from s["phonemes"]


def _pause_strengths(analysis: dict) -> dict[int, str]:
    """Index of the word each pause of ``analysis`` follows → that pause's strength (the first word's index -1
    for a leading pause)."""
    words, out, k = analysis["words"], {}, 0
    for p in analysis.get("pauses", []):
        while k < len(words) and words[k]["end"] <= p["start"] + 1e-6:
            k += 1
        if p.get("strength"):
            out[k - 1] = p["strength"]
    return out


_ATOMS = frozenset((str, int, float, bool, type(None)))


def _copied(d: dict, skip: str = "") -> dict:
    """A new dict with d's items: numbers and texts as they are (immutable), anything else deep-copied, ``skip``
    left for the caller."""
    out = d.copy()
    for k, v in d.items():
        if type(v) not in _ATOMS and k != skip:
            out[k] = copy.deepcopy(v)
    return out


def _skeleton_copy(analysis: dict) -> dict:
    """copy.deepcopy(analysis) for retime, which rewrites every time: new dicts for the analysis, its words,
    syllables and phonemes, sharing only their immutable values (deepcopy's memo and per-object dispatch were
    ~75 % of importing 10^6 cues). Malformed parts (not lists of dicts) are deep-copied as they are."""
    def level(items, child, below):
        if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
            return copy.deepcopy(items)
        out = []
        for x in items:
            y = _copied(x, child)
            if child in x:
                y[child] = below(x[child])
            out.append(y)
        return out
    phonemes = functools.partial(level, child="", below=None)
    syllables = functools.partial(level, child="phonemes", below=phonemes)
    out = _copied(analysis, "words")
    if "words" in analysis:
        out["words"] = level(analysis["words"], "syllables", syllables)
    return out


def retime(analysis: dict, intervals: Sequence[tuple[float, float]], duration: float | None = None,
           min_pause: float = 0.02) -> dict:
    """A copy of `analysis` whose phonemes take `intervals` (in phoneme order); syllable and word times follow,
    and pauses are the gaps between words longer than `min_pause` seconds (plus any leading gap)."""
    out = _skeleton_copy(analysis)
    phs = list(iter_phonemes(out))
    if len(intervals) != len(phs):
        raise LafalInputError(f"Got {len(intervals)} phoneme times for {len(phs)} phonemes.")
    last = 0.0
    for ph, (a, b) in zip(phs, intervals):
        a, b = float(a), float(b)
        if not (b >= a >= last - 1e-6):
            raise LafalInputError(f"Phoneme times must increase; got {a:.3f}–{b:.3f} after {last:.3f}.")
        ph["start"], ph["end"] = a, b
        last = b
    strength = _pause_strengths(analysis)   # punctuation decides strength, the new times decide length
    pauses = []
    prev_end = 0.0
    for k, w in enumerate(out["words"]):
        for s in w["syllables"]:
            s["start"], s["end"] = s["phonemes"][0]["start"], s["phonemes"][-1]["end"]
        w["start"], w["end"] = w["syllables"][0]["start"], w["syllables"][-1]["end"]
        if w["start"] - prev_end > min_pause:
            pauses.append({"start": prev_end, "end": w["start"], "strength": strength.get(k - 1, "short")})
        prev_end = w["end"]
    total = max(prev_end, float(duration) if duration is not None else prev_end)
    if total - prev_end > min_pause:
        pauses.append({"start": prev_end, "end": total, "strength": strength.get(len(out["words"]) - 1, "long")})
    out["pauses"] = pauses
    out["duration"] = total
    return round_times(out)
