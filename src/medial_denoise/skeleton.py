"""The kept axis as lines in input coordinates, and as a one-pixel-wide skeleton image.

:func:`axis_lines` gives the branches of the kept axis (:mod:`medial_denoise.branch_table`)
as a ``shapely.MultiLineString`` through the circle centres, in input coordinates.

:func:`skeleton_image` draws the kept axis on a pixel grid, for tools that take skeleton
images (skan, scikit-image): the input's grid for an image input, else a raster transform
(:mod:`medial_denoise.io.raster`, by default the grid of ``STEM.mask.png``). It is made in
three steps:

1. every edge of the kept axis graph is drawn as an 8-connected digital line between the
   pixels nearest to its two circle centres, keeping only pixels of the reconstructed mask
   (the centres lie in their circles, so the lines stay inside the shape);
2. holes of the drawing that hold no background pixel of the mask are filled: they are
   small pockets where axis edges run closer than a pixel, not holes of the shape;
3. the drawing is thinned with :func:`skimage.morphology.skeletonize`, which keeps its
   topology.

So the skeleton is one pixel wide and 8-connected, lies inside the mask, and has the axis's
topology: one component per object and one loop per hole the kept axis goes around (as long
as the shape is not thinner than a pixel on that grid, and objects are more than a pixel
apart).
"""

from __future__ import annotations

import numpy as np

__all__ = ["axis_lines", "skeleton_image", "digital_lines"]


def axis_lines(result):
    """Return the kept axis as a MultiLineString, one line per branch, in input coordinates.

    Parameters
    ----------
    result : DenoiseResult

    Returns
    -------
    shapely.MultiLineString
        The branches of :func:`~medial_denoise.branch_table.kept_branches` in order, each
        through its circle centres ``(x, y)`` (a loop is a closed line). Branches of a single
        node (an object whose kept axis is one circle) are left out.

    Examples
    --------
    >>> import numpy as np, medial_denoise as md
    >>> mask = np.zeros((30, 80), dtype=bool)
    >>> mask[5:25, 5:75] = True
    >>> lines = axis_lines(md.denoise(mask))
    >>> len(lines.geoms), round(max(g.length for g in lines.geoms))
    (5, 50)
    """
    import shapely

    from .branch_table import kept_branches

    branches = [b for b in kept_branches(result) if len(b) >= 2]
    if not branches:
        return shapely.MultiLineString()
    flat = np.concatenate(branches)
    index = np.repeat(np.arange(len(branches)), [len(b) for b in branches])
    lines = shapely.linestrings(result.centers[flat], indices=index)
    return shapely.MultiLineString(list(lines))


def digital_lines(p, q):
    """Pixels of 8-connected digital lines from ``p[i]`` to ``q[i]`` (integer endpoints).

    Parameters
    ----------
    p, q : (E, 2) ndarray of int
        Line ends as ``(row, col)``.

    Returns
    -------
    (M, 2) ndarray of int
        ``(row, col)`` of every pixel of every line (repeats possible).

    Examples
    --------
    >>> digital_lines(np.array([[0, 0]]), np.array([[2, 4]])).tolist()
    [[0, 0], [1, 1], [1, 2], [2, 3], [2, 4]]
    """
    p = np.asarray(p, dtype=np.int64).reshape(-1, 2)
    q = np.asarray(q, dtype=np.int64).reshape(-1, 2)
    steps = np.abs(q - p).max(axis=1)
    count = steps + 1
    line = np.repeat(np.arange(len(p)), count)
    k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    t = k / np.maximum(steps, 1)[line]
    # Round half away from the start, the same whichever way a line is drawn from p.
    pts = p[line] + np.floor((q - p)[line] * t[:, None] + 0.5)
    return pts.astype(np.int64)


def _grid_pixels(result, xy, grid):
    """``(row, col)`` of the pixels nearest to points ``(x, y)`` of the result."""
    if grid is None:
        return np.floor(xy[:, ::-1] + 0.5).astype(np.int64)
    from .io.raster import pixel_coordinates

    return np.floor(pixel_coordinates(xy, grid)[:, ::-1] + 0.5).astype(np.int64)


