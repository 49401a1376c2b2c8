"""Write every output of one input: mask, axis JSON, axis GeoJSON, SVG and figure.

For an input named ``STEM`` (:attr:`InputShape.name`) the files are

============  =====================  ==================================================
format        file                   content
============  =====================  ==================================================
``mask``      ``STEM.mask.png``      the denoised shape, 8-bit greyscale, object = 255:
                                     the input's grid for an image input (a GeoTIFF in
                                     longitude and latitude too, :func:`~.raster.
                                     lonlat_grid`); for a geometry, the grid of
                                     :func:`~.raster.raster_grid` (longest side 1024 px; y
                                     down for an SVG input, as drawn); either described in
                                     ``raster_transform``
``axis``      ``STEM.axis.json``     the axis (:mod:`~medial_denoise.io.axis_json`)
``geojson``   ``STEM.axis.geojson``  kept axis and shape (:mod:`~.axis_geojson`)
``svg``       ``STEM.svg``           outlines and axis by status (:mod:`~.svg`)
``figure``    ``STEM.figure.png``    the paper's four panels (:mod:`medial_denoise.plotting`)
``branches``  ``STEM.branches.csv``  one row per branch of the kept axis (:mod:`~.branches_csv`)
``skeleton``  ``STEM.skeleton.png``  the kept axis as a 1-pixel-wide skeleton on the grid of
                                     ``STEM.mask.png`` (:mod:`medial_denoise.skeleton`)
``gpkg``      ``STEM.gpkg``          layers ``centerlines`` and ``shapes``
                                     (:mod:`~.write_tables`; the ``geo`` extra)
============  =====================  ==================================================

A GeoTIFF input in a projected CRS (or any GeoTIFF with ``--planar``) has its ``geojson``
and ``gpkg`` in map coordinates (:func:`~.georef.georeference_geojson`) and the others on its
pixel grid; one in longitude and latitude is outlined and computed in metres like a vector
input (:mod:`medial_denoise.geo.outline`). A longitude and latitude input computed in
metres (:func:`medial_denoise.geo.localize.localize`) has its ``geojson`` and ``gpkg`` back
in its CRS, lengths and widths in metres with ``_m`` in their
names (``radius_m``, ``width_mean_m``, ``area_m2``, ``length_m``...; ``length_m``... in
``STEM.branches.csv`` too); ``STEM.axis.json`` is in the local projection's metres and
says which (``local_projection``); SVG and figure are drawn in it, and so are mask and
skeleton, on a grid fitted to the shape, except for a GeoTIFF: its mask and skeleton are on
its own pixel grid (``georef.pixel_grid``, :func:`~.raster.lonlat_grid`), the result's
vertices and circle centres mapped there through longitude and latitude.

An SVG input's coordinates point down (:mod:`~.read_svg`): its ``svg`` and ``figure`` are
drawn ``y`` down and its ``mask`` and ``skeleton`` are on a grid whose row 0 is at the
smallest ``y`` (``raster_transform``'s ``e > 0``), so all four show it the way up it is
drawn. A result reloaded from its ``STEM.axis.json`` keeps that orientation when its saved
``raster_transform`` is passed back to :func:`write_outputs`.

Writing is all or nothing: every file is first rendered in memory and written to a hidden
temporary file in the output folder; only when all are complete are they renamed onto their
names (:func:`os.replace`). When anything fails, the temporary files are removed and no output
of that input is created or changed.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import pathlib

from ..errors import InputError, InputTypeError

__all__ = [
    "DEFAULT_FORMATS",
    "FORMATS",
    "SUFFIXES",
    "check_formats",
    "output_paths",
    "overwritten_input",
    "write_outputs",
]

#: The output formats, in the order they are written.
FORMATS = ("mask", "axis", "geojson", "svg", "figure", "branches", "skeleton", "gpkg")

#: The formats written when none are named (``gpkg`` needs the ``geo`` extra).
DEFAULT_FORMATS = FORMATS[:-1]

#: File name suffix of each format (appended to the stem).
SUFFIXES = {
    "mask": ".mask.png",
    "axis": ".axis.json",
    "geojson": ".axis.geojson",
    "svg": ".svg",
    "figure": ".figure.png",
    "branches": ".branches.csv",
    "skeleton": ".skeleton.png",
    "gpkg": ".gpkg",
}

#: Media type of each format (for the viewer's downloads).
_CONTENT_TYPES = {
    "mask": "image/png",
    "axis": "application/json",
    "geojson": "application/geo+json",
    "svg": "image/svg+xml",
    "figure": "image/png",
    "branches": "text/csv; charset=utf-8",
    "skeleton": "image/png",
    "gpkg": "application/geopackage+sqlite3",
}


def check_formats(formats):
    """Return `formats` as a tuple of known format names, without repeats, in given order.

    Parameters
    ----------
    formats : str or sequence of str
        Names out of :data:`FORMATS`, or ``"all"`` for every one of them (as on the command
        line); a string is split at commas (``"mask,svg"``).

    Returns
    -------
    tuple of str

    Raises
    ------
    InputError
        When a name is unknown or none is given.

    Examples
    --------
    >>> check_formats("mask,svg")
    ('mask', 'svg')
    >>> check_formats(["axis", "mask", "axis"])
    ('axis', 'mask')
    >>> check_formats("all") == FORMATS
    True
    >>> check_formats("mask,png")
    Traceback (most recent call last):
        ...
    medial_denoise.errors.InputError: unknown output format(s) 'png'; choose from mask, axis, ...
    """
    if isinstance(formats, str):
        formats = [f.strip() for f in formats.split(",") if f.strip()]
    formats = tuple(dict.fromkeys(formats))
    if formats == ("all",):
        return FORMATS
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise InputError(
            f"unknown output format(s) {', '.join(map(repr, bad))}; "
            f"choose from {', '.join(FORMATS)}"
        )
    if not formats:
        raise InputError(f"no output format given; choose from {', '.join(FORMATS)}")
    return formats


def output_paths(name, out_dir, *, formats=DEFAULT_FORMATS):
    """Return the path of each output of input `name`, by format.

    Parameters
    ----------
    name : str
        The output stem.
    out_dir : str or os.PathLike
        The output folder.
    formats : str or sequence of str, optional
        Which formats.

    Returns
    -------
    dict of str to pathlib.Path

    Examples
    --------
    >>> paths = output_paths("pencil", "out", formats="mask,axis")
    >>> {fmt: path.as_posix() for fmt, path in paths.items()}
    {'mask': 'out/pencil.mask.png', 'axis': 'out/pencil.axis.json'}
    """
    out_dir = pathlib.Path(out_dir)
    return {f: out_dir / f"{name}{SUFFIXES[f]}" for f in check_formats(formats)}


def overwritten_input(paths, source):
    """Return the first of `paths` that is the file `source` itself, else None.

    An SVG input ``STEM.svg`` and its drawing ``STEM.svg`` in the input's folder are one file.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> d = pathlib.Path(tmp.name)
    >>> _ = (d / "a.svg").write_text("<svg/>")
    >>> overwritten_input([d / "a.axis.json", d / "a.svg"], str(d / "a.svg")).name
    'a.svg'
    >>> tmp.cleanup()
    """
    if not source:
        return None
    for path in paths:
        path = pathlib.Path(path)
        with contextlib.suppress(OSError):
            if path.exists() and os.path.samefile(path, source):
                return path
    return None


def _dumps(obj):
    """`obj` as indented JSON text in UTF-8, ending in a newline: ``json.dumps``'s bytes.

    With an indent, ``json.dumps`` joins a list of every token of the document, millions of
    small strings for a large axis; the tokens are written into one buffer as they come
    instead (``-f axis`` on Lake Huron at 400k boundary samples: a peak of 0.94 GB instead
    of 1.66 GB, the same bytes).
    """
    encoder = json.JSONEncoder(indent=1, allow_nan=False, ensure_ascii=False)
    text = io.StringIO()
    for chunk in encoder.iterencode(obj):
        text.write(chunk)
    text.write("\n")
    value = text.getvalue()
    text.close()  # its buffer goes before the bytes are made
    return value.encode()


def _render(fmt, result, shape, grid):
    from .axis_geojson import axis_to_geojson
    from .axis_json import axis_to_json
    from .naming import for_content
    from .raster import mask_png_bytes, rasterize_geometry
    from .svg import axis_to_svg

    shape = for_content(shape)  # the text inside the files; their names keep the input's

    props = dict(getattr(shape, "properties", None) or {})
    source = getattr(shape, "source", None) or None
    crs = getattr(shape, "crs", None)
    georef = getattr(shape, "georef", None)
    local = georef is not None and georef.local
    if crs is None and georef is not None and not local and georef.transform is None:
        from .georef import crs_member
        from .tables import CRS84

        # A GeoPackage, Shapefile or FlatGeobuf layer's CRS, named as a GeoJSON input's
        # legacy member is: without it GDAL and QGIS read its coordinates as lon/lat.
        crs = None if georef.crs in (None, CRS84) else crs_member(georef.crs)
    if fmt == "mask":
        mask = (
            result.mask if result.mask is not None else rasterize_geometry(result.geometry, grid)
        )
        return mask_png_bytes(mask)
    if fmt == "axis":
        from .georef import local_projection_member

        member = local_projection_member(georef) if local else None
        placed = georef is not None and not local and georef.transform is not None
        return _dumps(
            axis_to_json(
                result,
                properties=props,
                source=source,
                raster_transform=grid,
                crs=crs,
                local_projection=member,
                georeference={"crs": georef.crs, "affine": [float(v) for v in georef.transform]}
                if placed
                else None,
            )
        )
    if fmt == "geojson":
        from .georef import georeference_geojson

        doc = axis_to_geojson(result, properties=props, source=source, crs=crs)
        return _dumps(georeference_geojson(doc, shape))
    if fmt == "gpkg":
        from .tables import input_tables
        from .write_tables import gpkg_bytes

        return gpkg_bytes(input_tables([(shape, result)]))
    y_down = _y_down(shape, grid)
    if fmt == "svg":
        title = f"{shape.name}: medial-denoise"
        return axis_to_svg(result, title=title, y_down=y_down).encode()
    if fmt == "branches":
        from .branches_csv import branches_csv

        # A GeoTIFF's result is in pixels; its table, as its axis.geojson, in map units.
        scale = georef.scale if georef is not None and not local else 1.0
        unit = "m" if local else ""
        return branches_csv(result, label=props.get("label"), unit=unit, scale=scale).encode()
    if fmt == "skeleton":
        from ..skeleton import skeleton_image

        return mask_png_bytes(skeleton_image(result, grid=grid))
    from ..plotting import render_figure

    return render_figure(result, original=getattr(shape, "data", None), y_down=y_down)


def _y_down(shape, grid):
    """Whether `shape`'s coordinates point down: an SVG input, or a grid saved for one."""
    from .raster import _is_y_down

    if getattr(shape, "reader", "") == "svg":  # SVG user coordinates point down
        return True
    return grid is not None and _is_y_down(grid)  # e.g. reloaded from its axis JSON


