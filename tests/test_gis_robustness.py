"""Real GIS inputs: GeometryCollections, slivers, the sample cap, far-from-origin coordinates."""

import json
import warnings

import numpy as np
import pytest
import shapely
import shapely.affinity as aff
from shapely.geometry import shape as geojson_shape

import medial_denoise as md
from medial_denoise import reconstruction
from medial_denoise.boundary import (
    DEFAULT_MAX_SAMPLES,
    DroppedPartsWarning,
    GeometryRepairWarning,
    polygonal_parts,
    sample_boundary,
)
from medial_denoise.errors import GeometryError, InputError, SampleLimitError
from medial_denoise.samples import SAMPLE_NAMES, load_sample


def recorded(func, *args, **kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = func(*args, **kwargs)
    return out, [str(w.message) for w in caught], [w.category for w in caught]


def n_samples(boundary):
    return sum(len(loop) for obj in boundary.loops for loop in obj)


SQUARE = shapely.box(0, 0, 1, 1)
SLIVER = shapely.Polygon([(2, 0), (3, 0), (3, 1e-9)])
BOWTIE = shapely.Polygon([(0, 0), (1, 1), (1, 0), (0, 1)])


# --- GeometryCollection ------------------------------------------------------------------


def test_geometry_collection_keeps_polygons_and_counts_what_it_drops():
    gc = shapely.GeometryCollection(
        [SQUARE, shapely.LineString([(2, 0), (3, 0)]), shapely.Point(5, 5), shapely.Point(6, 6)]
    )
    out, messages, categories = recorded(polygonal_parts, gc, where="feature 3")
    assert out.equals(shapely.MultiPolygon([SQUARE]))
    assert messages == [
        "feature 3: GeometryCollection: kept 1 polygon, dropped 1 LineString, 2 Point"
    ]
    assert categories == [DroppedPartsWarning]


def test_make_valid_collection_denoises_like_its_polygons():
    # make_valid of a polygon with a dangling spike gives a Polygon plus a LineString.
    spiky = shapely.Polygon([(0, 0), (10, 0), (10, 5), (15, 5), (10, 5), (10, 10), (0, 10)])
    gc = shapely.make_valid(spiky)
    assert gc.geom_type == "GeometryCollection"
    res, messages, _ = recorded(md.denoise, gc, threshold=0.005)
    ref = md.denoise(shapely.box(0, 0, 10, 10), threshold=0.005)
    assert any("dropped 1 LineString" in m for m in messages)
    assert res.geometry.symmetric_difference(ref.geometry).area < 1e-9


@pytest.mark.parametrize(
    "gc",
    [
        shapely.GeometryCollection([shapely.LineString([(0, 0), (1, 1)])]),
        shapely.GeometryCollection([shapely.Point(0, 0)]),
    ],
)
def test_geometry_collection_without_polygon_is_refused(gc):
    with pytest.raises(GeometryError, match="has no polygon"):
        sample_boundary(gc)


def test_empty_geometry_collection_is_empty_input():
    with pytest.raises(md.EmptyInputError):
        sample_boundary(shapely.GeometryCollection())


# --- spacing floor, slivers, sample cap ---------------------------------------------------


def test_sliver_next_to_a_big_part_is_dropped_with_a_count():
    b, messages, categories = recorded(sample_boundary, shapely.MultiPolygon([SQUARE, SLIVER]))
    assert b.n_objects == 1
    assert b.spacings.tolist() == [0.01]  # the square's own sqrt(area) / 100
    assert messages == [
        "dropped 1 sliver (mean width below 1e-06 x sqrt(area) of the largest part) as noise"
    ]
    assert categories == [DroppedPartsWarning]


def test_lone_sliver_is_sampled_with_a_bounded_count():
    # sqrt(area)/100 would be 7e-8: 3e7 samples. The floor is perimeter / 1e5.
    b = sample_boundary(SLIVER)
    assert b.spacings[0] == pytest.approx(SLIVER.length / 100_000)
    assert 3 <= n_samples(b) <= 100_000 + 3


def test_many_slivers_stay_under_the_cap():
    slivers = [aff.translate(SLIVER, 0, 2 * k) for k in range(15)]
    b = sample_boundary(shapely.MultiPolygon(slivers))
    assert n_samples(b) <= 15 * (100_000 + 3)


def test_bowtie_is_repaired_into_two_triangles():
    res, messages, _ = recorded(md.denoise, BOWTIE, threshold=0.005)
    assert len(res.object_summary()) == 2
    assert any("repaired with shapely.make_valid" in m for m in messages)
    assert res.geometry.is_valid and res.geometry.area == pytest.approx(0.5, rel=0.01)


def test_sample_cap_names_the_count_and_the_cap():
    with pytest.raises(SampleLimitError) as info:
        sample_boundary(SQUARE, spacing=1e-7)
    text = str(info.value)
    assert "40,000,000 boundary samples" in text and "max_samples=2,000,000" in text
    assert isinstance(info.value, InputError)


def test_sample_cap_can_be_raised_and_lowered():
    b = sample_boundary(SQUARE, spacing=0.001, max_samples=4000)
    assert n_samples(b) == 4000
    with pytest.raises(SampleLimitError, match="4,000 boundary samples"):
        sample_boundary(SQUARE, spacing=0.001, max_samples=3999)


@pytest.mark.parametrize("bad", [0, -1, 2.5, "many", True])
def test_bad_max_samples(bad):
    with pytest.raises(InputError, match="max_samples"):
        sample_boundary(SQUARE, max_samples=bad)


def test_default_cap_is_two_million_samples():
    assert DEFAULT_MAX_SAMPLES == 2_000_000
    sample_boundary(SQUARE, spacing=4 / DEFAULT_MAX_SAMPLES)  # exactly at the cap
    with pytest.raises(SampleLimitError):
        sample_boundary(SQUARE, spacing=3.99 / DEFAULT_MAX_SAMPLES)


def test_lakes_keep_the_spacing_of_sqrt_area_over_100(lakes_path):
    for feature in json.loads(lakes_path.read_text())["features"]:
        g = geojson_shape(feature["geometry"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GeometryRepairWarning)
            b = sample_boundary(g)
        expected = [0.01 * np.sqrt(p.area) for p in b.polygons]
        assert b.spacings.tolist() == expected


# --- reconstruction far from the origin ---------------------------------------------------


def lake_geometries(lakes_path):
    return [geojson_shape(f["geometry"]) for f in json.loads(lakes_path.read_text())["features"]]


def centred(g, *, size=1.0, offset=(0.0, 0.0)):
    c = g.centroid
    g = aff.translate(g, -c.x, -c.y)
    return aff.translate(aff.scale(g, size, size, origin=(0, 0)), *offset)


def check_geometry(geom):
    assert isinstance(geom, shapely.MultiPolygon)
    assert geom.is_valid and not geom.is_empty


@pytest.mark.parametrize(
    ("size", "offset"),
    [
        (1.0, (0.0, 0.0)),
        (1.0, (1e6, 2e5)),  # degrees-sized lakes at state-plane offsets: coverage union fails
        (1e4, (1e6, 2e5)),  # NYC-boroughs-like: feet, ~1e6 from the origin
        (10.0, (1e8, 1e8)),
    ],
)
def test_every_lake_reconstructs_far_from_the_origin(lakes_path, size, offset):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GeometryRepairWarning)
        for g in lake_geometries(lakes_path):
            check_geometry(
                md.denoise(centred(g, size=size, offset=offset), threshold=0.005).geometry
            )


def test_projected_lakes_match_the_lakes_at_the_origin(lakes_path):
    # At 1e4 size and 1e6 offset the triangulation is the same as at the origin, so the
    # reconstruction may differ only by rounding.
    lakes = lake_geometries(lakes_path)[::20]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GeometryRepairWarning)
        for g in lakes:
            near = md.denoise(centred(g, size=1e4), threshold=0.005).geometry
            far = md.denoise(centred(g, size=1e4, offset=(1e6, 2e5)), threshold=0.005).geometry
            moved = aff.translate(near, 1e6, 2e5)
            assert far.symmetric_difference(moved).area < 1e-6 * moved.area


