"""Read a saved ``STEM.axis.json`` back into a result: the round trip of the axis writer.

The file (:mod:`~medial_denoise.io.axis_json`) holds the sampled boundary the axis was built
from, every node with its status, and the options. :func:`read_axis_json` builds the axis
again from that boundary (:func:`~medial_denoise.build_axis` is deterministic), checks it
against the saved nodes and edges, and gives back the :class:`~medial_denoise.DenoiseResult`
with the saved statuses, which every writer, plot and table accepts. A result reloaded this
way writes the same ``STEM.axis.json`` and ``STEM.axis.geojson``, byte for byte, with the
same medial-denoise version.

Files written before the ``boundary`` member existed cannot be reloaded (their axis has no
triangles to rebuild the shape from); the error says so.
"""

from __future__ import annotations

import json
import os
import pathlib
from dataclasses import dataclass

import numpy as np

from ..errors import MedialDenoiseError, ReadError
from ._sniff import read_bytes

__all__ = ["SavedAxis", "read_axis_json"]


@dataclass(frozen=True)
class SavedAxis:
    """A result read back from ``STEM.axis.json``, with what the file says of its input.

    Attributes
    ----------
    result : DenoiseResult
        The result, with the saved statuses and options.
    shape : InputShape
        The input as the writers need it: ``name`` (the file name without
        ``.axis.json``), ``properties`` and ``source`` as saved; ``data`` is None (the original
        input is not in the file: figures draw the sampled boundary); ``reader`` is
        ``'axis-json'``.
    raster_transform : dict or None
        The saved grid of ``STEM.mask.png`` for a geometry input; pass it to
        :func:`~medial_denoise.io.write_outputs` to write on the same grid. For a GeoTIFF
        in longitude and latitude it is the GeoTIFF's own pixel grid
        (:func:`~.raster.lonlat_grid`), which ``shape.georef.pixel_grid`` holds too, so
        the mask is drawn on it even when it is not passed.

    Examples
    --------
    >>> import tempfile
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape, read_axis_json, write_outputs
    >>> from medial_denoise.samples import load_sample
    >>> res = md.denoise(load_sample("holes"))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     (path,) = write_outputs(res, InputShape("holes", None, "mask"), tmp, formats="axis")
    ...     saved = read_axis_json(path)
    >>> saved.shape.name, saved.shape.reader, saved.shape.data, saved.raster_transform
    ('holes', 'axis-json', None, None)
    >>> saved.result == res, saved.result.mask.shape
    (True, (256, 256))
    """

    result: object
    shape: object
    raster_transform: dict | None


def _fail(path, what):
    return ReadError(f"{path}: not a medial-denoise axis file ({what})")


def _member(doc, name, kind, path):
    if name not in doc:
        raise _fail(path, f"no {name!r} member")
    value = doc[name]
    if not isinstance(value, kind):
        raise _fail(path, f"{name!r} is not a JSON {getattr(kind, '__name__', 'value')}")
    return value


def _load(path):
    text = read_bytes(path)
    try:
        doc = json.loads(text)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ReadError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise _fail(path, "the top level is not an object")
    return doc


