"""Quality metrics of a centreline given as lines, for comparing polygon centreline tools.

Terms. A *centreline* is a shapely line geometry (LineString, MultiLineString or a collection
holding lines) inside the polygon it was computed from; its *network* joins the line segments
at shared vertices (coordinates equal after rounding to a *grid*). A *node* of the network is
a segment end point; its *degree* is the number of distinct segments meeting there. An *end*
is a node of degree 1. The *disc* of an end ``c`` is the largest disc centred there inside the
input polygon: radius ``r = d(c, boundary)``, the same rule for every method. The *gap* from
a target point ``k`` (a corner) to an end is ``max(0, |k - c| - r)``: how far the disc stays
short of it; a corner is *reached* when its smallest gap is at most a tolerance.

All tolerances are fractions of a *scale*, ``sqrt(area)`` of the reference shape (the clean
shape on synthetic data, the input polygon otherwise), so the figures mean the same in
pixels and in metres.

Examples
--------
>>> from shapely.geometry import MultiLineString
>>> axis = MultiLineString([[(1, 1), (3, 1)], [(0, 0), (1, 1)], [(0, 2), (1, 1)],
...                         [(4, 0), (3, 1)], [(4, 2), (3, 1)]])   # a 4 x 2 box's axis
>>> line_ends(axis).tolist()
[[0.0, 0.0], [0.0, 2.0], [4.0, 0.0], [4.0, 2.0]]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from medial_denoise.errors import InputError, InputTypeError
from medial_denoise.synthetic import sharp_corners

__all__ = [
    "LineScores",
    "corner_gaps",
    "disc_radii",
    "line_ends",
    "network_length",
    "outline_corners",
    "score_lines",
    "signed_distance",
]

#: Corner reach tolerance, a fraction of the scale: a corner within this gap is reached.
REACH = 0.02
#: Noise tolerance, a fraction of the scale: an end disc sticking out of the clean shape by
#: more than this feeds noise.
NOISE = 0.01
#: Douglas-Peucker tolerance, a fraction of the scale, of the outline whose corners explain
#: the ends of a shape without ground truth (:func:`outline_corners`).
SIMPLIFY = 0.01
#: Largest interior angle, degrees, of an outline corner.
MAX_ANGLE = 120.0


def _segments(lines):
    """All segments ``(S, 2, 2)`` of the lines of a geometry (points and polygons ignored)."""
    if lines is None:
        return np.empty((0, 2, 2))
    if not isinstance(lines, shapely.Geometry):
        raise InputTypeError(f"lines: expected a shapely geometry, got {type(lines).__name__}")
    parts = shapely.get_parts(lines)
    while True:  # flatten nested collections
        nested = shapely.get_type_id(parts) == 7
        if not nested.any():
            break
        parts = np.concatenate([parts[~nested], shapely.get_parts(parts[nested])])
    parts = parts[np.isin(shapely.get_type_id(parts), (1, 2)) & ~shapely.is_empty(parts)]
    if len(parts) == 0:
        return np.empty((0, 2, 2))
    xy, idx = shapely.get_coordinates(parts, return_index=True)
    same = idx[1:] == idx[:-1]
    seg = np.stack([xy[:-1][same], xy[1:][same]], axis=1)
    return seg[np.any(seg[:, 0] != seg[:, 1], axis=1)]


def _network(lines, grid):
    """Vertices ``(V, 2)``, a vertex per node ``(N,)`` and the distinct segments ``(S, 2)``
    as node pairs."""
    seg = _segments(lines)
    pts = seg.reshape(-1, 2)
    if len(pts) == 0:
        return pts, np.empty(0, dtype=np.int64), np.empty((0, 2), dtype=np.int64)
    if grid is None:
        grid = 1e-9 * max(float(np.ptp(pts, axis=0).max()), 1e-300)
    if not grid > 0:
        raise InputError(f"grid: must be > 0, got {grid}")
    keys = np.rint(pts / grid).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    pair = np.sort(inverse.reshape(-1, 2), axis=1)
    pair = np.unique(pair[pair[:, 0] != pair[:, 1]], axis=0)  # each segment once
    return pts, first, pair


def line_ends(lines, *, grid=None):
    """Return the ends (degree-1 nodes) of the network of a line geometry.

    Parameters
    ----------
    lines : shapely geometry or None
        LineString, LinearRing, MultiLineString or a collection; other parts are ignored.
    grid : float, optional
        Vertices closer than about this are one node; default ``1e-9`` times the extent of
        the lines.

    Returns
    -------
    (E, 2) ndarray of float
        End points ``(x, y)``, sorted by ``x`` then ``y``.

    Examples
    --------
    >>> from shapely.geometry import LineString, MultiLineString
    >>> line_ends(LineString([(0, 0), (1, 0), (2, 1)])).tolist()
    [[0.0, 0.0], [2.0, 1.0]]
    >>> len(line_ends(LineString([(0, 0), (1, 0), (1, 1), (0, 0)])))   # a loop has no end
    0
    """
    pts, first, pair = _network(lines, grid)
    degree = np.bincount(pair.ravel(), minlength=len(first))
    return pts[first[degree == 1]].reshape(-1, 2)


def network_length(lines, *, grid=None):
    """Total length of the distinct segments of a line geometry's network.

    Examples
    --------
    >>> from shapely.geometry import MultiLineString
    >>> network_length(MultiLineString([[(0, 0), (3, 4)], [(3, 4), (0, 0)]]))  # one segment
    5.0
    """
    pts, first, pair = _network(lines, grid)
    a, b = pts[first[pair[:, 0]]], pts[first[pair[:, 1]]]
    return float(np.hypot(*(b - a).T).sum())


def signed_distance(geometry, points):
    """Distance of each point to the boundary of a polygon: negative inside, positive outside.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> signed_distance(box(0, 0, 4, 2), [[1, 1], [5, 1]]).tolist()
    [-1.0, 1.0]
    """
    pts = shapely.points(np.asarray(points, dtype=float).reshape(-1, 2))
    d = shapely.distance(geometry.boundary, pts)
    return np.where(shapely.contains(geometry, pts), -d, d)


def disc_radii(polygon, points):
    """Radius of the disc of each end: its distance to the polygon's boundary (0 outside).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> disc_radii(box(0, 0, 4, 2), [[1, 1], [0, 0], [9, 9]]).tolist()
    [1.0, 0.0, 0.0]
    """
    return np.maximum(-signed_distance(polygon, points), 0.0)


def corner_gaps(corners, ends, radii):
    """Smallest gap from each corner to the discs of the ends (``inf`` without ends).

    Parameters
    ----------
    corners : (C, 2) array_like of float
    ends : (E, 2) array_like of float
    radii : (E,) array_like of float

    Returns
    -------
    gaps : (C,) ndarray of float
        ``min_e max(0, |corner - end_e| - radius_e)``.
    nearest : (C,) ndarray of int
        The end giving it (-1 without ends).

    Examples
    --------
    >>> g, i = corner_gaps([[0, 0], [4, 0]], [[1, 1]], [1.0])
    >>> g.round(4).tolist(), i.tolist()
    ([0.4142, 2.1623], [0, 0])
    """
    k = np.asarray(corners, dtype=float).reshape(-1, 2)
    c = np.asarray(ends, dtype=float).reshape(-1, 2)
    r = np.asarray(radii, dtype=float).reshape(-1)
    if len(r) != len(c):
        raise InputError(f"radii: has {len(r)} values for {len(c)} ends")
    if len(c) == 0:
        return np.full(len(k), np.inf), np.full(len(k), -1)
    if len(k) == 0:
        return np.empty(0), np.empty(0, dtype=int)
    gap = np.maximum(np.hypot(*(k[:, None, :] - c[None, :, :]).transpose(2, 0, 1)) - r, 0.0)
    nearest = np.argmin(gap, axis=1)
    return gap[np.arange(len(k)), nearest], nearest


def outline_corners(polygon, *, simplify=SIMPLIFY, max_angle=MAX_ANGLE):
    """Sharp convex corners of a polygon's outline simplified at ``simplify * sqrt(area)``.

    The stand-in for true corners on a shape without ground truth (a lake): Douglas-Peucker
    (``shapely.simplify``, topology kept) removes the vertices of small wiggles, and the
    vertices left whose interior angle is at most `max_angle` degrees are the corners.

    Returns
    -------
    (C, 2) ndarray of float

    Examples
    --------
    >>> from shapely.geometry import box
    >>> wiggly = box(0, 0, 40, 20).union(box(19.9, 19.9, 20.1, 20.1))
    >>> len(outline_corners(wiggly))
    4
    """
    simple = shapely.simplify(polygon, simplify * np.sqrt(polygon.area), preserve_topology=True)
    return sharp_corners(simple, max_angle=max_angle)[0]


@dataclass(frozen=True)
class LineScores:
    """Figures of one centreline (see :func:`score_lines`); distances relative to the scale.

    Attributes
    ----------
    ends : int
        Ends of the network.
    off_corner : int
        Ends whose disc reaches no corner: the gap to every corner exceeds the reach
        tolerance (on a shape without ground truth, the *spurious* ends).
    noise_ends : int or None
        Ends whose disc sticks out of the clean shape by more than the noise tolerance
        (None without a clean shape).
    protrusions_reached : int or None
        Protrusions within the noise tolerance of a noise end.
    corners, corners_reached : int
        Corners, and those whose gap is at most the reach tolerance.
    gap_median : float or None
        Median corner gap over the scale (None without corners).
    length : float
        Total length of the network's distinct segments over the scale.
    """

    ends: int
    off_corner: int
    noise_ends: int | None
    protrusions_reached: int | None
    corners: int
    corners_reached: int
    gap_median: float | None
    length: float


def score_lines(lines, *, polygon, corners, clean=None, protrusions=(), reach=REACH, noise=NOISE):
    """Score a centreline: its ends, the corners their discs reach and the noise they feed.

    Parameters
    ----------
    lines : shapely geometry or None
        The centreline, computed from `polygon`.
    polygon : shapely.Polygon or shapely.MultiPolygon
        The input the centreline was computed from (gives the end discs).
    corners : (C, 2) array_like of float
        True corners, or :func:`outline_corners` of `polygon` without ground truth.
    clean : shapely.Polygon or shapely.MultiPolygon, optional
        The clean shape when `polygon` is a noisy version of it; the scale is then
        ``sqrt(clean.area)``, else ``sqrt(polygon.area)``.
    protrusions : sequence of shapely.Polygon, optional
        The noise glued to `clean`.
    reach, noise : float, optional
        Corner reach and noise tolerances, fractions of the scale.

    Returns
    -------
    LineScores

    Examples
    --------
    >>> from shapely.geometry import LineString, box
    >>> s = score_lines(LineString([(1, 1), (3, 1)]), polygon=box(0, 0, 4, 2),
    ...                 corners=[[0, 0], [4, 2]])
    >>> s.ends, s.off_corner, s.corners_reached, round(s.gap_median, 4)
    (2, 2, 0, 0.1464)
    """
    scale = float(np.sqrt((clean if clean is not None else polygon).area))
    if not scale > 0:
        raise InputError("polygon: has no area")
    k = np.asarray(corners, dtype=float).reshape(-1, 2)
    ends = line_ends(lines)
    radii = disc_radii(polygon, ends)
    gaps, _ = corner_gaps(k, ends, radii)
    if len(k) and len(ends):
        all_gaps = np.maximum(
            np.hypot(*(k[:, None, :] - ends[None, :, :]).transpose(2, 0, 1)) - radii, 0.0
        )
        near = (all_gaps <= reach * scale).any(axis=0)
    else:
        near = np.zeros(len(ends), dtype=bool)
    noise_ends = reached_prot = None
    if clean is not None:
        out = radii + signed_distance(clean, ends) > noise * scale
        noise_ends = int(np.count_nonzero(out))
        reached_prot = 0
        if len(protrusions) and out.any():
            pts = shapely.points(ends[out])
            d = shapely.distance(np.asarray(protrusions, dtype=object)[:, None], pts[None, :])
            reached_prot = int(np.count_nonzero((d <= noise * scale).any(axis=1)))
    length = network_length(lines)
    return LineScores(
        ends=len(ends),
        off_corner=int(np.count_nonzero(~near)),
        noise_ends=noise_ends,
        protrusions_reached=reached_prot,
        corners=len(k),
        corners_reached=int(np.count_nonzero(gaps <= reach * scale)),
        gap_median=float(np.median(gaps) / scale) if len(k) else None,
        length=length / scale,
    )
