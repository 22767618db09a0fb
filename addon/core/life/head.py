"""Head motion that follows the prosody: the head rises with the pitch (Head_Pitch goes negative: chin up), tilts
with the loudness (Head_Roll), and drifts slowly from side to side (Head_Yaw, seeded); all through a zero-phase
inertia filter and back to rest in long silences. Radians, as Blender rotations of a head looking along -Y:
pitch about X (+ = chin down, a nod), yaw about Z (+ = turns to the character's left, +X), roll about Y."""
from __future__ import annotations

import numpy as np

from .params import params
from .prosody import Prosody


def smooth(x: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """Forward-backward first-order low-pass (no lag)."""
    if len(x) == 0:
        return x
    a = 1.0 - np.exp(-dt / max(tau, 1e-6))
    if x.dtype != np.float64:
        return _smooth_array(x, a)
    # the same IEEE double operations in Python floats (indexing numpy scalars was ~5x slower)
    a = float(a)
    out = []
    acc = 0.0
    for i, v in enumerate(x.tolist()):
        if not i:
            acc = v
        acc += a * (v - acc)
        out.append(acc)
    for k in range(len(out) - 1, -1, -1):
        acc += a * (out[k] - acc)
        out[k] = acc
    return np.array(out)


def _smooth_array(x: np.ndarray, a) -> np.ndarray:
    y = np.empty_like(x)
    acc = x[0]
    for k in range(len(x)):
        acc += a * (x[k] - acc)
        y[k] = acc
    acc = y[-1]
    for k in range(len(x) - 1, -1, -1):
        acc += a * (y[k] - acc)
        y[k] = acc
    return y


def _z(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    if mask.sum() < 2:
        return np.zeros_like(x)
    m, sd = np.mean(x[mask]), np.std(x[mask])
    return (x - m) / (sd if sd > 1e-6 else 1.0)


def curves(pro: Prosody, times: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    p = params()
    dt = float(pro.times[1] - pro.times[0]) if len(pro.times) > 1 else 0.01
    speaking = pro.energy_db > (np.max(pro.energy_db) - 30.0) if len(pro.energy_db) else np.zeros(0, bool)
    # "speaking" with the short gaps between words closed: the head stays up through a word boundary
    active = smooth(speaking.astype(float), dt, 0.25) > 0.2
    pitch = np.clip(_z(pro.pitch_filled(), pro.voiced) if pro.voiced.any() else np.zeros(len(pro.times)), -2.5, 2.5)
    loud = np.clip(_z(pro.energy_db, speaking), -2.5, 2.5)
    env = smooth(active.astype(float), dt, 0.3)
    # ease in from rest at the line's start and back to rest at its end (no pop between lines)
    span = pro.times[-1] if len(pro.times) else 0.0
    env = env * np.clip(pro.times / 0.4, 0, 1) * np.clip((span - pro.times) / 0.4, 0, 1)
    tau = p["head_smooth"]
    hp = -smooth(pitch * active, dt, tau) * env * p["head_pitch"]   # higher pitch: chin up
    hr = smooth(loud * active, dt, 2 * tau) * env * p["head_roll"]
    # yaw: two slow sinusoids with seeded phases and rates around head_yaw_hz
    f1, f2 = p["head_yaw_hz"] * rng.uniform(0.7, 1.3, size=2) * np.array([1.0, 2.1])
    ph1, ph2 = rng.uniform(0, 2 * np.pi, size=2)
    yaw = p["head_yaw"] * (0.75 * np.sin(2 * np.pi * f1 * pro.times + ph1) + 0.25 * np.sin(2 * np.pi * f2 * pro.times + ph2))
    hy = yaw * env
    lim = p["head_limit"]
    out = {}
    for name, y in (("Head_Pitch", hp), ("Head_Yaw", hy), ("Head_Roll", hr)):
        out[name] = np.clip(np.interp(times, pro.times, y, left=0.0, right=0.0), -lim, lim)
    return out
