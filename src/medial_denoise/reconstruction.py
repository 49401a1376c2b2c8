"""Reconstruction: the union of the kept circles, as a mask and as a polygon.

For two Delaunay triangles that share an edge, the cap of one's circle beyond that edge lies
inside the other's circle. So the union of the kept circles is the union of the kept
triangles plus the circle caps over the *free* edges only: edges of a kept triangle whose
neighbour across is not kept. That costs O(boundary) caps instead of O(area) discs. Edges
next to a flat triangle or a clipped sliver (whose circle is not its circumcircle) are
treated as free on both sides, which adds caps but never misses one.
"""

import numpy as np
import shapely

from ._raster import scanline_fill
from ._validate import check_axis, check_positive, check_selection
from .errors import InputError

__all__ = ["reconstruct_mask", "reconstruct_geometry", "free_edges"]


def _selection(axis, selection):
    check_axis(axis)
    if selection is None:
        return np.ones(axis.n_nodes, dtype=bool)
    return check_selection("selection", selection, axis.n_nodes)


def free_edges(axis, selection):
    """Edges of selected triangles that bound the selection, and those that need a cap.

    Parameters
    ----------
    axis : Axis
    selection : (N,) ndarray of bool
        The selected nodes (triangles).

    Returns
    -------
    node : (E,) ndarray of int
        Node owning each edge.
    edge : (E,) ndarray of int
        Which edge (the one opposite vertex ``edge``) of the node's triangle.
    boundary : (E,) ndarray of bool
        True where the edge is on the boundary of the union of the selected triangles.

    Examples
    --------
    Every triangle of a 20 x 50 pixel rectangle: one free edge per chord of its boundary
    samples, each on the boundary; a lone triangle has three:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> axis = md.build_axis(mask)
    >>> node, edge, boundary = free_edges(axis, np.ones(axis.n_nodes, dtype=bool))
    >>> len(node), len(axis.samples), bool(boundary.all())
    (139, 139, True)
    >>> one = np.zeros(axis.n_nodes, dtype=bool)
    >>> one[axis.roots[0]] = True
    >>> [a.tolist() for a in free_edges(axis, one)]
    [[6, 6, 6], [0, 1, 2], [True, True, True]]
    """
    nodes = np.flatnonzero(selection)
    nb = axis.neighbors[nodes]
    safe = np.maximum(nb, 0)
    across_kept = (nb >= 0) & selection[safe]
    exact = across_kept & ~axis.clipped[safe] & ~axis.clipped[nodes][:, None]
    cap = ~exact
    node = np.repeat(nodes, 3)[cap.ravel()]
    edge = np.tile(np.arange(3), len(nodes))[cap.ravel()]
    return node, edge, ~across_kept.ravel()[cap.ravel()]


def _edge_points(axis, node, edge):
    tri = axis.triangles[node]
    rows = np.arange(len(node))
    a = axis.samples[tri[rows, (edge + 1) % 3]]
    b = axis.samples[tri[rows, (edge + 2) % 3]]
    c = axis.samples[tri[rows, edge]]
    return a, b, c


def _outward(a, b, c):
    """Unit normal of chord ``ab`` pointing away from the triangle's third vertex ``c``."""
    d = b - a
    n = np.column_stack([d[:, 1], -d[:, 0]])
    n /= np.maximum(np.hypot(n[:, 0], n[:, 1]), 1e-300)[:, None]
    flip = ((c - a) * n).sum(1) > 0
    n[flip] *= -1
    return n


def reconstruct_mask(axis, selection=None, *, image_shape=None):
    """Rasterise the union of the selected circles.

    A pixel is set exactly when its centre ``(col, row)`` lies in a selected circle (closed
    disc). Objects that could not be triangulated are drawn as they were.

    Parameters
    ----------
    axis : Axis
    selection : (N,) array_like of bool, optional
        Nodes whose circles are drawn; default all.
    image_shape : tuple of int, optional
        ``(H, W)``; default the shape of the mask the axis was built from.

    Returns
    -------
    (H, W) ndarray of bool

    Examples
    --------
    All the circles of a 20 x 50 rectangle give back its 1000 pixels; the pruned axis loses
    a few at the corners.

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> axis = md.build_axis(mask)
    >>> full = md.reconstruct_mask(axis)
    >>> full.shape, full.dtype, int(full.sum()), bool((full == mask).all())
    ((40, 60), dtype('bool'), 1000, True)
    >>> int(md.reconstruct_mask(axis, md.prune(axis, threshold=0.01)).sum())
    988
    """
    sel = _selection(axis, selection)
    shape = image_shape or axis.boundary.image_shape
    if shape is None:
        raise InputError("image_shape is required for an axis built from a geometry")
    return _mask(axis, sel, shape)


