"""Denoise one input with many objects on several workers: split by object, then merge.

Objects are independent in :func:`medial_denoise.denoise`: each is triangulated and
traversed on its own, and the arrays of an axis are those of its objects one after another.
So the work goes to the workers in two rounds:

1. *Contours* (masks only; the costliest part of sampling): the mask's tile rows are cut
   into bands, each band (bit-packed) is traced on a worker, and the pieces are joined in
   band order here, which gives exactly the loops of one tracing of the whole mask. The
   loops are then sampled, and cleared of specks (objects are compared with each other),
   here.
2. *Axes*: the boundary is cut into *parts* of consecutive objects, the axis of each part is
   built on a worker (the costly stage), and the parts' axes are concatenated again (node,
   sample and object ids shifted by the sizes of the parts before). Subtree areas are
   prefix sums over the whole preorder, so their last bits depend on the objects before;
   they are summed again over the merged axis, and the cheap pruning and restoration run on
   it here.

The result equals the one-process result (``==``, every array the same), because the
contours are the same and the object order is the boundary's order in both.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import shapely

__all__ = ["denoise_split", "merge_axes", "split_by_object"]


def split_by_object(boundary, *, parts):
    """Cut a sampled boundary into up to `parts` boundaries of consecutive objects.

    The cuts balance the number of boundary samples (the cost of a part grows with it).

    Parameters
    ----------
    boundary : medial_denoise.Boundary
        From :func:`medial_denoise.sample_boundary`.
    parts : int
        How many parts at most (>= 1); never more than the number of objects.

    Returns
    -------
    list of medial_denoise.Boundary
        Their objects, in order, are those of `boundary`.

    Examples
    --------
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((20, 40), dtype=bool)
    >>> mask[5:15, 3:12] = mask[5:15, 15:24] = mask[5:15, 28:37] = True
    >>> [b.n_objects for b in split_by_object(md.sample_boundary(mask), parts=2)]
    [2, 1]
    """
    from ..errors import InputError

    if int(parts) != parts or parts < 1:
        raise InputError(f"parts must be an integer of 1 or more, got {parts!r}")
    k = boundary.n_objects
    cost = np.array([sum(len(loop) for loop in obj) for obj in boundary.loops], dtype=float)
    cum = np.cumsum(cost)
    targets = cum[-1] * np.arange(1, min(int(parts), k)) / min(int(parts), k)
    cuts = np.unique(np.concatenate([[0], np.searchsorted(cum, targets) + 1, [k]]))
    cuts = cuts[(cuts >= 0) & (cuts <= k)]
    out = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        out.append(
            dataclasses.replace(
                boundary,
                loops=boundary.loops[a:b],
                spacings=boundary.spacings[a:b],
                polygons=boundary.polygons[a:b],
                pixels=None if boundary.pixels is None else boundary.pixels[a:b],
                removed=None,  # what speck removal took out is the whole boundary's record
            )
        )
    return out


def _shift(a, by):
    """`a` + `by`, keeping -1 (none) as it is."""
    return np.where(a >= 0, a + by, a)


def merge_axes(axes, boundary):
    """Concatenate the axes of consecutive parts of `boundary` into the axis of the whole.

    Parameters
    ----------
    axes : sequence of medial_denoise.Axis
        ``build_axis(part)`` for each part of ``split_by_object(boundary, ...)``, in order.
    boundary : medial_denoise.Boundary
        The whole boundary.

    Returns
    -------
    medial_denoise.Axis
        Equal, array for array, to ``build_axis(boundary)``.

    Examples
    --------
    Three rectangles in two parts, built apart and merged: the whole's axis, node for node.

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((20, 40), dtype=bool)
    >>> mask[5:15, 3:12] = mask[5:15, 15:24] = mask[5:15, 28:37] = True
    >>> boundary = md.sample_boundary(mask)
    >>> parts = split_by_object(boundary, parts=2)
    >>> axis = merge_axes([md.build_axis(part) for part in parts], boundary)
    >>> whole = md.build_axis(boundary)
    >>> axis.n_nodes, axis.roots.tolist()
    (105, [9, 43, 78])
    >>> fields = ("centers", "radii", "parents", "roots", "subtree_areas")
    >>> all(np.array_equal(getattr(axis, f), getattr(whole, f)) for f in fields)
    True
    """
    from .._tree import subtree_sums
    from ..axis import Axis

    nodes = np.cumsum([0] + [a.n_nodes for a in axes])[:-1]
    samples = np.cumsum([0] + [len(a.samples) for a in axes])[:-1]
    objects = np.cumsum([0] + [len(a.roots) for a in axes])[:-1]

    def cat(name, shift=None):
        arrays = [getattr(a, name) for a in axes]
        if shift is not None:
            arrays = [_shift(x, s) for x, s in zip(arrays, shift, strict=True)]
        return np.concatenate(arrays)

    axis = Axis(
        boundary=boundary,
        samples=cat("samples"),
        sample_objects=cat("sample_objects", objects),
        triangles=cat("triangles", samples),
        neighbors=cat("neighbors", nodes),
        centers=cat("centers"),
        radii=cat("radii"),
        clipped=cat("clipped"),
        triangle_areas=cat("triangle_areas"),
        objects=cat("objects", objects),
        parents=cat("parents", nodes),
        gradients=cat("gradients"),
        subtree_areas=subtree_sums(
            cat("triangle_areas"), cat("preorder", nodes), cat("position", nodes), cat("sizes")
        ),
        protected=cat("protected"),
        cycle_edges=cat("cycle_edges", nodes).reshape(-1, 2),
        roots=cat("roots", nodes),
        object_areas=cat("object_areas"),
        unprocessed=tuple(
            int(k + o) for a, o in zip(axes, objects, strict=True) for k in a.unprocessed
        ),  # fmt: skip
        preorder=cat("preorder", nodes),
        position=cat("position", nodes),
        sizes=cat("sizes"),
    )
    return axis


def denoise_split(shape, *, jobs=2, scheduler=None, pool=None, parts=None, **options):
    """:func:`medial_denoise.denoise` of one input, its objects spread over workers.

    Parameters
    ----------
    shape : (H, W) array_like or shapely.MultiPolygon
        A mask with several objects, or a multi-polygon; see :func:`medial_denoise.denoise`.
    jobs : int, optional
        Local worker processes (1: in this process), started for this call.
    scheduler : str, optional
        A Dask scheduler's address instead.
    pool : concurrent.futures.Executor, optional
        Worker processes already started (e.g. a ``ProcessPoolExecutor`` kept for many
        inputs) instead; `jobs` then only sets the default `parts`.
    parts : int, optional
        How many parts to cut the objects (and the mask's rows, for contours) into; default
        ``4 * jobs`` (for balance).
    **options
        The keyword options of :func:`medial_denoise.denoise`.

    Returns
    -------
    DenoiseResult
        Equal (``==``) to ``medial_denoise.denoise(shape, **options)``.

    Examples
    --------
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((20, 40), dtype=bool)
    >>> mask[5:15, 3:12] = mask[5:15, 15:24] = mask[5:15, 28:37] = True
    >>> denoise_split(mask, jobs=1, threshold=0.01) == md.denoise(mask, threshold=0.01)
    True
    """
    from ..boundary import _from_mask, _looks_like_image, sample_boundary
    from ..options import DenoiseOptions
    from ..pruning import _object_thresholds, _prune
    from ..restoration import _restore
    from ..result import DenoiseResult
    from ..specks import _remove
    from .executors import workers

    opts = DenoiseOptions(**options)
    n = 4 * max(1, jobs) if parts is None else parts
    if isinstance(n, bool) or int(n) != n or n < 1:
        from ..errors import InputError

        raise InputError(f"parts must be an integer of 1 or more, got {parts!r}")
    with workers(jobs=jobs, scheduler=scheduler, pool=pool) as run:
        if not isinstance(shape, shapely.Geometry) and (
            isinstance(shape, np.ndarray) or _looks_like_image(shape)
        ):
            trace = functools.partial(_trace_on_workers, run=run, bands=int(n))
            boundary = _from_mask(np.asarray(shape), opts.spacing, opts.connectivity, trace)
        else:
            boundary = sample_boundary(shape, spacing=opts.spacing, connectivity=opts.connectivity)
        if opts.remove_specks or opts.fill_holes:  # compares objects with each other: here
            boundary = _remove(
                boundary, opts.threshold, opts.threshold_area, opts.remove_specks,
                opts.fill_holes,
            )  # fmt: skip
        pieces = split_by_object(boundary, parts=int(n))
        axes = run(_part_axis, pieces)
    axis = merge_axes(axes, boundary)
    thresholds = _object_thresholds(axis, opts.threshold, opts.threshold_area)
    kept = _prune(axis, thresholds)
    restored = None
    if opts.restore:
        restored = _restore(axis, kept, opts, thresholds)
    return DenoiseResult.from_stages(axis, kept, restored, opts)


def _trace_on_workers(mask, *, connectivity, run, bands):
    """:func:`medial_denoise._contours.contour_loops` of `mask`, its bands traced by `run`."""
    from .._contours import join_bands, tile_bands

    items = [
        (np.packbits(mask[lo:hi] != 0, axis=1), mask.shape, band, connectivity)
        for band in tile_bands(mask.shape, bands)
        for lo, hi, _ in [band]
    ]
    return join_bands(run(_trace_band, items))


def _trace_band(item):
    """``(packed rows, shape, band, connectivity)`` -> the traced band: the worker's side."""
    from .._contours import trace_band

    packed, shape, band, connectivity = item
    rows = np.unpackbits(packed, axis=1, count=shape[1])
    return trace_band(rows, band, shape=shape, connectivity=connectivity)


def _part_axis(part):
    """``build_axis(part)``: the worker's side."""
    from ..axis import build_axis

    return build_axis(part)
