"""Coordinate reference systems: local metric projections and the unit of a CRS.

A *geographic* CRS has angular coordinates (longitude and latitude, the GeoJSON default):
distances and areas in degrees mean nothing on the ground. Each feature of such data is
therefore processed in a *local projection*: an azimuthal equidistant projection centred on
the feature's centroid, on the CRS's own datum, in metres. Distances from the centre are
exact and distortion stays below 0.1 % within about 250 km of it (the scale error at angular
distance ``c`` is ``c / sin(c) - 1``), which covers a lake or a river reach. A projected CRS
is used as it is, in its own unit. pyproj is imported when a function here is called.
"""

from __future__ import annotations

import re

import numpy as np

from ._deps import require

__all__ = [
    "EARTH_RADIUS",
    "MAX_SCALE_ERROR",
    "LocalProjection",
    "as_crs",
    "check_scale",
    "is_geographic",
    "local_projection",
    "scale_error",
    "unit_suffix",
]

_UNIT_SUFFIXES = {
    "metre": "m",
    "meter": "m",
    "kilometre": "km",
    "foot": "ft",
    "US survey foot": "ftUS",
    "degree": "deg",
}


def as_crs(crs):
    """Return `crs` (anything :meth:`pyproj.CRS.from_user_input` takes) as a pyproj CRS.

    None stays None.

    Parameters
    ----------
    crs : str, int, dict, pyproj.CRS or None
        ``'EPSG:4326'``, WKT, a PROJ string, an EPSG code...

    Returns
    -------
    pyproj.CRS or None

    Raises
    ------
    MissingDependencyError
        When pyproj is not installed (and `crs` is not None).

    Examples
    --------
    >>> as_crs("EPSG:32633").name, as_crs(4326).to_epsg(), as_crs(None)
    ('WGS 84 / UTM zone 33N', 4326, None)
    """
    if crs is None:
        return None
    pyproj = require("pyproj", "reading a coordinate reference system")
    return pyproj.CRS.from_user_input(crs)


def is_geographic(crs):
    """Whether `crs` has angular (longitude, latitude) coordinates; False for None.

    Parameters
    ----------
    crs : str, int, dict, pyproj.CRS or None
        Anything :func:`as_crs` takes.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_geographic("EPSG:4326"), is_geographic("EPSG:32633"), is_geographic(None)
    (True, False, False)
    """
    crs = as_crs(crs)
    return bool(crs is not None and crs.is_geographic)


def unit_suffix(crs):
    """Return the unit of a CRS's first axis as a column-name suffix (``'m'``, ``'deg'``...).

    Parameters
    ----------
    crs : pyproj.CRS, str or None
        The CRS.

    Returns
    -------
    str
        ``'m'``, ``'km'``, ``'ft'``, ``'ftUS'``, ``'deg'``, the unit's name made
        identifier-safe, or ``''`` when there is no CRS or its axes have no unit.

    Examples
    --------
    >>> unit_suffix("EPSG:32633"), unit_suffix("EPSG:4326"), unit_suffix(None)
    ('m', 'deg', '')
    """
    crs = as_crs(crs)
    if crs is None or not crs.axis_info:
        return ""
    name = crs.axis_info[0].unit_name or ""
    if name in _UNIT_SUFFIXES:
        return _UNIT_SUFFIXES[name]
    return re.sub(r"\W+", "_", name).strip("_")


