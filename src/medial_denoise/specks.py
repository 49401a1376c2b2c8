"""Specks and pinholes: whole objects and holes below the pruning threshold are noise.

Pruning removes branches of an object's axis; it cannot remove a whole object or a hole,
because every object keeps its root and every cycle around a hole is protected. So, before
the axis is built:

- a *speck* is an object whose area is below the threshold: with a relative threshold ``t``,
  below ``t`` times the area of the input's largest object (a 3-pixel speck beside a cell is
  noise whatever its own axis looks like); with an absolute threshold, below that area. The
  largest object is never a speck.
- a *pinhole* is a hole whose area is below the threshold of the object around it: ``t``
  times that object's area, or the absolute threshold. It is filled: its loop is dropped and
  the object is triangulated without it.

With ``threshold='auto'`` the axis, from which the automatic threshold is chosen, does not
exist yet: specks and pinholes are then judged at the default relative threshold
(:data:`~medial_denoise.options.DEFAULT_THRESHOLD`, 0.5 %).

Areas are those of the sampled loops (an object's area has its holes taken out). Comparisons
are strict, as in pruning: a part whose area equals the threshold is kept.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import shapely

from ._arrays import freeze_arrays
from ._validate import check_choice, check_thresholds
from .boundary import Boundary
from .errors import InputTypeError
from .options import DEFAULT_THRESHOLD

__all__ = ["Removed", "remove_specks"]


@dataclass(frozen=True, eq=False)
class Removed:
    """What :func:`remove_specks` took out of a boundary (``K`` objects left).

    Attributes
    ----------
    specks : int
        Number of objects dropped as specks.
    speck_area : float
        Their summed area.
    holes : (K,) ndarray of int
        Per object left, the number of its holes filled.
    hole_area : (K,) ndarray of float
        Per object left, the summed area of its filled holes.

    Examples
    --------
    A rectangle with a lone pixel beside it and a one-pixel hole: :func:`medial_denoise.denoise`
    drops the speck and fills the hole (areas are those of the sampled loops, less than a
    pixel's):

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> mask[2, 2] = True
    >>> mask[20, 30] = False
    >>> removed = md.denoise(mask).axis.boundary.removed
    >>> removed.specks, round(removed.speck_area, 3), removed.holes.tolist()
    (1, 0.222, [1])
    >>> removed.hole_area.round(3).tolist()
    [0.222]
    """

    specks: int = 0
    speck_area: float = 0.0
    holes: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, np.int64))
    hole_area: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))

    def __post_init__(self):
        freeze_arrays(self)

    def __setstate__(self, state):  # unpickled arrays come back writeable
        self.__dict__.update(state)
        freeze_arrays(self)

    def as_dict(self):
        """Totals as a JSON-serialisable dict."""
        return {
            "specks": int(self.specks),
            "speck_area": float(self.speck_area),
            "holes": int(self.holes.sum()),
            "hole_area": float(self.hole_area.sum()),
        }


def _loop_areas(loops):
    """Absolute area of each loop of a flat list of (M, 2) arrays, in one vectorised pass."""
    if not loops:
        return np.zeros(0)
    pts = np.concatenate(loops)
    sizes = np.array([len(r) for r in loops])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    nxt = np.arange(1, len(pts) + 1)
    nxt[starts + sizes - 1] = starts  # each loop closes on its first point
    cross = pts[:, 0] * pts[nxt, 1] - pts[nxt, 0] * pts[:, 1]
    return 0.5 * np.abs(np.add.reduceat(cross, starts))


def remove_specks(boundary, *, threshold=None, threshold_area=None, specks=True, holes=True):
    """Drop the objects and fill the holes of a sampled boundary that are below a threshold.

    Parameters
    ----------
    boundary : Boundary
        From :func:`medial_denoise.sample_boundary`.
    threshold : float or 'auto', optional
        Relative threshold in [0, 1): specks are compared with the largest object, holes
        with their own object. ``'auto'`` judges them at the default relative threshold.
    threshold_area : float, optional
        Absolute threshold in input units squared. Exactly one of the two is given.
    specks, holes : bool, optional
        Whether to drop specks and to fill pinholes (both by default).

    Returns
    -------
    Boundary
        The boundary without them; ``boundary.removed`` says what was taken out. The input
        is returned unchanged (with an empty record) when nothing is below the threshold.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise import sample_boundary
    >>> mask = np.zeros((40, 40), dtype=bool)
    >>> mask[5:35, 5:35] = True
    >>> mask[20, 20] = False      # a pinhole
    >>> mask[1, 38] = True        # a speck
    >>> b = remove_specks(sample_boundary(mask), threshold=0.005)
    >>> b.n_objects, len(b.loops[0]), b.removed.as_dict()["specks"]
    (1, 1, 1)
    """
    if not isinstance(boundary, Boundary):
        raise InputTypeError(
            f"boundary must be a Boundary from sample_boundary, got {type(boundary).__name__}"
        )
    threshold, threshold_area = check_thresholds(threshold, threshold_area)
    check_choice("specks", specks, (True, False))
    check_choice("holes", holes, (True, False))
    return _remove(boundary, threshold, threshold_area, bool(specks), bool(holes))


def _remove(boundary, threshold, threshold_area, specks, holes):
    """Kernel of :func:`remove_specks` for checked arguments."""
    if threshold == "auto":  # chosen from the axis, which is built after this step
        threshold = DEFAULT_THRESHOLD
    k_count = boundary.n_objects
    flat = [r for obj in boundary.loops for r in obj]
    per_obj = np.array([len(obj) for obj in boundary.loops], dtype=np.int64)
    owner = np.repeat(np.arange(k_count), per_obj)
    first = np.concatenate([[0], np.cumsum(per_obj)[:-1]]).astype(np.int64)
    is_hole = np.ones(len(flat), dtype=bool)
    is_hole[first] = False
    areas = _loop_areas(flat)
    hole_sum = np.bincount(owner[is_hole], weights=areas[is_hole], minlength=k_count)
    net = areas[first] - hole_sum
    if threshold is not None:
        obj_limit = threshold * net
        speck_limit = threshold * net.max(initial=0.0)
    else:
        obj_limit = np.full(k_count, threshold_area)
        speck_limit = threshold_area
    drop_obj = np.zeros(k_count, dtype=bool)
    if specks and k_count > 1:
        drop_obj = net < speck_limit
        drop_obj[int(np.argmax(net))] = False
    fill = np.zeros(len(flat), dtype=bool)
    if holes:
        fill = is_hole & (areas < obj_limit[owner])
    keep_obj = np.flatnonzero(~drop_obj)
    n_filled = np.bincount(owner[fill], minlength=k_count)
    filled_area = np.bincount(owner[fill], weights=areas[fill], minlength=k_count)
    removed = Removed(
        specks=int(drop_obj.sum()),
        speck_area=float(net[drop_obj].sum()),
        holes=n_filled[keep_obj],
        hole_area=filled_area[keep_obj],
    )
    if not drop_obj.any() and not fill.any():
        return dataclasses.replace(boundary, removed=removed)
    loops, polygons = [], []
    for k in keep_obj.tolist():
        obj, poly = boundary.loops[k], boundary.polygons[k]
        if n_filled[k]:
            stay = ~fill[first[k] : first[k] + per_obj[k]][1:]
            obj = (obj[0], *(r for r, s in zip(obj[1:], stay, strict=True) if s))
            if len(poly.interiors) == len(stay):
                poly = shapely.Polygon(
                    poly.exterior, [r for r, s in zip(poly.interiors, stay, strict=True) if s]
                )
        loops.append(obj)
        polygons.append(poly)
    pixels = boundary.pixels
    if pixels is not None:
        pixels = tuple(pixels[k] for k in keep_obj.tolist())
    return dataclasses.replace(
        boundary,
        loops=tuple(loops),
        spacings=boundary.spacings[keep_obj],
        polygons=tuple(polygons),
        pixels=pixels,
        removed=removed,
    )
