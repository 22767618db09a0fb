"""Which shape key each Lafal channel (or viseme class) drives, and the per-key curves that result.

A mapping is a list of rows ``(source, key, weight)``: ``source`` is a channel of ``channels.tsv`` or
``viseme:<class name>`` of ``visemes.tsv``; a key's value is Σ weight × source, clamped to the key's slider range.
Presets are data: ``addon/core/data/rig_presets/<name>.tsv``. This module does not import bpy.
"""
from __future__ import annotations

import re
from importlib import resources

import numpy as np

from ..core.coart.fastnp import clip

from ..core import tables
from ..core.errors import LafalDataError

AUTO = "auto"
FACS = "facs"          # auto-match's own candidate: FACS channel names, then ARKit aliases for the rest
VISEME_PREFIX = "viseme:"
# tie order of auto-match (most specific spellings first; single-letter 2D sets last)
AUTO_ORDER = (FACS, "arkit", "vrchat", "oculus", "meta", "vrm", "mmd", "preston_blair", "rhubarb")
AUTO_MIN_KEYS = 2      # auto-match ignores a preset that names fewer of the rig's keys (one stray "A" or "E")


def _norm(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.lower())


def channels() -> list[str]:
    return [row["channel"] for row in tables.load("channels")]


def viseme_names() -> list[str]:
    return [row["name"] for row in tables.load("visemes")]


def _preset_dir():
    return resources.files(tables.__package__).joinpath("data").joinpath("rig_presets")


def preset_names() -> list[str]:
    """Every bundled preset: the shape-key presets and the bone presets (rigify)."""
    return sorted(p.name[:-4] for p in _preset_dir().iterdir() if p.name.endswith(".tsv"))


def _raw_preset(name: str) -> list[dict[str, str]]:
    ref = _preset_dir().joinpath(f"{name}.tsv")
    if not ref.is_file():
        raise LafalDataError(f"There is no rig preset called {name!r}; choose one of {', '.join(preset_names())}.")
    return tables.parse_tsv(ref.read_text(encoding="utf-8"), f"rig_presets/{name}.tsv")


def preset_kind(name: str) -> str:
    """"keys" (source → shape key or drawing name) or "bones" (source → bone moves, e.g. rigify)."""
    rows = _raw_preset(name)
    return "bones" if rows and "bone" in rows[0] else "keys"


def key_presets() -> list[str]:
    """The presets that name shape keys (or 2D drawings), in the order auto-match prefers them on a tie."""
    names = [n for n in preset_names() if preset_kind(n) == "keys"]
    order = {n: i for i, n in enumerate(AUTO_ORDER)}
    return sorted(names, key=lambda n: (order.get(n, len(order)), n))


def load_preset(name: str) -> list[tuple[str, str, float]]:
    raw = _raw_preset(name)
    if raw and "bone" in raw[0]:
        raise LafalDataError(f"The preset {name!r} moves bones; use it on an armature (a generated Rigify rig).")
    return _rows(raw, f"{name}.tsv")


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


def _facs_rows(key_names) -> tuple[list[tuple[str, str, float]], int]:
    """FACS names (case and separators ignored, "AU26 Jaw Drop" or "JawDrop"), ARKit aliases for the rest.
    Returns the rows and how many channels matched by their FACS name."""
    by_norm = {}
    for k in key_names:
        by_norm.setdefault(_norm(k), k)
    arkit = apply_preset(load_preset("arkit"), key_names)
    rows, named = [], 0
    for ch in channels():
        short = _norm(ch.split("_", 1)[1]) if "_" in ch else None
        hit = by_norm.get(_norm(ch)) or (by_norm.get(short) if short else None)
        if hit:
            rows.append((ch, hit, 1.0))
            named += 1
        else:
            rows.extend(r for r in arkit if r[0] == ch)
    return rows, named


