"""Label GeoTIFFs (``--labels``): each label keeps the GeoTIFF's georeferencing.

A segmentation raster in map coordinates (parcels, land-cover classes, lakes by id) read
with ``--labels`` gives one input per label; like a GeoTIFF mask, each is in map
coordinates (a projected CRS) or computed in metres (longitude and latitude), and nodata is
background, not a label.
"""

import json

import numpy as np
import pytest
import shapely
from click.testing import CliRunner

from medial_denoise.cli import main
from medial_denoise.errors import ReadError
from medial_denoise.io import read_inputs

pyproj = pytest.importorskip("pyproj")
rasterio = pytest.importorskip("rasterio")

from rasterio.transform import Affine  # noqa: E402

NODATA = 65535
#: label -> (row0, row1, col0, col1) of its rectangle of pixels
RECTS = {3: (20, 80, 20, 280), 7: (100, 180, 50, 250)}
GRIDS = {
    "utm": ("EPSG:32633", Affine(10.0, 0.0, 500_000.0, 0.0, -10.0, 6_000_000.0)),
    "lonlat": ("EPSG:4326", Affine(0.0002, 0.0, 10.0, 0.0, -0.0001, 60.0)),
}


def write_labels(path, grid, dtype="uint16"):
    crs, transform = GRIDS[grid]
    lab = np.zeros((200, 300), dtype=dtype)
    for value, (r0, r1, c0, c1) in RECTS.items():
        lab[r0:r1, c0:c1] = value
    lab[:5, :5] = NODATA if dtype == "uint16" else 0  # a nodata corner: not a label
    with rasterio.open(
        path, "w", driver="GTiff", height=200, width=300, count=1, dtype=dtype, crs=crs,
        transform=transform, nodata=NODATA if dtype == "uint16" else None,
    ) as dst:  # fmt: skip
        dst.write(lab, 1)
    return path


def footprint(grid, value):
    """The label's rectangle of pixels in map coordinates, through the affine."""
    a, _, c, _, e, f = tuple(GRIDS[grid][1])[:6]
    r0, r1, c0, c1 = RECTS[value]
    x0, x1, y0, y1 = a * c0 + c, a * c1 + c, e * r0 + f, e * r1 + f
    return shapely.box(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))


def shape_feature(path):
    doc = json.loads(path.read_text())
    (feature,) = [f for f in doc["features"] if f["properties"].get("kind") == "shape"]
    return shapely.geometry.shape(feature["geometry"]), feature["properties"]


@pytest.mark.parametrize("grid", sorted(GRIDS))
def test_each_label_keeps_the_georeferencing_and_nodata_is_no_label(tmp_path, grid):
    path = write_labels(tmp_path / f"{grid}.tif", grid)
    shapes = read_inputs(path, labels=True)
    assert [s.name for s in shapes] == [f"{grid}.label-3", f"{grid}.label-7"]
    crs, transform = GRIDS[grid]
    for s in shapes:
        assert s.reader == "labels" and s.georef is not None
        assert s.georef.crs == crs and s.georef.transform == tuple(transform)[:6]


@pytest.mark.parametrize("grid", sorted(GRIDS))
@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_label_outputs_are_in_map_coordinates(tmp_path, grid, command):
    path = write_labels(tmp_path / f"{grid}.tif", grid)
    out = tmp_path / "out"
    run = CliRunner().invoke(
        main, [command, str(path), "--labels", "-o", str(out), "-f", "geojson,mask", "-q"]
    )
    assert run.exit_code == 0, run.output
    for value in RECTS:
        shape, props = shape_feature(out / f"{grid}.label-{value}.axis.geojson")
        truth = footprint(grid, value)
        assert props["label"] == value
        # the denoised rectangle is the label's pixels, within a pixel at the corners
        assert shape.intersection(truth).area / shape.union(truth).area > 0.98
        if grid == "lonlat":  # computed in metres: the area on the ellipsoid
            geodesic = abs(pyproj.Geod(ellps="WGS84").geometry_area_perimeter(truth)[0])
            assert props["area_m2"] == pytest.approx(geodesic, rel=0.02)
        else:
            assert props["area"] == pytest.approx(truth.area, rel=0.02)
    assert not list(out.glob("*label-65535*"))  # nodata is background


def test_batch_writes_the_same_label_files_as_denoise(tmp_path):
    path = write_labels(tmp_path / "lonlat.tif", "lonlat")
    for command in ("denoise", "batch"):
        args = [command, str(path), "--labels", "-o", str(tmp_path / command), "-q"]
        run = CliRunner().invoke(main, [*args, "-f", "geojson,mask,axis"])
        assert run.exit_code == 0, run.output
    written = sorted(p.name for p in (tmp_path / "denoise").iterdir())
    assert len(written) == 6
    for name in written:
        assert (tmp_path / "denoise" / name).read_bytes() == (
            tmp_path / "batch" / name
        ).read_bytes(), name


@pytest.mark.parametrize(("dtype", "message"), [("float32", "labels must be integers")])
def test_a_label_geotiff_of_fractions_is_refused(tmp_path, dtype, message):
    path = write_labels(tmp_path / "f.tif", "utm", dtype=dtype)
    with pytest.raises(ReadError, match=message):
        read_inputs(path, labels=True)
    run = CliRunner().invoke(main, ["denoise", str(path), "--labels", "-o", str(tmp_path)])
    assert run.exit_code != 0 and message in run.output and "Traceback" not in run.output
    assert not list(tmp_path.glob("*.png"))
