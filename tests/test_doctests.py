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


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_the_main_modules_have_examples():
    for name in ("medial_denoise", "medial_denoise.denoise", "medial_denoise.boundary"):
        module = importlib.import_module(name)
        assert doctest.testmod(module).attempted > 0, name
