"""Read shapes from files and write the outputs of :func:`medial_denoise.denoise`.

Readers (:func:`read_inputs`) take PNG, GIF, TIFF, BMP and JPEG images, NumPy ``.npy``
arrays, GeoJSON, WKT and SVG (:func:`read_svg`, the union of a drawing's filled shapes);
writers (:func:`write_outputs`) produce ``STEM.mask.png``,
``STEM.axis.json``, ``STEM.axis.geojson``, ``STEM.svg`` and ``STEM.figure.png``. The
submodules document the formats: :mod:`.read_image` (thresholding and the foreground rule),
:mod:`.read_vector`, :mod:`.axis_json` (the axis schema), :mod:`.axis_geojson`,
:mod:`.raster` (the raster transform), :mod:`.svg` and :mod:`.outputs`.
"""

from .axis_geojson import AXIS_GEOJSON_SCHEMA, axis_to_geojson, geometry_to_geojson
from .axis_json import AXIS_SCHEMA, axis_to_json
from .inputs import InputShape, read_inputs
from .outputs import DEFAULT_FORMATS, FORMATS, SUFFIXES, check_formats, output_paths, write_outputs
from .raster import mask_png_bytes, raster_grid, rasterize_geometry, write_mask_png
from .read_axis import SavedAxis, read_axis_json
from .read_image import FOREGROUNDS, read_image_mask, read_npy_mask, threshold_image
from .read_svg import read_svg
from .read_vector import geometry_from_geojson, read_ewkt, read_geojson, read_wkt
from .svg import axis_to_svg, write_svg

__all__ = [
    "AXIS_GEOJSON_SCHEMA",
    "AXIS_SCHEMA",
    "FOREGROUNDS",
    "DEFAULT_FORMATS",
    "FORMATS",
    "InputShape",
    "SavedAxis",
    "SUFFIXES",
    "axis_to_geojson",
    "axis_to_json",
    "axis_to_svg",
    "check_formats",
    "geometry_from_geojson",
    "geometry_to_geojson",
    "mask_png_bytes",
    "output_paths",
    "raster_grid",
    "rasterize_geometry",
    "read_ewkt",
    "read_geojson",
    "read_image_mask",
    "read_axis_json",
    "read_inputs",
    "read_npy_mask",
    "read_svg",
    "read_wkt",
    "threshold_image",
    "write_mask_png",
    "write_outputs",
    "write_svg",
]
