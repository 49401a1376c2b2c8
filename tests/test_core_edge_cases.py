import numpy as np
import pytest
import shapely

import medial_denoise as md


def canvas(h=40, w=40):
    return np.zeros((h, w), bool)


def one_pixel():
    m = canvas(5, 5)
    m[2, 2] = True
    return m


def line():
    m = canvas(20, 40)
    m[10, 5:35] = True
    return m


def diagonal_line():
    m = canvas(30, 30)
    m[np.arange(5, 25), np.arange(5, 25)] = True
    return m


def touching_border():
    m = canvas(30, 30)
    m[0:20, 0:30] = True
    return m


def tiny_hole():
    m = canvas(30, 30)
    m[5:25, 5:25] = True
    m[15, 15] = False
    return m


def objects_with_holes_and_island():
    m = canvas(60, 80)
    m[2:40, 2:40] = True
    m[10:30, 10:30] = False
    m[15:25, 15:25] = True  # an island in the hole
    m[18:21, 18:21] = False  # a hole in the island
    m[5:50, 50:75] = True
    m[30:33, 60:63] = False
    return m


def two_sizes():
    m = canvas(200, 200)
    m[10:190, 10:150] = True
    m[100, 180] = True
    return m


@pytest.mark.parametrize(
    "make",
    [
        one_pixel,
        line,
        diagonal_line,
        touching_border,
        tiny_hole,
        objects_with_holes_and_island,
        two_sizes,
    ],
)
@pytest.mark.parametrize("threshold", [0.0, 0.01])
def test_edge_case_masks_reconstruct_every_object(make, threshold):
    # With speck and pinhole removal off, every object and hole survives any threshold.
    mask = make()
    res = md.denoise(mask, threshold=threshold, remove_specks=False, fill_holes=False)
    assert res.mask.shape == mask.shape
    # Every input object is still there, and nothing appears far from the input.
    from scipy import ndimage

    labels, n = ndimage.label(mask, structure=np.ones((3, 3)))
    assert res.n_objects == n
    for k in range(1, n + 1):
        assert (res.mask & (labels == k)).any(), f"object {k} lost"
    near = ndimage.binary_dilation(mask, iterations=1)
    assert not (res.mask & ~near).any()
    if threshold == 0:
        iou = (res.mask & mask).sum() / (res.mask | mask).sum()
        assert iou >= 0.9


def test_holes_go_to_the_object_around_them():
    res = md.denoise(objects_with_holes_and_island(), threshold=0.01, fill_holes=False)
    assert sorted(len(lp) for lp in res.loops) == [2, 2, 2]
    from scipy import ndimage

    assert ndimage.label(~res.mask)[1] == 1 + 3


def test_one_pixel_line_reconstruction_is_the_line():
    res = md.denoise(line(), threshold=0.0)
    np.testing.assert_array_equal(res.mask, line())


def test_tiny_hole_survives_pruning_unless_filled():
    res = md.denoise(tiny_hole(), threshold=0.05, fill_holes=False)
    assert not res.mask[15, 15]
    assert res.protected.any()
    filled = md.denoise(tiny_hole(), threshold=0.05)
    assert filled.mask[15, 15] and not filled.protected.any()
    assert filled.removed.holes.tolist() == [1]
    assert filled.object_summary()[0]["holes_filled"] == 1
    # A hole at or above the threshold stays (areas are those of the sampled loops).
    ratio = filled.removed.hole_area[0] / filled.object_areas[0]
    assert not md.denoise(tiny_hole(), threshold=0.9 * ratio).mask[15, 15]
    assert md.denoise(tiny_hole(), threshold=1.1 * ratio).mask[15, 15]


def test_small_object_is_pruned_relative_to_its_own_area():
    res = md.denoise(two_sizes(), threshold=0.01, remove_specks=False)
    summary = res.object_summary()
    assert summary[1]["area"] < 0.001 * summary[0]["area"]
    assert summary[1]["threshold_area"] == pytest.approx(0.01 * summary[1]["area"])
    assert res.mask[100, 180]
    # By default the pixel beside the big object is a speck and is dropped.
    dropped = md.denoise(two_sizes(), threshold=0.01)
    assert dropped.n_objects == 1 and not dropped.mask[100, 180]
    assert dropped.removed.specks == 1
    assert dropped.removed.speck_area == pytest.approx(summary[1]["area"])


def test_polygon_with_collinear_vertices():
    poly = shapely.Polygon([(0, 0), (5, 0), (10, 0), (10, 5), (10, 10), (0, 10), (0, 5)])
    res = md.denoise(poly, threshold=0.0, spacing=0.5)
    assert res.mask is None
    assert res.geometry.symmetric_difference(poly).area < 0.01 * poly.area
    assert np.isfinite(res.radii).all() and res.radii.max() <= 5 * np.sqrt(2) + 1e-9


def test_explicit_loops_with_a_hole():
    outer = np.array([[0, 0], [20, 0], [20, 20], [0, 20]], float)
    hole = np.array([[8, 8], [12, 8], [12, 12], [8, 12]], float)
    res = md.denoise([outer, hole], threshold=0.01, spacing=0.5)
    assert res.n_objects == 1 and len(res.loops[0]) == 2
    assert res.geometry.contains(shapely.Point(2, 2))
    assert not res.geometry.contains(shapely.Point(10, 10))


def test_absolute_threshold_and_result_helpers():
    m = canvas(60, 60)
    m[10:50, 10:50] = True
    m[29:31, 50:54] = True  # a 2 x 4 px bump: below 30 px² and shorter than sqrt(30)
    res = md.denoise(m, threshold_area=30.0)
    assert res.options.threshold_area == 30.0 and res.options.threshold is None
    assert res.object_thresholds.tolist() == [30.0]
    assert not res.mask[30, 52] and res.mask[30, 30]
    with pytest.raises(ValueError, match="read-only"):
        res.radii[0] = 1.0
    seg = res.segments()
    assert res.kept[seg].all()
    g = res.to_networkx()
    assert g.number_of_nodes() == res.kept.sum() and g.number_of_edges() == len(seg)
    branches = res.branches()
    assert sum(len(b) - 1 for b in branches) == len(seg)
    assert set(res.status_names) <= {"kept", "restored", "pruned"}


@pytest.mark.parametrize("offset", [1e3, 1e5, 1e6])
def test_small_polygon_far_from_the_origin_keeps_its_axis(offset):
    # Qhull on raw coordinates lost most triangles of a 1-unit shape 1e6 away (nybb's
    # islands in feet): the axis and the reconstruction must not depend on where it lies.
    from shapely import affinity

    shape = shapely.Polygon([(0, 0), (1, 0.2), (1.3, 1), (0.4, 1.4), (-0.2, 0.8)])
    near = md.denoise(shape, threshold=0.0)
    far_shape = affinity.translate(shape, offset, -offset / 3)
    far = md.denoise(far_shape, threshold=0.0)
    # (At 1e7 and beyond, the input's own coordinates are too coarse for spacing 0.01:
    # collinear samples are no longer collinear and their caps stick out by a few %.)
    assert abs(far.axis.n_nodes - near.axis.n_nodes) <= 0.05 * near.axis.n_nodes
    assert far.geometry.symmetric_difference(far_shape).area < 0.01 * shape.area
