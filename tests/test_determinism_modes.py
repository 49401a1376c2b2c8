"""The same input and options give the same bytes, whatever way the job is run.

One input of each kind (a PNG mask with a hole and a speck, a ``.npy`` mask, a lon/lat GeoJSON
FeatureCollection with a holed feature, a GeoPackage layer in UTM, an SVG, an EWKT file, a UTM
and a lon/lat GeoTIFF) is written ``-f all`` by ``denoise --split``, the reference, and then
by every other way of running the same job: ``batch`` on each executor (a threaded Dask
worker too), the Python API, a rerun into the same folder from another directory, the inputs
in reverse order, and a fresh interpreter under other ``PYTHONHASHSEED``,
``OMP_NUM_THREADS``, ``TZ``, ``LC_ALL`` and a ``matplotlibrc``. Every file must be the
reference's, byte for byte. A label PNG is run with ``--labels``. The one member meant to
differ, ``source`` (the input path as given, README "Output files"), is checked to be the
only difference a relative path makes; two inputs of one stem are named in the order given.
"""

import inspect
import json
import os
import pathlib
import shutil
import subprocess
import sys
import threading

import numpy as np
import pytest
import shapely
from click.testing import CliRunner
from PIL import Image

import medial_denoise as md
from medial_denoise.cli import main
from medial_denoise.io import InputShape, read_inputs, write_outputs

gpd = pytest.importorskip("geopandas")
pytest.importorskip("pyogrio")
rasterio = pytest.importorskip("rasterio")
pytest.importorskip("pyproj")
pytest.importorskip("svgelements")

from rasterio.transform import Affine  # noqa: E402

from medial_denoise.geo.localize import localize  # noqa: E402
from test_cli_geotiff_lonlat import write_geotiff  # noqa: E402

#: The inputs of the main matrix: distinct stems, so that no output name depends on order.
NAMES = (
    "speck.png",
    "blob.npy",
    "lakes.geojson",
    "fields.gpkg",
    "drawing.svg",
    "strip.wkt",
    "utm.tif",
    "lonlat.tif",
)

#: The JSON outputs that hold the input's path (``source``).
WITH_SOURCE = (".axis.json", ".axis.geojson", ".centerlines.geojson", ".shapes.geojson")


def _runner():
    if "mix_stderr" in inspect.signature(CliRunner).parameters:  # click < 8.2
        return CliRunner(mix_stderr=False)
    return CliRunner()


def cli(*args):
    """Run the command line in this process; it must succeed without a warning."""
    res = _runner().invoke(main, [str(a) for a in args])
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        raise res.exception
    assert res.exit_code == 0, res.stderr
    assert res.stderr == "", res.stderr
    return res


def files_of(folder, *, skip=("manifest.csv",)):
    """Every file below `folder` (by relative path) and its bytes."""
    folder = pathlib.Path(folder)
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name not in skip
    }


def assert_same_files(got, want):
    assert sorted(got) == sorted(want)
    differ = sorted(name for name in want if got[name] != want[name])
    assert differ == [], f"{len(differ)} of {len(want)} files differ"


def _ring(cx, cy, w, h):
    return [
        [cx - w, cy - h],
        [cx + w, cy - h],
        [cx + w, cy + h],
        [cx - w, cy + h],
        [cx - w, cy - h],
    ]


#: Three lon/lat features: one with a hole, one plain, one MultiPolygon.
FEATURES = [
    {
        "type": "Feature",
        "id": "holed",
        "properties": {"name": "Lac d'Été", "n": 1},
        "geometry": {
            "type": "Polygon",
            "coordinates": [_ring(10.0, 50.0, 0.02, 0.01), _ring(10.0, 50.0, 0.005, 0.003)[::-1]],
        },
    },
    {
        "type": "Feature",
        "id": "plain",
        "properties": {"name": "plain", "n": 2},
        "geometry": {"type": "Polygon", "coordinates": [_ring(10.1, 50.0, 0.01, 0.02)]},
    },
    {
        "type": "Feature",
        "id": "pair",
        "properties": {"name": "pair", "n": 3},
        "geometry": {
            "type": "MultiPolygon",
            "coordinates": [[_ring(10.2, 50.0, 0.01, 0.01)], [_ring(10.25, 50.0, 0.005, 0.01)]],
        },
    },
]


