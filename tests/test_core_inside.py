"""The hole-by-hole inside test of objects with many holes gives GEOS's answers exactly."""

import numpy as np
import pytest
import shapely

from medial_denoise.axis import GROUPED_HOLES, _Inside, _object_polygon
from medial_denoise.boundary import sample_boundary


def many_holes(seed, spacing):
    rng = np.random.default_rng(seed)
    m = rng.random((90, 110)) < 0.4
    m[[0, -1]] = m[:, [0, -1]] = True  # one frame around the noise: one object, many holes
    b = sample_boundary(m, spacing=spacing)
    k = int(np.argmax([len(lp) for lp in b.loops]))
    return b.loops[k]


def probes(loops, rng):
    """Random points, every vertex, edge midpoints and far-away points."""
    pts = np.concatenate(loops)
    mids = np.concatenate([(lp + np.roll(lp, -1, axis=0)) / 2 for lp in loops])
    lo, hi = pts.min(axis=0) - 2, pts.max(axis=0) + 2
    rand = rng.uniform(lo, hi, (20_000, 2))
    far = np.array([[1e300, 0.0], [-1e300, 5.0], [3.0, 1e18], [np.nan, 1.0]])
    return np.concatenate([rand, pts, mids, np.round(rand * 2) / 2, far])


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("spacing", [None, 0.7, 2.5])
def test_same_answers_as_contains_xy_of_the_whole_polygon(seed, spacing):
    loops = many_holes(seed, spacing)
    assert len(loops) - 1 > GROUPED_HOLES
    poly, valid = _object_polygon(loops)
    inside = _Inside(loops, poly, valid)
    assert inside.grouped
    p = probes(loops, np.random.default_rng(seed))
    expected = shapely.contains_xy(poly, p[:, 0], p[:, 1])
    got = inside(p[:, 0], p[:, 1])
    assert np.array_equal(got, expected)
    assert 0 < expected.sum() < len(p)


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e5])
def test_polygon_units_do_not_matter(scale):
    shell = np.array([[0, 0], [100, 0], [100, 100], [0, 100]], float)
    holes = [
        np.array([[x, y], [x, y + 3], [x + 3, y + 3], [x + 3, y]], float) + 0.5
        for x in range(2, 98, 6)
        for y in range(2, 98, 6)
    ]
    loops = [lp * scale for lp in [shell, *holes]]
    poly, valid = _object_polygon(loops)
    p = probes(loops, np.random.default_rng(1))
    got = _Inside(loops, poly, valid)(p[:, 0], p[:, 1])
    assert np.array_equal(got, shapely.contains_xy(poly, p[:, 0], p[:, 1]))


@pytest.mark.parametrize("overlap", [False, True])
def test_few_holes_or_a_repaired_polygon_use_the_whole_polygon(overlap):
    sq = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    assert not _Inside([sq], *_object_polygon([sq])).grouped
    # 40 holes; with overlap, each overlaps the next: make_valid merges them into one hole
    step = 0.1 if overlap else 0.2
    holes = [np.array([[1, 1], [1, 2], [1.15, 2], [1.15, 1]]) + [step * i, 0] for i in range(40)]
    poly, valid = _object_polygon([sq, *holes])
    assert valid is not overlap  # repaired: a collection of the polygon and lines
    inside = _Inside([sq, *holes], poly, valid)
    assert inside.grouped is not overlap
    p = probes([sq, *holes], np.random.default_rng(2))
    assert np.array_equal(inside(p[:, 0], p[:, 1]), shapely.contains_xy(poly, p[:, 0], p[:, 1]))
