"""numpy's own ufuncs behind wrappers that cost more than the work on a dialogue line's few hundred samples."""
from __future__ import annotations

try:    # np.clip(x, lo, hi) ends in this ufunc call (numpy 2 renamed numpy.core, with a warning on access)
    from numpy._core.umath import clip
except ImportError:
    from numpy.core.umath import clip

__all__ = ["clip"]
