"""Read a georeferenced GeoTIFF as a mask with its transform and CRS, through rasterio.

A TIFF is read here instead of by the image reader (:mod:`.read_image`) when it carries
GeoTIFF tags (a pixel scale, tie points or a transformation matrix). Band 1 is the mask:
every non-zero pixel that is not the band's nodata value is object, as for a classification
(water = 1, land = 0). The mask is in image coordinates like any image; its
:class:`~.georef.Georef` holds the transform and CRS that the vector writers map the results
with. A GeoTIFF in longitude and latitude is not computed on its pixel grid but outlined and
computed in metres on the command line (:func:`medial_denoise.geo.localize.localize`).
With ``--labels`` (:func:`read_geotiff_labels`) band 1 holds integer labels instead, each
non-zero value one object, with the same georeferencing. rasterio is imported here, lazily
(``pip install 'medial-denoise[geo]'``); pyproj names the CRS when it is installed, else
GDAL does (through rasterio).
"""

from __future__ import annotations

import numpy as np

from ..errors import EmptyInputError, ReadError
from .georef import Georef

__all__ = ["GEOTIFF_TAGS", "geotiff_crs", "is_geotiff", "read_geotiff", "read_geotiff_labels"]

#: TIFF tags that make a TIFF a GeoTIFF: ModelPixelScale, ModelTiepoint, ModelTransformation.
GEOTIFF_TAGS = (33550, 33922, 34264)


def is_geotiff(path):
    """Whether the TIFF at `path` carries GeoTIFF georeferencing tags (read with Pillow).

    An unreadable file is not a GeoTIFF here: the image reader then reports the problem.

    Parameters
    ----------
    path : str or os.PathLike
        A TIFF file.

    Returns
    -------
    bool

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> import rasterio
    >>> from PIL import Image
    >>> from affine import Affine
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     geo, plain = pathlib.Path(tmp) / "geo.tif", pathlib.Path(tmp) / "plain.tif"
    ...     with rasterio.open(geo, "w", driver="GTiff", width=4, height=3, count=1,
    ...                        dtype="uint8", crs="EPSG:32633",
    ...                        transform=Affine(10.0, 0.0, 500000.0, 0.0, -10.0, 6e6)) as ds:
    ...         ds.write(np.ones((1, 3, 4), dtype=np.uint8))
    ...     Image.fromarray(np.ones((3, 4), dtype=np.uint8)).save(plain)
    ...     answers = is_geotiff(geo), is_geotiff(plain)
    >>> answers
    (True, False)
    """
    from PIL import Image

    try:
        with Image.open(path) as im:
            tags = getattr(im, "tag_v2", {})
            return any(tag in tags for tag in GEOTIFF_TAGS)
    except Exception:  # noqa: BLE001 - any decoding failure: leave it to the image reader
        return False


def read_geotiff(path):
    """Read band 1 of a GeoTIFF as a mask, with its georeferencing.

    Parameters
    ----------
    path : pathlib.Path
        The GeoTIFF.

    Returns
    -------
    mask : (H, W) ndarray of bool
        True where band 1 is non-zero and not nodata.
    georef : Georef
        The CRS (``'EPSG:...'`` or WKT; None when the file has none) and the transform.

    Raises
    ------
    ReadError
        When rasterio cannot read the file, or its pixels are not square and axis-aligned
        and its CRS is not longitude and latitude (a lon/lat raster is outlined and computed
        in metres, :func:`medial_denoise.geo.localize.localize`, any affine then does: its
        georef has ``square=False``).
    EmptyInputError
        When no pixel, or every pixel, is object.
    MissingDependencyError
        When rasterio is not installed.

    Examples
    --------
    A 10 m UTM raster with labels 3 and 7 on 200 pixels and nodata 255 elsewhere:

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> import rasterio
    >>> from affine import Affine
    >>> band = np.full((1, 20, 30), 255, dtype=np.uint8)
    >>> band[0, 5:15, 5:15], band[0, 5:15, 15:25] = 3, 7
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "utm.tif"
    ...     with rasterio.open(path, "w", driver="GTiff", width=30, height=20, count=1,
    ...                        dtype="uint8", crs="EPSG:32633", nodata=255,
    ...                        transform=Affine(10.0, 0.0, 500000.0, 0.0, -10.0, 6e6)) as ds:
    ...         ds.write(band)
    ...     mask, georef = read_geotiff(path)
    >>> mask.shape, int(mask.sum()), georef.crs, georef.scale
    ((20, 30), 200, 'EPSG:32633', 10.0)
    """
    values, valid, georef = _read_band(path)
    mask = (values != 0) & valid
    if np.issubdtype(values.dtype, np.floating):
        mask &= np.isfinite(values)
    if not mask.any():
        raise EmptyInputError(f"{path}: no object (band 1 is zero or nodata everywhere)")
    if mask.all():
        raise EmptyInputError(f"{path}: every pixel is object; nothing to outline")
    return mask, georef


