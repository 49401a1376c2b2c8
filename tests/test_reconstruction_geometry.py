"""The outline polygon (`reconstruct_geometry`, `result.geometry`): one polygon per object.

The union of the kept circles of one object is connected (the kept axis of an object is a
tree whose neighbouring triangles share an edge), so its polygon must be one polygon, and
every polygon must hold kept triangles: a cap over a chord that touched the union only at a
point stood apart as a polygon of its own (a 20 x 50 rectangle came out as four; 102 of 280
MPEG-7 silhouettes and 206 of the 412 lakes had such stray parts). The reference counts come
from the inputs (objects placed apart here), not from the code under test.
"""

import json

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_bench.data import load_gif
from medial_denoise.samples import SAMPLE_NAMES, load_sample
from medial_denoise.synthetic import SHAPE_NAMES, make_synthetic


def _rectangle():
    mask = np.zeros((40, 60), dtype=bool)
    mask[10:30, 5:55] = True
    return mask


def _three_apart():
    mask = np.zeros((80, 120), dtype=bool)
    mask[5:35, 5:50] = True
    mask[50:75, 10:30] = True
    rr, cc = np.ogrid[:80, :120]
    mask |= (rr - 40) ** 2 + (cc - 90) ** 2 <= 20**2
    return mask


SHAPES = {
    "rectangle": (_rectangle, 1),
    "three-apart": (_three_apart, 3),
    "polygon-with-hole": (
        lambda: shapely.Polygon(
            [(0, 0), (60, 0), (60, 30), (0, 30)], [[(10, 10), (20, 10), (20, 20), (10, 20)]]
        ),
        1,
    ),
    "two-polygons": (
        lambda: shapely.MultiPolygon([shapely.box(0, 0, 30, 10), shapely.box(0, 20, 12, 50)]),
        2,
    ),
    "sliver-notch": (
        lambda: shapely.Polygon([(0, 0), (40, 0), (40, 3), (20, 3.2), (0, 3)]),
        1,
    ),
    **{f"sample-{n}": (lambda n=n: load_sample(n), 1) for n in SAMPLE_NAMES},
    **{
        f"synthetic-{n}": (
            lambda n=n: make_synthetic(n, resolution=256, count=4, rng=3).noisy_mask,
            1,
        )
        for n in SHAPE_NAMES
    },
}


def _kept_triangles(result):
    nodes = np.flatnonzero(result.kept)
    P = result.axis.samples[result.axis.triangles[nodes]]
    return shapely.union_all(shapely.polygons(np.concatenate([P, P[:, :1]], axis=1)))


def _stray_parts(result):
    """Parts of the outline that hold no area of a kept triangle."""
    triangles = _kept_triangles(result)
    return [p for p in result.geometry.geoms if shapely.intersection(p, triangles).area <= 0]


@pytest.mark.parametrize("restore", [True, False])
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_one_polygon_per_object(name, restore):
    make, objects = SHAPES[name]
    res = md.denoise(make(), restore=restore)
    geom = res.geometry
    assert res.n_objects == objects
    assert geom.is_valid
    assert len(geom.geoms) == objects, [round(p.area, 3) for p in geom.geoms]
    assert _stray_parts(res) == []


@pytest.mark.parametrize("name", ["rectangle", "sample-leaf", "polygon-with-hole"])
def test_the_outline_is_the_union_of_the_kept_discs(name):
    """Within the flattening tolerance: caps thinner than a tenth of a spacing are left out."""
    res = md.denoise(SHAPES[name][0]())
    k = res.kept
    q = 256  # shapely's polygons of 4 q sides, circumscribed about each disc
    outer = res.radii[k] / np.cos(np.pi / (4 * q))
    union = shapely.union_all(shapely.buffer(shapely.points(res.centers[k]), outer, quad_segs=q))
    spacing = float(res.axis.boundary.spacings.min())
    # a cap left out over a chord of length l is at most 2/3 * l * 0.1 spacing thick
    assert res.geometry.symmetric_difference(union).area <= 0.1 * spacing * union.length
    # and the outline's polygons are inscribed: nothing of them lies outside the discs
    assert res.geometry.difference(union).area <= 1e-9 * union.area


def test_mpeg7_outlines_have_no_stray_parts(mpeg7_dir):
    files = sorted(mpeg7_dir.glob("*.gif"))[::70]
    assert len(files) >= 20
    for path in files:
        res = md.denoise(load_gif(path))
        assert _stray_parts(res) == [], path.name


def test_lake_outlines_have_no_stray_parts(lakes_path):
    features = json.loads(lakes_path.read_text())["features"][::14]
    assert len(features) >= 29
    for feature in features:
        res = md.denoise(shapely.geometry.shape(feature["geometry"]))
        assert _stray_parts(res) == [], feature["properties"].get("name")
