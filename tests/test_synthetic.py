import numpy as np
import pytest
import shapely
from scipy import ndimage
from shapely.geometry import Point, Polygon, box

from medial_bench.ground_truth import detect_corners, mask_to_polygon, synthetic_from_mask
from medial_denoise.errors import InputError, InputTypeError
from medial_denoise.synthetic import (
    PROTRUSION_KINDS,
    SHAPE_NAMES,
    add_protrusions,
    clean_shape,
    make_synthetic,
    rasterize,
    sharp_corners,
)


@pytest.fixture(scope="module", params=SHAPE_NAMES)
def shape(request):
    return make_synthetic(request.param, resolution=200, count=10, size=(3, 6), rng=11)


def test_clean_shape_is_one_valid_polygon_inside_the_raster(shape):
    assert isinstance(shape.clean, Polygon) and shape.clean.is_valid
    x0, y0, x1, y1 = shape.noisy.bounds
    assert x0 >= 0 and y0 >= 0 and x1 <= 199 and y1 <= 199
    # The clean mask is the clean polygon rasterised, and covers about its area.
    assert abs(shape.clean_mask.sum() - shape.clean.area) < 0.05 * shape.clean.area


def test_masks_are_consistent(shape):
    assert not (shape.noise_mask & shape.clean_mask).any()
    assert np.array_equal(shape.noisy_mask, shape.clean_mask | shape.noise_mask)
    assert np.array_equal(shape.noise_mask, shape.protrusion_labels > 0)
    assert shape.protrusion_labels.max() <= len(shape.protrusions)
    _, n_parts = ndimage.label(shape.noisy_mask, structure=np.ones((3, 3)))
    assert n_parts == 1  # all noise is attached to the shape
    # Every noise pixel centre lies in its own protrusion.
    rows, cols = np.nonzero(shape.noise_mask)
    labels = shape.protrusion_labels[rows, cols] - 1
    for i, p in enumerate(shape.protrusions):
        on = labels == i
        assert shapely.intersects_xy(p, cols[on], rows[on]).all()


def test_protrusions_are_outside_separate_and_sized(shape):
    assert len(shape.protrusions) == 10
    for i, p in enumerate(shape.protrusions):
        assert p.intersection(shape.clean).area < 1e-6
        height = shapely.distance(shape.clean, shapely.points(np.asarray(p.exterior.coords))).max()
        assert 0.9 * 3 <= height <= 6 + 1e-6
        for q in shape.protrusions[i + 1 :]:
            assert p.distance(q) >= 2.0 - 1e-9


def test_corners_are_sharp_convex_vertices_away_from_noise(shape):
    assert len(shape.corners) >= 3
    assert np.all((shape.corner_angles > 0) & (shape.corner_angles <= 120))
    on_outline = shapely.distance(shape.clean.boundary, shapely.points(shape.corners))
    assert on_outline.max() < 1e-9
    for p in shape.protrusions:
        assert shapely.distance(p, shapely.points(shape.corners)).min() >= 3 * 6 - 1e-9


def test_known_corner_counts():
    expect = {"star": 5, "pencil": 3, "rectangle": 4, "holes": 4, "neck": 8}
    for name, n in expect.items():
        assert len(sharp_corners(clean_shape(name))[0]) == n, name
    pencil_angles = sharp_corners(clean_shape("pencil"))[1]
    assert np.isclose(pencil_angles.min(), 2 * np.degrees(np.arctan(0.04 / 0.2)))


def test_holes_shape_has_two_holes_in_its_mask():
    s = make_synthetic("holes", resolution=160, count=4, rng=0)
    assert len(s.clean.interiors) == 2
    _, n_background = ndimage.label(~s.clean_mask)
    assert n_background == 3


@pytest.mark.parametrize("seed", [0, 5])
def test_seed_reproduces_exactly(seed):
    a = make_synthetic("star", resolution=128, count=6, size=4, rng=seed)
    b = make_synthetic("star", resolution=128, count=6, size=4, rng=seed)
    c = make_synthetic("star", resolution=128, count=6, size=4, rng=seed + 1)
    assert np.array_equal(a.noisy_mask, b.noisy_mask)
    assert all(p.equals(q) for p, q in zip(a.protrusions, b.protrusions, strict=True))
    assert not np.array_equal(a.noisy_mask, c.noisy_mask)


@pytest.mark.parametrize("region", [(0.0, 0.3), (0.5, 0.9)])
def test_region_limits_noise_to_part_of_the_outline(region):
    s = make_synthetic("rectangle", resolution=200, count=6, size=4, region=region, rng=3)
    ring = shapely.LinearRing(np.asarray(s.clean.exterior.coords))
    for p in s.protrusions:
        at = ring.project(p.centroid) / ring.length
        assert region[0] - 0.02 <= at <= region[1] + 0.02


