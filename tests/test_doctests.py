"""Run the docstring examples of every module of the installed package."""

import doctest
import importlib
import pkgutil

import pytest

import medial_denoise

MODULES = sorted(m.name for m in pkgutil.walk_packages(medial_denoise.__path__, "medial_denoise."))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_the_main_modules_have_examples():
    for name in ("medial_denoise", "medial_denoise.denoise", "medial_denoise.boundary"):
        module = importlib.import_module(name)
        assert doctest.testmod(module).attempted > 0, name