def _mask(axis, sel, shape):
    """Kernel of :func:`reconstruct_mask` for a checked selection and shape ``(H, W)``."""
    H, W = (int(s) for s in shape)
    marker = np.zeros((H, W), dtype=bool)
    node, edge, bnd = free_edges(axis, sel)
    a, b, c = _edge_points(axis, node, edge)
    scanline_fill(marker, a[bnd], b[bnd])
    _draw_caps(marker, axis.centers[node], axis.radii[node], a, b, c)
    _draw_unprocessed(marker, axis)
    return marker


# Pixels of cap boxes tested at once by _draw_caps (about 40 bytes of temporaries each).
_CAP_PIXELS = 1 << 21


def _draw_caps(out, centers, radii, a, b, c):
    """Set the pixels of each circle that lie in the bounding box of its cap beyond ``ab``."""
    H, W = out.shape
    n = _outward(a, b, c)
    beyond = ((centers - a) * n).sum(1)  # > 0: the centre lies beyond the chord (major cap)
    sag = radii + beyond
    lo = np.minimum(np.minimum(a, b), np.minimum(a + sag[:, None] * n, b + sag[:, None] * n))
    hi = np.maximum(np.maximum(a, b), np.maximum(a + sag[:, None] * n, b + sag[:, None] * n))
    major = beyond > 0
    lo[major] = centers[major] - radii[major, None]
    hi[major] = centers[major] + radii[major, None]
    c0 = np.clip(np.ceil(lo[:, 0]), 0, W).astype(np.int64)
    c1 = np.clip(np.floor(hi[:, 0]) + 1, 0, W).astype(np.int64)
    r0 = np.clip(np.ceil(lo[:, 1]), 0, H).astype(np.int64)
    r1 = np.clip(np.floor(hi[:, 1]) + 1, 0, H).astype(np.int64)
    nw = np.maximum(c1 - c0, 0)
    nh = np.maximum(r1 - r0, 0)
    count = nw * nh
    # The pixels of all boxes at once cost about 40 bytes each: draw the caps in groups of
    # about _CAP_PIXELS pixels, so the temporaries stay bounded whatever the caps' sizes.
    ends = np.cumsum(count)
    cuts = np.searchsorted(ends, np.arange(_CAP_PIXELS, ends[-1] if len(ends) else 0, _CAP_PIXELS))
    for lo_i, hi_i in zip(np.r_[0, cuts], np.r_[cuts, len(count)], strict=True):
        sl = slice(int(lo_i), int(hi_i))
        _draw_cap_pixels(out, centers[sl], radii[sl], r0[sl], c0[sl], nw[sl], count[sl])


def _draw_cap_pixels(out, centers, radii, r0, c0, nw, count):
    """Set the pixels of the boxes ``(r0, c0, nw, count / nw)`` that lie in their circles."""
    if not count.sum():
        return
    k = np.repeat(np.arange(len(radii)), count)
    local = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    rows = r0[k] + local // nw[k]
    cols = c0[k] + local % nw[k]
    d2 = (cols - centers[k, 0]) ** 2 + (rows - centers[k, 1]) ** 2
    hit = d2 <= radii[k] ** 2 * (1 + 1e-12)
    out[rows[hit], cols[hit]] = True


def _draw_unprocessed(out, axis):
    from skimage.draw import polygon as draw_polygon

    bnd = axis.boundary
    for k in axis.unprocessed:
        px = bnd.pixels[k] if bnd.pixels is not None else None
        if px is not None:
            out[px[0], px[1]] = True
        else:
            ring = np.asarray(bnd.polygons[k].exterior.coords)
            rr, cc = draw_polygon(ring[:, 1], ring[:, 0], shape=out.shape)
            out[rr, cc] = True


