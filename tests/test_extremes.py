"""Shapes, sizes and positions at the edges of what the library takes.

Each case gives a result whose invariants hold (finite circles, centres inside their object,
one tree per triangulated object, a mask within the input dilated by a pixel, a valid
geometry within a spacing of the input), or a one-line library error.
"""

import json

import numpy as np
import pytest
import shapely
from scipy import ndimage

import medial_denoise as md
from medial_denoise.synthetic import make_synthetic


def _ring_mask():
    m = np.zeros((40, 40), bool)
    m[5:35, 5:35] = True
    m[6:34, 6:34] = False
    return m


def _line_mask(diagonal):
    m = np.zeros((30, 60), bool)
    if diagonal:
        m[np.arange(30), np.arange(30)] = True
    else:
        m[15, 5:55] = True
    return m


def _checkerboard(n):
    return (np.add.outer(np.arange(n), np.arange(n)) % 2).astype(bool)


def _many_holes():
    m = np.ones((200, 200), bool)
    m[2:-2:3, 2:-2:3] = False  # 4356 one-pixel holes
    m[[0, -1], :] = m[:, [0, -1]] = False
    return m


def _spiral():
    t = np.linspace(0, 6 * np.pi, 2000)
    return shapely.LineString(np.column_stack([t * np.cos(t), t * np.sin(t)])).buffer(0.8)


def _collinear_square():
    e = np.linspace(0, 100, 1001)[:-1]
    z, f = np.zeros_like(e), np.full_like(e, 100.0)
    sides = [(e, z), (f, e), (100 - e, f), (z, 100 - e)]
    return shapely.Polygon(np.concatenate([np.column_stack(s) for s in sides]))


def _two_boxes(gap):
    return shapely.MultiPolygon([shapely.box(0, 0, 10, 10), shapely.box(10 + gap, 0, 20, 10)])


CASES = {
    "one pixel": lambda: np.pad(np.ones((1, 1), bool), 3),
    "one pixel in a corner": lambda: np.pad(np.ones((1, 1), bool), ((0, 3), (0, 3))),
    "1 x 1 image": lambda: np.ones((1, 1), bool),
    "mask all object": lambda: np.ones((20, 30), bool),
    "two pixels touching diagonally": lambda: np.pad(np.eye(2, dtype=bool), 2),
    "one-pixel line": lambda: _line_mask(False),
    "one-pixel diagonal": lambda: _line_mask(True),
    "one-pixel ring": _ring_mask,
    "checkerboard": lambda: _checkerboard(64),
    "4356 one-pixel holes": _many_holes,
    "collinear runs": _collinear_square,
    "spiral": _spiral,
    "objects 1e-9 apart": lambda: _two_boxes(1e-9),
    "objects touching": lambda: _two_boxes(0.0),
    "duplicate vertices": lambda: shapely.Polygon(
        [(0, 0), (0, 0), (10, 0), (10, 0), (10, 0), (10, 5), (0, 5), (0, 5)]
    ),
    "hole touching the shell at a point": lambda: shapely.Polygon(
        [(0, 0), (10, 0), (10, 10), (0, 10)], [[(0, 5), (5, 3), (5, 7)]]
    ),
    "bow tie": lambda: shapely.Polygon([(0, 0), (10, 10), (10, 0), (0, 10)]),
    "needle 1e6 x 1": lambda: shapely.box(0, 0, 1e6, 1),
    "1e-10 wide at x = 0.5": lambda: shapely.box(0.5, 0.5, 0.5 + 1e-10, 0.5 + 3e-10),
    "leaf 8e-6 wide at x = 0.75": lambda: shapely.affinity.translate(
        shapely.affinity.scale(_leaf(), 2.0**-24, 2.0**-24, origin=(0, 0)), 0.75, 0.25
    ),
    "1 x 3 at 1e9": lambda: shapely.box(1e9, 1e9, 1e9 + 1, 1e9 + 3),
}


def _leaf():
    poly = make_synthetic("leaf", resolution=128, count=6, size=(2, 4), rng=3).noisy
    return shapely.affinity.translate(poly, -poly.bounds[0], -poly.bounds[1])


def _check_invariants(shape, res):
    assert np.isfinite(res.centers).all() and (res.radii > 0).all()
    unprocessed = set(res.unprocessed)
    roots = np.flatnonzero(res.parents < 0)
    triangulated = [k for k in range(res.n_objects) if k not in unprocessed]
    assert sorted(res.objects[roots].tolist()) == triangulated, "not one tree per object"
    child = np.flatnonzero(res.parents >= 0)
    assert res.kept[res.parents[child[res.kept[child]]]].all(), "a kept node's parent is pruned"
    for k, loops in enumerate(res.loops):
        on = res.objects == k
        if on.any():
            d = shapely.distance(
                shapely.Polygon(loops[0], loops[1:]), shapely.points(res.centers[on])
            )
            assert d.max() <= res.object_spacings[k], f"object {k}: a centre is outside"
    geometry = res.geometry
    assert geometry.is_valid and not geometry.is_empty
    if isinstance(shape, np.ndarray):
        near = ndimage.binary_dilation(shape, np.ones((3, 3), bool))
        assert not (res.mask & ~near).any(), "mask beyond the input dilated by a pixel"
    else:
        source = shape if shape.is_valid else shapely.make_valid(shape)
        reach = source.buffer(float(res.object_spacings.max()))
        assert geometry.difference(reach).area <= 1e-9 * geometry.area, "geometry outside"
        assert geometry.intersection(source).area >= 0.9 * source.area, "input lost"


