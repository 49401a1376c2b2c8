"""Invariants of the axis and of the whole pipeline, on generated and real shapes."""

import numpy as np
import pytest
import shapely
from scipy import ndimage

import medial_denoise as md
from medial_bench.data import load_gif
from medial_denoise.synthetic import make_synthetic


def synthetic_masks():
    out = {}
    for name in ("star", "pencil", "leaf", "holes", "neck", "animal"):
        out[name] = make_synthetic(name, resolution=160, count=8, size=(2, 4), rng=3).noisy_mask
    two = np.zeros((120, 160), bool)
    two[10:110, 10:110] = True
    two[50:53, 130:133] = True
    out["two_sizes"] = two
    return out


MASKS = synthetic_masks()


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


def object_polygons(res):
    return [shapely.Polygon(lp[0], lp[1:]) for lp in res.loops]


@pytest.mark.parametrize("name", sorted(MASKS))
def test_axis_is_finite_and_every_centre_inside_its_object(name):
    res = md.denoise(MASKS[name], threshold=0.0)
    assert np.isfinite(res.centers).all() and np.isfinite(res.radii).all()
    assert np.isfinite(res.gradients).all() and (res.radii > 0).all()
    polys = object_polygons(res)
    for k, poly in enumerate(polys):
        on = res.objects == k
        d = shapely.distance(poly, shapely.points(res.centers[on]))
        assert d.max() <= res.object_spacings[k], f"object {k}: centre {d.max():.2f} outside"
        # No huge circle: a radius never exceeds the distance to the boundary by a spacing.
        to_edge = shapely.distance(poly.boundary, shapely.points(res.centers[on]))
        assert (res.radii[on] <= to_edge + res.object_spacings[k] + 1e-9).all()


@pytest.mark.parametrize("name", sorted(MASKS))
@pytest.mark.parametrize("threshold", [0.0, 0.005, 0.05])
def test_kept_axis_is_one_tree_per_object(name, threshold):
    res = md.denoise(MASKS[name], threshold=threshold)
    kept = res.kept
    child = np.flatnonzero(res.parents >= 0)
    assert kept[res.parents[child[kept[child]]]].all(), "a kept node has a pruned parent"
    roots = np.flatnonzero(res.parents < 0)
    assert sorted(res.objects[roots].tolist()) == list(range(res.n_objects))
    assert kept[roots].all()


@pytest.mark.parametrize("name", sorted(MASKS))
def test_pruning_is_monotone_in_the_threshold(name):
    axis = md.build_axis(MASKS[name])
    previous = np.ones(axis.n_nodes, bool)
    for t in [0.0, 0.001, 0.005, 0.01, 0.05, 0.2]:
        kept = md.prune(axis, threshold=t)
        assert not (kept & ~previous).any()
        previous = kept
    assert md.prune(axis, threshold=0.0).all()


@pytest.mark.parametrize("threshold", [0.0, 0.01, 0.05])
def test_objects_with_holes_keep_their_holes(threshold):
    mask = MASKS["holes"]
    res = md.denoise(mask, threshold=threshold, fill_holes=False)
    holes_in = ndimage.label(~mask)[1] - 1
    holes_out = ndimage.label(~res.mask)[1] - 1
    assert holes_in >= 2 and holes_out == holes_in
    assert res.protected.any()


def test_translation_moves_the_result_with_the_shape():
    mask = MASKS["star"]
    a = md.denoise(mask, threshold=0.01)
    big = np.zeros((200, 230), bool)
    big[17:177, 41:201] = mask
    b = md.denoise(big, threshold=0.01)
    np.testing.assert_array_equal(b.mask[17:177, 41:201], a.mask)
    assert not b.mask[:17].any() and not b.mask[:, :41].any()

    # Qhull may list the triangles in another order: compare the nodes as sorted records.
    def records(res, shift):
        rec = np.column_stack([res.centers - shift, res.radii, res.status])
        return rec[np.lexsort(np.round(rec, 6).T[::-1])]

    np.testing.assert_allclose(records(b, [41, 17]), records(a, [0, 0]), atol=1e-6)


