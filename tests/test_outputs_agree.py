"""Each output file, opened as its user opens it, against the result it was written from."""

import json

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.io import InputShape, write_outputs


def annulus_mask(r_in, r_out):
    n = 2 * r_out + 20
    yy, xx = np.mgrid[:n, :n]
    d = np.hypot(yy - n / 2, xx - n / 2)
    return (d < r_out) & (d >= r_in)


def annulus_polygon(r_in, r_out):
    return shapely.Point(0, 0).buffer(r_out, 64).difference(shapely.Point(0, 0).buffer(r_in, 64))


RINGS = {
    "mask 30-40": lambda: InputShape("ring", annulus_mask(30, 40), "mask"),
    "mask 50-80": lambda: InputShape("ring", annulus_mask(50, 80), "mask"),
    "polygon 20-35": lambda: InputShape("ring", annulus_polygon(20, 35), "geometry"),
}


@pytest.mark.parametrize("case", sorted(RINGS))
def test_axis_geojson_widths_are_the_branch_tables(tmp_path, case):
    # A loop around a hole is a closed LineString whose first node is repeated at its end;
    # its width_mean counted that node twice, so joining STEM.axis.geojson to
    # STEM.branches.csv on `branch` gave another width than the CSV's.
    shape = RINGS[case]()
    res = md.denoise(shape.data)
    (path,) = write_outputs(res, shape, tmp_path, formats="geojson")
    lines = [
        f for f in json.loads(path.read_text())["features"] if f["properties"]["kind"] == "axis"
    ]
    table = res.branch_table()
    assert len(lines) == len(table) and "cycle" in set(table["type"])
    for f, (_, row) in zip(lines, table.iterrows(), strict=True):
        p = f["properties"]
        distinct = list(dict.fromkeys(p["nodes"]))  # a ring's first node once
        assert p["branch"] == row["branch"] and len(distinct) == row["nodes"]
        widths = 2 * res.radii[distinct]
        assert p["width_mean"] == pytest.approx(widths.mean(), rel=1e-12)
        assert p["width_mean"] == pytest.approx(row["width_mean"], rel=1e-12)
        assert (p["width_min"], p["width_max"]) == (row["width_min"], row["width_max"])


@pytest.fixture(scope="module")
def mixed_collection(tmp_path_factory):
    """A projected FeatureCollection of one Polygon (with a hole) and one MultiPolygon."""
    gpd = pytest.importorskip("geopandas")
    pytest.importorskip("pyogrio")
    tmp = tmp_path_factory.mktemp("mixed")
    plate = shapely.Polygon(
        [(0, 0), (2000, 0), (2000, 300), (0, 300)],
        [[(900, 100), (1100, 100), (1100, 200), (900, 200)]],
    )
    pair = shapely.MultiPolygon(
        [shapely.box(3000, 0, 3400, 1200), shapely.box(3600, 0, 4800, 200)]
    )
    frame = gpd.GeoDataFrame({"name": ["plate", "pair"]}, geometry=[plate, pair], crs="EPSG:32633")
    path = tmp / "mixed.geojson"
    frame.to_file(path, driver="GeoJSON")
    out = tmp / "out"
    from click.testing import CliRunner

    from medial_denoise.cli import main

    result = CliRunner().invoke(main, ["denoise", str(path), "-o", str(out), "-f", "geojson,gpkg"])
    assert result.exit_code == 0, result.output
    return frame, out


@pytest.mark.parametrize(
    ("name", "layer"), [("mixed.shapes.geojson", None), ("mixed.gpkg", "shapes")]
)
def test_shapes_layer_has_one_geometry_type(mixed_collection, name, layer):
    # shapes.geojson wrote a one-part shape as a Polygon and a two-part one as a
    # MultiPolygon: OGR (QGIS, ogr2ogr) saw a layer of type Unknown, while the GeoPackage's
    # shapes layer is MultiPolygon.
    import pyogrio

    frame, out = mixed_collection
    info = pyogrio.read_info(out / name, layer=layer)
    assert info["geometry_type"] == "MultiPolygon"
    assert info["crs"] == "EPSG:32633" and info["features"] == len(frame)
    shapes = pyogrio.read_dataframe(out / name, layer=layer)
    for (_, row), geom in zip(shapes.iterrows(), frame.geometry, strict=True):
        res = md.denoise(geom)
        assert row.geometry.geom_type == "MultiPolygon"
        assert row.geometry.symmetric_difference(res.geometry).area <= 1e-9 * res.geometry.area
        assert row["area_m2"] == pytest.approx(res.geometry.area, rel=1e-12)


