"""Skeleton image and axis lines: thin, 8-connected, inside the mask, with the axis's topology."""

import numpy as np
import pytest
import shapely
from skimage.measure import euler_number, label
from skimage.morphology import skeletonize

import medial_denoise as md
from medial_denoise.errors import InputError
from medial_denoise.samples import SAMPLE_NAMES, load_sample
from medial_denoise.skeleton import digital_lines

skan = pytest.importorskip("skan")


def annulus(r_in, r_out, n=None):
    n = n or 2 * r_out + 20
    yy, xx = np.mgrid[:n, :n]
    d = np.hypot(yy - n / 2, xx - n / 2)
    return (d < r_out) & (d >= r_in)


def two_objects_with_holes():
    mask = np.zeros((120, 260), dtype=bool)
    mask[10:110, 10:120] = True
    mask[30:50, 30:60] = False
    mask[60:90, 70:100] = False
    mask[20:100, 160:240] = annulus(25, 38, 80)
    return mask


def skan_loops(skel):
    """Independent cycles of skan's branch graph: paths - their end nodes + components."""
    from scipy.sparse.csgraph import connected_components

    sk = skan.Skeleton(skel)
    paths = sk.paths_list()
    ends = np.unique([p[i] for p in paths for i in (0, -1)])
    return (
        len(paths)
        - len(ends)
        + connected_components(sk.graph, directed=False)[0]
        - (sk.graph.shape[0] - len(np.unique(np.concatenate(paths))))
    )


def kept_holes(res):
    return len(res.axis.cycle_edges)


CASES = {
    **{name: (lambda name=name: load_sample(name)) for name in SAMPLE_NAMES},
    "annulus": lambda: annulus(30, 50),
    "two-objects": two_objects_with_holes,
    "touching-border": lambda: np.pad(np.ones((40, 90), bool), ((0, 10), (0, 0))),
    "plus-polygon": lambda: shapely.MultiLineString(
        [[(-50, 0), (50, 0)], [(0, -50), (0, 50)]]
    ).buffer(8),
    "lake-polygon": lambda: (
        shapely.Point(0, 0).buffer(10).difference(shapely.Point(2, 1).buffer(3))
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_skeleton_is_thin_connected_and_keeps_topology(case):
    res = md.denoise(CASES[case]())
    skel = res.skeleton_image()
    assert skel.dtype == bool and skel.any()
    if res.mask is not None:
        assert skel.shape == res.mask.shape
        assert not (skel & ~res.mask).any()  # inside the mask
    # One pixel wide: thinning it again changes nothing.
    assert np.array_equal(skeletonize(skel.copy()), skel)
    # One 8-connected component per object, one loop per kept hole.
    components = label(skel, connectivity=2).max()
    assert components == res.n_objects
    holes = components - euler_number(skel, connectivity=2)
    assert holes == kept_holes(res)
    assert skan_loops(skel) == kept_holes(res)


def test_skeleton_follows_the_axis():
    mask = np.zeros((60, 160), dtype=bool)
    mask[10:50, 10:150] = True
    skel = md.denoise(mask).skeleton_image()
    # The main axis runs along the middle row, from x = 30 to x = 130 (W - H long).
    rows = np.flatnonzero(skel[:, 60:100].any(axis=1))
    assert rows.tolist() in ([29], [30])
    # The corner branches reach the corners within a few pixels.
    ys, xs = np.nonzero(skel)
    for cy, cx in [(10, 10), (10, 149), (49, 10), (49, 149)]:
        assert np.hypot(ys - cy, xs - cx).min() < 4


def test_geometry_skeleton_is_on_the_mask_grid(tmp_path):
    from PIL import Image

    from medial_denoise.io import InputShape, write_outputs

    poly = shapely.box(0, 0, 100, 30)
    res = md.denoise(poly)
    shape = InputShape("box", poly, "geometry")
    mask_path, skel_path = write_outputs(res, shape, tmp_path, formats="mask,skeleton")
    grid_mask = np.asarray(Image.open(mask_path)) > 0
    skel = np.asarray(Image.open(skel_path)) > 0
    assert skel.shape == grid_mask.shape and not (skel & ~grid_mask).any()
    assert label(skel, connectivity=2).max() == 1


def test_grid_only_for_geometry():
    res = md.denoise(load_sample("pencil"))
    with pytest.raises(InputError, match="grid"):
        md.skeleton.skeleton_image(res, grid={"shape": [3, 3]})


def test_skeleton_is_deterministic_and_leaves_result_alone():
    res = md.denoise(load_sample("holes"))
    status = res.status.copy()
    assert np.array_equal(res.skeleton_image(), res.skeleton_image())
    assert np.array_equal(res.status, status)


@pytest.mark.parametrize(
    ("p", "q"),
    [((0, 0), (0, 0)), ((0, 0), (5, 2)), ((7, 3), (-2, -8)), ((1, 1), (1, 9)), ((0, 0), (4, 4))],
)
def test_digital_lines_are_8_connected_and_symmetric(p, q):
    fwd = digital_lines(np.array([p]), np.array([q]))
    back = digital_lines(np.array([q]), np.array([p]))
    assert fwd[0].tolist() == list(p) and fwd[-1].tolist() == list(q)
    step = np.abs(np.diff(fwd, axis=0))
    assert (step.max(axis=1, initial=1) == 1).all()
    assert len(fwd) == max(abs(q[0] - p[0]), abs(q[1] - p[1])) + 1
    assert sorted(map(tuple, fwd)) == sorted(map(tuple, back))


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_axis_lines_are_the_kept_axis(name):
    res = md.denoise(load_sample(name))
    lines = res.axis_lines()
    assert isinstance(lines, shapely.MultiLineString)
    df = res.branch_table()
    multi = df[df["nodes"] >= 2]
    assert len(lines.geoms) == len(multi)
    assert lines.length == pytest.approx(df["length"].sum())
    xy = shapely.get_coordinates(lines)
    kept_xy = res.centers[res.kept]
    assert len(np.unique(xy, axis=0)) == len(np.unique(kept_xy, axis=0))
    # Every loop of the axis goes around one hole: polygonize finds them.
    holes = len(shapely.get_parts(shapely.polygonize(shapely.get_parts(shapely.node(lines)))))
    assert holes >= len(res.axis.cycle_edges)


def test_axis_lines_in_geometry_coordinates():
    poly = shapely.affinity.translate(shapely.box(0, 0, 100, 30), 1000.0, -500.0)
    lines = md.denoise(poly).axis_lines()
    assert poly.contains(lines)
    main = max(lines.geoms, key=lambda g: g.length)
    assert main.length == pytest.approx(70, abs=1)
