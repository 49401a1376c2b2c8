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
