"""Input checks shared by the public functions: each names the argument and repeats the value."""

import math
import numbers

import numpy as np

from .errors import InputError, InputTypeError, ThresholdError

__all__ = [
    "check_choice",
    "check_positive",
    "check_nonnegative",
    "check_thresholds",
    "check_points",
    "check_axis",
    "check_selection",
]


def check_choice(name, value, choices):
    """Return the choice out of `choices` that `value` is, else raise InputError listing them.

    The choice itself is returned, so a NumPy scalar comes back as the plain Python value
    (``np.int64(2)`` as ``2``, which JSON can write; ``restore=1`` as ``True``). A bool is a
    choice only among bools (``True == 1``, but ``connectivity=True`` is no connectivity).
    """
    for choice in choices:
        if isinstance(value, bool | np.bool_) and not isinstance(choice, bool):
            continue
        if isinstance(value, str) != isinstance(choice, str):  # np.str_ is a str
            continue
        try:
            if bool(value == choice):
                return choice
        except (TypeError, ValueError):  # an array, or a value that does not compare
            break
    valid = ", ".join(repr(c) for c in choices)
    raise InputError(f"{name}={value!r} is not valid; choose one of {valid}")


def _real(name, value, error=InputError):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{name}={value!r} must be a real number")
    value = float(value)
    if not math.isfinite(value):
        raise error(f"{name}={value!r} must be finite")
    return value


def check_positive(name, value):
    """Return `value` as float if it is a finite number > 0."""
    value = _real(name, value)
    if value <= 0:
        raise InputError(f"{name}={value!r} must be greater than 0")
    return value


def check_nonnegative(name, value):
    """Return `value` as float if it is a finite number >= 0."""
    value = _real(name, value)
    if value < 0:
        raise InputError(f"{name}={value!r} must not be negative")
    return value


def check_thresholds(threshold, threshold_area):
    """Check that exactly one threshold form is given and that it is in range.

    `threshold` may also be ``'auto'``: a threshold chosen per object from its axis
    (:mod:`medial_denoise.auto_threshold`).

    Returns
    -------
    (threshold, threshold_area) : tuple of float, 'auto' or None
    """
    if threshold is None and threshold_area is None:
        raise ThresholdError(
            "no pruning threshold given: pass threshold= (a fraction of each object's area, "
            "e.g. 0.005 for 0.5 %) or threshold_area= (an absolute area)"
        )
    if threshold is not None and threshold_area is not None:
        raise ThresholdError(
            f"give either threshold= or threshold_area=, not both "
            f"(got threshold={threshold!r}, threshold_area={threshold_area!r})"
        )
    if isinstance(threshold, str):
        if threshold == "auto":
            return "auto", None
        raise ThresholdError(
            f"threshold={threshold!r} is not valid; give a fraction of each object's area in "
            f"[0, 1) (e.g. 0.005) or 'auto'"
        )
    if threshold is not None:
        t = _real("threshold", threshold, ThresholdError)
        if not 0 <= t < 1:
            raise ThresholdError(
                f"threshold={threshold!r} is a fraction of each object's area and must be in "
                f"[0, 1); for an absolute area use threshold_area="
            )
        return t, None
    a = _real("threshold_area", threshold_area, ThresholdError)
    if a < 0:
        raise ThresholdError(f"threshold_area={threshold_area!r} must not be negative")
    return None, a


def check_points(name, points):
    """Return `points` as a finite (M, 2) float64 array, or raise naming `name`."""
    try:
        arr = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputTypeError(f"{name} must be an (M, 2) array of numbers: {exc}") from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"{name} must have shape (M, 2), got {arr.shape}")
    if not np.isfinite(arr).all():
        bad = int(np.flatnonzero(~np.isfinite(arr).all(axis=1))[0])
        raise InputError(f"{name} has a NaN or infinite coordinate at row {bad}: {arr[bad]}")
    return arr


def check_axis(axis):
    """Return `axis` if it is an :class:`~medial_denoise.Axis`, else raise InputTypeError."""
    from .axis import Axis

    if not isinstance(axis, Axis):
        raise InputTypeError(f"axis must be an Axis from build_axis, got {type(axis).__name__}")
    return axis


def check_selection(name, selection, n):
    """Return `selection` as an (n,) bool array, or raise InputError naming `name`."""
    try:
        sel = np.asarray(selection, dtype=bool)
    except (TypeError, ValueError) as exc:
        raise InputTypeError(f"{name} must be an ({n},) array of bool: {exc}") from None
    if sel.shape != (n,):
        raise InputError(f"{name} must have shape ({n},), got {sel.shape}")
    return sel
