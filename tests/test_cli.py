"""The command line, in-process with click's runner, and once as the installed executable."""

import inspect
import json
import logging
import os
import shutil
import subprocess
import sys
from pathlib import Path

import click
import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import medial_denoise as md
from medial_denoise.cli import _process, main
from medial_denoise.cli.options import FormatsType, ThresholdType
from medial_denoise.samples import SAMPLE_NAMES

ALL_SUFFIXES = (
    ".mask.png", ".axis.json", ".axis.geojson", ".svg", ".figure.png", ".branches.csv",
    ".skeleton.png",
)  # fmt: skip


def runner():
    # click < 8.2 mixes stderr into stdout unless told not to; 8.2+ always keeps both.
    if "mix_stderr" in inspect.signature(CliRunner).parameters:
        return CliRunner(mix_stderr=False)
    return CliRunner()


def invoke(*args):
    result = runner().invoke(main, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result


def spur_mask(h=40, w=60):
    """A rectangle with a one-pixel-wide spur of noise on its right side."""
    m = np.zeros((h, w), dtype=bool)
    m[10:30, 8:46] = True
    m[19:21, 46:52] = True
    return m


def save_png(path, mask, *, black_on_white=False):
    grey = np.where(mask, 255, 0).astype(np.uint8)
    Image.fromarray(255 - grey if black_on_white else grey).save(path)
    return path


def files(folder):
    """Every entry of `folder`, hidden ones included (temporary files start with a dot)."""
    return sorted(p.name for p in Path(folder).iterdir()) if Path(folder).exists() else []


def read_axis(path):
    return json.loads(Path(path).read_text())


@pytest.fixture
def png(tmp_path):
    return save_png(tmp_path / "rect.png", spur_mask())


# --- parameter types ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "value", "relative"),
    [
        ("0.5%", 0.005, True),
        ("2 %", 0.02, True),
        ("0%", 0.0, True),
        ("99.5%", 0.995, True),
        ("12", 12.0, False),
        ("0", 0.0, False),
        ("1e3", 1000.0, False),
        (" 7.25 ", 7.25, False),
    ],
)
def test_threshold_type_converts(text, value, relative):
    got = ThresholdType().convert(text, None, None)
    assert got.relative is relative
    assert got.value == pytest.approx(value, rel=1e-12, abs=0)
    key = "threshold" if relative else "threshold_area"
    assert got.as_kwargs() == {key: got.value}


@pytest.mark.parametrize("text", ["-1", "-0.5%", "150%", "100%", "abc", "", "%", "nan", "inf"])
def test_threshold_type_rejects(text):
    with pytest.raises(click.BadParameter) as info:
        ThresholdType().convert(text, None, None)
    assert repr(text) in info.value.format_message()


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("mask", ("mask",)),
        ("svg, mask", ("svg", "mask")),
        ("axis,axis,geojson", ("axis", "geojson")),
        ("all", ("mask", "axis", "geojson", "svg", "figure", "branches", "skeleton", "gpkg")),
        ("FIGURE", ("figure",)),
    ],
)
def test_formats_type_converts(text, expected):
    assert FormatsType(md.io.FORMATS).convert(text, None, None) == expected


@pytest.mark.parametrize("text", ["pdf", "mask,pdf", "", ",", "mask;svg"])
def test_formats_type_rejects_and_lists_the_valid_ones(text):
    with pytest.raises(click.BadParameter, match="mask, axis, geojson, svg, figure"):
        FormatsType(md.io.FORMATS).convert(text, None, None)


# --- the command group ---------------------------------------------------------------------


def test_version_is_the_package_version():
    result = invoke("--version")
    assert result.exit_code == 0
    assert result.output.split() == ["medial-denoise,", "version", md.__version__]


@pytest.mark.parametrize("args", [["--help"], ["-h"], ["denoise", "--help"], ["demo", "-h"]])
def test_help(args):
    result = invoke(*args)
    assert result.exit_code == 0
    assert result.output.startswith("Usage: ")
    if args[0].startswith("-"):
        assert "denoise" in result.output and "demo" in result.output


def test_logger_is_left_as_it_was(png, tmp_path):
    logger = logging.getLogger("medial_denoise")
    before = (list(logger.handlers), logger.level, logger.propagate)
    invoke("-vv", "denoise", png, "-o", tmp_path / "out", "-f", "axis")
    assert (list(logger.handlers), logger.level, logger.propagate) == before


