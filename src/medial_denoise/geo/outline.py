"""The objects of a georeferenced mask as polygons in its map coordinates.

A GeoTIFF in longitude and latitude is computed in metres as a vector input is
(:func:`~.localize.localize`): its mask is first turned into polygons, the *outline*. The
outline's vertices are the very boundary samples of the pixel path: the sub-pixel contour
of :func:`medial_denoise.sample_boundary` (marching squares at level 0.5 through the pixel
edges' midpoints, not the pixel staircase; objects and holes told apart by the same
`connectivity`), sampled every pixel along its length. In pixel coordinates (``x`` the
column, ``y`` the row, pixel centres at integers), they are mapped to map coordinates by
the raster's affine (:meth:`~medial_denoise.io.georef.Georef.to_map`). The polygon sampler
keeps a polygon's vertices, so the boundary the axis is built from carries the pixel
path's noise, no more (the staircase's corners are not made samples).
"""

from __future__ import annotations

__all__ = ["mask_outline"]


def mask_outline(mask, georef, *, connectivity=2):
    """Return the objects of `mask` as one polygonal geometry in `georef`'s map coordinates.

    Parameters
    ----------
    mask : (H, W) ndarray of bool
        True on object pixels.
    georef : medial_denoise.io.georef.Georef
        The raster's CRS and transform (``georef.transform`` is not None).
    connectivity : {1, 2}, optional
        As for :func:`medial_denoise.sample_boundary`: 2 (default) joins pixels that touch
        diagonally into one object.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        One polygon per object (connected component) with its holes, its vertices the
        pixel path's boundary samples (one pixel apart); a Polygon when there is one
        object.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise.io.georef import Georef
    >>> mask = np.zeros((4, 6), dtype=bool)
    >>> mask[1:3, 1:5] = True                      # 4 x 2 pixels of 0.5 degree
    >>> g = Georef("EPSG:4326", (0.5, 0.0, 10.0, 0.0, -0.5, 50.0))
    >>> outline = mask_outline(mask, g)
    >>> outline.bounds, len(outline.exterior.coords) - 1    # 11 samples, one pixel apart
    ((10.5, 48.5, 12.5, 49.5), 11)
    """
    import numpy as np
    import shapely

    from ..boundary import sample_boundary

    boundary = sample_boundary(mask, connectivity=connectivity)
    rings = [ring for loops in boundary.loops for ring in loops]  # each object's shell first
    ring_of = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
    object_of = np.repeat(np.arange(boundary.n_objects), [len(o) for o in boundary.loops])
    closed = shapely.linearrings(np.concatenate(rings), indices=ring_of)
    polygons = shapely.polygons(closed, indices=object_of)
    geometry = polygons[0] if len(polygons) == 1 else shapely.MultiPolygon(list(polygons))
    return georef.to_map(geometry)