def write_geojson(path, features):
    doc = {"type": "FeatureCollection", "features": features}
    path.write_text(json.dumps(doc, ensure_ascii=False), encoding="utf-8")


def mask_with_hole_and_speck():
    m = np.zeros((60, 70), np.uint8)
    m[8:50, 10:60] = 255
    m[20:30, 25:38] = 0  # a hole
    m[28:30, 60:64] = 255  # a spur of noise
    m[52:54, 62:64] = 255  # a speck
    return m


def label_image():
    lab = np.zeros((50, 60), np.uint8)
    lab[5:25, 5:30] = 1
    lab[5:25, 30:55] = 2  # touches label 1
    lab[30:45, 10:50] = 3
    return lab


def make_inputs(folder):
    """Write one input of each kind into `folder`; return it."""
    folder.mkdir(parents=True, exist_ok=True)
    m = mask_with_hole_and_speck()
    Image.fromarray(m).save(folder / "speck.png")
    np.save(folder / "blob.npy", m[::-1].T > 0)
    Image.fromarray(label_image()).save(folder / "labels.png")
    write_geojson(folder / "lakes.geojson", FEATURES)
    holed = shapely.box(500000, 5500000, 502000, 5500400).difference(
        shapely.box(500800, 5500100, 501000, 5500300)
    )
    fields = gpd.GeoDataFrame({"name": ["holed"], "v": [1.5]}, geometry=[holed], crs="EPSG:32633")
    fields.to_file(folder / "fields.gpkg", layer="fields", driver="GPKG", engine="pyogrio")
    (folder / "drawing.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 80">'
        '<path d="M10 10 H90 V70 H10 Z M30 30 H50 V50 H30 Z" fill-rule="evenodd"/>'
        '<circle cx="80" cy="20" r="6"/></svg>'
    )
    (folder / "strip.wkt").write_text(
        "SRID=32633;POLYGON ((0 0, 100 0, 100 12, 60 12, 60 30, 40 30, 40 12, 0 12, 0 0))"
    )
    t = np.zeros((40, 50), np.uint8)
    t[5:35, 5:45] = 1
    t[15:22, 15:25] = 0
    t[20:22, 45:48] = 1
    write_geotiff(folder / "utm.tif", t, Affine(10.0, 0, 500000, 0, -10.0, 5500000), "EPSG:32633")
    write_geotiff(folder / "lonlat.tif", t, Affine(0.0005, 0, 10.0, 0, -0.0005, 60.0))
    return folder


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    return make_inputs(tmp_path_factory.mktemp("det") / "in")


def paths(inputs, names=NAMES):
    return [str(inputs / n) for n in names]


@pytest.fixture(scope="module")
def reference(inputs):
    """``denoise --split -f all`` of every input, by absolute path: what each mode must write."""
    out = inputs.parent / "reference"
    cli("denoise", *paths(inputs), "-f", "all", "--split", "-o", out)
    got = files_of(out)
    # 1 + 1 + 3 features + 1 + 1 + 1 + 1 + 1 shapes, 8 formats each
    assert len(got) == 10 * 8
    return got


@pytest.fixture(scope="module")
def dask_scheduler():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,  # two tasks at once in one process: what threads share
        processes=False,  # in this process (inproc://), no port opened
        dashboard_address=None,
    ) as cluster:
        yield cluster.scheduler_address


