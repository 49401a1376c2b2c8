"""Ground-truth shapes with known corners, and a seeded boundary-noise model.

A *clean* shape is a shapely polygon in image coordinates: ``x`` is the column, ``y`` the row,
pixel centres at integers, origin at the top-left pixel. A *protrusion* is a small polygon
glued to the outside of the clean boundary (or into a hole): a ``'triangle'`` (base equal to
its height), a ``'spike'`` (base a third of its height) or a ``'bump'`` (half ellipse, base
1.5 times its height). The *size* of a protrusion is its height in pixels. The *noisy* shape
is the union of the clean shape and its protrusions. A *sharp corner* is a convex vertex of the
clean outline whose interior angle is at most ``max_angle`` degrees.

Rasterisation sets a pixel exactly when its centre is in the polygon (interior or boundary).
The *noise pixels* are the pixels of the rasterised protrusions that are not in the clean mask
and are 8-connected to it (a thin spike's tip pixel cut off from the shape is left out).

Everything random goes through an ``rng`` argument passed to :func:`numpy.random.default_rng`,
so a seed reproduces a shape exactly.

References
----------
R. Tam and W. Heidrich, *Feature-Preserving Medial Axis Noise Removal*, ECCV 2002, LNCS 2351,
pp. 672-686 (Fig. 15: noise on part of the boundary; Fig. 16: a narrow neck).

Examples
--------
>>> from medial_denoise.synthetic import make_synthetic
>>> s = make_synthetic("star", resolution=128, count=6, size=4, rng=0)
>>> s.corners.shape, len(s.protrusions)
((5, 2), 6)
>>> bool(s.noise_mask.any()), bool((s.noise_mask & s.clean_mask).any())
(True, False)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import MultiPolygon, Point, Polygon, box
from shapely.geometry.polygon import orient

from ._arrays import read_only
from ._raster import crossings, scanline_fill
from .errors import EmptyInputError, InputError, InputTypeError

__all__ = [
    "SHAPE_NAMES",
    "PROTRUSION_KINDS",
    "SyntheticShape",
    "clean_shape",
    "sharp_corners",
    "add_protrusions",
    "rasterize",
    "make_synthetic",
    "synthetic_from_polygon",
]

#: Names accepted by :func:`clean_shape` and :func:`make_synthetic`.
SHAPE_NAMES = ("star", "pencil", "leaf", "animal", "rectangle", "holes", "neck")
#: Protrusion kinds accepted by :func:`add_protrusions`.
PROTRUSION_KINDS = ("triangle", "spike", "bump")
_BASE_RATIO = {"triangle": 1.0, "spike": 1.0 / 3.0, "bump": 1.5}


@dataclass(frozen=True, eq=False)
class SyntheticShape:
    """A clean shape, its noisy version and the ground truth that goes with them.

    ``H, W`` is the raster shape, ``P`` the number of protrusions, ``C`` the number of sharp
    corners. Arrays are read-only.

    Attributes
    ----------
    name : str
        Name of the shape.
    clean : shapely.Polygon or shapely.MultiPolygon
        The clean shape, image coordinates.
    noisy : shapely.Polygon or shapely.MultiPolygon
        The clean shape with its protrusions.
    clean_mask : (H, W) ndarray of bool
        The clean shape rasterised (for a shape made from a mask: that mask).
    noisy_mask : (H, W) ndarray of bool
        The noisy shape rasterised: ``clean_mask`` or a protrusion pixel.
    noise_mask : (H, W) ndarray of bool
        ``noisy_mask & ~clean_mask``: the pixels added by the noise.
    protrusion_labels : (H, W) ndarray of int32
        ``i + 1`` on the noise pixels of protrusion ``i``, 0 elsewhere.
    protrusions : tuple of shapely.Polygon
        The ``P`` protrusions: the part of each outside the clean shape.
    corners : (C, 2) ndarray of float
        Sharp convex corners ``(x, y)`` of the clean shape.
    corner_angles : (C,) ndarray of float
        Interior angle of each corner, degrees.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise.samples import sample_synthetic
    >>> truth = sample_synthetic("noisy-rectangle")
    >>> truth.name, truth.clean.geom_type, truth.noisy_mask.shape
    ('rectangle', 'Polygon', (256, 256))
    >>> bool((truth.noise_mask == (truth.noisy_mask & ~truth.clean_mask)).all())
    True
    >>> int(truth.protrusion_labels.max()) == len(truth.protrusions), truth.corners.shape
    (True, (4, 2))
    """

    name: str
    clean: Polygon | MultiPolygon
    noisy: Polygon | MultiPolygon
    clean_mask: np.ndarray
    noisy_mask: np.ndarray
    noise_mask: np.ndarray
    protrusion_labels: np.ndarray
    protrusions: tuple
    corners: np.ndarray
    corner_angles: np.ndarray

    def __post_init__(self):
        for name in (
            "clean_mask",
            "noisy_mask",
            "noise_mask",
            "protrusion_labels",
            "corners",
            "corner_angles",
        ):
            object.__setattr__(self, name, read_only(getattr(self, name)))

    @property
    def shape(self):
        """The raster shape ``(H, W)``, a tuple of int."""
        return self.clean_mask.shape

    def __repr__(self):
        return (
            f"SyntheticShape({self.name!r}, shape={self.shape}, "
            f"protrusions={len(self.protrusions)}, corners={len(self.corners)})"
        )


# --------------------------------------------------------------------------- clean shapes
def _ellipse(cx, cy, ax, ay, angle=0.0):
    e = affinity.scale(Point(0, 0).buffer(1.0, quad_segs=32), ax, ay)
    return affinity.translate(affinity.rotate(e, angle, origin=(0, 0)), cx, cy)


def _star():
    k = np.arange(10)
    r = np.where(k % 2 == 0, 0.48, 0.2)
    a = np.deg2rad(-90 + 36 * k)
    return Polygon(np.column_stack([0.5 + r * np.cos(a), 0.5 + r * np.sin(a)]))


def _pencil():
    body = [(0.05, 0.46), (0.75, 0.46), (0.95, 0.5), (0.75, 0.54), (0.05, 0.54)]
    return affinity.rotate(Polygon(body), -15, origin=(0.5, 0.5))


def _leaf():
    # A lens from two circular arcs (pointed at both ends, 70 degree tips) on a thin stem.
    r, d = 0.3 / np.sin(np.deg2rad(35)), 0.3 / np.tan(np.deg2rad(35))
    c1 = Point(0.61, 0.5 + d).buffer(r, quad_segs=128)
    c2 = Point(0.61, 0.5 - d).buffer(r, quad_segs=128)
    lens = c1.intersection(c2)
    stem = box(0.04, 0.488, 0.34, 0.512)
    return affinity.rotate(shapely.union(lens, stem), 20, origin=(0.5, 0.5))


def _animal():
    parts = [_ellipse(0.45, 0.45, 0.25, 0.12)]
    parts += [box(x, 0.45, x + 0.05, 0.85) for x in (0.26, 0.35, 0.53, 0.62)]
    parts.append(Polygon([(0.24, 0.39), (0.03, 0.22), (0.24, 0.47)]))  # tail
    parts.append(Polygon([(0.60, 0.40), (0.78, 0.22), (0.84, 0.30), (0.64, 0.48)]))  # neck
    parts.append(Point(0.82, 0.24).buffer(0.08, quad_segs=32))  # head
    parts.append(Polygon([(0.76, 0.19), (0.74, 0.04), (0.82, 0.17)]))  # ear
    parts.append(Polygon([(0.84, 0.17), (0.90, 0.05), (0.89, 0.21)]))  # ear
    parts.append(Polygon([(0.87, 0.21), (0.98, 0.27), (0.86, 0.29)]))  # snout
    return shapely.union_all(parts)


def _rectangle():
    return affinity.rotate(box(0.1, 0.28, 0.9, 0.72), 10, origin=(0.5, 0.5))


def _holes():
    outer = affinity.rotate(box(0.05, 0.15, 0.95, 0.85), 5, origin=(0.5, 0.5))
    holes = [Point(0.3, 0.45).buffer(0.12, quad_segs=32), Point(0.68, 0.58).buffer(0.08)]
    return outer.difference(shapely.union_all(holes))


def _neck():
    left = box(0.04, 0.30, 0.44, 0.70)
    right = affinity.rotate(box(0.60, 0.32, 0.96, 0.68), 12, origin=(0.78, 0.5))
    neck = box(0.40, 0.47, 0.64, 0.53)
    return shapely.union_all([left, right, neck])


_BUILDERS = {
    "star": _star,
    "pencil": _pencil,
    "leaf": _leaf,
    "animal": _animal,
    "rectangle": _rectangle,
    "holes": _holes,
    "neck": _neck,
}


def clean_shape(name, *, resolution=256, margin=None):
    """Return one of the built-in clean shapes in pixel coordinates.

    Parameters
    ----------
    name : {'star', 'pencil', 'leaf', 'animal', 'rectangle', 'holes', 'neck'}
        A five-pointed star (41 degree tips); a thin pencil with a 23 degree tip; a pointed
        leaf (70 degree tip) on a thin stem; an animal of thin limbs with a pointed tail and
        ears; a rotated rectangle; a rectangle with two round holes; two blocks joined by a
        narrow neck (the paper's Fig. 16).
    resolution : int, optional
        Side of the square raster the shape is drawn for, in pixels.
    margin : float, optional
        Free border in pixels around the unit frame; default ``0.08 * resolution``, which
        leaves room for protrusions.

    Returns
    -------
    shapely.Polygon

    Examples
    --------
    >>> p = clean_shape("rectangle", resolution=100, margin=0)
    >>> round(p.area)
    3450
    """
    if name not in _BUILDERS:
        raise InputError(f"name: unknown shape {name!r}; choose one of {', '.join(SHAPE_NAMES)}")
    resolution = _positive_int(resolution, "resolution")
    margin = 0.08 * resolution if margin is None else float(margin)
    if not 0 <= margin < resolution / 2:
        raise InputError(f"margin: must be in [0, resolution / 2), got {margin}")
    scale = resolution - 1 - 2 * margin
    geom = affinity.affine_transform(_BUILDERS[name](), [scale, 0, 0, scale, margin, margin])
    return orient(geom, sign=1.0)


# --------------------------------------------------------------------------- corners
def _polygons(geometry):
    if isinstance(geometry, Polygon):
        return [geometry]
    if isinstance(geometry, MultiPolygon):
        return list(geometry.geoms)
    raise InputTypeError(
        f"geometry: expected a shapely Polygon or MultiPolygon, got {type(geometry).__name__}"
    )


def _rings(geometry):
    """Rings of the oriented geometry, interior on the left, as (M, 2) arrays (not closed)."""
    rings = []
    for poly in _polygons(geometry):
        poly = orient(poly, sign=1.0)
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords)[:-1]
            keep = np.hypot(*(xy - np.roll(xy, 1, axis=0)).T) > 1e-9
            rings.append(xy[keep])
    return rings


def _turn_angles(prev, here, nxt):
    v1, v2 = here - prev, nxt - here
    cross = v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0]
    dot = (v1 * v2).sum(axis=1)
    return np.degrees(np.arctan2(cross, dot))  # > 0: convex (left turn)


def sharp_corners(geometry, *, max_angle=120.0):
    """Return the sharp convex vertices of a polygon and their interior angles.

    Parameters
    ----------
    geometry : shapely.Polygon or shapely.MultiPolygon
        An exact outline (vertices are corners), e.g. from :func:`clean_shape`.
    max_angle : float, optional
        Largest interior angle, degrees, of a vertex counted as a sharp corner.

    Returns
    -------
    corners : (C, 2) ndarray of float
        Corner positions ``(x, y)``.
    angles : (C,) ndarray of float
        Interior angles in degrees (below 180: convex).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> xy, ang = sharp_corners(box(0, 0, 4, 2))
    >>> len(xy), ang.round(6).tolist()
    (4, [90.0, 90.0, 90.0, 90.0])
    """
    pts, angs = [np.empty((0, 2))], [np.empty(0)]
    for xy in _rings(geometry):
        if len(xy) < 3:
            continue
        interior = 180.0 - _turn_angles(np.roll(xy, 1, axis=0), xy, np.roll(xy, -1, axis=0))
        sel = interior <= max_angle
        pts.append(xy[sel])
        angs.append(interior[sel])
    return np.concatenate(pts), np.concatenate(angs)


# --------------------------------------------------------------------------- noise
def _positive_int(value, name):
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value <= 0:
        raise InputError(f"{name}: must be a positive integer, got {value!r}")
    return int(value)


def _size_range(size):
    lo, hi = (size, size) if np.isscalar(size) else tuple(size)
    lo, hi = float(lo), float(hi)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo <= hi):
        raise InputError(f"size: must be a positive number or a (min, max) range, got {size!r}")
    return lo, hi


def _protrusion(p, t, n, kind, h):
    """Polygon of one protrusion at boundary point p, tangent t, outward normal n."""
    w = _BASE_RATIO[kind] * h
    sink = 0.5 + 0.1 * w  # reach a little inside so the base meets a curved boundary
    if kind == "bump":
        th = np.linspace(0.0, np.pi, 17)
        outer = p + np.outer(np.cos(th) * w / 2, t) + np.outer(np.sin(th) * h, n)
    else:
        outer = np.array([p + t * w / 2, p + n * h, p - t * w / 2])
    base = np.array([p - t * w / 2 - n * sink, p + t * w / 2 - n * sink])
    return Polygon(np.vstack([outer, base])), p + n * h, w


def _nominal_area(kind, h):
    w = _BASE_RATIO[kind] * h
    return np.pi * w * h / 4 if kind == "bump" else w * h / 2


def add_protrusions(
    geometry,
    *,
    count,
    size,
    kinds=PROTRUSION_KINDS,
    region=None,
    avoid=None,
    avoid_distance=None,
    min_gap=2.0,
    rng=None,
    max_tries=500,
):
    """Glue small random protrusions to the boundary of a polygon.

    Positions are drawn uniformly by arc length over all boundary loops (holes included: a
    protrusion on a hole points into the hole), or over part of the outer loop only.
    A candidate is rejected when its base does not sit on a nearly straight stretch (chord
    under 90 % of the arc), when its tip is less than 90 % of its height from the clean
    outline, when its outside part is split or has lost more than 30 % of its area (it runs
    into another part of the shape), when it comes within `min_gap` of another protrusion or
    within `avoid_distance` of a point in `avoid`.

    Parameters
    ----------
    geometry : shapely.Polygon or shapely.MultiPolygon
        The clean shape, pixel units.
    count : int
        Number of protrusions.
    size : float or (float, float)
        Height of each protrusion in pixels, or a ``(min, max)`` range drawn uniformly.
    kinds : sequence of {'triangle', 'spike', 'bump'}, optional
        Kinds to draw from, uniformly.
    region : (float, float), optional
        Place protrusions only on the outer loop of the first polygon, between these fractions
        of its length, measured from its first vertex along its (counter-clockwise in ``x, y``)
        orientation; ``(0, 0.5)`` is half the outline. Default: the whole boundary.
    avoid : (K, 2) array_like of float, optional
        Points to keep protrusions away from (e.g. the true corners).
    avoid_distance : float, optional
        Smallest distance from a protrusion to a point of `avoid`; default ``3 * max size``.
    min_gap : float, optional
        Smallest distance between two protrusions, pixels.
    rng : int or numpy.random.Generator, optional
        Seed or generator, passed to :func:`numpy.random.default_rng`.
    max_tries : int, optional
        Give up after this many candidates in a row are rejected.

    Returns
    -------
    tuple of shapely.Polygon
        The outside part of each protrusion, in the order placed.

    Raises
    ------
    InputError
        If `count` protrusions cannot be placed.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> prot = add_protrusions(box(0, 0, 100, 100), count=4, size=5, kinds=["triangle"], rng=1)
    >>> len(prot), all(abs(p.area - 12.5) < 0.01 for p in prot)
    (4, True)
    """
    polys = _polygons(geometry)
    if geometry.is_empty:
        raise EmptyInputError("geometry: is empty")
    count = _positive_int(count, "count") if count != 0 else 0
    lo, hi = _size_range(size)
    kinds = list(kinds)
    bad = [k for k in kinds if k not in PROTRUSION_KINDS]
    if not kinds or bad:
        raise InputError(f"kinds: must be taken from {', '.join(PROTRUSION_KINDS)}, got {kinds}")
    avoid = np.empty((0, 2)) if avoid is None else np.asarray(avoid, dtype=float).reshape(-1, 2)
    avoid_distance = 3.0 * hi if avoid_distance is None else float(avoid_distance)
    rng = np.random.default_rng(rng)

    if region is None:
        rings = _rings(geometry)
        spans = None
    else:
        a, b = (float(v) for v in region)
        if not 0 <= a < b <= 1:
            raise InputError(
                f"region: must be (start, stop) with 0 <= start < stop <= 1, got {region}"
            )
        rings = [_rings(polys[0])[0]]
        spans = (a, b)
    lines = [shapely.LinearRing(r) for r in rings]
    lengths = np.array([ln.length for ln in lines])
    boundary = geometry.boundary
    avoid_pts = shapely.points(avoid) if len(avoid) else None
    placed = []
    failed = 0
    while len(placed) < count:
        failed += 1
        if failed > max_tries:
            raise InputError(
                f"count: could place only {len(placed)} of {count} protrusions of size "
                f"{size} on this shape; ask for fewer or smaller ones"
            )
        if spans is None:
            i = rng.choice(len(lines), p=lengths / lengths.sum())
            s = rng.uniform(0, lengths[i])
        else:
            i = 0
            s = rng.uniform(*spans) * lengths[0]
        kind = kinds[rng.integers(len(kinds))]
        h = rng.uniform(lo, hi)
        w = _BASE_RATIO[kind] * h
        ring = lines[i]
        a = np.asarray(ring.interpolate((s - w / 2) % lengths[i]).coords[0])
        b = np.asarray(ring.interpolate((s + w / 2) % lengths[i]).coords[0])
        chord = b - a
        if np.hypot(*chord) < 0.9 * w:  # the base must sit on a nearly straight stretch
            continue
        t = chord / np.hypot(*chord)
        n = np.array([t[1], -t[0]])  # interior on the left: outward is to the right
        p = np.asarray(ring.interpolate(s).coords[0])
        poly, tip, _ = _protrusion(p, t, n, kind, h)
        tip = Point(tip)
        if geometry.covers(tip) or boundary.distance(tip) < 0.9 * h:
            continue
        out = poly.difference(geometry)
        if not isinstance(out, Polygon) or out.area < 0.7 * _nominal_area(kind, h):
            continue
        if any(out.distance(q) < min_gap for q in placed):
            continue
        if avoid_pts is not None and shapely.distance(out, avoid_pts).min() < avoid_distance:
            continue
        placed.append(out)
        failed = 0
    return tuple(placed)


# --------------------------------------------------------------------------- rasters
def _near_boundary(a, b, shape, near=1e-6):
    """Pixels where the even-odd fill of edges ``a -> b`` may differ from the closed rule.

    Those are the centres within `near` of a vertex, of a row crossing (the fill's rounding)
    or on a horizontal edge: every centre on the boundary is one of them, since the fill
    leaves out those on right and bottom edges.
    """
    h, w = shape
    pts = np.concatenate([a, b])
    on_grid = (np.abs(pts - np.rint(pts)) <= near).all(axis=1)
    vr, vc = np.rint(pts[on_grid, 1]), np.rint(pts[on_grid, 0])
    rows, x = crossings(a, b, h)
    hit = np.abs(x - np.rint(x)) <= near
    cr, cc = rows[hit], np.rint(x[hit])
    flat = (a[:, 1] == b[:, 1]) & (np.abs(a[:, 1] - np.rint(a[:, 1])) <= near)
    lo = np.ceil(np.minimum(a[flat, 0], b[flat, 0]) - near)
    hi = np.floor(np.maximum(a[flat, 0], b[flat, 0]) + near)
    count = np.maximum(hi - lo + 1, 0).astype(np.int64)
    seg = np.repeat(np.arange(len(lo)), count)
    hc = lo[seg] + np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    hr = np.rint(a[flat, 1])[seg]
    r = np.concatenate([vr, cr, hr]).astype(np.int64)
    c = np.concatenate([vc, cc, hc]).astype(np.int64)
    keep = (r >= 0) & (r < h) & (c >= 0) & (c < w)
    return r[keep], c[keep]


def rasterize(geometry, shape):
    """Rasterise a geometry: a pixel is set when its centre is in it (interior or boundary).

    Parameters
    ----------
    geometry : shapely geometry
        In image coordinates, ``x`` = column, ``y`` = row.
    shape : (int, int)
        Raster shape ``(H, W)``.

    Returns
    -------
    (H, W) ndarray of bool

    Notes
    -----
    A polygonal geometry is filled with the even-odd scan-line fill of
    :mod:`medial_denoise._raster`; the centres that rule may get wrong (on or within 1e-6 of
    the boundary) are then decided by ``shapely.intersects_xy``, as is every centre in the
    bounds of any other geometry (an invalid polygon, a line, a point).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> rasterize(box(0.5, 0.5, 2.5, 1.5), (3, 4)).astype(int).tolist()
    [[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]]
    """
    h, w = (_positive_int(int(v), "shape") for v in shape)
    out = np.zeros((h, w), dtype=bool)
    if geometry.is_empty:
        return out
    x0, y0, x1, y1 = geometry.bounds
    c0, r0 = max(int(np.ceil(x0)), 0), max(int(np.ceil(y0)), 0)
    c1, r1 = min(int(np.floor(x1)), w - 1), min(int(np.floor(y1)), h - 1)
    if c1 < c0 or r1 < r0:
        return out
    if isinstance(geometry, Polygon | MultiPolygon) and geometry.is_valid:
        rings = shapely.get_rings(shapely.get_parts(geometry))
        xy, ring = shapely.get_coordinates(rings, return_index=True)
        edge = ring[:-1] == ring[1:]  # consecutive vertices of one ring
        a, b = xy[:-1][edge], xy[1:][edge]
        scanline_fill(out, a, b)
        rows, cols = _near_boundary(a, b, (h, w))
    else:
        rows, cols = np.mgrid[r0 : r1 + 1, c0 : c1 + 1]
    shapely.prepare(geometry)
    out[rows, cols] = shapely.intersects_xy(geometry, cols, rows)
    return out


def _assemble(name, clean, clean_mask, protrusions, corners, angles):
    shape = clean_mask.shape
    from scipy.ndimage import label

    labels = np.zeros(shape, dtype=np.int32)
    for i, p in enumerate(protrusions):
        labels[rasterize(p, shape) & ~clean_mask & (labels == 0)] = i + 1
    # Keep only noise pixels 8-connected to the shape: no speckle off a thin spike tip.
    parts, _ = label(clean_mask | (labels > 0), structure=np.ones((3, 3)))
    attached = np.unique(parts[clean_mask])
    labels[~np.isin(parts, attached[attached > 0])] = 0
    noise = labels > 0
    noisy = shapely.union_all([clean, *protrusions]) if protrusions else clean
    return SyntheticShape(
        name=name,
        clean=clean,
        noisy=noisy,
        clean_mask=clean_mask,
        noisy_mask=clean_mask | noise,
        noise_mask=noise,
        protrusion_labels=labels,
        protrusions=tuple(protrusions),
        corners=corners,
        corner_angles=angles,
    )


def synthetic_from_polygon(
    polygon,
    *,
    shape,
    name="polygon",
    count=12,
    size=(3.0, 6.0),
    kinds=PROTRUSION_KINDS,
    region=None,
    max_angle=120.0,
    rng=None,
):
    """Add noise to an exact polygon and rasterise both versions.

    The true corners are the polygon's sharp convex vertices (:func:`sharp_corners`);
    protrusions keep away from them. Arguments not listed here are those of
    :func:`add_protrusions`.

    Parameters
    ----------
    polygon : shapely.Polygon or shapely.MultiPolygon
        Clean shape in pixel coordinates.
    shape : (int, int)
        Raster shape ``(H, W)``.
    name : str, optional
        Name recorded in the result.
    max_angle : float, optional
        Largest interior angle of a true corner, degrees.

    Returns
    -------
    SyntheticShape

    Examples
    --------
    >>> from shapely.geometry import box
    >>> s = synthetic_from_polygon(box(10, 10, 50, 30), shape=(40, 60), count=3, size=3, rng=2)
    >>> int(s.clean_mask.sum()), len(s.corners)
    (861, 4)
    """
    polygon = orient(polygon, sign=1.0) if isinstance(polygon, Polygon) else polygon
    corners, angles = sharp_corners(polygon, max_angle=max_angle)
    prot = add_protrusions(
        polygon, count=count, size=size, kinds=kinds, region=region, avoid=corners, rng=rng
    )
    return _assemble(name, polygon, rasterize(polygon, shape), prot, corners, angles)


def make_synthetic(
    name,
    *,
    resolution=256,
    count=12,
    size=(3.0, 6.0),
    kinds=PROTRUSION_KINDS,
    region=None,
    max_angle=120.0,
    rng=None,
):
    """Build a noisy built-in shape with its ground truth.

    Parameters
    ----------
    name : {'star', 'pencil', 'leaf', 'animal', 'rectangle', 'holes', 'neck'}
        See :func:`clean_shape`.
    resolution : int, optional
        The raster is ``resolution x resolution`` pixels.
    count, size, kinds, region, rng
        See :func:`add_protrusions`.
    max_angle : float, optional
        Largest interior angle of a true corner, degrees.

    Returns
    -------
    SyntheticShape

    Examples
    --------
    >>> s = make_synthetic("pencil", resolution=200, count=8, size=(3, 5), rng=7)
    >>> len(s.corners), float(s.corner_angles.min()) < 30
    (3, True)
    >>> half = make_synthetic("star", count=5, region=(0.0, 0.5), rng=7)
    >>> len(half.protrusions)
    5
    """
    poly = clean_shape(name, resolution=resolution)
    return synthetic_from_polygon(
        poly,
        shape=(resolution, resolution),
        name=name,
        count=count,
        size=size,
        kinds=kinds,
        region=region,
        max_angle=max_angle,
        rng=rng,
    )
