"""The user controls of the co-articulation passes, validated, with the two styles."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from ..errors import LafalInputError

STYLES = ("natural", "clear")


@dataclass(frozen=True)
class Controls:
    intensity: float = 1.0      # every value ends in [0, intensity]
    jaw: float = 1.0            # gain on the jaw axis (AU26, AU27)
    lips: float = 1.0           # gain on the lip axis (and the tongue)
    smoothing: float = 0.5      # 0 = crisp transitions, 1 = soft (scales the dominance falloff theta)
    anticipation: float = 0.04  # seconds the mouth leads the sound
    min_hold: float = 1 / 12    # seconds: shortest shape (2 frames at 24 fps); shorter segments are merged
    style: str = "natural"      # natural | clear (hyper-articulated, for teaching)
    rest_pause: float = 0.35    # seconds: longer pauses relax to rest, shorter ones hold the shape
    tolerance: float = 0.02     # key simplification: largest deviation from the per-frame curve (exact on closures)

    # --- derived from the style -------------------------------------------------------------------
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
        return asdict(self)


_RANGES = {
    "intensity": (0.0, 2.0), "jaw": (0.0, 2.0), "lips": (0.0, 2.0), "smoothing": (0.0, 1.0),
    "anticipation": (0.0, 0.25), "min_hold": (0.0, 0.3), "rest_pause": (0.05, 5.0), "tolerance": (0.0005, 0.2),
}


def make_controls(**kw) -> Controls:
    """Controls from keyword arguments (None = default); raises LafalInputError on unknown or out-of-range values."""
    kw = {k: v for k, v in kw.items() if v is not None}
    unknown = sorted(set(kw) - set(Controls.__dataclass_fields__))
    if unknown:
        raise LafalInputError(f"Unknown animation control {unknown[0]!r}; known: "
                              f"{', '.join(Controls.__dataclass_fields__)}.")
    out = {}
    for name, value in kw.items():
        if name == "style":
            if value not in STYLES:
                raise LafalInputError(f"Style must be one of {', '.join(STYLES)}, not {value!r}.")
            out[name] = value
            continue
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise LafalInputError(f"The control {name} must be a number, not {value!r}.") from None
        lo, hi = _RANGES[name]
        if not math.isfinite(x) or not lo <= x <= hi:
            raise LafalInputError(f"The control {name} must be between {lo:g} and {hi:g}, not {value!r}.")
        out[name] = x
    return replace(Controls(), **out)


def check_fps(fps) -> float:
    try:
        x = float(fps)
    except (TypeError, ValueError):
        raise LafalInputError(f"The frame rate must be a number, not {fps!r}.") from None
    if not math.isfinite(x) or x <= 0 or x > 1000:
        raise LafalInputError(f"The frame rate must be a positive number of frames per second (up to 1000), not {fps!r}.")
    return x
