"""Pause the cyclic garbage collector while building large result trees.

analyze() and animate() create ~10^6 small dicts and lists for an hour of dialogue and free none of them; with the
collector running, every generation-2 pass re-walks all of them, which makes long texts superlinear.
"""
from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def no_gc():
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
