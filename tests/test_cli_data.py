"""The command line on real data: MPEG-7 silhouettes and Natural Earth lakes (../shared/data).

Skipped when the data is absent. To keep CI fast, only a few files and lake features are used.
"""

import inspect
import json

import numpy as np
import pytest
import shapely
from click.testing import CliRunner
from PIL import Image

from medial_bench.data import load_gif
from medial_denoise.cli import main

SUFFIXES = (
    ".mask.png", ".axis.json", ".axis.geojson", ".svg", ".figure.png", ".branches.csv",
    ".skeleton.png",
)  # fmt: skip


def runner():
    if "mix_stderr" in inspect.signature(CliRunner).parameters:  # click < 8.2
        return CliRunner(mix_stderr=False)
    return CliRunner()


@pytest.mark.parametrize("name", ["device0-1", "Bone-1", "apple-1"])
def test_mpeg7_gif_writes_all_five_outputs(mpeg7_dir, tmp_path, name):
    path = mpeg7_dir / f"{name}.gif"
    out = tmp_path / "out"
    result = runner().invoke(main, ["-v", "denoise", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.stderr
    assert "gif read by the image reader" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(name + s for s in SUFFIXES)
    original = load_gif(path)
    denoised = np.asarray(Image.open(out / f"{name}.mask.png")) == 255
    assert denoised.shape == original.shape
    # Denoising removes little: most of the silhouette is still there, little is added.
    assert (denoised & original).sum() >= 0.95 * original.sum()
    assert (denoised & ~original).sum() <= 0.05 * original.sum()
    axis = json.loads((out / f"{name}.axis.json").read_text())
    assert axis["image_shape"] == list(original.shape)
    assert {n["status"] for n in axis["nodes"]} <= {"kept", "restored", "pruned"}


# Mälaren (no hole), IJsselmeer (one island) and the ring-shaped Reservoir Manicouagan.
LAKE_INDEXES = (0, 28, 281)


@pytest.fixture
def few_lakes(lakes_path, tmp_path):
    data = json.loads(lakes_path.read_text(encoding="utf-8"))
    data["features"] = [data["features"][i] for i in LAKE_INDEXES]
    path = tmp_path / "lakes.geojson"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path, data["features"]


def test_lakes_geojson_writes_all_five_outputs_per_feature(few_lakes, tmp_path):
    path, features = few_lakes
    out = tmp_path / "out"
    result = runner().invoke(main, ["denoise", str(path), "-o", str(out), "-t", "0.5%", "--split"])
    assert result.exit_code == 0, result.stderr
    stems = [f"lakes.{i}" for i in range(len(features))]
    assert sorted(p.name for p in out.iterdir()) == sorted(s + x for s in stems for x in SUFFIXES)
    for stem, feature in zip(stems, features, strict=True):
        original = shapely.geometry.shape(feature["geometry"])
        axis = json.loads((out / f"{stem}.axis.json").read_text(encoding="utf-8"))
        assert axis["properties"] == feature["properties"]
        assert axis["coordinates"] == "geometry"
        collection = json.loads((out / f"{stem}.axis.geojson").read_text(encoding="utf-8"))
        (shape,) = [f for f in collection["features"] if f["properties"]["kind"] == "shape"]
        assert shape["properties"]["name"] == feature["properties"]["name"]
        denoised = shapely.geometry.shape(shape["geometry"])
        assert denoised.is_valid
        iou = denoised.intersection(original).area / denoised.union(original).area
        assert iou > 0.9
        # Islands stay islands: the method never prunes the axis around a hole.
        holes = sum(len(p.interiors) for p in getattr(denoised, "geoms", [denoised]))
        assert holes >= len(original.interiors)
