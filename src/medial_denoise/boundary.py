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
from collections import Counter
from dataclasses import dataclass

import numpy as np
import shapely

from ._arrays import freeze_arrays, read_only
from ._contours import contour_loops
from ._validate import check_choice, check_points, check_positive
from .errors import (
    DroppedPartsWarning,
    EmptyInputError,
    GeometryError,
    GeometryRepairWarning,
    InputError,
    InputTypeError,
    SampleLimitError,
)

__all__ = [
    "Boundary",
    "DEFAULT_MAX_SAMPLES",
    "DroppedPartsWarning",
    "GeometryRepairWarning",
    "polygonal_parts",
    "sample_boundary",
    "resample_loop",
]

#: Default spacing for geometries, as a fraction of ``sqrt(object area)``.
GEOMETRY_SPACING_FRACTION = 0.01

#: The default geometry spacing is at least ``perimeter / GEOMETRY_MAX_SPLITS`` of each object,
#: so no object gets more than this many samples (besides its own vertices) by default, however
#: thin it is (the ``sqrt(area)`` of a sliver is near zero).
GEOMETRY_MAX_SPLITS = 100_000

#: Largest coordinate magnitude of a geometry: circumcentres use cubes of coordinates,
#: which overflow float64 beyond about 1e102.
MAX_COORDINATE = 1e100

#: A part of a multi-part geometry whose mean width ``2 * area / perimeter`` is below this
#: fraction of ``sqrt(area)`` of the largest part is a sliver (what ``make_valid`` leaves of a
#: self-overlapping outline) and is dropped as noise.
SLIVER_WIDTH_FRACTION = 1e-6

#: Default cap on the number of boundary samples of a geometry input (`max_samples`). Measured
#: peak resident memory on Lake Huron (Natural Earth 1:50m): ``denoise`` plus
#: ``result.geometry`` 180 MB at 100k samples, 446 MB at 400k (about 0.9 kB per sample); the
#: command line with its default formats 313 MB and 1.0 GB (2.3 kB), so 2 million is about
#: 2 GB in Python and 5 GB on the command line.
DEFAULT_MAX_SAMPLES = 2_000_000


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

    Examples
    --------
    A 100 x 20 strip with a 20 x 10 hole: one object, an outer loop then a hole.

    >>> import shapely
    >>> import medial_denoise as md
    >>> strip = shapely.box(0, 0, 100, 20).difference(shapely.box(40, 5, 60, 15))
    >>> boundary = md.sample_boundary(strip)
    >>> boundary.kind, boundary.n_objects, boundary.image_shape
    ('geometry', 1, None)
    >>> [loop.shape for loop in boundary.loops[0]], round(float(boundary.spacings[0]), 3)
    ([(568, 2), (144, 2)], 0.424)
    >>> boundary.polygons[0].area
    1800.0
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
        # as freeze_arrays does: views are copied; an object's rings that are already
        # read-only (every Boundary's, e.g. when a split shares them) are kept as they are
        loops = tuple(
            obj
            if not any(ring.flags.writeable for ring in obj)
            else tuple(read_only(ring, copy=False) for ring in obj)
            for obj in self.loops
        )
        object.__setattr__(self, "loops", loops)
        if self.pixels is not None:  # what an unprocessed object's mask is drawn from
            pixels = tuple(None if p is None else read_only(p, copy=False) for p in self.pixels)
            object.__setattr__(self, "pixels", pixels)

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


