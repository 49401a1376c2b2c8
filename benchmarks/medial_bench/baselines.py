"""Skeleton baselines: scikit-image skeletons pruned by branch length with skan.

What a user would otherwise do: skeletonise the mask (``skimage.morphology.skeletonize`` or
``medial_axis``), remove *end branches* (skeleton paths from a junction to an end point)
shorter than a length ``L`` with skan, repeat until none is left, and rebuild the shape from
the distance transform: a pixel ``q`` is in the reconstruction when ``|q - p| < D(p)`` for a
skeleton pixel ``p``, with ``D`` the Euclidean distance from a pixel centre to the nearest
background pixel centre. To compare with an area threshold ``t`` (a fraction of the area
``A``), use ``L = sqrt(t * A)``, the side of a square of the threshold area
(:func:`length_for_threshold`).

scikit-image and skan are imported when a function runs; skan is a ``test``/``bench`` extra,
not a runtime dependency of medial-denoise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from medial_denoise._arrays import read_only
from medial_denoise.errors import InputError

__all__ = [
    "BaselineResult",
    "length_for_threshold",
    "prune_skeleton",
    "reconstruct_from_skeleton",
    "skeleton_baseline",
    "skeleton_ends",
    "skeletonize_mask",
]

METHODS = ("skeletonize", "medial_axis")
_MAX_OFFSETS = 4_000_000  # points x disc offsets handled at once by the reconstruction


@dataclass(frozen=True, eq=False)
class BaselineResult:
    """The output of :func:`skeleton_baseline` (arrays read-only, ``E`` ends).

    Attributes
    ----------
    method : {'skeletonize', 'medial_axis'}
    min_branch_length : float
        End branches shorter than this were pruned (pixels).
    skeleton : (H, W) ndarray of bool
        The pruned skeleton.
    distance : (H, W) ndarray of float
        Distance transform of the input mask.
    mask : (H, W) ndarray of bool
        Reconstruction from the pruned skeleton and the distance transform.
    end_centers : (E, 2) ndarray of float
        Skeleton end points ``(x, y)`` (pixels with at most one skeleton neighbour).
    end_radii : (E,) ndarray of float
        Distance transform at the end points.
    """

    method: str
    min_branch_length: float
    skeleton: np.ndarray
    distance: np.ndarray
    mask: np.ndarray
    end_centers: np.ndarray
    end_radii: np.ndarray

    def __post_init__(self):
        for name in ("skeleton", "distance", "mask", "end_centers", "end_radii"):
            object.__setattr__(self, name, read_only(getattr(self, name)))


def length_for_threshold(threshold, area):
    """Branch length matching an area threshold: ``sqrt(threshold * area)``.

    Examples
    --------
    >>> length_for_threshold(0.01, 10000.0)
    10.0
    """
    if threshold < 0 or area < 0:
        raise InputError(f"threshold, area: must be >= 0, got {threshold}, {area}")
    return float(np.sqrt(threshold * area))


def _path_ends(skel):
    """Degrees at the first and last pixel of every skan path."""
    indptr, indices = skel.paths.indptr, skel.paths.indices
    return skel.degrees[indices[indptr[:-1]]], skel.degrees[indices[indptr[1:] - 1]]


def prune_skeleton(skeleton, *, min_length, max_rounds=50):
    """Remove end branches shorter than `min_length` with skan, until none is left.

    An end branch is a skan path from a junction (degree > 2) to an end point (degree 1).
    Paths between two end points are never removed, and when every path of a skeleton
    component is a short end branch the longest stays, so objects survive.

    Parameters
    ----------
    skeleton : (H, W) array_like of bool
    min_length : float
        Pixels; 0 keeps everything.
    max_rounds : int, optional
        Upper bound on the prune-and-rebuild rounds.

    Returns
    -------
    (H, W) ndarray of bool

    Examples
    --------
    >>> import numpy as np
    >>> sk = np.zeros((9, 9), bool)
    >>> sk[4, 1:8] = True; sk[2:4, 4] = True   # a T with a 2-pixel stem
    >>> int(prune_skeleton(sk, min_length=3).sum())
    7
    """
    image = np.array(skeleton, dtype=bool)
    if image.ndim != 2:
        raise InputError(f"skeleton: must be 2-D, got shape {image.shape}")
    if min_length < 0:
        raise InputError(f"min_length: must be >= 0, got {min_length}")
    if min_length == 0 or np.count_nonzero(image) < 3:
        return image
    from scipy.ndimage import label
    from skan import Skeleton

    for _ in range(max_rounds):
        if np.count_nonzero(image) < 3:
            break
        skel = Skeleton(image)
        d0, d1 = _path_ends(skel)
        lengths = skel.path_lengths()
        cut = (np.minimum(d0, d1) == 1) & (np.maximum(d0, d1) > 2) & (lengths < min_length)
        if not cut.any():
            break
        labels, _ = label(image, structure=np.ones((3, 3)))
        first = skel.coordinates[skel.paths.indices[skel.paths.indptr[:-1]]]
        comp = labels[tuple(np.rint(first).astype(int).T)]
        for c in np.unique(comp[cut]):
            on = comp == c
            if cut[on].all():  # keep the longest path of an all-short component
                cut[np.flatnonzero(on)[np.argmax(lengths[on])]] = False
        if not cut.any():
            break
        image = np.asarray(skel.prune_paths(np.flatnonzero(cut)).skeleton_image, dtype=bool)
    return image


def reconstruct_from_skeleton(skeleton, distance):
    """Union of the open discs ``|q - p| < distance[p]`` over the skeleton pixels ``p``.

    Parameters
    ----------
    skeleton : (H, W) array_like of bool
    distance : (H, W) array_like of float

    Returns
    -------
    (H, W) ndarray of bool

    Examples
    --------
    >>> import numpy as np
    >>> sk = np.zeros((5, 5), bool); sk[2, 2] = True
    >>> d = np.full((5, 5), 1.5)
    >>> int(reconstruct_from_skeleton(sk, d).sum())
    9
    """
    sk = np.asarray(skeleton, dtype=bool)
    dist = np.asarray(distance, dtype=float)
    if sk.ndim != 2 or dist.shape != sk.shape:
        raise InputError(
            f"skeleton, distance: need equal 2-D shapes, got {sk.shape}, {dist.shape}"
        )
    h, w = sk.shape
    out = np.zeros((h, w), dtype=bool)
    rows, cols = np.nonzero(sk)
    rad = dist[rows, cols]
    for r in np.unique(rad[rad > 0]):
        n = int(np.ceil(r))
        dy, dx = np.mgrid[-n : n + 1, -n : n + 1]
        inside = dy**2 + dx**2 < r * r - 1e-9 * max(r * r, 1.0)  # open disc, despite rounding
        dy, dx = dy[inside], dx[inside]
        sel = np.flatnonzero(rad == r)
        step = max(1, _MAX_OFFSETS // len(dy))
        for s in range(0, len(sel), step):
            part = sel[s : s + step]
            rr = (rows[part, None] + dy[None, :]).ravel()
            cc = (cols[part, None] + dx[None, :]).ravel()
            ok = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
            out[rr[ok], cc[ok]] = True
    return out


def skeleton_ends(skeleton, distance):
    """End points of a skeleton and the distance transform there.

    An end point is a skeleton pixel with at most one skeleton pixel among its 8 neighbours.

    Returns
    -------
    centers : (E, 2) ndarray of float
        ``(x, y)`` = ``(col, row)``.
    radii : (E,) ndarray of float
    """
    from scipy.ndimage import convolve

    sk = np.asarray(skeleton, dtype=bool)
    nb = convolve(sk.astype(np.uint8), np.ones((3, 3), np.uint8), mode="constant") - sk
    rows, cols = np.nonzero(sk & (nb <= 1))
    return np.column_stack([cols, rows]).astype(float), np.asarray(distance)[rows, cols]


def skeletonize_mask(mask, *, method="medial_axis", rng=0):
    """Skeleton and distance transform of a mask, with scikit-image.

    Parameters
    ----------
    mask : (H, W) array_like
        Non-zero pixels are the shape.
    method : {'skeletonize', 'medial_axis'}, optional
        The scikit-image skeleton.
    rng : int or numpy.random.Generator, optional
        Tie-breaking seed of ``medial_axis`` (fixed by default so results repeat).

    Returns
    -------
    skeleton : (H, W) ndarray of bool
    distance : (H, W) ndarray of float
        Distance from each pixel centre to the nearest background pixel centre (outside the
        raster counts as background).
    """
    from scipy.ndimage import distance_transform_edt
    from skimage.morphology import medial_axis, skeletonize

    if method not in METHODS:
        raise InputError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
    m = np.array(mask) != 0  # a writable copy: scikit-image rejects read-only buffers
    if m.ndim != 2:
        raise InputError(f"mask: must be 2-D, got shape {m.shape}")
    dist = distance_transform_edt(np.pad(m, 1))[1:-1, 1:-1]
    skel = skeletonize(m) if method == "skeletonize" else medial_axis(m, rng=rng)
    return np.asarray(skel, dtype=bool), dist


def skeleton_baseline(mask, *, method="medial_axis", min_branch_length=0.0, rng=0):
    """Skeletonise a mask, prune short end branches with skan, rebuild the shape.

    Parameters
    ----------
    mask : (H, W) array_like
        Non-zero pixels are the shape.
    method : {'skeletonize', 'medial_axis'}, optional
        The scikit-image skeleton.
    min_branch_length : float, optional
        End branches shorter than this (pixels, skan path length) are pruned.
    rng : int or numpy.random.Generator, optional
        Tie-breaking seed of ``medial_axis``.

    Returns
    -------
    BaselineResult

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((30, 40), bool); m[5:25, 5:35] = True
    >>> res = skeleton_baseline(m, method="medial_axis", min_branch_length=0)
    >>> bool(res.mask[15, 20]), bool(res.mask[0, 0])
    (True, False)
    """
    skel, dist = skeletonize_mask(mask, method=method, rng=rng)
    skel = prune_skeleton(skel, min_length=float(min_branch_length))
    centers, radii = skeleton_ends(skel, dist)
    return BaselineResult(
        method=method,
        min_branch_length=float(min_branch_length),
        skeleton=skel,
        distance=dist,
        mask=reconstruct_from_skeleton(skel, dist),
        end_centers=centers,
        end_radii=radii,
    )
