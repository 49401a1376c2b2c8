"""Per-input outputs of the command line: the formats that gather every feature of an input.

For a vector input of features (a FeatureCollection, a GeoPackage layer..., even of one), the
formats ``geojson`` and ``gpkg`` are written once per input (``STEM.centerlines.geojson``
and ``STEM.shapes.geojson``; ``STEM.gpkg``) with every feature that succeeded, after its
features are done; with ``--split`` they are written per feature (``STEM.ID.axis.geojson``,
``STEM.ID.gpkg``) like the other formats. An input read as one shape (a bare GeoJSON
geometry, a WKT, an SVG, an image) writes them per shape.
See :mod:`medial_denoise.io.write_tables`.
"""

from __future__ import annotations

import pathlib

__all__ = ["COLLECTED", "VECTOR_READERS", "InputCollector", "check_geo_formats"]

#: The formats that are gathered per input unless ``--split`` is given.
COLLECTED = ("geojson", "gpkg")
#: The readers whose features are gathered (label images keep one file per label).
VECTOR_READERS = ("geojson", "ogr")


def check_geo_formats(formats):
    """Raise MissingDependencyError now if `formats` holds ``gpkg`` and the extra is absent."""
    if "gpkg" in formats:
        from ..geo._deps import require

        require("geopandas", "the gpkg format")
        require("pyogrio", "the gpkg format")


class InputCollector:
    """Gather the results of one input's shapes for its per-input files.

    Parameters
    ----------
    path : str
        The input file.
    shapes : list of InputShape
        Its shapes, as read.
    formats : tuple of str
        The formats asked for.
    split : bool
        Write every format per shape (``--split``).
    """

    def __init__(self, path, shapes, formats, *, split):
        stem = pathlib.Path(path).stem
        multi = any(s.reader in VECTOR_READERS and s.name != stem for s in shapes)
        self.path = path
        self.stem = stem
        self.gathered = () if split or not multi else tuple(f for f in formats if f in COLLECTED)
        self.shape_formats = tuple(f for f in formats if f not in self.gathered)
        self.pairs = []

    def add(self, shape, result):
        """Keep `shape`'s result (called once the shape's own files are written)."""
        if self.gathered:
            self.pairs.append((shape, result))

    def write(self, out_dir, used):
        """Write the per-input files; return their paths ([] when nothing to write).

        `used` is the set of output names taken so far (a repeated stem gets ``-2``...).
        """
        from ..io.write_tables import write_input_tables
        from ._process import unique_name

        if not self.gathered or not self.pairs:
            return []
        name = unique_name(self.stem, used)
        return write_input_tables(
            self.pairs, name, out_dir, formats=self.gathered, source=self.path
        )