class LocalProjection:
    """A local azimuthal equidistant projection centred on a point of a geographic CRS.

    Parameters
    ----------
    crs : pyproj.CRS
        The geographic CRS of the data (x = longitude, y = latitude, as GeoPandas has it).
    lon, lat : float
        The centre, in `crs`'s longitude and latitude (degrees).

    Attributes
    ----------
    crs : pyproj.CRS
        The geographic CRS.

    Notes
    -----
    For a CRS in degrees from Greenwich (nearly all), the projection is a PROJ pipeline on
    the CRS's ellipsoid (``unitconvert`` then ``aeqd``), which takes a fraction of a
    millisecond to set up; otherwise a :class:`pyproj.crs.ProjectedCRS` on the CRS's datum
    (about 0.1 s per feature).

    Examples
    --------
    Centred on 10 E, 50 N: the centre maps to the origin, 0.01 degree north to about 1112 m:

    >>> import shapely
    >>> p = LocalProjection(as_crs("EPSG:4326"), 10.0, 50.0)
    >>> p.forward(shapely.Point(10.0, 50.0)).wkt
    'POINT (0 0)'
    >>> round(p.forward(shapely.Point(10.0, 50.01)).y, 1)
    1112.3
    >>> p.inverse_points([[0.0, 1112.2916]]).round(6).tolist()
    [[10.0, 50.01]]
    """

    def __init__(self, crs, lon, lat):
        pyproj = require("pyproj", "a local projection")
        self.crs = crs
        self.lon, self.lat = float(lon), float(lat)
        ellipsoid = crs.ellipsoid
        unit = crs.axis_info[0].unit_name if crs.axis_info else ""
        if crs.prime_meridian.longitude == 0 and unit == "degree" and ellipsoid is not None:
            shape = f"+a={ellipsoid.semi_major_metre!r} +b={ellipsoid.semi_minor_metre!r}"
            pipeline = (
                "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
                f"+step +proj=aeqd +lat_0={lat!r} +lon_0={lon!r} {shape}"
            )
            forward = pyproj.Transformer.from_pipeline(pipeline)
            self._forward = forward.transform
            self._inverse = self._continuous(
                lambda x, y: forward.transform(x, y, direction="INVERSE")
            )
            return
        from pyproj.crs import ProjectedCRS
        from pyproj.crs.coordinate_operation import AzimuthalEquidistantConversion

        local = ProjectedCRS(
            conversion=AzimuthalEquidistantConversion(
                latitude_natural_origin=lat, longitude_natural_origin=lon
            ),
            geodetic_crs=crs.geodetic_crs,
        )
        self._forward = pyproj.Transformer.from_crs(crs, local, always_xy=True).transform
        self._inverse = self._continuous(
            pyproj.Transformer.from_crs(local, crs, always_xy=True).transform
        )

    def _continuous(self, inverse):
        """`inverse` with longitudes kept within 180 degrees of the centre (not wrapped).

        PROJ returns longitudes in [-180, 180]; a feature that crosses the antimeridian
        (see :mod:`.antimeridian`) needs them continuous about its centre instead.
        """
        lon0 = self.lon

        def fn(x, y):
            lon, lat = inverse(x, y)
            lon = np.asarray(lon, dtype=np.float64)
            far = np.abs(lon - lon0) > 180.0
            if far.any():
                lon = np.where(far, lon - 360.0 * np.round((lon - lon0) / 360.0), lon)
            return lon, lat

        return fn

    @staticmethod
    def _apply(transform, geometry):
        import shapely

        def fn(xy):
            x, y = transform(xy[:, 0], xy[:, 1])
            return np.column_stack([x, y])

        return shapely.transform(geometry, fn)

    def forward(self, geometry):
        """Return a shapely geometry (or array of them) in the local projection (metres)."""
        return self._apply(self._forward, geometry)

    def inverse(self, geometry):
        """Return a shapely geometry (or array of them) from the local projection back."""
        return self._apply(self._inverse, geometry)

    def inverse_points(self, xy):
        """Return points ``(x, y)`` of the local projection back in `crs`'s coordinates.

        Parameters
        ----------
        xy : (N, 2) array_like of float
            Metres in the projection.

        Returns
        -------
        (N, 2) ndarray of float
            Longitude and latitude (`crs`'s ``x`` and ``y``), longitudes within 180 degrees
            of the centre's (not wrapped to [-180, 180]), as :meth:`inverse` gives them.
        """
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        x, y = self._inverse(xy[:, 0], xy[:, 1])
        return np.column_stack([x, y]).astype(np.float64, copy=False)


