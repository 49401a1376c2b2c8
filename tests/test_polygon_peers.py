"""The line-network metrics of the polygon peers benchmark, and its quick mode."""

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon, box

import medial_denoise as md
from medial_bench import axis_ends
from medial_bench.data import LAKES
from medial_bench.lines import (
    corner_gaps,
    disc_radii,
    line_ends,
    outline_corners,
    score_lines,
    signed_distance,
)
from medial_denoise.errors import InputError, InputTypeError

RECT = box(0, 0, 4, 2)
CORNERS = np.array([[0.0, 0.0], [0.0, 2.0], [4.0, 0.0], [4.0, 2.0]])
# The exact medial axis of the 4 x 2 rectangle: a centre segment and four corner diagonals.
AXIS_PIECES = [
    [(1, 1), (3, 1)],
    [(0, 0), (1, 1)],
    [(0, 2), (1, 1)],
    [(4, 0), (3, 1)],
    [(4, 2), (3, 1)],
]


def sorted_rows(a):
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    return a[np.lexsort((a[:, 1], a[:, 0]))]


@pytest.mark.parametrize(
    "lines",
    [
        MultiLineString(AXIS_PIECES),
        # the same network split differently: long lines, reversed, a segment cut in two
        MultiLineString(
            [[(0, 0), (1, 1), (2, 1), (3, 1), (4, 2)], [(0, 2), (1, 1)], [(3, 1), (4, 0)]]
        ),
        shapely.GeometryCollection(
            [LineString(p[::-1]) for p in AXIS_PIECES] + [shapely.Point(9, 9)]
        ),
        # a duplicated segment is one segment
        MultiLineString([*AXIS_PIECES, [(3, 1), (1, 1)]]),
    ],
)
def test_rectangle_axis_has_its_four_corners_as_ends(lines):
    ends = line_ends(lines)
    np.testing.assert_allclose(sorted_rows(ends), CORNERS)
    s = score_lines(lines, polygon=RECT, corners=CORNERS)
    assert (s.ends, s.off_corner, s.corners, s.corners_reached) == (4, 0, 4, 4)
    assert s.gap_median == 0.0
    assert s.noise_ends is None and s.protrusions_reached is None
    assert s.length == pytest.approx((2 + 4 * math.sqrt(2)) / math.sqrt(8))


@pytest.mark.parametrize(
    ("lines", "count"),
    [
        (None, 0),
        (LineString(), 0),
        (shapely.Point(1, 1), 0),
        (LineString([(0, 0), (1, 0), (1, 1), (0, 0)]), 0),  # a loop
        (shapely.LinearRing([(0, 0), (1, 0), (1, 1)]), 0),
        (LineString([(0, 0), (1, 0)]), 2),
        (MultiLineString([[(0, 0), (2, 0)], [(1, -1), (1, 1)]]), 4),  # crossing, not noded
        (MultiLineString([[(0, 0), (1, 0)], [(1, 0), (2, 0)], [(1, 0), (1, 1)]]), 3),  # a T
    ],
)
def test_line_ends_count(lines, count):
    assert len(line_ends(lines)) == count


def test_line_ends_joins_vertices_closer_than_the_grid():
    lines = MultiLineString([[(0, 0), (1, 0)], [(1 + 1e-12, 0), (2, 0)]])
    assert len(line_ends(lines)) == 2
    assert len(line_ends(lines, grid=1e-15)) == 4


@pytest.mark.parametrize("bad", [[(0, 0), (1, 1)], "LINESTRING (0 0, 1 1)"])
def test_line_ends_rejects_non_geometries(bad):
    with pytest.raises(InputTypeError, match="lines"):
        line_ends(bad)


def test_line_ends_rejects_a_bad_grid():
    with pytest.raises(InputError, match="grid"):
        line_ends(LineString([(0, 0), (1, 0)]), grid=0)


def test_signed_distance_and_disc_radii():
    pts = [[1, 1], [0.5, 1], [5, 1], [4, 2]]
    np.testing.assert_allclose(signed_distance(RECT, pts), [-1, -0.5, 1, 0])
    np.testing.assert_allclose(disc_radii(RECT, pts), [1, 0.5, 0, 0])


def test_corner_gaps_by_geometry():
    gaps, nearest = corner_gaps(CORNERS, [[1, 1], [3.5, 0.5]], [1.0, 0.5])
    s2 = math.sqrt(2)
    np.testing.assert_allclose(gaps, [s2 - 1, s2 - 1, s2 / 2 - 0.5, math.hypot(0.5, 1.5) - 0.5])
    assert nearest.tolist() == [0, 0, 1, 1]
    g, i = corner_gaps(CORNERS, np.empty((0, 2)), [])
    assert np.isinf(g).all() and (i == -1).all()
    with pytest.raises(InputError, match="radii"):
        corner_gaps(CORNERS, [[1, 1]], [1.0, 2.0])


