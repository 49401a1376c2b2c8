"""A reduced quality benchmark: the ordering the method promises, on a few noisy shapes."""

import numpy as np
import pytest

import medial_denoise as md
from medial_bench import (
    axis_ends,
    growing_chains,
    length_for_threshold,
    longest_reach,
    score,
    skeleton_baseline,
)
from medial_bench.data import MPEG7, load_gif
from medial_denoise.synthetic import make_synthetic

THRESHOLD = 0.005
SHAPES = ("star", "rectangle", "neck", "animal")


@pytest.fixture(scope="module")
def scores():
    out = {}
    for i, name in enumerate(SHAPES):
        case = make_synthetic(name, resolution=256, count=10, size=(3, 5), rng=100 + i)
        runs = {
            "unpruned": md.denoise(case.noisy_mask, threshold=0.0, restore=False),
            "prune": md.denoise(case.noisy_mask, threshold=THRESHOLD, restore=False),
            "restore": md.denoise(case.noisy_mask, threshold=THRESHOLD),
            "paper": md.denoise(case.noisy_mask, threshold=THRESHOLD, restoration="paper"),
        }
        out[name] = {k: score(r.mask, case, ends=axis_ends(r)) for k, r in runs.items()}
        out[name]["growing"] = {k: growing_chains(r) for k, r in runs.items()}
        peer = skeleton_baseline(
            case.noisy_mask,
            method="medial_axis",
            min_branch_length=length_for_threshold(THRESHOLD, case.noisy_mask.sum()),
        )
        out[name]["skan"] = score(peer.mask, case)
    return out


def test_default_restoration_adds_no_noise_and_no_growing_chain(scores):
    # Pooled over the reduced set: restoration may keep a few foot pixels of a protrusion
    # inside restored circles, never a whole protrusion more than prune-only.
    for field, margin in (("noise_remaining", 0.01), ("protrusions_remaining", 1e-9)):
        ours = np.mean([getattr(s["restore"], field) for s in scores.values()])
        prune = np.mean([getattr(s["prune"], field) for s in scores.values()])
        assert ours <= prune + margin, field
    assert all(s["growing"]["restore"] == 0 for s in scores.values())


@pytest.mark.parametrize("name", ["octopus-2", "spring-1", "octopus-1"])
def test_no_restored_chain_crosses_a_round_head(name):
    # The paper's per-segment rule with slack (0.1.0's default) ran long chains across the
    # round head of octopus-2 and into the inner disc of spring-1: more restored nodes far
    # from every end of the pruned axis. The default keeps restored chains short there.
    if not MPEG7.is_dir():
        pytest.skip("MPEG-7 data not found")
    mask = load_gif(MPEG7 / f"{name}.gif")
    ours = md.denoise(mask)
    old = md.denoise(
        mask, restoration="segment", tolerance=0.2, chains="ends", max_slope=None, min_spread=0.0
    )
    assert growing_chains(ours) == 0
    # The default also regrows side chains (more restored nodes in all); end-node chains alone
    # under the averaged test restore fewer nodes than 0.1.0's per-segment test.
    ends = md.denoise(mask, chains="ends", tolerance=0.1, min_spread=0.0)
    assert (ends.status == md.RESTORED).sum() < (old.status == md.RESTORED).sum()
    longest = {k: longest_reach(r) for k, r in (("ours", ours), ("old", old))}
    assert longest["ours"] < longest["old"]