@pytest.mark.parametrize("name", SAMPLE_NAMES)
@pytest.mark.parametrize("offset", [0.0, 1e6])
def test_samples_reconstruct_as_polygons_far_from_the_origin(name, offset):
    mask_result = md.denoise(load_sample(name), threshold=0.005)
    check_geometry(mask_result.geometry)
    outline = shapely.MultiPolygon(
        [
            aff.translate(aff.scale(p, 100, 100, origin=(0, 0)), offset, offset)
            for p in sample_boundary(load_sample(name)).polygons
        ]
    )
    check_geometry(md.denoise(outline, threshold=0.005).geometry)


def test_coverage_union_failure_falls_back_to_the_same_shape(monkeypatch):
    res = md.denoise(load_sample("holes"), threshold=0.005)
    fast = res.geometry

    def refuse(*args, **kwargs):
        raise shapely.errors.GEOSException("TopologyException: CoverageUnion cannot process")

    monkeypatch.setattr(shapely, "coverage_union_all", refuse)
    slow = md.denoise(load_sample("holes"), threshold=0.005).geometry
    assert slow.is_valid
    assert slow.symmetric_difference(fast).area < 1e-9 * fast.area


def test_overlay_failure_retries_on_a_grid(monkeypatch):
    calls = []
    union_all = shapely.union_all

    def flaky(geoms, grid_size=None, **kwargs):
        calls.append(grid_size)
        if grid_size is None:
            raise shapely.errors.GEOSException("TopologyException: side location conflict")
        return union_all(geoms, grid_size=grid_size, **kwargs)

    squares = [shapely.box(1e6 + i, 0, 1e6 + i + 1, 1) for i in range(3)]
    monkeypatch.setattr(shapely, "union_all", flaky)
    out = reconstruction._robust_union(squares)
    assert calls[0] is None and calls[1] > 0
    assert calls[1] <= 1e6 * 2.0**-39  # far below any spacing
    assert out.area == pytest.approx(3.0)


@pytest.mark.parametrize("threshold", [0.0, 0.005])
def test_reconstruction_has_exactly_the_holes_it_keeps(lakes_path, threshold):
    # Left-out thin caps once opened slivers of holes (areas down to 1e-5 spacing^2) that
    # match no input hole: 3 lakes at threshold 0 had 1 or 2 extra.
    from medial_denoise.io import read_inputs

    for shape in read_inputs(lakes_path):
        res = md.denoise(shape.data, threshold=threshold)
        kept = sum(len(p.interiors) for p in res.axis.boundary.polygons)
        got = sum(len(p.interiors) for p in res.geometry.geoms)
        assert got == kept, shape.name
