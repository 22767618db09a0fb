"""The user controls of the co-articulation passes, validated, with the two styles.

Each control is specified once, in data/controls.tsv (name, kind, default, range or choices, unit, where it is
offered, label, help). From that table come: the Controls dataclass (fields and defaults), make_controls'
validation, and — through control_specs(surface) — the CLI options (commands/animate.py), the batch flags
(addon/batch.py) and the Blender properties (addon/ui/props.py).
"""
from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, field, make_dataclass, replace
from fractions import Fraction

from .. import tables
from ..errors import LafalDataError, LafalInputError


@dataclass(frozen=True)
class ControlSpec:
    """One row of data/controls.tsv."""
    name: str                  # keyword of animate() and field of Controls
    kind: str                  # number | choice
    default: float | str
    lo: float | None           # accepted range (numbers)
    hi: float | None
    choices: tuple[tuple[str, str], ...]   # (value, description) for a choice
    unit: str                  # "s" = seconds, "" = none
    surfaces: frozenset[str]   # cli, batch, ui: where it is offered besides the library
    label: str                 # name in the Blender UI
    help: str

    @property
    def flag(self) -> str:
        """The command-line flag: --min-hold."""
        return "--" + self.name.replace("_", "-")

    @property
    def values(self) -> tuple[str, ...]:
        return tuple(v for v, _ in self.choices)


def _number(cell: str, where: str) -> float:
    try:
        return float(Fraction(cell))      # "1/12" is exactly 1/12 (0.08333… would not be)
    except (ValueError, ZeroDivisionError):
        raise LafalDataError(f"controls.tsv {where}: {cell!r} is not a number.") from None


def _spec(row: dict) -> ControlSpec:
    name, kind = row["name"], row["kind"]
    if kind == "number":
        lo, hi = _number(row["min"], f"{name} min"), _number(row["max"], f"{name} max")
        default = _number(row["default"], f"{name} default")
        if not lo <= default <= hi:
            raise LafalDataError(f"controls.tsv {name}: the default {default:g} is outside {lo:g}..{hi:g}.")
        choices: tuple = ()
    elif kind == "choice":
        lo = hi = None
        choices = tuple(tuple(x.strip() for x in c.split(":", 1)) for c in row["choices"].split("|"))
        if any(len(c) != 2 for c in choices) or row["default"] not in [c[0] for c in choices]:
            raise LafalDataError(f"controls.tsv {name}: choices must be 'value: description | …' including the default.")
        default = row["default"]
    else:
        raise LafalDataError(f"controls.tsv {name}: kind must be number or choice, not {kind!r}.")
    surfaces = frozenset(row["surfaces"].split())
    if surfaces - {"cli", "batch", "ui"}:
        raise LafalDataError(f"controls.tsv {name}: surfaces are cli, batch, ui.")
    return ControlSpec(name, kind, default, lo, hi, choices, row["unit"], surfaces, row["label"], row["help"])


@functools.lru_cache(maxsize=None)
def _all_specs() -> tuple[ControlSpec, ...]:
    return tuple(_spec(r) for r in tables.load("controls"))


def control_specs(surface: str | None = None) -> tuple[ControlSpec, ...]:
    """The controls in table order; with ``surface`` ("cli", "batch", "ui") only those offered there."""
    return tuple(s for s in _all_specs() if surface is None or surface in s.surfaces)


def spec(name: str) -> ControlSpec:
    return next(s for s in _all_specs() if s.name == name)


class _Derived:
    """What the style derives from the controls (the fields come from data/controls.tsv)."""

    @property
    def target_gain(self) -> float:
        return 1.25 if self.style == "clear" else 1.0

    @property
    def theta_gain(self) -> float:
        """Multiplier on theta: larger = less co-articulation, sharper transitions."""
        g = 2.0 ** ((0.5 - self.smoothing) * 2.0)
        return g * (1.6 if self.style == "clear" else 1.0)

    @property
    def effective_min_hold(self) -> float:
        return max(self.min_hold, 0.1) if self.style == "clear" else self.min_hold

    def as_dict(self) -> dict:
        d = self.__dict__.get("_as_dict")          # kept on the (frozen) instance: make_controls reuses them
        if d is None:
            d = asdict(self)
            object.__setattr__(self, "_as_dict", d)
        return dict(d)                             # a new dict each time: callers may change it


# The validated controls (frozen, hashable: the passes cache on them). Fields, defaults and ranges: controls.tsv.
Controls = make_dataclass("Controls", [(s.name, float if s.kind == "number" else str, field(default=s.default))
                                       for s in _all_specs()], bases=(_Derived,), frozen=True,
                          namespace={"__module__": __name__, "__doc__": "The user controls (data/controls.tsv)."})
STYLES = spec("style").values


def make_controls(**kw) -> Controls:
    """Controls from keyword arguments (None = default); raises LafalInputError on unknown or out-of-range values."""
    kw = {k: v for k, v in kw.items() if v is not None}
    try:   # repr tells -0.0 from 0.0 (equal, so one cache entry without it); the order is kept (first error)
        key = tuple((k, type(v), repr(v), v) for k, v in kw.items())
        hash(key)
    except TypeError:                   # an unhashable value: not cached (and refused below)
        return _make_controls(kw)
    return _cached_controls(key)


@functools.lru_cache(maxsize=256)
def _cached_controls(key: tuple) -> Controls:
    """make_controls for one set of arguments (a batch of lines shares its controls; Controls is frozen)."""
    return _make_controls({k: v for k, _, _, v in key})


def _make_controls(kw: dict) -> Controls:
    unknown = sorted(set(kw) - set(Controls.__dataclass_fields__))
    if unknown:
        raise LafalInputError(f"Unknown animation control {unknown[0]!r}; known: "
                              f"{', '.join(Controls.__dataclass_fields__)}.")
    out = {}
    for name, value in kw.items():
        sp = spec(name)
        if sp.kind == "choice":
            if value not in sp.values:
                raise LafalInputError(f"{sp.label} must be one of {', '.join(sp.values)}, not {value!r}.")
            out[name] = value
            continue
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise LafalInputError(f"The control {name} must be a number, not {value!r}.") from None
        lo, hi = sp.lo, sp.hi
        if not math.isfinite(x) or not lo <= x <= hi:
            raise LafalInputError(f"The control {name} must be between {lo:g} and {hi:g}, not {value!r}.")
        out[name] = x
    return replace(Controls(), **out)


def check_fps(fps) -> float:
    try:
        x = float(fps)
    except (TypeError, ValueError):
        raise LafalInputError(f"The frame rate must be a number, not {fps!r}.") from None
    # Blender's render.fps is an int >= 1 (fps_base only divides it down for 23.976 and the like): below 1 fps every
    # key of a line lands on one or two frames.
    if not math.isfinite(x) or x < 1 or x > 1000:
        raise LafalInputError(f"The frame rate must be between 1 and 1000 frames per second, not {fps!r}.")
    return x