def _grid(result, shape):
    """The raster transform of a geometry input (None for a mask input).

    A GeoTIFF in longitude and latitude computed in metres is drawn on its own pixel grid
    (:func:`~.raster.lonlat_grid`); any other geometry on a grid fitted to its bounds.
    """
    import numpy as np

    from .raster import lonlat_grid, raster_grid

    if result.mask is not None:
        return None
    georef = getattr(shape, "georef", None)
    if georef is not None and georef.local and georef.pixel_grid is not None:
        size, affine = georef.pixel_grid
        return lonlat_grid(size, affine, georef.crs, georef.center)
    y_down = _y_down(shape, None)
    data = getattr(shape, "data", None)
    if hasattr(data, "bounds") and not isinstance(data, np.ndarray):
        return raster_grid(data.bounds, y_down=y_down)
    xy = np.concatenate([np.reshape(r, (-1, 2)) for obj in result.loops for r in obj])
    return raster_grid((*xy.min(axis=0), *xy.max(axis=0)), y_down=y_down)


def write_outputs(result, shape, out_dir, *, formats=DEFAULT_FORMATS, raster_transform=None):
    """Write the outputs of one input to `out_dir`, all or nothing.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise` on ``shape.data``.
    shape : InputShape
        The input: its ``name`` is the output stem; its ``properties`` and ``source`` are
        copied into the JSON outputs, its ``data`` drawn under the figure's axes.
    out_dir : str or os.PathLike
        The output folder, created if missing.
    formats : str or sequence of str, optional
        Which of :data:`FORMATS` to write (default :data:`DEFAULT_FORMATS`, all but
        ``gpkg``); a string is split at commas.
    raster_transform : dict, optional
        For a geometry input, the grid of ``STEM.mask.png`` (default: fitted to the input's
        bounds, ``y`` down for an SVG input; a GeoTIFF's own pixel grid for one in longitude
        and latitude computed in metres, :func:`~.raster.lonlat_grid`); a result reloaded with
        :func:`~.read_axis.read_axis_json` passes its own, whose orientation (the sign of
        its affine's ``e``) also decides whether ``svg`` and ``figure`` are drawn ``y`` down.

    Returns
    -------
    list of pathlib.Path
        The files written, in the order of :data:`FORMATS`.

    Raises
    ------
    InputError
        When a format is unknown, or an output would overwrite the input file (an SVG
        input's drawing ``STEM.svg`` in the input's own folder).
    InputTypeError
        When `shape` is not an :class:`~medial_denoise.io.InputShape`.
    OSError
        When the folder or a file cannot be written; nothing of this input is left.

    Examples
    --------
    A mask's outputs, written under a temporary folder:

    >>> import tempfile
    >>> import medial_denoise as md
    >>> from medial_denoise.io import InputShape
    >>> from medial_denoise.samples import load_sample
    >>> mask = load_sample("pencil")
    >>> res = md.denoise(mask)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     written = write_outputs(res, InputShape("pencil", mask, "mask"), tmp,
    ...                             formats="mask,axis,branches")
    ...     [p.name for p in written], all(p.stat().st_size > 0 for p in written)
    (['pencil.mask.png', 'pencil.axis.json', 'pencil.branches.csv'], True)
    """
    from .inputs import InputShape

    if not isinstance(shape, InputShape):
        raise InputTypeError(
            f"write_outputs: shape must be a medial_denoise.io.InputShape (from read_inputs, "
            f"or InputShape(name, data, kind)), got {type(shape).__name__}"
        )
    paths = output_paths(shape.name, out_dir, formats=formats)
    clash = overwritten_input(paths.values(), shape.source)
    if clash is not None:
        raise InputError(
            f"{shape.source}: the output {clash.name} would overwrite the input; "
            "choose another output folder or name"
        )
    ordered = [f for f in FORMATS if f in paths]
    grid = raster_transform
    if grid is None and {"mask", "axis", "skeleton"} & set(ordered):
        grid = _grid(result, shape)
    contents = {f: _render(f, result, shape, grid) for f in ordered}
    from .._atomic import write_files_atomic

    pathlib.Path(out_dir).mkdir(parents=True, exist_ok=True)
    return write_files_atomic({paths[f]: contents[f] for f in ordered})
