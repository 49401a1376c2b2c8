"""Each bad input of the command line: its exit status, its one line on stderr, no output."""

import inspect
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from medial_denoise.cli import main


def runner():
    if "mix_stderr" in inspect.signature(CliRunner).parameters:  # click < 8.2
        return CliRunner(mix_stderr=False)
    return CliRunner()


def good_png(path):
    m = np.zeros((30, 40), dtype=np.uint8)
    m[8:22, 6:34] = 255
    Image.fromarray(m).save(path)
    return path


def make_text_png(path):
    path.write_text("this is not an image\n")


def make_blank_png(path):
    Image.fromarray(np.zeros((20, 30), dtype=np.uint8)).save(path)


def make_full_png(path):
    Image.fromarray(np.full((20, 30), 255, dtype=np.uint8)).save(path)


def make_empty_file(path):
    path.write_bytes(b"")


def make_gif_named_png(path):
    Image.fromarray(np.eye(20, dtype=np.uint8) * 255).save(path, format="GIF")


def make_directory(path):
    path.mkdir()


def make_zero_npy(path):
    np.save(path, np.zeros((10, 10)))


def make_bad_geojson(path):
    path.write_text('{"type": "FeatureCollection", "features": [')


def make_point_geojson(path):
    path.write_text('{"type": "Point", "coordinates": [1, 2]}')


DATA_ERRORS = {
    "missing file": ("missing.png", None, "no such file"),
    "not an image": ("text.png", make_text_png, ""),
    "empty file": ("empty.png", make_empty_file, "empty"),
    "gif named png": ("fake.png", make_gif_named_png, ""),
    "directory": ("folder.png", make_directory, "directory"),
    "no object": ("blank.png", make_blank_png, "no object"),
    "all object": ("full.png", make_full_png, ""),
    "all-zero npy": ("zero.npy", make_zero_npy, ""),
    "malformed geojson": ("bad.geojson", make_bad_geojson, ""),
    "not a polygon": ("point.geojson", make_point_geojson, ""),
}


def check_one_line(result):
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


def outputs(folder):
    folder = Path(folder)
    return sorted(p.name for p in folder.iterdir()) if folder.exists() else []


@pytest.mark.parametrize("case", DATA_ERRORS, ids=list(DATA_ERRORS))
def test_data_error_exits_1_with_one_line(tmp_path, case):
    name, make, words = DATA_ERRORS[case]
    path = tmp_path / name
    if make is not None:
        make(path)
    out = tmp_path / "out"
    result = runner().invoke(main, ["denoise", str(path), "-o", str(out)])
    assert result.exit_code == 1
    line = check_one_line(result)
    assert line.startswith("medial-denoise: error: ") and str(path) in line
    assert words in line
    assert outputs(out) == []


@pytest.mark.parametrize("case", DATA_ERRORS, ids=list(DATA_ERRORS))
def test_data_error_does_not_stop_the_others(tmp_path, case):
    name, make, _ = DATA_ERRORS[case]
    path = tmp_path / name
    if make is not None:
        make(path)
    good = good_png(tmp_path / "good.png")
    out = tmp_path / "out"
    result = runner().invoke(main, ["denoise", str(path), str(good), "-o", str(out), "-f", "mask"])
    assert result.exit_code == 1
    assert str(path) in check_one_line(result)
    assert outputs(out) == ["good.mask.png"]


USAGE_ERRORS = {
    "threshold -1": (["--threshold", "-1"], ["--threshold", "'-1'"]),
    "threshold 150%": (["--threshold", "150%"], ["--threshold", "'150%'"]),
    "threshold abc": (["--threshold", "abc"], ["--threshold", "'abc'"]),
    "threshold 100%": (["-t", "100%"], ["--threshold", "'100%'"]),
    "threshold nan": (["-t", "nan"], ["--threshold", "'nan'"]),
    "threshold -0.1%": (["--threshold=-0.1%"], ["--threshold", "'-0.1%'"]),
    "unknown format": (["--formats", "mask,pdf"], ["'pdf'", "mask, axis, geojson, svg, figure"]),
    "no format": (["--formats", ""], ["--formats", "mask, axis, geojson, svg, figure"]),
    "spacing 0": (["--spacing", "0"], ["--spacing", "'0'"]),
    "spacing abc": (["--spacing", "abc"], ["--spacing", "'abc'"]),
    "foreground": (["--foreground", "grey"], ["--foreground", "'grey'"]),
    "unknown option": (["--frobnicate"], ["--frobnicate"]),
}


@pytest.mark.parametrize("case", USAGE_ERRORS, ids=list(USAGE_ERRORS))
def test_usage_error_exits_2_with_one_line(tmp_path, case):
    args, words = USAGE_ERRORS[case]
    good = good_png(tmp_path / "good.png")
    out = tmp_path / "out"
    result = runner().invoke(main, ["denoise", str(good), "-o", str(out), *args])
    assert result.exit_code == 2
    line = check_one_line(result)
    assert line.startswith("medial-denoise denoise: error: ")
    for word in words:
        assert word in line
    assert outputs(out) == []


def test_out_dir_that_is_a_file(tmp_path):
    good = good_png(tmp_path / "good.png")
    result = runner().invoke(main, ["denoise", str(good), "-o", str(good)])
    # the file system refuses it, as for a folder below a file (README, --out-dir): status 1
    assert result.exit_code == 1
    assert check_one_line(result) == (
        f"medial-denoise: error: {good}: cannot use it as the output folder "
        f"({good} is a file, not a folder)"
    )
    assert outputs(tmp_path) == ["good.png"]


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["denoise"], "'INPUTS...'"),
        (["frob"], "'frob'"),
        (["demo", "--formats", "x"], "--formats"),
    ],
)
def test_command_line_shape_errors(args, words):
    result = runner().invoke(main, args)
    assert result.exit_code == 2
    assert words in check_one_line(result)


def test_bare_command_shows_the_help():
    result = runner().invoke(main, [])
    assert result.exit_code in (0, 2)  # click < 8.2 exits 0 here, later versions 2
    text = result.output + result.stderr
    assert text.startswith("Usage: medial-denoise") and "Commands:" in text
