"""Read the shapes of one input file, whatever its format.

An *input shape* (:class:`InputShape`) is one thing to denoise: a mask from an image or a
``.npy`` file, or a polygon from a GeoJSON feature or a WKT file, with the *name* its outputs
are written under (the output stem). Which reader a file needs is decided by its content
(magic bytes, a leading ``{`` for GeoJSON, a WKT keyword) and checked against its extension:
a ``.png`` that holds a GIF is refused rather than guessed at.
"""

from __future__ import annotations

import os
import pathlib
import warnings
from dataclasses import dataclass, field

from ..errors import InputError
from ._sniff import IMAGE_KINDS, OGR_KINDS, decide_kind, read_head
from .naming import name_by_field
from .read_geotiff import is_geotiff
from .read_image import read_image_mask, read_npy_mask
from .read_vector import raise_first_error, read_ewkt, read_geojson_items, srid_crs

__all__ = ["InputShape", "read_inputs"]


@dataclass(frozen=True)
class InputShape:
    """One shape read from a file, ready for :func:`medial_denoise.denoise`.

    Attributes
    ----------
    name : str
        The output stem: the file stem, or ``f"{stem}.{id_or_index}"`` for a feature of a
        GeoJSON ``FeatureCollection`` (the id made file-name safe; the index when the
        feature has no id or a duplicate one).
    data : (H, W) ndarray of bool, or shapely.Polygon or shapely.MultiPolygon
        The shape: a read-only mask (True = object) or a polygonal geometry.
    kind : {'mask', 'geometry'}
        Which of the two `data` is.
    properties : dict
        The GeoJSON feature's properties; empty for other inputs.
    reader : {'image', 'npy', 'labels', 'geojson', 'wkt', 'ogr', 'geotiff', 'svg'}
        The reader that was used.
    source : str
        The path that was read.
    format : str
        The detected file format: ``'png'``, ``'gif'``, ``'tiff'``, ``'bmp'``, ``'jpeg'``,
        ``'npy'``, ``'geojson'``, ``'wkt'``, ``'gpkg'``, ``'shapefile'``, ``'flatgeobuf'`` or
        ``'svg'``.
    crs : dict or None
        A GeoJSON file's legacy top-level ``crs`` member, or for an EWKT ``SRID=N;`` prefix
        (N > 0) the member naming ``EPSG:N``, copied to the outputs; else None.
    error : MedialDenoiseError or None
        With ``read_inputs(..., errors='keep')``: why this feature could not be read (`data`
        is then None); else None.
    georef : Georef or None
        The CRS (and a GeoTIFF's pixel-to-map transform) for inputs read by the ``ogr``
        and ``geotiff`` readers, and label GeoTIFFs read by ``labels`` (:mod:`.georef`);
        None for the others.

    Examples
    --------
    Read from a file by :func:`read_inputs`, or made by hand for the writers (``name``, ``data``
    and ``kind`` are required; the rest default to empty strings, ``{}`` and None):

    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "square.wkt"
    ...     _ = path.write_text("POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))")
    ...     (shape,) = read_inputs(path)
    >>> shape.name, shape.kind, shape.reader, shape.format, shape.data.area, shape.properties
    ('square', 'geometry', 'wkt', 'wkt', 16.0, {})
    >>> import numpy as np
    >>> shape = InputShape("blob", np.ones((3, 3), dtype=bool), "mask")
    >>> shape.name, shape.data.shape, shape.source, shape.crs
    ('blob', (3, 3), '', None)
    """

    name: str
    data: object
    kind: str
    properties: dict = field(default_factory=dict)
    reader: str = ""
    source: str = ""
    format: str = ""
    crs: dict | None = None
    error: Exception | None = None
    georef: object = None

    @property
    def image_shape(self):
        """The shape ``(H, W)`` of a mask input (tuple of int); None for a geometry."""
        return tuple(self.data.shape) if self.kind == "mask" else None


#: Valid values of the `errors` option of :func:`read_inputs`.
ERRORS = ("raise", "keep")


