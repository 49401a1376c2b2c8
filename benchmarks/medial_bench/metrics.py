"""Quality metrics of a reconstruction against a clean ground-truth shape.

Terms. A *mask* is an ``(H, W)`` boolean raster; pixel ``(row, col)`` stands for the point
``(x, y) = (col, row)`` (its centre). The *reconstruction* is what a denoiser returns (e.g.
:attr:`medial_denoise.DenoiseResult.mask`); the *clean* shape and its mask, the *noise* pixels
and the true *corners* come from a :class:`~medial_denoise.synthetic.SyntheticShape`. An
*end* of an axis or skeleton is a node of degree at most one, given by its circle (centre
``(x, y)`` and radius). All distances and areas are in pixels and pixels squared.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from medial_denoise.errors import InputError

__all__ = [
    "EndBranchErrors",
    "Scores",
    "axis_ends",
    "end_branch_errors",
    "growing_chains",
    "hausdorff",
    "iou",
    "longest_reach",
    "noise_remaining",
    "protrusions_remaining",
    "score",
    "symmetric_difference_area",
    "tip_reach",
]


def _mask(a, name, shape=None):
    m = np.asarray(a)
    if m.ndim != 2:
        raise InputError(f"{name}: must be a 2-D mask, got shape {m.shape}")
    if shape is not None and m.shape != shape:
        raise InputError(f"{name}: shape {m.shape} differs from {shape}")
    return m != 0


def _pair(a, b):
    a = _mask(a, "a")
    return a, _mask(b, "b", a.shape)


def _points(points, name):
    p = np.asarray(points, dtype=float)
    if p.size == 0:
        return p.reshape(0, 2)
    if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all():
        raise InputError(f"{name}: must be a finite (N, 2) array of (x, y), got shape {p.shape}")
    return p


def iou(a, b):
    """Intersection over union of two masks: ``|a & b| / |a | b|`` (1.0 when both are empty).

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((4, 4), bool); a[:2] = True
    >>> b = np.zeros((4, 4), bool); b[1:3] = True
    >>> iou(a, b)
    0.3333333333333333
    """
    a, b = _pair(a, b)
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else float(np.count_nonzero(a & b) / union)


def symmetric_difference_area(a, b):
    """Number of pixels set in exactly one of two masks (area in pixels squared).

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((4, 4), bool); a[:2] = True
    >>> symmetric_difference_area(a, np.roll(a, 1, axis=0))
    8
    """
    a, b = _pair(a, b)
    return int(np.count_nonzero(a ^ b))


def hausdorff(a, b):
    """Symmetric Hausdorff distance between the pixel-centre sets of two masks.

    ``max(max_{p in a} d(p, b), max_{q in b} d(q, a))`` with ``d`` the Euclidean distance to
    the nearest set pixel centre of the other mask; 0 when both are empty, ``inf`` when only
    one is.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((5, 5), bool); a[1, 1] = True
    >>> b = np.zeros((5, 5), bool); b[4, 3] = True
    >>> round(hausdorff(a, b), 6)
    3.605551
    """
    from scipy.ndimage import distance_transform_edt

    a, b = _pair(a, b)
    if not a.any() and not b.any():
        return 0.0
    if not a.any() or not b.any():
        return float("inf")
    da = distance_transform_edt(~b)[a].max()
    db = distance_transform_edt(~a)[b].max()
    return float(max(da, db))


def noise_remaining(reconstruction, noise_mask):
    """Fraction of the noise pixels still set in the reconstruction (0: all removed).

    Returns 0.0 when there is no noise pixel.

    Examples
    --------
    >>> import numpy as np
    >>> noise = np.zeros((3, 3), bool); noise[0, :2] = True
    >>> rec = np.zeros((3, 3), bool); rec[0, 0] = True
    >>> noise_remaining(rec, noise)
    0.5
    """
    rec = _mask(reconstruction, "reconstruction")
    noise = _mask(noise_mask, "noise_mask", rec.shape)
    n = np.count_nonzero(noise)
    return 0.0 if n == 0 else float(np.count_nonzero(rec & noise) / n)


def protrusions_remaining(reconstruction, protrusion_labels, *, min_fraction=0.5):
    """Fraction of the noise protrusions still present in the reconstruction.

    A protrusion (label ``i > 0`` in `protrusion_labels`) is *present* when at least
    `min_fraction` of its pixels are set in the reconstruction. Protrusions without any pixel
    are not counted; returns 0.0 when none has a pixel.

    Examples
    --------
    >>> import numpy as np
    >>> lab = np.array([[1, 1, 0, 2, 2]])
    >>> protrusions_remaining(np.array([[1, 1, 0, 1, 0]], bool), lab)
    1.0
    >>> protrusions_remaining(np.array([[1, 0, 0, 0, 0]], bool), lab, min_fraction=0.6)
    0.0
    """
    rec = _mask(reconstruction, "reconstruction")
    lab = np.asarray(protrusion_labels)
    if lab.shape != rec.shape:
        raise InputError(f"protrusion_labels: shape {lab.shape} differs from {rec.shape}")
    if not 0 < min_fraction <= 1:
        raise InputError(f"min_fraction: must be in (0, 1], got {min_fraction}")
    total = np.bincount(lab.ravel(), minlength=1)[1:]
    kept = np.bincount(lab[rec].ravel(), minlength=len(total) + 1)[1 : len(total) + 1]
    has = total > 0
    if not has.any():
        return 0.0
    return float(np.mean(kept[has] >= min_fraction * total[has]))


def tip_reach(reconstruction, corners):
    """Distance from each true corner to the reconstruction.

    For a mask, the distance from the corner ``(x, y)`` to the nearest set pixel centre; for
    a shapely geometry, the distance to the geometry (0 inside it). A restored sharp tip has
    a small reach; a tip cut short by pruning has a reach of about the length it lost.

    Parameters
    ----------
    reconstruction : (H, W) array_like of bool or shapely geometry
    corners : (C, 2) array_like of float
        Corner positions ``(x, y)``.

    Returns
    -------
    (C,) ndarray of float
        ``inf`` for every corner when the reconstruction is empty.

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((10, 10), bool); m[2:5, 2:5] = True
    >>> tip_reach(m, [[7.0, 4.0], [3.0, 3.0]]).tolist()
    [3.0, 0.0]
    """
    pts = _points(corners, "corners")
    if isinstance(reconstruction, shapely.Geometry):
        if reconstruction.is_empty:
            return np.full(len(pts), np.inf)
        return shapely.distance(reconstruction, shapely.points(pts)).astype(float)
    from scipy.ndimage import binary_erosion
    from scipy.spatial import cKDTree

    rec = _mask(reconstruction, "reconstruction")
    if not rec.any():
        return np.full(len(pts), np.inf)
    if len(pts) == 0:
        return np.empty(0)
    # The nearest set pixel is on the mask's rim, or is the pixel the corner falls in.
    rim = rec & ~binary_erosion(rec, border_value=0)
    rows, cols = np.nonzero(rim)
    dist, _ = cKDTree(np.column_stack([cols, rows])).query(pts)
    ij = np.rint(pts).astype(np.int64)
    h, w = rec.shape
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < w) & (ij[:, 1] >= 0) & (ij[:, 1] < h)
    own = np.zeros(len(pts), dtype=bool)
    own[inside] = rec[ij[inside, 1], ij[inside, 0]]
    return np.where(own, np.minimum(dist, np.hypot(*(pts - ij).T)), dist)


def growing_chains(result):
    """Number of restored chains whose circles grow again.

    A restored chain is a connected run of restored nodes; its *anchor* is the kept node it
    hangs from. The chain *grows again* when one of its circles is larger, by more than one
    sample spacing, than the smallest circle between it and the anchor (the anchor
    included): it has passed a narrowing into a bulge (a round head, a disc), which no tip
    does.

    Examples
    --------
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 80), dtype=bool)
    >>> mask[10:30, 10:70] = True
    >>> growing_chains(md.denoise(mask, threshold=0.05))
    0
    """
    from medial_denoise import RESTORED
    from medial_denoise._tree import chain_tops

    status, parents = np.asarray(result.status), np.asarray(result.parents)
    radii = np.asarray(result.radii)
    restored = status == RESTORED
    n = len(status)
    link = np.arange(n)
    link[restored] = parents[restored]  # up to the anchor, which links to itself
    _, neg_min = chain_tops(link, -radii)
    spacing = np.asarray(result.object_spacings)[np.asarray(result.objects)]
    grows = restored & (radii > spacing - neg_min)
    head_link = link.copy()
    first = restored & ~restored[np.maximum(parents, 0)]
    head_link[first] = np.flatnonzero(first)
    head, _ = chain_tops(head_link, np.zeros(n))
    return int(len(np.unique(head[grows])))


def axis_ends(result):
    """End nodes of the kept axis of a :class:`~medial_denoise.DenoiseResult`.

    An end is a kept node with at most one kept neighbour in the traversal tree (a root with
    a single kept child counts).

    Returns
    -------
    centers : (E, 2) ndarray of float
    radii : (E,) ndarray of float
    """
    kept = np.asarray(result.kept)
    parents = np.asarray(result.parents)
    has_parent = (parents >= 0) & kept
    children = np.bincount(parents[has_parent], minlength=len(parents))
    degree = children + has_parent
    end = kept & (degree <= 1)
    return np.asarray(result.centers)[end], np.asarray(result.radii)[end]


@dataclass(frozen=True)
class EndBranchErrors:
    """Counts of spurious ends and missing corners (see :func:`end_branch_errors`)."""

    ends: int
    spurious: int
    missing: int


def end_branch_errors(centers, radii, *, clean, corners, tolerance=1.5, allowance=0.0):
    """Count spurious end branches and missing corner branches of an axis.

    *Spurious*: an end whose circle sticks out of the clean shape by more than `tolerance`,
    i.e. ``r + s(c) > tolerance`` with ``s`` the signed distance of the centre ``c`` to the
    clean outline (positive outside): the branch feeds a noise protrusion, not the shape.
    *Missing*: a true corner farther than ``tolerance + allowance`` from every end circle
    (distance ``max(0, |corner - c| - r)``): no end branch reaches the feature.

    Parameters
    ----------
    centers : (E, 2) array_like of float
        End circle centres ``(x, y)`` (e.g. from :func:`axis_ends`).
    radii : (E,) array_like of float
    clean : shapely.Polygon or shapely.MultiPolygon
        The clean shape.
    corners : (C, 2) array_like of float
        True corners ``(x, y)``.
    tolerance : float, optional
        Slack in pixels, for the rasterisation of the clean shape.
    allowance : float or (C,) array_like of float, optional
        Extra slack per corner, e.g. :func:`tip_reach` of the clean mask (how far the
        rasterised clean shape itself stops short of the corner).

    Returns
    -------
    EndBranchErrors
        ``ends`` (E), ``spurious`` and ``missing`` counts.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> end_branch_errors([[5, 5], [10.5, 9]], [4, 1.5], clean=box(0, 0, 10, 10),
    ...                   corners=[[0, 0], [10, 10]])
    EndBranchErrors(ends=2, spurious=1, missing=1)
    """
    c = _points(centers, "centers")
    r = np.asarray(radii, dtype=float).reshape(-1)
    if len(r) != len(c):
        raise InputError(f"radii: has {len(r)} values for {len(c)} centers")
    k = _points(corners, "corners")
    if len(c) == 0:
        return EndBranchErrors(0, 0, len(k))
    pts = shapely.points(c)
    signed = shapely.distance(clean.boundary, pts)
    signed = np.where(shapely.contains(clean, pts), -signed, signed)
    spurious = int(np.count_nonzero(r + signed > tolerance))
    if len(k):
        gap = np.hypot(*(k[:, None, :] - c[None, :, :]).transpose(2, 0, 1)) - r[None, :]
        missing = int(np.count_nonzero(gap.min(axis=1) > tolerance + np.asarray(allowance)))
    else:
        missing = 0
    return EndBranchErrors(len(c), spurious, missing)


@dataclass(frozen=True, eq=False)
class Scores:
    """All metrics of one reconstruction against one ground truth (see :func:`score`).

    Attributes
    ----------
    iou, symmetric_difference, hausdorff : float
        Against the clean mask.
    noise_remaining, protrusions_remaining : float
        Fractions of noise pixels and of protrusions still present.
    tip_reach : (C,) ndarray of float
        Distance from each true corner to the reconstruction.
    tip_shortfall : (C,) ndarray of float
        ``tip_reach`` minus the tip reach of the clean mask: how much shorter than the
        rasterised clean shape each tip stops (negative: it reaches farther).
    ends, spurious_ends, missing_corners : int or None
        From :func:`end_branch_errors`; None when no ends were given.
    seconds : float or None
        Run time of the method, if given.
    """

    iou: float
    symmetric_difference: int
    hausdorff: float
    noise_remaining: float
    protrusions_remaining: float
    tip_reach: np.ndarray
    tip_shortfall: np.ndarray
    ends: int | None = None
    spurious_ends: int | None = None
    missing_corners: int | None = None
    seconds: float | None = None

    def __post_init__(self):
        for name in ("tip_reach", "tip_shortfall"):
            a = np.array(getattr(self, name), dtype=float)
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    def as_dict(self):
        """Return scalar figures as a JSON-serialisable dict (tip figures as median, max)."""

        def stat(f, a):
            return float(f(a)) if len(a) else None

        return {
            "iou": float(self.iou),
            "symmetric_difference": int(self.symmetric_difference),
            "hausdorff": float(self.hausdorff),
            "noise_remaining": float(self.noise_remaining),
            "protrusions_remaining": float(self.protrusions_remaining),
            "tip_reach_median": stat(np.median, self.tip_reach),
            "tip_shortfall_median": stat(np.median, self.tip_shortfall),
            "tip_shortfall_max": stat(np.max, self.tip_shortfall),
            "corners": len(self.tip_reach),
            "ends": self.ends,
            "spurious_ends": self.spurious_ends,
            "missing_corners": self.missing_corners,
            "seconds": self.seconds,
        }


def score(reconstruction, truth, *, ends=None, tolerance=1.5, seconds=None):
    """Score a reconstruction against a synthetic ground truth.

    Parameters
    ----------
    reconstruction : (H, W) array_like of bool
        On the grid of ``truth``.
    truth : medial_denoise.synthetic.SyntheticShape
    ends : ((E, 2), (E,)) tuple of array_like, optional
        End circle centres and radii of the method's final axis, for the end-branch counts.
    tolerance : float, optional
        See :func:`end_branch_errors`; the corner allowance is the clean mask's tip reach.
    seconds : float, optional
        Run time to record.

    Returns
    -------
    Scores

    Examples
    --------
    >>> from medial_denoise.synthetic import make_synthetic
    >>> s = make_synthetic("star", resolution=96, count=4, size=4, rng=0)
    >>> sc = score(s.clean_mask, s)
    >>> sc.iou, sc.noise_remaining, float(abs(sc.tip_shortfall).max())
    (1.0, 0.0, 0.0)
    """
    rec = _mask(reconstruction, "reconstruction", truth.clean_mask.shape)
    base = tip_reach(truth.clean_mask, truth.corners)
    reach = tip_reach(rec, truth.corners)
    errors = None
    if ends is not None:
        errors = end_branch_errors(
            ends[0],
            ends[1],
            clean=truth.clean,
            corners=truth.corners,
            tolerance=tolerance,
            allowance=base,
        )
    return Scores(
        iou=iou(rec, truth.clean_mask),
        symmetric_difference=symmetric_difference_area(rec, truth.clean_mask),
        hausdorff=hausdorff(rec, truth.clean_mask),
        noise_remaining=noise_remaining(rec, truth.noise_mask),
        protrusions_remaining=protrusions_remaining(rec, truth.protrusion_labels),
        tip_reach=reach,
        tip_shortfall=reach - base,
        ends=None if errors is None else errors.ends,
        spurious_ends=None if errors is None else errors.spurious,
        missing_corners=None if errors is None else errors.missing,
        seconds=seconds,
    )


def longest_reach(result):
    """Largest distance from a restored node to the kept node its chain hangs from.

    Examples
    --------
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 80), dtype=bool)
    >>> mask[10:30, 10:70] = True
    >>> 0 < longest_reach(md.denoise(mask, threshold=0.05)) < 20
    True
    """
    from medial_denoise import KEPT, RESTORED

    status, parents = np.asarray(result.status), np.asarray(result.parents)
    kept = status == KEPT
    restored = np.flatnonzero(status == RESTORED)
    anchor = parents[restored].copy()
    while (~kept[anchor]).any():
        up = ~kept[anchor]
        anchor[up] = parents[anchor[up]]
    centers = np.asarray(result.centers)
    return float(np.hypot(*(centers[restored] - centers[anchor]).T).max(initial=0.0))
