import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.boundary import GeometryRepairWarning, resample_loop


def signed_area(r):
    x, y = r[:, 0], r[:, 1]
    return 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def test_mask_with_hole_gives_outer_then_hole_loop():
    m = np.zeros((30, 30), bool)
    m[5:25, 5:25] = True
    m[12:18, 12:18] = False
    b = md.sample_boundary(m)
    assert b.n_objects == 1 and len(b.loops[0]) == 2
    outer, hole = b.loops[0]
    assert signed_area(outer) > 0 > signed_area(hole)
    # The contour runs half a pixel outside the pixel centres of the object.
    assert outer[:, 0].min() == pytest.approx(4.5) and outer[:, 0].max() == pytest.approx(24.5)
    assert abs(signed_area(outer)) == pytest.approx(20 * 20 - 0.5 * 4, abs=2.0)


@pytest.mark.parametrize(("connectivity", "objects"), [(1, 2), (2, 1)])
def test_connectivity_decides_whether_diagonal_pixels_join(connectivity, objects):
    m = np.zeros((10, 10), bool)
    m[2:5, 2:5] = True
    m[5:8, 5:8] = True
    assert md.sample_boundary(m, connectivity=connectivity).n_objects == objects


@pytest.mark.parametrize("spacing", [0.5, 1.0, 2.0])
def test_samples_are_evenly_spaced(spacing):
    m = np.zeros((60, 60), bool)
    m[10:50, 10:50] = True
    loop = md.sample_boundary(m, spacing=spacing).loops[0][0]
    step = np.hypot(*np.diff(np.vstack([loop, loop[:1]]), axis=0).T)
    assert step.max() <= spacing * 1.01
    assert np.median(step) == pytest.approx(spacing, rel=0.05)


def test_polygon_sampling_keeps_every_vertex():
    poly = shapely.Polygon([(0, 0), (10, 0), (10, 3), (0, 3)])
    loop = resample_loop(np.asarray(poly.exterior.coords), 0.7, keep_vertices=True)
    for v in [(0, 0), (10, 0), (10, 3), (0, 3)]:
        assert np.min(np.hypot(*(loop - v).T)) < 1e-12
    assert np.hypot(*np.diff(loop, axis=0).T).max() <= 0.7 + 1e-12


def test_geometry_default_spacing_is_relative_to_size():
    small = shapely.box(0, 0, 1, 1)
    big = shapely.affinity.scale(small, 1e6, 1e6, origin=(0, 0))
    bs, bb = md.sample_boundary(small), md.sample_boundary(big)
    assert bb.spacings[0] == pytest.approx(bs.spacings[0] * 1e6)
    assert len(bs.loops[0][0]) == len(bb.loops[0][0])


def test_nested_loops_become_holes_and_islands():
    square = lambda a, b: [(a, a), (b, a), (b, b), (a, b)]  # noqa: E731
    b = md.sample_boundary([square(0, 10), square(2, 8), square(4, 6)], spacing=0.5)
    assert b.n_objects == 2
    assert sorted(len(lp) for lp in b.loops) == [1, 2]


def test_invalid_polygon_is_repaired_with_a_warning():
    bowtie = shapely.Polygon([(0, 0), (10, 10), (10, 0), (0, 10)])
    with pytest.warns(GeometryRepairWarning, match="Self-intersection"):
        b = md.sample_boundary(bowtie)
    assert b.n_objects == 2


def test_input_is_not_modified():
    m = np.zeros((20, 20), np.uint8)
    m[5:15, 5:15] = 3
    before = m.copy()
    md.denoise(m, threshold=0.01)
    np.testing.assert_array_equal(m, before)
    poly = shapely.box(0, 0, 5, 5)
    wkt = poly.wkt
    md.denoise(poly, threshold=0.01)
    assert poly.wkt == wkt


_FRAME = shapely.Polygon([(0, 0), (40, 0), (40, 30), (0, 30)], [[(10, 10), (20, 10), (20, 20)]])


@pytest.mark.parametrize(
    "geometry",
    [
        _FRAME,
        shapely.MultiPolygon([_FRAME, shapely.box(50, 0, 60, 35)]),
        shapely.GeometryCollection([_FRAME, shapely.box(50, 0, 60, 35)]),
    ],
    ids=["Polygon", "MultiPolygon", "GeometryCollection"],
)
@pytest.mark.parametrize("z", [0.0, 12.5])
def test_z_coordinates_are_dropped(geometry, z):
    # a PolygonZ (from a 3D shapefile or GeoPackage read by geopandas) raised
    # "ValueError: operands could not be broadcast together with shapes (0,3) (0,2)"
    flat = md.denoise(geometry, threshold=0.01)
    assert md.denoise(shapely.force_3d(geometry, z), threshold=0.01) == flat
    assert not md.sample_boundary(shapely.force_3d(geometry, z)).polygons[0].has_z
