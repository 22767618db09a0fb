"""Read the two e/é source lexicons straight out of their PyPI wheels (used only as data).

- Wikidepia ``g2p-id==0.0.4`` (MIT): ``g2p_id/data/dict.json``, word -> respelling with è = /e/, ê = /ə/.
- Bookbot ``g2p-id-py==0.4.2`` (Apache-2.0): ``g2p_id/resources/lexicon_id.tsv`` (word, IPA with spaces)
  and ``homographs_id.tsv`` (word, IPA 1, IPA 2, POS 1, POS 2).

Every reader returns respellings in Lafal's convention: the word with each ``e`` written ``e`` (schwa) or
``é`` (/e~ɛ/), all other letters unchanged. Entries we cannot align letter by letter are skipped and counted.
"""
from __future__ import annotations

import hashlib
import json
import re
import zipfile
from pathlib import Path

WORD_RE = re.compile(r"^[a-z]+(?:-[a-z]+)*$")
WIKIDEPIA_DICT = "g2p_id/data/dict.json"
BOOKBOT_LEXICON = "g2p_id/resources/lexicon_id.tsv"
BOOKBOT_HOMOGRAPHS = "g2p_id/resources/homographs_id.tsv"
IPA_VOWELS = {"a": "a", "i": "i", "u": "u", "o": "o", "e": "é", "ɛ": "é", "ə": "e"}


def sha256(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def is_heldout(word: str) -> bool:
    """The deterministic evaluation split: ~10 % of words, by a hash of the (plain) word."""
    return hashlib.md5(word.encode("utf-8")).digest()[0] % 10 == 0


def _read(wheel: str | Path, member: str) -> str:
    with zipfile.ZipFile(wheel) as zf:
        return zf.read(member).decode("utf-8")


def _unusable(word: str, skipped: dict[str, int]) -> bool:
    """Count and report entries that are not one plain word with an e (both sources skip the same ones)."""
    reason = "not a single word" if not WORD_RE.match(word) else "no e" if "e" not in word else None
    if reason:
        skipped[reason] += 1
    return reason is not None


def wikidepia(wheel: str | Path) -> tuple[dict[str, str], dict[str, int]]:
    """word -> respelling from dict.json; plus counts of skipped entries by reason."""
    raw = json.loads(_read(wheel, WIKIDEPIA_DICT))
    out: dict[str, str] = {}
    skipped = {"not a single word": 0, "no e": 0, "unaligned": 0}
    for key, value in sorted(raw.items()):
        word = key.strip().lower()
        if _unusable(word, skipped):
            continue
        val = value.strip().lower()
        if len(val) != len(word):
            skipped["unaligned"] += 1
            continue
        resp = []
        ok = True
        for w, v in zip(word, val):
            if w == "e":
                if v == "è" or v == "é":
                    resp.append("é")
                elif v == "ê":
                    resp.append("e")
                else:          # an unmarked e (e.g. "lavènder") or a different letter
                    ok = False
                    break
            elif v in "èéê":   # accent on a letter that is not e: misaligned entry
                ok = False
                break
            else:
                resp.append(w)  # x -> s respellings etc.: keep the written letter
        if not ok:
            skipped["unaligned"] += 1
            continue
        out[word] = "".join(resp)
    return out, skipped


def ipa_to_respelling(word: str, ipa: str) -> str | None:
    """Align the vowel letters of ``word`` with the vowel phones of ``ipa``; None if they do not match."""
    phones = [IPA_VOWELS[p] for p in ipa.split() if p in IPA_VOWELS]
    letters = [i for i, ch in enumerate(word) if ch in "aeiou"]
    if len(phones) != len(letters):
        return None
    chars = list(word)
    for i, ph in zip(letters, phones):
        if chars[i] == "e":
            if ph not in ("e", "é"):
                return None
            chars[i] = ph
        elif chars[i] != ph:
            return None
    return "".join(chars)


def bookbot(wheel: str | Path) -> tuple[dict[str, str], dict[str, int]]:
    out: dict[str, str] = {}
    skipped = {"not a single word": 0, "no e": 0, "unaligned": 0}
    for line in _read(wheel, BOOKBOT_LEXICON).splitlines():
        if not line.strip():
            continue
        word, ipa = line.split("\t")[:2]
        word = word.strip().lower()
        if _unusable(word, skipped):
            continue
        resp = ipa_to_respelling(word, ipa)
        if resp is None:
            skipped["unaligned"] += 1
            continue
        out[word] = resp
    return out, skipped


def bookbot_homographs(wheel: str | Path) -> dict[str, tuple[list[str], list[str]]]:
    """word -> ([respelling 1, respelling 2], [POS 1, POS 2]) in Bookbot's order (its first is not a frequency claim)."""
    out = {}
    for line in _read(wheel, BOOKBOT_HOMOGRAPHS).splitlines():
        cells = line.split("\t")
        if len(cells) < 5:
            continue
        word = cells[0].strip().lower()
        resps = [ipa_to_respelling(word, cells[1]), ipa_to_respelling(word, cells[2])]
        if None in resps or "e" not in word:
            continue
        out[word] = (resps, [cells[3].strip(), cells[4].strip()])
    return out
