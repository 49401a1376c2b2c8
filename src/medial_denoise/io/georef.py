"""Where an input lies on the map: its CRS and, for a raster, its pixel-to-map transform.

A :class:`Georef` travels with an :class:`~medial_denoise.io.InputShape` read from a
GeoPackage, Shapefile, FlatGeobuf or GeoTIFF. Results are computed in the input's own
coordinates (pixels for a GeoTIFF: ``x`` the column, ``y`` the row, pixel centres at
integers); the vector writers pass them through :meth:`Georef.to_map` so their files are in
map coordinates and that CRS, widths in map units (radius times the pixel size). Inputs in
longitude and latitude, GeoTIFFs too, are computed in a local projection in metres instead
(:mod:`medial_denoise.geo.localize`): their Georef then has a ``center``.

An image without georeferencing has no map position: its GeoJSON says so in a legacy
``crs`` member holding :data:`PIXEL_CRS_WKT`, an engineering CRS that GDAL (and so QGIS)
reads as a local Cartesian system instead of taking the pixel numbers for longitude and
latitude.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ReadError

__all__ = [
    "LOCAL_NOTE",
    "PIXEL_CRS_WKT",
    "Georef",
    "check_square",
    "crs_member",
    "georeference_geojson",
    "local_projection_member",
]

#: ``coordinate_note`` of the GeoJSON of a geographic input computed in a local projection.
LOCAL_NOTE = (
    "longitude and latitude; radius_m, width_*_m and area_m2 in metres (m2), computed in a "
    "local azimuthal equidistant projection centred on the feature (member local_projection)"
)

#: An engineering CRS for image coordinates (x = column east, y = row south), WKT2.
PIXEL_CRS_WKT = (
    'ENGCRS["image pixels",EDATUM["image"],CS[Cartesian,2],'
    'AXIS["x (column)",east,LENGTHUNIT["pixel",1]],'
    'AXIS["y (row)",south,LENGTHUNIT["pixel",1]]]'
)


def crs_member(crs):
    """Return the legacy GeoJSON ``crs`` member naming `crs` (a string), or None.

    Examples
    --------
    >>> crs_member("EPSG:32633")
    {'type': 'name', 'properties': {'name': 'EPSG:32633'}}
    """
    return None if crs is None else {"type": "name", "properties": {"name": str(crs)}}


@dataclass(frozen=True)
class Georef:
    """The CRS of an input and, for a raster, the affine from pixels to map coordinates.

    Attributes
    ----------
    crs : str or None
        The CRS as ``'AUTHORITY:CODE'`` (``'EPSG:4326'``) or WKT; None when unknown.
    transform : tuple of 6 float or None
        A raster's affine in the GDAL / rasterio order ``(a, b, c, d, e, f)``:
        the corner of pixel ``(row, col)`` is at ``x = a * col + b * row + c``,
        ``y = d * col + e * row + f``. None for vector inputs (already in map coordinates).
    center : tuple of 2 float or None
        For a vector input in a geographic CRS computed in metres: the ``(lon, lat)``
        centre of the local azimuthal equidistant projection the result is in
        (:mod:`medial_denoise.geo.localize`); :meth:`to_map` then projects back to `crs`
        and cuts at the antimeridian. None otherwise.
    square : bool
        Whether a raster's pixels must be square and axis-aligned (checked), so that it
        can be computed on its pixel grid and `scale` is one unit. False only for a
        GeoTIFF in longitude and latitude, which is outlined and computed in metres
        (:func:`medial_denoise.geo.localize.localize`), never on its grid: any affine
        then does (pixels of 1" x 2" above 50° N, a rotated grid).
    pixel_grid : tuple or None
        For a GeoTIFF in longitude and latitude computed in metres (a `center`): its pixel
        grid, ``((H, W), (a, b, c, d, e, f))``, the raster's shape and affine (as
        `transform`), on which its mask and skeleton are drawn
        (:func:`medial_denoise.io.raster.lonlat_grid`). None otherwise.

    Examples
    --------
    A 10 m UTM grid: pixel centres map to map coordinates, lengths scale by 10:

    >>> import shapely
    >>> g = Georef("EPSG:32633", (10.0, 0.0, 500000.0, 0.0, -10.0, 6000000.0))
    >>> g.scale, g.local, g.square
    (10.0, False, True)
    >>> g.to_map(shapely.Point(2, 1)).wkt   # the centre of pixel (row 1, col 2)
    'POINT (500025 5999985)'
    """

    crs: str | None = None
    transform: tuple | None = None
    center: tuple | None = None
    square: bool = True
    pixel_grid: tuple | None = None

    def __post_init__(self):
        if self.transform is not None and self.square:
            check_square(self.transform)

    @property
    def local(self):
        """bool: Whether results are in a local metric projection (see `center`)."""
        return self.center is not None

    @property
    def scale(self):
        """float: Map units per result unit (the pixel size for a raster, else 1).

        Raises
        ------
        ReadError
            For a raster whose pixels are not square and axis-aligned (``square=False``).
        """
        if self.transform is None:
            return 1.0
        check_square(self.transform)
        return abs(float(self.transform[0]))

    def to_map(self, geometry):
        """Return a shapely geometry (or array of them) in map coordinates.

        Examples
        --------
        >>> import shapely
        >>> g = Georef("EPSG:32633", (10.0, 0.0, 500000.0, 0.0, -10.0, 6000000.0))
        >>> g.to_map(shapely.Point(0, 0)).wkt   # the centre of the top-left pixel
        'POINT (500005 5999995)'
        """
        if self.center is not None:
            from ..geo.localize import from_local

            return from_local(geometry, self.crs, self.center)
        if self.transform is None:
            return geometry
        import shapely

        a, b, c, d, e, f = map(float, self.transform)

        def fn(xy):
            col, row = xy[:, 0] + 0.5, xy[:, 1] + 0.5  # pixel centres are at integers
            return np.column_stack([a * col + b * row + c, d * col + e * row + f])

        return shapely.transform(geometry, fn)


def check_square(transform):
    """Raise ReadError unless the raster affine `transform` has square, axis-aligned pixels.

    Examples
    --------
    >>> check_square((10.0, 0.0, 500000.0, 0.0, -10.0, 6000000.0))
    >>> try:
    ...     check_square((0.001, 0.0, 10.0, 0.0, -0.0005, 60.0))
    ... except ReadError as exc:
    ...     print(str(exc)[:51])
    the raster's pixels are not square and axis-aligned
    """
    a, b, _, d, e, _ = transform
    if b != 0 or d != 0 or not math.isclose(abs(a), abs(e), rel_tol=1e-6):
        raise ReadError(
            f"the raster's pixels are not square and axis-aligned (transform "
            f"{tuple(transform)}); widths would have no single unit"
        )


def georeference_geojson(doc, shape):
    """Return the ``STEM.axis.geojson`` dict `doc` of `shape` placed on the map.

    A GeoTIFF input's coordinates are mapped by its :class:`Georef` (radii and widths
    scaled by the pixel size), ``coordinate_system`` becomes ``'map'`` and a legacy ``crs``
    member names the CRS. A plain image's `doc` gets the ``crs`` member of
    :data:`PIXEL_CRS_WKT`. Any other `doc` is returned as it is.

    Parameters
    ----------
    doc : dict
        From :func:`medial_denoise.io.axis_to_geojson`; not modified.
    shape : InputShape
        The input it was made from.

    Returns
    -------
    dict

    Examples
    --------
    The axis of a 10 x 20 pixel rectangle of a GeoTIFF with 10 m pixels, placed on the map:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape, axis_to_geojson
    >>> mask = np.zeros((20, 30), dtype=bool)
    >>> mask[5:15, 5:25] = True
    >>> doc = axis_to_geojson(md.denoise(mask))
    >>> georef = Georef("EPSG:32633", (10.0, 0.0, 500000.0, 0.0, -10.0, 6000000.0))
    >>> placed = georeference_geojson(doc, InputShape("g", mask, "mask", georef=georef))
    >>> doc["coordinate_system"], placed["coordinate_system"], placed["crs"]["properties"]
    ('image', 'map', {'name': 'EPSG:32633'})
    >>> round(placed["features"][-1]["properties"]["area"], -2)   # 200 pixels of 100 m²
    20000.0
    """
    georef = getattr(shape, "georef", None)
    if georef is not None and georef.local:
        return _local_geojson(doc, georef)
    if georef is None or georef.transform is None:
        if getattr(shape, "kind", None) == "mask" and georef is None:
            return {**doc, "crs": crs_member(PIXEL_CRS_WKT)}
        return doc
    import shapely.geometry

    from .axis_geojson import geometry_to_geojson

    s = georef.scale
    features = []
    for feature in doc["features"]:
        if feature["geometry"] is None:  # an empty shape
            features.append(feature)
            continue
        geom = georef.to_map(shapely.geometry.shape(feature["geometry"]))
        props = dict(feature["properties"])
        if props.get("kind") == "shape":
            geometry = geometry_to_geojson(geom)
            props["area"] = float(geom.area)
        else:
            geometry = json.loads(shapely.to_geojson(geom))
            props["radius"] = [None if r is None else r * s for r in props["radius"]]
            for key in ("width_mean", "width_min", "width_max"):
                props[key] = props[key] * s
        features.append({**feature, "geometry": geometry, "properties": props})
    out = {k: v for k, v in doc.items() if k != "features"}
    out["coordinate_system"] = "map"
    out["coordinate_note"] = (
        "map coordinates of the GeoTIFF's CRS (member crs); radius and widths in its units"
    )
    out["crs"] = crs_member(georef.crs)
    out["features"] = features
    return out


#: Properties of the axis GeoJSON renamed with the metre unit for a local projection.
_METRES = {
    "radius": "radius_m",
    "width_mean": "width_mean_m",
    "width_min": "width_min_m",
    "width_max": "width_max_m",
}


def _local_geojson(doc, georef):
    """`doc` (computed in `georef`'s local projection) back in longitude and latitude."""
    import shapely.geometry

    from .axis_geojson import geometry_to_geojson

    features = []
    for feature in doc["features"]:
        props = dict(feature["properties"])
        if props.get("kind") == "shape":
            props = {("area_m2" if k == "area" else k): v for k, v in props.items()}
        else:
            props = {_METRES.get(k, k): v for k, v in props.items()}
        if feature["geometry"] is None:  # an empty shape
            features.append({**feature, "properties": props})
            continue
        geom = georef.to_map(shapely.geometry.shape(feature["geometry"]))
        if props.get("kind") == "shape":
            geometry = geometry_to_geojson(geom)
        else:
            geometry = json.loads(shapely.to_geojson(geom))
        features.append({**feature, "geometry": geometry, "properties": props})
    out = {k: v for k, v in doc.items() if k != "features"}
    out["coordinate_system"] = "map"
    out["coordinate_note"] = LOCAL_NOTE
    out["local_projection"] = local_projection_member(georef)
    out["features"] = features
    return out


def local_projection_member(georef):
    """The ``local_projection`` member describing `georef`'s local projection (a dict).

    ``proj`` is the projection as a PROJ string, on the ellipsoid of `georef`'s CRS
    (pyproj is needed, as for the projection itself).

    Examples
    --------
    >>> local_projection_member(Georef("OGC:CRS84", center=(10.5, 50.0)))["proj"]
    '+proj=aeqd +lat_0=50.0 +lon_0=10.5 +a=6378137.0 +b=6356752.314245179 +units=m +no_defs'
    """
    from ..geo.localize import ellipsoid_axes

    lon, lat = georef.center
    a, b = ellipsoid_axes(georef.crs)
    return {
        "crs": georef.crs,
        "center": [lon, lat],
        "proj": f"+proj=aeqd +lat_0={lat!r} +lon_0={lon!r} +a={a!r} +b={b!r} +units=m +no_defs",
        "unit": "m",
    }
