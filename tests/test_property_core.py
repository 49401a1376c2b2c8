"""Property tests (hypothesis) of the core invariants on random masks and polygons.

tests/test_core_invariants.py checks these invariants on a few fixed synthetic shapes; here
hypothesis draws the shapes: masks made of ellipses and rectangles with punched holes and
flipped pixels (so specks, pinholes, one-pixel spurs and border contact all occur), and
star-shaped polygons at scales from 0.1 to 1000, some with a hole. The runs are derandomized
(the same examples on every run) and small, so the file takes a few seconds.
"""

import warnings

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import medial_denoise as md
from medial_denoise.boundary import GeometryRepairWarning

# deadline=None: one example is a few denoise calls, whose time on this shared machine
# varies far more than hypothesis' 200 ms default deadline allows for.
PROPERTY = settings(max_examples=20, derandomize=True, deadline=None, database=None)


@st.composite
def masks(draw, max_side=44):
    """(H, W) bool masks: unions of ellipses and rectangles, holes punched, pixels flipped."""
    h = draw(st.integers(6, max_side))
    w = draw(st.integers(6, max_side))
    yy, xx = np.mgrid[0:h, 0:w]
    m = np.zeros((h, w), dtype=bool)
    for _ in range(draw(st.integers(1, 3))):
        cy, cx = draw(st.floats(0, h - 1)), draw(st.floats(0, w - 1))
        ry, rx = draw(st.floats(1.0, h / 2)), draw(st.floats(1.0, w / 2))
        if draw(st.booleans()):
            m |= ((yy - cy) / ry) ** 2 + ((xx - cx) / rx) ** 2 <= 1
        else:
            m |= (abs(yy - cy) <= ry) & (abs(xx - cx) <= rx)
    for _ in range(draw(st.integers(0, 2))):
        cy, cx, r = (
            draw(st.integers(1, h - 2)),
            draw(st.integers(1, w - 2)),
            draw(st.integers(0, 3)),
        )
        m[max(cy - r, 0) : cy + r + 1, max(cx - r, 0) : cx + r + 1] = False
    for _ in range(draw(st.integers(0, 6))):
        m[draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))] ^= True
    assume(m.sum() >= 3)
    return m


@st.composite
def polygons(draw):
    """Star-shaped simple polygons, scaled by 0.1 to 1000 and moved, some with a hole."""
    n = draw(st.integers(3, 20))
    # Angles from positive gaps: no two vertices in (nearly) the same direction.
    gaps = np.array(draw(st.lists(st.floats(0.1, 1.0), min_size=n, max_size=n)))
    angles = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    radii = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    poly = shapely.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    if draw(st.booleans()):
        centre = shapely.Point(draw(st.floats(-0.1, 0.1)), draw(st.floats(-0.1, 0.1)))
        hole = centre.buffer(draw(st.floats(0.05, 0.25)), quad_segs=4)
        if poly.buffer(-0.02).contains(hole):
            poly = shapely.Polygon(poly.exterior.coords, [hole.exterior.coords])
    scale = 10 ** draw(st.floats(-1, 3))
    poly = shapely.affinity.scale(poly, scale, scale, origin=(0, 0))
    poly = shapely.affinity.translate(poly, draw(st.floats(-1e3, 1e3)), draw(st.floats(-1e3, 1e3)))
    assume(poly.is_valid)
    return poly


shapes = st.one_of(masks(), polygons())
thresholds = st.floats(0.0, 0.3)


def denoise(shape, **kwargs):
    # Random polygons are valid by construction; a repair would be a finding, not noise.
    with warnings.catch_warnings():
        warnings.simplefilter("error", GeometryRepairWarning)
        return md.denoise(shape, **kwargs)


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


@PROPERTY
@given(shapes, thresholds, thresholds)
def test_pruning_keeps_a_subset_and_is_monotone_in_the_threshold(shape, t1, t2):
    low, high = sorted((t1, t2))
    axis = md.build_axis(shape)
    unpruned = md.prune(axis, threshold=0.0)
    kept_low = md.prune(axis, threshold=low)
    kept_high = md.prune(axis, threshold=high)
    assert unpruned.all()
    assert not (kept_high & ~kept_low).any()
    # Every kept non-root node has a kept parent: the kept axis stays one tree per object.
    # Specks and pinholes are removed before the axis by default: compare on the raw shape.
    res = denoise(shape, threshold=high, restore=False, remove_specks=False, fill_holes=False)
    np.testing.assert_array_equal(res.kept, kept_high)
    child = np.flatnonzero(res.parents >= 0)
    assert res.kept[res.parents[child[res.kept[child]]]].all()


@PROPERTY
@given(shapes, thresholds)
def test_restored_nodes_are_pruned_nodes_that_hang_on_the_kept_axis(shape, t):
    raw = {"remove_specks": False, "fill_holes": False}  # the stage functions take the raw shape
    pruned_only = denoise(shape, threshold=t, restore=False, **raw)
    res = denoise(shape, threshold=t, **raw)
    np.testing.assert_array_equal(res.status == md.KEPT, pruned_only.kept)
    restored = res.status == md.RESTORED
    assert not (restored & pruned_only.kept).any()
    child = np.flatnonzero(res.parents >= 0)
    on_axis = child[res.kept[child]]
    assert res.kept[res.parents[on_axis]].all()  # restored chains hang on kept nodes
    # The stage functions agree with the pipeline.
    axis = md.build_axis(shape)
    kept = md.prune(axis, threshold=t)
    np.testing.assert_array_equal(md.restore_features(axis, kept, threshold=t), restored)


