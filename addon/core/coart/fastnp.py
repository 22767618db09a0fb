"""numpy's own ufuncs behind wrappers that cost more than the work on a dialogue line's few hundred samples."""
from __future__ import annotations

try:    # np.clip(x, lo, hi) ends in this ufunc call (numpy 2 renamed numpy.core, with a warning on access)
    from numpy._core.umath import clip
except ImportError:
    try:
        from numpy.core.umath import clip
    except ImportError:     # a numpy without either: the wrapper itself (the same result, a little slower)
        from numpy import clip

__all__ = ["clip"]