# --- denoise: outputs and options ----------------------------------------------------------


def test_denoise_writes_all_outputs(png, tmp_path):
    out = tmp_path / "out"
    result = invoke("denoise", png, "--out-dir", out, "--threshold", "2%")
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""
    assert files(out) == sorted("rect" + s for s in ALL_SUFFIXES)
    assert result.stdout.splitlines() == [str(out / ("rect" + s)) for s in ALL_SUFFIXES]
    mask = np.asarray(Image.open(out / "rect.mask.png"))
    assert mask.shape == spur_mask().shape
    assert set(np.unique(mask)) <= {0, 255}
    # The spur (2 x 6 px, 1.6 % of the area) is below the threshold, but it stands out 6 px,
    # more than sqrt(threshold area) = 3.9 px: a limb, restored; the rectangle stays.
    assert mask[20, 50] == 255 and mask[20, 25] == 255
    axis = read_axis(out / "rect.axis.json")
    assert axis["source"] == str(png)
    assert axis["options"]["threshold"] == pytest.approx(0.02)
    assert axis["options"]["threshold_area"] is None


@pytest.mark.parametrize(
    ("arg", "threshold", "threshold_area"),
    [("0.5%", 0.005, None), ("3%", 0.03, None), ("12", None, 12.0), ("0", None, 0.0)],
)
def test_threshold_reaches_the_library(png, tmp_path, arg, threshold, threshold_area):
    out = tmp_path / "out"
    assert invoke("denoise", png, "-o", out, "-f", "axis", "--threshold", arg).exit_code == 0
    options = read_axis(out / "rect.axis.json")["options"]
    assert options["threshold"] == (None if threshold is None else pytest.approx(threshold))
    assert options["threshold_area"] == threshold_area


@pytest.mark.parametrize("command", ["denoise", "batch"])
@pytest.mark.parametrize(
    ("args", "warned"),
    [
        (["-t", "0.005"], True),  # in Python a fraction; here an area below a pixel's
        (["-t", "0.5"], True),
        (["-t", "0.005", "-q"], False),  # -q: errors only
        (["-t", "0.5%"], False),
        (["-t", "0"], False),  # prune nothing, on purpose
        (["-t", "1"], False),
        (["-t", "12"], False),
        (["-t", "auto"], False),
    ],
)
def test_an_area_below_one_is_taken_but_warned_about(png, tmp_path, command, args, warned):
    run = invoke(command, png, "-o", tmp_path / "out", "-f", "axis", *args)
    assert run.exit_code == 0, run.stderr
    said = "is an area (input units squared" in run.stderr
    assert said is warned, run.stderr
    if warned:  # the fix is named: the percentage the user probably meant
        value = float(args[1])
        assert f"write {100 * value:g}% for that" in run.stderr


def test_default_threshold_is_half_a_percent(png, tmp_path):
    out = tmp_path / "out"
    assert invoke("denoise", png, "-o", out, "-f", "axis").exit_code == 0
    options = read_axis(out / "rect.axis.json")["options"]
    assert options["threshold"] == pytest.approx(0.005) and options["threshold_area"] is None


def test_threshold_zero_keeps_the_whole_axis(png, tmp_path):
    out = tmp_path / "out"
    assert invoke("denoise", png, "-o", out, "-f", "axis", "-t", "0").exit_code == 0
    nodes = read_axis(out / "rect.axis.json")["nodes"]
    assert len(nodes) > 10
    assert {n["status"] for n in nodes} == {"kept"}


def test_larger_threshold_prunes_more(png, tmp_path):
    pruned = []
    for t in ("0.1%", "1%", "10%"):
        out = tmp_path / t
        assert invoke("denoise", png, "-o", out, "-f", "axis", "-t", t).exit_code == 0
        nodes = read_axis(out / "rect.axis.json")["nodes"]
        pruned.append(sum(n["status"] == "pruned" for n in nodes))
    assert pruned == sorted(pruned) and pruned[0] < pruned[-1]


