"""Read polygons from GeoPackage, Shapefile and FlatGeobuf files through pyogrio (GDAL).

Each feature of the chosen layer is one shape, named ``STEM.FID`` by its feature id (or by a
property with ``id_field``, see :func:`medial_denoise.io.read_inputs`), carrying the
feature's attributes as properties and the layer's CRS (:class:`~.georef.Georef`). A file
with several layers needs ``layer``. A feature that cannot be read fails on its own (as in
GeoJSON). Coordinates are read as they are (the command line computes a geographic CRS in
a local projection: :mod:`medial_denoise.geo.localize`); Z values are dropped. pyogrio is
imported here, lazily (``pip install 'medial-denoise[geo]'``).
"""

from __future__ import annotations

import datetime
import math
import warnings
from typing import NamedTuple

import numpy as np

from ..errors import EmptyInputError, MedialDenoiseError, ReadError
from .georef import Georef

__all__ = ["OGR_KINDS", "OGRFeature", "crs_string", "read_ogr"]

#: Kinds (see :mod:`._sniff`) read by this reader, with the name of their format.
OGR_KINDS = {"gpkg": "GeoPackage", "shapefile": "Shapefile", "flatgeobuf": "FlatGeobuf"}


class OGRFeature(NamedTuple):
    """One feature of a layer, or the error that stopped its geometry from being read.

    Attributes
    ----------
    fid : str
        The feature's id in the layer.
    geometry : shapely.Polygon or shapely.MultiPolygon or None
        The shape; None when `error` is set.
    properties : dict
        The feature's fields, as JSON-ready values.
    georef : Georef
        The layer's CRS.
    error : MedialDenoiseError or None
        Why the geometry could not be read.

    Examples
    --------
    A GeoPackage layer of two rectangles, written with geopandas:

    >>> import pathlib, tempfile
    >>> import geopandas as gpd, shapely
    >>> lakes = gpd.GeoDataFrame({"name": ["a", "b"]}, crs="EPSG:32633",
    ...                          geometry=[shapely.box(0, 0, 10, 2), shapely.box(0, 5, 4, 9)])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "lakes.gpkg"
    ...     lakes.to_file(path, layer="lakes")
    ...     first = read_ogr(path)[0]
    >>> first.fid, first.geometry.area, first.properties, first.georef.crs, first.error
    ('1', 20.0, {'name': 'a'}, 'EPSG:32633', None)
    """

    fid: str
    geometry: object
    properties: dict
    georef: Georef
    error: MedialDenoiseError | None = None


def crs_string(crs):
    """Return a pyproj CRS as ``'AUTHORITY:CODE'`` when it has one, else as WKT; None stays.

    Examples
    --------
    >>> import pyproj
    >>> crs_string(pyproj.CRS("EPSG:32633"))
    'EPSG:32633'
    """
    if crs is None:
        return None
    authority = crs.to_authority(min_confidence=90)
    return ":".join(authority) if authority else crs.to_wkt()


def _plain(value):
    """A property value as a JSON-ready Python value."""
    if value is None:
        return None
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, datetime.datetime | datetime.date | datetime.time):
        return value.isoformat()
    if hasattr(value, "isoformat"):  # pandas Timestamp
        return value.isoformat()
    if isinstance(value, bytes):
        return value.hex()
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()]
    if value is not None and not isinstance(value, str | int | float | bool | list | dict):
        try:
            import pandas as pd

            if pd.isna(value):
                return None
        except (ImportError, TypeError, ValueError):
            pass
        return str(value)
    return value


def _layer(pyogrio, path, layer):
    name = OGR_KINDS.get(path.suffix.lower().lstrip("."), "file")
    try:
        layers = [str(row[0]) for row in pyogrio.list_layers(path)]
    except Exception as exc:  # pyogrio raises its own DataSourceError and GDAL errors
        raise ReadError(f"{path}: cannot open the {name} ({' '.join(str(exc).split())})") from exc
    if not layers:
        raise EmptyInputError(f"{path}: the file has no layer")
    if layer is None:
        if len(layers) > 1:
            raise ReadError(
                f"{path}: holds {len(layers)} layers ({', '.join(layers)}); choose one with "
                "--layer (layer= in Python)"
            )
        return layers[0]
    if layer not in layers:
        raise ReadError(f"{path}: no layer {layer!r}; the layers are {', '.join(layers)}")
    return layer


