"""Rows of the centreline and shape tables: one per branch of the kept axis, one per input.

A *centreline row* is one branch of the kept axis graph, as in the branch table
(:mod:`medial_denoise.branch_table`: split at endpoints and junctions, not at roots, loops
around holes included), as a ``LineString`` through its circle centres (a ``Point`` for an
object whose kept axis is one node), with the branch table's columns: ``branch``,
``object``, ``node_src``, ``node_dst``, ``type``, ``nodes``, ``restored`` and the measured
ones with their unit in the name, ``length_U``, ``euclidean_U``, ``width_mean_U``,
``width_min_U``, ``width_max_U`` (width = 2 x circle radius). ``U`` is the unit (``m`` for
metres, ``deg``, ``ft``, ``px`` for an image's pixels: see
:func:`~medial_denoise.geo.crs.unit_suffix`); without a known unit the names have no suffix
(``length``, ``width_mean``...).

A *shape row* is the reconstructed shape (:attr:`DenoiseResult.geometry`) with ``area_U2``
(``area_m2``...). Both carry the input's properties; the columns named here override input
properties of the same name.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MEASURED", "branch_measures", "branch_rows", "measure_names", "shape_row"]

#: The branch table's columns that are lengths, renamed with their unit.
MEASURED = ("length", "euclidean", "width_mean", "width_min", "width_max")


def measure_names(unit):
    """Return the measured column names for a unit suffix, in :data:`MEASURED` order.

    Examples
    --------
    >>> measure_names("m")
    ['length_m', 'euclidean_m', 'width_mean_m', 'width_min_m', 'width_max_m']
    """
    tail = f"_{unit}" if unit else ""
    return [f"{name}{tail}" for name in MEASURED]


def branch_measures(result, *, unit="", scale=1.0):
    """Return the branch table's columns, its lengths and widths in `unit`.

    Parameters
    ----------
    result : DenoiseResult
    unit : str, optional
        The unit suffix of the measured columns (:func:`measure_names`).
    scale : float, optional
        Factor from the result's units to `unit` (a GeoTIFF's pixel size).

    Returns
    -------
    dict of str to list
        Column name to Python values, in :data:`~medial_denoise.branch_table.BRANCH_COLUMNS`
        order, the measured ones renamed and scaled.

    Examples
    --------
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> cols = branch_measures(md.denoise(mask), unit="m", scale=2.0)
    >>> list(cols)[6:8], round(cols["width_mean_m"][-1], 1)
    (['length_m', 'euclidean_m'], 40.0)
    """
    from ..branch_table import BRANCH_COLUMNS, branch_columns

    columns = branch_columns(result)
    names = dict(zip(MEASURED, measure_names(unit), strict=True))
    return {
        names.get(c, c): (np.asarray(columns[c]) * scale if c in names else columns[c]).tolist()
        for c in BRANCH_COLUMNS
    }


def branch_rows(result, *, unit="", scale=1.0):
    """Return the centreline rows of a result, in branch table order.

    Parameters
    ----------
    result : DenoiseResult
        The result; its coordinates are the ones the geometries get.
    unit : str, optional
        The unit suffix of the measured columns.
    scale : float, optional
        Factor from the result's units to `unit` (a GeoTIFF's pixel size).

    Returns
    -------
    list of (shapely geometry, dict)
        The branch's geometry and its columns (see the module docstring), as Python values.

    Examples
    --------
    A 20 x 50 pixel rectangle at 2 m per pixel: four corner branches and the middle one, 30
    pixels (60 m) long and 20 pixels (40 m) wide:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> rows = branch_rows(md.denoise(mask), unit="m", scale=2.0)
    >>> [(row["type"], geom.geom_type) for geom, row in rows][-1], len(rows)
    (('junction-junction', 'LineString'), 5)
    >>> middle = rows[-1][1]
    >>> round(middle["length_m"], 1), round(middle["width_mean_m"], 1)
    (60.0, 40.0)
    """
    import shapely

    from ..branch_table import kept_branches

    branches = kept_branches(result)
    if not branches:
        return []
    sizes = np.array([len(b) for b in branches])
    xy = result.centers[np.concatenate(branches)]
    owner = np.repeat(np.arange(len(branches)), sizes)
    geoms = np.empty(len(branches), dtype=object)
    line = sizes >= 2
    on_line = line[owner]
    _, index = np.unique(owner[on_line], return_inverse=True)  # line k of the lines: 0, 1...
    geoms[line] = shapely.linestrings(xy[on_line], indices=index)
    geoms[~line] = shapely.points(xy[~on_line])
    out = branch_measures(result, unit=unit, scale=scale)
    records = [dict(zip(out, values, strict=True)) for values in zip(*out.values(), strict=True)]
    return list(zip(geoms.tolist(), records, strict=True))


def shape_row(result, *, unit="", scale=1.0):
    """Return the shape row of a result: its geometry and ``{'area_U2': area}``.

    Parameters
    ----------
    result : DenoiseResult
        The result; its coordinates are the ones the geometry keeps.
    unit : str, optional
        The unit suffix ``U`` of the area's column (``area`` without one).
    scale : float, optional
        Factor from the result's units to `unit` (a GeoTIFF's pixel size); the area is
        multiplied by its square.

    Returns
    -------
    tuple of (shapely.MultiPolygon, dict)
        :attr:`DenoiseResult.geometry` and its area, as a Python float.

    Examples
    --------
    A 20 x 50 pixel rectangle, 1000 px², at 2 m per pixel:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> res = md.denoise(mask)
    >>> geometry, row = shape_row(res, unit="m", scale=2.0)
    >>> geometry.geom_type, {k: round(v) for k, v in row.items()}
    ('MultiPolygon', {'area_m2': 3998})
    >>> {k: round(v) for k, v in shape_row(res)[1].items()}
    {'area': 1000}
    """
    geometry = result.geometry
    name = f"area_{unit}2" if unit else "area"
    return geometry, {name: float(geometry.area) * scale * scale}
