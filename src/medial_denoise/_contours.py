"""Sub-pixel contours of a binary mask, traced in tiles to bound memory and time.

``skimage.measure.find_contours`` converts its whole input to float64 (8 bytes a pixel), which
is most of its cost and of its memory. Here the zero-padded mask is cut into square tiles that
overlap by one row and one column, so that every 2x2 cell of marching squares lies in exactly
one tile; tiles of one value (no boundary) are skipped without conversion, the others are
traced on their own, and the contour pieces that leave a tile are joined end to start (the
end points are computed from the same two pixels, so they match exactly).

Loops come out in ``(x, y) = (col, row)`` without a repeated closing point; outer loops have
positive signed area and holes negative, and each loop starts at its smallest ``(y, x)``
vertex so that the result does not depend on where the tiles were cut.
"""

import numpy as np

__all__ = ["contour_loops", "mask_contours"]


def _canonical(xy, starts):
    """Roll every loop of a flat array so that it starts at its smallest ``(y, x)`` vertex.

    ``xy[starts[i]:starts[i + 1]]`` is loop ``i``. Ties (repeated vertices) go to the first
    occurrence.
    """
    lengths = np.diff(starts)
    ring = np.repeat(np.arange(len(lengths)), lengths)
    order = np.lexsort((np.arange(len(xy)), xy[:, 0], xy[:, 1], ring))
    first = order[starts[:-1]] - starts[:-1]  # offset of each loop's start vertex
    local = np.arange(len(xy)) - starts[ring]
    return xy[starts[ring] + (local + first[ring]) % lengths[ring]]


def _cuts(n, tile):
    return list(range(0, n - 1, tile)) + [n - 1]


def _offsets(lengths):
    return np.concatenate([[0], np.cumsum(lengths, dtype=np.int64)])


def contour_loops(mask, *, connectivity=2, tile=512):
    """Closed sub-pixel contours (level 0.5) of the non-zero pixels of `mask`, flat.

    Parameters
    ----------
    mask : (H, W) ndarray
        Non-zero pixels are the object.
    connectivity : {1, 2}, optional
        2: diagonally touching object pixels are joined ('high' values fully connected).
    tile : int, optional
        Side of the tiles, in pixels.

    Returns
    -------
    xy : (V, 2) ndarray of float
        The vertices of all loops, loop after loop.
    starts : (R + 1,) ndarray of int
        Loop ``i`` is ``xy[starts[i]:starts[i + 1]]``; every loop has at least 3 vertices.

    Examples
    --------
    >>> xy, starts = contour_loops(np.eye(3, dtype=bool)[:2])
    >>> starts.tolist(), xy[:2].tolist()
    ([0, 8], [[0.0, -0.5], [0.5, 0.0]])
    """
    from skimage.measure import find_contours

    H, W = mask.shape
    fully = "high" if connectivity == 2 else "low"
    closed, closed_lengths, pieces = [], [], []
    rows, cols = _cuts(H + 2, tile), _cuts(W + 2, tile)
    for r0, r1 in zip(rows[:-1], rows[1:], strict=True):
        a, b = max(r0, 1), min(r1, H)  # padded rows r0..r1 hold mask rows a-1 .. b-1
        for c0, c1 in zip(cols[:-1], cols[1:], strict=True):
            ca, cb = max(c0, 1), min(c1, W)
            if a > b or ca > cb:
                continue  # padding only
            sub = mask[a - 1 : b, ca - 1 : cb]
            border = r0 == 0 or r1 == H + 1 or c0 == 0 or c1 == W + 1
            if not sub.any() or (not border and sub.all()):
                continue  # one value throughout: no boundary in this tile
            buf = np.zeros((r1 - r0 + 1, c1 - c0 + 1), dtype=np.float64)
            buf[a - r0 : b - r0 + 1, ca - c0 : cb - c0 + 1] = sub != 0
            found = find_contours(buf, 0.5, fully_connected=fully)
            if not found:
                continue
            lengths = np.fromiter(map(len, found), dtype=np.int64, count=len(found))
            rc = np.concatenate(found)
            xy = np.column_stack([rc[:, 1] + (c0 - 1.0), rc[:, 0] + (r0 - 1.0)])
            starts = _offsets(lengths)
            ends = starts[1:] - 1
            is_closed = (lengths > 1) & (xy[starts[:-1]] == xy[ends]).all(axis=1)
            keep = np.repeat(is_closed, lengths)
            keep[ends[is_closed]] = False  # drop the repeated closing vertex
            closed.append(xy[keep])
            closed_lengths.append(lengths[is_closed] - 1)
            open_ = np.flatnonzero(~is_closed).tolist()
            pieces.extend(xy[starts[k] : starts[k + 1]] for k in open_)
    stitched = _stitch(pieces)
    closed.extend(stitched)
    closed_lengths.append(np.fromiter(map(len, stitched), dtype=np.int64, count=len(stitched)))
    xy = np.concatenate(closed) if closed else np.zeros((0, 2))
    lengths = np.concatenate(closed_lengths)
    big = lengths >= 3
    xy = xy[np.repeat(big, lengths)]
    starts = _offsets(lengths[big])
    return _canonical(xy, starts), starts


def mask_contours(mask, *, connectivity=2, tile=512):
    """The loops of :func:`contour_loops` (same parameters) as a list.

    Returns
    -------
    list of (M, 2) ndarray of float
        Views into one array, loop after loop.
    """
    xy, starts = contour_loops(mask, connectivity=connectivity, tile=tile)
    return [xy[s:e] for s, e in zip(starts[:-1].tolist(), starts[1:].tolist(), strict=True)]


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
