"""Cycles of the neighbour graph are kept (and protected) only in objects whose own polygon has
a hole.

On a polygon, Delaunay triangles need not follow the boundary: where a protrusion meets a
side at a sliver of the outside, the kept triangles can ring an exterior one, and their
neighbour graph closes a cycle although the shape has no hole. Such a cycle used to be
protected, so the branch into the protrusion could never be pruned.
"""

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.synthetic import make_synthetic


def noisy_polygon(name, seed):
    clean = make_synthetic(name, resolution=256, count=0).clean
    s = np.sqrt(clean.area)
    size = (max(2.0, 0.025 * s), max(2.5, 0.05 * s))
    return make_synthetic(name, resolution=256, count=10, size=size, rng=seed).noisy


# Measured: each of these had protected cycles in a hole-free object before the change.
CASES = [("rectangle", 1), ("rectangle", 2), ("star", 1), ("leaf", 2), ("leaf", 3),
         ("pencil", 0), ("pencil", 1), ("pencil", 2), ("animal", 2), ("neck", 2),
         # the sampled ring of these crosses itself at a thin notch (its repair has a hole)
         ("star", 3), ("leaf", 0), ("pencil", 3), ("animal", 0), ("neck", 0)]  # fmt: skip


@pytest.mark.parametrize(("name", "seed"), CASES)
def test_a_hole_free_polygon_has_a_tree_axis(name, seed):
    poly = noisy_polygon(name, seed)
    axis = md.build_axis(poly)
    single = [k for k, rings in enumerate(axis.boundary.loops) if len(rings) == 1]
    assert single
    for k in single:
        nodes = np.flatnonzero(axis.objects == k)
        in_cycles = np.isin(axis.cycle_edges.ravel(), nodes)
        assert not in_cycles.any()
        assert not axis.protected[nodes].any()
        # a tree: one parent per node but the root
        assert np.count_nonzero(axis.parents[nodes] < 0) == 1


@pytest.mark.parametrize(("name", "seed"), CASES[:4])
def test_pruning_now_removes_the_branches_into_protrusions(name, seed):
    poly = noisy_polygon(name, seed)
    res = md.denoise(poly, restore=False)
    kept = res.status == md.KEPT
    ends = np.flatnonzero(kept & (res.axis.children_counts(kept) == 0))
    clean = make_synthetic(name, resolution=256, count=0).clean
    # every end circle of the pruned axis lies within a pixel of the clean shape
    out = shapely.distance(clean, shapely.points(res.axis.centers[ends]))
    assert (out <= 1.0).all()


def test_a_real_hole_keeps_its_protected_cycle():
    ring = shapely.Point(0, 0).buffer(50).difference(shapely.Point(0, 0).buffer(20))
    axis = md.build_axis(ring)
    assert len(axis.cycle_edges) >= 1
    res = md.denoise(ring, threshold=0.05)  # the hole (19 % of the area) stays
    assert res.axis.protected.any()
    assert (res.status[res.axis.protected] == md.KEPT).all()
