import numpy as np
import pytest
from shapely.geometry import Point, box

import medial_denoise as md
from medial_bench import (
    axis_ends,
    end_branch_errors,
    growing_chains,
    hausdorff,
    iou,
    length_for_threshold,
    noise_remaining,
    protrusions_remaining,
    prune_skeleton,
    reconstruct_from_skeleton,
    score,
    skeleton_baseline,
    symmetric_difference_area,
    tip_reach,
)
from medial_denoise.errors import InputError
from medial_denoise.synthetic import make_synthetic, rasterize


def square(shape=(40, 40), top=10, left=10, side=12):
    m = np.zeros(shape, dtype=bool)
    m[top : top + side, left : left + side] = True
    return m


@pytest.mark.parametrize("mask", [square(), square(side=1), np.ones((5, 7), bool)])
def test_shape_against_itself(mask):
    assert iou(mask, mask) == 1.0
    assert symmetric_difference_area(mask, mask) == 0
    assert hausdorff(mask, mask) == 0.0


@pytest.mark.parametrize(("dx", "dy"), [(1, 0), (0, 3), (2, 2), (5, 1)])
def test_square_against_shifted_square(dx, dy):
    side = 12
    a = square(side=side)
    b = square(top=10 + dy, left=10 + dx, side=side)
    overlap = (side - dx) * (side - dy)
    assert iou(a, b) == pytest.approx(overlap / (2 * side * side - overlap))
    assert symmetric_difference_area(a, b) == 2 * (side * side - overlap)
    assert hausdorff(a, b) == pytest.approx(np.hypot(dx, dy))


def test_disjoint_and_empty_masks():
    a, b = square(top=0, left=0, side=4), square(top=30, left=30, side=4)
    assert iou(a, b) == 0.0
    assert symmetric_difference_area(a, b) == 32
    empty = np.zeros((40, 40), bool)
    assert iou(empty, empty) == 1.0
    assert hausdorff(empty, empty) == 0.0
    assert hausdorff(a, empty) == np.inf


@pytest.mark.parametrize(
    ("corner", "expected"),
    [
        ((21.0, 21.0), 0.0),  # on a pixel centre of the square
        ((21.4, 21.3), 0.5),  # inside the last pixel: distance to its centre
        ((25.0, 21.0), 4.0),  # straight out from an edge
        ((24.0, 25.0), 5.0),  # diagonally out from the corner pixel (3, 4, 5)
        ((15.0, -3.0), 13.0),
    ],
)
def test_tip_reach_corner_at_known_distance(corner, expected):
    m = square()  # pixels 10..21
    assert tip_reach(m, [corner])[0] == pytest.approx(expected)


def test_tip_reach_against_geometry_and_empty():
    g = box(10, 10, 21, 21)
    assert tip_reach(g, [(24.0, 25.0), (12, 12)]).tolist() == pytest.approx([5.0, 0.0])
    assert np.isinf(tip_reach(np.zeros((5, 5), bool), [(1, 1)])).all()
    assert tip_reach(square(), np.empty((0, 2))).shape == (0,)


def test_tip_reach_matches_brute_force():
    rng = np.random.default_rng(3)
    m = rng.random((30, 30)) > 0.8
    pts = rng.uniform(-5, 35, size=(50, 2))
    rows, cols = np.nonzero(m)
    brute = np.hypot(pts[:, None, 0] - cols, pts[:, None, 1] - rows).min(axis=1)
    assert np.allclose(tip_reach(m, pts), brute)


def test_noise_and_protrusion_fractions():
    labels = np.zeros((10, 10), np.int32)
    labels[0, 0:4] = 1
    labels[5, 0:2] = 2
    labels[9, 9] = 3
    rec = np.zeros((10, 10), bool)
    assert noise_remaining(rec, labels > 0) == 0.0
    assert protrusions_remaining(rec, labels) == 0.0
    rec[0, 0:2] = True  # half of protrusion 1
    rec[9, 9] = True  # all of protrusion 3
    assert noise_remaining(rec, labels > 0) == pytest.approx(3 / 7)
    assert protrusions_remaining(rec, labels) == pytest.approx(2 / 3)
    assert protrusions_remaining(rec, labels, min_fraction=0.75) == pytest.approx(1 / 3)
    assert noise_remaining(rec, np.zeros_like(rec)) == 0.0


def test_end_branch_errors_known_counts():
    clean = box(0, 0, 20, 10)
    corners = [(0, 0), (20, 0), (20, 10), (0, 10)]
    centers = [(10, 5), (19, 1), (10, 12.0), (1, 9)]
    radii = [5, 1, 1.0, 1]
    err = end_branch_errors(centers, radii, clean=clean, corners=corners, tolerance=1.5)
    # (10, 12) with r=1 sticks out by 3 > 1.5: spurious. Corners (20, 10) is 10 - 5 = ... far
    # from (10, 5); (19, 1) reaches (20, 0) (gap 0.41), (1, 9) reaches (0, 10).
    assert (err.ends, err.spurious, err.missing) == (4, 1, 2)
    loose = end_branch_errors(centers, radii, clean=clean, corners=corners, allowance=20.0)
    assert loose.missing == 0
    none = end_branch_errors(np.empty((0, 2)), [], clean=clean, corners=corners)
    assert (none.ends, none.spurious, none.missing) == (0, 0, 4)


