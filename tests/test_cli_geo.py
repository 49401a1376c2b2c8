"""GIS files on the command line: GeoPackage, Shapefile, FlatGeobuf, GeoTIFF (``geo`` extra)."""

import inspect
import json
from pathlib import Path

import numpy as np
import pytest
import shapely
from click.testing import CliRunner

from medial_denoise.cli import main
from medial_denoise.io.georef import PIXEL_CRS_WKT

gpd = pytest.importorskip("geopandas")
pyogrio = pytest.importorskip("pyogrio")
pytest.importorskip("pyproj")


def invoke(*args):
    kwargs = (
        {"mix_stderr": False} if "mix_stderr" in inspect.signature(CliRunner).parameters else {}
    )
    result = CliRunner(**kwargs).invoke(main, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result


def files(folder):
    return sorted(p.name for p in Path(folder).iterdir()) if Path(folder).exists() else []


def lakes_frame(crs="EPSG:32633"):
    """Two rectangles in metres: 1000 x 100 and 400 x 200."""
    return gpd.GeoDataFrame(
        {"name": ["long one", "short/one"], "depth": [3, 7]},
        geometry=[shapely.box(0, 0, 1000, 100), shapely.box(0, 500, 400, 700)],
        crs=crs,
    )


@pytest.fixture
def gpkg(tmp_path):
    path = tmp_path / "lakes.gpkg"
    lakes_frame().to_file(path, layer="lakes", driver="GPKG")
    return path


def test_gpkg_round_trip(gpkg, tmp_path):
    out = tmp_path / "out"
    res = invoke("denoise", gpkg, "-o", out, "-f", "gpkg,geojson", "-t", "1%")
    assert res.exit_code == 0, res.stderr
    assert files(out) == ["lakes.centerlines.geojson", "lakes.gpkg", "lakes.shapes.geojson"]
    layers = sorted(str(name) for name, _ in pyogrio.list_layers(out / "lakes.gpkg"))
    assert layers == ["centerlines", "shapes"]
    lines = gpd.read_file(out / "lakes.gpkg", layer="centerlines")
    shapes = gpd.read_file(out / "lakes.gpkg", layer="shapes")
    assert lines.crs.to_epsg() == 32633 and shapes.crs.to_epsg() == 32633
    assert list(shapes["name"]) == ["long one", "short/one"]
    assert list(shapes["feature"]) == ["lakes.1", "lakes.2"]  # GeoPackage feature ids
    assert set(lines["name"]) == {"long one", "short/one"}
    assert lines["depth"].dtype.kind == "i"
    # The long rectangle's middle: 900 m long, 100 m wide (the axis of a 1000 x 100 box).
    mid = lines[(lines["name"] == "long one") & (lines["width_mean_m"] > 90)]
    assert mid["length_m"].sum() == pytest.approx(900, rel=0.01)
    assert shapes["area_m2"].to_numpy() == pytest.approx([1e5, 8e4], rel=0.01)
    # The GeoJSON collections hold the same rows.
    doc = json.loads((out / "lakes.centerlines.geojson").read_text())
    assert len(doc["features"]) == len(lines)
    assert doc["crs"]["properties"]["name"] == "EPSG:32633"
    assert doc["coordinate_system"] == "map"
    # The output reads back as an input (its shapes layer).
    again = tmp_path / "again"
    res = invoke("denoise", out / "lakes.gpkg", "--layer", "shapes", "-o", again, "-f", "gpkg")
    assert res.exit_code == 0, res.stderr
    assert len(gpd.read_file(again / "lakes.gpkg", layer="shapes")) == 2


@pytest.mark.parametrize(
    ("values", "read_back"),
    [
        ([2**70, 1], [str(2**70), "1"]),  # beyond GDAL's 64-bit integers: text, every digit
        ([-(2**63) - 1, None], [str(-(2**63) - 1), None]),
        ([2**63 - 1, -(2**63)], [2**63 - 1, -(2**63)]),  # the int64 range stays integer
    ],
    ids=["2**70", "below-int64", "int64-bounds"],
)
def test_gpkg_holds_integer_properties_beyond_64_bits(tmp_path, values, read_back):
    # a GeoJSON property of 2**70 failed the whole input: "internal error (OverflowError:
    # Python int too large to convert to C long)"
    features = [
        {"type": "Feature", "properties": {"code": v}, "geometry": shapely.geometry.mapping(g)}
        for v, g in zip(values, lakes_frame().geometry, strict=True)
    ]
    path = tmp_path / "codes.geojson"
    crs = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}
    path.write_text(json.dumps({"type": "FeatureCollection", "crs": crs, "features": features}))
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "gpkg,geojson")
    assert res.exit_code == 0, res.stderr
    shapes = gpd.read_file(out / "codes.gpkg", layer="shapes")
    got = [None if v is None or v != v else v for v in shapes["code"].tolist()]
    assert got == read_back
    doc = json.loads((out / "codes.shapes.geojson").read_text())
    assert [f["properties"]["code"] for f in doc["features"]] == values  # GeoJSON: exact


