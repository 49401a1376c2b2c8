"""Chains tested on how they leave the kept axis: chains='departure', ligature=, max_slope=.

The test shape is a "tadpole": a disc of radius 45 joined to a bar 30 px wide whose far end
has two right-angle corners, with a bump on the bar's bottom side. From the root (the disc's
centre) the axis shrinks into the bar, so ``gmax`` on the bar is large (~0.9) and the
unscaled test lets the bump's side chain through; the bump's chain leaves the bar's axis at
a right angle (departure scale ~0), the corners' at 45 degrees from the end.
"""

import functools
import json

import numpy as np
import pytest
from click.testing import CliRunner

import medial_denoise as md
from medial_bench import growing_chains
from medial_bench.data import MPEG7, load_gif
from medial_denoise._chains import best_child
from medial_denoise._side import departure_scales, first_stretch
from medial_denoise.cli.main import main
from medial_denoise.errors import InputError
from medial_denoise.restoration import _axial_gradients
from medial_denoise.synthetic import make_synthetic

# These tests were written against the rules of their own options: tolerance 0.1 and no
# spread test, the defaults until 2026-12-14 (a call may still set either).
_denoise = functools.partial(md.denoise, tolerance=0.1, min_spread=0.0)

YY, XX = np.mgrid[:140, :300]
BAR_END_CORNERS = ((55, 259), (84, 259))  # (row, col) of the bar's two far corners
BUMP = (slice(86, None), slice(160, 200))  # the bump's pixels beyond the bar's side


def tadpole(bump):
    m = (XX - 60) ** 2 + (YY - 70) ** 2 <= 45**2
    m |= (XX >= 60) & (XX < 260) & (YY >= 55) & (YY < 85)
    if bump == "spike":  # a right-angle triangle, 8 px high, on the bottom side at x = 180
        m |= (YY >= 85) & (YY < 93) & (abs(XX - 180) < 8 - (YY - 85))
    elif bump == "flat":  # a shallow circular cap, 6 px high and 36 px wide
        m |= ((XX - 180) ** 2 + (YY - 55) ** 2 <= 35**2) & (YY >= 85)
    return m


def first_stretches(mask, threshold):
    """Anchor, last node and first slope of every pruned chain head under a kept node."""
    axis = md.build_axis(mask)
    kept = md.prune(axis, threshold=threshold)
    g = _axial_gradients(axis, "segment")
    par = axis.parents
    step = best_child(par, np.flatnonzero(~kept & (par >= 0)), np.abs(g))
    heads = np.flatnonzero(~kept & (par >= 0) & kept[np.maximum(par, 0)])
    last, slope = first_stretch(axis, heads, par[heads], step)
    return axis, par[heads], last, slope


def test_departure_drops_the_side_bump_that_all_restores_and_keeps_both_corners():
    m = tadpole("spike")
    runs = {c: _denoise(m, threshold=0.01, chains=c) for c in ("ends", "all", "departure")}
    bump_px = {c: int(r.mask[BUMP].sum()) for c, r in runs.items()}
    assert bump_px["all"] == m[BUMP].sum()  # 'all' regrows the whole bump
    assert bump_px["departure"] == bump_px["ends"] < m[BUMP].sum() // 2
    # The second corner at the bar's end hangs from the node before the end node: 'ends'
    # misses it; 'departure' does not count it as a side chain and reaches both.
    assert not all(runs["ends"].mask[c] for c in BAR_END_CORNERS)
    assert all(runs["departure"].mask[c] for c in BAR_END_CORNERS)
    assert all(runs["all"].mask[c] for c in BAR_END_CORNERS)


def test_first_slope_is_sin_of_half_the_corner_angle_and_near_one_on_a_flat_bump():
    axis, anchors, last, slope = first_stretches(tadpole("flat"), 0.01)
    c = axis.centers
    at_end = c[anchors, 0] > 240  # chains into the bar's two right-angle corners
    assert at_end.sum() == 2
    np.testing.assert_allclose(slope[at_end], np.sin(np.radians(45)), atol=0.03)
    bump = (abs(c[anchors, 0] - 180) < 10) & (c[last, 1] > 80)
    assert bump.sum() >= 1
    assert (slope[bump] > 0.9).all() and (slope[bump] < 1.05).all()
    # The corner chains leave the bar's axis at 45 degrees. The cap grows a fan of chains
    # from the bar's axis, all at 60 degrees or more from it, the middle one at 90.
    s_end = departure_scales(axis, anchors[at_end], last[at_end])
    np.testing.assert_allclose(s_end, 0.5, atol=0.06)
    s_bump = departure_scales(axis, anchors[bump], last[bump])
    assert (s_bump < 1 / 3).all()
    assert s_bump[np.argmin(abs(c[anchors[bump], 0] - 180))] < 0.15


def test_ligature_rejects_the_flat_bump_that_all_restores_but_not_the_corners():
    m = tadpole("flat")
    plain = _denoise(m, threshold=0.01, chains="all", max_slope=None)
    lig = _denoise(m, threshold=0.01, chains="all", ligature=0.9, max_slope=None)
    ends = _denoise(m, threshold=0.01, chains="ends", max_slope=None)
    assert plain.mask[BUMP].sum() == m[BUMP].sum()
    assert lig.mask[BUMP].sum() == ends.mask[BUMP].sum() < m[BUMP].sum()
    assert all(lig.mask[c] for c in BAR_END_CORNERS)


