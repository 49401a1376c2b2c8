import numpy as np
import pytest
from scipy import ndimage
from skimage.measure import find_contours

from medial_denoise._contours import mask_contours


def random_mask(seed, shape=(67, 53)):
    rng = np.random.default_rng(seed)
    m = ndimage.gaussian_filter(rng.random(shape), 2.0) > 0.5
    m[rng.integers(0, shape[0], 20), rng.integers(0, shape[1], 20)] ^= True
    return m


def canonical_set(rings):
    return sorted(tuple(np.round(r, 9).ravel()) for r in rings)


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("connectivity", [1, 2])
@pytest.mark.parametrize("tile", [1, 2, 7, 30])
def test_tiles_give_the_same_loops_as_one_pass(seed, connectivity, tile):
    m = random_mask(seed)
    whole = mask_contours(m, connectivity=connectivity, tile=10_000)
    tiled = mask_contours(m, connectivity=connectivity, tile=tile)
    assert canonical_set(tiled) == canonical_set(whole)


@pytest.mark.parametrize("seed", range(5))
def test_one_pass_matches_skimage_find_contours(seed):
    m = random_mask(seed)
    ours = mask_contours(m, tile=10_000)
    ref = find_contours(np.pad(m, 1).astype(float), 0.5, fully_connected="high")
    ref = [c[:-1, ::-1] - 1.0 for c in ref]
    assert len(ours) == len(ref)
    key = lambda r: (len(r), tuple(np.round(r.min(axis=0), 6)))  # noqa: E731
    for a, b in zip(sorted(ours, key=key), sorted(ref, key=key), strict=True):
        assert {tuple(p) for p in np.round(a, 9)} == {tuple(p) for p in np.round(b, 9)}


def test_loops_start_at_their_lowest_vertex_so_shifts_do_not_change_them():
    m = random_mask(3)
    big = np.zeros((100, 90), bool)
    big[11:78, 5:58] = m
    a = canonical_set(mask_contours(m, tile=16))
    b = canonical_set([r - [5, 11] for r in mask_contours(big, tile=16)])
    assert a == b
