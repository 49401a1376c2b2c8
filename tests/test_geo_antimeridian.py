"""Features across the antimeridian: unwrapped before projecting, cut again on output."""

import numpy as np
import pytest
import shapely

from medial_denoise.errors import GeometryError
from medial_denoise.geo.antimeridian import cut_at_antimeridian, unwrap_longitudes


def halves(lon_west=179.0, lon_east=-179.0):
    return shapely.MultiPolygon(
        [shapely.box(lon_west, 0, 180, 1), shapely.box(-180, 0, lon_east, 1)]
    )


@pytest.mark.parametrize(
    "geom",
    [
        shapely.box(10, 0, 11, 1),
        shapely.box(-180, -10, -170, 10),
        shapely.box(170, -10, 180, 10),
        shapely.MultiPolygon([shapely.box(0, 0, 1, 1), shapely.box(5, 0, 6, 1)]),
        shapely.box(0, 0, 10, 10).difference(shapely.box(2, 2, 3, 3)),
    ],
)
def test_continuous_features_are_returned_unchanged(geom):
    assert unwrap_longitudes(geom) is geom


@pytest.mark.parametrize(
    "geom",
    [
        halves(),
        # the same lake as one ring that jumps from 180 to -180 and back
        shapely.Polygon([(179, 0), (-179, 0), (-179, 1), (179, 1)]),
        # listed the other way round: first part on the west of the antimeridian
        shapely.MultiPolygon([shapely.box(-180, 0, -179, 1), shapely.box(179, 0, 180, 1)]),
    ],
)
def test_split_and_jumping_forms_give_one_polygon_two_degrees_wide(geom):
    out = unwrap_longitudes(geom)
    assert out.geom_type == "Polygon" and out.is_valid
    xmin, ymin, xmax, ymax = out.bounds
    assert xmax - xmin == pytest.approx(2.0) and (ymin, ymax) == (0.0, 1.0)
    assert abs((xmin + xmax) / 2) == pytest.approx(180.0)
    assert out.area == pytest.approx(2.0)


def test_a_hole_moves_with_its_polygon():
    outer = shapely.Polygon(
        [(179, 0), (-179, 0), (-179, 1), (179, 1)], [[(179.8, 0.4), (-179.8, 0.4), (-179.8, 0.6)]]
    )
    out = unwrap_longitudes(outer)
    assert len(out.interiors) == 1 and out.is_valid
    assert out.area == pytest.approx(2.0 - 0.5 * 0.4 * 0.2)


def test_parts_far_apart_are_brought_next_to_each_other():
    # an island group listed at 179 E and 181 E (= -179): within 2 degrees of each other
    geom = shapely.MultiPolygon([shapely.box(178, 0, 179, 1), shapely.box(-179, 0, -178, 1)])
    out = unwrap_longitudes(geom)
    assert out.geom_type == "MultiPolygon" and out.bounds[2] - out.bounds[0] == pytest.approx(4)


def test_a_ring_round_a_pole_is_refused():
    lon = np.linspace(-180, 180, 37)
    cap = shapely.Polygon([(x, 80.0) for x in lon] + [(180, 90), (-180, 90)])  # RFC 7946 form
    with pytest.raises(GeometryError, match="pole"):
        unwrap_longitudes(cap)


@pytest.mark.parametrize(
    ("geom", "expected"),
    [
        (shapely.LineString([(179, 0), (181, 0)]), [(179, 180), (-180, -179)]),
        (shapely.LineString([(-181, 0), (-179, 0)]), [(179, 180), (-180, -179)]),
        (shapely.box(179, 0, 181, 1), [(179, 180), (-180, -179)]),
        (shapely.LineString([(181, 0), (182, 0)]), [(-179, -178)]),
    ],
)
def test_cut_puts_each_part_in_range(geom, expected):
    out = cut_at_antimeridian(geom)
    parts = sorted((p.bounds[0], p.bounds[2]) for p in shapely.get_parts(out))
    assert parts == sorted(expected)
    if geom.geom_type == "LineString":
        assert shapely.length(out) == pytest.approx(shapely.length(geom))
    else:  # a polygon gains the cut edges
        assert shapely.area(out) == pytest.approx(shapely.area(geom))


def test_cut_leaves_geometry_in_range_unchanged():
    line = shapely.LineString([(-180, 0), (180, 0)])
    assert cut_at_antimeridian(line) is line


def test_unwrap_then_cut_gives_back_the_rfc_form():
    out = cut_at_antimeridian(unwrap_longitudes(halves()))
    assert out.geom_type == "MultiPolygon"
    assert out.normalize().equals(halves().normalize())


# --- the GeoDataFrame API ------------------------------------------------------------------


def test_geodataframe_across_the_antimeridian():
    gpd = pytest.importorskip("geopandas")
    pytest.importorskip("pyproj")
    from medial_denoise.geo import denoise_geodataframe

    # 0.2 x 0.02 degrees at 10 N, on the antimeridian and on the Greenwich meridian
    at_180 = shapely.MultiPolygon(
        [shapely.box(179.9, 10, 180, 10.02), shapely.box(-180, 10, -179.9, 10.02)]
    )
    at_0 = shapely.box(-0.1, 10, 0.1, 10.02)
    gdf = gpd.GeoDataFrame({"name": ["am", "gw"]}, geometry=[at_180, at_0], crs="EPSG:4326")
    lines, shapes = denoise_geodataframe(gdf, threshold=0.01)
    by = lines.groupby("name")["length_m"]
    assert by.max()["am"] == pytest.approx(by.max()["gw"], rel=1e-3)
    assert by.count()["am"] == by.count()["gw"]
    assert shapes["area_m2"].iloc[0] == pytest.approx(shapes["area_m2"].iloc[1], rel=1e-6)
    am = lines[lines["name"] == "am"]
    xy = shapely.get_coordinates(am.geometry.to_numpy())
    assert (np.abs(xy[:, 0]) <= 180).all() and np.abs(xy[:, 0]).min() > 179.8
    assert "MultiLineString" in set(am.geom_type)
