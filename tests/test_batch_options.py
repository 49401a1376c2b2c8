"""``batch --level / --max-samples / --labels``: the same files as ``denoise`` with them."""

import csv
import inspect
import json

import numpy as np
import pytest
import shapely
from click.testing import CliRunner
from PIL import Image

from medial_denoise.cli import main

FORMATS = "mask,axis,geojson,svg"


def invoke(*args):
    if "mix_stderr" in inspect.signature(CliRunner).parameters:  # click < 8.2
        return CliRunner(mix_stderr=False).invoke(main, [str(a) for a in args])
    return CliRunner().invoke(main, [str(a) for a in args])


def files_of(folder):
    return {
        p.name: p.read_bytes()
        for p in sorted(folder.iterdir())
        if p.is_file() and p.name != "manifest.csv"
    }


def statuses(out):
    with open(out / "manifest.csv", newline="") as fh:
        return {(r["input"], r["shape"]): r["status"] for r in csv.DictReader(fh)}


def _grey(offset):
    """Black, a grey (120) square with a bright (220) spur: the level decides what is in."""
    im = np.zeros((50, 50), dtype=np.uint8)
    im[8 + offset : 34 + offset, 8:34] = 120
    im[10 + offset : 30 + offset, 12:28] = 220
    im[20 + offset : 22 + offset, 34:38] = 220
    return im


@pytest.fixture
def grey_inputs(tmp_path):
    src = tmp_path / "grey"
    src.mkdir()
    for k in range(3):
        Image.fromarray(_grey(k)).save(src / f"g{k}.png")
    features = [
        {
            "type": "Feature",
            "id": f"p{k}",
            "properties": {},
            "geometry": shapely.geometry.mapping(shapely.box(0, 0, 4 + k, 2).buffer(0.3)),
        }
        for k in range(2)
    ]
    (src / "polys.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": features})
    )
    return sorted(str(p) for p in src.iterdir())


@pytest.fixture
def label_inputs(tmp_path):
    """Two label images (PNG and NPY) whose labels touch each other."""
    src = tmp_path / "labels"
    src.mkdir()
    lab = np.zeros((48, 60), dtype=np.uint8)
    lab[6:30, 6:30] = 3
    lab[6:30, 30:52] = 7  # touches label 3
    lab[34:44, 10:40] = 9
    lab[35:37, 40:44] = 9  # a spur
    Image.fromarray(lab).save(src / "cells.png")
    arr = np.zeros((40, 40), dtype=np.int32)
    arr[5:20, 5:35] = 1
    arr[20:35, 5:35] = 2
    np.save(src / "tissue.npy", arr)
    return sorted(str(p) for p in src.iterdir())


def run_both(tmp_path, inputs, options, jobs):
    ref, out = tmp_path / "ref", tmp_path / f"batch-j{jobs}"
    a = invoke("denoise", *inputs, "-o", ref, "-f", FORMATS, "-t", "1%", "--split", *options)
    b = invoke("batch", *inputs, "-o", out, "-j", jobs, "-f", FORMATS, "-t", "1%", *options)
    return a, b, ref, out


@pytest.mark.parametrize("jobs", [1, 2])
@pytest.mark.parametrize(
    "options",
    [["--level", "100"], ["--level", "otsu"], ["--level", "200"], ["--max-samples", "100000"]],
)
def test_batch_with_reading_options_writes_the_bytes_of_denoise(
    grey_inputs, tmp_path, options, jobs
):
    a, b, ref, out = run_both(tmp_path, grey_inputs, options, jobs)
    assert a.exit_code == 0, a.stderr
    assert b.exit_code == 0, b.stderr
    want = files_of(ref)
    assert len(want) == 5 * 4  # 3 images + 2 features, 4 formats each
    assert files_of(out) == want


