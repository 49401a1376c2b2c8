"""Read-only arrays for the immutable result objects."""

import numpy as np

__all__ = ["read_only"]


def read_only(a, *, copy=True):
    """Return `a` as a read-only ndarray.

    With ``copy=True`` (for arrays that may belong to the caller) the data are always copied.
    With ``copy=False`` (for arrays the library has just made) an array that owns its data is
    frozen in place and only views are copied.
    """
    a = np.array(a, copy=True) if copy else np.asarray(a)
    if a.flags.writeable:
        if not copy and not a.flags.owndata:
            a = a.copy()
        a.flags.writeable = False
    return a