def test_no_restore_is_prune_only(png, tmp_path):
    out = tmp_path / "out"
    assert invoke("denoise", png, "-o", out, "-f", "axis", "--no-restore").exit_code == 0
    axis = read_axis(out / "rect.axis.json")
    assert axis["options"]["restore"] is False
    assert not any(n["status"] == "restored" for n in axis["nodes"])


def test_spacing_reaches_the_library(png, tmp_path):
    out = tmp_path / "out"
    assert invoke("denoise", png, "-o", out, "-f", "axis", "--spacing", "2").exit_code == 0
    axis = read_axis(out / "rect.axis.json")
    assert axis["options"]["spacing"] == 2.0
    assert [o["spacing"] for o in axis["objects"]] == [2.0]


def test_tolerance_and_connectivity_reach_the_library(png, tmp_path):
    out = tmp_path / "out"
    args = ("denoise", png, "-o", out, "-f", "axis", "--tolerance", "0", "--connectivity", "1")
    assert invoke(*args).exit_code == 0
    options = read_axis(out / "rect.axis.json")["options"]
    assert options["tolerance"] == 0.0 and options["connectivity"] == 1
    assert invoke("denoise", png, "-o", out, "-f", "axis").exit_code == 0
    assert read_axis(out / "rect.axis.json")["options"]["tolerance"] == md.DenoiseOptions.tolerance


@pytest.mark.parametrize(
    "args", [("--tolerance", "-1"), ("--tolerance", "nan"), ("--connectivity", "3")]
)
def test_bad_tolerance_or_connectivity_is_a_usage_error(png, tmp_path, args):
    result = invoke("denoise", png, "-o", tmp_path / "out", *args)
    assert result.exit_code == 2
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


@pytest.mark.parametrize(
    "formats", ["mask", "axis,svg", "figure,geojson", "geojson,mask,axis,svg,figure"]
)
def test_formats_select_the_outputs(png, tmp_path, formats):
    out = tmp_path / "out"
    assert invoke("denoise", png, "-o", out, "--formats", formats).exit_code == 0
    suffixes = dict(zip(md.io.DEFAULT_FORMATS, ALL_SUFFIXES, strict=True))
    assert files(out) == sorted("rect" + suffixes[f] for f in formats.split(","))


@pytest.mark.parametrize("foreground", ["black", "auto"])
def test_foreground_black(tmp_path, foreground):
    path = save_png(tmp_path / "dark.png", spur_mask(), black_on_white=True)
    out = tmp_path / "out"
    assert (
        invoke("denoise", path, "-o", out, "-f", "mask", "--foreground", foreground).exit_code == 0
    )
    mask = np.asarray(Image.open(out / "dark.mask.png")) > 0
    assert mask[20, 25] and not mask[0, 0]


def test_foreground_white_takes_the_bright_background(tmp_path):
    path = save_png(tmp_path / "dark.png", spur_mask(), black_on_white=True)
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "mask", "--foreground", "white").exit_code == 0
    mask = np.asarray(Image.open(out / "dark.mask.png")) > 0
    assert mask[0, 0] and not mask[20, 25]


def test_geojson_feature_collection_gives_one_result_per_feature(tmp_path):
    def square(x, y, s):
        return [[[x, y], [x + s, y], [x + s, y + s], [x, y + s], [x, y]]]

    features = [
        {"type": "Feature", "id": "a", "properties": {"name": "first"},
         "geometry": {"type": "Polygon", "coordinates": square(0, 0, 10)}},
        {"type": "Feature", "id": "b", "properties": {"name": "second"},
         "geometry": {"type": "Polygon", "coordinates": square(20, 0, 5)}},
    ]  # fmt: skip
    path = tmp_path / "two.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    out = tmp_path / "out"
    result = invoke("denoise", path, "-o", out, "--split", "--planar")  # areas in degrees
    assert result.exit_code == 0, result.stderr
    assert files(out) == sorted(f"two.{k}{s}" for k in "ab" for s in ALL_SUFFIXES)
    for k, name, area in (("a", "first", 100.0), ("b", "second", 25.0)):
        axis = read_axis(out / f"two.{k}.axis.json")
        assert axis["properties"] == {"name": name}
        assert axis["objects"][0]["area"] == pytest.approx(area, rel=0.02)


