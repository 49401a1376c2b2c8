"""Run the docstring examples of every module of the package and of the benchmark support."""

import doctest
import importlib
import pkgutil

import pytest

import medial_bench
import medial_denoise

MODULES = sorted(
    m.name
    for package in (medial_denoise, medial_bench)
    for m in pkgutil.walk_packages(package.__path__, package.__name__ + ".")
)


#: Modules whose examples need the ``geo`` extra (skipped without it).
GEO_EXAMPLES = {
    "medial_denoise.geo.crs": "pyproj",
    "medial_denoise.geo.frame": "geopandas",
    "medial_denoise.geo.localize": "pyproj",
    "medial_denoise.io.read_ogr": "pyproj",
    "medial_denoise.io.georef": "pyproj",
}


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    if name in GEO_EXAMPLES:
        pytest.importorskip(GEO_EXAMPLES[name])
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_the_main_modules_have_examples():
    for name in ("medial_denoise", "medial_denoise.denoise", "medial_denoise.boundary"):
        module = importlib.import_module(name)
        assert doctest.testmod(module).attempted > 0, name
