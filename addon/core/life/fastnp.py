"""numpy's own ufuncs behind wrappers that cost more than the work on a dialogue line's few hundred samples
(coart/fastnp.py, which the co-articulation passes use too)."""
from __future__ import annotations

from ..coart.fastnp import clip

__all__ = ["clip"]
