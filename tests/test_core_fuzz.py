"""Random masks and polygons: no crash, and the basic invariants hold."""

import warnings

import numpy as np
import pytest
import shapely
from scipy import ndimage

import medial_denoise as md
from medial_denoise.boundary import GeometryRepairWarning


def random_mask(seed):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(3, 60, size=2)
    sigma = rng.uniform(0.0, 3.0)
    field = rng.random((h, w))
    if sigma > 0.3:
        field = ndimage.gaussian_filter(field, sigma)
    mask = field > np.quantile(field, rng.uniform(0.2, 0.9))
    if not mask.any():
        mask[h // 2, w // 2] = True
    return mask


@pytest.mark.parametrize("seed", range(60))
@pytest.mark.parametrize("threshold", [0.0, 0.01, 0.2])
def test_random_masks(seed, threshold):
    mask = random_mask(seed)
    res = md.denoise(mask, threshold=threshold, connectivity=1 + seed % 2)
    assert np.isfinite(res.radii).all() and np.isfinite(res.centers).all()
    # Nothing appears far from the input with its filled pinholes.
    near = ndimage.binary_dilation(ndimage.binary_fill_holes(mask), structure=np.ones((3, 3)))
    assert not (res.mask & ~near).any()
    kept_objects = set(res.objects[res.kept].tolist()) | set(res.unprocessed)
    assert kept_objects == set(range(res.n_objects))
    if threshold == 0.0:
        # Every object pixel is covered by the whole axis.
        assert not (mask & ~res.mask).any()


@pytest.mark.parametrize("seed", range(60))
def test_every_circle_contains_its_triangle(seed):
    # The reconstruction (triangles plus caps) is the union of the circles only if so.
    axis = md.build_axis(random_mask(seed))
    corners = axis.samples[axis.triangles]  # (N, 3, 2)
    d = np.hypot(*(corners - axis.centers[:, None, :]).transpose(2, 0, 1))
    assert (d <= axis.radii[:, None] * (1 + 1e-9) + 1e-9).all()


@pytest.mark.parametrize("seed", range(40))
def test_random_polygons(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 40))
    angles = np.sort(rng.uniform(0, 2 * np.pi, n)) if seed % 3 else rng.uniform(0, 7, n)
    radii = rng.uniform(0.2, 1.0, n) * 10 ** rng.uniform(-3, 6)
    poly = shapely.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GeometryRepairWarning)
        try:
            res = md.denoise(poly, threshold=0.01)
        except md.GeometryError as exc:  # refused with a message, not processed into garbage
            assert str(exc)
            return
    assert np.isfinite(res.radii).all()
    geom = res.geometry
    assert geom.is_valid and not geom.is_empty
    target = shapely.make_valid(poly)
    assert geom.difference(target.buffer(1e-6 * np.sqrt(target.area))).area <= 0.05 * target.area