def test_same_stem_twice_is_not_overwritten(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    small = spur_mask()
    big = np.zeros((60, 80), dtype=bool)
    big[5:55, 5:75] = True
    save_png(tmp_path / "a" / "x.png", small)
    save_png(tmp_path / "b" / "x.png", big)
    out = tmp_path / "out"
    result = invoke("denoise", tmp_path / "a" / "x.png", tmp_path / "b" / "x.png", "-o", out)
    assert result.exit_code == 0
    assert "already used" in result.stderr
    assert files(out) == sorted(f"{n}{s}" for n in ("x", "x-2") for s in ALL_SUFFIXES)
    assert np.asarray(Image.open(out / "x.mask.png")).shape == small.shape
    assert np.asarray(Image.open(out / "x-2.mask.png")).shape == big.shape


@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_one_file_named_twice_is_read_once(tmp_path, monkeypatch, command):
    save_png(tmp_path / "x.png", spur_mask())
    (tmp_path / "y.png").symlink_to(tmp_path / "x.png")  # another name: outputs of its own
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    names = ("x.png", "./x.png", tmp_path / "x.png", "y.png", "x.png")
    result = invoke(command, *names, "-o", out, "-f", "mask")
    assert result.exit_code == 0, result.stderr
    assert [f for f in files(out) if f != "manifest.csv"] == ["x.mask.png", "y.mask.png"]
    if command == "denoise":
        lines = result.stderr.splitlines()
        assert len(lines) == 3 and all("named twice (first as 'x.png')" in t for t in lines)


# --- many inputs, failures, verbosity ------------------------------------------------------


def test_one_failure_among_many(png, tmp_path):
    other = save_png(tmp_path / "other.png", spur_mask(50, 70))
    missing = tmp_path / "missing.png"
    out = tmp_path / "out"
    result = invoke("denoise", png, missing, other, "-o", out, "-f", "mask,axis")
    assert result.exit_code == 1
    lines = result.stderr.splitlines()
    assert len(lines) == 1
    assert str(missing) in lines[0] and "no such file" in lines[0]
    assert "Traceback" not in result.stderr
    assert files(out) == sorted(f"{n}{s}" for n in ("other", "rect") for s in ALL_SUFFIXES[:2])


def test_every_failure_has_its_line(tmp_path):
    bad = [tmp_path / "missing.png", tmp_path / "text.png", tmp_path / "empty.png"]
    bad[1].write_text("not an image")
    save_png(bad[2], np.zeros((20, 20), dtype=bool))
    out = tmp_path / "out"
    result = invoke("denoise", *bad, "-o", out)
    assert result.exit_code == 1
    lines = result.stderr.splitlines()
    assert len(lines) == 3
    for path, line in zip(bad, lines, strict=True):
        assert line.startswith("medial-denoise: error: ") and str(path) in line
    assert files(out) == []


def test_internal_error_is_one_line_unless_verbose(png, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(md, "denoise", broken)
    result = invoke("denoise", png, "-o", tmp_path / "out")
    assert result.exit_code == 1
    assert len(result.stderr.splitlines()) == 1
    assert "internal error (RuntimeError: boom)" in result.stderr and "-v" in result.stderr
    verbose = invoke("-v", "denoise", png, "-o", tmp_path / "out")
    assert verbose.exit_code == 1
    assert "Traceback" in verbose.stderr and "RuntimeError: boom" in verbose.stderr
    assert files(tmp_path / "out") == []


def test_data_error_traceback_only_with_vv(tmp_path):
    missing = tmp_path / "missing.png"
    assert "Traceback" not in invoke("-v", "denoise", missing).stderr
    assert "Traceback" in invoke("-vv", "denoise", missing).stderr


def test_failing_writer_leaves_no_file(png, tmp_path, monkeypatch):
    import medial_denoise.plotting

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(medial_denoise.plotting, "render_figure", full_disk)
    out = tmp_path / "out"
    result = invoke("denoise", png, "-o", out)
    assert result.exit_code == 1
    assert "No space left on device" in result.stderr and str(png) in result.stderr
    assert files(out) == []


@pytest.mark.parametrize(
    ("name", "writer", "reader"),
    [
        ("m.png", lambda p: save_png(p, spur_mask()), "png read by the image reader"),
        ("m.npy", lambda p: np.save(p, spur_mask()), "npy read by the npy reader"),
        ("m.wkt", lambda p: p.write_text("POLYGON ((0 0, 9 0, 9 5, 0 5, 0 0))"), "wkt reader"),
        (
            "m.geojson",
            lambda p: p.write_text(
                '{"type": "Polygon", "coordinates": [[[0,0],[9,0],[9,5],[0,5],[0,0]]]}'
            ),
            "geojson reader",
        ),
    ],
)
def test_verbose_reports_the_reader(tmp_path, name, writer, reader):
    writer(tmp_path / name)
    result = invoke("-v", "denoise", tmp_path / name, "-o", tmp_path / "out", "-f", "axis")
    assert result.exit_code == 0, result.stderr
    assert reader in result.stderr
    assert "reader" not in invoke("denoise", tmp_path / name, "-o", tmp_path / "o2").stderr


def test_quiet_prints_nothing_but_writes(png, tmp_path):
    out = tmp_path / "out"
    result = invoke("-q", "denoise", png, "-o", out)
    assert result.exit_code == 0
    assert result.stdout == "" and result.stderr == ""
    assert len(files(out)) == len(ALL_SUFFIXES)


def test_quiet_still_reports_failures(tmp_path):
    result = invoke("-q", "denoise", tmp_path / "missing.png")
    assert result.exit_code == 1
    assert "missing.png" in result.stderr


@pytest.mark.parametrize(("verbosity", "tty", "expected"), [(0, True, True), (1, True, True),
                         (-1, True, False), (0, False, False)])  # fmt: skip
def test_show_progress_needs_a_terminal_and_no_q(monkeypatch, verbosity, tty, expected):
    class Stream:
        def isatty(self):
            return tty

    monkeypatch.setattr(sys, "stderr", Stream())
    assert _process.show_progress(verbosity) is expected


def test_progress_bar_only_when_shown(png, tmp_path, monkeypatch):
    args = ("denoise", png, png, "-o", tmp_path / "out", "-f", "mask")
    assert "Denoising" not in invoke(*args).stderr  # the runner's stderr is not a terminal
    monkeypatch.setattr("medial_denoise.cli.denoise.show_progress", lambda verbosity: True)
    assert "Denoising" in invoke(*args).stderr


# --- demo ----------------------------------------------------------------------------------


def test_demo_writes_every_output_and_prints_the_figures(tmp_path):
    out = tmp_path / "demo"
    result = invoke("demo", "--out-dir", out)
    assert result.exit_code == 0, result.stderr
    assert files(out) == sorted(n + s for n in SAMPLE_NAMES for s in ALL_SUFFIXES)
    printed = [line.strip() for line in result.stdout.splitlines() if line.startswith("  ")]
    assert printed == [str(out / f"{n}.figure.png") for n in SAMPLE_NAMES]
    for name in SAMPLE_NAMES:
        with Image.open(out / f"{name}.figure.png") as im:
            assert im.format == "PNG" and im.width > 4 * 100
        axis = read_axis(out / f"{name}.axis.json")
        assert axis["image_shape"] == [256, 256]
        assert {n["status"] for n in axis["nodes"]} == {"kept", "restored", "pruned"}


# --- the installed executable ------------------------------------------------------------


def executable():
    for candidate in (
        Path(sys.executable).parent / "medial-denoise",
        shutil.which("medial-denoise"),
    ):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    pytest.fail("the medial-denoise executable is not installed: python -m pip install .")


def test_installed_executable(png, tmp_path):
    exe = executable()
    version = subprocess.run([exe, "--version"], capture_output=True, text=True, check=False)
    assert version.returncode == 0 and md.__version__ in version.stdout
    out = tmp_path / "out"
    run = subprocess.run(
        [exe, "denoise", str(png), str(tmp_path / "nope.png"), "-o", str(out), "-t", "1%"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 1
    (line,) = run.stderr.splitlines()
    assert line.startswith("medial-denoise: error: ") and str(tmp_path / "nope.png") in line
    assert files(out) == sorted("rect" + s for s in ALL_SUFFIXES)
    usage = subprocess.run(
        [exe, "denoise", str(png), "-t", "abc"], capture_output=True, text=True, check=False
    )
    assert usage.returncode == 2 and len(usage.stderr.splitlines()) == 1
