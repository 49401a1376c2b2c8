"""Feature restoration on shapes with known sharp corners and added boundary bumps."""

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.synthetic import make_synthetic, rasterize

CASES = {
    # name: make_synthetic keywords, which corners to check
    "pencil": ({}, "sharpest"),
    "star": ({}, "all"),
    "rectangle_one_side": ({"region": (0.0, 0.25)}, "all"),
    "leaf": ({}, "all"),
    "holes": ({}, "all"),
}


def case(name, seed):
    kw, which = CASES[name]
    s = make_synthetic(name.split("_")[0], resolution=256, count=8, size=(3, 5), rng=seed, **kw)
    corners = s.corners
    if which == "sharpest":
        corners = corners[[np.argmin(s.corner_angles)]]
    return s, corners


def tip_reach(res, corners):
    return np.array([res.geometry.distance(shapely.Point(c)) for c in corners])


def bumps_left(res, s):
    """Per protrusion: the fraction of its own pixels still in the reconstruction, and
    whether its outermost pixel (farthest from the clean shape) is still there."""
    frac, tip = [], []
    for p in s.protrusions:
        pix = rasterize(p, shape=s.clean_mask.shape) & ~s.clean_mask
        if pix.sum() >= 3:
            rows, cols = np.nonzero(pix)
            far = np.argmax(
                shapely.distance(s.clean, shapely.points(np.column_stack([cols, rows])))
            )
            frac.append((res.mask & pix).sum() / pix.sum())
            tip.append(res.mask[rows[far], cols[far]])
    return np.array(frac), np.array(tip)


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("name", sorted(CASES))
def test_restoration_reaches_sharp_corners_and_pruning_alone_does_not(name, seed):
    s, corners = case(name, seed)
    restored = md.denoise(s.noisy_mask, threshold=0.01)
    pruned = md.denoise(s.noisy_mask, threshold=0.01, restore=False)
    reach_on, reach_off = tip_reach(restored, corners), tip_reach(pruned, corners)
    assert reach_on.max() <= 2.0, f"restored corners short by {reach_on.round(2)}"
    assert reach_off.min() >= 4.0, f"prune-only corners short by {reach_off.round(2)}"
    assert (restored.status == md.RESTORED).any()
    # The bumps are gone in both: restoration does not bring the noise back. Circles at a
    # bump's foot still cover its lowest pixels, so "gone" is: its outermost pixel is not
    # reconstructed and at most 60 % of its pixels are.
    for res in (restored, pruned):
        frac, tip = bumps_left(res, s)
        assert not tip.any() and frac.max() <= 0.6, (frac.round(2), tip)


def test_unpruned_axis_keeps_the_bumps():
    s, _ = case("star", 1)
    res = md.denoise(s.noisy_mask, threshold=0.0)
    frac, tip = bumps_left(res, s)
    assert tip.all() and frac.min() > 0.8


def test_paper_rule_is_selectable_and_never_restores_more_than_with_slack():
    s, _ = case("rectangle_one_side", 1)
    axis = md.build_axis(s.noisy_mask)
    kept = md.prune(axis, threshold=0.01)
    paper = md.restore_features(axis, kept, restoration="paper")
    exact = md.restore_features(
        axis, kept, restoration="segment", tolerance=0.0, direction="segment"
    )
    np.testing.assert_array_equal(paper, exact)
    slack = md.restore_features(axis, kept, restoration="segment", tolerance=0.1)
    assert not (paper & ~slack).any()
    assert slack.sum() > paper.sum()
    assert not (paper & kept).any()


@pytest.mark.parametrize("name", ["star", "rectangle_one_side", "leaf", "holes"])
@pytest.mark.parametrize("chains", ["ends", "all"])
def test_average_rule_is_monotone_in_tolerance_and_never_grows(name, chains):
    s, _ = case(name, 3)
    axis = md.build_axis(s.noisy_mask)
    kept = md.prune(axis, threshold=0.005)
    previous = np.zeros(axis.n_nodes, bool)
    for tol in (0.0, 0.1, 0.2, 0.5):
        restored = md.restore_features(axis, kept, tolerance=tol, chains=chains)
        assert not (restored & kept).any()
        assert not (previous & ~restored).any()
        previous = restored
        # Climb from every restored node to the kept node its chain hangs from.
        r = np.flatnonzero(restored)
        anchor = axis.parents[r]
        while (~kept[anchor]).any():
            up = ~kept[anchor]
            assert restored[anchor[up]].all()  # chains are connected to their anchor
            anchor[up] = axis.parents[anchor[up]]
        spacing = axis.boundary.spacings[0]
        assert (axis.radii[r] <= axis.radii[anchor] + spacing + 1e-9).all()


@pytest.mark.parametrize("restoration", ["average", "segment"])
def test_restoration_only_regrows_single_chains_from_end_nodes(restoration):
    s, _ = case("star", 2)
    axis = md.build_axis(s.noisy_mask)
    kept = md.prune(axis, threshold=0.01)
    restored = md.restore_features(
        axis, kept, restoration=restoration, chains="ends", max_slope=None, min_spread=0.0
    )
    sel = kept | restored
    # Every restored node hangs from a kept or restored parent, and no restored node has
    # two restored children (a chain, not a subtree).
    r = np.flatnonzero(restored)
    assert sel[axis.parents[r]].all()
    counts = np.bincount(axis.parents[r], minlength=axis.n_nodes)
    assert counts.max() <= 1


def test_min_gain_drops_the_spokes_restored_inside_round_coins():
    from skimage import data, filters

    im = data.coins()
    mask = im > filters.threshold_otsu(im)
    old = {"chains": "ends", "max_slope": None, "tolerance": 0.1, "min_spread": 0.0}
    base = md.denoise(mask, **old)
    lean = md.denoise(mask, **old, min_gain=1.0)
    restored = base.status == md.RESTORED
    kept_lean = lean.status == md.RESTORED
    assert not (kept_lean & ~restored).any()  # a subset of the chains
    assert kept_lean.sum() < 0.5 * restored.sum()
    # What it drops adds little: the masks differ by fewer pixels than were restored.
    assert (base.mask != lean.mask).sum() < restored.sum()
    with pytest.raises(md.InputError, match="min_gain"):
        md.denoise(mask, min_gain=-1)


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("rule", [{}, {"restoration": "paper"}, {"chains": "all"}])
@pytest.mark.parametrize("name", ["star", "pencil", "leaf", "holes", "animal"])
def test_restoration_only_adds_to_the_pruned_shape(name, rule, seed):
    # Restored nodes join the kept ones, and the reconstruction is the union of the
    # selected circles: whatever a rule restores, the shape holds every pixel of the pruned
    # shape. So noise or protrusions left by pruning alone are a floor for any rule
    # (BENCHMARKS.md, Quality: the protrusion goal of issue 8 is below that floor on the
    # synthetic set).
    s = make_synthetic(name, resolution=256, count=10, size=(3, 6), rng=seed)
    pruned = md.denoise(s.noisy_mask, threshold=0.005, restore=False)
    restored = md.denoise(s.noisy_mask, threshold=0.005, **rule)
    assert (restored.status == md.RESTORED).any()
    assert not (pruned.mask & ~restored.mask).any()
    # The polygons agree up to their flattening of the circles (spacing / 10 by default).
    within = restored.geometry.buffer(restored.axis.boundary.spacings[0] / 10 + 1e-9)
    assert shapely.difference(pruned.geometry, within).is_empty