def _chord_ends(centers, radii, a, b, clipped):
    """The ends of the chord of each cap beyond ``ab``: ``a`` and ``b``, moved for clipped circles.

    A clipped sliver's circle (the diameter circle of its longest edge) holds the obtuse
    vertex inside: there the chord runs on along the line past that vertex to the circle.
    Returns the ends and whether each was moved off ``a`` (resp. ``b``). Only clipped circles
    are solved for: elsewhere ``a`` and ``b`` lie on the circle, and an end recomputed a
    rounding error off them (far from the origin, about 1e-8 at coordinates of 1e8) is the
    very gap that left caps apart from their triangles, or crossing them.
    """
    p, q = a.copy(), b.copy()
    moved_a = np.zeros(len(a), dtype=bool)
    moved_b = np.zeros(len(a), dtype=bool)
    k = np.flatnonzero(clipped)
    if len(k):
        d = b[k] - a[k]
        f = a[k] - centers[k]
        A = np.maximum((d * d).sum(1), 1e-300)
        B = 2 * (f * d).sum(1)
        C = (f * f).sum(1) - radii[k] ** 2
        root = np.sqrt(np.maximum(B * B - 4 * A * C, 0.0))
        t1 = (-B - root) / (2 * A)
        t2 = (-B + root) / (2 * A)
        # an end inside the circle by more than rounding moves out to it
        moved_a[k] = t1 < -1e-6
        moved_b[k] = t2 > 1 + 1e-6
        p[k[moved_a[k]]] = (a[k] + t1[:, None] * d)[moved_a[k]]
        q[k[moved_b[k]]] = (a[k] + t2[:, None] * d)[moved_b[k]]
    return p, q, moved_a, moved_b