@pytest.mark.parametrize(
    ("driver", "suffix"),
    [("GPKG", "gpkg"), ("ESRI Shapefile", "shp"), ("FlatGeobuf", "fgb"), ("GeoJSON", "geojson")],
)
def test_split_axis_geojson_of_a_projected_layer_names_its_crs(tmp_path, driver, suffix):
    # A layer in UTM gave STEM.ID.axis.geojson with no crs member: GDAL and QGIS read its
    # metres as longitude and latitude (EPSG:4326), far off the map.
    gpd = pytest.importorskip("geopandas")
    pyogrio = pytest.importorskip("pyogrio")
    from click.testing import CliRunner

    from medial_denoise.cli import main
    from medial_denoise.io import read_axis_json

    geom = shapely.box(500000, 5000000, 502000, 5000300)
    path = tmp_path / f"layer.{suffix}"
    gpd.GeoDataFrame({"name": ["strip"]}, geometry=[geom], crs="EPSG:32633").to_file(
        path, driver=driver
    )
    out = tmp_path / "out"
    args = ["denoise", str(path), "-o", str(out), "-f", "axis,geojson,gpkg", "--split"]
    assert CliRunner().invoke(main, args).exit_code == 0
    (written,) = out.glob("*.axis.geojson")
    assert pyogrio.read_info(written)["crs"] == "EPSG:32633"
    lines = pyogrio.read_dataframe(written)
    res = md.denoise(geom)
    shape = lines.geometry[lines["kind"] == "shape"].item()
    assert shape.symmetric_difference(res.geometry).area <= 1e-9 * res.geometry.area
    # Reloaded from its axis JSON, it is written again byte for byte; so is the GeoPackage,
    # which came out with no CRS and unit-less columns (length, not length_m).
    saved = read_axis_json(written.with_name(written.name.replace(".axis.geojson", ".axis.json")))
    formats = "axis,geojson,gpkg"
    for again in write_outputs(saved.result, saved.shape, tmp_path / "again", formats=formats):
        assert again.read_bytes() == (out / again.name).read_bytes(), again.name


def utm_geotiff_outputs(tmp_path, grid, pixel, extra=()):
    """Write `grid` as a UTM GeoTIFF of `pixel` m pixels, run the CLI on it; the out folder."""
    rasterio = pytest.importorskip("rasterio")
    pytest.importorskip("pyogrio")
    from click.testing import CliRunner
    from rasterio.transform import Affine

    from medial_denoise.cli import main

    path = tmp_path / "in.tif"
    transform = Affine(pixel, 0.0, 500000.0, 0.0, -pixel, 5001000.0)
    profile = dict(driver="GTiff", height=grid.shape[0], width=grid.shape[1], count=1)
    with rasterio.open(
        path, "w", crs="EPSG:32633", transform=transform, dtype="uint8", **profile
    ) as dst:
        dst.write(grid, 1)
    out = tmp_path / "out"
    args = ["denoise", str(path), "-o", str(out), "-f", "axis,geojson,gpkg,branches", *extra]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    return out


@pytest.mark.parametrize("labels", [False, True])
@pytest.mark.parametrize("pixel", [10.0, 0.5])
def test_projected_geotiff_reloaded_stays_on_the_map(tmp_path, pixel, labels):
    # STEM.axis.json of a GeoTIFF in UTM kept neither its CRS nor its affine: reloaded and
    # written again, STEM.axis.geojson and STEM.gpkg came out in pixel numbers, labelled as
    # image pixels, instead of the map coordinates the first run wrote.
    pyogrio = pytest.importorskip("pyogrio")
    from medial_denoise.io import read_axis_json

    grid = np.zeros((60, 90), dtype=np.uint8)
    grid[10:50, 5:45] = 3
    grid[25:35, 45:85] = 3
    grid[22:30, 18:26] = 0  # a hole
    out = utm_geotiff_outputs(tmp_path, grid, pixel, ["--labels"] if labels else [])
    (axis_path,) = out.glob("*.axis.json")
    stem = axis_path.name.removesuffix(".axis.json")
    res = md.denoise(grid > 0)
    shapes = pyogrio.read_dataframe(out / f"{stem}.gpkg", layer="shapes")
    assert pyogrio.read_info(out / f"{stem}.gpkg", layer="shapes")["crs"] == "EPSG:32633"
    assert shapes.geometry.item().area == pytest.approx(res.geometry.area * pixel**2, rel=1e-9)
    assert shapes.total_bounds[0] >= 500000.0 and shapes.total_bounds[3] <= 5001000.0
    saved = read_axis_json(axis_path)
    assert saved.result == res
    again = write_outputs(saved.result, saved.shape, tmp_path / "again", formats="geojson,gpkg")
    for written in again:
        assert written.read_bytes() == (out / written.name).read_bytes(), written.name