def test_max_slope_drops_the_flat_bump_and_keeps_the_right_angle_corners():
    m = tadpole("flat")
    every = _denoise(m, threshold=0.01, chains="all", max_slope=None)
    capped = _denoise(m, threshold=0.01, chains="all", max_slope=0.9)
    apex = (90, 180)  # the cap's outermost pixel: pruning drops it, 'all' restores it
    assert every.mask[apex] and not capped.mask[apex]
    assert capped.mask[BUMP].sum() < every.mask[BUMP].sum()
    assert all(capped.mask[c] for c in BAR_END_CORNERS)  # they shrink at 0.71 < 0.9


def test_max_slope_drops_most_spokes_restored_inside_round_coins():
    # Inside a disc the circles shrink at slope 1 away from its centre: spokes, not tips.
    from skimage import data, filters

    im = data.coins()
    mask = im > filters.threshold_otsu(im)
    base = _denoise(mask, chains="ends", max_slope=None)
    capped = _denoise(mask, chains="ends", max_slope=0.9)
    restored, kept_capped = base.status == md.RESTORED, capped.status == md.RESTORED
    assert not (kept_capped & ~restored).any()
    assert kept_capped.sum() < 0.5 * restored.sum()


@pytest.mark.parametrize("name", ["octopus-2", "spring-1", "octopus-1"])
@pytest.mark.parametrize(
    "options",
    [{"chains": "departure"}, {"chains": "departure", "max_slope": 0.95}, {"max_slope": 0.9}],
)
def test_no_restored_chain_grows_into_a_round_head(name, options):
    if not MPEG7.is_dir():
        pytest.skip("MPEG-7 data not found")
    mask = load_gif(MPEG7 / f"{name}.gif")
    res = _denoise(mask, **options)
    every = _denoise(mask, chains="all")
    assert growing_chains(res) == 0
    assert (res.status == md.RESTORED).sum() < (every.status == md.RESTORED).sum()


def shapes():
    out = [("tadpole-spike", tadpole("spike")), ("tadpole-flat", tadpole("flat"))]
    for name in ("star", "animal", "rectangle"):
        s = make_synthetic(name, resolution=128, count=6, size=(2, 4), rng=3)
        out.append((name, s.noisy_mask))
    return out


@pytest.mark.parametrize("threshold", [0.005, 0.02])
@pytest.mark.parametrize(("name", "mask"), shapes(), ids=[n for n, _ in shapes()])
def test_new_rules_only_remove_chains_and_are_deterministic(name, mask, threshold):
    axis = md.build_axis(mask)
    kept = md.prune(axis, threshold=threshold)

    def run(**kw):
        return md.restore_features(axis, kept, **kw)

    every = run(chains="all")
    dep = run(chains="departure")
    assert np.array_equal(dep, run(chains="departure"))  # deterministic
    assert not (dep & kept).any()  # restored nodes are pruned nodes
    assert not (dep & ~every).any()  # a subset of 'all'
    for chains in ("ends", "all", "departure"):
        base = run(chains=chains)
        for key in ("ligature", "max_slope"):
            loose, tight = run(chains=chains, **{key: 0.95}), run(chains=chains, **{key: 0.8})
            assert not (tight & ~loose).any() and not (loose & ~base).any()  # monotone
            on = np.flatnonzero(tight)
            assert (kept | tight)[axis.parents[on]].all()  # chains hang on kept nodes


@pytest.mark.parametrize("name", ["ligature", "max_slope"])
@pytest.mark.parametrize("bad", [0, -0.5, float("nan"), float("inf"), "0.9", True])
def test_new_options_must_be_positive_numbers(name, bad):
    with pytest.raises(InputError, match=name):
        md.DenoiseOptions(**{name: bad})


def test_options_record_the_new_values():
    opts = md.DenoiseOptions(chains="departure", ligature=0.9)
    assert opts.as_dict()["chains"] == "departure"
    assert opts.as_dict()["ligature"] == 0.9
    assert md.DenoiseOptions().ligature is None
    # The defaults since 2026-12-14 (README, "Method and decisions").
    assert (md.DenoiseOptions().chains, md.DenoiseOptions().max_slope) == ("departure", 0.9)
    assert md.DenoiseOptions(max_slope=None).max_slope is None
    paper = md.DenoiseOptions(restoration="paper")
    assert (paper.chains, paper.max_slope) == ("ends", None)
    with pytest.raises(InputError, match="chains"):
        md.DenoiseOptions(chains="sides")


def test_cli_passes_the_new_options_and_rejects_a_bad_ligature(tmp_path):
    np.save(tmp_path / "t.npy", tadpole("spike"))
    args = ["denoise", str(tmp_path / "t.npy"), "-o", str(tmp_path), "-f", "axis", "-q"]
    new = ["--chains", "departure", "--ligature", "0.9", "--max-slope", "0.95"]
    ok = CliRunner().invoke(main, [*args, *new])
    assert ok.exit_code == 0, ok.output
    opts = json.loads((tmp_path / "t.axis.json").read_text())["options"]
    assert (opts["chains"], opts["ligature"], opts["max_slope"]) == ("departure", 0.9, 0.95)
    bad = CliRunner().invoke(main, [*args, "--ligature", "0"])
    assert bad.exit_code == 2 and "--ligature" in bad.output + str(bad.stderr_bytes or b"")