@pytest.mark.parametrize("name", ["star", "leaf", "holes"])
def test_rotation_by_90_degrees_rotates_the_result(name):
    mask = MASKS[name]
    a = md.denoise(mask, threshold=0.01)
    b = md.denoise(np.rot90(mask), threshold=0.01)
    assert iou(np.rot90(a.mask), b.mask) > 0.995
    assert abs(a.kept.sum() - b.kept.sum()) <= 0.05 * a.kept.sum()


def test_scaling_a_polygon_scales_the_result():
    s = make_synthetic("star", resolution=200, count=6, size=(3, 5), rng=5)
    poly = s.clean
    a = md.denoise(poly, threshold=0.01)
    big = shapely.affinity.scale(poly, 7.0, 7.0, origin=(0, 0))
    b = md.denoise(big, threshold=0.01)
    assert len(a.radii) == len(b.radii)
    np.testing.assert_allclose(np.sort(b.radii), 7.0 * np.sort(a.radii), rtol=1e-6)
    assert np.bincount(a.status).tolist() == np.bincount(b.status).tolist()
    scaled = shapely.affinity.scale(a.geometry, 7.0, 7.0, origin=(0, 0))
    assert scaled.symmetric_difference(b.geometry).area < 1e-4 * b.geometry.area


@pytest.mark.parametrize("k", [-40, -20, 20, 40])
@pytest.mark.parametrize("name", ["star", "leaf", "animal"])
def test_a_polygon_of_any_size_gives_the_same_axis(name, k):
    # Scaling by 2**k is exact in floating point, so every relative test gives the same
    # answer. A shape under about 1e-10 wide (2**-40 is 9e-13) lost its restored chains:
    # the gradients counted a step shorter than an absolute 1e-12 as no step at all.
    poly = make_synthetic(name, resolution=128, count=6, size=(2, 4), rng=3).noisy
    s = 2.0**k
    a = md.denoise(poly)
    b = md.denoise(shapely.affinity.scale(poly, s, s, origin=(0, 0)))
    assert (a.status == md.RESTORED).any()
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.radii * s, b.radii)


def test_results_are_bit_identical_between_runs():
    mask = MASKS["animal"]
    a = md.denoise(mask, threshold=0.005)
    b = md.denoise(mask, threshold=0.005)
    for field in ("centers", "radii", "status", "parents", "gradients", "subtree_areas", "mask"):
        assert getattr(a, field).tobytes() == getattr(b, field).tobytes(), field
    assert a.geometry.wkb == b.geometry.wkb


def brute_force_mask(res):
    h, w = res.mask.shape
    yy, xx = np.mgrid[0:h, 0:w]
    out = np.zeros((h, w), bool)
    for (cx, cy), r in zip(res.centers[res.kept], res.radii[res.kept], strict=True):
        out |= (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r * (1 + 1e-12)
    return out


@pytest.mark.parametrize("name", ["star", "holes", "two_sizes"])
@pytest.mark.parametrize("threshold", [0.0, 0.02])
def test_mask_is_exactly_the_pixels_inside_kept_circles(name, threshold):
    res = md.denoise(MASKS[name], threshold=threshold)
    np.testing.assert_array_equal(res.mask, brute_force_mask(res))


@pytest.mark.parametrize("threshold", [0.0, 0.01])
def test_geometry_agrees_with_mask(threshold):
    res = md.denoise(MASKS["leaf"], threshold=threshold)
    h, w = res.mask.shape
    yy, xx = np.mgrid[0:h, 0:w]
    inside = shapely.contains_xy(res.geometry, xx.ravel(), yy.ravel()).reshape(h, w)
    # The polygon is inscribed within circle_tolerance, so only pixels that close differ.
    assert (inside & ~res.mask).sum() == 0
    rows, cols = np.nonzero(res.mask & ~inside)
    gap = shapely.distance(res.geometry, shapely.points(np.column_stack([cols, rows])))
    assert (gap <= 0.1 * res.object_spacings[0] + 1e-9).all()


def test_unpruned_reconstruction_matches_the_input_on_mpeg7(mpeg7_dir):
    files = sorted(mpeg7_dir.glob("*.gif"))[::20]
    assert len(files) >= 50
    scores = {}
    for f in files:
        mask = load_gif(f)
        res = md.denoise(mask, threshold=0.0)
        scores[f.name] = iou(res.mask, mask)
    worst = min(scores, key=scores.get)
    assert scores[worst] >= 0.99, f"{worst}: IoU {scores[worst]:.4f}"
