"""Write masks as PNG, and rasterise geometries onto a grid fitted to their bounds.

A *raster transform* says where the pixels of a rasterised geometry lie. It is a dict::

    {"shape": [H, W], "pixel_size": s, "origin": [x0, y0],
     "affine": [s, 0.0, x0, 0.0, -s, y0]}

Pixel ``(row, col)`` has its centre at ``x = x0 + (col + 0.5) * s``,
``y = y0 - (row + 0.5) * s``: row 0 is the top (largest ``y``), as a map is drawn.
``affine`` is the same map in the GDAL / rasterio ``Affine(a, b, c, d, e, f)`` order, taking
pixel-corner coordinates: ``x = a * col + b * row + c``, ``y = d * col + e * row + f``.

A grid for coordinates whose ``y`` points down (an SVG input's user coordinates,
``raster_grid(..., y_down=True)``) has ``"affine": [s, 0.0, x0, 0.0, s, y0]`` (``e = +s``)
and its origin at ``(xmin, ymin)`` less the margin: pixel ``(row, col)`` has its centre at
``y = y0 + (row + 0.5) * s``, row 0 at the smallest ``y``, so the image shows the drawing
the way up it is drawn. The sign of ``e`` tells the two apart; :func:`pixel_coordinates`
reads either.

A *lon/lat GeoTIFF grid* (:func:`lonlat_grid`) is the pixel grid of a GeoTIFF in longitude
and latitude whose result is in metres in a local projection
(:func:`medial_denoise.geo.localize.localize`)::

    {"shape": [H, W], "affine": [a, b, c, d, e, f], "crs": "EPSG:4326",
     "center": [lon, lat]}

``affine`` is the GeoTIFF's own (pixel corners to its CRS's longitude ``x`` and latitude
``y``, any affine: pixels not square in degrees, a rotated grid), ``crs`` its CRS and
``center`` the centre of the local azimuthal equidistant projection the result's
coordinates are in. No single affine maps metres to these pixels, so there is no
``pixel_size`` nor ``origin``: a point ``(x, y)`` in metres is projected back to longitude
and latitude (:func:`medial_denoise.geo.localize.to_lonlat`) and then to pixel coordinates
by the inverse of ``affine``. Mapping the vertices of a geometry this way and joining them
with straight segments on the pixel grid is exact up to the curvature of that map over a
segment, a vanishing fraction of a pixel for vertices a pixel or so apart (pyproj is
needed, as for the result itself).
"""

from __future__ import annotations

import io as _io

import numpy as np

from ..errors import InputError

__all__ = [
    "LONGEST_SIDE",
    "MARGIN",
    "lonlat_grid",
    "mask_png_bytes",
    "pixel_coordinates",
    "raster_grid",
    "rasterize_geometry",
    "write_mask_png",
]

#: Default number of pixels along the longer side of a rasterised geometry.
LONGEST_SIDE = 1024
#: Default empty pixels left around the geometry's bounds on each side.
MARGIN = 2


def mask_png_bytes(mask):
    """Encode a mask as an 8-bit greyscale PNG (object = 255, background = 0).

    Parameters
    ----------
    mask : (H, W) array_like of bool
        True (or non-zero) on object pixels.

    Returns
    -------
    bytes

    Examples
    --------
    >>> import io
    >>> import numpy as np
    >>> from PIL import Image
    >>> mask = np.zeros((4, 6), dtype=bool)
    >>> mask[1:3, 2:5] = True
    >>> data = mask_png_bytes(mask)
    >>> data[1:4]
    b'PNG'
    >>> image = Image.open(io.BytesIO(data))
    >>> image.mode, image.size, int((np.asarray(image) == 255).sum())
    ('L', (6, 4), 6)
    """
    from PIL import Image

    mask = np.asarray(mask)
    if mask.ndim != 2 or mask.size == 0:
        raise InputError(f"mask must be a non-empty 2D array, got shape {mask.shape}")
    # One byte per pixel throughout: ``np.where(mask, 255, 0)`` built an int64 temporary,
    # 2 GiB at 16384².
    pixels = (mask != 0).view(np.uint8) if mask.dtype != np.bool_ else mask.view(np.uint8)
    pixels = pixels * np.uint8(255)
    buf = _io.BytesIO()
    Image.fromarray(pixels, mode="L").save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def write_mask_png(mask, path):
    """Write a mask as an 8-bit greyscale PNG, atomically (object = 255).

    Parameters
    ----------
    mask : (H, W) array_like of bool
        True (or non-zero) on object pixels.
    path : str or os.PathLike
        Where to write; replaced only once the new file is complete.

    Returns
    -------
    pathlib.Path
        `path`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from PIL import Image
    >>> mask = np.zeros((4, 6), dtype=bool)
    >>> mask[1:3, 2:5] = True
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = write_mask_png(mask, pathlib.Path(tmp) / "m.mask.png")
    ...     back = np.asarray(Image.open(path)) > 0
    >>> path.name, back.shape, bool((back == mask).all())
    ('m.mask.png', (4, 6), True)
    """
    from .._atomic import write_bytes_atomic

    return write_bytes_atomic(path, mask_png_bytes(mask))


