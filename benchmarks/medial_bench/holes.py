"""Holes of a test input counted without the package: the expectation for loop tests."""

import numpy as np

__all__ = ["hole_points"]


def hole_points(shape, threshold=0.0):
    """One point inside each hole of a mask or polygon input, found without the package.

    The holes of a mask are its background components that do not touch the border (edge
    connectivity); a point is ``(x, y) = (col, row)`` of one pixel of each. With a relative
    `threshold`, only the holes that denoising keeps: those whose area is at least
    `threshold` times the object's (holes taken out), as pixel counts for a mask. A hole
    within 20 % of that limit fails the call, as pixel counts are too rough to decide it.
    """
    import shapely
    from scipy import ndimage

    if isinstance(shape, np.ndarray):
        labels, n = ndimage.label(ndimage.binary_fill_holes(shape) & ~shape)
        firsts = [np.argwhere(labels == k)[0] for k in range(1, n + 1)]
        points = [shapely.Point(col, row) for row, col in firsts]  # (x, y) = (col, row)
        areas = np.bincount(labels.ravel(), minlength=n + 1)[1:]
        limit = threshold * shape.sum()
    else:
        rings = [shapely.Polygon(r) for p in shapely.get_parts(shape) for r in p.interiors]
        points = [r.representative_point() for r in rings]
        areas = np.array([r.area for r in rings])
        limit = threshold * shape.area
    assert threshold == 0 or (np.abs(areas - limit) > 0.2 * limit).all(), "borderline hole"
    return [pt for pt, a in zip(points, areas, strict=True) if a >= limit]