def _rewrite(inputs, out, reference):
    # into a folder that already holds the files, from another working directory, the
    # output folder given relative to it
    shutil.copytree(reference, out)
    here = os.getcwd()
    os.chdir(out.parent)
    try:
        cli("denoise", *paths(inputs), "-f", "all", "--split", "-o", out.name)
    finally:
        os.chdir(here)


def _batch_rerun(inputs, out, reference):
    cli("batch", *paths(inputs), "-f", "all", "-j", "1", "-o", out)
    assert_same_files(files_of(out), files_of(reference))
    cli("batch", *paths(inputs), "-f", "all", "-j", "1", "-o", out, "--force")


def _python_api(inputs, out, reference):
    for path in paths(inputs):  # as README "Python API" shows
        for shape in read_inputs(path):
            shape = localize(shape)
            write_outputs(md.denoise(shape.data, threshold=0.005), shape, out, formats="all")


MODES = {
    "denoise again into the same folder, from another directory": _rewrite,
    "batch -j 1, then again with --force": _batch_rerun,
    "batch -j 2, inputs reversed": lambda inputs, out, reference: cli(
        "batch", *paths(inputs)[::-1], "-f", "all", "-j", "2", "-o", out
    ),
    "python api": _python_api,
}


@pytest.mark.parametrize("mode", sorted(MODES))
def test_every_way_of_running_writes_the_same_bytes(inputs, reference, tmp_path, mode):
    out = tmp_path / "out"
    MODES[mode](inputs, out, inputs.parent / "reference")
    assert_same_files(files_of(out), reference)


def test_batch_on_a_threaded_dask_worker_writes_the_same_bytes(
    inputs, reference, tmp_path, dask_scheduler
):
    # Two tasks at once in one process: a GeoPackage written beside another got the clock's
    # time stamp, when one thread restored GDAL's OGR_CURRENT_DATE under the other.
    out = tmp_path / "dask"
    cli("batch", *paths(inputs), "-f", "all", "--scheduler", dask_scheduler, "-o", out)
    assert_same_files(files_of(out), reference)


MATPLOTLIBRC = "font.size: 17\nlines.linewidth: 4\nfigure.facecolor: yellow\nsavefig.dpi: 50\n"

#: Environments of a fresh interpreter (what cannot change inside one).
ENVIRONMENTS = {
    "hash seed 0, one thread, C locale": {
        "PYTHONHASHSEED": "0",
        "OMP_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
        "LC_ALL": "C",
        "TZ": "Pacific/Kiritimati",
    },
    "hash seed 4242, C.UTF-8, a matplotlibrc": {
        "PYTHONHASHSEED": "4242",
        "LC_ALL": "C.UTF-8",
        "TZ": "America/St_Johns",
        "MATPLOTLIBRC": "matplotlibrc",
    },
}