@pytest.mark.parametrize("kind", PROTRUSION_KINDS)
def test_each_kind_has_its_nominal_area_on_a_straight_edge(kind):
    (p,) = add_protrusions(box(0, 0, 200, 200), count=1, size=6, kinds=[kind], rng=4)
    expected = {"triangle": 18.0, "spike": 6.0, "bump": np.pi * 9 * 6 / 4}[kind]
    assert p.area == pytest.approx(expected, rel=0.02)


def test_count_zero_gives_clean_shape():
    s = make_synthetic("pencil", resolution=128, count=0, rng=0)
    assert not s.noise_mask.any() and s.protrusions == ()


def test_result_is_read_only():
    s = make_synthetic("star", resolution=96, count=3, size=3, rng=0)
    with pytest.raises(ValueError):
        s.noisy_mask[0, 0] = True
    with pytest.raises(AttributeError):
        s.name = "x"


@pytest.mark.parametrize(
    "kwargs",
    [
        {"size": 0},
        {"size": (5, 2)},
        {"kinds": ["blob"]},
        {"kinds": []},
        {"region": (0.6, 0.2)},
        {"count": -1},
        {"count": 400, "size": 6},
    ],
)
def test_bad_noise_arguments_raise(kwargs):
    args = {"count": 3, "size": 4, "rng": 0, **kwargs}
    with pytest.raises(InputError):
        make_synthetic("star", resolution=96, **args)


def test_bad_names_and_types_raise():
    with pytest.raises(InputError, match="unknown shape"):
        clean_shape("cat")
    with pytest.raises(InputTypeError):
        sharp_corners(Point(0, 0))


def test_rasterize_uses_pixel_centres():
    m = rasterize(box(0.5, 0.5, 3.0, 1.5), (3, 5))
    assert m.astype(int).tolist() == [[0, 0, 0, 0, 0], [0, 1, 1, 1, 0], [0, 0, 0, 0, 0]]
    tri = Polygon([(0.2, 0.2), (9.7, 1.3), (4.1, 7.9)])
    brute = np.array([[tri.covers(Point(c, r)) for c in range(11)] for r in range(9)])
    assert np.array_equal(rasterize(tri, (9, 11)), brute)
    assert not rasterize(box(-9, -9, -1, -1), (4, 4)).any()


@pytest.mark.parametrize("seed", range(6))
def test_rasterize_counts_centres_on_the_boundary(seed):
    # Vertices on the pixel grid and half-way between: many centres lie on edges and vertices.
    rng = np.random.default_rng(seed)
    parts = shapely.get_parts(shapely.make_valid(Polygon(rng.integers(0, 25, (9, 2)) / 2)))
    poly = shapely.union_all([q for q in parts if isinstance(q, Polygon)])
    assert not poly.is_empty
    brute = np.array([[poly.covers(Point(c, r)) for c in range(15)] for r in range(14)])
    on_edge = np.array([[poly.boundary.covers(Point(c, r)) for c in range(15)] for r in range(14)])
    assert on_edge.any()
    assert np.array_equal(rasterize(poly, (14, 15)), brute)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mask_outline_rasterises_back_to_the_mask(seed):
    rng = np.random.default_rng(seed)
    m = ndimage.binary_opening(ndimage.gaussian_filter(rng.random((60, 70)), 3) > 0.5)
    m[20:30, 30:40] = True
    m[24:26, 34:36] = False  # a hole
    poly = mask_to_polygon(m)
    assert poly.is_valid
    assert np.array_equal(rasterize(poly, m.shape), m)


def test_detect_corners_finds_rectangle_corners_in_a_mask():
    poly = box(20.3, 15.6, 80.2, 50.4)
    m = rasterize(poly, (70, 100))
    found, angles = detect_corners(mask_to_polygon(m))
    true, _ = sharp_corners(poly)
    assert len(found) == 4
    d = np.hypot(*(found[:, None, :] - true[None, :, :]).transpose(2, 0, 1))
    assert d.min(axis=0).max() < 2.0
    assert np.all(np.abs(angles - 90) < 15)


def test_synthetic_from_mask_keeps_the_mask_as_truth():
    m = rasterize(clean_shape("star", resolution=150), (150, 150))
    before = m.copy()
    s = synthetic_from_mask(m, count=6, size=4, rng=9)
    assert np.array_equal(m, before)
    assert np.array_equal(s.clean_mask, m)
    assert s.noise_mask.any() and not (s.noise_mask & m).any()
    assert len(s.corners) == 5