#: Mean Earth radius (IUGG), metres: the angular distance of a point from the centre.
EARTH_RADIUS = 6371008.8

#: Scale error of a local projection above which a feature is warned about (1 %).
MAX_SCALE_ERROR = 0.01


def scale_error(local):
    """Return the largest scale error of a local projection over a projected geometry.

    In an azimuthal equidistant projection distances from the centre are true; across
    them the scale at angular distance ``c`` is ``c / sin(c)``, so the error is
    ``c / sin(c) - 1`` at the vertex farthest from the centre (0.03 % at 250 km, 0.1 % at
    about 490 km, 1 % at about 1550 km).

    Parameters
    ----------
    local : shapely geometry
        In metres, in the projection (centre at the origin).

    Returns
    -------
    float
        ``inf`` from a quarter of the way round the Earth and beyond.

    Examples
    --------
    >>> import shapely
    >>> round(100 * scale_error(shapely.box(-250e3, -10, 250e3, 10)), 3)  # per cent
    0.026
    """
    import shapely

    xy = shapely.get_coordinates(local)
    if not len(xy):
        return 0.0
    c = float(np.hypot(xy[:, 0], xy[:, 1]).max()) / EARTH_RADIUS
    if c >= np.pi / 2:
        return float("inf")
    return float(c / np.sin(c) - 1.0) if c > 0 else 0.0


def check_scale(local, where="the feature"):
    """Warn (UserWarning) when a feature's local projection is off by more than 1 %.

    Parameters
    ----------
    local : shapely geometry
        The feature in metres in its local projection (centred on the origin).
    where : str, optional
        How the warning names the feature.

    Returns
    -------
    float
        :func:`scale_error` of `local`, warned about when above :data:`MAX_SCALE_ERROR`.

    Examples
    --------
    A feature reaching 2000 km from its centre is 1.7 % off at its ends; 200 km is not:

    >>> import warnings
    >>> import shapely
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     far = check_scale(shapely.box(-2000e3, -10, 2000e3, 10), "lake 3")
    ...     near = check_scale(shapely.box(-200e3, -10, 200e3, 10))
    >>> round(100 * far, 1), round(100 * near, 2), len(caught)
    (1.7, 0.02, 1)
    >>> str(caught[0].message)[:60]
    'lake 3 reaches 2,000 km from its centre: lengths and widths '
    """
    import warnings

    error = scale_error(local)
    if error > MAX_SCALE_ERROR:
        import shapely

        xy = shapely.get_coordinates(local)
        reach = float(np.hypot(xy[:, 0], xy[:, 1]).max()) / 1e3
        what = (
            "beyond a quarter of the globe"
            if not np.isfinite(error)
            else f"up to {100 * error:.1f} %"
        )
        warnings.warn(
            f"{where} reaches {reach:,.0f} km from its centre: lengths and widths across "
            f"that distance are off by {what} in its local projection; project it to a "
            "suitable CRS first or split it",
            UserWarning,
            stacklevel=3,
        )
    return error


def local_projection(geometry, crs):
    """Return the local projection centred on `geometry`, for a geographic `crs`.

    Parameters
    ----------
    geometry : shapely geometry
        A feature in `crs`'s longitude and latitude.
    crs : pyproj.CRS or str
        A geographic CRS.

    Returns
    -------
    LocalProjection
        Centred on the middle of the feature's bounding box (in longitude and latitude).

    Examples
    --------
    >>> import shapely
    >>> p = local_projection(shapely.box(10.0, 50.0, 10.01, 50.01), "EPSG:4326")
    >>> round(p.forward(shapely.box(10.0, 50.0, 10.01, 50.01)).area / 1e3)  # km^2 * 1000
    797
    """
    xmin, ymin, xmax, ymax = geometry.bounds
    return LocalProjection(as_crs(crs), (xmin + xmax) / 2.0, (ymin + ymax) / 2.0)
