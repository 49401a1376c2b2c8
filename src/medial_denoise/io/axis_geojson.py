"""The kept axis and the denoised shape of a result as a GeoJSON FeatureCollection.

The ``STEM.axis.geojson`` file, what a GIS user loads. Its features are:

* one ``LineString`` per branch of the kept axis graph, the rows of ``STEM.branches.csv`` in
  their order (:func:`~medial_denoise.branch_table.kept_branches`: between endpoints and
  junctions, so ``branch`` joins the two files and the GeoPackage's ``centerlines``),
  through the branch's circle centres from the end nearer the root outwards; the branches
  meet end to end and close a ring around each hole (a ring with no junction on it is one
  closed ``LineString``), so ``shapely.polygonize`` of the lines gives one polygon per hole
  the axis goes around. (Where samples are cocircular, two circle centres can differ by
  rounding only and a ring touch itself at that scale; node the lines first, with
  ``shapely.node``, if ``polygonize`` drops a ring.) Properties: ``kind: "axis"``,
  ``object``, ``branch`` (index), ``nodes`` (node ids, as in ``STEM.axis.json``), ``status``
  (per vertex: ``"kept"`` or ``"restored"``), ``radius`` (per vertex, input units) and
  ``width_mean``, ``width_min``, ``width_max`` (width = 2 * radius, over the branch's nodes:
  a closed ring's first node, repeated at its end, counted once, as in the branch table). An
  object whose kept axis is a single node gives a ``Point`` instead;
* one feature with ``kind: "shape"``: the reconstructed shape (:attr:`DenoiseResult.geometry`)
  as a ``Polygon`` or ``MultiPolygon`` (outer rings counter-clockwise, holes clockwise, in the
  coordinate numbers), with ``area`` and the input's properties (which the ``kind`` and
  ``area`` members written here override).

Top-level foreign members: ``schema`` (``"medial-denoise/axis-geojson/1"``), ``source``,
``coordinate_system`` and ``coordinate_note``. For a mask input the coordinate system is
``"image"``: ``x`` is the column and ``y`` the row (pixel centres at integers, origin at the
top-left pixel, ``y`` pointing down), not a geographic one. For a polygon input it is
``"geometry"``: the input's coordinates unchanged (lon/lat for RFC 7946 data).
"""

from __future__ import annotations

import numpy as np

from ..branch_table import kept_branches
from .axis_json import coordinate_system, json_list

__all__ = ["AXIS_GEOJSON_SCHEMA", "axis_to_geojson", "geometry_to_geojson"]

#: The value of the top-level ``schema`` member.
AXIS_GEOJSON_SCHEMA = "medial-denoise/axis-geojson/1"

_NOTES = {
    "image": "image coordinates: x = column, y = row (pointing down), pixel centres at "
    "integers, origin at the top-left pixel",
    "geometry": "the input geometry's own coordinates",
}


def geometry_to_geojson(geometry):
    """Return a polygonal shapely geometry as a GeoJSON geometry dict, RFC 7946 oriented.

    A MultiPolygon with a single part is written as a Polygon; an empty geometry as None.

    Parameters
    ----------
    geometry : shapely.Polygon or shapely.MultiPolygon

    Returns
    -------
    dict or None

    Examples
    --------
    >>> import shapely
    >>> geometry_to_geojson(shapely.box(0, 0, 1, 1))["coordinates"][0][:2]
    [[1.0, 0.0], [1.0, 1.0]]
    """
    import shapely
    from shapely.geometry.polygon import orient

    if geometry is None or geometry.is_empty:
        return None
    parts = [orient(p, sign=1.0) for p in shapely.get_parts(geometry)]

    def rings(poly):
        return [shapely.get_coordinates(r).tolist() for r in shapely.get_rings(poly)]

    if len(parts) == 1:
        return {"type": "Polygon", "coordinates": rings(parts[0])}
    return {"type": "MultiPolygon", "coordinates": [rings(p) for p in parts]}


def _axis_feature(result, index, ids, names):
    xy = result.centers[ids]
    radius = result.radii[ids]
    width = 2.0 * radius
    # A closed ring lists its first node again at its end: count it once in the mean, as
    # branch_table does, so that joining on `branch` gives the CSV's widths.
    once = width[:-1] if len(ids) > 2 and ids[0] == ids[-1] else width
    if len(ids) >= 2:
        geometry = {"type": "LineString", "coordinates": xy.tolist()}
    else:
        geometry = {"type": "Point", "coordinates": xy[0].tolist()}
    return {
        "type": "Feature",
        "geometry": geometry,
        "properties": {
            "kind": "axis",
            "object": int(result.objects[ids[0]]),
            "branch": index,
            "nodes": ids.tolist(),
            "status": names[ids].tolist(),
            "radius": json_list(radius),
            "width_mean": float(once.mean()),
            "width_min": float(width.min()),
            "width_max": float(width.max()),
        },
    }


def axis_to_geojson(result, *, properties=None, source=None, crs=None):
    """Describe a result's kept axis and shape as a GeoJSON FeatureCollection (a dict).

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    properties : dict, optional
        The input's properties, copied into the shape feature's properties.
    source : str or os.PathLike, optional
        The input's path, written as the top-level ``source`` member.
    crs : dict, optional
        The input's legacy GeoJSON ``crs`` member, written as the top-level ``crs`` member
        (left out when None).

    Returns
    -------
    dict
        The FeatureCollection (features described in the module docstring).

    Examples
    --------
    One feature per branch of the kept axis, then the shape's:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> res = md.denoise(mask)
    >>> doc = axis_to_geojson(res, properties={"name": "rect"})
    >>> doc["type"], doc["coordinate_system"], len(doc["features"])  # 5 branches and the shape
    ('FeatureCollection', 'image', 6)
    >>> shape = doc["features"][-1]
    >>> shape["geometry"]["type"], shape["properties"]["name"], round(shape["properties"]["area"])
    ('Polygon', 'rect', 1000)
    """
    from ..result import STATUS_NAMES

    names = np.asarray(STATUS_NAMES)[result.status]
    features = [
        _axis_feature(result, i, np.asarray(ids), names)
        for i, ids in enumerate(kept_branches(result))
        if len(ids)
    ]
    shape = result.geometry
    features.append(
        {
            "type": "Feature",
            "geometry": geometry_to_geojson(shape),
            "properties": {**(properties or {}), "kind": "shape", "area": float(shape.area)},
        }
    )
    system = coordinate_system(result)
    out = {
        "type": "FeatureCollection",
        "schema": AXIS_GEOJSON_SCHEMA,
        "source": None if source is None else str(source),
        "coordinate_system": system,
        "coordinate_note": _NOTES[system],
    }
    if crs is not None:
        out["crs"] = crs
    out["features"] = features
    return out