def test_a_branch_into_a_protrusion_is_a_noise_end():
    clean = box(0, 0, 40, 20)
    spike = Polygon([(18, 20), (22, 20), (20, 26)])
    noisy = clean.union(spike)
    axis = [[(10, 10), (20, 10), (30, 10)], [(0, 0), (10, 10)], [(0, 20), (10, 10)]]
    axis += [[(40, 0), (30, 10)], [(40, 20), (30, 10)]]
    lines = MultiLineString([*axis, [(20, 10), (20, 25)]])
    s = score_lines(lines, polygon=noisy, corners=CORNERS * 10, clean=clean, protrusions=[spike])
    assert (s.ends, s.off_corner, s.noise_ends, s.protrusions_reached) == (5, 1, 1, 1)
    assert s.corners_reached == 4
    # without the branch, nothing feeds the spike; a short stub inside the clean shape is an
    # off-corner end but no noise end
    stub = MultiLineString([*axis, [(20, 10), (20, 12)]])
    s = score_lines(stub, polygon=noisy, corners=CORNERS * 10, clean=clean, protrusions=[spike])
    assert (s.ends, s.off_corner, s.noise_ends, s.protrusions_reached) == (5, 1, 0, 0)


def test_an_axis_cut_short_reaches_no_corner():
    s = score_lines(LineString([(1, 1), (3, 1)]), polygon=RECT, corners=CORNERS)
    assert (s.ends, s.off_corner, s.corners_reached) == (2, 2, 0)
    assert s.gap_median == pytest.approx((math.sqrt(2) - 1) / math.sqrt(8))


def test_score_lines_without_lines_or_area():
    s = score_lines(None, polygon=RECT, corners=CORNERS)
    assert (s.ends, s.corners_reached, s.length) == (0, 0, 0.0)
    assert s.gap_median == math.inf
    with pytest.raises(InputError, match="area"):
        score_lines(None, polygon=Polygon(), corners=CORNERS)


@pytest.mark.parametrize("bumps", [0, 3, 9])
def test_outline_corners_of_a_wiggly_rectangle(bumps):
    shape = box(0, 0, 100, 50)
    for i in range(bumps):
        x = 10 + 10 * i
        shape = shape.union(Polygon([(x, 50), (x + 2, 50), (x + 1, 50.4)]))
    np.testing.assert_allclose(sorted_rows(outline_corners(shape)), CORNERS * 25)


@pytest.mark.parametrize("restore", [True, False])
def test_ours_on_a_rectangle_polygon(restore):
    res = md.denoise(box(0, 0, 40, 20), restore=restore)
    lines = res.axis_lines()
    ends = line_ends(lines)
    # the line network's ends are the tree's end nodes (another implementation)
    np.testing.assert_allclose(sorted_rows(ends), sorted_rows(axis_ends(res)[0]))
    s = score_lines(lines, polygon=box(0, 0, 40, 20), corners=CORNERS * 10)
    assert s.ends == 4
    # restored branches reach the corners; pruned ones stop short of all four
    assert s.corners_reached == (4 if restore else 0)


# ----------------------------------------------------------------------------- the script
def test_quick_mode_runs():
    pytest.importorskip("pygeoops")
    pytest.importorskip("centerline")
    import polygon_peers

    summary = polygon_peers.main(["--quick", "--no-lakes"])
    assert set(summary) == {"synthetic clean", "synthetic noisy"}
    for kind, methods in summary.items():
        assert list(methods) == list(polygon_peers.METHODS), kind
        for m, s in methods.items():
            assert s["ok"] == s["shapes"] == 3, (kind, m)
    # the Voronoi diagram of an exact polygon's densified boundary reaches every vertex
    assert summary["synthetic clean"]["centerline matched"]["reached_pct"] == 100.0
    assert summary["synthetic noisy"]["ours"]["protrusions"] > 0


def test_worker_timeout_is_did_not_finish_and_the_worker_is_replaced():
    pytest.importorskip("centerline")
    import polygon_peers

    worker = polygon_peers.Worker()
    try:
        status, msg, seconds = worker.call(box(0, 0, 1000, 1000), {}, 0.01)  # 8000 samples
        assert (status, seconds) == ("timeout", None) and "did not finish" in msg
        status, wkb, seconds = worker.call(RECT, {"interpolation_distance": 0.1}, 60)
        assert status == "ok" and seconds > 0
        # the Voronoi vertices nearest the corners, half a spacing in
        ends = sorted_rows(line_ends(shapely.from_wkb(wkb)))
        np.testing.assert_allclose(
            ends, CORNERS + [[0.05, 0.05], [0.05, -0.05], [-0.05, 0.05], [-0.05, -0.05]], atol=1e-9
        )
        status, msg, _ = worker.call(box(0, 0, 1e-9, 1e-9), {}, 60)  # too few ridges
        assert status == "failed"
    finally:
        worker.close()


def test_lake_cases_are_in_metres():
    pytest.importorskip("pyproj")
    if not LAKES.exists():
        pytest.skip(f"{LAKES} not found")
    import polygon_peers

    cases = polygon_peers.lake_cases(LAKES, 5, 2)
    assert len(cases) == 5
    assert sum(c.try_default_centerline for c in cases) == 2
    for c in cases:
        assert c.polygon.is_valid and c.polygon.area > 1e6  # m^2; in degrees it is below 1e3
        assert len(c.corners) > 0
