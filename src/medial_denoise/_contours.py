"""Sub-pixel contours of a binary mask, traced in horizontal strips to bound memory.

``skimage.measure.find_contours`` converts its whole input to float64 (8 bytes a pixel). Here
the zero-padded mask is cut into strips of rows that overlap by one row, so that every 2x2
cell of marching squares lies in exactly one strip; each strip is traced on its own, and the
contour pieces that leave a strip through its shared row are joined end to start (their end
points are computed from the same two pixels, so they match exactly). Memory is one strip of
float64 instead of the whole image.

Loops come out in ``(x, y) = (col, row)`` without a repeated closing point; outer loops have
positive signed area and holes negative, and each loop starts at its smallest ``(y, x)``
vertex so that the result does not depend on where the strips were cut.
"""

import numpy as np

__all__ = ["mask_contours"]


def _canonical(ring):
    y, x = ring[:, 1], ring[:, 0]
    low = np.flatnonzero(y == y.min())
    start = low[np.argmin(x[low])]
    return np.roll(ring, -start, axis=0)


def mask_contours(mask, *, connectivity=2, strip_rows=1024):
    """Closed sub-pixel contours (level 0.5) of the non-zero pixels of `mask`.

    Parameters
    ----------
    mask : (H, W) ndarray
        Non-zero pixels are the object.
    connectivity : {1, 2}, optional
        2: diagonally touching object pixels are joined ('high' values fully connected).
    strip_rows : int, optional
        Rows per strip.

    Returns
    -------
    list of (M, 2) ndarray of float
    """
    from skimage.measure import find_contours

    H, W = mask.shape
    fully = "high" if connectivity == 2 else "low"
    padded_rows = H + 2
    cuts = list(range(0, padded_rows - 1, strip_rows)) + [padded_rows - 1]
    closed, pieces = [], []
    for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
        buf = np.zeros((hi - lo + 1, W + 2), dtype=np.float64)
        a, b = max(lo, 1), min(hi, H)  # padded rows holding mask rows a-1 .. b-1
        if a <= b:
            buf[a - lo : b - lo + 1, 1:-1] = mask[a - 1 : b] != 0
        for c in find_contours(buf, 0.5, fully_connected=fully):
            xy = np.column_stack([c[:, 1] - 1.0, c[:, 0] + (lo - 1.0)])
            if len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
                closed.append(xy[:-1])
            else:
                pieces.append(xy)
    closed.extend(_stitch(pieces))
    return [_canonical(r) for r in closed if len(r) >= 3]


def _stitch(pieces):
    """Join open pieces whose end is another's start into closed loops."""
    starts = {tuple(p[0]): i for i, p in enumerate(pieces)}
    used = np.zeros(len(pieces), dtype=bool)
    loops = []
    for i in range(len(pieces)):
        if used[i]:
            continue
        parts, j = [], i
        while not used[j]:
            used[j] = True
            parts.append(pieces[j][:-1])
            j = starts[tuple(pieces[j][-1])]
        loops.append(np.concatenate(parts))
    return loops
