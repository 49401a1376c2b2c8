"""Shared fixtures: paths to the real shape data beside the repository."""

import pytest

from medial_bench.data import LAKES, MPEG7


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