def _cap_polygons(centers, radii, a, b, n, tolerance, clipped):
    """Polygons of the caps beyond chords ``ab`` (outward normals `n`), within tolerance.

    Each ring runs along the arc from ``a`` to ``b`` and back along the chord through ``b``
    and ``a`` exactly, so that a cap shares its chord with its triangle vertex for vertex:
    arcs ending at recomputed points, a rounding error away from the triangle's, left caps
    that touched the union only at a point (a 20 x 50 rectangle's outline came out as four
    polygons).
    """
    p, q, a_inside, b_inside = _chord_ends(centers, radii, a, b, clipped)
    pa = np.arctan2(p[:, 1] - centers[:, 1], p[:, 0] - centers[:, 0])
    pb = np.arctan2(q[:, 1] - centers[:, 1], q[:, 0] - centers[:, 0])
    pn = np.arctan2(n[:, 1], n[:, 0])
    span = np.mod(pb - pa, 2 * np.pi)
    through = np.mod(pn - pa, 2 * np.pi) <= span
    span = np.where(through, span, span - 2 * np.pi)
    step = 2 * np.arccos(np.clip(1 - tolerance / np.maximum(radii, 1e-300), -1, 1))
    step = np.clip(step, 1e-3, np.pi / 2)
    m = np.maximum(2, np.ceil(np.abs(span) / step)).astype(np.int64)
    # per cap: the arc's m + 1 points, then b and a where the arc does not end on them
    count = m + 1 + b_inside + a_inside
    k = np.repeat(np.arange(len(radii)), count)
    j = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    ang = pa[k] + span[k] * j / m[k]
    pts = centers[k] + radii[k, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    first = np.cumsum(count) - count
    pts[first] = p
    pts[first + m] = q
    rows_b = (first + m + 1)[b_inside]
    pts[rows_b] = b[b_inside]
    rows_a = (first + m + 1 + b_inside)[a_inside]
    pts[rows_a] = a[a_inside]
    rings = shapely.linearrings(pts, indices=k)
    return shapely.polygons(rings)


def _triangle_union(triangles):
    """The union of the kept triangles: a coverage union, or an overlay when that fails.

    Adjacent Delaunay triangles share their vertices exactly, so the fast coverage union
    normally applies. Far from the origin (projected data in feet or metres, ~1e6) rounding
    can leave nearly flat triangles inverted or overlapping by a hair, which the coverage
    union refuses ("incorrectly noded" / "overlapping inputs"); the full overlay of
    :func:`_robust_union` handles them.
    """
    try:
        region = shapely.coverage_union_all(triangles)
    except shapely.errors.GEOSException:
        return _robust_union(triangles)
    if not region.is_valid:
        region = shapely.make_valid(region)
    return region


def _robust_union(geoms):
    """``shapely.union_all``, retried on a snapping grid if the exact overlay fails.

    The grid is ``2**-40`` of the largest coordinate magnitude, rounded up to a power of two:
    about a thousand times the rounding error of the coordinates, far below any sample
    spacing, in any unit (a floor of ``2**-40`` snapped a shape 1e-10 wide to about a
    hundred cells).
    """
    geoms = np.asarray(geoms, dtype=object)
    try:
        return shapely.union_all(geoms)
    except shapely.errors.GEOSException:
        pass
    coords = shapely.get_coordinates(geoms)
    scale = float(np.abs(coords).max()) if len(coords) else 1.0
    grid = 2.0 ** np.ceil(np.log2(max(scale, np.finfo(float).tiny) * 2.0**-40))
    return shapely.union_all(
        shapely.make_valid(shapely.set_precision(geoms, grid)), grid_size=grid
    )


def reconstruct_geometry(axis, selection=None, *, tolerance=None):
    """The union of the selected circles (and of objects kept as they are) as a polygon.

    Parameters
    ----------
    axis : Axis
    selection : (N,) array_like of bool, optional
        Nodes whose circles are included; default all.
    tolerance : float, optional
        Largest distance from a circle to its polygon (polygons are inscribed); default a
        tenth of each object's sample spacing. Caps thinner than it are left out.

    Returns
    -------
    shapely.MultiPolygon

    Examples
    --------
    The circles of a 20 x 50 pixel rectangle, in pixel coordinates ``(col, row)``: the
    pixels' outline within a pixel's area.

    >>> import numpy as np, shapely
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> axis = md.build_axis(mask)
    >>> shape = md.reconstruct_geometry(axis)
    >>> shape.geom_type, shape.is_valid, round(shape.area)
    ('MultiPolygon', True, 1000)
    >>> round(shape.symmetric_difference(shapely.box(4.5, 9.5, 54.5, 29.5)).area, 1)
    0.8
    >>> round(md.reconstruct_geometry(axis, md.prune(axis, threshold=0.01)).area)
    983
    """
    sel = _selection(axis, selection)
    if tolerance is not None:
        tolerance = check_positive("tolerance", tolerance)
    return _geometry(axis, sel, tolerance)


def _geometry(axis, sel, tolerance):
    """Kernel of :func:`reconstruct_geometry` for a checked selection and tolerance."""
    nodes = np.flatnonzero(sel)
    parts = []
    if len(nodes):
        P = axis.samples[axis.triangles[nodes]]
        parts.append(_triangle_union(shapely.polygons(np.concatenate([P, P[:, :1]], axis=1))))
        node, edge, _ = free_edges(axis, sel)
        a, b, c = _edge_points(axis, node, edge)
        tol = (
            tolerance
            if tolerance is not None
            else 0.1 * axis.boundary.spacings[axis.objects[node]]
        )
        tol = np.broadcast_to(tol, node.shape)
        n = _outward(a, b, c)
        sag = axis.radii[node] + ((axis.centers[node] - a) * n).sum(1)
        big = sag > tol
        if big.any():
            parts.extend(
                _cap_polygons(
                    axis.centers[node[big]],
                    axis.radii[node[big]],
                    a[big],
                    b[big],
                    n[big],
                    tol[big],
                    axis.clipped[node[big]],
                )
            )
    parts.extend(axis.boundary.polygons[k] for k in axis.unprocessed)
    geom = _robust_union(parts) if parts else shapely.MultiPolygon()
    if not geom.is_valid:
        geom = shapely.make_valid(geom)
    polys = [
        g
        for g in getattr(geom, "geoms", [geom])
        if isinstance(g, shapely.Polygon) and not g.is_empty
    ]
    # Caps thinner than the tolerance are left out, so where two chords meet at a flat or
    # clipped triangle a sliver of a hole can open, far smaller than the tolerance squared:
    # not a hole of the circle union within the tolerance. Close those.
    # A real hole, however small, lies inside one of the input's hole loops; those are kept.
    spacings = axis.boundary.spacings
    tol = tolerance if tolerance is not None else 0.1 * float(np.min(spacings, initial=np.inf))
    holes = _HoleLoops(axis.boundary)
    return shapely.MultiPolygon([_close_pinholes(p, tol**2, holes) for p in polys])


class _HoleLoops:
    """The polygons of the boundary's hole loops, made on first use."""

    def __init__(self, boundary):
        self._boundary, self._tree = boundary, None

    def contains(self, points):
        """Which of `points` lie inside a hole loop."""
        if self._tree is None:
            rings = [r for obj in self._boundary.loops for r in obj[1:] if len(r) >= 3]
            self._tree = shapely.STRtree([shapely.Polygon(r) for r in rings])
        hit = self._tree.query(points, predicate="within")
        inside = np.zeros(len(points), dtype=bool)
        inside[hit[0]] = True
        return inside


def _close_pinholes(poly, min_area, holes):
    """`poly` without the interior rings below `min_area` that lie in no hole loop."""
    if not poly.interiors:
        return poly
    rings = shapely.polygons(list(poly.interiors))
    keep = shapely.area(rings) >= min_area
    if not keep.all():
        small = np.flatnonzero(~keep)
        keep[small] = holes.contains(shapely.point_on_surface(rings[small]))
    if keep.all():
        return poly
    return shapely.Polygon(
        poly.exterior, [r for r, k in zip(poly.interiors, keep, strict=True) if k]
    )
