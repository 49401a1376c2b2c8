"""A reduced quality benchmark: the ordering the method promises, on a few noisy shapes."""

import numpy as np
import pytest

import medial_denoise as md
from medial_bench import axis_ends, length_for_threshold, score, skeleton_baseline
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
            "paper": md.denoise(case.noisy_mask, threshold=THRESHOLD, tolerance=0.0),
        }
        out[name] = {k: score(r.mask, case, ends=axis_ends(r)) for k, r in runs.items()}
        peer = skeleton_baseline(
            case.noisy_mask,
            method="medial_axis",
            min_branch_length=length_for_threshold(THRESHOLD, case.noisy_mask.sum()),
        )
        out[name]["skan"] = score(peer.mask, case)
    return out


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
