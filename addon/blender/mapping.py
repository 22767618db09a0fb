"""Which shape key each Lafal channel (or viseme class) drives, and the per-key curves that result.

A mapping is a list of rows ``(source, key, weight)``: ``source`` is a channel of ``channels.tsv`` or
``viseme:<class name>`` of ``visemes.tsv``; a key's value is Σ weight × source, clamped to the key's slider range.
Presets are data: ``addon/core/data/rig_presets/<name>.tsv``. This module does not import bpy.
"""
from __future__ import annotations

import re
from importlib import resources

import numpy as np

from ..core import tables
from ..core.errors import LafalDataError

AUTO = "auto"
VISEME_PREFIX = "viseme:"


def _norm(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.lower())


def channels() -> list[str]:
    return [row["channel"] for row in tables.load("channels")]


def viseme_names() -> list[str]:
    return [row["name"] for row in tables.load("visemes")]


def _preset_dir():
    return resources.files(tables.__package__).joinpath("data").joinpath("rig_presets")


def preset_names() -> list[str]:
    return sorted(p.name[:-4] for p in _preset_dir().iterdir() if p.name.endswith(".tsv"))


def load_preset(name: str) -> list[tuple[str, str, float]]:
    ref = _preset_dir().joinpath(f"{name}.tsv")
    if not ref.is_file():
        raise LafalDataError(f"There is no rig preset called {name!r}; choose one of {', '.join(preset_names())}.")
    return _rows(tables.parse_tsv(ref.read_text(encoding="utf-8"), f"rig_presets/{name}.tsv"), f"{name}.tsv")


def load_user_preset(path) -> list[tuple[str, str, float]]:
    return _rows(tables.load_user(path), str(path))


def _rows(raw, origin) -> list[tuple[str, str, float]]:
    known = set(channels()) | {VISEME_PREFIX + v for v in viseme_names()}
    out = []
    for row in raw:
        src, key = row.get("source", ""), row.get("key", "")
        if src not in known:
            raise LafalDataError(f"{origin}: unknown source {src!r} (a channel or viseme:<class>).")
        try:
            weight = float(row.get("weight") or 1.0)
        except ValueError:
            raise LafalDataError(f"{origin}: the weight of {src} → {key} is not a number.") from None
        out.append((src, key, weight))
    return out


def apply_preset(rows, key_names) -> list[tuple[str, str, float]]:
    """Preset rows restricted to the keys the rig has (matched case-insensitively, returned in the rig's spelling)."""
    by_norm = {k.lower(): k for k in key_names}
    return [(src, by_norm[key.lower()], w) for src, key, w in rows if key.lower() in by_norm]


def automap(key_names, preset: str = AUTO) -> list[tuple[str, str, float]]:
    """Rows for a rig: the named preset, or (auto) FACS names, then ARKit aliases, then viseme presets."""
    key_names = [k for k in key_names if k.lower() != "basis"]
    if preset != AUTO:
        return apply_preset(load_preset(preset), key_names)
    by_norm = {}
    for k in key_names:
        by_norm.setdefault(_norm(k), k)
    arkit = apply_preset(load_preset("arkit"), key_names)
    rows = []
    for ch in channels():
        short = _norm(ch.split("_", 1)[1]) if "_" in ch else None
        hit = by_norm.get(_norm(ch)) or (by_norm.get(short) if short else None)
        if hit:
            rows.append((ch, hit, 1.0))
        else:
            rows.extend(r for r in arkit if r[0] == ch)
    if rows:
        return rows
    for name in preset_names():
        if name == "arkit":
            continue
        got = apply_preset(load_preset(name), key_names)
        if got:
            return got
    return []


def viseme_curves(animation) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per viseme class name: (frames, weights) from the animation's ``frames`` list."""
    frames = animation.get("frames") or []
    if not frames:
        return {}
    f = np.array([fr["frame"] for fr in frames], dtype=np.float64)
    w = np.array([fr["weights"] for fr in frames], dtype=np.float64)
    return {name: (f, w[:, i]) for i, name in enumerate(viseme_names()) if i < w.shape[1]}


def key_curves(animation, rows, limits=None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{key name: (frames, values)} for every mapped key that has a source in the animation.

    One source with weight 1 keeps its keys as they are; several sources are summed on the union of their
    frames (linear interpolation between a source's own keys). ``limits`` maps key → (min, max)."""
    sources = {}
    for ch, pts in (animation.get("channels") or {}).items():
        arr = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        if len(arr):
            sources[ch] = (arr[:, 0], arr[:, 1])
    sources.update({VISEME_PREFIX + k: v for k, v in viseme_curves(animation).items()})
    per_key: dict[str, list[tuple[str, float]]] = {}
    for src, key, weight in rows:
        if src in sources and key:
            per_key.setdefault(key, []).append((src, weight))
    out = {}
    for key, feeds in per_key.items():
        if len(feeds) == 1:
            f, v = sources[feeds[0][0]]
            v = v * feeds[0][1]
        else:
            f = np.unique(np.concatenate([sources[s][0] for s, _ in feeds]))
            v = np.zeros_like(f)
            for s, w in feeds:
                sf, sv = sources[s]
                v += w * np.interp(f, sf, sv)
        lo, hi = (limits or {}).get(key, (0.0, 1.0))
        out[key] = (f, np.clip(v, lo, hi))
    return out