def test_gpkg_output_is_deterministic(gpkg, tmp_path):
    for name in ("a", "b"):
        assert invoke("denoise", gpkg, "-o", tmp_path / name, "-f", "gpkg").exit_code == 0
    assert (tmp_path / "a/lakes.gpkg").read_bytes() == (tmp_path / "b/lakes.gpkg").read_bytes()


def test_split_writes_per_feature_files(gpkg, tmp_path):
    out = tmp_path / "out"
    res = invoke("denoise", gpkg, "-o", out, "-f", "geojson,gpkg", "--split")
    assert res.exit_code == 0, res.stderr
    assert files(out) == [
        "lakes.1.axis.geojson", "lakes.1.gpkg", "lakes.2.axis.geojson", "lakes.2.gpkg"
    ]  # fmt: skip


def test_id_field_names_the_outputs(gpkg, tmp_path):
    out = tmp_path / "out"
    res = invoke("denoise", gpkg, "-o", out, "-f", "axis", "--id-field", "name")
    assert res.exit_code == 0, res.stderr
    assert files(out) == ["lakes.long_one.axis.json", "lakes.short_one.axis.json"]
    res = invoke("denoise", gpkg, "-o", tmp_path / "bad", "-f", "axis", "--id-field", "nope")
    assert res.exit_code == 1
    assert res.stderr.count("\n") == 1 and "'nope'" in res.stderr and "depth, name" in res.stderr
    assert files(tmp_path / "bad") == []


def test_several_layers_need_layer(gpkg, tmp_path):
    lakes_frame().iloc[:1].to_file(gpkg, layer="other", driver="GPKG")
    out = tmp_path / "out"
    res = invoke("denoise", gpkg, "-o", out, "-f", "axis")
    assert res.exit_code == 1 and res.stderr.count("\n") == 1
    assert "2 layers (lakes, other)" in res.stderr and "--layer" in res.stderr
    res = invoke("denoise", gpkg, "-o", out, "-f", "axis", "--layer", "missing")
    assert res.exit_code == 1 and "no layer 'missing'" in res.stderr
    assert files(out) == []
    res = invoke("denoise", gpkg, "-o", out, "-f", "axis", "--layer", "other")
    assert res.exit_code == 0 and files(out) == ["lakes.1.axis.json"]


