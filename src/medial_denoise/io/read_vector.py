"""Read polygons from GeoJSON and WKT text files.

GeoJSON (RFC 7946) may hold a bare geometry, a ``Feature`` or a ``FeatureCollection``; each
geometry must be a ``Polygon``, a ``MultiPolygon`` (holes are kept) or a
``GeometryCollection``, whose polygons are kept and whose other parts are dropped with a
:class:`~medial_denoise.boundary.DroppedPartsWarning` (``shapely.make_valid`` returns such
collections for many real outlines). A ``FeatureCollection`` gives one shape per feature,
named by the feature's ``id`` when it has one, else by its index in the collection, and
carrying the feature's ``properties``; a feature that cannot be read (``"geometry": null``,
NaN coordinates, a line) fails on its own (see :func:`read_geojson_items`). A legacy
top-level ``crs`` member (GeoJSON 2008) is kept and copied to the outputs. A WKT file holds
exactly one ``POLYGON``, ``MULTIPOLYGON`` or ``GEOMETRYCOLLECTION``; an EWKT ``SRID=N;``
prefix (PostGIS) is kept as the legacy member naming ``EPSG:N`` (:func:`read_ewkt`;
``SRID=0`` means no CRS, as in PostGIS). Z coordinates are dropped; no reprojection is done
here (coordinates are used as they are).
"""

from __future__ import annotations

import json
import pathlib
import re
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import EmptyInputError, GeometryError, MedialDenoiseError, ReadError
from .naming import safe_name

__all__ = [
    "POLYGON_TYPES",
    "GeoJSONItem",
    "check_polygonal",
    "read_geojson",
    "read_geojson_items",
    "raise_first_error",
    "read_ewkt",
    "read_wkt",
    "srid_crs",
    "geometry_from_geojson",
]

#: The geometry types a shape may have (a GeometryCollection gives its polygons).
POLYGON_TYPES = ("Polygon", "MultiPolygon", "GeometryCollection")


def _read_text(path):
    path = pathlib.Path(path)
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ReadError(f"{path}: not UTF-8 text ({exc})") from exc
    except OSError as exc:
        raise ReadError(f"{path}: cannot read the file ({exc.strerror or exc})") from exc


_SUPPORTED = "only Polygon, MultiPolygon and GeometryCollection are supported"


def check_polygonal(geom, where):
    """Return a shapely geometry as a Polygon or MultiPolygon, or raise naming `where`.

    The checks every reader applies: a polygonal type, not empty, 2D, finite coordinates,
    and a GeometryCollection reduced to its polygons
    (:func:`~medial_denoise.boundary.polygonal_parts`).

    Parameters
    ----------
    geom : shapely geometry
    where : str
        How messages name the geometry (``"lakes.geojson: feature 3"``).

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        Z coordinates dropped.

    Raises
    ------
    ReadError
        When the geometry is not polygonal or has NaN or infinite coordinates (the message
        starts with `where`).
    EmptyInputError
        When it is empty.

    Examples
    --------
    >>> import shapely
    >>> check_polygonal(shapely.box(0, 0, 2, 1), "a.wkt").area
    2.0
    >>> check_polygonal(shapely.LineString([(0, 0), (1, 1)]), "a.wkt: feature 3")
    Traceback (most recent call last):
        ...
    medial_denoise.errors.ReadError: a.wkt: feature 3 is a LineString; only Polygon, ...
    """
    import shapely

    from ..boundary import polygonal_parts

    if geom.geom_type not in POLYGON_TYPES:
        raise ReadError(f"{where} is a {geom.geom_type}; {_SUPPORTED}")
    if geom.is_empty:
        raise EmptyInputError(f"{where} is an empty {geom.geom_type}")
    geom = shapely.force_2d(geom)
    if not np.isfinite(shapely.get_coordinates(geom)).all():
        raise ReadError(f"{where} has NaN or infinite coordinates")
    try:
        return polygonal_parts(geom, where=where)
    except GeometryError as exc:
        raise ReadError(str(exc)) from None