def object_polygons(res):
    return [shapely.Polygon(loops[0], loops[1:]) for loops in res.loops]


@PROPERTY
@given(shapes)
def test_every_circle_centre_lies_inside_its_object_within_a_spacing(shape):
    res = denoise(shape, threshold=0.0)
    assert np.isfinite(res.centers).all() and (res.radii > 0).all()
    for k, poly in enumerate(object_polygons(res)):
        on = res.objects == k
        if not on.any():
            assert k in res.unprocessed
            continue
        points = shapely.points(res.centers[on])
        h = res.object_spacings[k]
        assert shapely.distance(poly, points).max() <= h + 1e-9 * h
        # No huge circle: a radius exceeds the distance to the boundary by at most a spacing.
        assert (res.radii[on] <= shapely.distance(poly.boundary, points) + h * (1 + 1e-9)).all()


@PROPERTY
@given(masks())
def test_unpruned_reconstruction_of_a_mask_is_the_input(mask):
    res = denoise(mask, threshold=0.0)
    assert not (mask & ~res.mask).any(), "an object pixel is lost by the whole axis"
    assert iou(res.mask, mask) >= 0.99


@PROPERTY
@given(polygons())
def test_unpruned_reconstruction_of_a_polygon_is_the_input(poly):
    geom = denoise(poly, threshold=0.0).geometry
    assert geom.is_valid
    assert geom.symmetric_difference(poly).area <= 0.01 * poly.area


@PROPERTY
@given(shapes, thresholds)
def test_results_are_bit_identical_between_runs(shape, t):
    a = denoise(shape, threshold=t)
    denoise(np.eye(9, dtype=bool), threshold=0.1)  # no state carried between calls
    b = denoise(shape, threshold=t)
    for name in ("centers", "radii", "status", "parents", "gradients", "subtree_areas"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.geometry.wkb == b.geometry.wkb
    if a.mask is not None:
        assert a.mask.tobytes() == b.mask.tobytes()


D4 = {
    "rot90": lambda m: np.rot90(m, 1),
    "rot180": lambda m: np.rot90(m, 2),
    "rot270": lambda m: np.rot90(m, 3),
    "flip-lr": np.fliplr,
    "flip-ud": np.flipud,
    "transpose": lambda m: m.T,
}


@pytest.mark.parametrize("name", sorted(D4))
@settings(PROPERTY, max_examples=8)
@given(mask=masks(), t=st.floats(0.0, 0.05))
def test_mask_result_is_equivariant_under_rotations_and_flips(name, mask, t):
    transform = D4[name]
    a = denoise(mask, threshold=t)
    b = denoise(np.ascontiguousarray(transform(mask)), threshold=t)
    assert a.n_objects == b.n_objects
    # Not bit-identical: the contour's start point and Delaunay's choice among cocircular
    # samples change with the orientation, and with them whether restoration reaches the
    # last pixel of a corner. 150 examples gave IoU >= 0.990; on a tiny mask (a 4 x 17 bar,
    # 68 px) one pixel per corner is already 6 %, so allow 4 pixels or 2 %.
    differ = int((transform(a.mask) != b.mask).sum())
    assert differ <= max(4, 0.02 * int((b.mask | transform(a.mask)).sum())), differ


@PROPERTY
@given(masks(), st.integers(0, 7), st.integers(0, 7), st.integers(0, 7), st.integers(0, 7))
def test_mask_result_is_exactly_equivariant_under_integer_translations(
    mask, top, left, bottom, right
):
    a = denoise(mask, threshold=0.01)
    b = denoise(np.pad(mask, ((top, bottom), (left, right))), threshold=0.01)
    h, w = mask.shape
    inner = b.mask[top : top + h, left : left + w]
    np.testing.assert_array_equal(inner, a.mask)
    assert inner.sum() == b.mask.sum()
    # Shifted coordinates round differently: radii agree to a few ulps, the mask exactly.
    np.testing.assert_allclose(np.sort(b.radii), np.sort(a.radii), rtol=1e-12)


@PROPERTY
@given(polygons(), st.floats(-500, 500), st.floats(-500, 500))
def test_polygon_result_moves_with_the_polygon(poly, dx, dy):
    a = denoise(poly, threshold=0.01)
    b = denoise(shapely.affinity.translate(poly, dx, dy), threshold=0.01)
    assert len(a.radii) == len(b.radii)
    # A small polygon far from the origin loses low bits of its coordinates, so Delaunay may
    # pick the other diagonal of nearly cocircular samples: a few radii move by up to 1e-4
    # (relative) at an offset 2000 times the polygon's size.
    np.testing.assert_allclose(np.sort(b.radii), np.sort(a.radii), rtol=1e-3)
    moved = shapely.affinity.translate(a.geometry, dx, dy)
    assert moved.symmetric_difference(b.geometry).area <= 1e-4 * poly.area
