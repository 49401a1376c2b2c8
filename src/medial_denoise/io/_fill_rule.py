"""The region a set of closed rings fills under an SVG fill rule, as a shapely geometry.

A *ring* is a closed polyline, an ``(N, 2)`` array of points (the closing edge from the last
point back to the first is implied). A point is inside the filled region when its *winding
number* (the signed count of turns the rings make around it) is non-zero (fill rule
``'nonzero'``) or odd (``'evenodd'``, the parity of the number of rings around it). Rings may
cross themselves and each other: the rings are noded into an arrangement of faces, each
face is classified by the winding number at one of its interior points, and the filled faces
are merged.
"""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError, InputError

__all__ = ["FILL_RULES", "MAX_CROSSINGS", "MAX_WINDING_WORK", "fill_region", "winding_numbers"]

#: The fill rules of SVG.
FILL_RULES = ("nonzero", "evenodd")
#: Default cap on the crossings between the rings' edges: a star of n points crossing
#: itself n**2 / 4 times has as many faces, and noding them costs seconds from n ~ 500.
MAX_CROSSINGS = 10_000
#: Cap on (faces x edges of self-crossing rings) in the winding-number computation.
MAX_WINDING_WORK = 2 * 10**8


def winding_numbers(ring, points):
    """Winding number of a closed ring around each point (points on the ring: undefined).

    Parameters
    ----------
    ring : (N, 2) ndarray of float
        The ring; the closing edge is implied.
    points : (M, 2) ndarray of float
        Query points.

    Returns
    -------
    (M,) ndarray of int
        Positive for counter-clockwise turns (in a y-up frame).

    Examples
    --------
    >>> square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    >>> winding_numbers(square, np.array([[1, 1], [3, 1]])).tolist()
    [1, 0]
    >>> winding_numbers(square[::-1], np.array([[1, 1]])).tolist()
    [-1]
    """
    a = np.asarray(ring, dtype=float)
    b = np.roll(a, -1, axis=0)
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.zeros(len(points), dtype=np.int64)
    # Chunks keep the (edges x points) temporaries small.
    step = max(1, 2**22 // max(len(a), 1))
    for lo in range(0, len(points), step):
        px = points[lo : lo + step, 0][None, :]
        py = points[lo : lo + step, 1][None, :]
        ax, ay, bx, by = a[:, :1], a[:, 1:], b[:, :1], b[:, 1:]
        side = (bx - ax) * (py - ay) - (px - ax) * (by - ay)
        up = (ay <= py) & (by > py) & (side > 0)
        down = (ay > py) & (by <= py) & (side < 0)
        out[lo : lo + step] = up.sum(axis=0) - down.sum(axis=0)
    return out


def _count_crossings(rings, cap):
    """Crossings between non-adjacent edges of `rings` (stopping once above `cap`)."""
    import shapely

    starts = np.vstack(rings)
    ends = np.vstack([np.roll(r, -1, axis=0) for r in rings])
    sizes = np.array([len(r) for r in rings])
    ring_of = np.repeat(np.arange(len(rings)), sizes)
    position = np.concatenate([np.arange(n) for n in sizes])
    segments = shapely.linestrings(np.stack([starts, ends], axis=1))
    tree = shapely.STRtree(segments)
    total, step = 0, 256
    for lo in range(0, len(segments), step):
        i, j = tree.query(segments[lo : lo + step], predicate="intersects")
        i = i + lo
        later = i < j
        i, j = i[later], j[later]
        same = ring_of[i] == ring_of[j]
        gap = np.abs(position[i] - position[j])
        adjacent = same & ((gap == 1) | (gap == sizes[ring_of[i]] - 1))
        total += int((~adjacent).sum())
        if total > cap:
            break
    return total


def fill_region(rings, fill_rule="nonzero", *, max_crossings=MAX_CROSSINGS):
    """Return the region that `rings` fill under `fill_rule`.

    Parameters
    ----------
    rings : sequence of (N, 2) ndarray of float
        Closed rings (the closing edge is implied); rings of fewer than 3 points are
        ignored.
    fill_rule : {'nonzero', 'evenodd'}, optional
        The SVG fill rule.
    max_crossings : int, optional
        Refuse rings whose edges cross (or touch) each other more often than this: the
        arrangement of a many-pointed star has quadratically many faces.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        Valid; empty when the rings enclose no area. Holes are where the rule says
        "outside" within the outer rings.

    Raises
    ------
    InputError
        When `fill_rule` is not one of the choices.
    GeometryError
        When the rings cross more than `max_crossings` times, or the winding numbers of a
        self-crossing ring would need more than ``MAX_WINDING_WORK`` steps.

    Examples
    --------
    Two nested squares drawn the same way round: a hole under ``evenodd`` only.

    >>> outer = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    >>> inner = outer / 2 + 1
    >>> fill_region([outer, inner], "evenodd").area, fill_region([outer, inner]).area
    (12.0, 16.0)
    >>> fill_region([outer, inner[::-1]]).area  # drawn the other way round: a hole
    12.0
    """
    import shapely

    if fill_rule not in FILL_RULES:
        raise InputError(
            f"fill_rule must be one of {', '.join(map(repr, FILL_RULES))}, got {fill_rule!r}"
        )
    rings = [np.asarray(r, dtype=float) for r in rings if len(r) >= 3]
    if not rings:
        return shapely.Polygon()
    if len(rings) == 1:
        polygon = shapely.Polygon(rings[0])
        if polygon.is_valid:  # a simple ring: both rules fill its inside
            return polygon
    sizes = np.array([len(r) for r in rings])
    crossings = _count_crossings(rings, max_crossings)
    if crossings > max_crossings:
        raise GeometryError(
            f"its outlines cross themselves or each other more than {max_crossings} times "
            "(too complex to fill)"
        )
    lines = shapely.linearrings(np.vstack(rings), indices=np.repeat(np.arange(len(rings)), sizes))
    noded = shapely.union_all(lines)
    faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    faces = faces[shapely.area(faces) > 0]
    if len(faces) == 0:
        return shapely.Polygon()
    probes = shapely.get_coordinates(shapely.point_on_surface(faces))
    winding = np.zeros(len(faces), dtype=np.int64)
    simple = shapely.is_simple(lines)
    work = len(faces) * int(sizes[~simple].sum())
    if work > MAX_WINDING_WORK:
        raise GeometryError(
            f"its self-crossing outlines make {len(faces)} faces on {int(sizes[~simple].sum())} "
            "edges (too complex to fill)"
        )
    for ring, line, is_simple in zip(rings, lines, simple, strict=True):
        if is_simple:
            polygon = shapely.Polygon(ring)
            shapely.prepare(polygon)
            inside = shapely.contains_xy(polygon, probes[:, 0], probes[:, 1])
            sign = 1 if shapely.is_ccw(line) else -1
            winding += sign * inside.astype(np.int64)
        else:
            winding += winding_numbers(ring, probes)
    keep = winding != 0 if fill_rule == "nonzero" else (winding % 2) == 1
    if not keep.any():
        return shapely.Polygon()
    return shapely.union_all(faces[keep])
