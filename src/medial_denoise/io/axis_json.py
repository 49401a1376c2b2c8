"""The axis of a result as plain JSON: the ``STEM.axis.json`` schema.

Schema ``medial-denoise/axis/2``; the top level is an object::

    {
      "schema": "medial-denoise/axis/2",
      "generator": "medial-denoise 0.1.0",
      "source": "in/pencil-1.gif",       # the input path, or null
      "coordinates": "image",             # or "geometry"
      "image_shape": [H, W],              # the mask's shape for an image input, else null
      "raster_transform": {...},          # geometry input: the grid of STEM.mask.png, else null
      "options": {...},                   # DenoiseOptions.as_dict(): the options used
      "objects": [...],                   # DenoiseResult.object_summary(), one per object
      "removed": {...},                   # specks dropped and holes filled (counts, areas)
      "nodes": [...],                     # one per axis node, in id order
      "edges": [[a, b], ...],             # every edge of the axis graph: tree, then cycle edges
      "cycle_edges": [[a, b], ...],       # the edges that close a cycle around a hole
      "properties": {...},                # the GeoJSON feature's properties, else {}
      "crs": {...},                       # only when the input GeoJSON has a legacy crs
      "local_projection": {...},          # only for lon/lat inputs computed in metres
      "georeference": {...},              # only for a GeoTIFF in map coordinates: "crs", "affine"
      "boundary": {...}                   # the sampled boundary the axis was built from
    }

Each node is ``{"id", "x", "y", "radius", "parent", "object", "status", "gradient",
"subtree_area", "protected"}``: ``id`` is the node's index (``nodes[i]["id"] == i``); ``x``,
``y`` the circle centre and ``radius`` its radius, in input units; ``parent`` the parent's id
in the traversal tree from the object's root, or null at a root; ``object`` the object's
index; ``status`` one of ``"kept"`` (survived pruning), ``"restored"`` (pruned, then brought
back by feature restoration) and ``"pruned"``; ``gradient`` the axial gradient of the segment
from the parent, ``(r - r_parent) / |c - c_parent|`` (0 at roots); ``subtree_area`` the
node's significance, the summed triangle area of its subtree before pruning; ``protected``
whether the node lies on a cycle around a hole (or on the path from the root to one) and so
is never pruned. The kept axis is the nodes whose status is not ``"pruned"``.

The axis is a graph, not a tree: ``edges`` lists every edge as a pair of node ids, first the
segments of the traversal tree as ``[child, parent]`` (by child id, the ``parent`` members
again), then the edges the tree does not use, as ``[a, b]`` with ``a < b``, sorted. Those
last edges are repeated in ``cycle_edges``: each closes one cycle around a hole, so an
object with ``h`` holes (those left after pinholes below the threshold are filled) has ``h``
of them. The kept axis graph is the edges whose both ends are not ``"pruned"``. Schema 1
had no ``edges`` nor ``cycle_edges`` (its axis was the tree).

``boundary`` holds what :func:`~medial_denoise.build_axis` needs to build the same axis
again (so :func:`~medial_denoise.io.read_axis.read_axis_json` gives back the whole result):
``loops``, per object its sampled loops (outer first, then holes), each a list of ``[x, y]``
without a repeated closing point; ``kept_as_is``, one ``{"object", "polygon", "pixels"}``
per object too small to triangulate (its outline as a GeoJSON geometry, and for an image its
pixel ``[[rows], [cols]]`` or null); ``lone_pixels``, the same for each other object of an
image that is a single pixel (its outline, the pixel's diamond, decides how its axis is
built, and its 3 samples do not hold it); ``outlines``, only when there is one, the same for
each other object whose outline decides something its samples would decide otherwise
(whether it is too thin to triangulate or has a hole: a small object at a coarse spacing,
whose few samples cut its corners); ``specks`` and ``speck_area``, the objects dropped as
noise before the axis was built.

``coordinates`` is ``"image"`` for a mask input: ``x`` is the column and ``y`` the row, pixel
centres at integers, origin at the top-left pixel, ``y`` pointing down. It is ``"geometry"``
for a polygon input: the input's own coordinates, ``y`` pointing up (down for an SVG
input, as in its drawing); for a longitude and
latitude input computed in metres (:mod:`medial_denoise.geo.localize`), metres in the local
azimuthal equidistant projection described by ``local_projection`` (``crs``, the input's
CRS; ``center``, ``[lon, lat]``; ``proj``, the PROJ string, on that CRS's ellipsoid;
``unit``, ``"m"``), so ``radius``, areas and spacings are metres. ``raster_transform`` is
described in :mod:`medial_denoise.io.raster`: a grid fitted to the shape, or for a GeoTIFF
in longitude and latitude the GeoTIFF's own pixel grid (its affine, CRS and the local
projection's ``center``, :func:`~medial_denoise.io.raster.lonlat_grid`). Numbers that are
not finite are written as null.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "AXIS_SCHEMA",
    "axis_to_json",
    "boundary_to_json",
    "coordinate_system",
    "json_list",
    "loops_polygon",
]

#: The value of the ``schema`` member.
AXIS_SCHEMA = "medial-denoise/axis/2"


def coordinate_system(result):
    """Return ``'image'`` for a result computed from a mask, else ``'geometry'``.

    Parameters
    ----------
    result : DenoiseResult

    Returns
    -------
    {'image', 'geometry'}

    Examples
    --------
    >>> import numpy as np, shapely
    >>> import medial_denoise as md
    >>> mask = np.zeros((10, 20), dtype=bool)
    >>> mask[2:8, 2:18] = True
    >>> strip = shapely.box(0, 0, 8, 2)
    >>> coordinate_system(md.denoise(mask)), coordinate_system(md.denoise(strip))
    ('image', 'geometry')
    """
    return "image" if result.mask is not None else "geometry"


def json_list(values):
    """Return `values` as a list of Python numbers, with non-finite floats as None.

    Parameters
    ----------
    values : (N,) array_like of float or int

    Returns
    -------
    list

    Examples
    --------
    >>> import numpy as np
    >>> json_list(np.array([1.5, np.nan, np.inf, 2.0]))
    [1.5, None, None, 2.0]
    >>> ints = json_list(np.array([3, 4], dtype=np.int32))
    >>> ints, type(ints[0])
    ([3, 4], <class 'int'>)
    """
    arr = np.asarray(values)
    out = arr.tolist()
    if arr.dtype.kind == "f" and not np.isfinite(arr).all():
        out = [v if math.isfinite(v) else None for v in out]
    return out


def axis_to_json(
    result,
    *,
    properties=None,
    source=None,
    raster_transform=None,
    crs=None,
    local_projection=None,
    georeference=None,
):
    """Describe a result's axis as a JSON-serialisable dict (schema in the module docstring).

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    properties : dict, optional
        Properties of the input (a GeoJSON feature's), copied to ``properties``.
    source : str or os.PathLike, optional
        The input's path, written as ``source``.
    raster_transform : dict, optional
        The grid a geometry input was rasterised on (:func:`~.raster.raster_grid`, or
        :func:`~.raster.lonlat_grid` for a GeoTIFF in longitude and latitude).
    crs : dict, optional
        The input's legacy GeoJSON ``crs`` member, written as ``crs`` (left out when None).
    local_projection : dict, optional
        For a geographic input computed in metres, the local projection the coordinates
        are in (:func:`~.georef.local_projection_member`), written as ``local_projection``
        (left out when None).
    georeference : dict, optional
        For a GeoTIFF in map coordinates, its CRS and pixel-to-map affine
        (``{"crs": str, "affine": [a, b, c, d, e, f]}``, GDAL order), written as
        ``georeference`` (left out when None), so that a reloaded result is placed on the
        map again.

    Returns
    -------
    dict
        Serialise it with ``json.dumps(..., allow_nan=False)``.

    Examples
    --------
    A 20 x 50 pixel rectangle: every node, kept or restored (nothing is pruned from a clean
    shape), in image coordinates:

    >>> import collections, json
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> doc = axis_to_json(md.denoise(mask), source="rect.png")
    >>> doc["schema"], doc["coordinates"], doc["image_shape"], doc["source"]
    ('medial-denoise/axis/2', 'image', [40, 60], 'rect.png')
    >>> len(doc["nodes"]), dict(collections.Counter(n["status"] for n in doc["nodes"]))
    (137, {'restored': 20, 'kept': 117})
    >>> json.loads(json.dumps(doc, allow_nan=False)) == doc
    True
    """
    from .. import __version__
    from ..result import STATUS_NAMES

    n = len(result.radii)
    parents = result.parents.tolist()
    names = np.asarray(STATUS_NAMES)[result.status].tolist()
    columns = (
        range(n),
        json_list(result.centers[:, 0]) if n else [],
        json_list(result.centers[:, 1]) if n else [],
        json_list(result.radii),
        [p if p >= 0 else None for p in parents],
        result.objects.tolist(),
        names,
        json_list(result.gradients),
        json_list(result.subtree_areas),
        result.protected.astype(bool).tolist(),
    )
    keys = (
        "id", "x", "y", "radius", "parent", "object", "status", "gradient", "subtree_area",
        "protected",
    )  # fmt: skip
    nodes = [dict(zip(keys, row, strict=True)) for row in zip(*columns, strict=True)]
    out = {
        "schema": AXIS_SCHEMA,
        "generator": f"medial-denoise {__version__}",
        "source": None if source is None else str(source),
        "coordinates": coordinate_system(result),
        "image_shape": None if result.mask is None else list(result.mask.shape),
        "raster_transform": raster_transform,
        "options": result.options.as_dict(),
        "objects": result.object_summary(),
        "removed": result.removed.as_dict(),
        "nodes": nodes,
        "edges": result.edges(kept_only=False).tolist(),
        "cycle_edges": result.axis.cycle_edges.tolist(),
        "properties": dict(properties or {}),
        "boundary": boundary_to_json(result.axis.boundary, result.axis.unprocessed),
    }
    if crs is not None:
        out["crs"] = crs
    if local_projection is not None:
        out["local_projection"] = local_projection
    if georeference is not None:
        out["georeference"] = georeference
    return out


def boundary_to_json(boundary, unprocessed=()):
    """Describe a sampled boundary as the ``boundary`` member (see the module docstring).

    Parameters
    ----------
    boundary : Boundary
    unprocessed : sequence of int, optional
        Objects kept as they are, whose outline (and pixels) are written too.

    Returns
    -------
    dict

    Examples
    --------
    A 20 x 50 pixel rectangle: one object of one loop of 139 samples, nothing kept as it is:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> doc = boundary_to_json(md.sample_boundary(mask))
    >>> sorted(doc), len(doc["loops"]), [len(loop) for loop in doc["loops"][0]]
    (['kept_as_is', 'lone_pixels', 'loops', 'speck_area', 'specks'], 1, [139])
    >>> doc["loops"][0][0][0]
    [5.0, 9.5]
    """
    from .axis_geojson import geometry_to_geojson

    pixels = boundary.pixels or (None,) * boundary.n_objects
    removed = boundary.removed

    def outline(k):
        return {
            "object": int(k),
            "polygon": geometry_to_geojson(boundary.polygons[k]),
            "pixels": None if pixels[k] is None else np.asarray(pixels[k]).tolist(),
        }

    as_is = {int(k) for k in unprocessed}
    lone = [k for k in range(boundary.n_objects) if pixels[k] is not None and k not in as_is]
    out = {
        "loops": [[np.asarray(r).tolist() for r in obj] for obj in boundary.loops],
        "kept_as_is": [outline(k) for k in unprocessed],
        "lone_pixels": [outline(k) for k in lone],
    }
    decided = [k for k in _outline_decides(boundary) if k not in as_is and pixels[k] is None]
    if decided:
        out["outlines"] = [outline(k) for k in decided]
    out["specks"] = 0 if removed is None else int(removed.specks)
    out["speck_area"] = 0.0 if removed is None else float(removed.speck_area)
    return out


def loops_polygon(loops):
    """The polygon of an object's sampled loops (outer first), as a reloaded file has it.

    :func:`~medial_denoise.io.read_axis.read_axis_json` gives this polygon to every object
    whose outline the file does not hold; None for a loop of fewer than three samples.

    Parameters
    ----------
    loops : sequence of (M, 2) ndarray of float
        One object's sampled loops, the outer loop first, then its holes.

    Returns
    -------
    shapely.Polygon or None

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    >>> loops_polygon([square, square[::-1] / 4 + 1]).area
    15.0
    """
    import shapely

    return shapely.Polygon(loops[0], loops[1:]) if len(loops[0]) >= 3 else None


def _outline_decides(boundary):
    """Objects whose own outline, not the polygon of their samples, decides their axis.

    :func:`~medial_denoise.build_axis` reads two things from an object's outline (the
    unsampled polygon): whether it is too thin to triangulate, and whether it has a hole.
    At a coarse spacing a small object's samples cut its corners (an L of three pixels at
    spacing 3 has 3 samples, a triangle thinner than the outline), so the polygon of the
    samples alone could decide otherwise when the file is read back.
    """
    import dataclasses

    import shapely

    from ..axis import _too_thin

    polys, broken = [], []
    for k, loops in enumerate(boundary.loops):
        try:
            polys.append(loops_polygon(loops))
        except (ValueError, shapely.errors.GEOSException):  # the reader cannot make it either
            polys.append(None)
            broken.append(k)
    if not polys:
        return []
    sampled = dataclasses.replace(boundary, polygons=tuple(polys))
    own = np.asarray(boundary.polygons, dtype=object)
    differs = _too_thin(boundary) != _too_thin(sampled)
    differs |= (shapely.get_num_interior_rings(own) > 0) != (
        shapely.get_num_interior_rings(np.asarray(polys, dtype=object)) > 0
    )
    differs[broken] = True
    return np.flatnonzero(differs).tolist()
