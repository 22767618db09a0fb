"""e vs é: decide for every written ``e`` whether it is schwa (``e``) or /e~ɛ/ (``é``).

Order of evidence for one word (hyphen parts are resolved one by one when the whole is unknown):
1. user lexicon (TSV ``word<TAB>respelling``), then the homograph defaults, then the built-in lexicon;
2. morphology: strip prefixes (their e is schwa) and suffixes and look the root up the same way;
3. the trained predictor (``evowel_model``).
Accents in the input force a reading: é/è -> /e/, ê/ë -> schwa; the other e's are resolved as usual
(choosing, among the homograph readings, the first one that agrees with the forced vowels).
Results are cached per word, so long texts cost one dict look-up per repeated word.
"""
from __future__ import annotations

import difflib
import functools
import unicodedata
from pathlib import Path

from .. import tables
from ..errors import LafalDataError
from .evowel_model import EModel, default_model
from .loans import loan_readings
from .names import name_table, rule_readings
from .normalize_rules import modern_spelling

FORCE_E = {"é": "é", "è": "é", "ê": "e", "ë": "e"}
PLAIN = str.maketrans({"é": "e", "è": "e", "ê": "e", "ë": "e"})
LETTERS = frozenset("abcdefghijklmnopqrstuvwxyz-")

# Prefixes, longest first inside each group. A value is the list of letters a nasal prefix may have
# replaced at the start of the root (men+tulis -> menulis); "" means nothing was dropped.
PREFIXES = {
    "meng": ["", "k"], "meny": ["s"], "mem": ["", "p"], "men": ["", "t"], "me": [""],
    "peng": ["", "k"], "peny": ["s"], "pem": ["", "p"], "pen": ["", "t"], "per": [""], "pe": [""],
    "ber": [""], "be": [""], "ter": [""], "ke": [""], "se": [""], "di": [""],
}
SUFFIX_GROUPS = (("lah", "kah", "pun"), ("nya", "ku", "mu"), ("kan", "an", "i"))
MIN_ROOT = 3


def _suffix_splits(word: str) -> list[tuple[str, str]]:
    """(stem, suffix string) pairs, the unsuffixed word first; particles outermost, then possessives."""
    out = [(word, "")]
    for group in SUFFIX_GROUPS:
        new = []
        for stem, suf in out:
            for s in group:
                if stem.endswith(s) and len(stem) - len(s) >= MIN_ROOT:
                    new.append((stem[: -len(s)], s + suf))
        out += new
    return out


def _prefix_splits(stem: str, depth: int = 2) -> list[tuple[str, str, str]]:
    """(prefix letters, root, restored letter) triples; root may start with a restored letter."""
    out = []
    for p, restored in PREFIXES.items():
        if not stem.startswith(p) or len(stem) - len(p) < 2:
            continue
        rest = stem[len(p):]
        for r in restored:
            if r and rest[0] not in "aeiou":
                continue
            out.append((p, r + rest, r))
            if depth > 1 and not r:
                out += [(p + p2, root, r2) for p2, root, r2 in _prefix_splits(rest, depth - 1)]
    return out


@functools.lru_cache(maxsize=4096)
def analyses(word: str) -> tuple[tuple[str, str, str, str], ...]:
    """Every (prefixes, root, restored letter, suffixes) split of ``word``, longest root first."""
    found = []
    for stem, suf in _suffix_splits(word):
        if suf:
            found.append(("", stem, "", suf))
        for p, root, r in _prefix_splits(stem):
            if len(root) >= MIN_ROOT:
                found.append((p, root, r, suf))
    found.sort(key=lambda a: (-(len(a[1]) - len(a[2])), len(a[0])))
    return tuple(found)


def _check_respelling(word: str, resp: str, origin: str, lineno: int) -> str:
    """Normalise a respelling to e/é and check that it spells ``word``."""
    resp = "".join(FORCE_E.get(c, c) for c in unicodedata.normalize("NFC", resp.lower()))
    if resp.translate(PLAIN) != word:
        raise LafalDataError(f"{origin} line {lineno}: the respelling '{resp}' does not spell the word '{word}'.")
    return resp


def read_lexicon(text: str, origin: str) -> dict[str, str]:
    """Parse a ``word<TAB>respelling`` table (header ``word  respelling``, ``#`` comments)."""
    return read_user_lexicon(text, origin)[0]


