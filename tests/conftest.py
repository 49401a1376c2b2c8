"""Shared fixtures: paths to the real shape data beside the repository."""

from pathlib import Path

import numpy as np
import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
MPEG7 = SHARED_DATA / "mpeg7"
LAKES = SHARED_DATA / "gis" / "ne_50m_lakes.geojson"


def load_gif(path):
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("L")) > 127


def hole_points(shape):
    """One point inside each hole of a mask or polygon input, found without the package.

    The holes of a mask are its background components that do not touch the border (edge
    connectivity); a point is ``(x, y) = (col, row)`` of one pixel of each.
    """
    import shapely
    from scipy import ndimage

    if isinstance(shape, np.ndarray):
        labels, n = ndimage.label(ndimage.binary_fill_holes(shape) & ~shape)
        firsts = [np.argwhere(labels == k)[0] for k in range(1, n + 1)]
        return [shapely.Point(col, row) for row, col in firsts]
    rings = [r for p in shapely.get_parts(shape) for r in p.interiors]
    return [shapely.Polygon(r).representative_point() for r in rings]


@pytest.fixture(scope="session")
def mpeg7_dir():
    if not MPEG7.is_dir():
        pytest.skip(f"MPEG-7 data not found at {MPEG7}")
    return MPEG7


@pytest.fixture(scope="session")
def lakes_path():
    if not LAKES.is_file():
        pytest.skip(f"lakes GeoJSON not found at {LAKES}")
    return LAKES