def read_ogr(path, *, layer=None):
    """Read the polygons of one layer of a GeoPackage, Shapefile or FlatGeobuf file.

    Parameters
    ----------
    path : pathlib.Path
        The file (a Shapefile's ``.shp``, its ``.shx``, ``.dbf`` and ``.prj`` beside it).
    layer : str, optional
        The layer's name; needed when the file has several.

    Returns
    -------
    list of OGRFeature
        One per feature, in layer order: ``fid`` (str), ``geometry`` (a shapely Polygon or
        MultiPolygon; a GeometryCollection gives its polygons, as for GeoJSON),
        ``properties`` (JSON-ready values), ``georef`` (the layer's
        :class:`~.georef.Georef`) and ``error``: a feature whose geometry is null, empty,
        malformed, not polygonal or has non-finite coordinates has ``geometry=None`` and
        the error (naming the feature), so that it fails on its own.

    Raises
    ------
    ReadError
        When the file or layer cannot be read, or a layer is needed or missing.
    EmptyInputError
        When the layer has no feature.
    MissingDependencyError
        When pyogrio is not installed.

    Examples
    --------
    A GeoPackage layer of two rectangles, written with geopandas:

    >>> import pathlib, tempfile
    >>> import geopandas as gpd, shapely
    >>> lakes = gpd.GeoDataFrame({"name": ["a", "b"]}, crs="EPSG:32633",
    ...                          geometry=[shapely.box(0, 0, 10, 2), shapely.box(0, 5, 4, 9)])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "lakes.gpkg"
    ...     lakes.to_file(path, layer="lakes")
    ...     features = read_ogr(path, layer="lakes")
    >>> [(f.fid, f.geometry.area, f.properties["name"]) for f in features]
    [('1', 20.0, 'a'), ('2', 16.0, 'b')]
    """
    from ..geo._deps import require

    pyogrio = require("pyogrio", f"reading {path}")
    with warnings.catch_warnings():  # GDAL's warnings on a bad file: its error says more
        warnings.simplefilter("ignore", RuntimeWarning)
        name = _layer(pyogrio, path, layer)
        try:
            meta, fids, wkb, fields = pyogrio.raw.read(path, layer=name, return_fids=True)
        except Exception as exc:  # pyogrio raises its own DataLayerError and GDAL errors
            message = " ".join(str(exc).split())
            raise ReadError(f"{path}: cannot read layer {name!r} ({message})") from exc
    if not len(wkb):
        raise EmptyInputError(f"{path}: layer {name!r} has no features")
    crs = meta.get("crs")
    if crs is not None:
        from ..geo.crs import as_crs

        crs = crs_string(as_crs(crs))
    georef = Georef(crs)
    columns = list(meta["fields"])
    out = []
    for i, fid in enumerate(fids):
        where = f"{path}: feature {int(fid)} of layer {name!r}"
        props = {c: _plain(values[i]) for c, values in zip(columns, fields, strict=True)}
        try:
            geom = _feature_geometry(wkb[i], where)
        except MedialDenoiseError as exc:
            out.append(OGRFeature(str(int(fid)), None, props, georef, exc))
        else:
            out.append(OGRFeature(str(int(fid)), geom, props, georef))
    return out


def _feature_geometry(wkb, where):
    import shapely

    from .read_vector import check_polygonal

    if wkb is None:
        raise ReadError(f"{where} has no geometry (null)")
    try:
        with warnings.catch_warnings():  # NaN coordinates: refused below, with the feature
            warnings.filterwarnings("ignore", "invalid value", RuntimeWarning)
            geom = shapely.from_wkb(wkb)
    except shapely.errors.GEOSException as exc:
        raise ReadError(f"{where}: malformed geometry ({exc})") from exc
    return check_polygonal(geom, where)
