"""Round trip of STEM.axis.json: reload, compare, rewrite byte for byte; bad files refused."""

import json

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.errors import ReadError
from medial_denoise.io import InputShape, read_inputs, write_outputs
from medial_denoise.io.read_axis import read_axis_json
from medial_denoise.samples import SAMPLE_NAMES, load_sample


def write_and_reload(tmp_path, res, shape, formats="axis,geojson,branches,skeleton"):
    first = write_outputs(res, shape, tmp_path / "a", formats=formats)
    saved = read_axis_json(next(p for p in first if p.name.endswith(".axis.json")))
    again = write_outputs(
        saved.result,
        saved.shape,
        tmp_path / "b",
        formats=formats,
        raster_transform=saved.raster_transform,
    )
    return saved, first, again


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_samples_round_trip_byte_identical(tmp_path, name):
    mask = load_sample(name)
    res = md.denoise(mask)
    shape = InputShape(name, mask, "mask", {"id": 3}, "image", f"in/{name}.png", "png")
    saved, first, again = write_and_reload(tmp_path, res, shape)
    assert saved.result == res
    assert np.array_equal(saved.result.mask, res.mask)
    assert saved.shape.name == name and saved.shape.properties == {"id": 3}
    for a, b in zip(first, again, strict=True):
        assert a.name == b.name and a.read_bytes() == b.read_bytes(), a.name


def tiny_masks():
    """Masks of one-pixel objects, alone and beside others (the audit's Otsu coin labels)."""
    dot = np.zeros((7, 7), dtype=bool)
    dot[3, 3] = True
    two = np.zeros((9, 9), dtype=bool)
    two[2, 4] = two[2, 6] = True  # two lone pixels, not touching
    mixed = np.zeros((12, 12), dtype=bool)
    mixed[2:9, 2:9] = True
    mixed[10, 10] = True  # a lone pixel beside a square (kept: --keep-specks below)
    rng = np.random.default_rng(0)
    scatter = rng.random((10, 10)) < 0.15  # lone pixels and small clusters
    return {"dot": dot, "two": two, "mixed": mixed, "scatter": scatter}


@pytest.mark.parametrize("name", sorted(tiny_masks()))
@pytest.mark.parametrize("remove_specks", [True, False])
def test_one_pixel_objects_round_trip(tmp_path, name, remove_specks):
    # A one-pixel object has 3 samples and its outline is the pixel's diamond; the axis is
    # built (or the object kept as it is) by that outline, so the file must hold it.
    mask = tiny_masks()[name]
    res = md.denoise(mask, remove_specks=remove_specks)
    pixels = res.axis.boundary.pixels
    if not remove_specks:  # (with it, the square's lone pixel is dropped as a speck)
        assert any(p is not None for p in pixels)
    shape = InputShape(name, mask, "mask", {}, "npy", f"{name}.npy", "npy")
    saved, first, again = write_and_reload(tmp_path, res, shape)
    assert saved.result == res
    assert np.array_equal(saved.result.mask, res.mask)
    for a, b in zip(first, again, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


@pytest.mark.parametrize(
    "geom",
    [
        shapely.box(0, 0, 100, 30).difference(shapely.box(40, 10, 60, 20)),
        shapely.MultiPolygon([shapely.box(0, 0, 10, 10), shapely.box(20, 0, 24, 3)]),
    ],
)
def test_geometry_round_trip(tmp_path, geom):
    res = md.denoise(geom, threshold=0.01, restore=False)
    saved, first, again = write_and_reload(
        tmp_path, res, InputShape("g", geom, "geometry"), formats="mask,axis,geojson,svg"
    )
    assert saved.result == res
    assert saved.result.geometry.equals_exact(res.geometry, 0)
    for a, b in zip(first, again, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_lake_round_trip(tmp_path, lakes_path):
    shape = max(read_inputs(lakes_path)[:40], key=lambda s: len(s.data.interiors))
    res = md.denoise(shape.data)
    saved, first, again = write_and_reload(tmp_path, res, shape, formats="axis,geojson")
    assert saved.result == res
    assert saved.shape.properties == shape.properties
    assert [a.read_bytes() for a in first] == [b.read_bytes() for b in again]


def test_reloaded_result_plots_and_summarises(tmp_path):
    res = md.denoise(load_sample("holes"))
    (path,) = write_outputs(res, InputShape("h", None, "mask"), tmp_path, formats="axis")
    saved = read_axis_json(path)
    assert saved.result.object_summary() == res.object_summary()
    assert saved.result.branch_table().equals(res.branch_table())
    (fig,) = write_outputs(saved.result, saved.shape, tmp_path / "f", formats="figure")
    assert fig.read_bytes()[:4] == b"\x89PNG"


def _axis_doc(tmp_path):
    res = md.denoise(load_sample("pencil"))
    (path,) = write_outputs(res, InputShape("p", None, "mask"), tmp_path, formats="axis")
    return json.loads(path.read_text())


def _edit(doc, what):
    if what == "schema":
        doc["schema"] = "medial-denoise/axis/1"
    elif what == "no-boundary":
        del doc["boundary"]
    elif what == "moved-node":
        doc["nodes"][3]["x"] += 0.5
    elif what == "bad-status":
        doc["nodes"][0]["status"] = "gone"
    elif what == "no-nodes":
        del doc["nodes"]
    elif what == "bad-options":
        doc["options"]["threshold"] = -1
    elif what == "loops-count":
        doc["boundary"]["loops"].append([])
    elif what == "nan-sample":
        doc["boundary"]["loops"][0][0][0] = [float("nan"), 1.0]
    elif what == "edges":
        doc["edges"] = doc["edges"][:-1]
    elif what == "coordinates":
        doc["coordinates"] = "lonlat"
    return doc


@pytest.mark.parametrize(
    ("what", "message"),
    [
        ("schema", "schema 'medial-denoise/axis/1'"),
        ("no-boundary", "no 'boundary' member"),
        ("moved-node", "differ from the axis built from its boundary"),
        ("bad-status", "unknown status"),
        ("no-nodes", "no 'nodes' member"),
        ("bad-options", "bad options"),
        ("loops-count", "boundary objects but"),
        ("nan-sample", "not a finite number"),
        ("edges", "differ from the axis"),
        ("coordinates", "'coordinates' must be"),
    ],
)
def test_bad_axis_files_are_refused_in_one_line(tmp_path, what, message):
    doc = _edit(_axis_doc(tmp_path), what)
    path = tmp_path / "bad.axis.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ReadError, match=message) as info:
        read_axis_json(path)
    text = str(info.value)
    assert "\n" not in text and str(path) in text


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "no such file"), (b"", "not valid JSON"), (b"[1, 2]", "top level is not an object"),
     (b"{\"schema\": 1", "not valid JSON"), (b"\xff\xfe", "not valid JSON")],
)  # fmt: skip
def test_unreadable_files(tmp_path, content, message):
    path = tmp_path / "x.axis.json"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ReadError, match=message):
        read_axis_json(path)


def test_directory_is_refused(tmp_path):
    with pytest.raises(ReadError, match="is a directory"):
        read_axis_json(tmp_path)