def _boundary(doc, path):
    import shapely

    from ..boundary import Boundary
    from ..specks import Removed
    from .axis_json import loops_polygon

    bnd = _member(doc, "boundary", dict, path)
    objects = _member(doc, "objects", list, path)
    loops_in = _member(bnd, "loops", list, path)
    if len(loops_in) != len(objects):
        raise _fail(path, f"{len(loops_in)} boundary objects but {len(objects)} objects")
    try:
        loops = tuple(
            tuple(np.asarray(r, dtype=np.float64).reshape(-1, 2) for r in obj) for obj in loops_in
        )
        spacings = np.array([float(o["spacing"]) for o in objects])
        holes = np.array([int(o["holes_filled"]) for o in objects], dtype=np.int64)
        hole_area = np.array([float(o["hole_area_filled"]) for o in objects])
        outlines = [
            *bnd.get("kept_as_is", []),
            *bnd.get("lone_pixels", []),
            *bnd.get("outlines", []),
        ]
        as_is = {int(e["object"]): e for e in outlines}
        specks, speck_area = int(bnd["specks"]), float(bnd["speck_area"])
    except (TypeError, ValueError, KeyError) as exc:
        raise _fail(path, f"malformed boundary or objects: {exc}") from None
    if any(len(obj) == 0 or any(len(r) == 0 for r in obj) for obj in loops):
        raise _fail(path, "an object without boundary samples")
    if not all(np.isfinite(r).all() for obj in loops for r in obj):
        raise _fail(path, "a boundary sample is not a finite number")
    coords = doc.get("coordinates")
    if coords not in ("image", "geometry"):
        raise _fail(path, f"'coordinates' must be 'image' or 'geometry', got {coords!r}")
    kind = "mask" if coords == "image" else "geometry"
    image_shape = doc.get("image_shape")
    if kind == "mask":
        ok = isinstance(image_shape, list) and len(image_shape) == 2
        if not ok or not all(isinstance(v, int) and v > 0 for v in image_shape):
            raise _fail(path, "an image axis needs 'image_shape' [H, W]")
        image_shape = tuple(image_shape)
    polygons, pixels = [], []
    for k, obj in enumerate(loops):
        entry = as_is.get(k)
        if entry is not None and entry.get("polygon"):
            try:
                polygons.append(shapely.geometry.shape(entry["polygon"]))
            except (TypeError, ValueError, KeyError, AttributeError) as exc:
                raise _fail(path, f"bad outline of object {k}: {exc}") from None
        else:
            polygons.append(loops_polygon(obj))
        px = None if entry is None else entry.get("pixels")
        pixels.append(None if px is None else np.asarray(px, dtype=np.int64).reshape(2, -1))
    return Boundary(
        loops=loops,
        spacings=spacings,
        polygons=tuple(polygons),
        image_shape=image_shape if kind == "mask" else None,
        kind=kind,
        pixels=tuple(pixels) if kind == "mask" else None,
        removed=Removed(specks=specks, speck_area=speck_area, holes=holes, hole_area=hole_area),
    )


def _statuses(nodes, path):
    from ..result import STATUS_NAMES

    codes = {name: i for i, name in enumerate(STATUS_NAMES)}
    try:
        status = np.array([codes[n["status"]] for n in nodes], dtype=np.uint8)
        xy = np.array([[n["x"], n["y"]] for n in nodes], dtype=np.float64).reshape(-1, 2)
    except KeyError as exc:
        raise _fail(path, f"a node has no or an unknown status or position ({exc})") from None
    except (TypeError, ValueError) as exc:
        raise _fail(path, f"malformed nodes: {exc}") from None
    return status, xy


