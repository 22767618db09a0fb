"""Read the tab-separated data tables shipped in ``addon/core/data`` (and user TSV files).

Format: UTF-8, ``#`` lines are comments, the first other line is the header.
"""
from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from .errors import LafalDataError


def parse_tsv(text: str, origin: str = "<table>") -> list[dict[str, str]]:
    rows: list[dict[str, str]] = []
    header: list[str] | None = None
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.rstrip("\r\n")
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = line.split("\t")
        if header is None:
            header = [c.strip() for c in cells]
            continue
        if len(cells) > len(header):
            raise LafalDataError(f"{origin} line {lineno}: {len(cells)} columns, header has {len(header)}.")
        cells += [""] * (len(header) - len(cells))
        rows.append({h: c.strip() for h, c in zip(header, cells)})
    if header is None:
        raise LafalDataError(f"{origin} has no header line.")
    return rows


@functools.lru_cache(maxsize=None)
def load(name: str) -> tuple[dict[str, str], ...]:
    """Rows of the bundled table ``data/<name>.tsv`` (cached, read-only)."""
    ref = resources.files(__package__).joinpath("data").joinpath(f"{name}.tsv")
    return tuple(parse_tsv(ref.read_text(encoding="utf-8"), f"{name}.tsv"))


def read_data_text(filename: str) -> str:
    """Raw text of a bundled data file (for non-TSV data)."""
    return resources.files(__package__).joinpath("data").joinpath(filename).read_text(encoding="utf-8")


def load_user(path: str | Path) -> list[dict[str, str]]:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")   # spreadsheets save TSV with a byte-order mark
    except (OSError, UnicodeDecodeError) as exc:
        raise LafalDataError(f"Cannot read the table {p}: {exc}.") from None
    return parse_tsv(text, str(p))