def read_user_lexicon(text: str, origin: str) -> tuple[dict[str, str], frozenset[str]]:
    """A lexicon table and the words it marks as names: an optional third column ``kind`` holding ``name``
    (such a row may leave its respelling empty: the name is then read by the names layer's rules)."""
    out: dict[str, str] = {}
    names: set[str] = set()
    header = None
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = [c.strip() for c in raw.split("\t")]
        if header is None:
            header = cells
            if cells[:2] != ["word", "respelling"]:
                raise LafalDataError(f"{origin} line {lineno}: the header must be 'word<TAB>respelling'.")
            continue
        kind = cells[header.index("kind")] if "kind" in header and header.index("kind") < len(cells) else ""
        if kind not in ("", "name"):
            raise LafalDataError(f"{origin} line {lineno}: the kind '{kind}' must be empty or 'name'.")
        if len(cells) < 2 or not cells[0] or not (cells[1] or kind == "name"):
            raise LafalDataError(f"{origin} line {lineno}: expected a word, a tab and its respelling.")
        word = unicodedata.normalize("NFC", cells[0].lower()).translate(PLAIN)
        if not word or not set(word) <= LETTERS:
            raise LafalDataError(f"{origin} line {lineno}: '{cells[0]}' is not a word of letters a-z.")
        if kind == "name":
            names.add(word)
        if cells[1]:
            out[word] = _check_respelling(word, cells[1], origin, lineno)
    if header is None:
        raise LafalDataError(f"{origin} has no header line 'word<TAB>respelling'.")
    return out, frozenset(names)


def bundled_lexicon(text: str) -> dict[str, str]:
    """read_lexicon of the shipped lexicon_e.tsv without its per-row checks: its rows are stored as read_lexicon
    returns them (lower-case NFC words of a-z, respellings already normalised), which
    tests/core/test_analyze_lexicon.py checks row by row; a file not in that form (another header, a row not of
    two cells) is read by read_lexicon. Every worker process reads it on its first line (~0.4 s checked)."""
    out: dict[str, str] = {}
    header = False
    for raw in text.splitlines():
        if not raw or raw[0] == "#":
            continue
        cells = raw.split("\t")
        if len(cells) != 2:
            return read_lexicon(text, "lexicon_e.tsv")
        if not header:
            if cells != ["word", "respelling"]:
                return read_lexicon(text, "lexicon_e.tsv")
            header = True
            continue
        out[cells[0]] = cells[1]
    return out


@functools.lru_cache(maxsize=1)
def _builtin() -> tuple[dict[str, str], dict[str, list[str]], dict[str, list[str]]]:
    """(lexicon, homograph readings, homograph glosses) of the shipped data."""
    lex = bundled_lexicon(tables.read_data_text("lexicon_e.tsv"))
    readings: dict[str, list[str]] = {}
    glosses: dict[str, list[str]] = {}
    for n, row in enumerate(tables.load("homographs"), 1):
        word = row["word"]
        resps = [row["default"]] + [a.strip() for a in row["alternatives"].split(",") if a.strip()]
        readings[word] = [_check_respelling(word, r, "homographs.tsv", n) for r in resps]
        glosses[word] = [g.strip() for g in row.get("glosses", "").split(";")]
        lex[word] = readings[word][0]
    return lex, readings, glosses


