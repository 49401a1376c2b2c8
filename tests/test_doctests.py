"""Run the docstring examples of every module of the package and of the benchmark support."""

import doctest
import importlib
import inspect
import pkgutil

import pytest

import medial_bench
import medial_denoise

MODULES = sorted(
    m.name
    for package in (medial_denoise, medial_bench)
    for m in pkgutil.walk_packages(package.__path__, package.__name__ + ".")
)


#: Modules whose examples need optional packages (skipped without them): the ``geo`` extra's,
#: pandas (``table``), svgelements (``svg``) and skan (benchmarks).
EXAMPLE_EXTRAS = {
    "medial_bench.baselines": ("skan",),
    "medial_denoise.branch_table": ("pandas",),
    "medial_denoise.geo.crs": ("pyproj",),
    "medial_denoise.geo.frame": ("geopandas",),
    "medial_denoise.geo.localize": ("pyproj", "rasterio"),
    "medial_denoise.io.georef": ("pyproj",),
    "medial_denoise.io.read_geotiff": ("rasterio",),
    "medial_denoise.io.read_ogr": ("pyproj", "geopandas", "pyogrio"),
    "medial_denoise.io.read_svg": ("svgelements",),
    "medial_denoise.io.tables": ("pyproj",),
    "medial_denoise.io.write_tables": ("geopandas", "pyogrio"),
}


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    for extra in EXAMPLE_EXTRAS.get(name, ()):
        pytest.importorskip(extra)
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_the_main_modules_have_examples():
    for name in ("medial_denoise", "medial_denoise.denoise", "medial_denoise.boundary"):
        module = importlib.import_module(name)
        assert doctest.testmod(module).attempted > 0, name


#: The modules whose ``__all__`` is the user-facing API: the package and the modules the
#: README documents for use from Python (io, geo, geo.localize, batch, plotting, samples,
#: synthetic, skeleton, branch_table, auto_threshold, io.raster).
USER_FACING = (
    "medial_denoise",
    "medial_denoise.auto_threshold",
    "medial_denoise.batch",
    "medial_denoise.branch_table",
    "medial_denoise.geo",
    "medial_denoise.geo.localize",
    "medial_denoise.io",
    "medial_denoise.io.raster",
    "medial_denoise.plotting",
    "medial_denoise.samples",
    "medial_denoise.skeleton",
    "medial_denoise.synthetic",
)

#: Not needing examples: ``cli`` (its interface is the command line: ``--help``, the README
#: and tests/test_cli*.py) and ``viewer`` (a web page started by ``medial-denoise view``,
#: tests/test_viewer*.py). Every other public module's ``__all__`` is held to the same rule,
#: so that a name made public later comes with an example.
EXEMPT_PACKAGES = ("medial_denoise.cli", "medial_denoise.viewer")
PUBLIC = ["medial_denoise"] + [
    name
    for name in MODULES
    if name.startswith("medial_denoise.")
    and not any(part.startswith("_") for part in name.split("."))
    and not any(name == p or name.startswith(p + ".") for p in EXEMPT_PACKAGES)
]


def _exported(module_name):
    """The functions and classes of a module's ``__all__`` (not its constants): name, object."""
    module = importlib.import_module(module_name)
    return [(name, obj) for name in module.__all__ if callable(obj := getattr(module, name))]


def _is_exception(obj):
    return inspect.isclass(obj) and issubclass(obj, BaseException)


def _examples(obj):
    """The names of the doctests of `obj`'s own module that belong to `obj` and have examples."""
    module = importlib.import_module(obj.__module__)
    prefix = f"{obj.__module__}.{obj.__qualname__}"
    return [
        t.name
        for t in doctest.DocTestFinder().find(module)
        if t.examples and (t.name == prefix or t.name.startswith(prefix + "."))
    ]


@pytest.mark.parametrize("module_name", USER_FACING)
def test_the_user_facing_modules_are_public_and_checked(module_name):
    assert module_name in PUBLIC
    assert importlib.import_module(module_name).__all__


@pytest.mark.parametrize("module_name", PUBLIC)
def test_public_names_have_examples_that_run(module_name):
    # An Examples section with a doctest on the object itself (not only on a method), found
    # in the module where the object is defined, which test_docstring_examples_run runs.
    missing = []
    for name, obj in _exported(module_name):
        if _is_exception(obj):
            continue
        doc = inspect.getdoc(obj) or ""
        own = f"{obj.__module__}.{obj.__qualname__}"
        if "Examples\n--------" not in doc or own not in _examples(obj):
            missing.append(name)
        elif obj.__module__ not in MODULES and obj.__module__ != "medial_denoise":
            missing.append(f"{name} (its module {obj.__module__} is not run)")
    assert not missing, f"{module_name}: no Examples section that runs: {', '.join(missing)}"


@pytest.mark.parametrize("module_name", PUBLIC)
def test_public_exceptions_say_when_they_are_raised(module_name):
    bare = [
        name
        for name, obj in _exported(module_name)
        if _is_exception(obj) and not (obj.__doc__ or "").strip()
    ]
    assert not bare, f"{module_name}: exceptions without a docstring: {', '.join(bare)}"
