"""Label images: one input per distinct non-zero value, the label kept in every output."""

import json

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from medial_denoise.cli import main
from medial_denoise.errors import EmptyInputError, ReadError
from medial_denoise.io import read_inputs


def touching_labels():
    lab = np.zeros((40, 90), dtype=np.uint16)
    lab[5:35, 5:45] = 3
    lab[5:35, 45:85] = 700  # touches label 3: a binary mask would merge them
    return lab


@pytest.mark.parametrize("ext", ["npy", "png", "tif"])
def test_each_label_is_one_input(tmp_path, ext):
    lab = touching_labels()
    path = tmp_path / f"seg.{ext}"
    if ext == "npy":
        np.save(path, lab)
    else:
        Image.fromarray(lab).save(path)
    shapes = read_inputs(path, labels=True)
    assert [s.name for s in shapes] == ["seg.label-3", "seg.label-700"]
    assert [s.properties for s in shapes] == [{"label": 3}, {"label": 700}]
    for s, value in zip(shapes, (3, 700), strict=True):
        assert s.kind == "mask" and s.reader == "labels"
        assert np.array_equal(s.data, lab == value)


def test_cli_labels_keep_label_in_every_output(tmp_path):
    path = tmp_path / "seg.npy"
    np.save(path, touching_labels())
    out = tmp_path / "out"
    res = CliRunner().invoke(
        main, ["denoise", str(path), "--labels", "-o", str(out), "-f", "axis,geojson,branches"]
    )
    assert res.exit_code == 0, res.output
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(
        f"seg.label-{v}{s}"
        for v in (3, 700)
        for s in (".axis.json", ".axis.geojson", ".branches.csv")
    )
    for v in (3, 700):
        axis = json.loads((out / f"seg.label-{v}.axis.json").read_text())
        assert axis["properties"] == {"label": v} and len(axis["objects"]) == 1
        gj = json.loads((out / f"seg.label-{v}.axis.geojson").read_text())
        (shape,) = [f for f in gj["features"] if f["properties"]["kind"] == "shape"]
        assert shape["properties"]["label"] == v
        rows = (out / f"seg.label-{v}.branches.csv").read_text().splitlines()
        assert rows[0].startswith("label,") and all(r.startswith(f"{v},") for r in rows[1:])


@pytest.mark.parametrize(
    ("make", "error", "message"),
    [
        (lambda p: Image.new("RGB", (8, 8), (255, 0, 0)).save(p.with_suffix(".png")), ReadError,
         "holds colours, not labels"),
        (lambda p: np.save(p.with_suffix(".npy"), np.zeros((5, 5), np.int32)), EmptyInputError,
         "every label is 0"),
        (lambda p: np.save(p.with_suffix(".npy"), np.full((5, 5), 0.5)), ReadError,
         "must be integers"),
        (lambda p: np.save(p.with_suffix(".npy"), -np.ones((5, 5), np.int8)), ReadError,
         "0 or more"),
        (lambda p: np.save(p.with_suffix(".npy"), np.ones((2, 3, 4), np.int8)), ReadError,
         "2D label image"),
        (lambda p: p.with_suffix(".wkt").write_text("POLYGON ((0 0, 1 0, 1 1, 0 0))"), ReadError,
         "not WKT"),
    ],
)  # fmt: skip
def test_bad_label_inputs(tmp_path, make, error, message):
    make(tmp_path / "bad")
    (path,) = list(tmp_path.iterdir())
    with pytest.raises(error, match=message):
        read_inputs(path, labels=True)
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["denoise", str(path), "--labels", "-o", str(out)])
    assert res.exit_code == 1
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and "Traceback" not in res.output
    assert not out.exists() or not any(out.iterdir())


def test_batch_labels_writes_what_denoise_writes(tmp_path):
    path = tmp_path / "seg.npy"
    np.save(path, touching_labels())
    runner = CliRunner()
    args = [str(path), "--labels", "-f", "mask,axis"]
    ref = runner.invoke(main, ["denoise", *args, "-o", str(tmp_path / "ref")])
    res = runner.invoke(main, ["batch", *args, "-o", str(tmp_path / "o"), "-j", "1"])
    assert ref.exit_code == 0 and res.exit_code == 0, res.stderr
    want = {p.name: p.read_bytes() for p in (tmp_path / "ref").iterdir()}
    got = {p.name: p.read_bytes() for p in (tmp_path / "o").iterdir() if p.name != "manifest.csv"}
    assert len(want) >= 4 and all(".label-" in n for n in want)
    assert got == want
