"""Even-odd scan-line fill of a region given by its boundary segments, on a pixel grid.

Pixel ``(row, col)`` stands for its centre ``(x, y) = (col, row)``. A segment ``a -> b``
*crosses* row ``r`` when ``r`` lies in the half-open range ``[min(ay, by), max(ay, by))``, at
``x = ax + (r - ay) (bx - ax) / (by - ay)``; each crossing toggles the pixels from column
``ceil(x)`` to the end of the row. So a pixel is set when a ray from its centre to the left
(centre included) crosses the boundary an odd number of times: for closed, non-crossing
rings that is the interior, plus the centres exactly on a left or top edge. Horizontal
segments never cross a row, and a vertex on a row is counted once. The cost is proportional
to the number of (segment, row) crossings, not to the number of pixels.
"""

import numpy as np

__all__ = ["crossings", "scanline_fill"]


def crossings(a, b, height):
    """Where segments ``a -> b`` cross the rows ``0 .. height - 1``.

    Parameters
    ----------
    a, b : (S, 2) ndarray of float
        Start and end ``(x, y)`` of each segment, in pixel coordinates.
    height : int
        Number of rows.

    Returns
    -------
    rows : (K,) ndarray of int
        The row of each crossing, grouped by segment.
    x : (K,) ndarray of float
        Its column coordinate.

    Examples
    --------
    >>> import numpy as np
    >>> rows, x = crossings(np.array([[0.0, 0.5]]), np.array([[2.0, 2.5]]), 5)
    >>> rows.tolist(), x.tolist()
    ([1, 2], [0.5, 1.5])
    """
    y0 = np.minimum(a[:, 1], b[:, 1])
    y1 = np.maximum(a[:, 1], b[:, 1])
    r0 = np.clip(np.ceil(y0), 0, height).astype(np.int64)
    r1 = np.clip(np.ceil(y1), 0, height).astype(np.int64)
    count = np.maximum(r1 - r0, 0)
    seg = np.repeat(np.arange(len(a)), count)
    rows = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count) + r0[seg]
    ax, ay, bx, by = a[seg, 0], a[seg, 1], b[seg, 0], b[seg, 1]
    return rows, ax + (rows - ay) * (bx - ax) / (by - ay)


def scanline_fill(out, a, b):
    """Even-odd fill, in place, of the region bounded by segments ``a -> b``.

    Parameters
    ----------
    out : (H, W) ndarray of bool
        Must be all False: crossings toggle it and a running XOR along each row fills it,
        so no second image-sized array is needed.
    a, b : (S, 2) ndarray of float
        Start and end ``(x, y)`` of each segment, in pixel coordinates; their order and
        direction do not matter.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0.5, 0.5], [2.5, 0.5], [2.5, 1.5], [0.5, 1.5]])
    >>> out = np.zeros((3, 4), dtype=bool)
    >>> scanline_fill(out, square, np.roll(square, -1, axis=0))
    >>> out.astype(int).tolist()
    [[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]]
    """
    H, W = out.shape
    rows, x = crossings(a, b, H)
    cols = np.clip(np.ceil(x), 0, W).astype(np.int64)
    inside = cols < W
    flat = rows[inside] * W + cols[inside]
    ids, counts = np.unique(flat, return_counts=True)
    flat_out = out.reshape(-1)
    flat_out[ids[counts % 2 == 1]] = True
    np.logical_xor.accumulate(out, axis=1, out=out)