@pytest.mark.parametrize("env", sorted(ENVIRONMENTS))
def test_a_fresh_interpreter_in_another_environment_writes_the_same_bytes(
    inputs, reference, tmp_path, env
):
    (tmp_path / "matplotlibrc").write_text(MATPLOTLIBRC)
    changes = {
        k: str(tmp_path / v) if k == "MATPLOTLIBRC" else v for k, v in ENVIRONMENTS[env].items()
    }
    environ = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "LANG")}
    run = subprocess.run(
        [sys.executable, "-m", "medial_denoise.cli", "denoise", *paths(inputs), "-f", "all",
         "--split", "-o", "out"],
        cwd=tmp_path, env={**environ, **changes}, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""
    assert_same_files(files_of(tmp_path / "out"), reference)


def _without_source(name, data):
    """`data` of output `name`, its ``source`` member taken out (and returned)."""
    if not name.endswith(WITH_SOURCE):
        return data, None
    doc = json.loads(data)
    return doc, doc.pop("source")


@pytest.mark.parametrize("split", [False, True])
def test_a_relative_path_changes_the_source_member_only(inputs, tmp_path, split):
    # README: `source` is the input path as given; nothing else depends on how it is named.
    names = ["speck.png", "lakes.geojson"]
    flags = ["--split"] if split else []
    want = {}
    for name in names:
        cli("denoise", inputs / name, "-f", "all", *flags, "-o", tmp_path / "abs" / name)
        want.update(files_of(tmp_path / "abs" / name))
    here = os.getcwd()
    os.chdir(inputs.parent)
    try:
        cli("denoise", *[f"in/{n}" for n in names], "-f", "all", *flags, "-o", tmp_path / "rel")
    finally:
        os.chdir(here)
    got = files_of(tmp_path / "rel")
    assert sorted(got) == sorted(want)
    sources = set()
    for name, data in want.items():
        theirs, source = _without_source(name, data)
        ours, rel = _without_source(name, got[name])
        assert ours == theirs, name
        if source is not None:
            assert os.path.isabs(source) and source == str(inputs.parent / rel)
            sources.add(rel)
    assert sources == {f"in/{n}" for n in names}


def _run_in(folder, *args):
    here = os.getcwd()
    os.chdir(folder)
    try:
        cli(*args)
    finally:
        os.chdir(here)
    return files_of(folder / "out")


def test_each_feature_alone_gives_its_files_of_the_collection(tmp_path):
    # README: each feature of a FeatureCollection is processed on its own. With the same
    # file name and the same relative path, its own files are the collection's.
    flags = ["--split"]
    (tmp_path / "all").mkdir()
    write_geojson(tmp_path / "all" / "lakes.geojson", FEATURES)
    together = _run_in(
        tmp_path / "all", "denoise", "lakes.geojson", "-f", "all", *flags, "-o", "out"
    )
    for feature in FEATURES:
        folder = tmp_path / feature["id"]
        folder.mkdir()
        write_geojson(folder / "lakes.geojson", [feature])
        alone = _run_in(folder, "denoise", "lakes.geojson", "-f", "all", *flags, "-o", "out")
        own = {n for n in alone if n.startswith(f"lakes.{feature['id']}.")}
        assert len(own) == 8
        assert {n: alone[n] for n in own} == {n: together[n] for n in own}


def test_each_label_alone_gives_the_files_of_the_label_image(tmp_path):
    # README: each label is one input, denoised on its own (its grid is the image's).
    lab = label_image()
    (tmp_path / "all").mkdir()
    Image.fromarray(lab).save(tmp_path / "all" / "labels.png")
    args = ("denoise", "labels.png", "--labels", "-f", "all", "-o", "out")
    together = _run_in(tmp_path / "all", *args)
    assert len(together) == 3 * 8
    for value in (1, 2, 3):
        folder = tmp_path / f"only-{value}"
        folder.mkdir()
        Image.fromarray(np.where(lab == value, lab, 0)).save(folder / "labels.png")
        alone = _run_in(folder, *args)
        assert sorted(alone) == sorted(
            n for n in together if n.startswith(f"labels.label-{value}.")
        )
        assert alone == {n: together[n] for n in alone}


def test_labels_on_every_executor_write_the_same_bytes(inputs, tmp_path):
    sources = [inputs / "labels.png", inputs / "blob.npy"]
    cli("denoise", *sources, "--labels", "-f", "all", "-o", tmp_path / "ref")
    want = files_of(tmp_path / "ref")
    assert len(want) == 4 * 8
    cli("batch", *sources[::-1], "--labels", "-f", "all", "-j", "1", "-o", tmp_path / "batch")
    assert_same_files(files_of(tmp_path / "batch"), want)


def test_two_inputs_of_one_stem_are_named_in_the_order_given(tmp_path):
    # The one difference order makes (README "Command line"): the second is STEM-2.
    m = mask_with_hole_and_speck()
    Image.fromarray(m).save(tmp_path / "a.png")
    np.save(tmp_path / "a.npy", m[:, ::-1] > 0)
    res = [_runner().invoke(main, ["denoise", str(tmp_path / x), str(tmp_path / y), "-f", "mask",
                                   "-o", str(tmp_path / f"out-{x}")])
           for x, y in [("a.png", "a.npy"), ("a.npy", "a.png")]]  # fmt: skip
    assert [r.exit_code for r in res] == [0, 0]
    first, second = files_of(tmp_path / "out-a.png"), files_of(tmp_path / "out-a.npy")
    assert sorted(first) == sorted(second) == ["a-2.mask.png", "a.mask.png"]
    assert first["a.mask.png"] == second["a-2.mask.png"] != first["a-2.mask.png"]
    assert first["a-2.mask.png"] == second["a.mask.png"]


def _strip_tables():
    from medial_denoise.io.tables import input_tables

    utm = {"type": "name", "properties": {"name": "EPSG:32633"}}
    shape = InputShape("strip", shapely.box(0, 0, 100, 10), "geometry", reader="wkt", crs=utm)
    return input_tables([(shape, md.denoise(shape.data))])


def test_two_geopackages_written_at_once_get_the_same_bytes(monkeypatch):
    # GDAL's OGR_CURRENT_DATE is process-wide. Thread A sets it and is held before its second
    # layer; thread B sets it too (remembering A's value) and is held before its second layer
    # until A has finished, restoring the option to unset: B's second layer got the clock's
    # time stamp. With one GeoPackage at a time, A waits 1 s for B in vain and goes on.
    from medial_denoise.io.write_tables import gpkg_bytes

    tables = _strip_tables()
    want = gpkg_bytes(tables)
    a_holds, b_holds, a_done = threading.Event(), threading.Event(), threading.Event()
    to_file = gpd.GeoDataFrame.to_file

    def held_to_file(self, *args, **kwargs):
        if kwargs.get("layer") == "shapes":
            if threading.current_thread().name == "A":
                a_holds.set()
                b_holds.wait(1.0)
            else:
                b_holds.set()
                a_done.wait(1.0)
        return to_file(self, *args, **kwargs)

    monkeypatch.setattr(gpd.GeoDataFrame, "to_file", held_to_file)
    got = {}

    def write(name):
        got[name] = gpkg_bytes(tables)
        if name == "A":
            a_done.set()

    a = threading.Thread(target=write, args=("A",), name="A")
    a.start()
    assert a_holds.wait(30)
    b = threading.Thread(target=write, args=("B",), name="B")
    b.start()
    a.join(30)
    b.join(30)
    assert got == {"A": want, "B": want}


@pytest.mark.parametrize(
    "style",
    [
        {"font.size": 17},
        {"hatch.linewidth": 4, "axes.linewidth": 3},
        {"figure.facecolor": "yellow", "axes.facecolor": "0.2"},
        {"axes.titlesize": "small", "axes.edgecolor": "red"},
    ],
    ids=lambda style: ",".join(style),
)
def test_the_figure_does_not_take_the_session_matplotlib_style(tmp_path, style):
    # A notebook's rcParams (or a matplotlibrc) changed the bytes of STEM.figure.png.
    import matplotlib

    from medial_denoise.plotting import plot_figure

    shape = InputShape("speck", mask_with_hole_and_speck() > 0, "mask")
    res = md.denoise(shape.data)
    (plain,) = write_outputs(res, shape, tmp_path / "plain", formats="figure")
    plot_figure(res, original=shape.data, path=tmp_path / "plain.png")
    with matplotlib.rc_context(style):
        (styled,) = write_outputs(res, shape, tmp_path / "styled", formats="figure")
        plot_figure(res, original=shape.data, path=tmp_path / "styled.png")
    # the style is in effect where it is meant to be: plot_figure draws with it
    assert (tmp_path / "styled.png").read_bytes() != (tmp_path / "plain.png").read_bytes()
    assert styled.read_bytes() == plain.read_bytes()
