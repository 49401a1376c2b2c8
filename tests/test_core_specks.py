"""Specks and pinholes below the threshold are removed before the axis is built."""

import numpy as np
import pytest
import shapely
from scipy import ndimage

import medial_denoise as md
from medial_denoise.specks import remove_specks


def cell_with_noise():
    m = np.zeros((120, 120), dtype=bool)
    m[10:110, 10:110] = True  # 10000 px
    m[30, 30] = m[60, 61] = False  # two 1-px pinholes
    m[40:60, 70:90] = False  # a 400 px hole: 4 % of the object
    m[2, 2] = m[115, 3] = True  # two 1-px specks
    m[112:116, 112:116] = True  # a 16 px speck
    return m


@pytest.mark.parametrize("threshold", [0.0, 0.001, 0.005, 0.05])
def test_rule_matches_areas_computed_independently(threshold):
    mask = cell_with_noise()
    res = md.denoise(mask, threshold=threshold)
    labels, n = ndimage.label(mask, structure=np.ones((3, 3)))
    sizes = np.bincount(labels.ravel())[1:]
    # Sampled-loop areas are close to pixel counts for these blocky parts (within 1 px).
    expect_objects = int((sizes >= threshold * sizes.max() + 1).sum())
    assert res.n_objects == expect_objects
    assert res.removed.specks == n - expect_objects
    holes, n_holes = ndimage.label(~mask)
    hole_sizes = np.bincount(holes.ravel())[2:]  # label 1 is the outside
    filled = int((hole_sizes < threshold * (sizes.max() - hole_sizes.sum()) - 1).sum())
    assert int(res.removed.holes.sum()) == filled
    # The reconstruction has exactly the holes left.
    assert ndimage.label(~res.mask)[1] - 1 == n_holes - 1 - filled


def test_keyword_options_keep_them():
    mask = cell_with_noise()
    res = md.denoise(mask, threshold=0.005, remove_specks=False, fill_holes=False)
    assert res.n_objects == 4 and res.removed.specks == 0 and res.removed.holes.sum() == 0
    assert len(res.loops[int(np.argmax(res.object_areas))]) == 4
    only_specks = md.denoise(mask, threshold=0.005, fill_holes=False)
    assert only_specks.n_objects == 1 and len(only_specks.loops[0]) == 4
    only_holes = md.denoise(mask, threshold=0.005, remove_specks=False)
    assert only_holes.n_objects == 4
    assert only_holes.options.as_dict()["remove_specks"] is False


def test_absolute_threshold_and_largest_object_kept():
    mask = cell_with_noise()
    res = md.denoise(mask, threshold_area=10.0)
    assert res.n_objects == 2  # the 16 px speck stays, the 1 px ones go
    huge = md.denoise(mask, threshold_area=1e9)
    assert huge.n_objects == 1 and huge.object_areas[0] > 9000


def test_polygon_specks_and_holes():
    big = shapely.Polygon(
        [(0, 0), (100, 0), (100, 100), (0, 100)],
        [[(10, 10), (11, 10), (11, 11), (10, 11)], [(50, 50), (70, 50), (70, 70), (50, 70)]],
    )
    speck = shapely.box(200, 200, 201, 201)
    res = md.denoise(shapely.MultiPolygon([big, speck]), threshold=0.005)
    assert res.n_objects == 1 and res.removed.specks == 1
    assert res.removed.holes.tolist() == [1] and res.removed.hole_area[0] == pytest.approx(1.0)
    assert len(res.axis.boundary.polygons[0].interiors) == 1
    assert res.geometry.contains(shapely.Point(10.5, 10.5))
    assert not res.geometry.contains(shapely.Point(60, 60))


def test_otsu_coins_lose_their_specks_and_pinholes():
    from skimage import data, filters

    im = data.coins()
    mask = im > filters.threshold_otsu(im)
    raw = md.denoise(mask, remove_specks=False, fill_holes=False)
    res = md.denoise(mask)
    assert res.n_objects < raw.n_objects / 2
    assert res.protected.sum() < raw.protected.sum() / 3
    # No hole left is below the threshold of its object (area before its holes were filled).
    for k, obj in enumerate(res.loops):
        before = res.object_areas[k] - res.removed.hole_area[k]
        for hole in obj[1:]:
            assert shapely.Polygon(hole).area >= 0.005 * before - 1e-9


def test_remove_specks_checks_its_input():
    with pytest.raises(md.InputTypeError, match="Boundary"):
        remove_specks(np.ones((3, 3)), threshold=0.1)
    b = md.sample_boundary(cell_with_noise())
    with pytest.raises(md.ThresholdError):
        remove_specks(b, threshold=2)
    untouched = remove_specks(b, threshold=0.0)
    assert untouched.n_objects == b.n_objects and untouched.removed.specks == 0
