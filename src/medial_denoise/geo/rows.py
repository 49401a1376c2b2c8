"""Rows of the centreline and shape tables: one per branch of the kept axis, one per input.

A *centreline row* is one branch of the kept axis graph
(:meth:`medial_denoise.DenoiseResult.branches`: the graph split at junctions and end nodes,
loops around holes included) as a ``LineString`` through its circle centres (a ``Point``
for an object whose kept axis is one node), with

- ``object``: the object's index within its input, ``branch``: the branch's index;
- ``length_U``: the length along the branch, ``width_mean_U``, ``width_min_U``,
  ``width_max_U``: the width (2 x circle radius) over the branch's nodes; ``U`` is the unit
  (``m`` for metres, ``deg``, ``ft``, ``px`` for an image's pixels: see
  :func:`~medial_denoise.geo.crs.unit_suffix`); without a known unit the names have no
  suffix (``length``, ``width_mean``...);
- ``restored``: the share of the branch's nodes that feature restoration brought back.

A *shape row* is the reconstructed shape (:attr:`DenoiseResult.geometry`) with ``area_U2``
(``area_m2``...). Both carry the input's properties; the columns named here override input
properties of the same name.
"""

from __future__ import annotations

import numpy as np

__all__ = ["branch_rows", "measure_names", "shape_row"]


def measure_names(unit):
    """Return the measured column names for a unit suffix, in order.

    Examples
    --------
    >>> measure_names("m")
    ['length_m', 'width_mean_m', 'width_min_m', 'width_max_m']
    """
    tail = f"_{unit}" if unit else ""
    return [f"{name}{tail}" for name in ("length", "width_mean", "width_min", "width_max")]


def branch_rows(result, *, unit="", scale=1.0):
    """Return the centreline rows of a result, in :meth:`DenoiseResult.branches` order.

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
        The branch's geometry and its measured columns (see the module docstring).
    """
    import shapely

    from ..result import RESTORED

    names = measure_names(unit)
    rows = []
    for index, ids in enumerate(result.branches()):
        ids = np.asarray(ids)
        if not len(ids):
            continue
        xy = result.centers[ids]
        width = 2.0 * result.radii[ids] * scale
        if len(ids) >= 2:
            geometry = shapely.LineString(xy)
            length = float(np.hypot(*np.diff(xy, axis=0).T).sum()) * scale
        else:
            geometry = shapely.Point(xy[0])
            length = 0.0
        values = (length, float(width.mean()), float(width.min()), float(width.max()))
        record = {
            "object": int(result.objects[ids[0]]),
            "branch": index,
            **dict(zip(names, values, strict=True)),
            "restored": float(np.mean(result.status[ids] == RESTORED)),
        }
        rows.append((geometry, record))
    return rows


def shape_row(result, *, unit="", scale=1.0):
    """Return the shape row of a result: its geometry and ``{'area_U2': area}``."""
    geometry = result.geometry
    name = f"area_{unit}2" if unit else "area"
    return geometry, {name: float(geometry.area) * scale * scale}
