"""Session-wide test hooks.

bpy 4.5 LTS can deadlock at process exit once a render has started its GPU worker threads: a static destructor in
bpy (GlobalState::~GlobalState) destroys a condition variable a worker still waits on (seen with gdb after the full
suite had printed "1727 passed"; the process then never exits). On bpy 4.x, once pytest has reported everything,
the process ends with os._exit and pytest's own exit status; bpy 5.x exits normally and is left alone.
"""
from __future__ import annotations

import os
import sys

_STATUS: list[int] = []


def pytest_sessionfinish(session, exitstatus):
    _STATUS.append(int(exitstatus))


def pytest_unconfigure(config):
    bpy = sys.modules.get("bpy")
    version = tuple(getattr(getattr(bpy, "app", None), "version", (99,)))
    if bpy is not None and version < (5, 0, 0) and _STATUS:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_STATUS[-1])