@pytest.mark.parametrize("name", SHAPES)
def test_specks_and_pinholes_are_removed(name):
    case = make_synthetic(name, resolution=256, count=10, size=(3, 5), rng=7)
    mask = case.noisy_mask.copy()
    rng = np.random.default_rng(3)
    inner = np.argwhere(
        case.clean_mask & np.roll(case.clean_mask, 4, 0) & np.roll(case.clean_mask, -4, 0)
    )
    outside = np.argwhere(~case.noisy_mask)
    for r, c in inner[rng.choice(len(inner), 5, replace=False)]:
        mask[r, c] = False  # 1-px pinholes
    far = outside[rng.choice(len(outside), 200, replace=False)]
    for r, c in far[:5]:
        mask[r, c] = True  # 1-px specks (some may touch the shape; count what is separate)
    from scipy import ndimage

    n_in = ndimage.label(mask, structure=np.ones((3, 3)))[1]
    res = md.denoise(mask, threshold=THRESHOLD)
    assert res.n_objects == 1 and res.removed.specks == n_in - 1
    holes_truth = ndimage.label(ndimage.binary_fill_holes(case.clean_mask) & ~case.clean_mask)[1]
    assert ndimage.label(~res.mask)[1] - 1 == holes_truth
    assert not (res.mask & ~ndimage.binary_dilation(case.noisy_mask, iterations=2)).any()


def pooled(scores, method, field):
    return np.concatenate([getattr(s[method], field) for s in scores.values()])


@pytest.mark.parametrize("name", SHAPES)
def test_restore_removes_noise_like_prune_only(scores, name):
    s = scores[name]
    # Equal noise removal: restoration brings back (almost) no noise pixel.
    assert s["restore"].noise_remaining <= s["prune"].noise_remaining + 0.02
    assert s["restore"].protrusions_remaining <= s["prune"].protrusions_remaining + 1e-9
    # ... and far more than the unpruned axis, which keeps all of it. (Some noise pixels at
    # the foot of a protrusion stay inside kept circles: count whole protrusions too.)
    assert s["unpruned"].noise_remaining > 0.95
    assert s["unpruned"].protrusions_remaining == 1.0
    assert s["restore"].noise_remaining < 0.4
    assert s["restore"].protrusions_remaining <= 0.2


@pytest.mark.parametrize("method", ["restore", "paper"])
def test_restore_reaches_tips_prune_only_does_not(scores, method):
    ours = pooled(scores, method, "tip_shortfall")
    prune = pooled(scores, "prune", "tip_shortfall")
    assert np.median(ours) < np.median(prune) - 2.0
    assert np.mean(ours <= 2.0) > np.mean(prune <= 2.0) + 0.3


def test_default_restore_reaches_nearly_every_corner(scores):
    ours = pooled(scores, "restore", "tip_shortfall")
    assert np.mean(ours <= 2.0) >= 0.85
    assert all(s["restore"].spurious_ends <= 1 for s in scores.values())


def test_restore_beats_branch_length_peer_on_noise(scores):
    for s in scores.values():
        assert s["restore"].protrusions_remaining < s["skan"].protrusions_remaining


#: MPEG-7 silhouettes with rounded ends (the bumps the link test is for) and sharp ones.
LINK_SHAPES = ("elephant-2", "ray-1", "Misk-1", "dog-1", "face-3", "turtle-1", "deer-1",
               "bird-1", "camel-1", "lizzard-1")  # fmt: skip


def test_the_link_test_leaves_less_noise_on_real_shapes_and_keeps_the_corners():
    # Pooled over ten silhouettes with injected protrusions (as the quality benchmark makes
    # them, smaller for speed): the spread test at every link (default) regrows fewer noise
    # pixels than the test at the chain's head only, and reaches nearly as many corners.
    if not MPEG7.is_dir():
        pytest.skip("MPEG-7 data not found")
    from medial_bench import synthetic_from_mask

    noise = {"links": 0, "head": 0}
    reached = {"links": 0, "head": 0}
    for i, name in enumerate(LINK_SHAPES):
        mask = load_gif(MPEG7 / f"{name}.gif")[::2, ::2]
        s = np.sqrt(mask.sum())
        case = synthetic_from_mask(
            np.pad(mask, 12), count=8, size=(0.025 * s, 0.05 * s), corner_scale=0.03 * s, rng=i
        )
        for at in noise:
            res = md.denoise(case.noisy_mask, spread_at=at)
            noise[at] += np.count_nonzero(res.mask & case.noise_mask)
            reached[at] += np.count_nonzero(score(res.mask, case).tip_shortfall <= 2.0)
    assert noise["links"] < noise["head"]
    assert reached["links"] >= 0.95 * reached["head"]