def read_inputs(
    path, *, foreground="auto", level=None, errors="raise", labels=False, layer=None, id_field=None
):
    """Read every shape of one file.

    Parameters
    ----------
    path : str or os.PathLike
        A PNG, GIF, TIFF, BMP or JPEG image (single frame; see
        :mod:`medial_denoise.io.read_image` for how it is thresholded), a NumPy ``.npy``
        file holding a 2D array (non-zero = object), a GeoJSON file (a Polygon or
        MultiPolygon geometry, a Feature, or a FeatureCollection of them), a WKT file or an
        SVG drawing (the union of its filled shapes, in its user coordinates, y down:
        :mod:`medial_denoise.io.read_svg`; needs the ``svg`` extra).
    foreground : {'auto', 'white', 'black'}, optional
        For images: which pixels are object. ``'auto'`` (default) takes the colour held by
        most of the border pixels as the background.
    level : float or 'otsu', optional
        For images: the grey level from which a pixel is bright (default mid-grey); see
        :func:`~medial_denoise.io.read_image.read_image_mask`.
    errors : {'raise', 'keep'}, optional
        What a feature of a GeoJSON FeatureCollection or an OGR layer (GeoPackage,
        Shapefile, FlatGeobuf) that cannot be read does: ``'raise'``
        (default) raises its error; ``'keep'`` returns it in the shape's `error` (with
        ``data=None``) and reads the other features, so that each one succeeds or fails on
        its own. Errors about the whole file are raised either way.
    labels : bool, optional
        Read a label image (PNG, TIFF or ``.npy``): one input per distinct non-zero value
        ``N``, named ``STEM.label-N`` with ``{"label": N}`` as its properties
        (:mod:`~medial_denoise.io.read_labels`); `foreground` is then not used.
    layer : str, optional
        The layer of a GeoPackage (or other multi-layer file) to read; needed when it has
        several. Ignored for single-layer formats.
    id_field : str, optional
        Name each feature's outputs ``STEM.VALUE`` by this property instead of its id or
        index (:func:`.naming.name_by_field`).

    Returns
    -------
    list of InputShape
        One per feature of a ``FeatureCollection``, else a single one.

    Raises
    ------
    ReadError
        When the file is missing or unreadable, its format is unrecognised or disagrees
        with its extension, or its content is malformed or not polygonal (the message names
        the path, and the feature for GeoJSON).
    EmptyInputError
        When an image has no object pixel or only object pixels, an array is all zero, or a
        polygon is empty.
    InputError
        When `foreground`, `level` or `errors` is not one of the choices.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> d = pathlib.Path(tmp.name)
    >>> _ = (d / "square.wkt").write_text("POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))")
    >>> [(s.name, s.kind, s.reader, s.data.area) for s in read_inputs(d / "square.wkt")]
    [('square', 'geometry', 'wkt', 16.0)]
    >>> tmp.cleanup()
    """
    from .read_image import _check_foreground

    _check_foreground(foreground)
    if errors not in ERRORS:
        raise InputError(f"errors must be one of {', '.join(map(repr, ERRORS))}, got {errors!r}")
    path = pathlib.Path(os.fspath(path))
    kind = decide_kind(path, read_head(path))
    stem, source = path.stem, str(path)
    if labels:
        from .read_labels import label_shape, read_labels, split_labels

        lab, georef = read_labels(path, kind)  # a GeoTIFF's keep its georeferencing
        return [label_shape(path, kind, v, m, georef) for v, m in split_labels(lab)]
    if kind == "tiff" and is_geotiff(path):
        from .read_geotiff import read_geotiff

        _image_options_unused(path, foreground, level, "band 1 not 0 nor nodata is object")
        mask, georef = read_geotiff(path)
        mask.flags.writeable = False
        return [InputShape(stem, mask, "mask", {}, "geotiff", source, kind, georef=georef)]
    if kind in IMAGE_KINDS:
        mask = read_image_mask(path, foreground=foreground, level=level)
        return [_mask_shape(stem, mask, "image", source, kind)]
    if kind == "npy":
        _image_options_unused(path, foreground, level, "non-zero is object")
        return [_mask_shape(stem, read_npy_mask(path), "npy", source, kind)]
    if kind in OGR_KINDS:
        from .read_ogr import read_ogr

        features = read_ogr(path, layer=layer)
        if errors == "raise":
            raise_first_error(features)
        shapes = [
            InputShape(
                f"{stem}.{f.fid}",
                f.geometry,
                "geometry",
                f.properties,
                "ogr",
                source,
                kind,
                error=f.error,
                georef=f.georef,
            )
            for f in features
        ]
        return name_by_field(shapes, id_field, stem=stem, source=source)
    if kind == "svg":
        from .read_svg import read_svg

        geom = read_svg(path)
        return [InputShape(stem, geom, "geometry", {}, "svg", source, kind)]
    if kind == "wkt":
        geom, srid = read_ewkt(path)
        return [InputShape(stem, geom, "geometry", {}, "wkt", source, kind, srid_crs(srid))]
    items = read_geojson_items(path)
    if errors == "raise":
        raise_first_error(items)
    shapes = [
        InputShape(
            stem if item.suffix is None else f"{stem}.{item.suffix}",
            item.geometry,
            "geometry",
            item.properties,
            "geojson",
            source,
            kind,
            item.crs,
            item.error,
        )
        for item in items
    ]
    return name_by_field(shapes, id_field, stem=stem, source=source)


def _image_options_unused(path, foreground, level, rule):
    """Warn that `foreground` and `level`, which only images use, were given for `path`."""
    given = [f"foreground={foreground!r}"] if foreground != "auto" else []
    given += [f"level={level!r}"] if level is not None else []
    if given:
        warnings.warn(
            f"{path}: {' and '.join(given)} not used (images only; here {rule})",
            UserWarning,
            stacklevel=3,
        )


def _mask_shape(stem, mask, reader, source, kind):
    mask.flags.writeable = False
    return InputShape(stem, mask, "mask", {}, reader, source, kind)
