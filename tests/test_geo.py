"""GeoDataFrames in and out: columns, CRS, metres for lon/lat data (the ``geo`` extra)."""

import math

import numpy as np
import pytest
import shapely

gpd = pytest.importorskip("geopandas")
pytest.importorskip("pyproj")

from medial_denoise.geo import denoise_geodataframe  # noqa: E402
from medial_denoise.geo.crs import local_projection, unit_suffix  # noqa: E402

L, W = 2000.0, 200.0  # a strip L x W metres in UTM 33N
X0, Y0 = 500000.0, 5500000.0


def strip(crs="EPSG:32633"):
    geom = shapely.segmentize(shapely.box(X0, Y0, X0 + L, Y0 + W), 10.0)
    utm = gpd.GeoDataFrame(
        {"name": ["strip"], "depth": [3.5]}, geometry=[geom], crs="EPSG:32633", index=["s"]
    )
    return utm if crs == "EPSG:32633" else utm.to_crs(crs)


def middle(lines):
    """The branches along the strip's middle, where the width is the strip's."""
    return lines[lines.filter(like="width_mean").iloc[:, 0] > 0.9 * W]


@pytest.mark.parametrize("crs", ["EPSG:32633", "EPSG:4326"])
def test_strip_has_its_known_centreline_length_and_width(crs):
    lines, shapes = denoise_geodataframe(strip(crs), threshold=0.01)
    mid = middle(lines)
    # The medial axis of an L x W rectangle: a middle segment of length L - W, radius W / 2.
    assert mid["length_m"].sum() == pytest.approx(L - W, rel=0.01)
    assert mid["width_mean_m"].to_numpy() == pytest.approx(W, rel=0.01)
    # The four corner branches run towards the corners, W / sqrt(2) long at most.
    corners = lines[lines["width_mean_m"] <= 0.9 * W]
    assert len(corners) == 4
    assert (corners["length_m"] <= W / math.sqrt(2) * 1.01).all()
    assert shapes["area_m2"].iloc[0] == pytest.approx(L * W, rel=0.01)


def test_lonlat_lengths_match_the_projected_ones_within_one_percent():
    utm = denoise_geodataframe(strip(), threshold=0.01)
    lonlat = denoise_geodataframe(strip("EPSG:4326"), threshold=0.01)
    assert lonlat.unit == utm.unit == "m"
    for col in ("length_m", "width_mean_m"):
        a, b = middle(utm.centerlines)[col].sum(), middle(lonlat.centerlines)[col].sum()
        assert b == pytest.approx(a, rel=0.01)
    assert lonlat.shapes["area_m2"].iloc[0] == pytest.approx(L * W, rel=0.01)


@pytest.mark.parametrize("crs", ["EPSG:32633", "EPSG:4326"])
def test_columns_index_and_crs_are_carried_over(crs):
    gdf = strip(crs)
    before = gdf.copy()
    lines, shapes = denoise_geodataframe(gdf, threshold=0.01)
    assert lines.crs == gdf.crs and shapes.crs == gdf.crs
    assert set(lines.index) == {"s"} and list(shapes.index) == ["s"]
    assert (lines["name"] == "strip").all() and (lines["depth"] == 3.5).all()
    assert list(lines.columns[:2]) == ["name", "depth"]
    assert {"object", "branch", "restored", "width_min_m", "width_max_m"} <= set(lines.columns)
    assert (lines["width_min_m"] <= lines["width_mean_m"]).all()
    assert (lines["width_mean_m"] <= lines["width_max_m"]).all()
    assert lines["restored"].between(0, 1).all()
    # Geometry back in the input CRS: inside (a hair around) the input polygon.
    outline = gdf.geometry.iloc[0]
    tol = 1e-6 if gdf.crs.is_geographic else 0.1
    assert lines.geometry.within(outline.buffer(tol)).all()
    assert shapes.geometry.iloc[0].symmetric_difference(outline).area < 0.02 * outline.area
    from geopandas.testing import assert_geodataframe_equal

    assert_geodataframe_equal(gdf, before)  # input not modified


@pytest.mark.parametrize("name", ["geom", "the_geom", "geometry"])
def test_the_geometry_column_keeps_its_name(name):
    # A GeoPackage read by geopandas may name it "geom", a PostGIS table "the_geom".
    gdf = strip().rename_geometry(name) if name != "geometry" else strip()
    res = denoise_geodataframe(gdf, threshold=0.01)
    for out in (res.centerlines, res.shapes):
        assert out.geometry.name == name and name in out.columns
        assert "geometry" not in out.columns or name == "geometry"
        assert out.crs == gdf.crs and out.geometry.notna().all()
    assert res.shapes.geometry.iloc[0].symmetric_difference(gdf.geometry.iloc[0]).area < (
        0.02 * gdf.geometry.iloc[0].area
    )


def test_geoseries_without_crs_uses_unsuffixed_columns():
    series = gpd.GeoSeries([shapely.box(0, 0, 100, 10), shapely.box(0, 50, 40, 60)])
    res = denoise_geodataframe(series)
    assert res.unit == "" and res.centerlines.crs is None
    assert {"length", "width_mean", "width_min", "width_max"} <= set(res.centerlines.columns)
    assert sorted(set(res.centerlines.index)) == [0, 1]
    assert len(res.results) == 2 and res.shapes["area"].to_numpy() == pytest.approx(
        [1000, 400], rel=0.02
    )


