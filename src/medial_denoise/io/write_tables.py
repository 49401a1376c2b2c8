"""Write an input's centreline and shape tables: GeoJSON collections and a GeoPackage.

* ``STEM.centerlines.geojson`` and ``STEM.shapes.geojson`` (format ``geojson`` for an input
  with several features): every feature's branches, and every feature's shape, as one
  FeatureCollection each, rows as in :mod:`.tables`; shapes are MultiPolygons, as in the
  GeoPackage, so that a GIS tool sees one geometry type per layer (and centerlines are
  MultiLineStrings when one of them is cut at the antimeridian). Top-level members: ``schema``
  (:data:`TABLES_GEOJSON_SCHEMA`), ``source``, ``coordinate_system`` and, unless the data
  are RFC 7946 longitude and latitude, a legacy ``crs`` member naming the CRS (for a plain
  image, :data:`~.georef.PIXEL_CRS_WKT`, so GIS tools do not take pixels for degrees).
* ``STEM.gpkg`` (format ``gpkg``): layers ``centerlines`` and ``shapes`` with the same rows,
  in the input's CRS (pyogrio, through geopandas: the ``geo`` extra). Shapes are written as
  MultiPolygons. Property columns holding mixed types are written as text (lists and
  objects as JSON).

Each is rendered to bytes; the callers write them atomically.
"""

from __future__ import annotations

import json
import math
import numbers
import pathlib
import tempfile
import threading
import warnings

__all__ = [
    "COLLECTED_SUFFIXES",
    "TABLES_GEOJSON_SCHEMA",
    "gpkg_bytes",
    "tables_geojson",
    "write_input_tables",
]

#: The value of the top-level ``schema`` member of the two GeoJSON collections.
TABLES_GEOJSON_SCHEMA = "medial-denoise/tables-geojson/1"


def _feature(geom, props):
    import shapely

    from .axis_geojson import geometry_to_geojson

    if geom.geom_type in ("Polygon", "MultiPolygon"):
        geometry = geometry_to_geojson(geom)
        if geometry is not None and geometry["type"] == "Polygon":
            # every shape a MultiPolygon, as in the GeoPackage: one geometry type per layer
            geometry = {"type": "MultiPolygon", "coordinates": [geometry["coordinates"]]}
    else:
        geometry = json.loads(shapely.to_geojson(geom))
    return {"type": "Feature", "geometry": geometry, "properties": props}


def tables_geojson(tables, which, *, source=None):
    """Return the ``centerlines`` or ``shapes`` rows of `tables` as a FeatureCollection dict.

    Parameters
    ----------
    tables : Tables
        From :func:`.tables.input_tables`.
    which : {'centerlines', 'shapes'}
    source : str, optional
        The input's path.

    Returns
    -------
    dict

    Examples
    --------
    >>> import shapely
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape
    >>> from medial_denoise.io.tables import input_tables
    >>> utm = {"type": "name", "properties": {"name": "EPSG:32633"}}
    >>> shape = InputShape("strip", shapely.box(0, 0, 100, 10), "geometry", {"name": "x"},
    ...                    "wkt", "strip.wkt", "wkt", crs=utm)
    >>> tables = input_tables([(shape, md.denoise(shape.data))])
    >>> doc = tables_geojson(tables, "shapes", source="strip.wkt")
    >>> doc["type"], doc["schema"], doc["crs"]["properties"]["name"], len(doc["features"])
    ('FeatureCollection', 'medial-denoise/tables-geojson/1', 'EPSG:32633', 1)
    >>> len(tables_geojson(tables, "centerlines")["features"])
    5
    """
    from .georef import crs_member
    from .tables import CRS84

    doc = {
        "type": "FeatureCollection",
        "schema": TABLES_GEOJSON_SCHEMA,
        "source": None if source is None else str(source),
        "coordinate_system": tables.coordinate_system,
    }
    if tables.crs not in (None, CRS84):
        doc["crs"] = crs_member(tables.crs)
    rows = getattr(tables, which)
    if {g.geom_type for g, _ in rows} == {"LineString", "MultiLineString"}:
        # lines cut at the antimeridian beside whole ones: all MultiLineStrings, as the
        # GeoPackage's centerlines layer then is, so that the layer has one geometry type
        import shapely

        rows = [(shapely.multilinestrings([g]) if g.geom_type == "LineString" else g, p)
                for g, p in rows]  # fmt: skip
    doc["features"] = [_feature(g, p) for g, p in rows]
    return doc


#: The integers a GeoPackage column holds (GDAL's Integer64); larger ones are written as text.
_INT64 = (-(2**63), 2**63 - 1)


def _column(values):
    """Values of one property column in one type GDAL can hold: bool, int, float or text."""
    present = [v for v in values if v is not None]
    if all(isinstance(v, bool) for v in present):
        return values
    if all(
        isinstance(v, numbers.Integral) and not isinstance(v, bool) and _INT64[0] <= v <= _INT64[1]
        for v in present
    ):
        return values
    if all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in present):
        return [None if v is None else str(v) for v in values]  # every digit, as text
    if all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in present):
        return [None if v is None else float(v) for v in values]
    return [
        None
        if v is None
        else v
        if isinstance(v, str)
        else json.dumps(v, ensure_ascii=False, default=str)
        for v in values
    ]