def sample_boundary(shape, *, spacing=None, connectivity=2, max_samples=DEFAULT_MAX_SAMPLES):
    """Extract and sample the boundary loops of every object of `shape`.

    Parameters
    ----------
    shape : (H, W) array_like, shapely geometry, Boundary or sequence
        A mask (any dtype, non-zero is object), a Polygon, MultiPolygon or GeometryCollection
        (its polygons are used, see :func:`polygonal_parts`), a Boundary (returned
        unchanged), or a sequence of loops, each an (M, 2) array of ``(x, y)`` points; loops
        nested inside an odd number of others are holes. Z coordinates are dropped. An
        (M, 2) array of values other than 0 and 1 is refused as (x, y) points (pass
        ``[points]``), and so is a sequence of points where a sequence of loops is expected.
    spacing : float, optional
        Sample spacing in input units. Default: 1 pixel for masks; for geometries
        ``sqrt(area) / 100`` of each object (so that lon/lat and projected data both work),
        but at least ``perimeter / 100000``, so that a thin object (whose area is near zero)
        does not get millions of samples. A part of a multi-part geometry whose mean width
        (``2 * area / perimeter``) is below ``1e-6 * sqrt(area)`` of the largest part is a
        sliver and is dropped as noise, with a :class:`DroppedPartsWarning`.
    connectivity : {1, 2}, optional
        For masks: 2 (default) joins pixels that touch diagonally into one object, as
        ``skimage.measure.label`` does by default; 1 joins only pixels sharing an edge (holes
        then follow the opposite rule).
    max_samples : int, optional
        Largest number of boundary samples a geometry may need (default 2 million, about 2 GB
        of memory by the time the axis is built); more raises :class:`SampleLimitError`
        before anything is allocated. The samples of a mask are bounded by its size and
        are not capped.

    Returns
    -------
    Boundary

    Raises
    ------
    EmptyInputError
        If the input holds no object.
    SampleLimitError
        If a geometry needs more than `max_samples` samples.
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
    max_samples = _check_max_samples(max_samples)
    if isinstance(shape, shapely.Geometry):
        return _from_geometry(shape, spacing, max_samples)
    if isinstance(shape, np.ndarray) or _looks_like_image(shape):
        mask = np.asarray(shape)
        _refuse_points_array(mask)
        return _from_mask(mask, spacing, connectivity)
    if isinstance(shape, (list, tuple)):
        return _from_geometry(_nest_loops(shape), spacing, max_samples)
    raise InputTypeError(
        f"shape must be a 2D mask array, a shapely Polygon/MultiPolygon or a sequence of "
        f"(M, 2) loops, got {type(shape).__name__}"
    )


def _check_max_samples(value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InputError(f"max_samples must be a positive integer, got {value!r}")
    return int(value)


def _looks_like_image(obj):
    return hasattr(obj, "__array__") and not isinstance(obj, (list, tuple))


#: How to pass (x, y) points, repeated by the errors that catch them passed otherwise.
_POINTS_HINT = "pass [points] (a list of loops) or shapely.Polygon(points)"


def _refuse_points_array(arr):
    """Refuse an (M, 2) array of values other than 0 and 1: (x, y) points, not a mask."""
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3 or arr.dtype.kind not in "iuf":
        return
    if np.isin(arr, (0, 1)).all():
        return
    raise InputError(
        f"shape is a {arr.shape} array of {arr.dtype} values other than 0 and 1, which looks "
        f"like (x, y) points, but an array is a mask (here 2 pixels wide): for a polygon "
        f"{_POINTS_HINT}; for a 2-pixel-wide mask pass it as bool"
    )


def _from_mask(mask, spacing, connectivity, trace=None):
    """The Boundary of a mask; `trace` (default :func:`contour_loops`) traces its contours."""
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
    # area in (x, y) = (col, row), holes negative. All loops are kept in one flat array.
    xy, starts = (trace or contour_loops)(mask, connectivity=connectivity)
    areas = _loop_areas(xy, starts)
    outer = np.flatnonzero(areas > 0)
    holes = np.flatnonzero(areas < 0)
    owner = _hole_owners(xy, starts, outer, holes, areas)
    # Rings object after object, each outer loop first, then its holes by increasing index;
    # holes without an owner are dropped.
    obj = np.full(len(areas), -1, dtype=np.int64)
    obj[outer] = np.arange(len(outer))
    obj[holes] = owner
    used = np.flatnonzero(obj >= 0)
    ring_order = used[np.lexsort((used, areas[used] < 0, obj[used]))]
    n = len(outer)
    first = np.searchsorted(obj[ring_order], np.arange(n + 1))  # each object's rings
    lengths = np.diff(starts)[ring_order]
    raw = xy[_ring_gather(starts, ring_order)]
    raw_starts = _offsets(lengths)
    rings = shapely.linearrings(raw, indices=np.repeat(np.arange(len(ring_order)), lengths))
    polys = shapely.polygons(rings, indices=obj[ring_order])
    shell = np.zeros(len(ring_order), dtype=bool)
    shell[first[:-1]] = True
    samples, sample_starts = _resample_oriented(raw, raw_starts, h, shell)
    views = [
        samples[i:j]
        for i, j in zip(sample_starts[:-1].tolist(), sample_starts[1:].tolist(), strict=True)
    ]
    loops = [
        tuple(views[i:j]) for i, j in zip(first[:-1].tolist(), first[1:].tolist(), strict=True)
    ]
    # A lone pixel (4 vertices) is kept in case it cannot be triangulated.
    lone = np.flatnonzero(lengths[first[:-1]] <= 4)
    pixels = [None] * n
    if len(lone):
        centre = _segment_means(raw, raw_starts[first[lone]], lengths[first[lone]])
        for k, c in zip(lone.tolist(), np.rint(centre).astype(np.int64), strict=True):
            pixels[k] = c[::-1].reshape(2, 1)
    return Boundary(
        loops=tuple(loops),
        spacings=np.full(n, h),
        polygons=tuple(polys.tolist()),
        image_shape=tuple(int(s) for s in mask.shape),
        kind="mask",
        pixels=tuple(pixels),
    )


def _offsets(lengths):
    return np.concatenate([[0], np.cumsum(lengths, dtype=np.int64)])


def _ring_gather(starts, order):
    """Indices of the vertices of rings `order` (of a flat array with `starts`), in order."""
    lengths = np.diff(starts)[order]
    first = np.repeat(starts[order] - _offsets(lengths)[:-1], lengths)
    return first + np.arange(int(lengths.sum()))


def _ring_ids(starts):
    return np.repeat(np.arange(len(starts) - 1), np.diff(starts))


def _next_index(starts):
    """Index of the next vertex of the same ring, for every vertex of a flat array."""
    ids = _ring_ids(starts)
    nxt = np.arange(1, int(starts[-1]) + 1)
    nxt[starts[1:] - 1] = starts[:-1]
    return nxt, ids


def _segment_means(xy, s0, lengths):
    """Mean vertex of short rings (summed in order, as ``mean`` does for up to 7 points)."""
    total = np.zeros((len(s0), 2))
    for k in range(int(lengths.max(initial=0))):
        live = k < lengths
        total[live] += xy[s0[live] + k]
    return total / lengths[:, None]


#: Rings of at most this many vertices are shoelaced together (exact on pixel contours).
_EXACT_AREA_VERTICES = 4096


def _loop_areas(xy, starts):
    """Signed area of every ring of a flat array, equal to :func:`_signed_area` of each.

    Pixel contours have half-integer vertices, so the shoelace terms and their sums are exact
    for rings of up to ``_EXACT_AREA_VERTICES`` vertices (whatever the order of summation);
    longer rings are summed as :func:`_signed_area` sums them.
    """
    if len(starts) < 2:
        return np.zeros(0)
    nxt, ids = _next_index(starts)
    x, y = xy[:, 0], xy[:, 1]
    terms = x * y[nxt] - x[nxt] * y
    areas = 0.5 * np.add.reduceat(terms, starts[:-1])
    lengths = np.diff(starts)
    for i in np.flatnonzero(lengths > _EXACT_AREA_VERTICES):
        areas[i] = _signed_area(xy[starts[i] : starts[i + 1]])
    return areas


#: Rings of at most this many vertices are resampled together, grouped by vertex count.
_GROUP_VERTICES = 32


def _resample_oriented(xy, starts, spacing, positive):
    """``_orient(resample_loop(ring, spacing), positive)`` of every ring of a flat array.

    Returns the samples flat, with their ring starts. Bit-identical to the ring-by-ring
    functions: short rings are processed together, grouped by vertex count, with the same
    arithmetic (the same pairwise sum of the lengths, the same sequential cumulative sum);
    long rings one by one.
    """
    nr = len(starts) - 1
    # _open_ring: drop every vertex equal to its predecessor (a ring of one point keeps one).
    nxt, ids = _next_index(starts)
    prev = np.empty_like(nxt)
    prev[nxt] = np.arange(len(nxt))
    keep = np.any(xy != xy[prev], axis=1)
    if nr:
        keep[starts[:-1][~np.logical_or.reduceat(keep, starts[:-1])]] = True
    m = np.bincount(ids[keep], minlength=nr)
    opened = xy[keep]
    ostarts = _offsets(m)
    out = [None] * nr
    small = m <= _GROUP_VERTICES
    for size in np.unique(m[small]).tolist():
        group = np.flatnonzero(m == size)
        R = opened[ostarts[group][:, None] + np.arange(size)]  # (G, size, 2)
        for g, ring in zip(group.tolist(), _resample_group(R, spacing), strict=True):
            out[g] = ring
    for g in np.flatnonzero(~small).tolist():
        out[g] = resample_loop(opened[ostarts[g] : ostarts[g + 1]], spacing)
    n = np.fromiter(map(len, out), dtype=np.int64, count=nr)
    samples = np.concatenate(out) if nr else np.zeros((0, 2))
    sstarts = _offsets(n)
    flip = _needs_flip(samples, sstarts, positive)
    if flip.any():
        idx = np.arange(len(samples))
        rid = _ring_ids(sstarts)
        rev = flip[rid]
        idx[rev] = (sstarts[rid + 1] - 1 - (idx - sstarts[rid]))[rev]
        samples = samples[idx]
    return samples, sstarts


def _resample_group(R, spacing):
    """:func:`resample_loop` (arc-length mode) of ``G`` open rings of one size ``(G, m, 2)``."""
    G, size = R.shape[:2]
    seg = np.roll(R, -1, axis=1) - R
    lengths = np.hypot(seg[..., 0], seg[..., 1])
    total = lengths.sum(axis=1)
    n = np.maximum(3, np.rint(total / spacing).astype(np.int64))
    cum = np.concatenate([np.zeros((G, 1)), np.cumsum(lengths, axis=1)], axis=1)
    ring = np.repeat(np.arange(G), n)
    j = np.arange(int(n.sum())) - np.repeat(_offsets(n)[:-1], n)
    s = j * (total / n)[ring]
    i = np.clip((cum[ring] <= s[:, None]).sum(axis=1) - 1, 0, size - 1)
    li = lengths[ring, i]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(li > 0, (s - cum[ring, i]) / li, 0.0)
    pts = R[ring, i] + seg[ring, i] * t[:, None]
    return np.split(pts, _offsets(n)[1:-1])


def _needs_flip(samples, starts, positive):
    """Whether each ring's orientation differs from `positive`, as :func:`_orient` decides.

    The shoelace sums are taken together; where rounding could change the sign of a sum
    (an area within a safe bound of the rounding error), the ring's area is recomputed as
    :func:`_signed_area` computes it.
    """
    if len(starts) < 2:
        return np.zeros(0, dtype=bool)
    nxt, ids = _next_index(starts)
    x, y = samples[:, 0], samples[:, 1]
    a, b = x * y[nxt], x[nxt] * y
    twice = np.add.reduceat(a - b, starts[:-1])
    scale = np.add.reduceat(np.abs(a) + np.abs(b), starts[:-1])
    lengths = np.diff(starts)
    unsure = np.abs(twice) <= 16.0 * (lengths + 2) * np.finfo(float).eps * scale
    pos = twice > 0
    for i in np.flatnonzero(unsure).tolist():
        pos[i] = _signed_area(samples[starts[i] : starts[i + 1]]) > 0
    return pos != positive


def _has_three_distinct(pts):
    """Whether `pts` holds at least three distinct points, in O(n)."""
    rest = pts[np.any(pts != pts[0], axis=1)]
    return len(rest) > 0 and bool(np.any(rest != rest[0], axis=1).any())


def _hole_owners(xy, starts, outer, holes, areas):
    """For each hole, the index (into `outer`) of the smallest outer loop around it.

    The hole's first vertex is the probe. The probes go in the tree and each outer loop,
    prepared, queries it: O(log) per probe, where testing each probe against an unprepared
    outer loop would cost that loop's length.
    """
    if len(holes) == 0:
        return np.zeros(0, dtype=np.int64)
    lengths = np.diff(starts)[outer]
    shells = shapely.polygons(
        shapely.linearrings(
            xy[_ring_gather(starts, outer)],
            indices=np.repeat(np.arange(len(outer)), lengths),
        )
    )
    tree = shapely.STRtree(shapely.points(xy[starts[holes]]))
    outer_idx, hole_idx = tree.query(shells, predicate="contains")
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


def _count_types(geoms):
    counts = Counter(g.geom_type for g in geoms)
    return ", ".join(f"{n} {kind}" for kind, n in sorted(counts.items()))


def polygonal_parts(geom, *, where="geometry"):
    """The polygonal parts of a GeometryCollection as one (Multi)Polygon, warning about the rest.

    ``shapely.make_valid`` returns a GeometryCollection for many real outlines (polygons plus
    the lines and points where the outline touched itself). Its polygons are kept; the other
    parts are left out with one :class:`DroppedPartsWarning` that counts them by type.
    Polygons and MultiPolygons are returned as they are.

    Parameters
    ----------
    geom : shapely.Geometry
        A Polygon, a MultiPolygon or a GeometryCollection (nested collections are flattened).
    where : str, optional
        How to name the geometry in the warning and error messages.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon

    Raises
    ------
    InputTypeError
        When `geom` is of another type.
    GeometryError
        When a GeometryCollection holds no non-empty polygon.

    Examples
    --------
    >>> import shapely, warnings
    >>> line = shapely.LineString([(2, 0), (3, 0)])
    >>> gc = shapely.GeometryCollection([shapely.box(0, 0, 1, 1), line])
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     out = polygonal_parts(gc)
    >>> out.geom_type, str(caught[0].message)
    ('MultiPolygon', 'geometry: GeometryCollection: kept 1 polygon, dropped 1 LineString')
    """
    if isinstance(geom, (shapely.Polygon, shapely.MultiPolygon)):
        return geom
    if not isinstance(geom, shapely.GeometryCollection):
        raise InputTypeError(
            f"{where} must be a Polygon, MultiPolygon or GeometryCollection, got {geom.geom_type}"
        )
    leaves = list(_leaves(geom))
    polys = [p for g in leaves for p in _polygon_parts(g) if not p.is_empty]
    other = [g for g in leaves if not isinstance(g, (shapely.Polygon, shapely.MultiPolygon))]
    if not polys:
        what = f" (holds {_count_types(other)})" if other else ""
        raise GeometryError(f"{where}: GeometryCollection has no polygon{what}")
    if other:
        s = "" if len(polys) == 1 else "s"
        warnings.warn(
            f"{where}: GeometryCollection: kept {len(polys)} polygon{s}, "
            f"dropped {_count_types(other)}",
            DroppedPartsWarning,
            stacklevel=2,
        )
    return shapely.MultiPolygon(polys)


def _leaves(geom):
    """The non-collection members of a (nested) GeometryCollection."""
    if isinstance(geom, shapely.GeometryCollection):
        for g in geom.geoms:
            yield from _leaves(g)
    else:
        yield geom


def _default_spacing(part):
    """``sqrt(area) / 100``, but at least ``perimeter / GEOMETRY_MAX_SPLITS``."""
    return max(GEOMETRY_SPACING_FRACTION * np.sqrt(part.area), part.length / GEOMETRY_MAX_SPLITS)


def _drop_slivers(parts):
    """Leave out the parts that are slivers next to the largest part; warn with a count."""
    if len(parts) < 2:
        return parts
    areas = np.array([p.area for p in parts])
    widths = 2 * areas / np.array([p.length for p in parts])
    thin = widths < SLIVER_WIDTH_FRACTION * np.sqrt(areas.max())
    thin[np.argmax(areas)] = False  # a needle that is the largest part is the shape itself
    if not thin.any():
        return parts
    n = int(thin.sum())
    warnings.warn(
        f"dropped {n} sliver{'' if n == 1 else 's'} (mean width below "
        f"{SLIVER_WIDTH_FRACTION:g} x sqrt(area) of the largest part) as noise",
        DroppedPartsWarning,
        stacklevel=4,
    )
    return [p for p, t in zip(parts, thin, strict=True) if not t]


def _sample_count(ring, spacing):
    """Number of samples :func:`resample_loop` gives a polygon ring (``keep_vertices=True``)."""
    ring = _open_ring(ring)
    seg = np.roll(ring, -1, axis=0) - ring
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    return int(np.maximum(1, np.ceil(lengths / spacing - 1e-9)).sum())


def _from_geometry(geom, spacing, max_samples=DEFAULT_MAX_SAMPLES):
    if not isinstance(geom, (shapely.Polygon, shapely.MultiPolygon, shapely.GeometryCollection)):
        raise InputTypeError(
            f"geometry must be a Polygon, MultiPolygon or GeometryCollection, got {geom.geom_type}"
        )
    if geom.is_empty:
        raise EmptyInputError(f"geometry is empty ({geom.geom_type} EMPTY)")
    geom = polygonal_parts(shapely.force_2d(geom))  # Z is not part of a plane shape
    coords = shapely.get_coordinates(geom)
    if not np.isfinite(coords).all():
        raise InputError("geometry has a NaN or infinite coordinate")
    if np.abs(coords).max() > MAX_COORDINATE:
        raise InputError(
            f"geometry has a coordinate of magnitude {np.abs(coords).max():.3g}, beyond "
            f"{MAX_COORDINATE:.0e} (areas and circles would overflow)"
        )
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
    parts = _drop_slivers(parts)
    steps = [spacing if spacing is not None else _default_spacing(p) for p in parts]
    all_rings = [
        [np.asarray(p.exterior.coords)] + [np.asarray(r.coords) for r in p.interiors]
        for p in parts
    ]
    total = sum(
        _sample_count(r, h) for rings, h in zip(all_rings, steps, strict=True) for r in rings
    )
    if total > max_samples:
        hint = "a larger spacing" if spacing is not None else "a spacing"
        raise SampleLimitError(
            f"geometry needs {total:,} boundary samples, more than max_samples={max_samples:,}; "
            f"pass {hint} or raise the cap (--max-samples)"
        )
    loops, spacings, polys = [], [], []
    for p, h, rings in zip(parts, steps, all_rings, strict=True):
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
    try:
        first = np.asarray(loops[0], dtype=np.float64)
    except (TypeError, ValueError):
        first = None  # not numbers: check_points names it below
    if first is not None and first.ndim == 1:
        raise InputError(
            f"shape is a sequence of loops, each an (M, 2) array of (x, y) points, but its "
            f"first item has shape {first.shape}: for one loop of points {_POINTS_HINT}"
        )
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