def automatch(key_names) -> tuple[str | None, list[tuple[str, str, float]]]:
    """Try every shape-key preset (and FACS names + ARKit aliases, "facs") on a rig's key names; return the name of
    the one that drives the most distinct keys and its rows ("arkit" when only ARKit aliases matched), or
    (None, []) when none drives AUTO_MIN_KEYS keys (a single FACS-named key is enough)."""
    key_names = [k for k in key_names if k.lower() != "basis"]
    best, best_rows, best_n = None, [], 0
    facs_rows, named = _facs_rows(key_names)
    for name in (FACS, *key_presets()):
        rows = facs_rows if name == FACS else apply_preset(load_preset(name), key_names)
        n = len({k for _, k, _ in rows})
        if n > best_n:
            best, best_rows, best_n = name, rows, n
    if best is None or (best_n < AUTO_MIN_KEYS and not (best == FACS and named)):
        return None, []
    if best == FACS and not named:
        best = "arkit"
    return best, best_rows


def automap(key_names, preset: str = AUTO) -> list[tuple[str, str, float]]:
    """Rows for a rig: the named preset, or (auto) the best of every preset (see automatch)."""
    key_names = [k for k in key_names if k.lower() != "basis"]
    if preset != AUTO:
        return _facs_rows(key_names)[0] if preset == FACS else apply_preset(load_preset(preset), key_names)
    return automatch(key_names)[1]


def class_names_for(rows, names) -> dict[str, str]:
    """For 2D mouths: viseme class name → the drawing (or image) shown for it: the preset row of that class with
    the largest weight whose name the mouth has (case-insensitive); classes without one are left out."""
    by_lower = {n.lower(): n for n in names}
    best: dict[str, tuple[float, str]] = {}
    for src, key, w in rows:
        if src.startswith(VISEME_PREFIX) and key.lower() in by_lower:
            cls = src[len(VISEME_PREFIX):]
            if cls not in best or w > best[cls][0]:
                best[cls] = (w, by_lower[key.lower()])
    return {c: k for c, (_, k) in best.items()}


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
    sources = _channel_arrays(animation.get("channels") or {})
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
        out[key] = (f, clip(v, lo, hi))   # np.clip's own ufunc: the same values, without its wrapper's cost
    return out


def _channel_arrays(chans: dict) -> dict:
    """{channel: (frames, values)} of an animation's "channels" ({name: [[frame, value], ...]}): every channel's
    keys read in one numpy call (views of one array), not one call a channel; a malformed channel alone as before."""
    names = [ch for ch, pts in chans.items() if isinstance(pts, list) and pts]
    try:
        flat = np.array([kv for ch in names for kv in chans[ch]], dtype=np.float64)
        ok = flat.ndim == 2 and flat.shape[1] == 2
    except (TypeError, ValueError):
        ok = False
    if not ok or len(names) != sum(1 for pts in chans.values() if len(pts)):
        out = {}
        for ch, pts in chans.items():
            arr = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
            if len(arr):
                out[ch] = (arr[:, 0], arr[:, 1])
        return out
    out, at = {}, 0
    for ch in names:
        k = len(chans[ch])
        out[ch] = (flat[at:at + k, 0], flat[at:at + k, 1])
        at += k
    return out


def finish_mapped(pending, rows, limits, slim: bool = False, analyses=None) -> list[tuple]:
    """[(animation, curves, report)] of coart.Pending lines on one face (``rows``, ``limits``):
    coart.finish_many, then key_curves. ``slim``: the animation without its per-channel keys (the writers read
    the curves). ``analyses`` (the lines' timings): each line's lip-sync report lines too (the batch prints them;
    made here, where the keys still are), else report None. Runs in a worker process too (core/workers.py,
    blender/staging.py): nothing here needs bpy."""
    from ..core import coart
    out = []
    docs = coart.finish_many(pending)
    if analyses is not None:   # every line's report in one call (the same lines as report_lines one by one)
        from ..core.exchange.problems import report_lines_many
        reports = report_lines_many(analyses, docs)
    else:
        reports = [None] * len(docs)
    for doc, report in zip(docs, reports):
        curves = key_curves(doc, rows, limits)
        if slim:
            doc = {k: v for k, v in doc.items() if k not in ("channels", "frames")}
        out.append((doc, curves, report))
    return out