def raster_grid(bounds, *, longest_side=LONGEST_SIDE, margin=MARGIN, y_down=False):
    """Return the raster transform of a grid fitted to `bounds`.

    Parameters
    ----------
    bounds : tuple of float
        ``(xmin, ymin, xmax, ymax)``.
    longest_side : int, optional
        Pixels along the longer side, margins included.
    margin : int, optional
        Pixels left free around the bounds on each side.
    y_down : bool, optional
        The coordinates' ``y`` points down (an SVG input): row 0 at the smallest ``y`` and
        ``e = +s``; by default row 0 is at the largest ``y`` (``e = -s``), north up.

    Returns
    -------
    dict
        The raster transform (see the module docstring).

    Examples
    --------
    >>> t = raster_grid((0.0, 0.0, 10.0, 5.0), longest_side=14, margin=2)
    >>> t["shape"], t["pixel_size"], t["origin"], t["affine"][4]
    ([9, 14], 1.0, [-2.0, 7.0], -1.0)
    >>> t = raster_grid((0.0, 0.0, 10.0, 5.0), longest_side=14, margin=2, y_down=True)
    >>> t["shape"], t["origin"], t["affine"][4]
    ([9, 14], [-2.0, -2.0], 1.0)
    """
    xmin, ymin, xmax, ymax = map(float, bounds)
    if not np.isfinite([xmin, ymin, xmax, ymax]).all() or xmax < xmin or ymax < ymin:
        raise InputError(f"bounds must be finite (xmin, ymin, xmax, ymax), got {bounds}")
    if longest_side <= 2 * margin:
        raise InputError(f"longest_side must exceed 2 * margin, got {longest_side}")
    extent = max(xmax - xmin, ymax - ymin)
    s = extent / (longest_side - 2 * margin) if extent > 0 else 1.0
    w = max(1, int(np.ceil((xmax - xmin) / s - 1e-9))) + 2 * margin
    h = max(1, int(np.ceil((ymax - ymin) / s - 1e-9))) + 2 * margin
    x0 = xmin - margin * s
    y0 = ymin - margin * s if y_down else ymax + margin * s
    return {
        "shape": [h, w],
        "pixel_size": s,
        "origin": [x0, y0],
        "affine": [s, 0.0, x0, 0.0, s if y_down else -s, y0],
    }


def lonlat_grid(shape, affine, crs, center):
    """Return the raster transform of a GeoTIFF's pixel grid for a result in metres.

    Parameters
    ----------
    shape : tuple of 2 int
        The GeoTIFF's ``(H, W)``.
    affine : tuple of 6 float
        Its affine ``(a, b, c, d, e, f)`` (GDAL / rasterio order) to longitude and latitude.
    crs : str
        Its geographic CRS.
    center : tuple of 2 float
        ``(lon, lat)`` of the local projection the result is in.

    Returns
    -------
    dict
        A lon/lat GeoTIFF grid (see the module docstring).

    Examples
    --------
    >>> g = lonlat_grid((2, 3), (0.5, 0.0, 10.0, 0.0, -0.5, 61.0), "EPSG:4326", (10.75, 60.5))
    >>> g["shape"], g["affine"][2], g["center"]
    ([2, 3], 10.0, [10.75, 60.5])
    """
    h, w = (int(n) for n in shape)
    return {
        "shape": [h, w],
        "affine": [float(v) for v in affine],
        "crs": str(crs),
        "center": [float(v) for v in center],
    }


def _is_lonlat_grid(transform):
    """Whether `transform` is a lon/lat GeoTIFF grid (its coordinates are metres)."""
    return "center" in transform


def _is_y_down(transform):
    """Whether a raster transform's rows run towards larger ``y`` (its affine's ``e > 0``).

    Never for a lon/lat GeoTIFF grid: its result's coordinates (metres) point up whatever
    way the GeoTIFF's rows run.
    """
    affine = transform.get("affine")
    return affine is not None and not _is_lonlat_grid(transform) and float(affine[4]) > 0


