"""The paper-style figure and the axis plot."""

import subprocess
import sys

import matplotlib
import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.errors import InputError

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.path import Path  # noqa: E402

from medial_denoise.plotting import plot_axis, plot_figure, plot_shape, render_figure  # noqa: E402


@pytest.fixture(scope="module")
def mask_result():
    m = np.zeros((50, 80), dtype=bool)
    m[10:40, 8:60] = True
    m[10:40:3, 60] = True  # noise along the right edge
    m[22:28, 60:75] = True  # a sharp tab
    return md.denoise(m, threshold=0.005)


@pytest.fixture(scope="module")
def geom_result():
    poly = shapely.Polygon([(0, 0), (30, 0), (30, 2), (31, 3), (30, 4), (30, 10), (0, 10)])
    return md.denoise(poly, threshold=0.01)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def by_gid(ax):
    return {a.get_gid(): a for a in ax.get_children() if a.get_gid()}


def subpaths(patch):
    return int(np.count_nonzero(patch.get_path().codes == Path.MOVETO))


def segment_counts(ax):
    return {gid.removeprefix("axis-"): subpaths(a) for gid, a in by_gid(ax).items()
            if gid.startswith("axis-")}  # fmt: skip


@pytest.mark.parametrize(
    "show", [("kept", "restored", "pruned"), ("kept",), ("restored", "pruned")]
)
def test_plot_axis_draws_each_status(mask_result, show):
    fig, ax = plt.subplots()
    assert plot_axis(mask_result, ax=ax, show=show) is ax
    seg = mask_result.segments(kept_only=False)
    child = mask_result.status[seg[:, 0]]
    expected = {
        name: int(np.count_nonzero(child == code))
        for code, name in enumerate(("pruned", "kept", "restored"))
        if name in show
    }
    assert segment_counts(ax) == expected
    assert sum(expected.values()) > 0


@pytest.mark.parametrize("case", ["mask_result", "geom_result"])
def test_plot_axis_labels_count_the_nodes_of_each_status(request, case):
    """The labels counted segments (a root has none): 'kept (87)' beside 88 kept nodes."""
    result = request.getfixturevalue(case)
    fig, ax = plt.subplots()
    plot_axis(result, ax=ax)
    labels = {p.get_gid(): p.get_label() for p in ax.patches if p.get_gid()}
    for code, name in enumerate(("pruned", "kept", "restored")):
        count = int(np.count_nonzero(result.status == code))
        assert labels[f"axis-{name}"] == f"{name} ({count} nodes)"
    plt.close(fig)


@pytest.mark.parametrize("threshold", [0.0, 0.005])
def test_plot_axis_draws_the_edges_that_close_the_loops(threshold):
    from medial_denoise.samples import load_sample

    res = md.denoise(load_sample("holes"), threshold=threshold)
    fig, ax = plt.subplots()
    counts = segment_counts(plot_axis(res, ax=ax))
    assert sum(counts.values()) == len(res.segments(kept_only=False)) + 2  # two holes
    loops = res.axis.cycle_edges
    assert len(loops) == 2 and (res.status[loops] == md.KEPT).all()  # drawn as kept


def test_plot_axis_default_axes_and_image_orientation(mask_result, geom_result):
    ax = plot_axis(mask_result)
    assert ax is plt.gca()
    bottom, top = ax.get_ylim()
    assert bottom > top  # image: y grows downwards
    ax2 = plot_axis(geom_result, ax=plt.figure().gca())
    bottom, top = ax2.get_ylim()
    assert bottom < top
    lo, hi = geom_result.centers.min(axis=0), geom_result.centers.max(axis=0)
    assert ax2.get_xlim()[0] < lo[0] and ax2.get_xlim()[1] > hi[0]


def test_plot_axis_rejects_unknown_status(mask_result):
    with pytest.raises(InputError, match="removed"):
        plot_axis(mask_result, show=("kept", "removed"))


@pytest.mark.parametrize("case", ["mask_result", "geom_result"])
def test_plot_shape(request, case):
    res = request.getfixturevalue(case)
    ax = plot_shape(res, ax=plt.figure().gca())
    artists = by_gid(ax)
    boundary = artists["boundary"].get_path()
    assert subpaths(artists["boundary"]) == sum(len(obj) for obj in res.loops)
    rings = [r for obj in res.loops for r in obj]
    drawn = boundary.vertices[boundary.codes != Path.CLOSEPOLY]
    np.testing.assert_array_equal(drawn, np.concatenate(rings))
    assert np.count_nonzero(boundary.codes == Path.CLOSEPOLY) == len(rings)  # closed
    assert (len(ax.images) == 1) == (case == "mask_result")
    assert ("region" in artists) == (case == "geom_result")
    if case == "geom_result":
        region = artists["region"].get_path()
        area = sum(
            shapely.Polygon(p).area * (1 if shapely.Polygon(p).exterior.is_ccw else -1)
            for p in region.to_polygons(closed_only=True)
        )
        assert area == pytest.approx(res.geometry.area)  # the path has the shape's area


