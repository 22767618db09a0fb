"""Scene timing: fps, and the frame range grown to hold a line."""
from __future__ import annotations

import math


def fps(scene) -> float:
    return scene.render.fps / scene.render.fps_base


def set_fps(scene, value: float) -> None:
    value = float(value)
    if value.is_integer():
        scene.render.fps, scene.render.fps_base = int(value), 1.0
    else:  # e.g. 29.97 = 30 / 1.001
        scene.render.fps = int(round(value))
        scene.render.fps_base = scene.render.fps / value


def extend_range(scene, first: float, last: float) -> tuple[int, int]:
    """Grow (never shrink) the scene frame range so [first, last] is inside it."""
    start, end = math.floor(first), math.ceil(last)
    if start < scene.frame_start:
        scene.frame_start = max(0, start)
    if end > scene.frame_end:
        scene.frame_end = end
    return scene.frame_start, scene.frame_end
