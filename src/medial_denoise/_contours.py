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

__all__ = ["contour_loops", "join_bands", "mask_contours", "tile_bands", "trace_band"]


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
    (band,) = tile_bands(mask.shape, 1, tile=tile)
    traced = trace_band(mask, band, shape=mask.shape, connectivity=connectivity, tile=tile)
    return join_bands([traced])


def tile_bands(shape, bands, *, tile=512):
    """Cut the tile rows of a mask of `shape` into up to `bands` bands of consecutive rows.

    Tracing the bands on their own (:func:`trace_band`, e.g. on several workers) and joining
    them (:func:`join_bands`) gives exactly :func:`contour_loops`.

    Parameters
    ----------
    shape : tuple of int
        ``(H, W)`` of the mask.
    bands : int
        How many bands at most (>= 1).
    tile : int, optional
        Side of the tiles, as for :func:`contour_loops`.

    Returns
    -------
    list of tuple
        ``(lo, hi, rows)`` per band: the band reads mask rows ``lo:hi``, and ``rows`` are
        its ``(r0, r1)`` tile rows (of the zero-padded mask).

    Examples
    --------
    >>> [(lo, hi) for lo, hi, _ in tile_bands((1000, 10), 2, tile=256)]
    [(0, 512), (511, 1000)]
    """
    H = shape[0]
    cuts = _cuts(H + 2, tile)
    rows = list(zip(cuts[:-1], cuts[1:], strict=True))
    k = max(1, min(int(bands), len(rows)))
    edges = [round(i * len(rows) / k) for i in range(k + 1)]
    out = []
    for i, j in zip(edges[:-1], edges[1:], strict=True):
        band = rows[i:j]
        lo = max(band[0][0], 1) - 1
        hi = max(lo, min(band[-1][1], H))
        out.append((lo, hi, band))
    return out


def trace_band(mask, band, *, shape, connectivity=2, tile=512):
    """Trace the tiles of one band of :func:`tile_bands`.

    Parameters
    ----------
    mask : (h, W) ndarray
        Mask rows ``lo:hi`` of the band (or the whole mask, when ``lo`` is 0).
    band : tuple
        ``(lo, hi, rows)``, from :func:`tile_bands`.
    shape : tuple of int
        ``(H, W)`` of the whole mask.
    connectivity, tile
        As for :func:`contour_loops`.

    Returns
    -------
    tuple
        ``(closed, closed_lengths, pieces)``: the band's closed loops (flat arrays and
        lengths per tile) and its open pieces, in whole-mask coordinates, for
        :func:`join_bands`.
    """
    from skimage.measure import find_contours

    H, W = shape
    lo, _, rows = band
    fully = "high" if connectivity == 2 else "low"
    closed, closed_lengths, pieces = [], [], []
    cols = _cuts(W + 2, tile)
    for r0, r1 in rows:
        a, b = max(r0, 1), min(r1, H)  # padded rows r0..r1 hold mask rows a-1 .. b-1
        for c0, c1 in zip(cols[:-1], cols[1:], strict=True):
            ca, cb = max(c0, 1), min(c1, W)
            if a > b or ca > cb:
                continue  # padding only
            sub = mask[a - 1 - lo : b - lo, ca - 1 : cb]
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
    return closed, closed_lengths, pieces


def join_bands(traced):
    """The ``(xy, starts)`` of :func:`contour_loops` from the traced bands, in band order."""
    closed = [c for t in traced for c in t[0]]
    closed_lengths = [n for t in traced for n in t[1]]
    stitched = _stitch([p for t in traced for p in t[2]])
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