@pytest.mark.parametrize("case", ["mask_result", "geom_result"])
def test_plot_figure_four_panels(request, case):
    res = request.getfixturevalue(case)
    fig = plot_figure(res)
    axes = fig.get_axes()
    assert len(axes) == 4
    counts = [segment_counts(ax) for ax in axes[:3]]
    n_all = len(res.segments(kept_only=False))
    assert sum(counts[0].values()) == n_all  # (1) everything, unpruned
    seg = res.segments(kept_only=False)
    child = res.status[seg[:, 0]]
    assert counts[1] == {"kept": int(np.count_nonzero(child == md.KEPT))}  # (2) kept only
    assert counts[2] == {
        "kept": int(np.count_nonzero(child == md.KEPT)),
        "restored": int(np.count_nonzero(child == md.RESTORED)),
    }  # (3) restored in a second colour
    colours = {
        gid: tuple(a.get_edgecolor()) for gid, a in by_gid(axes[2]).items() if "axis" in gid
    }
    assert colours["axis-kept"] != colours["axis-restored"]
    assert [ax.get_title().split("\n")[0] for ax in axes] == [
        "(1) unpruned axis", "(2) pruned axis", "(3) restored features", "(4) final shape",
    ]  # fmt: skip


def test_plot_figure_to_file_stays_out_of_pyplot(tmp_path, mask_result):
    from PIL import Image

    before = plt.get_fignums()
    path = tmp_path / "fig.png"
    fig = plot_figure(mask_result, original=np.asarray(mask_result.mask), path=path)
    assert plt.get_fignums() == before
    with Image.open(path) as im:
        assert im.format == "PNG"
        w, h = im.size
    assert w > 3 * h  # four panels side by side
    assert len(fig.get_axes()) == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]


def test_render_figure_bytes(geom_result):
    png = render_figure(geom_result)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    svg = render_figure(geom_result, format="svg")
    assert b"<svg" in svg[:1000]


def test_import_stays_light():
    code = (
        "import sys, medial_denoise, medial_denoise.io;"
        "heavy = [m for m in ('matplotlib', 'networkx', 'skan', 'geopandas') if m in sys.modules];"
        "print(heavy); sys.exit(bool(heavy))"
    )
    run = subprocess.run([sys.executable, "-Werror", "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


# --- drawing at display resolution ---------------------------------------------------------


def _blocks_by_loop(mask, k):
    """Share of True pixels per k x k block, one block at a time (pixels outside are False)."""
    h, w = -(-mask.shape[0] // k), -(-mask.shape[1] // k)
    out = np.zeros((h, w))
    for i in range(h):
        for j in range(w):
            out[i, j] = mask[i * k : (i + 1) * k, j * k : (j + 1) * k].sum() / k**2
    return out


@pytest.mark.parametrize("k", [1, 2, 3, 7])
@pytest.mark.parametrize("shape", [(30, 30), (31, 44), (5, 90)])
@pytest.mark.parametrize("view", [False, True])
def test_coverage_matches_block_by_block_count(k, shape, view):
    from medial_denoise.plotting import _coverage

    rng = np.random.default_rng(k * 1000 + shape[1])
    big = rng.random((shape[0] + 4, 2 * shape[1] + 3)) < 0.4
    mask = big[2 : 2 + shape[0], 1 : 1 + 2 * shape[1] : 2] if view else big[: shape[0], : shape[1]]
    assert mask.shape == shape
    got = _coverage(mask, k, band=2)
    assert got.dtype == np.float32
    np.testing.assert_allclose(got, _blocks_by_loop(mask, k), atol=1e-6)


def _square_result(size, lo, hi):
    m = np.zeros((size, size), dtype=bool)
    m[lo:hi, lo:hi] = True
    return m, md.denoise(m, threshold=0.005)


def test_large_mask_is_drawn_at_display_resolution():
    m, res = _square_result(3000, 100, 2900)
    fig = plot_figure(res, original=m)
    for ax in fig.get_axes():
        (im,) = ax.images
        rgba = np.asarray(im.get_array())
        assert rgba.dtype == np.uint8 and max(rgba.shape[:2]) < 1500  # not 3000 x 3000
        left, right, bottom, top = im.get_extent()
        k = (right - left) / rgba.shape[1]
        assert k == (bottom - top) / rgba.shape[0] and k >= 2
        # opacity is the share of object pixels: the drawn area is the square's area
        area = rgba[..., 3].astype(float).sum() / 255 * k * k
        assert area == pytest.approx(2800**2, rel=1e-3)


def test_small_object_in_a_large_image_keeps_its_pixels():
    m, res = _square_result(4000, 1990, 2010)  # a 20 px square in the middle
    ax = plot_shape(res, ax=plt.figure().gca())
    (im,) = ax.images
    rgba = np.asarray(im.get_array())
    left, right, bottom, top = im.get_extent()
    assert (right - left, bottom - top) == rgba.shape[1::-1]  # one image pixel per pixel
    c0, r0 = int(left + 0.5), int(top + 0.5)
    drawn = rgba[..., 3] == 255
    assert np.array_equal(drawn, m[r0 : r0 + drawn.shape[0], c0 : c0 + drawn.shape[1]])
    assert drawn.sum() == m.sum() == 400


def test_mask_that_fits_is_drawn_pixel_for_pixel(mask_result):
    ax = plot_shape(mask_result, ax=plt.figure().gca())
    (im,) = ax.images
    rgba = np.asarray(im.get_array())
    left, right, bottom, top = im.get_extent()
    c0, r0 = int(left + 0.5), int(top + 0.5)
    crop = np.asarray(mask_result.mask)[r0 : r0 + rgba.shape[0], c0 : c0 + rgba.shape[1]]
    assert crop.sum() == mask_result.mask.sum()  # the crop holds the whole shape
    assert np.array_equal(rgba[..., 3] == 255, crop)
    assert set(np.unique(rgba[..., 3])) <= {0, 255}
