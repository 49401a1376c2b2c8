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
