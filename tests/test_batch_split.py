"""One input split by object across workers gives the one-process result exactly."""

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.batch import denoise_split, merge_axes, split_by_object
from medial_denoise.errors import InputError


def _many_objects():
    rng = np.random.default_rng(5)
    mask = np.zeros((160, 200), dtype=bool)
    for r in range(4):
        for c in range(5):
            h, w = rng.integers(12, 30, size=2)
            mask[8 + 38 * r : 8 + 38 * r + h, 6 + 38 * c : 6 + 38 * c + w] = True
    mask[20:24, 20:24] = False  # a hole
    mask[150, 190] = True  # a lone pixel (kept as it is)
    mask[1:3, 100:140] = rng.random((2, 40)) > 0.3  # ragged thin noise
    return mask


@pytest.mark.parametrize("parts", [1, 2, 3, 7, 1000])
@pytest.mark.parametrize("kwargs", [{"threshold": 0.01}, {"threshold_area": 5, "restore": False}])
def test_split_equals_one_process(parts, kwargs):
    mask = _many_objects()
    one = md.denoise(mask, **kwargs)
    split = denoise_split(mask, jobs=1, parts=parts, **kwargs)
    assert split == one
    assert np.array_equal(split.mask, one.mask)
    assert split.object_summary() == one.object_summary()


def test_split_over_two_processes_equals_one_process():
    mask = _many_objects()
    assert denoise_split(mask, jobs=2, threshold=0.005) == md.denoise(mask, threshold=0.005)


def test_split_of_a_multipolygon_equals_one_process():
    geom = shapely.MultiPolygon(
        [shapely.box(3 * k, 0, 3 * k + 2, 1 + k).buffer(0.2, quad_segs=3) for k in range(5)]
    )
    one = md.denoise(geom, threshold=0.01)
    split = denoise_split(geom, jobs=1, parts=3, threshold=0.01)
    assert split == one
    assert shapely.to_wkb(split.geometry) == shapely.to_wkb(one.geometry)


@pytest.mark.parametrize("parts", [1, 2, 5, 40])
def test_split_by_object_keeps_every_object_in_order(parts):
    boundary = md.sample_boundary(_many_objects())
    pieces = split_by_object(boundary, parts=parts)
    assert 1 <= len(pieces) <= min(parts, boundary.n_objects)
    assert all(p.n_objects >= 1 for p in pieces)
    loops = [obj for p in pieces for obj in p.loops]
    assert len(loops) == boundary.n_objects
    assert all(a is b for a, b in zip(loops, boundary.loops, strict=True))
    axis = merge_axes([md.build_axis(p) for p in pieces], boundary)
    whole = md.build_axis(boundary)
    for name in ("samples", "triangles", "neighbors", "parents", "roots", "subtree_areas"):
        assert np.array_equal(getattr(axis, name), getattr(whole, name)), name


@pytest.mark.parametrize("parts", [0, -1, 1.5])
def test_bad_parts_is_an_input_error(parts):
    with pytest.raises(InputError, match="parts must be an integer"):
        split_by_object(md.sample_boundary(_many_objects()), parts=parts)


def _tall_mask():
    """Objects across the tile rows of contour tracing (rows 511/512, 1023/1024), with holes."""
    rng = np.random.default_rng(11)
    mask = np.zeros((1300, 260), dtype=bool)
    for k, top in enumerate([0, 300, 490, 700, 1000, 1200]):
        h = int(rng.integers(40, 100))
        mask[top : top + h, 10 + 40 * k : 45 + 40 * k] = True
    mask[495:530, 100:110] = False  # a hole across row 511
    mask[505:520, 180:240] = True  # an object from one tile row into the next
    mask[1000:1060, 0:3] = rng.random((60, 3)) > 0.4  # ragged, on the left border
    return mask


@pytest.mark.parametrize("parts", [1, 2, 3, 7])
@pytest.mark.parametrize("connectivity", [1, 2])
def test_split_with_contours_traced_in_bands_equals_one_process(parts, connectivity):
    mask = _tall_mask()
    one = md.denoise(mask, threshold=0.005, connectivity=connectivity)
    split = denoise_split(mask, jobs=1, parts=parts, threshold=0.005, connectivity=connectivity)
    assert split == one
    assert np.array_equal(split.mask, one.mask)
    for a, b in zip(split.axis.boundary.loops, one.axis.boundary.loops, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_split_on_a_pool_kept_for_several_inputs_equals_one_process():
    import concurrent.futures as cf
    import multiprocessing

    ctx = multiprocessing.get_context("forkserver")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        for mask in (_tall_mask(), _many_objects()):
            split = denoise_split(mask, pool=pool, threshold=0.005)
            assert split == md.denoise(mask, threshold=0.005)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("bands", [1, 2, 3, 50])
@pytest.mark.parametrize("tile", [16, 64])
def test_bands_traced_apart_and_joined_are_the_contours_of_the_whole(seed, bands, tile):
    from medial_denoise._contours import contour_loops, join_bands, tile_bands, trace_band

    rng = np.random.default_rng(seed)
    h, w = rng.integers(1, 300, size=2)
    mask = rng.random((h, w)) < rng.uniform(0.05, 0.9)
    xy, starts = contour_loops(mask, tile=tile)
    cut = tile_bands(mask.shape, bands, tile=tile)
    rows = [r for b in cut for r in b[2]]
    assert rows[0][0] == 0 and rows[-1][1] == h + 1  # every padded row, in order
    assert all(a[1] == b[0] for a, b in zip(rows[:-1], rows[1:], strict=True))
    assert len(cut) == min(bands, -(-(h + 1) // tile))  # never more bands than tile rows
    traced = [
        trace_band(mask[lo:hi], b, shape=mask.shape, tile=tile) for b in cut for lo, hi, _ in [b]
    ]
    got_xy, got_starts = join_bands(traced)
    assert np.array_equal(got_xy, xy)
    assert np.array_equal(got_starts, starts)


def test_a_bad_mask_fails_as_in_one_process():
    from medial_denoise.errors import EmptyInputError

    with pytest.raises(EmptyInputError, match="no object"):
        denoise_split(np.zeros((30, 30), dtype=bool), jobs=1, threshold=0.01)
    with pytest.raises(InputError, match="parts must be an integer"):
        denoise_split(_many_objects(), jobs=1, parts=0, threshold=0.01)