def read_geotiff_labels(path):
    """Read band 1 of a GeoTIFF as integer labels (0 and nodata: background), georeferenced.

    Parameters
    ----------
    path : pathlib.Path
        The GeoTIFF.

    Returns
    -------
    labels : (H, W) ndarray of int64
        Band 1, nodata pixels set to 0.
    georef : Georef
        As :func:`read_geotiff` gives it.

    Raises
    ------
    ReadError
        As :func:`read_geotiff`, and when band 1 is not of an integer type or holds
        negative labels.
    EmptyInputError
        When every pixel is 0 or nodata.
    MissingDependencyError
        When rasterio is not installed.

    Examples
    --------
    The raster of :func:`read_geotiff`'s example, as labels:

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> import rasterio
    >>> from affine import Affine
    >>> band = np.full((1, 20, 30), 255, dtype=np.uint8)
    >>> band[0, 5:15, 5:15], band[0, 5:15, 15:25] = 3, 7
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "utm.tif"
    ...     with rasterio.open(path, "w", driver="GTiff", width=30, height=20, count=1,
    ...                        dtype="uint8", crs="EPSG:32633", nodata=255,
    ...                        transform=Affine(10.0, 0.0, 500000.0, 0.0, -10.0, 6e6)) as ds:
    ...         ds.write(band)
    ...     labels, georef = read_geotiff_labels(path)
    >>> labels.dtype, np.unique(labels).tolist(), int((labels == 7).sum()), georef.transform[0]
    (dtype('int64'), [0, 3, 7], 100, 10.0)
    """
    values, valid, georef = _read_band(path)
    if values.dtype != bool and not np.issubdtype(values.dtype, np.integer):
        raise ReadError(f"{path}: labels must be integers, got band 1 of type {values.dtype}")
    labels = np.where(valid, values, 0).astype(np.int64)
    if labels.min() < 0:
        raise ReadError(f"{path}: labels must be 0 or more, found {int(labels.min())}")
    if not labels.any():
        raise EmptyInputError(f"{path}: no object (every label is 0 or nodata)")
    return labels, georef


def _read_band(path):
    """Band 1 of the GeoTIFF at `path`: its values, where they are not nodata, its Georef."""
    from ..geo._deps import require

    rasterio = require("rasterio", f"reading the GeoTIFF {path}")
    try:
        with rasterio.open(path) as src:
            band = src.read(1, masked=True)
            transform = tuple(src.transform)[:6]
            crs = src.crs
    except rasterio.errors.RasterioError as exc:
        raise ReadError(f"{path}: cannot read the GeoTIFF ({' '.join(str(exc).split())})") from exc
    crs = _crs_name(crs)
    transform = tuple(float(v) for v in transform)
    try:
        georef = Georef(crs, transform)
    except ReadError as exc:
        if not _lonlat(crs):
            raise ReadError(f"{path}: {exc}") from None
        georef = Georef(crs, transform, square=False)  # outlined, computed in metres
    return np.ma.getdata(band), ~np.ma.getmaskarray(band), georef


def _lonlat(crs):
    """Whether `crs` is known to be longitude and latitude (False when it cannot be told)."""
    from ..errors import MedialDenoiseError
    from ..geo.localize import is_lonlat

    try:
        return crs is not None and is_lonlat(crs)
    except MedialDenoiseError:  # no pyproj, or a CRS pyproj does not know
        return False


def geotiff_crs(path):
    """The CRS of the GeoTIFF at `path`, named as :func:`read_geotiff` names it (or None).

    Only the header is read, not the pixels: what ``batch`` needs to know, before any task
    runs, whether the raster is in longitude and latitude.

    Parameters
    ----------
    path : str or os.PathLike
        The GeoTIFF.

    Returns
    -------
    str or None
        ``'AUTHORITY:CODE'`` (``'EPSG:32633'``) when the CRS has one, else its WKT; None
        without a CRS.

    Raises
    ------
    ReadError
        When rasterio cannot open the file.
    MissingDependencyError
        When rasterio is not installed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> import rasterio
    >>> from affine import Affine
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "utm.tif"
    ...     with rasterio.open(path, "w", driver="GTiff", width=4, height=3, count=1,
    ...                        dtype="uint8", crs="EPSG:32633",
    ...                        transform=Affine(10.0, 0.0, 500000.0, 0.0, -10.0, 6e6)) as ds:
    ...         ds.write(np.ones((1, 3, 4), dtype=np.uint8))
    ...     crs = geotiff_crs(path)
    >>> crs
    'EPSG:32633'
    """
    from ..geo._deps import require

    rasterio = require("rasterio", f"reading the GeoTIFF {path}")
    try:
        with rasterio.open(path) as src:
            crs = src.crs
    except rasterio.errors.RasterioError as exc:
        raise ReadError(f"{path}: cannot read the GeoTIFF ({' '.join(str(exc).split())})") from exc
    return _crs_name(crs)


def _crs_name(crs):
    """A rasterio CRS as ``'AUTHORITY:CODE'`` or WKT (pyproj's reading); None stays None.

    Without pyproj, GDAL's (through rasterio) names it instead, so that a GeoTIFF can be
    read and told to be in longitude and latitude before anything needs pyproj
    (:func:`medial_denoise.geo.localize.check_projection` then says what to do).
    """
    if crs is None:
        return None
    try:
        import pyproj  # noqa: F401 - only checked
    except ImportError:
        authority = crs.to_authority()
        return ":".join(authority) if authority else crs.to_wkt()
    from ..geo.crs import as_crs
    from .read_ogr import crs_string

    return crs_string(as_crs(crs.to_wkt()))