def _fill_pockets(drawing, mask):
    """Fill the holes of `drawing` (8-connected) that hold no pixel outside `mask`."""
    from scipy import ndimage

    pad = np.pad(drawing, 1)
    outside = np.pad(~mask, 1, constant_values=True)
    labels, n = ndimage.label(~pad)  # 4-connected background of an 8-connected drawing
    open_ = np.zeros(n + 1, dtype=bool)
    open_[labels[outside & ~pad]] = True
    open_[0] = True
    return (pad | ~open_[labels])[1:-1, 1:-1]


def skeleton_image(result, *, grid=None, y_down=False):
    """Draw the kept axis as a one-pixel-wide, 8-connected skeleton image.

    Parameters
    ----------
    result : DenoiseResult
    grid : dict, optional
        For a geometry input, the raster transform to draw on, either orientation (default:
        the grid fitted to the sampled boundary, :func:`~medial_denoise.io.raster.raster_grid`,
        row 0 at the largest ``y``; :func:`~medial_denoise.io.write_outputs` passes that of
        ``STEM.mask.png``, row 0 at the smallest ``y`` for an SVG input). Not allowed for an
        image input, which uses its own grid.
    y_down : bool, optional
        For a geometry input without `grid`: fit the default grid with row 0 at the
        smallest ``y``, as :func:`~medial_denoise.io.write_outputs` does for an SVG input
        (whose ``y`` points down), so the image shows the drawing the way up it is drawn.
        Not allowed with `grid` (whose affine already says it) or for an image input.

    Returns
    -------
    (H, W) ndarray of bool
        True on skeleton pixels; see the module docstring for how it is made.

    Raises
    ------
    InputError
        When `grid` or `y_down` is given for an image input, or both are given.

    Examples
    --------
    >>> import numpy as np, medial_denoise as md
    >>> from skimage.measure import euler_number
    >>> from medial_denoise.samples import load_sample
    >>> skel = skeleton_image(md.denoise(load_sample("holes")))
    >>> int(euler_number(skel, connectivity=2))   # one component with two loops
    -1
    """
    from skimage.morphology import skeletonize

    from .errors import InputError

    if result.mask is not None:
        if grid is not None or y_down:
            raise InputError("skeleton_image: grid= and y_down= are only for geometry inputs")
        mask = np.asarray(result.mask)
    else:
        from .io.raster import rasterize_geometry

        if grid is not None and y_down:
            raise InputError("skeleton_image: give grid= or y_down=, not both")
        if grid is None:
            grid = _default_grid(result, y_down=bool(y_down))
        mask = rasterize_geometry(result.geometry, grid)
    h, w = mask.shape
    edges = result.edges()
    lone = np.flatnonzero(
        result.kept & (np.bincount(edges.ravel(), minlength=len(result.kept)) == 0)
    )
    kept = np.flatnonzero(result.kept)  # the only nodes drawn (edges join kept nodes)
    pix = np.zeros((len(result.kept), 2), dtype=np.int64)
    pix[kept] = _grid_pixels(result, np.asarray(result.centers)[kept], grid)
    pts = np.concatenate([digital_lines(pix[edges[:, 0]], pix[edges[:, 1]]), pix[lone]])
    inside = (pts[:, 0] >= 0) & (pts[:, 0] < h) & (pts[:, 1] >= 0) & (pts[:, 1] < w)
    drawing = np.zeros((h, w), dtype=bool)
    drawing[pts[inside, 0], pts[inside, 1]] = True
    drawing &= mask
    return skeletonize(_fill_pockets(drawing, mask))


def _default_grid(result, *, y_down=False):
    from .io.raster import raster_grid

    xy = np.concatenate([np.reshape(r, (-1, 2)) for obj in result.loops for r in obj])
    return raster_grid((*xy.min(axis=0), *xy.max(axis=0)), y_down=y_down)
