"""Automatic pruning threshold: the widest gap between noise and features in branch lifetimes.

Terms. A node's *significance* ``S`` is its subtree area (:attr:`Axis.subtree_areas`). At a
node with several children, the heaviest child (largest ``S``, lowest id on ties) continues
the node's branch; every other child ``v`` starts a *side branch*, which pruning at a
threshold ``t`` removes exactly when ``S(v) < t``. So ``S(v)`` is the side branch's
*lifetime* over the threshold, and the number of end nodes of the pruned axis drops by one
each time ``t`` passes a lifetime. Boundary noise grows many side branches with small
lifetimes, features few with large ones; between them the count of end nodes stays flat
over a range of thresholds: a *gap* in the sorted lifetimes. Every threshold inside a gap
prunes the same branches.

The automatic threshold of an object is chosen among the gaps of its side-branch lifetimes
relative to its area, ``S(v) / A``, inside a window ``[lo, hi]`` (by default the paper's
range, 0.1 % to 2 %; the window ends count as lifetimes, so a gap may run to either end).
A gap from ``a`` to ``b`` scores ``log(b / a) - penalty * log(a / lo)``: the widest gap on
a log scale, with gaps that start higher needing to be wider (``penalty`` 0.5: a gap
starting 10 times higher must be about 3.2 times wider), because a feature lost to pruning
costs more than noise left over. The threshold is the geometric middle ``sqrt(a b)`` of the
best gap (the lowest one on ties), times the object's area. The window and the penalty were
chosen on half of the quality benchmark (``benchmarks/auto_threshold.py`` measures the gap
to the best threshold per shape, BENCHMARKS.md).

Lifetimes are relative to the object's area, so the threshold scales with the shape: the
same shape at twice the resolution gets about four times the area. Protected nodes (cycles
around holes and the paths to them) are never pruned and do not count.
"""

from __future__ import annotations

import numpy as np

from ._validate import check_axis, check_nonnegative, check_positive
from .errors import InputError

__all__ = ["AUTO_PENALTY", "AUTO_WINDOW", "auto_thresholds", "side_branches"]

#: Window of relative thresholds the automatic threshold is chosen in (the paper's range).
AUTO_WINDOW = (0.001, 0.02)
#: How much wider a gap that starts ten times higher must be, as a power of ten.
AUTO_PENALTY = 0.5


def side_branches(axis):
    """Nodes that start a side branch: a child other than its parent's heaviest, unprotected.

    Parameters
    ----------
    axis : Axis
        The unpruned axis.

    Returns
    -------
    (B,) ndarray of int
        Node ids, in increasing order; ``axis.subtree_areas[ids]`` are their lifetimes.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise import build_axis
    >>> mask = np.zeros((40, 40), dtype=bool)
    >>> mask[5:35, 5:35] = True
    >>> ids = side_branches(build_axis(mask))
    >>> bool(len(ids) >= 3)  # at least three of the four corners branch off
    True
    """
    check_axis(axis)
    return _side_branches(axis)


def _side_branches(axis):
    s, parents = axis.subtree_areas, axis.parents
    v = np.flatnonzero(parents >= 0)
    v = v[np.lexsort((v, -s[v], parents[v]))]  # by parent, heaviest child first
    heaviest = np.ones(len(v), dtype=bool)
    heaviest[1:] = parents[v[1:]] != parents[v[:-1]]
    v = v[~heaviest]
    return np.sort(v[~axis.protected[v]])


def auto_thresholds(axis, *, window=AUTO_WINDOW, penalty=AUTO_PENALTY):
    """Choose each object's pruning threshold from the lifetimes of its side branches.

    Parameters
    ----------
    axis : Axis
        The unpruned axis (from :func:`medial_denoise.build_axis`).
    window : (2,) tuple of float, optional
        Relative thresholds ``(lo, hi)``, ``0 < lo < hi < 1``, the choice is made in
        (default ``(0.001, 0.02)``, 0.1 % to 2 % of each object's area).
    penalty : float, optional
        Score lost by a gap per decade its lower end lies above ``lo`` (default 0.5; 0 takes
        the widest gap).

    Returns
    -------
    (K,) ndarray of float
        The absolute threshold area of each object, in input units squared, between
        ``lo`` and ``hi`` times its area. An object without side branches in the window
        (or without nodes) gets ``sqrt(lo * hi)`` times its area.

    Raises
    ------
    InputError
        If `window` or `penalty` is out of range.

    References
    ----------
    .. [1] R. Tam and W. Heidrich, "Feature-Preserving Medial Axis Noise Removal", ECCV 2002,
       LNCS 2351, pp. 672-686 (section 5 names an automatic threshold as future work).

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise import build_axis
    >>> mask = np.zeros((60, 60), dtype=bool)
    >>> mask[10:50, 10:50] = True
    >>> mask[29:31, 50:53] = True   # a small spur of noise
    >>> axis = build_axis(mask)
    >>> t = auto_thresholds(axis)
    >>> bool(0.001 * axis.object_areas[0] <= t[0] <= 0.02 * axis.object_areas[0])
    True
    """
    check_axis(axis)
    try:
        lo, hi = (float(w) for w in window)
    except (TypeError, ValueError):
        raise InputError(f"window={window!r} must be two numbers (lo, hi)") from None
    lo, hi = check_positive("window[0]", lo), check_positive("window[1]", hi)
    if not lo < hi < 1:
        raise InputError(f"window={window!r} must satisfy 0 < lo < hi < 1")
    return _auto_thresholds(axis, lo, hi, check_nonnegative("penalty", penalty))


def _auto_thresholds(axis, lo=AUTO_WINDOW[0], hi=AUTO_WINDOW[1], penalty=AUTO_PENALTY):
    """Kernel of :func:`auto_thresholds` for checked arguments."""
    areas = np.asarray(axis.object_areas, dtype=np.float64)
    k = len(areas)
    side = _side_branches(axis)
    owner = axis.objects[side]
    rel = axis.subtree_areas[side] / areas[owner]
    inside = (rel > lo) & (rel < hi)
    # every object gets the window ends as lifetimes, so it has at least one gap
    objs = np.concatenate([owner[inside], np.arange(k), np.arange(k)])
    vals = np.concatenate([rel[inside], np.full(k, lo), np.full(k, hi)])
    order = np.lexsort((vals, objs))
    objs, vals = objs[order], vals[order]
    same = objs[1:] == objs[:-1]
    a, b, gap_obj = vals[:-1][same], vals[1:][same], objs[:-1][same]
    score = np.log(b / a) - penalty * np.log(a / lo)
    best = np.lexsort((np.arange(len(score)), -score, gap_obj))
    first = np.ones(len(best), dtype=bool)
    first[1:] = gap_obj[best[1:]] != gap_obj[best[:-1]]
    best = best[first]  # one gap per object, in object order
    return np.sqrt(a[best] * b[best]) * areas