@pytest.mark.filterwarnings("ignore::medial_denoise.GeometryRepairWarning")
@pytest.mark.parametrize("name", sorted(CASES))
def test_an_extreme_shape_gives_a_result_whose_invariants_hold(name):
    shape = CASES[name]()
    _check_invariants(shape, md.denoise(shape))


@pytest.mark.parametrize(
    "shape",
    [
        np.zeros((10, 10), bool),
        np.zeros((0, 5), bool),
        shapely.Polygon(),
        shapely.Polygon([(0, 0), (1, 0), (2, 0)]),
        shapely.box(0, 0, 1e-310, 3e-310),
        shapely.box(0, 0, 1e300, 3e300),
        shapely.LineString([(0, 0), (1, 1)]),
    ],
    ids=["empty mask", "0 x 5 mask", "empty polygon", "flat", "subnormal", "huge", "line"],
)
def test_a_shape_without_an_axis_is_a_one_line_error(shape):
    with pytest.raises(md.MedialDenoiseError) as info:
        md.denoise(shape)
    assert "\n" not in str(info.value) and str(info.value)


def _moved_leaf(k, offset):
    """The leaf scaled by ``2**k`` and that moved by `offset`, exactly (a 2**-10 grid)."""
    leaf = shapely.set_precision(_leaf(), 2.0**-10)
    base = shapely.affinity.scale(leaf, 2.0**k, 2.0**k, origin=(0, 0))
    moved = shapely.affinity.translate(base, *offset)
    assert np.array_equal(shapely.get_coordinates(moved) - offset, shapely.get_coordinates(base))
    return base, moved


@pytest.mark.parametrize("k", [-24, -30])
@pytest.mark.parametrize("offset", [(0.5, 0.25), (0.75, 3.0), (2.5, 0.0)])
def test_a_small_shape_off_the_origin_keeps_the_axis_it_has_at_the_origin(k, offset):
    # Moving an object to the origin by a whole number moved one at x = 0.75 by 0: a leaf
    # 8e-6 wide at (0.75, 3) had 152 nodes instead of 856 (16 restored instead of 68), one
    # 1e-7 wide 42 nodes and 4.8 times its area. Its samples are rounded where it is, so
    # the axes agree in shape, not bit for bit.
    base, moved = _moved_leaf(k, offset)
    a, b = md.denoise(base), md.denoise(moved)
    assert (a.status == md.RESTORED).any()
    counts_a, counts_b = np.bincount(a.status, minlength=3), np.bincount(b.status, minlength=3)
    assert np.abs(counts_a - counts_b).max() <= 0.02 * len(a.status)
    back = shapely.affinity.translate(b.geometry, -offset[0], -offset[1])
    assert a.geometry.intersection(back).area >= 0.999 * a.geometry.union(back).area


@pytest.mark.parametrize("k", [-40, -30])
def test_the_snapping_union_does_not_depend_on_the_unit(k, monkeypatch):
    # When the exact overlay fails the union is retried on a grid of 2**-40 of the largest
    # coordinate; a floor of 2**-40 snapped a leaf 1.2e-10 wide (k = -40) to about a hundred
    # cells (area 964.0 instead of 968.19 once scaled back, 234 vertices instead of 780).
    leaf = _leaf()
    exact = shapely.union_all

    def snapping_only(geoms, grid_size=None, **kwargs):
        if grid_size is None:
            raise shapely.errors.GEOSException("TopologyException: forced for the test")
        return exact(geoms, grid_size=grid_size, **kwargs)

    monkeypatch.setattr(shapely, "union_all", snapping_only)
    s = 2.0**k
    a = md.denoise(leaf).geometry
    b = md.denoise(shapely.affinity.scale(leaf, s, s, origin=(0, 0))).geometry
    xy_a, xy_b = shapely.get_coordinates(a), shapely.get_coordinates(b)
    assert len(xy_a) > 0
    np.testing.assert_array_equal(xy_a * s, xy_b)


@pytest.mark.parametrize(
    "ring",
    [[(0, 0), (1, 0), (2, 0), (0, 0)], [(10, 50), (10.5, 50.5), (11, 51), (10, 50)]],
    ids=["along the equator", "a diagonal at 50 N"],
)
def test_a_flat_lonlat_polygon_is_refused_as_it_is_in_planar_units(tmp_path, ring):
    # Projected to metres, a ring with no area got one from rounding (7.6e-7 m² along the
    # equator) and came out as an object, while --planar refused it.
    from click.testing import CliRunner

    from medial_denoise.cli import main

    geometry = shapely.geometry.mapping(shapely.Polygon(ring))
    feature = {"type": "Feature", "properties": {}, "geometry": geometry}
    path = tmp_path / "flat.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    for planar in ([], ["--planar"]):
        out = tmp_path / f"out{len(planar)}"
        result = CliRunner().invoke(main, ["-q", "denoise", str(path), "-o", str(out), *planar])
        assert result.exit_code != 0
        assert "has no area after repair" in result.output
        assert "Traceback" not in result.output
        assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("crs", ["EPSG:4326", "EPSG:32632"])
def test_a_flat_row_of_a_geodataframe_is_refused_in_any_crs(crs):
    # In lon/lat the row was projected first and its rounding gave it an area: a result.
    gpd = pytest.importorskip("geopandas")
    from medial_denoise.geo import denoise_geodataframe

    rows = [shapely.box(10, 50, 10.01, 50.01), shapely.Polygon([(0, 0), (1, 0), (2, 0)])]
    frame = gpd.GeoDataFrame({"name": ["lake", "flat"]}, geometry=rows, crs=crs)
    with pytest.raises(
        md.GeometryError, match=r"^row 1: invalid geometry .* no area after repair$"
    ):
        denoise_geodataframe(frame)
