"""Boundary sampling: from a mask, a geometry or explicit loops to evenly spaced samples.

An *object* is one connected piece of the input: one connected component of a mask, or one
polygon of a (multi)polygon. Each object has *loops*: closed rings of points, the outer loop
first and then one loop per hole. Loops are stored without a repeated closing point, outer
loops with positive signed area in ``(x, y)`` and holes with negative signed area.

Coordinates are ``(x, y)``. For a mask, ``x`` is the column and ``y`` the row, pixel centres
at integers, so the sub-pixel contour of a single pixel at row 3, column 5 runs through
``(5 +- 0.5, 3)`` and ``(5, 3 +- 0.5)``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import shapely

from ._arrays import freeze_arrays
from ._contours import mask_contours
from ._validate import check_choice, check_points, check_positive
from .errors import (
    EmptyInputError,
    GeometryError,
    GeometryRepairWarning,
    InputError,
    InputTypeError,
)

__all__ = ["Boundary", "GeometryRepairWarning", "sample_boundary", "resample_loop"]

#: Default spacing for geometries, as a fraction of ``sqrt(object area)``.
GEOMETRY_SPACING_FRACTION = 0.01


@dataclass(frozen=True, eq=False)
class Boundary:
    """Sampled boundary loops of the objects of one input.

    Attributes
    ----------
    loops : tuple of tuple of (M, 2) ndarray of float
        Per object, its sampled loops ``(x, y)``: outer loop first, then holes.
    spacings : (K,) ndarray of float
        Sample spacing used for each object.
    polygons : tuple of shapely.Polygon
        Per object, the polygon of its *unsampled* boundary (the input's own geometry, or the
        sub-pixel contour of a mask): what an object kept as it is looks like.
    image_shape : tuple of int or None
        ``(H, W)`` for mask input, else None.
    kind : {'mask', 'geometry'}
        What the boundary was made from.
    pixels : tuple of (2, P) ndarray of int or None
        For mask input, the ``(rows, cols)`` of each object's pixels is kept only for objects
        too small to sample (others hold None); None for geometry input.
    removed : medial_denoise.specks.Removed or None
        What :func:`medial_denoise.specks.remove_specks` took out (specks and filled holes),
        or None if it was not applied.
    """

    loops: tuple
    spacings: np.ndarray
    polygons: tuple
    image_shape: tuple | None
    kind: str
    pixels: tuple | None = None
    removed: object = None

    def __post_init__(self):
        freeze_arrays(self)
        for obj in self.loops:
            for ring in obj:
                ring.flags.writeable = False

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.__post_init__()

    @property
    def n_objects(self):
        """int: Number of objects."""
        return len(self.loops)


def _signed_area(ring):
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _orient(ring, positive):
    return ring if (_signed_area(ring) > 0) == positive else ring[::-1].copy()


def _open_ring(ring):
    """Drop the closing point and consecutive duplicates of a ring."""
    ring = np.asarray(ring, dtype=np.float64)
    keep = np.any(ring != np.roll(ring, 1, axis=0), axis=1)
    if not keep.any():
        return ring[:1]
    return ring[keep]


def resample_loop(ring, spacing, *, keep_vertices=False):
    """Sample a closed loop at an even spacing along its length.

    Parameters
    ----------
    ring : (M, 2) array_like of float
        The loop, without (or with) a repeated closing point.
    spacing : float
        Target distance between consecutive samples, > 0.
    keep_vertices : bool, optional
        If True every vertex is kept and each edge is split into equal parts no longer than
        `spacing` (for polygons, whose vertices are corners). If False (default) the loop is
        sampled at ``n = max(3, round(length / spacing))`` points evenly spaced in arc length,
        starting at the first vertex (for pixel contours, whose vertices are artefacts).

    Returns
    -------
    (n, 2) ndarray of float

    Examples
    --------
    >>> square = [(0, 0), (4, 0), (4, 4), (0, 4)]
    >>> resample_loop(square, 1.0).shape
    (16, 2)
    """
    ring = _open_ring(ring)
    nxt = np.roll(ring, -1, axis=0)
    seg = nxt - ring
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    if keep_vertices:
        parts = np.maximum(1, np.ceil(lengths / spacing - 1e-9)).astype(np.int64)
        start = np.repeat(np.arange(len(ring)), parts)
        offset = np.arange(parts.sum()) - np.repeat(np.cumsum(parts) - parts, parts)
        t = offset / np.repeat(parts, parts)
        return ring[start] + seg[start] * t[:, None]
    total = float(lengths.sum())
    n = max(3, int(round(total / spacing)))
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    s = np.arange(n) * (total / n)
    i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(ring) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(lengths[i] > 0, (s - cum[i]) / lengths[i], 0.0)
    return ring[i] + seg[i] * t[:, None]


def sample_boundary(shape, *, spacing=None, connectivity=2):
    """Extract and sample the boundary loops of every object of `shape`.

    Parameters
    ----------
    shape : (H, W) array_like, shapely.Polygon, shapely.MultiPolygon, Boundary or sequence
        A mask (any dtype, non-zero is object), a polygonal geometry, a Boundary (returned
        unchanged), or a sequence of loops, each an (M, 2) array of ``(x, y)`` points; loops
        nested inside an odd number of others are holes.
    spacing : float, optional
        Sample spacing in input units. Default: 1 pixel for masks; for geometries
        ``sqrt(area) / 100`` of each object (so that lon/lat and projected data both work).
    connectivity : {1, 2}, optional
        For masks: 2 (default) joins pixels that touch diagonally into one object, as
        ``skimage.measure.label`` does by default; 1 joins only pixels sharing an edge (holes
        then follow the opposite rule).

    Returns
    -------
    Boundary

    Raises
    ------
    EmptyInputError
        If the input holds no object.
    InputError, InputTypeError, GeometryError
        If the input cannot be read as a mask or a geometry.

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((5, 5), dtype=bool)
    >>> mask[1:4, 1:4] = True
    >>> b = sample_boundary(mask)
    >>> b.n_objects, b.loops[0][0].shape
    (1, (11, 2))
    """
    if isinstance(shape, Boundary):
        return shape
    if spacing is not None:
        spacing = check_positive("spacing", spacing)
    check_choice("connectivity", connectivity, (1, 2))
    if isinstance(shape, shapely.Geometry):
        return _from_geometry(shape, spacing)
    if isinstance(shape, np.ndarray) or _looks_like_image(shape):
        return _from_mask(np.asarray(shape), spacing, connectivity)
    if isinstance(shape, (list, tuple)):
        return _from_geometry(_nest_loops(shape), spacing)
    raise InputTypeError(
        f"shape must be a 2D mask array, a shapely Polygon/MultiPolygon or a sequence of "
        f"(M, 2) loops, got {type(shape).__name__}"
    )


def _looks_like_image(obj):
    return hasattr(obj, "__array__") and not isinstance(obj, (list, tuple))


def _from_mask(mask, spacing, connectivity):
    if mask.ndim != 2:
        raise InputError(f"mask must be 2D, got an array of shape {mask.shape}")
    if mask.dtype.kind not in "biuf":
        raise InputTypeError(f"mask must be numeric or boolean, got dtype {mask.dtype}")
    if mask.dtype.kind == "f" and not np.isfinite(mask).all():
        raise InputError("mask has NaN or infinite values")
    if not mask.any():
        raise EmptyInputError(f"mask of shape {mask.shape} has no object (no non-zero pixel)")
    h = 1.0 if spacing is None else spacing
    # Marching squares over the zero-padded mask, in tiles: outer loops have positive signed
    # area in (x, y) = (col, row), holes negative.
    rings = mask_contours(mask, connectivity=connectivity)
    areas = np.array([_signed_area(r) for r in rings])
    outer = np.flatnonzero(areas > 0)
    holes = np.flatnonzero(areas < 0)
    owner = _hole_owners(rings, outer, holes, areas)
    by_owner = np.argsort(owner, kind="stable")
    cuts = np.searchsorted(owner[by_owner], np.arange(len(outer) + 1))
    loops, polys, pixels = [], [], []
    for j, i in enumerate(outer):
        raw = [rings[i]] + [rings[k] for k in holes[by_owner[cuts[j] : cuts[j + 1]]]]
        polys.append(shapely.Polygon(raw[0], raw[1:]))
        loops.append(tuple(_orient(resample_loop(r, h), q == 0) for q, r in enumerate(raw)))
        if len(raw[0]) <= 4:  # a lone pixel: keep it in case it cannot be triangulated
            centre = np.rint(raw[0].mean(axis=0)).astype(np.int64)
            pixels.append(centre[::-1].reshape(2, 1))
        else:
            pixels.append(None)
    n = len(outer)
    return Boundary(
        loops=tuple(loops),
        spacings=np.full(n, h),
        polygons=tuple(polys),
        image_shape=tuple(int(s) for s in mask.shape),
        kind="mask",
        pixels=tuple(pixels),
    )


def _has_three_distinct(pts):
    """Whether `pts` holds at least three distinct points, in O(n)."""
    rest = pts[np.any(pts != pts[0], axis=1)]
    return len(rest) > 0 and bool(np.any(rest != rest[0], axis=1).any())


def _hole_owners(rings, outer, holes, areas):
    """For each hole, the index (into `outer`) of the smallest outer loop around it."""
    if len(holes) == 0:
        return np.zeros(0, dtype=np.int64)
    polys = np.array([shapely.Polygon(rings[i]) for i in outer], dtype=object)
    tree = shapely.STRtree(polys)
    probe = shapely.points(np.array([rings[k][0] for k in holes]))
    hole_idx, outer_idx = tree.query(probe, predicate="within")
    order = np.lexsort((outer_idx, areas[outer[outer_idx]], hole_idx))
    hole_idx, outer_idx = hole_idx[order], outer_idx[order]
    first = np.concatenate([[True], hole_idx[1:] != hole_idx[:-1]])
    owner = np.full(len(holes), -1, dtype=np.int64)
    owner[hole_idx[first]] = outer_idx[first]
    return owner


def _polygon_parts(geom):
    if isinstance(geom, shapely.Polygon):
        return [geom]
    if isinstance(geom, shapely.MultiPolygon):
        return list(geom.geoms)
    if isinstance(geom, shapely.GeometryCollection):
        return [p for g in geom.geoms for p in _polygon_parts(g)]
    return []


def _from_geometry(geom, spacing):
    if not isinstance(geom, (shapely.Polygon, shapely.MultiPolygon)):
        raise InputTypeError(f"geometry must be a Polygon or MultiPolygon, got {geom.geom_type}")
    if geom.is_empty:
        raise EmptyInputError(f"geometry is empty ({geom.geom_type} EMPTY)")
    coords = shapely.get_coordinates(geom)
    if not np.isfinite(coords).all():
        raise InputError("geometry has a NaN or infinite coordinate")
    for p in _polygon_parts(geom):
        if not _has_three_distinct(np.asarray(p.exterior.coords)):
            raise GeometryError(f"polygon has fewer than three distinct points: {p.wkt[:80]}")
    if not geom.is_valid:
        reason = shapely.is_valid_reason(geom)
        repaired = shapely.make_valid(geom)
        parts = [p for p in _polygon_parts(repaired) if p.area > 0]
        if not parts:
            raise GeometryError(f"invalid geometry ({reason}) has no area after repair")
        warnings.warn(
            f"invalid geometry ({reason}) was repaired with shapely.make_valid",
            GeometryRepairWarning,
            stacklevel=4,
        )
        geom = shapely.MultiPolygon(parts)
    parts = [p for p in _polygon_parts(geom) if p.area > 0]
    if not parts:
        raise GeometryError("geometry has no area")
    loops, spacings, polys = [], [], []
    for p in parts:
        h = spacing if spacing is not None else GEOMETRY_SPACING_FRACTION * np.sqrt(p.area)
        rings = [np.asarray(p.exterior.coords)] + [np.asarray(r.coords) for r in p.interiors]
        sampled = tuple(
            _orient(resample_loop(r, h, keep_vertices=True), j == 0) for j, r in enumerate(rings)
        )
        loops.append(sampled)
        spacings.append(h)
        polys.append(p)
    return Boundary(
        loops=tuple(loops),
        spacings=np.asarray(spacings, dtype=np.float64),
        polygons=tuple(polys),
        image_shape=None,
        kind="geometry",
    )


def _nest_loops(loops):
    """Assemble loops into a MultiPolygon: a loop inside an odd number of others is a hole."""
    if len(loops) == 0:
        raise EmptyInputError("no loop given")
    rings = []
    for i, loop in enumerate(loops):
        pts = _open_ring(check_points(f"loops[{i}]", loop))
        if not _has_three_distinct(pts):
            raise GeometryError(f"loops[{i}] has fewer than three distinct points")
        rings.append(pts)
    polys = [shapely.Polygon(r) for r in rings]
    order = np.argsort([-abs(p.area) for p in polys], kind="stable")
    depth, parent = {}, {}
    for rank, i in enumerate(order):
        pt = shapely.Point(rings[i][0])
        enclosing = [j for j in order[:rank] if polys[j].contains(pt)]
        # The innermost enclosing loop is the smallest, i.e. the last in area order.
        parent[i] = enclosing[-1] if enclosing else None
        depth[i] = 0 if parent[i] is None else depth[parent[i]] + 1
    out = []
    for i in order:
        if depth[i] % 2 == 0:
            holes = [rings[j] for j in order if parent[j] == i]
            out.append(shapely.Polygon(rings[i], holes))
    return shapely.MultiPolygon(out) if len(out) > 1 else out[0]