def geometry_from_geojson(obj, *, where="geometry"):
    """Convert a GeoJSON geometry object (a dict) to a shapely Polygon or MultiPolygon.

    A ``GeometryCollection`` gives the MultiPolygon of its polygons (other parts are dropped
    with a :class:`~medial_denoise.boundary.DroppedPartsWarning`).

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
        When `obj` is not a geometry, is malformed, or holds no polygon.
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
        raise ReadError(f"{where} is a {kind}; {_SUPPORTED}")
    bad = _not_a_number(_coordinates(obj))
    if bad is not _NUMBERS:  # shapely reads "0" and true as numbers: a silent wrong shape
        raise ReadError(
            f"{where}: malformed {kind} coordinates (a position holds "
            f"{json.dumps(bad, default=str)[:40]}; GeoJSON positions are numbers)"
        )
    try:
        geom = shapely.geometry.shape(obj)
    except Exception as exc:  # shapely raises many types on malformed coordinates
        raise ReadError(f"{where}: malformed {kind} coordinates ({exc})") from exc
    return check_polygonal(geom, where)


def _coordinates(obj):
    """The ``coordinates`` of a geometry object, those of a collection's members in a list."""
    if "coordinates" in obj:
        return obj["coordinates"]
    members = obj.get("geometries")
    if isinstance(members, list):
        return [_coordinates(g) for g in members if isinstance(g, dict)]
    return []


#: What :func:`_not_a_number` returns when every leaf is a number.
_NUMBERS = object()


def _not_a_number(coords):
    """The first leaf of nested `coords` lists that is not a JSON number, else ``_NUMBERS``.

    Booleans and strings are refused (``true`` would be read as 1, ``"0"`` as 0). Lists
    are walked one nesting level at a time, the positions' numbers checked in one pass.
    """
    level = [coords]
    while level:
        lists = [c for c in level if isinstance(c, list)]
        leaves = [c for c in level if not isinstance(c, list)]
        for value in leaves:
            if type(value) not in (int, float):
                return value
        level = [item for c in lists for item in c]
    return _NUMBERS


def _feature_label(feature, index):
    fid = feature.get("id") if isinstance(feature, dict) else None
    return f"feature {index}" + (f" (id {fid!r})" if fid is not None else "")


@dataclass(frozen=True)
class GeoJSONItem:
    """One shape of a GeoJSON file, or the error that stopped it from being read.

    Attributes
    ----------
    suffix : str or None
        None for a bare geometry or a single ``Feature``, else the feature's id (made file-name
        safe) or index in the collection.
    geometry : shapely.Polygon or shapely.MultiPolygon or None
        The shape; None when `error` is set.
    properties : dict
        The feature's properties (``{}`` when it has none or could not be read).
    crs : dict or None
        The file's legacy top-level ``crs`` member, if any.
    error : MedialDenoiseError or None
        Why this feature could not be read.

    Examples
    --------
    The items of a collection whose second feature is a line:

    >>> import json, pathlib, tempfile
    >>> square = {"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]]]}
    >>> line = {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}
    >>> doc = {"type": "FeatureCollection", "features": [
    ...     {"type": "Feature", "properties": {"n": 1}, "geometry": square},
    ...     {"type": "Feature", "properties": {"n": 2}, "geometry": line}]}
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "mixed.geojson"
    ...     _ = path.write_text(json.dumps(doc))
    ...     good, bad = read_geojson_items(path)
    >>> good.suffix, good.geometry.area, good.properties, good.error
    ('0', 4.0, {'n': 1}, None)
    >>> bad.suffix, bad.geometry, bad.properties, str(bad.error).split(": ", 1)[1]
    ('1', None, {}, 'feature 1 is a LineString; only Polygon, MultiPolygon and ...')
    """

    suffix: str | None
    geometry: object
    properties: dict
    crs: dict | None = None
    error: MedialDenoiseError | None = None