def _lonlat_pixels(xy, transform):
    """``(col, row)`` of points in metres on a lon/lat GeoTIFF grid (pixel centres at integers)."""
    from ..geo.localize import to_lonlat

    a, b, c, d, e, f = (float(v) for v in transform["affine"])
    h, w = transform["shape"]
    lonlat = to_lonlat(xy, transform["crs"], transform["center"])
    x, y = lonlat[:, 0], lonlat[:, 1]
    # Longitudes within 180 degrees of the grid's middle, however the two are numbered
    # (a raster running past 180 degrees, or on 0 to 360).
    middle = a * w / 2 + b * h / 2 + c
    x = x - 360.0 * np.round((x - middle) / 360.0)
    det = a * e - b * d
    col = (e * (x - c) - b * (y - f)) / det
    row = (a * (y - f) - d * (x - c)) / det
    return np.column_stack([col - 0.5, row - 0.5])


def pixel_coordinates(xy, transform):
    """Map points ``(x, y)`` to pixel coordinates ``(col, row)`` of a raster transform.

    Parameters
    ----------
    xy : (N, 2) array_like of float
        Points in the transform's coordinates.
    transform : dict
        A raster transform (module docstring), either orientation (the sign of its
        affine's ``e``; a transform without ``affine`` has row 0 at the largest ``y``), or
        a lon/lat GeoTIFF grid (:func:`lonlat_grid`).

    Returns
    -------
    (N, 2) ndarray of float
        ``(col, row)``, pixel centres at integers: pixel ``(row, col)`` is nearest to the
        points that round to it.

    Examples
    --------
    >>> up = raster_grid((0.0, 0.0, 10.0, 5.0), longest_side=14, margin=2)
    >>> down = raster_grid((0.0, 0.0, 10.0, 5.0), longest_side=14, margin=2, y_down=True)
    >>> pixel_coordinates([[0.5, 0.5]], up).tolist()  # row 0 at the largest y
    [[2.0, 6.0]]
    >>> pixel_coordinates([[0.5, 0.5]], down).tolist()  # row 0 at the smallest y
    [[2.0, 2.0]]
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if _is_lonlat_grid(transform):
        return _lonlat_pixels(xy, transform)
    s = transform["pixel_size"]
    x0, y0 = transform["origin"]
    u = (xy[:, 0] - x0) / s - 0.5  # column coordinate: pixel c has its centre at u = c
    if _is_y_down(transform):
        v = (xy[:, 1] - y0) / s - 0.5  # row coordinate, rows towards larger y
    else:
        v = (y0 - xy[:, 1]) / s - 0.5  # row coordinate, rows towards smaller y
    return np.column_stack([u, v])


def rasterize_geometry(geometry, transform):
    """Rasterise a polygonal geometry: a pixel is set when its centre is inside.

    Parameters
    ----------
    geometry : shapely.Polygon or shapely.MultiPolygon
        A valid polygonal geometry (rings must not cross).
    transform : dict
        A raster transform from :func:`raster_grid` (either orientation), or a lon/lat
        GeoTIFF grid (:func:`lonlat_grid`: the vertices are mapped to its pixels, the
        edges between them drawn straight there).

    Returns
    -------
    (H, W) ndarray of bool

    Notes
    -----
    An even-odd scan-line fill (:func:`medial_denoise._raster.scanline_fill`) over the edges
    of all rings (outer or hole, of every part): a pixel is inside when a ray from its centre
    crosses an odd number of edges, which for a valid geometry is its interior. Edges are
    half-open in ``y``, so a centre exactly on a vertex is counted once. The cost is
    proportional to the number of (edge, row) crossings, not to the number of pixels times
    the number of vertices.

    Examples
    --------
    A 10 x 5 rectangle with a 2 x 1 hole, on a grid of one unit per pixel (2 pixels of margin):

    >>> import shapely
    >>> shape = shapely.box(0, 0, 10, 5).difference(shapely.box(4, 2, 6, 3))
    >>> grid = raster_grid(shape.bounds, longest_side=14, margin=2)
    >>> mask = rasterize_geometry(shape, grid)
    >>> mask.shape, mask.dtype, int(mask.sum())
    ((9, 14), dtype('bool'), 48)
    """
    import shapely

    from .._raster import scanline_fill

    h, w = transform["shape"]
    rings = shapely.get_rings(shapely.get_parts(geometry))
    xy, ring = shapely.get_coordinates(rings, return_index=True)
    uv = pixel_coordinates(xy, transform)
    edge = ring[:-1] == ring[1:]  # consecutive vertices of one ring
    out = np.zeros((h, w), dtype=bool)
    scanline_fill(out, uv[:-1][edge], uv[1:][edge])
    return out
