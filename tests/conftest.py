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


@pytest.fixture(scope="module")
def browser():
    """One chromium per test module, for the modules that import ``_browser`` (or a skip)."""
    from _browser import CHROMIUM, sync_api

    with sync_api.sync_playwright() as pw:
        try:
            chromium = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        except Exception as exc:  # a broken browser install: skip, do not fail CI
            pytest.skip(f"cannot start {CHROMIUM}: {str(exc).splitlines()[0]}")
        yield chromium
        chromium.close()
