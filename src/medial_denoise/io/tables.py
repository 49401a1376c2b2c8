"""The centreline and shape tables of one input, in map coordinates, for the GIS writers.

From the results of an input's shapes (``(InputShape, DenoiseResult)`` pairs) these are the
rows of :mod:`medial_denoise.geo.rows`, each with the shape's properties, ``feature`` (its
output name, ``STEM.ID``), and its geometry in map coordinates (a GeoTIFF's pixels mapped by
its :class:`~.georef.Georef`). Units: the CRS's (``_m``, ``_deg``...), ``_px`` for a plain
image, ``_deg`` for GeoJSON (RFC 7946 longitude and latitude; a legacy ``crs`` member's CRS
when it has one) computed as they are (``--planar``); for WKT its ``SRID=N;`` prefix's CRS
(``EPSG:N``) as for a GeoJSON ``crs`` member, no suffix without one. Longitude and
latitude computed in a local projection (:mod:`medial_denoise.geo.localize`, the command
line's default) give ``_m``, geometry back in the input's CRS.
"""

from __future__ import annotations

from dataclasses import dataclass

from .georef import PIXEL_CRS_WKT

__all__ = ["CRS84", "Tables", "input_tables", "output_crs", "output_unit"]

#: RFC 7946's CRS: WGS 84 longitude and latitude.
CRS84 = "OGC:CRS84"
_LONLAT = {
    "OGC:CRS84",
    "EPSG:4326",
    "EPSG:4979",
    "EPSG:4269",
    "urn:ogc:def:crs:OGC:1.3:CRS84",
    "urn:ogc:def:crs:EPSG::4326",
}


def output_crs(shape):
    """The CRS of `shape`'s vector outputs, or None.

    Its georef's; for GeoJSON, WKT and a result reloaded from ``STEM.axis.json`` the name in
    its legacy ``crs`` member (a WKT's ``SRID=N;`` prefix), else CRS84 (RFC 7946) for
    GeoJSON, None for the others.

    Parameters
    ----------
    shape : InputShape

    Returns
    -------
    str or None
        ``'AUTHORITY:CODE'`` or WKT; None for other inputs (images) and for WKT without an
        SRID.

    Examples
    --------
    >>> import shapely
    >>> from medial_denoise.io import InputShape
    >>> box = shapely.box(0, 0, 1, 1)
    >>> utm = {"type": "name", "properties": {"name": "EPSG:32633"}}
    >>> output_crs(InputShape("a", box, "geometry", reader="geojson"))
    'OGC:CRS84'
    >>> output_crs(InputShape("a", box, "geometry", reader="wkt", crs=utm))
    'EPSG:32633'
    >>> output_crs(InputShape("a", box, "geometry", reader="wkt")) is None
    True
    """
    georef = getattr(shape, "georef", None)
    if georef is not None:
        return georef.crs
    if shape.reader not in ("geojson", "wkt", "axis-json"):  # axis-json: read_axis_json's
        return None
    legacy = getattr(shape, "crs", None)
    name = (legacy.get("properties") or {}).get("name") if isinstance(legacy, dict) else None
    if isinstance(name, str) and name.strip():
        return str(name)
    return CRS84 if shape.reader == "geojson" else None


def output_unit(shape):
    """The unit suffix of `shape`'s measured columns (see the module docstring).

    Parameters
    ----------
    shape : InputShape

    Returns
    -------
    str
        ``'m'``, ``'deg'``, ``'ft'``..., ``'px'`` for a plain image, ``''`` when unknown.

    Examples
    --------
    >>> import numpy as np, shapely
    >>> from medial_denoise.io import InputShape
    >>> box = shapely.box(0, 0, 1, 1)
    >>> utm = {"type": "name", "properties": {"name": "EPSG:32633"}}
    >>> [output_unit(s) for s in (InputShape("a", box, "geometry", reader="geojson"),
    ...                            InputShape("a", box, "geometry", reader="wkt", crs=utm),
    ...                            InputShape("a", box, "geometry", reader="wkt"),
    ...                            InputShape("a", np.ones((2, 2), bool), "mask", reader="image"))]
    ['deg', 'm', '', 'px']
    """
    georef = getattr(shape, "georef", None)
    if georef is not None and georef.local:
        return "m"
    crs = output_crs(shape)
    if crs is not None:
        if crs in _LONLAT:
            return "deg"
        from ..geo.crs import unit_suffix

        return unit_suffix(crs)
    return "px" if shape.kind == "mask" else ""


def coordinate_system(shape):
    """``'map'`` (georeferenced), ``'image'`` (pixels) or ``'geometry'`` (own coordinates)."""
    if getattr(shape, "georef", None) is not None:
        return "map"
    return "image" if shape.kind == "mask" else "geometry"


@dataclass(frozen=True)
class Tables:
    """The rows of one input.

    Attributes
    ----------
    centerlines, shapes : list of (shapely geometry, dict)
        Geometry in map coordinates and properties, in shape order then branch order.
    crs : str or None
        Their CRS (``'EPSG:...'``, WKT, ``'OGC:CRS84'``), :data:`PIXEL_CRS_WKT` for a plain
        image, or None.
    coordinate_system : {'map', 'image', 'geometry'}
    unit : str

    Examples
    --------
    A 100 x 10 strip read from WKT in UTM (``SRID=32633``): five branches and one shape, in
    metres:

    >>> import shapely
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape
    >>> utm = {"type": "name", "properties": {"name": "EPSG:32633"}}
    >>> shape = InputShape("strip", shapely.box(0, 0, 100, 10), "geometry", {"name": "x"},
    ...                    "wkt", "strip.wkt", "wkt", crs=utm)
    >>> t = input_tables([(shape, md.denoise(shape.data))])
    >>> t.crs, t.unit, t.coordinate_system, len(t.centerlines), len(t.shapes)
    ('EPSG:32633', 'm', 'geometry', 5, 1)
    >>> geometry, row = t.shapes[0]
    >>> geometry.geom_type, row["feature"], round(row["area_m2"])
    ('MultiPolygon', 'strip', 1000)
    """

    centerlines: list
    shapes: list
    crs: str | None
    coordinate_system: str
    unit: str


def input_tables(pairs):
    """Return the :class:`Tables` of one input's ``(shape, result)`` pairs (at least one).

    Examples
    --------
    >>> import shapely, medial_denoise as md
    >>> from medial_denoise.io import InputShape
    >>> shape = InputShape("a.0", shapely.box(0, 0, 100, 10), "geometry", {"name": "x"},
    ...                    "wkt", "a.wkt", "wkt")
    >>> t = input_tables([(shape, md.denoise(shape.data))])
    >>> t.unit, t.crs, list(t.centerlines[0][1])[:4]
    ('', None, ['name', 'feature', 'branch', 'object'])
    """
    from ..geo.rows import branch_rows, shape_row

    first = pairs[0][0]
    unit = output_unit(first)
    crs = output_crs(first)
    system = coordinate_system(first)
    if crs is None and system == "image":
        crs = PIXEL_CRS_WKT
    lines, shapes = [], []
    for shape, result in pairs:
        georef = getattr(shape, "georef", None)
        scale = 1.0 if georef is None else georef.scale
        to_map = (lambda g: g) if georef is None else georef.to_map
        base = {**shape.properties, "feature": shape.name}
        for geom, record in branch_rows(result, unit=unit, scale=scale):
            lines.append((to_map(geom), {**base, **record}))
        geom, record = shape_row(result, unit=unit, scale=scale)
        shapes.append((to_map(geom), {**base, **record}))
    return Tables(lines, shapes, crs, system, unit)