def read_geojson_items(path):
    """Read a GeoJSON file feature by feature: a bad feature does not stop the others.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    list of GeoJSONItem
        One per feature of a ``FeatureCollection`` (its `error` set when that feature cannot
        be read: no geometry, a line, NaN coordinates, bad properties), else a single one.

    Raises
    ------
    ReadError
        On invalid JSON, an object that is not GeoJSON, a collection without a ``features``
        list, or a bare geometry or single feature that cannot be read.
    EmptyInputError
        When a collection has no feature or a single polygon is empty.

    Examples
    --------
    A bad feature is an item with an error, read beside the others:

    >>> import json, pathlib, tempfile
    >>> square = {"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]]]}
    >>> doc = {"type": "FeatureCollection", "features": [
    ...     {"type": "Feature", "id": "a", "properties": {}, "geometry": square},
    ...     {"type": "Feature", "properties": {}, "geometry": None}]}
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "two.geojson"
    ...     _ = path.write_text(json.dumps(doc))
    ...     items = read_geojson_items(path)
    >>> [(item.suffix, item.geometry is None, item.error is None) for item in items]
    [('a', False, True), ('1', True, False)]
    """
    text = _read_text(path)
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ReadError(f"{path}: invalid JSON ({exc})") from exc
    except RecursionError:
        raise ReadError(f"{path}: invalid JSON (nested too deeply)") from None
    if not isinstance(obj, dict) or not isinstance(obj.get("type"), str):
        raise ReadError(f"{path}: not a GeoJSON object (no 'type' member)")
    crs = _legacy_crs(path, obj)
    kind = obj["type"]
    if kind == "FeatureCollection":
        features = obj.get("features")
        if not isinstance(features, list):
            raise ReadError(f"{path}: FeatureCollection without a 'features' list")
        if not features:
            raise EmptyInputError(f"{path}: the FeatureCollection has no features")
        out, seen = [], set()
        for i, feature in enumerate(features):
            fid = feature.get("id") if isinstance(feature, dict) else None
            suffix = (safe_name(fid) if fid is not None else "") or str(i)
            if suffix in seen:
                suffix = f"{suffix}.{i}"
            seen.add(suffix)
            try:
                geom, props = _read_feature(path, feature, i)
            except MedialDenoiseError as exc:
                out.append(GeoJSONItem(suffix, None, {}, crs, exc))
            else:
                out.append(GeoJSONItem(suffix, geom, props, crs))
        return out
    if kind == "Feature":
        return [GeoJSONItem(None, *_read_feature(path, obj, None), crs)]
    geom = geometry_from_geojson(obj, where=f"{path}: the geometry")
    return [GeoJSONItem(None, geom, {}, crs)]


def read_geojson(path):
    """Read the polygons of a GeoJSON file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    list of (name_suffix, geometry, properties)
        ``name_suffix`` is None for a bare geometry or a single ``Feature``, else the
        feature's id (made file-name safe) or index; ``properties`` is a dict.

    Raises
    ------
    ReadError
        On invalid JSON, an object that is not GeoJSON, or a feature whose geometry holds no
        polygon (the message names the first such feature). :func:`read_geojson_items`
        reads the other features instead.
    EmptyInputError
        When a collection has no feature or a polygon is empty.

    Examples
    --------
    Two features, one with an id and one without (named by its index):

    >>> import json, pathlib, tempfile
    >>> square = {"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]]]}
    >>> doc = {"type": "FeatureCollection", "features": [
    ...     {"type": "Feature", "id": "a", "properties": {"name": "A"}, "geometry": square},
    ...     {"type": "Feature", "properties": {"name": "B"}, "geometry": square}]}
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "squares.geojson"
    ...     _ = path.write_text(json.dumps(doc))
    ...     items = read_geojson(path)
    >>> [(suffix, geom.geom_type, geom.area, props) for suffix, geom, props in items]
    [('a', 'Polygon', 4.0, {'name': 'A'}), ('1', 'Polygon', 4.0, {'name': 'B'})]
    """
    items = raise_first_error(read_geojson_items(path))
    return [(item.suffix, item.geometry, item.properties) for item in items]


def raise_first_error(items):
    """Return `items` (GeoJSONItem) unchanged, or raise the first item's error.

    Parameters
    ----------
    items : list of GeoJSONItem

    Returns
    -------
    list of GeoJSONItem
        `items`, when no item has an error.

    Raises
    ------
    MedialDenoiseError
        The `error` of the first item that has one.

    Examples
    --------
    >>> import shapely
    >>> from medial_denoise.errors import ReadError
    >>> good = GeoJSONItem("0", shapely.box(0, 0, 1, 1), {})
    >>> bad = GeoJSONItem("1", None, {}, error=ReadError("a.geojson: feature 1 is a Point"))
    >>> raise_first_error([good]) == [good]
    True
    >>> raise_first_error([good, bad])
    Traceback (most recent call last):
        ...
    medial_denoise.errors.ReadError: a.geojson: feature 1 is a Point
    """
    for item in items:
        if item.error is not None:
            raise item.error
    return items


def _legacy_crs(path, obj):
    """The legacy ``crs`` member (a dict) or None; anything else is ignored with a warning."""
    crs = obj.get("crs")
    if crs is None or isinstance(crs, dict):
        return crs
    import warnings

    warnings.warn(f"{path}: ignored a 'crs' member that is not an object", stacklevel=3)
    return None