def read_axis_json(path):
    """Read ``STEM.axis.json`` back into a result.

    Parameters
    ----------
    path : str or os.PathLike
        A file written by the ``axis`` format (:func:`~medial_denoise.io.axis_to_json`).

    Returns
    -------
    SavedAxis
        ``saved.result`` is the :class:`~medial_denoise.DenoiseResult`; ``saved.shape`` and
        ``saved.raster_transform`` let :func:`~medial_denoise.io.write_outputs` write it
        again under the same name.

    Raises
    ------
    ReadError
        When the file is missing, not JSON, not an axis file of this schema, has no
        ``boundary`` member (written before it existed), or its nodes or edges disagree
        with the axis built from its boundary (an edited file, or one written by another
        medial-denoise version); the message names the path.

    Examples
    --------
    >>> import json, pathlib, tempfile
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape, write_outputs
    >>> from medial_denoise.samples import load_sample
    >>> res = md.denoise(load_sample("holes"))
    >>> tmp = tempfile.TemporaryDirectory()
    >>> d = pathlib.Path(tmp.name)
    >>> (p,) = write_outputs(res, InputShape("holes", None, "mask"), d, formats="axis")
    >>> read_axis_json(p).result == res
    True
    >>> tmp.cleanup()
    """
    from ..axis import build_axis
    from ..options import DenoiseOptions
    from ..result import DenoiseResult
    from .axis_json import AXIS_SCHEMA
    from .inputs import InputShape

    path = pathlib.Path(os.fspath(path))
    doc = _load(path)
    schema = doc.get("schema")
    if schema != AXIS_SCHEMA:
        raise _fail(path, f"schema {schema!r}, expected {AXIS_SCHEMA!r}")
    if "boundary" not in doc:
        raise ReadError(
            f"{path}: has no 'boundary' member (written by an older medial-denoise); "
            "denoise the input again to reload it"
        )
    nodes = _member(doc, "nodes", list, path)
    try:
        options = DenoiseOptions(**_member(doc, "options", dict, path))
    except (MedialDenoiseError, TypeError) as exc:
        raise _fail(path, f"bad options: {exc}") from None
    status, xy = _statuses(nodes, path)
    boundary = _boundary(doc, path)
    try:
        axis = build_axis(boundary)
    except MedialDenoiseError as exc:
        raise _fail(path, f"cannot rebuild the axis: {exc}") from None
    edges = _member(doc, "edges", list, path)
    same = (
        axis.n_nodes == len(nodes)
        and np.array_equal(axis.centers, xy)
        and np.array_equal(np.asarray(edges, dtype=np.int64).reshape(-1, 2), _all_edges(axis))
    )
    if not same:
        raise ReadError(
            f"{path}: its nodes and edges differ from the axis built from its boundary "
            "(an edited file, or one from another medial-denoise version)"
        )
    result = DenoiseResult(axis=axis, status=status, options=options)
    name = path.name.removesuffix(".axis.json") if path.name.endswith(".axis.json") else path.stem
    props = doc.get("properties") or {}
    crs = doc.get("crs")
    shape = InputShape(
        name=name,
        data=None,
        kind=boundary.kind,
        properties=dict(props) if isinstance(props, dict) else {},
        reader="axis-json",
        source=doc.get("source") or "",
        format="axis-json",
        crs=crs if isinstance(crs, dict) else None,
        georef=_local_georef(doc, path),
    )
    grid = doc.get("raster_transform")
    return SavedAxis(result=result, shape=shape, raster_transform=grid)


def _pixel_grid(doc, path):
    """``((H, W), affine)`` of a saved lon/lat GeoTIFF grid (:func:`~.raster.lonlat_grid`)."""
    grid = doc.get("raster_transform")
    if not isinstance(grid, dict) or "center" not in grid:
        return None
    try:
        h, w = (int(v) for v in grid["shape"])
        affine = tuple(float(v) for v in grid["affine"])
    except (TypeError, ValueError, KeyError) as exc:
        raise _fail(path, f"malformed raster_transform: {exc!r}") from None
    if len(affine) != 6 or h < 1 or w < 1:
        raise _fail(path, "malformed raster_transform: shape [H, W] and 6 affine numbers")
    return (h, w), affine


def _all_edges(axis):
    from .._graph import axis_edges

    return axis_edges(axis.parents, axis.cycle_edges)[0]


def _local_georef(doc, path):
    """The Georef of a ``local_projection`` member (a lon/lat input in metres), or None.

    Without one, that of a ``georeference`` member (a GeoTIFF in map coordinates).
    """
    from .georef import Georef

    member = doc.get("local_projection")
    if member is None:
        return _map_georef(doc, path)
    grid = _pixel_grid(doc, path)
    try:
        lon, lat = (float(v) for v in member["center"])
        return Georef(str(member["crs"]), center=(lon, lat), pixel_grid=grid)
    except (TypeError, ValueError, KeyError) as exc:
        raise _fail(path, f"malformed local_projection: {exc!r}") from None


def _map_georef(doc, path):
    """The Georef of a ``georeference`` member (a GeoTIFF in map coordinates), or None."""
    from .georef import Georef

    member = doc.get("georeference")
    if member is None:
        return None
    try:
        affine = tuple(float(v) for v in member["affine"])
        crs = member["crs"]
    except (TypeError, ValueError, KeyError) as exc:
        raise _fail(path, f"malformed georeference: {exc!r}") from None
    if len(affine) != 6 or not (crs is None or isinstance(crs, str)):
        raise _fail(path, "malformed georeference: a crs string and 6 affine numbers")
    return Georef(crs, transform=affine)