def _frame(gpd, rows, crs, *, multi=False):
    import pandas as pd
    import shapely

    keys = list(dict.fromkeys(k for _, props in rows for k in props))
    data = {k: _column([props.get(k) for _, props in rows]) for k in keys}
    frame = pd.DataFrame(data, columns=keys)
    for k in keys:  # an all-integer column with nulls stays integer (nullable)
        values = [v for v in data[k] if v is not None]
        if values and all(isinstance(v, int) and not isinstance(v, bool) for v in values):
            frame[k] = pd.array(data[k], dtype="Int64")
        elif values and all(isinstance(v, float) for v in values):
            frame[k] = pd.array([math.nan if v is None else v for v in data[k]], dtype=float)
    geoms = [g for g, _ in rows]
    if multi:
        geoms = [shapely.MultiPolygon([g]) if g.geom_type == "Polygon" else g for g in geoms]
    return gpd.GeoDataFrame(frame, geometry=geoms, crs=crs)


def gpkg_bytes(tables):
    """Return a GeoPackage with layers ``centerlines`` and ``shapes`` of `tables`, as bytes.

    Parameters
    ----------
    tables : Tables
        From :func:`.tables.input_tables`.

    Returns
    -------
    bytes

    Raises
    ------
    MissingDependencyError
        When geopandas or pyogrio is not installed.

    Examples
    --------
    Two layers, read back with pyogrio:

    >>> import pathlib, tempfile
    >>> import pyogrio, shapely
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape
    >>> from medial_denoise.io.tables import input_tables
    >>> shape = InputShape("strip", shapely.box(0, 0, 100, 10), "geometry", reader="wkt")
    >>> data = gpkg_bytes(input_tables([(shape, md.denoise(shape.data))]))
    >>> data[:15]
    b'SQLite format 3'
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "strip.gpkg"
    ...     _ = path.write_bytes(data)
    ...     layers = pyogrio.list_layers(path).tolist()
    >>> layers
    [['centerlines', 'LineString'], ['shapes', 'MultiPolygon']]
    """
    from ..geo._deps import require
    from .georef import PIXEL_CRS_WKT

    gpd = require("geopandas", "GeoPackage output")
    require("pyogrio", "GeoPackage output")
    crs = None if tables.crs == PIXEL_CRS_WKT else tables.crs
    with (
        _GPKG_LOCK,
        tempfile.TemporaryDirectory(prefix="medial-denoise-") as tmp,
        warnings.catch_warnings(),
    ):
        # pixels have no CRS: say nothing about it (the README does)
        warnings.filterwarnings("ignore", message="'crs' was not provided", category=UserWarning)
        path = pathlib.Path(tmp) / "out.gpkg"
        _write_gpkg_layers(gpd, tables, crs, path)
        return path.read_bytes()


#: The time stamp written in a GeoPackage's tables, so that the same rows give the same bytes.
GPKG_TIMESTAMP = "2000-01-01T00:00:00.000Z"

# GDAL's configuration (the time stamp) and the warning filters are process-wide: two threads
# writing at once (a Dask worker with several threads, the viewer's downloads) could each
# restore what the other had set while it was still writing, and a GeoPackage got the clock's
# time. One GeoPackage is written at a time.
_GPKG_LOCK = threading.Lock()


def _write_gpkg_layers(gpd, tables, crs, path):
    import pyogrio

    previous = pyogrio.get_gdal_config_option("OGR_CURRENT_DATE")
    pyogrio.set_gdal_config_options({"OGR_CURRENT_DATE": GPKG_TIMESTAMP})
    try:
        _frame(gpd, tables.centerlines, crs).to_file(
            path, layer="centerlines", driver="GPKG", engine="pyogrio"
        )
        _frame(gpd, tables.shapes, crs, multi=True).to_file(
            path, layer="shapes", driver="GPKG", engine="pyogrio"
        )
    finally:
        pyogrio.set_gdal_config_options({"OGR_CURRENT_DATE": previous})


#: File name suffix of each per-input file, by format.
COLLECTED_SUFFIXES = {
    "geojson": (".centerlines.geojson", ".shapes.geojson"),
    "gpkg": (".gpkg",),
}


def write_input_tables(pairs, name, out_dir, *, formats, source=None):
    """Write the per-input files of `pairs` (one input's shapes and results), all or nothing.

    Parameters
    ----------
    pairs : list of (InputShape, DenoiseResult)
        At least one.
    name : str
        The output stem (the input's file stem).
    out_dir : str or os.PathLike
        The output folder (created if missing).
    formats : sequence of str
        Out of ``'geojson'`` (``STEM.centerlines.geojson`` and ``STEM.shapes.geojson``) and
        ``'gpkg'`` (``STEM.gpkg``).
    source : str, optional
        The input's path, written in the GeoJSON files.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import shapely
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape
    >>> shape = InputShape("strip", shapely.box(0, 0, 100, 10), "geometry", reader="wkt")
    >>> pairs = [(shape, md.denoise(shape.data))]
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     written = write_input_tables(pairs, "strip", tmp, formats=("geojson", "gpkg"))
    ...     names = sorted(p.name for p in pathlib.Path(tmp).iterdir())
    >>> [p.name for p in written], names == sorted(p.name for p in written)
    (['strip.centerlines.geojson', 'strip.shapes.geojson', 'strip.gpkg'], True)
    """
    from .._atomic import write_files_atomic
    from .naming import content_text, for_content
    from .tables import input_tables

    tables = input_tables([(for_content(shape), result) for shape, result in pairs])
    source = content_text(source)  # file names keep the input's bytes; the text cannot
    out = pathlib.Path(out_dir)
    contents = {}
    if "geojson" in formats:
        for which, suffix in zip(
            ("centerlines", "shapes"), COLLECTED_SUFFIXES["geojson"], strict=True
        ):
            doc = tables_geojson(tables, which, source=source)
            text = json.dumps(doc, indent=1, allow_nan=False, ensure_ascii=False) + "\n"
            contents[out / f"{name}{suffix}"] = text.encode()
    if "gpkg" in formats:
        contents[out / f"{name}.gpkg"] = gpkg_bytes(tables)
    out.mkdir(parents=True, exist_ok=True)
    return write_files_atomic(contents)