def _read_feature(path, feature, index):
    label = "the feature" if index is None else _feature_label(feature, index)
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise ReadError(f"{path}: {label} is not a GeoJSON Feature")
    geom = geometry_from_geojson(feature.get("geometry"), where=f"{path}: {label}")
    props = feature.get("properties")
    if props is not None and not isinstance(props, dict):
        raise ReadError(f"{path}: {label} has 'properties' that are not an object")
    return geom, dict(props or {})


#: An EWKT prefix: ``SRID=`` up to the first ``;`` (checked by :func:`_parse_srid`).
_SRID = re.compile(r"^\s*SRID\s*=([^;]*);", re.IGNORECASE)
#: The largest SRID taken (PostgreSQL's ``integer``, the type of PostGIS's ``srid``).
MAX_SRID = 2**31 - 1


def _parse_srid(path, text):
    """Split an EWKT text into (SRID or None, the WKT after the prefix)."""
    match = _SRID.match(text)
    if match is None:
        if re.match(r"\s*SRID\b", text, re.IGNORECASE):
            raise ReadError(f"{path}: malformed EWKT SRID prefix (expected 'SRID=N;' first)")
        return None, text
    value = match.group(1).strip()
    if not re.fullmatch(r"[0-9]+", value) or int(value) > MAX_SRID:
        raise ReadError(
            f"{path}: invalid EWKT SRID {value!r} "
            f"(expected an integer from 0 to {MAX_SRID}, as in 'SRID=4326;')"
        )
    return int(value), text[match.end() :]


def srid_crs(srid):
    """The legacy GeoJSON ``crs`` member naming ``EPSG:<srid>``; None for None or 0 (unknown).

    Examples
    --------
    >>> srid_crs(4326)
    {'type': 'name', 'properties': {'name': 'EPSG:4326'}}
    >>> srid_crs(0) is None
    True
    """
    if not srid:
        return None
    return {"type": "name", "properties": {"name": f"EPSG:{int(srid)}"}}


def read_ewkt(path):
    """Read the geometry of a (E)WKT file and its EWKT ``SRID=N;`` prefix, if any.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    geometry : shapely.Polygon or shapely.MultiPolygon
    srid : int or None
        The SRID of the prefix (0 when it says ``SRID=0``, unknown), None without one.

    Raises
    ------
    ReadError
        When the text is not valid WKT, holds several geometries, is not polygonal, or has
        an SRID prefix that is not ``SRID=N;`` with N an integer from 0 to 2**31 - 1.
    EmptyInputError
        When the polygon is empty.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(tmp.name) / "lake.wkt"
    >>> _ = path.write_text("SRID=4326;POLYGON ((10 50, 10.01 50, 10.01 50.01, 10 50))")
    >>> geom, srid = read_ewkt(path)
    >>> geom.geom_type, srid
    ('Polygon', 4326)
    >>> tmp.cleanup()
    """
    import shapely

    srid, text = _parse_srid(path, _read_text(path))
    text = text.strip()
    try:
        with warnings.catch_warnings():
            # A number beyond float range reads as inf, refused below with a message.
            warnings.simplefilter("ignore", RuntimeWarning)
            geom = shapely.from_wkt(text)
    except shapely.errors.GEOSException as exc:
        raise ReadError(f"{path}: invalid WKT ({exc})") from exc
    if geom is None:
        raise ReadError(f"{path}: invalid WKT (no geometry)")
    return check_polygonal(geom, f"{path}: the WKT geometry"), srid


def read_wkt(path):
    """Read one Polygon, MultiPolygon or GeometryCollection (its polygons) from a WKT file.

    An EWKT ``SRID=N;`` prefix is checked and dropped; :func:`read_ewkt` returns it too.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon

    Raises
    ------
    ReadError
        When the text is not valid WKT, holds several geometries, is not polygonal, or has
        a malformed SRID prefix.
    EmptyInputError
        When the polygon is empty.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "rect.wkt"
    ...     _ = path.write_text("SRID=32633;POLYGON ((0 0, 4 0, 4 3, 0 3, 0 0))")
    ...     shape = read_wkt(path)
    >>> shape.geom_type, shape.area, shape.bounds
    ('Polygon', 12.0, (0.0, 0.0, 4.0, 3.0))
    """
    return read_ewkt(path)[0]