@pytest.mark.parametrize("pixel", [10.0, 0.5])
def test_projected_geotiff_branch_table_is_in_map_units(tmp_path, pixel):
    # The result of a projected GeoTIFF is in pixels; STEM.axis.geojson and the GeoPackage
    # give its widths in the CRS's unit, but STEM.branches.csv kept pixels under the same
    # column names, so a join on `branch` gave widths 1 / pixel times those of the map.
    pyogrio = pytest.importorskip("pyogrio")
    from medial_denoise.io import read_axis_json

    grid = np.zeros((60, 90), dtype=np.uint8)
    grid[10:50, 5:45] = 1
    grid[25:35, 45:85] = 1
    out = utm_geotiff_outputs(tmp_path, grid, pixel)
    table = (out / "in.branches.csv").read_text().splitlines()
    header = table[0].split(",")
    rows = [dict(zip(header, line.split(","), strict=True)) for line in table[1:]]
    pixels = md.denoise(grid > 0).branch_table()
    lines = pyogrio.read_dataframe(out / "in.gpkg", layer="centerlines")
    features = json.loads((out / "in.axis.geojson").read_text())["features"]
    axis = [f["properties"] for f in features if f["properties"]["kind"] == "axis"]
    assert len(rows) == len(pixels) == len(lines) == len(axis) > 1
    for row, (_, px), (_, line), props in zip(
        rows, pixels.iterrows(), lines.iterrows(), axis, strict=True
    ):
        assert int(row["branch"]) == px["branch"] == line["branch"] == props["branch"]
        for name in ("length", "euclidean", "width_mean", "width_min", "width_max"):
            value = float(row[name])
            assert value == pytest.approx(px[name] * pixel, rel=1e-12)
            assert value == pytest.approx(line[f"{name}_m"], rel=1e-12)
        for name in ("width_mean", "width_min", "width_max"):
            assert float(row[name]) == pytest.approx(props[name], rel=1e-12)
    saved = read_axis_json(out / "in.axis.json")  # reloaded, the same table
    (again,) = write_outputs(saved.result, saved.shape, tmp_path / "again", formats="branches")
    assert again.read_bytes() == (out / "in.branches.csv").read_bytes()


def lonlat_box(lon0, lon1, lat0, lat1):
    return [[[lon0, lat0], [lon1, lat0], [lon1, lat1], [lon0, lat1], [lon0, lat0]]]


@pytest.mark.parametrize("lat", [10.0, -45.0])
def test_centerlines_layer_has_one_line_type_across_the_antimeridian(tmp_path, lat):
    # A lake crossing 180 degrees has its axis cut there (MultiLineStrings) beside other
    # features' LineStrings: centerlines.geojson mixed the two, a layer of type Unknown to
    # OGR, while the GeoPackage's centerlines layer came out MultiLineString.
    pyogrio = pytest.importorskip("pyogrio")
    pytest.importorskip("pyproj")
    from click.testing import CliRunner

    from medial_denoise.cli import main

    features = [
        {
            "type": "Feature",
            "properties": {"name": n},
            "geometry": {"type": "Polygon", "coordinates": c},
        }
        for n, c in [
            ("across", lonlat_box(179.6, -179.6, lat, lat + 0.3)),
            ("plain", lonlat_box(10.0, 10.5, lat, lat + 0.1)),
        ]
    ]
    path = tmp_path / "am.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    out = tmp_path / "out"
    args = ["denoise", str(path), "-o", str(out), "-f", "geojson,gpkg"]
    assert CliRunner().invoke(main, args).exit_code == 0
    lines = pyogrio.read_dataframe(out / "am.centerlines.geojson")
    layer = pyogrio.read_dataframe(out / "am.gpkg", layer="centerlines")
    kinds = set(lines.geom_type)
    assert kinds == {"MultiLineString"} == set(layer.geom_type)
    assert pyogrio.read_info(out / "am.centerlines.geojson")["geometry_type"] == "MultiLineString"
    assert len(lines) == len(layer)
    for a, b in zip(lines.geometry, layer.geometry, strict=True):
        assert a.equals_exact(b, 1e-12)
    # one of the lines is cut at the antimeridian, the others whole
    parts = shapely.get_num_geometries(lines.geometry.to_numpy())
    assert parts.max() >= 2 and parts.min() == 1
