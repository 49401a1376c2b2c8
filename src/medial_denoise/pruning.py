"""Pruning: remove every subtree whose significance (summed triangle area) is below a threshold.

A parent's subtree contains its child's, so its significance is larger: removing every node
below the threshold removes whole subtrees and never disconnects the axis. Protected nodes
(cycles around holes and the paths to them) and roots are never removed.
"""

import numpy as np

from ._validate import check_axis, check_thresholds

__all__ = ["prune", "object_thresholds"]


def object_thresholds(axis, *, threshold=None, threshold_area=None):
    """Absolute area threshold of each object.

    Parameters
    ----------
    axis : Axis
    threshold : float or 'auto', optional
        Fraction of each object's own area, in [0, 1), or ``'auto'``: chosen per object by
        :func:`~medial_denoise.auto_threshold.auto_thresholds`.
    threshold_area : float, optional
        Absolute area in input units squared, >= 0. Exactly one of the two is given.

    Returns
    -------
    (K,) ndarray of float

    Examples
    --------
    A 20 x 50 pixel rectangle (a sampled area of 999 px²): 1 % of it, or an absolute area:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> axis = md.build_axis(mask)
    >>> object_thresholds(axis, threshold=0.01).round(2).tolist()
    [9.99]
    >>> object_thresholds(axis, threshold_area=25.0).tolist()
    [25.0]
    """
    check_axis(axis)
    return _object_thresholds(axis, *check_thresholds(threshold, threshold_area))


def _object_thresholds(axis, threshold, threshold_area):
    """Kernel of :func:`object_thresholds` for checked values."""
    if threshold == "auto":
        from .auto_threshold import _auto_thresholds

        return _auto_thresholds(axis)
    if threshold is not None:
        return threshold * np.asarray(axis.object_areas, dtype=np.float64)
    return np.full(len(axis.object_areas), threshold_area)


def prune(axis, *, threshold=None, threshold_area=None):
    """Select the nodes that survive pruning.

    Parameters
    ----------
    axis : Axis
        The unpruned axis (from :func:`medial_denoise.build_axis`).
    threshold : float or 'auto', optional
        Threshold as a fraction of each object's area, e.g. ``0.005`` for 0.5 %, or
        ``'auto'`` (chosen per object from its axis).
    threshold_area : float, optional
        Threshold as an absolute area. Exactly one of `threshold` and `threshold_area`.

    Returns
    -------
    (N,) ndarray of bool
        True for nodes kept: significance at or above the threshold, protected, or a root.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise import build_axis
    >>> mask = np.zeros((30, 30), dtype=bool)
    >>> mask[5:25, 5:25] = True
    >>> mask[14:16, 25:29] = True
    >>> axis = build_axis(mask)
    >>> kept = prune(axis, threshold=0.02)
    >>> bool(kept.all()), bool(prune(axis, threshold=0.0).all())
    (False, True)
    """
    per_object = object_thresholds(axis, threshold=threshold, threshold_area=threshold_area)
    return _prune(axis, per_object)


def _prune(axis, per_object):
    """Kernel of :func:`prune`: `per_object` is the absolute threshold of each object."""
    keep = axis.subtree_areas >= per_object[axis.objects]
    keep |= axis.protected
    keep |= axis.parents < 0
    return keep