@pytest.mark.parametrize(
    ("driver", "suffix"), [("ESRI Shapefile", ".shp"), ("FlatGeobuf", ".fgb")]
)
def test_shapefile_and_flatgeobuf_are_read(tmp_path, driver, suffix):
    path = tmp_path / f"lakes{suffix}"
    lakes_frame().to_file(path, driver=driver)
    out = tmp_path / "out"
    res = invoke("-v", "denoise", path, "-o", out, "-f", "gpkg")
    assert res.exit_code == 0, res.stderr
    assert "read by the ogr reader" in res.stderr
    shapes = gpd.read_file(out / "lakes.gpkg", layer="shapes")
    assert sorted(shapes["name"]) == ["long one", "short/one"] and shapes.crs.to_epsg() == 32633


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"SQLite format 3\x00" + b"\x00" * 200, "cannot open"),
        ("points", "is a Point; only Polygon, MultiPolygon"),
        ("empty", "has no features"),
    ],
)
def test_bad_vector_files_fail_in_one_line(tmp_path, content, message):
    path = tmp_path / "bad.gpkg"
    if content == "points":
        gpd.GeoDataFrame(geometry=[shapely.Point(0, 0)], crs=4326).to_file(path)
    elif content == "empty":
        lakes_frame().iloc[:0].to_file(path)
    else:
        path.write_bytes(content)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "gpkg,geojson")
    assert res.exit_code == 1
    assert res.stderr.count("\n") == 1 and str(path) in res.stderr and message in res.stderr
    assert files(out) == []


def test_lonlat_geojson_gpkg_is_in_metres_like_the_projected_input(tmp_path, gpkg):
    path = tmp_path / "ll.geojson"
    lakes_frame().to_crs(4326).to_file(path, driver="GeoJSON")
    out = tmp_path / "out"
    assert invoke("denoise", path, gpkg, "-o", out, "-f", "gpkg").exit_code == 0
    lines = gpd.read_file(out / "ll.gpkg", layer="centerlines")
    assert lines.crs.equals(gpd.GeoSeries(crs="OGC:CRS84").crs)
    assert "length_m" in lines and "width_mean_m" in lines and "length_deg" not in lines
    utm = gpd.read_file(out / "lakes.gpkg", layer="centerlines")
    for frame in (lines, utm):  # the longest branch of each rectangle: 900 m and 200 m
        longest = frame.sort_values("length_m").groupby("name").tail(1).set_index("name")
        assert longest.loc["long one", "length_m"] == pytest.approx(900, rel=5e-3)
        assert longest.loc["long one", "width_mean_m"] == pytest.approx(100, rel=5e-3)
    assert len(lines) == len(utm)
    # UTM distances there (500 km west of the zone's meridian) are scaled by k ~ 1.0027;
    # the local projection measures on the ground
    import pyproj

    lon, lat = lines.union_all().centroid.coords[0]
    k = pyproj.Proj("EPSG:32633").get_factors(lon, lat).meridional_scale
    assert 1.002 < k < 1.004
    assert sorted(lines["length_m"]) == pytest.approx(sorted(utm["length_m"] / k), rel=5e-4)
    # its geometry is back in lon/lat, on the UTM rectangles
    back = lines.to_crs(32633)
    assert back.total_bounds == pytest.approx(utm.total_bounds, abs=1.0)


def test_planar_keeps_lonlat_in_degrees(tmp_path):
    path = tmp_path / "ll.geojson"
    lakes_frame().to_crs(4326).to_file(path, driver="GeoJSON")
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "gpkg,axis", "--planar").exit_code == 0
    lines = gpd.read_file(out / "ll.gpkg", layer="centerlines")
    assert "length_deg" in lines and "width_mean_deg" in lines
    assert lines["length_deg"].max() < 0.02  # 900 m is about 0.008 degrees there
    assert "local_projection" not in json.loads((out / "ll.0.axis.json").read_text())


def test_plain_image_geojson_says_pixels(tmp_path):
    from PIL import Image

    mask = np.zeros((40, 60), dtype=np.uint8)
    mask[10:30, 8:46] = 255
    Image.fromarray(mask).save(tmp_path / "rect.png")
    out = tmp_path / "out"
    assert invoke("denoise", tmp_path / "rect.png", "-o", out, "-f", "geojson,gpkg").exit_code == 0
    doc = json.loads((out / "rect.axis.geojson").read_text())
    assert doc["crs"]["properties"]["name"] == PIXEL_CRS_WKT
    info = pyogrio.read_info(out / "rect.axis.geojson")
    assert info["crs"] is not None and "4326" not in info["crs"] and "pixel" in info["crs"]
    lines = gpd.read_file(out / "rect.gpkg", layer="centerlines")
    assert lines.crs is None and "width_mean_px" in lines


