"""Ground truth for real silhouettes: the outline of a mask, its corners, and noise added to it.

The *clean* shape of a real silhouette (an MPEG-7 mask) is the mask itself; its *outline* is
the sub-pixel contour at level 0.5 (:func:`mask_to_polygon`), in image coordinates (``x`` the
column, ``y`` the row). A *corner* of such an outline is found at a *scale*: the angle at a
point between the chords to the points ``scale`` pixels before and after it along the outline
(:func:`detect_corners`). :func:`synthetic_from_mask` glues the seeded protrusions of
:func:`medial_denoise.synthetic.add_protrusions` to it, giving a
:class:`~medial_denoise.synthetic.SyntheticShape` whose truth is the original silhouette.

Examples
--------
>>> import numpy as np
>>> m = np.zeros((60, 80), dtype=bool)
>>> m[10:50, 10:70] = True
>>> len(detect_corners(mask_to_polygon(m))[0])
4
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.polygon import orient

from medial_denoise.errors import EmptyInputError, GeometryError, InputError
from medial_denoise.synthetic import (
    PROTRUSION_KINDS,
    _assemble,
    _rings,
    _turn_angles,
    add_protrusions,
)

__all__ = ["detect_corners", "mask_to_polygon", "synthetic_from_mask"]


def _resample_ring(xy, step):
    closed = np.vstack([xy, xy[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))])
    n = max(int(np.ceil(s[-1] / step)), 3)
    t = np.linspace(0.0, s[-1], n, endpoint=False)
    return np.column_stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])


def detect_corners(geometry, *, max_angle=100.0, scale=5.0):
    """Find sharp convex corners of a noisy outline (e.g. a pixel contour) at a given scale.

    The outline is resampled every pixel; the angle at a sample is the angle between the
    chords to the samples ``scale`` pixels before and after it along the outline. A corner is
    a convex sample whose angle is at most `max_angle` and is the smallest within ``scale``
    pixels on either side.

    Parameters
    ----------
    geometry : shapely.Polygon or shapely.MultiPolygon
        Outline in pixel units.
    max_angle : float, optional
        Largest angle, degrees, counted as a corner.
    scale : float, optional
        Chord length in pixels; outlines shorter than ``4 * scale`` have no corners.

    Returns
    -------
    corners : (C, 2) ndarray of float
    angles : (C,) ndarray of float
        The angle at `scale`, degrees.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> xy, ang = detect_corners(box(0, 0, 40, 20))
    >>> len(xy), bool(abs(ang - 90).max() < 1)
    (4, True)
    """
    from scipy.ndimage import minimum_filter1d

    k = max(int(round(scale)), 1)
    pts, angs = [np.empty((0, 2))], [np.empty(0)]
    for xy in _rings(geometry):
        r = _resample_ring(xy, 1.0)
        if len(r) < 4 * k:
            continue
        turn = _turn_angles(np.roll(r, k, axis=0), r, np.roll(r, -k, axis=0))
        interior = 180.0 - turn
        # Break plateaus so that one corner gives one minimum.
        score = interior + 1e-9 * np.arange(len(r))
        is_min = score == minimum_filter1d(score, 2 * k + 1, mode="wrap")
        sel = is_min & (interior <= max_angle)
        pts.append(r[sel])
        angs.append(interior[sel])
    return np.concatenate(pts), np.concatenate(angs)


def mask_to_polygon(mask):
    """Return the outline of a binary mask as a polygon (sub-pixel contours at level 0.5).

    Parameters
    ----------
    mask : (H, W) array_like
        Non-zero pixels are the shape.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        In image coordinates; holes included.

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((5, 6), dtype=bool)
    >>> m[1:4, 1:5] = True
    >>> mask_to_polygon(m).bounds
    (0.5, 0.5, 4.5, 3.5)
    """
    from skimage.measure import find_contours

    m = np.asarray(mask)
    if m.ndim != 2:
        raise InputError(f"mask: must be 2-D, got shape {m.shape}")
    if not m.any():
        raise EmptyInputError("mask: has no set pixel")
    padded = np.pad(m != 0, 1).astype(np.uint8)
    rings = [
        Polygon(c[:, ::-1] - 1.0)
        for c in find_contours(padded, 0.5, fully_connected="high")
        if len(c) >= 4
    ]
    rings = [shapely.make_valid(r) if not r.is_valid else r for r in rings]
    geom = rings[0]
    for r in rings[1:]:
        geom = geom.symmetric_difference(r)
    polys = [g for g in getattr(geom, "geoms", [geom]) if isinstance(g, Polygon) and g.area > 0]
    if not polys:
        raise GeometryError("mask: its outline encloses no area")
    return orient(polys[0] if len(polys) == 1 else MultiPolygon(polys), sign=1.0)


def synthetic_from_mask(
    mask,
    *,
    name="mask",
    count=12,
    size=(3.0, 6.0),
    kinds=PROTRUSION_KINDS,
    region=None,
    max_angle=100.0,
    corner_scale=5.0,
    rng=None,
):
    """Add noise to a real silhouette, which stays the ground truth.

    The clean mask is `mask` itself; the clean polygon is its sub-pixel outline
    (:func:`mask_to_polygon`); the corners are those :func:`detect_corners` finds on it.
    Arguments not listed here are those of :func:`add_protrusions`.

    Parameters
    ----------
    mask : (H, W) array_like
        The silhouette; non-zero pixels are the shape.
    name : str, optional
        Name recorded in the result.
    max_angle, corner_scale : float, optional
        Passed to :func:`detect_corners` as `max_angle` and `scale`.

    Returns
    -------
    SyntheticShape

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((60, 80), dtype=bool)
    >>> m[10:50, 10:70] = True
    >>> s = synthetic_from_mask(m, count=4, size=4, rng=0)
    >>> bool((s.clean_mask == m).all()), len(s.corners)
    (True, 4)
    """
    m = np.asarray(mask)
    clean = mask_to_polygon(m)
    corners, angles = detect_corners(clean, max_angle=max_angle, scale=corner_scale)
    prot = add_protrusions(
        clean, count=count, size=size, kinds=kinds, region=region, avoid=corners, rng=rng
    )
    return _assemble(name, clean, m != 0, prot, corners, angles)
