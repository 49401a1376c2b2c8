"""Read polygons from GeoJSON and WKT text files.

GeoJSON (RFC 7946) may hold a bare geometry, a ``Feature`` or a ``FeatureCollection``; each
geometry must be a ``Polygon`` or a ``MultiPolygon`` (holes are kept). A ``FeatureCollection``
gives one shape per feature, named by the feature's ``id`` when it has one, else by its index
in the collection, and carrying the feature's ``properties``. A WKT file holds exactly one
``POLYGON`` or ``MULTIPOLYGON`` (an EWKT ``SRID=...;`` prefix is ignored). Z coordinates are
dropped; no reprojection is done (coordinates are used as they are).
"""

from __future__ import annotations

import json
import re

import numpy as np

from ..errors import EmptyInputError, ReadError

__all__ = ["POLYGON_TYPES", "read_geojson", "read_wkt", "geometry_from_geojson"]

#: The geometry types a shape may have.
POLYGON_TYPES = ("Polygon", "MultiPolygon")


def _read_text(path):
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ReadError(f"{path}: not UTF-8 text ({exc})") from exc
    except OSError as exc:
        raise ReadError(f"{path}: cannot read the file ({exc.strerror or exc})") from exc


def _check_polygonal(geom, where):
    import shapely

    if geom.geom_type not in POLYGON_TYPES:
        raise ReadError(
            f"{where} is a {geom.geom_type}; only Polygon and MultiPolygon are supported"
        )
    if geom.is_empty:
        raise EmptyInputError(f"{where} is an empty {geom.geom_type}")
    geom = shapely.force_2d(geom)
    if not np.isfinite(shapely.get_coordinates(geom)).all():
        raise ReadError(f"{where} has NaN or infinite coordinates")
    return geom


def geometry_from_geojson(obj, *, where="geometry"):
    """Convert a GeoJSON geometry object (a dict) to a shapely Polygon or MultiPolygon.

    Parameters
    ----------
    obj : dict
        A GeoJSON geometry, e.g. ``{"type": "Polygon", "coordinates": [...]}``.
    where : str, optional
        How to name the geometry in error messages.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon

    Raises
    ------
    ReadError
        When `obj` is not a geometry, is malformed, or is not polygonal.
    EmptyInputError
        When the polygon is empty.

    Examples
    --------
    >>> g = geometry_from_geojson(
    ...     {"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 0]]]})
    >>> g.area
    6.0
    """
    import shapely.geometry

    if obj is None:
        raise ReadError(f"{where} has no geometry (null)")
    if not isinstance(obj, dict) or not isinstance(obj.get("type"), str):
        raise ReadError(f"{where} is not a GeoJSON geometry object")
    kind = obj["type"]
    if kind not in POLYGON_TYPES:
        raise ReadError(f"{where} is a {kind}; only Polygon and MultiPolygon are supported")
    try:
        geom = shapely.geometry.shape(obj)
    except Exception as exc:  # shapely raises many types on malformed coordinates
        raise ReadError(f"{where}: malformed {kind} coordinates ({exc})") from exc
    return _check_polygonal(geom, where)


def _feature_label(feature, index):
    fid = feature.get("id")
    return f"feature {index}" + (f" (id {fid!r})" if fid is not None else "")


def _safe_name(value):
    return re.sub(r"[^\w.-]+", "_", str(value)).strip("._")


def read_geojson(path):
    """Read the polygons of a GeoJSON file.

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    list of (name_suffix, geometry, properties)
        ``name_suffix`` is None for a bare geometry or a single ``Feature``, else the
        feature's id (made file-name safe) or index; ``properties`` is a dict.

    Raises
    ------
    ReadError
        On invalid JSON, an object that is not GeoJSON, or a feature whose geometry is not
        a Polygon or MultiPolygon (the message names the feature).
    EmptyInputError
        When a collection has no feature or a polygon is empty.
    """
    text = _read_text(path)
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ReadError(f"{path}: invalid JSON ({exc})") from exc
    if not isinstance(obj, dict) or not isinstance(obj.get("type"), str):
        raise ReadError(f"{path}: not a GeoJSON object (no 'type' member)")
    kind = obj["type"]
    if kind == "FeatureCollection":
        features = obj.get("features")
        if not isinstance(features, list):
            raise ReadError(f"{path}: FeatureCollection without a 'features' list")
        if not features:
            raise EmptyInputError(f"{path}: the FeatureCollection has no features")
        out, seen = [], set()
        for i, feature in enumerate(features):
            geom, props = _read_feature(path, feature, i)
            fid = feature.get("id")
            suffix = (_safe_name(fid) if fid is not None else "") or str(i)
            if suffix in seen:
                suffix = f"{suffix}.{i}"
            seen.add(suffix)
            out.append((suffix, geom, props))
        return out
    if kind == "Feature":
        return [(None, *_read_feature(path, obj, None))]
    return [(None, geometry_from_geojson(obj, where=f"{path}: the geometry"), {})]


def _read_feature(path, feature, index):
    label = "the feature" if index is None else _feature_label(feature, index)
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise ReadError(f"{path}: {label} is not a GeoJSON Feature")
    geom = geometry_from_geojson(feature.get("geometry"), where=f"{path}: {label}")
    props = feature.get("properties")
    if props is not None and not isinstance(props, dict):
        raise ReadError(f"{path}: {label} has 'properties' that are not an object")
    return geom, dict(props or {})


_SRID = re.compile(r"^\s*SRID=\d+\s*;", re.IGNORECASE)


def read_wkt(path):
    """Read one Polygon or MultiPolygon from a WKT text file.

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon

    Raises
    ------
    ReadError
        When the text is not valid WKT, holds several geometries, or is not polygonal.
    EmptyInputError
        When the polygon is empty.
    """
    import shapely

    text = _SRID.sub("", _read_text(path)).strip()
    try:
        geom = shapely.from_wkt(text)
    except shapely.errors.GEOSException as exc:
        raise ReadError(f"{path}: invalid WKT ({exc})") from exc
    if geom is None:
        raise ReadError(f"{path}: invalid WKT (no geometry)")
    return _check_polygonal(geom, f"{path}: the WKT geometry")