def test_absolute_threshold_is_in_square_metres_for_lonlat():
    # 1 % of the strip's area as an absolute threshold gives the same axis in both CRSs.
    a = denoise_geodataframe(strip(), threshold_area=0.01 * L * W)
    b = denoise_geodataframe(strip("EPSG:4326"), threshold_area=0.01 * L * W)
    assert len(a.centerlines) == len(b.centerlines)


def test_results_are_deterministic():
    a = denoise_geodataframe(strip("EPSG:4326"))
    b = denoise_geodataframe(strip("EPSG:4326"))
    from geopandas.testing import assert_geodataframe_equal

    assert_geodataframe_equal(a.centerlines, b.centerlines)
    assert a.centerlines.geometry.to_wkb().equals(b.centerlines.geometry.to_wkb())


@pytest.mark.parametrize(
    ("geometry", "message"),
    [
        (None, "no geometry"),
        (shapely.LineString([(0, 0), (1, 1)]), "LineString"),
        (shapely.Polygon(), "empty"),
    ],
)
def test_bad_rows_are_named(geometry, message):
    gdf = gpd.GeoDataFrame(
        {"k": [1, 2]}, geometry=[shapely.box(0, 0, 10, 10), geometry], index=["ok", "bad"]
    )
    with pytest.raises(ValueError, match=rf"row 'bad'.*{message}|{message}.*row 'bad'"):
        denoise_geodataframe(gdf)


def test_not_a_geodataframe_is_refused():
    with pytest.raises(TypeError, match="GeoDataFrame"):
        denoise_geodataframe([shapely.box(0, 0, 1, 1)])


def test_local_projection_round_trips_and_keeps_distances():
    box = shapely.box(10.0, 60.0, 10.2, 60.1)
    p = local_projection(box, "EPSG:4326")
    back = p.inverse(p.forward(box))
    assert np.allclose(shapely.get_coordinates(back), shapely.get_coordinates(box), atol=1e-9)
    # 0.1 degree of latitude is about 11.1 km (WGS 84 meridian arc near 60 N: 11 131 m).
    side = p.forward(shapely.LineString([(10.1, 60.0), (10.1, 60.1)])).length
    assert side == pytest.approx(11131, rel=2e-3)


@pytest.mark.parametrize(
    ("crs", "suffix"),
    [("EPSG:32633", "m"), ("EPSG:4326", "deg"), ("EPSG:2263", "ftUS"), (None, "")],
)
def test_unit_suffix(crs, suffix):
    assert unit_suffix(crs) == suffix


def test_lakes(lakes_path):
    lakes = gpd.read_file(lakes_path, rows=slice(0, 6))
    res = denoise_geodataframe(lakes, threshold=0.01)
    assert res.unit == "m" and res.centerlines.crs == lakes.crs
    assert set(res.centerlines.index) == set(lakes.index)
    assert (res.centerlines["name"].notna()).any()
    # Widths in metres: a lake is wider than 10 m and narrower than 1000 km.
    assert res.centerlines["width_max_m"].between(10, 1e6).all()
    # area_m2 is the geodesic area of the shape written back in lon/lat (within 0.5 %),
    # and within 10 % of the input's (denoising moves the outline a little).
    geod = lakes.crs.get_geod()
    for k, (geom, shape) in enumerate(zip(lakes.geometry, res.shapes.geometry, strict=True)):
        area = abs(geod.geometry_area_perimeter(shape)[0])
        assert res.shapes["area_m2"].iloc[k] == pytest.approx(area, rel=0.005)
        assert area == pytest.approx(abs(geod.geometry_area_perimeter(geom)[0]), rel=0.1)


def test_fast_local_projection_equals_pyprojs_projected_crs():
    import pyproj
    from pyproj.crs import ProjectedCRS
    from pyproj.crs.coordinate_operation import AzimuthalEquidistantConversion

    crs = pyproj.CRS("EPSG:4326")
    box = shapely.segmentize(shapely.box(10.0, 50.0, 11.0, 51.0), 0.05)
    local = ProjectedCRS(
        conversion=AzimuthalEquidistantConversion(
            latitude_natural_origin=50.5, longitude_natural_origin=10.5
        ),
        geodetic_crs=crs.geodetic_crs,
    )
    x, y = pyproj.Transformer.from_crs(crs, local, always_xy=True).transform(
        *shapely.get_coordinates(box).T
    )
    ours = shapely.get_coordinates(local_projection(box, crs).forward(box))
    assert np.abs(ours - np.column_stack([x, y])).max() < 1e-6  # metres


def test_local_projection_of_a_non_greenwich_crs_round_trips():
    box = shapely.box(0.5, 50.0, 0.6, 50.1)  # NTF (Paris), in grads from Paris
    p = local_projection(box, "EPSG:4807")
    back = p.inverse(p.forward(box))
    assert np.allclose(shapely.get_coordinates(back), shapely.get_coordinates(box), atol=1e-9)
    assert p.forward(box).area > 0