def test_the_level_changes_the_images_read(grey_inputs, tmp_path):
    got = {}
    for level in ("100", "200"):
        out = tmp_path / level
        res = invoke("batch", *grey_inputs, "-o", out, "-j", 1, "-f", "mask", "--level", level)
        assert res.exit_code == 0, res.stderr
        got[level] = files_of(out)
    assert got["100"]["g0.mask.png"] != got["200"]["g0.mask.png"]
    assert got["100"]["polys.p0.mask.png"] == got["200"]["polys.p0.mask.png"]


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_sample_cap_fails_the_same_polygons_as_denoise(grey_inputs, tmp_path, jobs):
    a, b, ref, out = run_both(tmp_path, grey_inputs, ["--max-samples", "30"], jobs)
    assert a.exit_code == b.exit_code == 1
    assert sorted(a.stderr.splitlines()) == sorted(b.stderr.splitlines())
    assert len(b.stderr.splitlines()) == 2  # the two features; images are not capped
    assert all("more than max_samples=30" in line for line in b.stderr.splitlines())
    assert files_of(out) == files_of(ref)
    assert len(files_of(out)) == 3 * 4
    assert sorted(statuses(out).values()) == ["failed"] * 2 + ["ok"] * 3


@pytest.mark.parametrize("jobs", [1, 2])
def test_batch_labels_writes_the_bytes_of_denoise(label_inputs, tmp_path, jobs):
    a, b, ref, out = run_both(tmp_path, label_inputs, ["--labels"], jobs)
    assert a.exit_code == 0, a.stderr
    assert b.exit_code == 0, b.stderr
    want = files_of(ref)
    assert {n.split(".mask")[0] for n in want if n.endswith(".mask.png")} == {
        "cells.label-3", "cells.label-7", "cells.label-9", "tissue.label-1", "tissue.label-2",
    }  # fmt: skip
    assert files_of(out) == want
    assert set(statuses(out)) == {
        (label_inputs[0], "label-3"), (label_inputs[0], "label-7"),
        (label_inputs[0], "label-9"), (label_inputs[1], "label-1"),
        (label_inputs[1], "label-2"),
    }  # fmt: skip


def test_labels_of_a_file_that_is_not_a_label_image_fail_on_one_line(tmp_path, label_inputs):
    rgb = tmp_path / "photo.png"
    Image.fromarray(np.full((10, 10, 3), 200, dtype=np.uint8)).save(rgb)
    out = tmp_path / "out"
    res = invoke("batch", rgb, *label_inputs, "-o", out, "-j", 1, "-f", "axis", "--labels")
    assert res.exit_code == 1
    (line,) = res.stderr.splitlines()
    assert line.startswith(f"medial-denoise: error: {rgb}: ")
    assert "colours" in line
    assert "5 ok, 0 skipped, 1 failed" in res.stdout


@pytest.mark.parametrize(
    ("first", "second"),
    [
        (["--level", "100"], ["--level", "200"]),
        ([], ["--level", "otsu"]),
        ([], ["--max-samples", "100000"]),
        (["--max-samples", "100000"], ["--max-samples", "200000"]),
    ],
)
def test_changing_a_reading_option_redoes_the_tasks(grey_inputs, tmp_path, first, second):
    out = tmp_path / "out"
    assert invoke("batch", *grey_inputs, "-o", out, "-j", 1, "-f", "axis", *first).exit_code == 0
    again = invoke("batch", *grey_inputs, "-o", out, "-j", 1, "-f", "axis", *first)
    assert set(statuses(out).values()) == {"skipped"}, again.stdout
    assert invoke("batch", *grey_inputs, "-o", out, "-j", 1, "-f", "axis", *second).exit_code == 0
    assert set(statuses(out).values()) == {"ok"}


def test_turning_labels_on_makes_new_tasks(label_inputs, tmp_path):
    npy = label_inputs[1]
    out = tmp_path / "out"
    assert invoke("batch", npy, "-o", out, "-j", 1, "-f", "axis").exit_code == 0
    assert invoke("batch", npy, "-o", out, "-j", 1, "-f", "axis", "--labels").exit_code == 0
    s = statuses(out)
    assert s[(npy, "label-1")] == s[(npy, "label-2")] == "ok"
    assert (npy, "") in s  # the earlier run's row is kept


def test_library_batch_defaults_to_the_formats_of_the_command_line():
    """``BatchOptions()`` wrote five formats, the command line's ``batch`` seven."""
    from click.testing import CliRunner

    from medial_denoise.batch import BatchOptions
    from medial_denoise.cli import main
    from medial_denoise.io import FORMATS

    helptext = CliRunner().invoke(main, ["batch", "--help"], terminal_width=200).output
    default = BatchOptions("out").formats
    assert ",".join(default) in " ".join(helptext.split())
    assert set(default) == set(FORMATS) - {"gpkg"}
