"""Read-only arrays for the immutable result objects."""

import numpy as np

__all__ = ["read_only", "freeze_arrays"]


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


def freeze_arrays(obj):
    """Make every ndarray attribute of a (frozen) dataclass instance read-only, in place.

    Arrays that own their data are frozen as they are; views are copied first, so that no
    array the caller still holds becomes read-only behind their back.
    """
    for name, value in vars(obj).items():
        if isinstance(value, np.ndarray):
            object.__setattr__(obj, name, read_only(value, copy=False))
