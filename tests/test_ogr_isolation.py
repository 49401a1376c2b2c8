"""GeoPackage, Shapefile and FlatGeobuf: one bad feature fails alone, the others are written."""

import csv
import json
import warnings

import numpy as np
import pytest
import shapely

gpd = pytest.importorskip("geopandas")
pyogrio = pytest.importorskip("pyogrio")

from test_cli import files, invoke  # noqa: E402

DRIVERS = {"gpkg": "GPKG", "shp": "ESRI Shapefile", "fgb": "FlatGeobuf"}

with warnings.catch_warnings():  # shapely warns about the NaN it is asked to hold
    warnings.simplefilter("ignore", RuntimeWarning)
    NAN_POLYGON = shapely.Polygon([(0, 0), (1, 0), (np.nan, 1), (0, 0)])

BAD = {
    "null": None,
    "empty": shapely.Polygon(),
    "nan": NAN_POLYGON,
    "line": shapely.LineString([(0, 0), (1, 1)]),
    "two-points": shapely.Polygon([(0, 0), (1, 0), (0, 0), (1, 0)]),
}

#: What each format can hold (GDAL refuses the others when writing: a Shapefile has no NaN
#: nor lines in a polygon layer, a FlatGeobuf no null geometry).
CASES = [
    ("gpkg", "null"),
    ("gpkg", "empty"),
    ("gpkg", "nan"),
    ("gpkg", "line"),
    ("gpkg", "two-points"),
    ("shp", "null"),
    ("shp", "empty"),  # read back as null
    ("shp", "two-points"),
    ("fgb", "nan"),
    ("fgb", "line"),
    ("fgb", "two-points"),
]

MESSAGES = {
    "null": "has no geometry (null)",
    "empty": "is an empty Polygon",
    "nan": "NaN or infinite coordinates",
    "line": "is a LineString",
    "two-points": "fewer than three distinct points",
}


def boxes(crs):
    if crs == "EPSG:4326":
        return [shapely.box(10 + 0.03 * i, 50, 10.02 + 0.03 * i, 50.003) for i in range(4)]
    return [shapely.box(500000 + i * 3000, 6e6, 502000 + i * 3000, 6e6 + 300) for i in range(4)]


def write_layer(path, bad, crs="EPSG:32633"):
    geoms = boxes(crs)
    geoms.insert(2, bad)
    frame = gpd.GeoDataFrame({"name": [f"n{i}" for i in range(5)]}, geometry=geoms, crs=crs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # GDAL on the odd geometries
        frame.to_file(path, driver=DRIVERS[path.suffix[1:]])
    return path


def _check_written(path, bad):
    """The file does hold the bad feature (so the test tests what it says)."""
    _, _, wkb, fields = pyogrio.raw.read(path, return_fids=True)
    (k,) = np.flatnonzero(fields[0] == "n2")
    if bad == "null" or (bad == "empty" and path.suffix == ".shp"):
        assert wkb[k] is None
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        geom = shapely.from_wkb(wkb[k])
    if bad == "nan":
        assert np.isnan(shapely.get_coordinates(geom)).any()
    else:
        assert geom.equals_exact(BAD[bad], 0)


@pytest.mark.parametrize(("ext", "bad"), CASES)
def test_bad_feature_fails_alone(tmp_path, ext, bad):
    path = write_layer(tmp_path / f"in.{ext}", BAD[bad])
    _check_written(path, bad)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,geojson", "--id-field", "name")
    assert res.exit_code == 1
    lines = [line for line in res.stderr.splitlines() if line]
    assert len(lines) == 1, lines
    assert "error:" in lines[0] and str(path) in lines[0]
    shp_empty = ext == "shp" and bad == "empty"  # a Shapefile reads it back as null
    assert MESSAGES["null" if shp_empty else bad] in lines[0]
    good = ["n0", "n1", "n3", "n4"]
    assert files(out) == sorted(
        [f"in.{n}.axis.json" for n in good] + ["in.centerlines.geojson", "in.shapes.geojson"]
    )
    shapes = json.loads((out / "in.shapes.geojson").read_text())
    # in layer order (a FlatGeobuf's spatial index sorts its features)
    assert sorted(f["properties"]["name"] for f in shapes["features"]) == good


def test_self_intersecting_ring_is_repaired_with_a_warning(tmp_path):
    bowtie = shapely.Polygon(
        [(506000, 6e6), (508000, 6e6 + 300), (508000, 6e6), (506000, 6e6 + 300)]
    )
    path = write_layer(tmp_path / "in.gpkg", bowtie)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis", "--id-field", "name")
    assert res.exit_code == 0
    (line,) = res.stderr.splitlines()
    assert "warning:" in line and "repaired with shapely.make_valid" in line
    assert len(files(out)) == 5


def test_lonlat_layer_isolates_and_measures_in_metres(tmp_path):
    path = write_layer(tmp_path / "ll.gpkg", BAD["line"], crs="EPSG:4326")
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "gpkg", "--id-field", "name")
    assert res.exit_code == 1 and len(res.stderr.splitlines()) == 1
    shapes = gpd.read_file(out / "ll.gpkg", layer="shapes")
    assert list(shapes["name"]) == ["n0", "n1", "n3", "n4"]
    assert shapes.crs.to_epsg() == 4326
    # 0.02 degrees x 0.003 degrees at 50 N: about 1430 m x 334 m
    assert shapes["area_m2"].to_numpy() == pytest.approx(1430.6 * 333.6, rel=0.01)


def test_batch_isolates_a_bad_feature(tmp_path):
    path = write_layer(tmp_path / "in.gpkg", BAD["nan"])
    out = tmp_path / "out"
    res = invoke("batch", path, "-o", out, "-f", "axis", "-j", "1", "--id-field", "name")
    assert res.exit_code == 1
    errors = [line for line in res.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and "NaN" in errors[0]
    with open(out / "manifest.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert sorted((r["shape"], r["status"]) for r in rows) == [
        ("n0", "ok"),
        ("n1", "ok"),
        ("n2", "failed"),
        ("n3", "ok"),
        ("n4", "ok"),
    ]
    assert len(files(out)) == 5  # four axis files and the manifest
