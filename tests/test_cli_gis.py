"""The command line on real-world GIS quirks, and its one-line messages and signals."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from medial_denoise.cli import denoise as denoise_module
from test_cli import files, invoke, save_png, spur_mask

CRS = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::3857"}}


def square(x0=0, size=10):
    return {
        "type": "Polygon",
        "coordinates": [[[x0, 0], [x0 + size, 0], [x0 + size, size], [x0, size], [x0, 0]]],
    }


def collection(tmp_path, geometries, **extra):
    features = [
        {"type": "Feature", "id": f"f{i}", "properties": {"i": i}, "geometry": g}
        for i, g in enumerate(geometries)
    ]
    path = tmp_path / "in.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", **extra, "features": features}))
    return path


def stderr_lines(result):
    return [line for line in result.stderr.splitlines() if line]


# --- per-feature isolation ---------------------------------------------------------------

BAD_GEOMETRIES = {
    "null": None,
    "nan": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], ["NaN", 1], [0, 0]]]},
    "line": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]},
    "two-points": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 0], [1, 0]]]},
}


@pytest.mark.parametrize("bad", sorted(BAD_GEOMETRIES))
def test_one_bad_feature_does_not_stop_the_others(tmp_path, bad):
    geoms = [square(20 * k) for k in range(5)]
    geoms.insert(2, BAD_GEOMETRIES[bad])
    path = collection(tmp_path, geoms)
    if bad == "nan":  # JSON has no NaN literal; Python's json writes and reads one
        path.write_text(path.read_text().replace('"NaN"', "NaN"))
    out = tmp_path / "out"
    result = invoke("denoise", path, "-o", out, "-f", "axis")
    assert result.exit_code == 1
    errors = [line for line in stderr_lines(result) if "error:" in line]
    assert len(errors) == 1
    assert "feature 2 (id 'f2')" in errors[0] or "[in.f2]" in errors[0]
    assert files(out) == [f"in.f{k}.axis.json" for k in (0, 1, 3, 4, 5)]


@pytest.mark.parametrize("bad", sorted(BAD_GEOMETRIES))
@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_a_bad_feature_is_named_by_its_id_field(tmp_path, bad, command):
    """Its properties were dropped with its geometry: `--id-field name` then warned that the
    name was missing and reported it by its index."""
    path = tmp_path / "lakes.geojson"
    features = [
        {"type": "Feature", "properties": {"name": "Good Lake"}, "geometry": square()},
        {"type": "Feature", "properties": {"name": "Bad Lake"}, "geometry": BAD_GEOMETRIES[bad]},
    ]
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    if bad == "nan":
        path.write_text(path.read_text().replace('"NaN"', "NaN"))
    out = tmp_path / "out"
    where = ["-o", out] if command == "denoise" else ["--out-dir", out]
    result = invoke(command, path, *where, "-f", "axis", "--id-field", "name", "--planar")
    assert result.exit_code == 1
    assert "missing or blank" not in result.stderr
    if command == "batch":
        rows = (out / "manifest.csv").read_text().splitlines()
        assert any(r.startswith(f"{path},Bad_Lake,") and ",failed," in r for r in rows), rows
    else:
        assert files(out) == ["lakes.Good_Lake.axis.json"]


# --- GeometryCollection, crs, sample cap --------------------------------------------------


def test_geometry_collection_feature_is_denoised_with_one_warning(tmp_path):
    gc = {
        "type": "GeometryCollection",
        "geometries": [square(), {"type": "LineString", "coordinates": [[20, 0], [30, 0]]}],
    }
    path = collection(tmp_path, [gc])
    result = invoke("denoise", path, "-o", tmp_path, "-f", "axis")
    assert result.exit_code == 0
    assert stderr_lines(result) == [
        f"medial-denoise: warning: {path}: feature 0 (id 'f0'): GeometryCollection: "
        "kept 1 polygon, dropped 1 LineString"
    ]


def test_legacy_crs_is_kept_in_both_json_outputs(tmp_path):
    path = collection(tmp_path, [square()], crs=CRS)
    result = invoke("denoise", path, "-o", tmp_path, "-f", "axis,geojson", "--split")
    assert result.exit_code == 0
    assert json.loads((tmp_path / "in.f0.axis.json").read_text())["crs"] == CRS
    assert json.loads((tmp_path / "in.f0.axis.geojson").read_text())["crs"] == CRS


def test_no_crs_member_without_a_crs(tmp_path):
    path = collection(tmp_path, [square()])
    invoke("denoise", path, "-o", tmp_path, "-f", "axis,geojson", "--split")
    assert "crs" not in json.loads((tmp_path / "in.f0.axis.json").read_text())
    assert "crs" not in json.loads((tmp_path / "in.f0.axis.geojson").read_text())


def test_max_samples_fails_one_input_in_one_line(tmp_path):
    wkt = tmp_path / "sq.wkt"
    wkt.write_text("POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0))")
    out = tmp_path / "out"
    args = ("denoise", wkt, "--spacing", "0.01", "-o", out, "-f", "axis")
    result = invoke(*args, "--max-samples", "3999")
    assert result.exit_code == 1
    assert stderr_lines(result) == [
        f"medial-denoise: error: {wkt}: geometry needs 4,000 boundary samples, more than "
        "max_samples=3,999; pass a larger spacing or raise the cap (--max-samples)"
    ]
    assert files(out) == []
    assert invoke(*args, "--max-samples", "4e3").exit_code == 0
    assert files(out) == ["sq.axis.json"]


@pytest.mark.parametrize("bad", ["0", "-3", "2.5", "lots"])
def test_bad_max_samples_is_a_usage_error(tmp_path, bad):
    result = invoke("denoise", tmp_path / "x.wkt", "--max-samples", bad)
    assert result.exit_code == 2 and "--max-samples" in result.stderr


# --- warnings as one line -----------------------------------------------------------------


def test_repair_warning_is_one_line_without_python_source(tmp_path):
    bowtie = {"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]]]}
    path = collection(tmp_path, [bowtie])
    result = invoke("denoise", path, "-o", tmp_path, "-f", "axis")
    assert result.exit_code == 0
    assert stderr_lines(result) == [
        f"medial-denoise: warning: {path}: invalid geometry (Self-intersection[5 5]) was "
        "repaired with shapely.make_valid"
    ]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_batch_reports_a_workers_warning_as_one_line(tmp_path, jobs):
    # Raised in the worker, the warning came out as Python prints it (file, line and the
    # source line of tasks.py), or, from a worker process or a Dask worker, not at all here.
    bowtie = {"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]]]}
    path = collection(tmp_path, [bowtie])
    out = tmp_path / "out"
    result = invoke("batch", path, "-o", out, "-f", "axis", "-j", jobs)
    assert result.exit_code == 0, result.stderr
    assert stderr_lines(result) == [
        f"medial-denoise: warning: {path} [{path.stem}.f0]: invalid geometry "
        "(Self-intersection[5 5]) was repaired with shapely.make_valid"
    ]
    quiet = invoke("batch", path, "-o", out, "-f", "axis", "-j", jobs, "--force", "-q")
    assert quiet.exit_code == 0 and stderr_lines(quiet) == []


def test_library_runtime_warning_becomes_one_line(tmp_path, monkeypatch):
    import warnings

    real = denoise_module.denoise_and_write

    def noisy(*args, **kwargs):
        warnings.warn("invalid value encountered in intersection", RuntimeWarning, stacklevel=1)
        return real(*args, **kwargs)

    monkeypatch.setattr(denoise_module, "denoise_and_write", noisy)
    png = save_png(tmp_path / "r.png", spur_mask())
    result = invoke("denoise", png, "-o", tmp_path, "-f", "axis")
    lines = stderr_lines(result)
    assert len(lines) == 1
    assert lines[0].startswith(f"medial-denoise: warning: {png}: invalid value encountered")
    assert "warnings.warn" not in result.stderr
    assert stderr_lines(invoke("denoise", png, "-o", tmp_path, "-f", "axis", "-q")) == []


@pytest.mark.parametrize("command", ["denoise", "batch"])  # batch did not warn
@pytest.mark.parametrize("threshold", ["1e12", "99%"])
def test_threshold_that_leaves_only_the_root_warns(tmp_path, threshold, command):
    wkt = tmp_path / "sq.wkt"
    wkt.write_text("POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0))")
    result = invoke(command, wkt, "-t", threshold, "-o", tmp_path / "out", "-f", "axis")
    assert result.exit_code == 0
    (line,) = stderr_lines(result)
    assert line.startswith(f"medial-denoise: warning: {wkt}: the object is reduced to its root")


def test_a_disc_at_the_default_threshold_does_not_warn(tmp_path):
    yy, xx = np.mgrid[:80, :80]
    disc = (yy - 40) ** 2 + (xx - 40) ** 2 < 30**2
    png = save_png(tmp_path / "disc.png", disc)
    result = invoke("denoise", png, "-o", tmp_path, "-f", "axis")
    assert result.exit_code == 0 and stderr_lines(result) == []


# --- -v / -q after the subcommand ---------------------------------------------------------


@pytest.mark.parametrize("where", ["before", "after"])
def test_quiet_and_verbose_after_the_subcommand(tmp_path, where):
    png = save_png(tmp_path / "r.png", spur_mask())
    args = ["denoise", png, "-o", tmp_path, "-f", "axis"]
    quiet = invoke("-q", *args) if where == "before" else invoke(*args, "-q")
    assert quiet.exit_code == 0 and quiet.stdout == "" and quiet.stderr == ""
    loud = invoke("-v", *args) if where == "before" else invoke(*args, "-v")
    assert "read by the image reader" in loud.stderr
    if where == "after":
        demo = invoke("demo", "-o", tmp_path / "demo", "-q")
        assert demo.exit_code == 0 and demo.stdout == ""


# --- greyscale images and --level ---------------------------------------------------------


def grey_image(path):
    a = np.zeros((60, 60), dtype=np.uint8)
    a[10:50, 10:50] = 180
    a[20:40, 20:40] = 90  # below mid-grey: a hole at the default level
    Image.fromarray(a).save(path)
    return path


def test_mid_grey_is_said_once_with_v(tmp_path):
    png = grey_image(tmp_path / "g.png")
    result = invoke("-v", "denoise", png, png, "-o", tmp_path, "-f", "axis")
    said = [line for line in stderr_lines(result) if "thresholded at mid-grey" in line]
    assert said == [
        f"medial-denoise: info: {png}: grey levels other than black and white thresholded at "
        "mid-grey (127.5 of 255); --level VALUE|otsu sets another threshold"
    ]
    assert "mid-grey" not in invoke("denoise", png, "-o", tmp_path, "-f", "axis").stderr


def test_binary_image_says_nothing_about_mid_grey(tmp_path):
    png = save_png(tmp_path / "r.png", spur_mask())
    assert "mid-grey" not in invoke("-v", "denoise", png, "-o", tmp_path, "-f", "axis").stderr


# Levels: 2000 pixels at 0, 400 at 90, 1200 at 180. Otsu's between-class variance is
# 0.556 * 0.444 * 157.5**2 = 6125 for a cut between 0 and 90 and 0.667 * 0.333 * 165**2 = 6050
# between 90 and 180, so Otsu keeps the 90s (the whole 40x40 square) where mid-grey does not.
@pytest.mark.parametrize(
    ("level", "pixels"), [("50", 1600), ("otsu", 1600), ("128", 1200), (None, 1200)]
)
def test_level_sets_the_grey_threshold(tmp_path, level, pixels):
    png = grey_image(tmp_path / "g.png")
    extra = () if level is None else ("--level", level)
    result = invoke("denoise", png, *extra, "-o", tmp_path, "-f", "mask")
    assert result.exit_code == 0
    with Image.open(tmp_path / "g.mask.png") as im:
        mask = np.asarray(im) > 0
    # the denoised mask of the 40x40 square (with its 20x20 hole above level 90)
    assert abs(int(mask.sum()) - pixels) < 0.05 * pixels


@pytest.mark.parametrize("bad", ["abc", "nan", ""])
def test_bad_level_is_a_usage_error(tmp_path, bad):
    png = grey_image(tmp_path / "g.png")
    result = invoke("denoise", png, "--level", bad)
    assert result.exit_code == 2 and "--level" in result.stderr


# --- Ctrl-C -------------------------------------------------------------------------------


def test_keyboard_interrupt_exits_130_and_counts_what_was_written(tmp_path, monkeypatch):
    pngs = [save_png(tmp_path / f"r{k}.png", spur_mask()) for k in range(3)]
    real = denoise_module.denoise_and_write
    calls = []

    def interrupt_on_second(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(denoise_module, "denoise_and_write", interrupt_on_second)
    out = tmp_path / "out"
    result = invoke("denoise", *pngs, "-o", out, "-f", "axis,mask")
    assert result.exit_code == 130
    assert stderr_lines(result)[-1] == ("medial-denoise: interrupted; 2 files written before that")
    assert result.stdout.split() == [str(out / "r0.mask.png"), str(out / "r0.axis.json")]
    assert files(out) == ["r0.axis.json", "r0.mask.png"]


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child needs POSIX")
def test_sigint_to_the_executable(tmp_path):
    big = np.zeros((600, 600), dtype=bool)
    big[50:550, 50:550] = True
    pngs = [save_png(tmp_path / f"b{k}.png", big) for k in range(30)]
    out = tmp_path / "out"
    cmd = [
        sys.executable,
        "-m",
        "medial_denoise.cli",
        "denoise",
        *map(str, pngs),
        "-o",
        str(out),
        "-f",
        "mask,axis",
    ]
    # A child of a background job inherits SIGINT ignored; give it Ctrl-C's default.
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60
    while not (out.exists() and any(p.suffix == ".png" for p in out.iterdir())):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1].startswith("medial-denoise: interrupted")
    listed = [Path(p).name for p in stdout.split()]
    assert sorted(listed) == sorted(p.name for p in out.iterdir())  # no partial or hidden file
    assert all(not name.startswith(".") for name in os.listdir(out))


def test_batch_takes_quiet_after_the_subcommand(tmp_path):
    png = save_png(tmp_path / "r.png", spur_mask())
    result = invoke("batch", png, "-o", tmp_path / "out", "-j", "1", "-f", "axis", "-q")
    assert result.exit_code == 0 and result.stdout == ""


# --- long feature names -------------------------------------------------------------------

LONG_NAMES = {
    "ascii": ["x" * 300 + "a", "x" * 300 + "b"],
    "utf-8": ["é" * 200 + "a", "é" * 200 + "b"],
    "mixed": ["Lake " * 60 + "one", "Lake " * 60 + "two"],
}


@pytest.mark.parametrize("how", ["id", "id-field"])
@pytest.mark.parametrize("kind", sorted(LONG_NAMES))
def test_long_feature_names_are_shortened_to_fit_a_file_name(tmp_path, kind, how):
    # a feature id (or --id-field value) of 300 characters failed that feature with
    # "[Errno 36] File name too long"
    names = LONG_NAMES[kind]
    features = [
        {
            "type": "Feature",
            **({"id": name} if how == "id" else {}),
            "properties": {"label": name},
            "geometry": square(20 * i),
        }
        for i, name in enumerate(names)
    ]
    path = tmp_path / "in.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "crs": CRS, "features": features}))
    out = tmp_path / "out"
    extra = ["--id-field", "label"] if how == "id-field" else []
    result = invoke("denoise", path, "-o", out, "-f", "axis,figure", *extra)
    assert result.exit_code == 0, result.stderr
    written = sorted(p.name for p in out.iterdir())
    assert len(written) == 4 and len(set(written)) == 4  # two features, two formats, distinct
    assert max(len(name.encode("utf-8")) for name in written) <= 160
    stems = {name.rsplit(".", 2)[0] for name in written}
    assert len(stems) == 2  # the two features keep apart, without a "-2" collision suffix
    assert all("-2." not in name for name in written)