def test_score_of_clean_and_noisy_truth():
    s = make_synthetic("rectangle", resolution=128, count=5, size=4, rng=1)
    clean = score(s.clean_mask, s)
    assert clean.iou == 1.0 and clean.noise_remaining == 0.0 and clean.hausdorff == 0.0
    assert np.all(clean.tip_shortfall == 0)
    noisy = score(s.noisy_mask, s)
    assert noisy.noise_remaining == 1.0 and noisy.protrusions_remaining == 1.0
    assert noisy.symmetric_difference == s.noise_mask.sum()
    assert 0 < noisy.iou < 1
    assert noisy.hausdorff >= 2
    d = noisy.as_dict()
    assert d["corners"] == 4 and d["ends"] is None


def test_bad_inputs_raise():
    with pytest.raises(InputError):
        iou(np.zeros((3, 3)), np.zeros((3, 4)))
    with pytest.raises(InputError):
        tip_reach(np.zeros((3, 3)), [[1, 2, 3]])
    with pytest.raises(InputError):
        protrusions_remaining(np.zeros((3, 3)), np.zeros((3, 3), int), min_fraction=0)
    with pytest.raises(InputError):
        skeleton_baseline(np.ones((5, 5)), method="thin")


def test_length_for_threshold():
    assert length_for_threshold(0.0025, 40000.0) == pytest.approx(10.0)


def test_reconstruct_from_skeleton_is_union_of_open_discs():
    sk = np.zeros((30, 30), bool)
    sk[10, 10] = sk[20, 18] = True
    d = np.zeros((30, 30))
    d[10, 10], d[20, 18] = 3.0, np.sqrt(5)
    rr, cc = np.mgrid[:30, :30]
    expected = (np.hypot(rr - 10, cc - 10) < 3) | (np.hypot(rr - 20, cc - 18) < np.sqrt(5))
    assert np.array_equal(reconstruct_from_skeleton(sk, d), expected)


def test_prune_skeleton_removes_short_spur_keeps_object():
    sk = np.zeros((20, 40), bool)
    sk[10, 2:38] = True
    sk[5:10, 20] = True  # a 5-pixel spur
    pruned = prune_skeleton(sk, min_length=8)
    assert not pruned[5:9, 20].any()
    assert pruned[10, 2:38].all()
    assert prune_skeleton(sk, min_length=3).sum() == sk.sum()
    star = np.zeros((11, 11), bool)
    star[5, 2:9] = True
    star[2:9, 5] = True  # four short arms: one arm survives
    assert prune_skeleton(star, min_length=10).sum() >= 4


@pytest.mark.parametrize("method", ["skeletonize", "medial_axis"])
def test_skeleton_baseline_rebuilds_a_clean_disc(method):
    disc = rasterize(Point(30, 30).buffer(20), (61, 61))
    res = skeleton_baseline(disc, method=method, min_branch_length=0)
    assert res.mask.dtype == bool and not (res.mask & ~disc).any()
    assert iou(res.mask, disc) > 0.9
    assert not res.mask.flags.writeable


@pytest.mark.parametrize("method", ["skeletonize", "medial_axis"])
def test_skeleton_baseline_removes_a_spur_on_a_thin_bar(method):
    bar = np.zeros((30, 80), bool)
    bar[12:19, 5:75] = True  # odd width: the skeleton is centred
    noisy = bar.copy()
    noisy[8:12, 39:41] = True  # a 4-pixel spur
    res = skeleton_baseline(noisy, method=method, min_branch_length=8)
    assert not res.mask[8:11, 39:41].any()
    assert iou(res.mask, bar) > 0.9


def test_axis_ends_of_a_denoised_rectangle():
    import medial_denoise as md

    m = np.zeros((40, 70), bool)
    m[10:30, 10:60] = True
    res = md.denoise(m, threshold=0.01)
    centers, radii = axis_ends(res)
    # A rectangle's axis ends in its four corners (after restoration).
    corners = np.array([[10, 10], [59, 10], [59, 29], [10, 29]], float)
    gap = np.hypot(*(corners[:, None] - centers[None]).transpose(2, 0, 1)) - radii
    assert len(centers) >= 4
    assert gap.min(axis=1).max() < 2.5


def test_growing_chains_counts_chains_that_grow_past_a_narrowing():
    class Fake:
        # 0 <- 1 <- 2 <- 3 (kept, then restored) and 0 <- 4 <- 5 (restored, shrinking)
        parents = np.array([-1, 0, 1, 2, 0, 4])
        status = np.array([md.KEPT, md.RESTORED, md.RESTORED, md.RESTORED, md.RESTORED, 2])
        radii = np.array([5.0, 3.0, 2.0, 4.0, 4.0, 3.5])
        objects = np.zeros(6, int)
        object_spacings = np.array([1.0])

    assert growing_chains(Fake) == 1
    Fake.radii = np.array([5.0, 3.0, 2.0, 3.0, 4.0, 3.5])  # grows by exactly one spacing
    assert growing_chains(Fake) == 0
