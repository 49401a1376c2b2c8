"""Compute longitude and latitude inputs in metres: the command line's local projections.

A vector input (:class:`~medial_denoise.io.InputShape` of a GeoJSON, GeoPackage, Shapefile
or FlatGeobuf) is *geographic* when its CRS has angular coordinates: a GeoJSON without a
legacy ``crs`` member (RFC 7946: WGS 84 longitude and latitude), one whose ``crs`` names a
geographic CRS, a WKT file whose EWKT ``SRID=N;`` prefix names one (``EPSG:N``), or an OGR
layer with a geographic CRS. So is a GeoTIFF mask whose CRS is geographic: :func:`localize`
first turns its objects into polygons in longitude and latitude (:func:`.outline.
mask_outline`, the sub-pixel contour of the pixel path through the raster's affine), and
from there it is a vector input. :func:`localize` gives such a shape
in a local azimuthal equidistant projection centred on it (:mod:`.crs`; after
:func:`~.antimeridian.unwrap_longitudes`), in metres, with a :class:`~medial_denoise.io.
georef.Georef` whose ``center`` lets the writers map the results back to the input's CRS
(:func:`from_local`, which cuts at the antimeridian). Projected CRSs, WKT files without an
SRID (or ``SRID=0``), projected GeoTIFFs and plain images are left as they are, and so is
everything with ``planar=True`` (``--planar``).

pyproj (the ``geo`` extra) is needed to project, and to tell whether a CRS other than the
usual longitude and latitude names is geographic; without it, :func:`check_projection`
raises one :class:`~medial_denoise.errors.MissingDependencyError` naming the input and the
two ways out (install the extra, or pass ``--planar``).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..errors import GeometryError, MissingDependencyError

__all__ = [
    "LONLAT_NAMES",
    "check_geotiff",
    "check_projection",
    "ellipsoid_axes",
    "from_local",
    "geotiff_is_lonlat",
    "is_lonlat",
    "localize",
    "shape_crs",
    "to_lonlat",
]

#: CRS names known to be longitude and latitude without asking pyproj.
LONLAT_NAMES = frozenset(
    {
        "OGC:CRS84",
        "EPSG:4326",
        "EPSG:4979",
        "EPSG:4269",
        "urn:ogc:def:crs:OGC:1.3:CRS84",
        "urn:ogc:def:crs:OGC::CRS84",
        "urn:ogc:def:crs:EPSG::4326",
    }
)

#: RFC 7946's CRS: WGS 84 longitude and latitude.
CRS84 = "OGC:CRS84"

_FIX = "pip install 'medial-denoise[geo]', or pass --planar to compute in its own units"


def shape_crs(shape):
    """The CRS of a vector input as a string (RFC 7946's for a plain GeoJSON), or None.

    Examples
    --------
    >>> import shapely
    >>> from medial_denoise.io import InputShape
    >>> shape_crs(InputShape("a", shapely.box(0, 0, 1, 1), "geometry", reader="geojson"))
    'OGC:CRS84'
    """
    georef = getattr(shape, "georef", None)
    if georef is not None:
        return georef.crs
    if shape.reader not in ("geojson", "wkt"):
        return None
    legacy = shape.crs
    name = (legacy.get("properties") or {}).get("name") if isinstance(legacy, dict) else None
    if isinstance(name, str) and name.strip():
        return str(name).strip()
    return CRS84 if shape.reader == "geojson" else None


@functools.lru_cache(maxsize=64)
def is_lonlat(crs):
    """Whether the CRS named `crs` (a string) is geographic; pyproj decides unknown names.

    Raises
    ------
    MissingDependencyError
        When pyproj is needed and not installed.
    GeometryError
        When pyproj does not know the CRS.

    Examples
    --------
    >>> is_lonlat("EPSG:4326"), is_lonlat("OGC:CRS84"), is_lonlat("EPSG:32633")
    (True, True, False)
    """
    if crs in LONLAT_NAMES:
        return True
    try:
        import pyproj
    except ImportError as exc:
        raise MissingDependencyError(
            f"telling whether CRS {crs!r} is geographic needs pyproj: {_FIX}"
        ) from exc
    try:
        return bool(pyproj.CRS.from_user_input(crs).is_geographic)
    except pyproj.exceptions.CRSError as exc:
        raise GeometryError(
            f"unknown CRS {crs!r}; pass --planar to use its coordinates as they are"
        ) from exc


def _is_raster(shape):
    """Whether `shape` is a georeferenced mask (a GeoTIFF) with a CRS."""
    georef = getattr(shape, "georef", None)
    return (
        shape.kind == "mask"
        and georef is not None
        and georef.transform is not None
        and georef.crs is not None
    )


def _geographic(shape, planar):
    """The CRS of `shape` (str) when it is to be computed in a local projection, else None."""
    if planar or shape.data is None or shape.error is not None:
        return None
    if _is_raster(shape):
        return shape.georef.crs if is_lonlat(shape.georef.crs) else None
    if shape.kind != "geometry":
        return None
    georef = getattr(shape, "georef", None)
    if georef is not None and (georef.transform is not None or georef.local):
        return None
    crs = shape_crs(shape)
    if crs is None or not is_lonlat(crs):
        return None
    return crs


def check_projection(path, shapes, *, planar=False, fix=_FIX):
    """Raise once for an input whose shapes need a local projection that cannot be made.

    Parameters
    ----------
    path : str
        The input, for the message.
    shapes : sequence of InputShape
    planar : bool, optional
        ``--planar``: nothing is projected, nothing is needed.
    fix : str, optional
        What the message tells the user to do (default: install the extra or pass
        ``--planar``).

    Raises
    ------
    MissingDependencyError
        When a shape is geographic (or its CRS cannot be told without pyproj) and pyproj
        is not installed; the message names `path` and the fix.

    Examples
    --------
    With pyproj installed (the ``geo`` extra) every shape can be projected, and it passes:

    >>> import shapely
    >>> from medial_denoise.io import InputShape
    >>> lake = InputShape("lake", shapely.box(10, 50, 10.01, 50.01), "geometry",
    ...                   reader="geojson")
    >>> check_projection("lake.geojson", [lake]) is None
    True
    """
    try:
        crs = next((c for s in shapes if (c := _geographic(s, planar)) is not None), None)
    except MissingDependencyError as exc:
        raise MissingDependencyError(f"{path}: {exc}") from exc
    if crs is None:
        return
    _need_pyproj(path, crs, fix)


def _maybe_geotiff(path):
    """Whether `path` is a ``.tif`` or ``.tiff`` file with GeoTIFF tags.

    The sniffer refuses a TIFF under another extension, so no other file is opened.
    """
    import pathlib

    from ..io.read_geotiff import is_geotiff

    return pathlib.Path(path).suffix.lower() in (".tif", ".tiff") and is_geotiff(path)


def geotiff_is_lonlat(path):
    """Whether the file at `path` is a GeoTIFF in longitude and latitude (header only).

    Raises
    ------
    MissingDependencyError
        When pyproj is needed to tell (a CRS other than the usual lon/lat names).
    GeometryError
        When pyproj does not know the CRS.
    ReadError
        When rasterio cannot open the GeoTIFF.

    Examples
    --------
    Two one-band GeoTIFFs written with rasterio, one in lon/lat and one in UTM:

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> import rasterio
    >>> from affine import Affine
    >>> def geotiff(path, crs, transform):
    ...     with rasterio.open(path, "w", driver="GTiff", width=4, height=3, count=1,
    ...                        dtype="uint8", crs=crs, transform=transform) as ds:
    ...         ds.write(np.ones((1, 3, 4), dtype=np.uint8))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     lonlat, utm = pathlib.Path(tmp) / "lonlat.tif", pathlib.Path(tmp) / "utm.tif"
    ...     geotiff(lonlat, "EPSG:4326", Affine(0.001, 0.0, 10.0, 0.0, -0.001, 50.0))
    ...     geotiff(utm, "EPSG:32633", Affine(10.0, 0.0, 500000.0, 0.0, -10.0, 6e6))
    ...     answers = geotiff_is_lonlat(lonlat), geotiff_is_lonlat(utm)
    >>> answers
    (True, False)
    """
    return _geotiff_lonlat_crs(path) is not None


def _geotiff_lonlat_crs(path):
    """The CRS of the GeoTIFF at `path` when it is longitude and latitude, else None."""
    from ..io.read_geotiff import geotiff_crs

    if not _maybe_geotiff(path):
        return None
    crs = geotiff_crs(path)
    return crs if crs is not None and is_lonlat(crs) else None


def check_geotiff(path, *, planar=False, fix=_FIX):
    """:func:`check_projection` for a GeoTIFF not read yet: reads its header only.

    A file that is not a GeoTIFF, or cannot be read, passes: reading it reports that.

    Raises
    ------
    MissingDependencyError
        When the GeoTIFF is in longitude and latitude and pyproj is not installed.

    Examples
    --------
    A GeoTIFF in lon/lat passes when pyproj is installed; a file that is not one passes too:

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> import rasterio
    >>> from PIL import Image
    >>> from affine import Affine
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "lonlat.tif"
    ...     with rasterio.open(path, "w", driver="GTiff", width=4, height=3, count=1,
    ...                        dtype="uint8", crs="EPSG:4326",
    ...                        transform=Affine(0.001, 0.0, 10.0, 0.0, -0.001, 50.0)) as ds:
    ...         ds.write(np.ones((1, 3, 4), dtype=np.uint8))
    ...     Image.fromarray(np.zeros((3, 4), dtype=np.uint8)).save(pathlib.Path(tmp) / "a.png")
    ...     passed = check_geotiff(path), check_geotiff(pathlib.Path(tmp) / "a.png")
    >>> passed
    (None, None)
    """
    from ..errors import ReadError

    if planar:
        return
    try:
        crs = _geotiff_lonlat_crs(path)
    except MissingDependencyError as exc:
        raise MissingDependencyError(f"{path}: {exc}") from exc
    except (ReadError, GeometryError):
        return
    if crs is not None:
        _need_pyproj(path, crs, fix)


def _need_pyproj(path, crs, fix):
    try:
        import pyproj  # noqa: F401 - only checked
    except ImportError as exc:
        raise MissingDependencyError(
            f"{path}: is longitude/latitude ({crs}); computing in metres needs pyproj: {fix}"
        ) from exc


def _check_range(geom, crs):
    xmin, ymin, xmax, ymax = geom.bounds
    if ymin >= -90.0 and ymax <= 90.0 and xmin >= -540.0 and xmax <= 540.0:
        return
    if crs == CRS84:
        why = "a GeoJSON without a crs member is WGS 84 longitude/latitude (RFC 7946)"
        fix = "name its CRS (a crs member) or pass --planar"
    else:
        why, fix = f"its CRS {crs} is longitude/latitude", "fix its CRS or pass --planar"
    raise GeometryError(
        f"coordinates outside the longitude/latitude range (x {xmin:g} to {xmax:g}, "
        f"y {ymin:g} to {ymax:g}), but {why}: {fix}"
    )


def localize(shape, *, planar=False, connectivity=2):
    """Return `shape` in a local metric projection if it is geographic, else `shape` itself.

    Parameters
    ----------
    shape : InputShape
        One input shape (:func:`medial_denoise.io.read_inputs`).
    planar : bool, optional
        Use the coordinates as they are, whatever the CRS (``--planar``).
    connectivity : {1, 2}, optional
        For a GeoTIFF mask in longitude and latitude: which pixels make one object when
        its mask is outlined (:func:`.outline.mask_outline`), as for
        :func:`medial_denoise.sample_boundary`; pass the ``connectivity`` the shape is
        denoised with. Not used for other shapes.

    Returns
    -------
    InputShape
        For a geographic vector shape: ``data`` in metres in the azimuthal equidistant
        projection centred on the middle of its (antimeridian-unwrapped) bounding box, and
        ``georef`` a :class:`~medial_denoise.io.georef.Georef` with that ``center``; for a
        GeoTIFF mask in longitude and latitude the same, of its outline, with ``kind``
        ``'geometry'`` (``reader`` stays ``'geotiff'``) and the raster's shape and affine
        in ``georef.pixel_grid`` (its mask and skeleton are drawn on that grid); else
        `shape` unchanged.

    Raises
    ------
    GeometryError
        When the coordinates cannot be longitudes and latitudes, or a ring goes round a
        pole.
    MissingDependencyError
        When pyproj is not installed.

    Examples
    --------
    >>> import shapely
    >>> from medial_denoise.io import InputShape
    >>> lake = InputShape("lake", shapely.box(10, 50, 10.01, 50.01), "geometry",
    ...                   reader="geojson")
    >>> local = localize(lake)
    >>> [round(v, 6) for v in local.georef.center], round(local.data.area / 1e3)  # 1000 m^2
    ([10.005, 50.005], 797)
    >>> localize(lake, planar=True) is lake
    True
    """
    from ..io.georef import Georef
    from .antimeridian import unwrap_longitudes
    from .crs import check_scale, local_projection

    crs = _geographic(shape, planar)
    if crs is None:
        if _is_raster(shape) and not shape.georef.square:  # lon/lat with --planar
            _pixel_grid_refused(shape)
        return shape
    geom = shape.data
    if _is_raster(shape):
        from .outline import mask_outline

        geom = mask_outline(shape.data, shape.georef, connectivity=connectivity)
    _check_range(geom, crs)
    geom = unwrap_longitudes(_repaired(geom))
    projection = local_projection(geom, _pyproj_crs(crs))
    local = projection.forward(geom)
    check_scale(local)
    grid = None
    if _is_raster(shape):  # its mask and skeleton are drawn back on its own pixel grid
        grid = (tuple(int(n) for n in shape.data.shape), tuple(shape.georef.transform))
    georef = Georef(crs, center=(projection.lon, projection.lat), pixel_grid=grid)
    return dataclasses.replace(shape, data=local, kind="geometry", georef=georef)


def _pixel_grid_refused(shape):
    """Raise for a lon/lat raster whose pixels are not square, to be used as it is."""
    from ..errors import ReadError
    from ..io.georef import check_square

    try:
        check_square(shape.georef.transform)
    except ReadError as exc:
        raise ReadError(
            f"{shape.source}: {exc} in degrees; compute it in metres (without --planar)"
        ) from None


def _repaired(geom):
    """Repair an invalid geometry in longitude and latitude, before it is projected.

    The same repair and message as :func:`medial_denoise.sample_boundary`, which would
    otherwise report the place in metres. A geometry with no area after repair is refused
    (:func:`repaired_parts`).
    """
    import warnings

    import shapely

    from ..errors import GeometryRepairWarning

    if geom.is_valid:
        return geom
    parts = repaired_parts(geom)
    warnings.warn(
        f"invalid geometry ({shapely.is_valid_reason(geom)}) was repaired with shapely.make_valid",
        GeometryRepairWarning,
        stacklevel=3,
    )
    return shapely.MultiPolygon(parts)


def repaired_parts(geom):
    """The polygons with an area of ``shapely.make_valid(geom)``, for an invalid `geom`.

    Raises
    ------
    GeometryError
        If there is none, with :func:`medial_denoise.sample_boundary`'s message. Projected,
        such a geometry's rounding would give it an area (a flat ring along the equator,
        222 km long, became an object of 7.6e-7 m²), so it is refused before.
    """
    import shapely

    from ..errors import GeometryError

    repaired = shapely.make_valid(geom)
    flat = shapely.get_parts(repaired)
    while any(g.geom_type in ("MultiPolygon", "GeometryCollection") for g in flat):
        flat = shapely.get_parts(flat)
    parts = [p for p in flat if p.geom_type == "Polygon" and p.area > 0]
    if not parts:
        reason = shapely.is_valid_reason(geom)
        raise GeometryError(f"invalid geometry ({reason}) has no area after repair")
    return parts


@functools.lru_cache(maxsize=64)
def _pyproj_crs(crs):
    from .crs import as_crs

    return as_crs(crs)


def ellipsoid_axes(crs):
    """The semi-major and semi-minor axes (metres) of the ellipsoid of the CRS named `crs`.

    Examples
    --------
    >>> ellipsoid_axes("OGC:CRS84")
    (6378137.0, 6356752.314245179)
    """
    ellipsoid = _pyproj_crs(crs).ellipsoid
    return float(ellipsoid.semi_major_metre), float(ellipsoid.semi_minor_metre)


@functools.lru_cache(maxsize=256)
def _projection(crs, center):
    from .crs import LocalProjection

    return LocalProjection(_pyproj_crs(crs), *center)


def from_local(geometry, crs, center):
    """Map a geometry from the local projection at `center` back to `crs`, cut at ±180.

    Parameters
    ----------
    geometry : shapely geometry or (N,) ndarray of them
        In metres, in the projection of :func:`localize`.
    crs : str
        The geographic CRS.
    center : tuple of 2 float
        ``(lon, lat)`` of the projection.

    Returns
    -------
    shapely geometry or (N,) ndarray of them
        In `crs`'s longitude and latitude; a geometry crossing the antimeridian is cut
        there (:func:`~.antimeridian.cut_at_antimeridian`), and a polygonal one is valid
        (:func:`inverse_valid`).

    Examples
    --------
    A 0.01 degree square at 50 degrees north, to metres and back:

    >>> import shapely
    >>> from medial_denoise.io import InputShape
    >>> lake = InputShape("lake", shapely.box(10, 50, 10.01, 50.01), "geometry",
    ...                   reader="geojson")
    >>> local = localize(lake)
    >>> back = from_local(local.data, "EPSG:4326", local.georef.center)
    >>> back.geom_type, [round(v, 6) for v in back.bounds]
    ('Polygon', [10.0, 50.0, 10.01, 50.01])
    """
    return inverse_valid(_projection(crs, tuple(center)), geometry)


def inverse_valid(projection, geometry):
    """Map `geometry` back through a local `projection`, cut at ±180, polygons kept valid.

    A union of circles is valid in metres, but where its rings come within rounding of
    themselves (as they did, until the reconstruction's caps were made to share their
    chords exactly, for four in ten of the Natural Earth lakes), the (non-linear) inverse
    projection can make them cross by a few 1e-14 degrees, which GIS tools refuse in
    overlays. Such a polygon is made valid again (``shapely.make_valid``, its polygonal
    parts: the area moves by rounding only).

    Parameters
    ----------
    projection : medial_denoise.geo.crs.LocalProjection
    geometry : shapely geometry or (N,) ndarray of them
        In the projection's metres.

    Returns
    -------
    shapely geometry or (N,) ndarray of them
    """
    back = projection.inverse(geometry)
    if isinstance(back, np.ndarray):
        return np.array([_valid_cut(g) for g in back], dtype=object)
    return _valid_cut(back)


def _valid_cut(geometry):
    import shapely

    from .antimeridian import cut_at_antimeridian

    geometry = cut_at_antimeridian(geometry)
    if geometry is None or geometry.geom_type not in ("Polygon", "MultiPolygon"):
        return geometry
    if geometry.is_valid:
        return geometry
    fixed = shapely.make_valid(geometry)
    parts = shapely.get_parts(fixed)
    if fixed.geom_type == "GeometryCollection":  # polygons, and the lines where they touched
        parts = [p for g in parts for p in shapely.get_parts(g)]
    polygons = [p for p in parts if p.geom_type == "Polygon" and not p.is_empty]
    if len(polygons) == 1:
        return polygons[0]
    return shapely.MultiPolygon(polygons)


def to_lonlat(xy, crs, center):
    """Map points from the local projection at `center` back to `crs`, not cut at ±180.

    Parameters
    ----------
    xy : (N, 2) array_like of float
        Metres in the projection of :func:`localize`.
    crs : str
        The geographic CRS.
    center : sequence of 2 float
        ``(lon, lat)`` of the projection.

    Returns
    -------
    (N, 2) ndarray of float
        `crs`'s longitude and latitude (its ``x`` and ``y``); longitudes stay within 180
        degrees of the centre's, so points beyond the antimeridian keep going past ±180.

    Examples
    --------
    >>> to_lonlat([[0.0, 0.0], [0.0, 1000.0]], "EPSG:4326", (10.0, 60.0)).round(5).tolist()
    [[10.0, 60.0], [10.0, 60.00898]]
    """
    return _projection(crs, tuple(float(v) for v in center)).inverse_points(xy)
