"""Denoise the polygons of a GeoDataFrame: centreline branches and shapes as GeoDataFrames.

Each row's geometry (a Polygon or MultiPolygon) is denoised on its own with
:func:`medial_denoise.denoise`. With a geographic CRS (longitude and latitude) each row is
computed in a local azimuthal equidistant projection centred on it
(:mod:`medial_denoise.geo.crs`), so `spacing`, `threshold_area`, lengths, widths and areas
are in metres; the geometries come back in the input's CRS (a feature that crosses the
antimeridian is made continuous first and cut there again on the way back:
:mod:`medial_denoise.geo.antimeridian`). A projected CRS is used as it is
(its own unit); without a CRS the coordinates' own unit is used and the column names have no
unit suffix. The columns are those of :mod:`medial_denoise.geo.rows`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, InputTypeError
from ._deps import require

__all__ = ["GeoResult", "denoise_geodataframe"]


@dataclass(frozen=True)
class GeoResult:
    """What :func:`denoise_geodataframe` returns.

    Attributes
    ----------
    centerlines : geopandas.GeoDataFrame
        One row per branch of the kept axis of every input row (``LineString``, or
        ``Point`` for an object whose kept axis is one node), indexed by the input row's
        index label (repeated), with the input's columns, ``object``, ``branch``,
        ``length_U``, ``width_mean_U``, ``width_min_U``, ``width_max_U`` and ``restored``;
        in the input's CRS.
    shapes : geopandas.GeoDataFrame
        One row per input row: the reconstructed shape, with the input's columns and
        ``area_U2``; same index and CRS as the input.
    results : tuple of DenoiseResult
        The result of each input row, in row order, in the coordinates it was computed in
        (the local projection for a geographic CRS).
    unit : str
        The unit suffix ``U`` of the measured columns (``'m'``, ``'ft'``...; ``''`` without
        a CRS).

    Examples
    --------
    It unpacks into its two GeoDataFrames, one row per branch (as in
    :meth:`DenoiseResult.branch_table`) and one per input row; a 1000 m x 100 m strip in UTM
    is measured in metres:

    >>> import geopandas as gpd, shapely
    >>> strip = gpd.GeoDataFrame({"name": ["strip"]},
    ...                          geometry=[shapely.box(0, 0, 1000, 100)], crs="EPSG:32633")
    >>> out = denoise_geodataframe(strip, threshold=0.01)
    >>> lines, shapes = out
    >>> out.unit, len(out.results), list(shapes.columns), shapes.crs.to_epsg()
    ('m', 1, ['name', 'area_m2', 'geometry'], 32633)
    >>> len(lines) == len(out.results[0].branch_table()), round(shapes["area_m2"].iloc[0] / 1e3)
    (True, 100)
    """

    centerlines: object
    shapes: object
    results: tuple
    unit: str

    def __iter__(self):
        """Unpack as ``centerlines, shapes = denoise_geodataframe(gdf)``."""
        return iter((self.centerlines, self.shapes))


def _check_geometry(geom, label):
    if geom is None:
        raise InputError(f"row {label!r} has no geometry (null)")
    if geom.geom_type not in ("Polygon", "MultiPolygon"):
        raise InputError(
            f"row {label!r} is a {geom.geom_type}; only Polygon and MultiPolygon are supported"
        )
    if geom.is_empty:
        raise InputError(f"row {label!r} has an empty {geom.geom_type}")
    return geom


def _frame(gpd, columns, positions, records, geometries, crs, geometry_name="geometry"):
    """A GeoDataFrame of `columns` rows at `positions`, our `records` on the right.

    Its geometry column is named `geometry_name`, as the input's was.
    """
    import pandas as pd

    base = columns.iloc[positions]
    ours = pd.DataFrame.from_records(records, index=base.index) if records else None
    if ours is not None:
        base = pd.concat([base.drop(columns=[c for c in ours if c in base]), ours], axis=1)
    base = base.drop(columns=[geometry_name], errors="ignore").copy()
    base[geometry_name] = gpd.GeoSeries(geometries, index=base.index, crs=crs)
    return gpd.GeoDataFrame(base, geometry=geometry_name, crs=crs)


def denoise_geodataframe(data, **options):
    """Denoise every polygon of a GeoDataFrame; return centreline branches and shapes.

    Parameters
    ----------
    data : geopandas.GeoDataFrame or geopandas.GeoSeries
        Polygons and MultiPolygons (a null, empty or other geometry raises, naming the
        row). Not modified.
    **options
        Keyword arguments of :func:`medial_denoise.denoise` (``threshold=0.01``,
        ``threshold_area=...``, ``spacing=...``, ``restore=False``...). For a geographic
        CRS, `threshold_area` is in square metres and `spacing` in metres; otherwise in
        the CRS's unit.

    Returns
    -------
    GeoResult
        ``.centerlines`` and ``.shapes`` GeoDataFrames (it also unpacks into the two).

    Raises
    ------
    InputTypeError
        When `data` is not a GeoDataFrame or GeoSeries.
    InputError
        When a row's geometry is unusable, or an option is bad.
    MissingDependencyError
        When geopandas or pyproj is not installed (``pip install 'medial-denoise[geo]'``).

    Examples
    --------
    >>> import geopandas as gpd, shapely
    >>> gdf = gpd.GeoDataFrame({"name": ["strip"]},
    ...                        geometry=[shapely.box(0, 0, 1000, 100)], crs="EPSG:32633")
    >>> lines, shapes = denoise_geodataframe(gdf, threshold=0.01)
    >>> middle = lines[lines["width_mean_m"] > 90]   # the branches along the middle
    >>> set(middle["name"]), round(middle["length_m"].sum()), round(shapes.area_m2.sum() / 1e3)
    ({'strip'}, 900, 100)
    """
    gpd = require("geopandas", "denoise_geodataframe")
    from ..denoise import denoise
    from .antimeridian import unwrap_longitudes
    from .crs import check_scale, local_projection, unit_suffix
    from .localize import inverse_valid, repaired_parts
    from .rows import branch_rows, shape_row

    if isinstance(data, gpd.GeoSeries):
        data = gpd.GeoDataFrame(geometry=data)
    if not isinstance(data, gpd.GeoDataFrame):
        raise InputTypeError(
            f"data must be a geopandas GeoDataFrame or GeoSeries, got {type(data).__name__}"
        )
    crs = data.crs
    geographic = crs is not None and crs.is_geographic
    unit = "m" if geographic else unit_suffix(crs)
    columns = data.drop(columns=[data.geometry.name])
    results, line_pos, line_geoms, line_records = [], [], [], []
    shape_geoms, shape_records = [], []
    for pos, (label, geom) in enumerate(zip(data.index, data.geometry.array, strict=True)):
        geom = _check_geometry(geom, label)
        if geographic:
            try:
                if not geom.is_valid:
                    repaired_parts(geom)  # no area: refused before rounding gives it one
                geom = unwrap_longitudes(geom)
            except InputError as exc:
                raise type(exc)(f"row {label!r}: {exc}") from exc
        projection = local_projection(geom, crs) if geographic else None
        local = projection.forward(geom) if geographic else geom
        if geographic:
            check_scale(local, where=f"row {label!r}")
        try:
            result = denoise(local, **options)
        except InputError as exc:
            raise type(exc)(f"row {label!r}: {exc}") from exc
        results.append(result)
        rows = branch_rows(result, unit=unit)
        shape, record = shape_row(result, unit=unit)
        geoms = np.array([g for g, _ in rows] + [shape], dtype=object)
        if geographic:
            geoms = inverse_valid(projection, geoms)
        line_pos += [pos] * len(rows)
        line_geoms += list(geoms[:-1])
        line_records += [r for _, r in rows]
        shape_geoms.append(geoms[-1])
        shape_records.append(record)
    name = data.geometry.name
    lines = _frame(gpd, columns, line_pos, line_records, line_geoms, crs, name)
    shapes = _frame(gpd, columns, list(range(len(data))), shape_records, shape_geoms, crs, name)
    return GeoResult(lines, shapes, tuple(results), unit)