class TestGeoTIFF:
    rasterio = pytest.importorskip("rasterio")
    SIZE = 10.0  # metres per pixel
    ORIGIN = (500000.0, 5600000.0)

    def write(self, path, *, crs="EPSG:32633", transform=None):
        from rasterio.transform import Affine

        data = np.zeros((40, 120), dtype=np.uint8)
        data[10:30, 10:110] = 1  # 100 x 20 pixels: 1000 m x 200 m
        data[0, 0] = 255  # nodata: not object
        x0, y0 = self.ORIGIN
        transform = transform or Affine(self.SIZE, 0, x0, 0, -self.SIZE, y0)
        with self.rasterio.open(
            path, "w", driver="GTiff", width=120, height=40, count=1, dtype="uint8",
            crs=crs, transform=transform, nodata=255,
        ) as dst:  # fmt: skip
            dst.write(data, 1)
        return path

    def test_vector_outputs_are_in_map_coordinates(self, tmp_path):
        path = self.write(tmp_path / "water.tif")
        out = tmp_path / "out"
        res = invoke("-v", "denoise", path, "-o", out, "-f", "geojson,gpkg,mask", "-t", "1%")
        assert res.exit_code == 0, res.stderr
        assert "read by the geotiff reader" in res.stderr
        x0, y0 = self.ORIGIN
        footprint = shapely.box(x0 + 100, y0 - 300, x0 + 1100, y0 - 100)  # the object, in m
        doc = json.loads((out / "water.axis.geojson").read_text())
        assert doc["coordinate_system"] == "map"
        assert doc["crs"]["properties"]["name"] == "EPSG:32633"
        (shape,) = [f for f in doc["features"] if f["properties"]["kind"] == "shape"]
        geom = shapely.geometry.shape(shape["geometry"])
        assert geom.symmetric_difference(footprint).area < 0.02 * footprint.area
        assert shapely.geometry.shape(doc["features"][0]["geometry"]).within(footprint)
        widths = [f["properties"]["width_mean"] for f in doc["features"][:-1]]
        assert max(widths) == pytest.approx(200, rel=0.05)  # 20 pixels of 10 m
        lines = gpd.read_file(out / "water.gpkg", layer="centerlines")
        assert lines.crs.to_epsg() == 32633
        mid = lines[lines["width_mean_m"] > 180]
        assert mid["length_m"].sum() == pytest.approx(800, rel=0.03)
        assert lines.geometry.within(footprint).all()

    def test_plain_tiff_is_still_an_image(self, tmp_path):
        from PIL import Image

        mask = np.zeros((40, 60), dtype=np.uint8)
        mask[10:30, 8:46] = 255
        Image.fromarray(mask).save(tmp_path / "plain.tif")
        res = invoke("-v", "denoise", tmp_path / "plain.tif", "-o", tmp_path / "o", "-f", "axis")
        assert res.exit_code == 0 and "read by the image reader" in res.stderr

    def test_rotated_pixels_fail_in_one_line(self, tmp_path):
        from rasterio.transform import Affine

        path = self.write(tmp_path / "rot.tif", transform=Affine(10, 2, 0, 2, -10, 0))
        res = invoke("denoise", path, "-o", tmp_path / "out", "-f", "geojson")
        assert res.exit_code == 1 and res.stderr.count("\n") == 1
        assert "not square and axis-aligned" in res.stderr and str(path) in res.stderr
        assert files(tmp_path / "out") == []


def test_legacy_crs_member_of_geojson_is_kept(tmp_path):
    frame = lakes_frame().to_crs(3857)
    doc = json.loads(frame.to_json())
    doc["crs"] = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::3857"}}
    path = tmp_path / "merc.geojson"
    path.write_text(json.dumps(doc))
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "gpkg,geojson").exit_code == 0
    lines = gpd.read_file(out / "merc.gpkg", layer="centerlines")
    assert lines.crs.to_epsg() == 3857 and "length_m" in lines
    collected = json.loads((out / "merc.centerlines.geojson").read_text())
    assert collected["crs"] == doc["crs"]