class ELexicon:
    """The e/é resolver. ``user_path``: a TSV ``word<TAB>respelling`` that overrides the built-in data."""

    def __init__(self, user_path: str | Path | None = None, *, lexicon: dict[str, str] | None = None,
                 model: EModel | None = None):
        # ``lexicon``/``model`` replace the built-in ones (evaluation with held-out words removed).
        builtin, self._readings, self._glosses = _builtin()
        self._lex = builtin if lexicon is None else lexicon
        self._model = model or default_model()
        self._user: dict[str, str] = {}
        self._marked: frozenset[str] = frozenset()
        if user_path is not None:
            p = Path(user_path)
            try:
                text = p.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                raise LafalDataError(f"Cannot read the lexicon file {p}: {exc}.") from None
            self._user, self._marked = read_user_lexicon(text, str(p))
        self._cache: dict[str, str] = {}
        self._name_cache: dict[str, str] = {}
        self._user_named: dict[str, str] | None = None

    def mark_names(self, names) -> "ELexicon":
        """Also read these words as names wherever they stand (the CLI's ``--names``); returns self."""
        self._marked = self._marked | {str(n).strip().lower() for n in names if str(n).strip()}
        return self

    def marked_names(self) -> frozenset[str]:
        """Words the user's lexicon marks as names (kind = name): analyze reads them as names wherever they are."""
        return self._marked

    def lookup(self, word: str) -> str | None:
        """The listed respelling of a plain word (user lexicon first), or None."""
        return self._user.get(word) or self._lex.get(word)

    def readings(self, word: str) -> list[str]:
        """Alternative respellings of a plain word, default first (one item for non-homographs)."""
        user = self._user.get(word)
        alts = [r for r in self._readings.get(word, []) if r != user]
        return [user] + alts if user else (alts or [self.resolve(word)])

    def glosses(self, word: str) -> list[str]:
        """Glosses aligned with the built-in homograph readings ([] if none)."""
        return list(self._glosses.get(word, []))

    def resolve(self, word: str, name: bool = False) -> str:
        """``word`` with every e decided. ``name``: read it as a name (names.py: the user's lexicon, then
        data/names.tsv, the lexicon and affixes, then the name rules before the model)."""
        cache = self._name_cache if name else self._cache
        out = cache.get(word)
        if out is None:
            out = self._resolve(word, name)
            if len(cache) < 500_000:
                cache[word] = out
        return out

    def _resolve(self, word: str, name: bool = False) -> str:
        if any("\u0300" <= c <= "\u036f" for c in word):
            word = unicodedata.normalize("NFC", word)
        forced = {i: FORCE_E[c] for i, c in enumerate(word) if c in FORCE_E}
        plain = word.translate(PLAIN) if forced else word
        if "e" not in plain:
            return word
        resp = self._resolve_plain(plain, forced, name)
        # keep every other character of the input exactly as given
        return "".join(r if p == "e" else c for c, p, r in zip(word, plain, resp))

    def _resolve_plain(self, word: str, forced: dict[int, str], name: bool = False) -> str:
        if forced:
            for r in self._readings.get(word, []):
                if all(r[i] == v for i, v in forced.items()):
                    return r
        resp = (self._user.get(word) or self._user_names().get(word) or name_table().get(word)) if name else None
        resp = resp or self._whole(word, forced)
        if resp is None and "-" in word:
            parts, pos = [], 0
            for part in word.split("-"):
                sub = {i - pos: v for i, v in forced.items() if pos <= i < pos + len(part)}
                parts.append(self._whole(part, sub) or self._guess(part, sub, name))
                pos += len(part) + 1
            resp = "-".join(parts)
        if resp is None:
            resp = self._guess(word, forced, name)
        if forced:
            resp = "".join(forced.get(i, c) for i, c in enumerate(resp))
        return resp

    def _user_names(self) -> dict[str, str]:
        """The user's rows keyed as the names layer spells them (eddy → edi, soekarno → sukarno), so that a row
        written as the name is written still reads it; each e keeps the reading of the letter it came from."""
        if self._user_named is None:
            self._user_named = {}
            for key, resp in self._user.items():
                new = modern_spelling(key).translate(PLAIN)
                if new == key or new in self._user:
                    continue
                chars = list(new)
                for a, b, size in difflib.SequenceMatcher(None, key, new, autojunk=False).get_matching_blocks():
                    chars[b:b + size] = resp[a:a + size]
                self._user_named[new] = "".join(chars)
        return self._user_named

    def _guess(self, word: str, forced: dict[int, str], name: bool) -> str:
        """A word no table knows: the name rules (names only), the loan shapes, then the model."""
        rules = {**loan_readings(word), **rule_readings(word)} if name else loan_readings(word)
        return self._model.respell(word, {**rules, **forced} if rules else forced)

    def _whole(self, word: str, forced: dict[int, str]) -> str | None:
        """Lexicon, then morphology; None if neither knows the word."""
        if "e" not in word:
            return word
        hit = self._user.get(word)
        if hit is None and self._user:
            hit = self._by_morphology(word, self._user.get)   # a user root beats built-in derived forms
        if hit is None:
            hit = self._lex.get(word)
        return hit if hit is not None else self._by_morphology(word)

    def _by_morphology(self, word: str, lookup=None) -> str | None:
        lookup = lookup or self.lookup
        for pre, root, restored, suf in analyses(word):
            hit = lookup(root)
            if hit is None:
                continue
            body = hit[len(restored):]   # letters the nasal prefix replaced are not in the word
            return pre + body + (word[len(pre) + len(body):])
        return None


@functools.lru_cache(maxsize=1)
def default_lexicon() -> ELexicon:
    return ELexicon()


def homograph_readings(word: str) -> list[str]:
    """Respellings a UI can offer for ``word`` (default first); one item when it is not a homograph."""
    return default_lexicon().readings(word.translate(PLAIN))
