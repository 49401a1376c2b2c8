"""Smoke test of the performance benchmark (benchmarks/perf): generators and machinery.

No timing assertions: only that the inputs are what they claim, that the floor does the
expected work, and that a tiny run of the quick machinery yields a table with every method
and positive ratios.
"""

import numpy as np
import pytest
import shapely

from perf import inputs, measure, methods, report, run

TINY = {
    "name": "tiny",
    "mask_sizes": (96,),
    "variants": ("plain", "holes"),
    "polygon_sizes": (1000, 2000),
    "skan_sizes": (96,),
    "large": None,
    "peer_limit": 20.0,
    "peer_budget": 5.0,
    "centerline_limit": 20.0,
    "mem_limit": 4 << 30,
}


@pytest.mark.parametrize("kind", inputs.MASK_KINDS)
def test_blob_mask_is_seeded_and_off_the_border(kind):
    a = inputs.blob_mask(128, kind=kind, rng=3)
    assert a.shape == (128, 128) and a.dtype == bool
    assert np.array_equal(a, inputs.blob_mask(128, kind=kind, rng=3))
    assert not np.array_equal(a, inputs.blob_mask(128, kind=kind, rng=4))
    assert not a[:2].any() and not a[-2:].any() and not a[:, :2].any() and not a[:, -2:].any()
    assert 0.1 < a.mean() < 0.6


@pytest.mark.parametrize(
    ("kind", "objects", "holes"), [("plain", 1, 0), ("holes", 1, 5), ("many", 64, 0)]
)
def test_blob_mask_topology(kind, objects, holes):
    from skimage.measure import label

    a = inputs.blob_mask(256, kind=kind, rng=1)
    # raster noise may detach a few pixels or pinch off a notch; never a whole object or hole
    fg = np.bincount(label(a, connectivity=2).ravel())[1:]
    assert (fg > 30).sum() == objects
    bg = np.bincount(label(~a, connectivity=1).ravel())[1:]
    assert (bg > 30).sum() == 1 + holes


@pytest.mark.parametrize("size", [1, 6, 64])
def test_checkerboard_is_one_object_and_every_background_pixel_apart(size):
    from skimage.measure import label

    a = inputs.make_mask(size, "checker")
    assert a.sum() == (size * size + 1) // 2 and a[0, 0] and (size < 2 or not a[0, 1])
    assert label(a, connectivity=2).max() == 1
    assert label(~a, connectivity=1).max() == size * size // 2


def test_salt_and_pepper_is_seeded_and_half_full():
    a = inputs.make_mask(256, "salt", rng=3)
    assert a.dtype == bool and 0.48 < a.mean() < 0.52
    assert np.array_equal(a, inputs.noise_mask(256, kind="salt", rng=3))
    assert not np.array_equal(a, inputs.make_mask(256, "salt", rng=4))
    with pytest.raises(ValueError, match="kind"):
        inputs.noise_mask(8, kind="stripes")


@pytest.mark.parametrize("n", [100, 1000, 50_000])
def test_noisy_polygon(n):
    poly, spacing = inputs.noisy_polygon(n, rng=2)
    assert poly.is_valid and len(poly.interiors) == 0
    assert len(poly.exterior.coords) - 1 == n
    assert spacing == pytest.approx(poly.length / n)
    again, _ = inputs.noisy_polygon(n, rng=2)
    assert again.equals_exact(poly, 0.0)


@pytest.mark.parametrize("spacing", [0.5, 0.25, 0.1])
def test_resample_loop_on_a_square(spacing):
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    pts = methods.resample_loop(square, spacing)
    assert len(pts) == round(4 / spacing)
    on_edge = np.isclose(pts, 0) | np.isclose(pts, 1)
    assert on_edge.any(axis=1).all()
    closed = np.vstack([pts, pts[:1]])
    steps = np.abs(np.diff(closed, axis=0)).sum(axis=1)  # L1 = arc length on a square
    assert np.allclose(steps, spacing)


@pytest.mark.parametrize(
    ("tri", "centre", "radius"),
    [
        ([[0, 0], [2, 0], [0, 2]], [1, 1], np.sqrt(2)),
        ([[5, 5], [6, 5], [5.5, 5 + np.sqrt(3) / 2]], [5.5, 5 + np.sqrt(3) / 6], 1 / np.sqrt(3)),
    ],
)
def test_circumcircles(tri, centre, radius):
    c, r = methods.circumcircles(np.array([tri], float))
    assert np.allclose(c[0], centre) and np.isclose(r[0], radius)


def _stage(name):
    import contextlib

    return contextlib.nullcontext()


@pytest.mark.parametrize("n", [500, 3000])
def test_floor_polygon_counts_interior_triangles(n):
    poly, spacing = inputs.noisy_polygon(n, rng=5)
    out = methods.floor_polygon((poly, spacing), _stage)
    # a simple polygon with S vertices has S - 2 triangles in any triangulation
    assert out["interior"] == out["samples"] - 2
    assert out["samples"] >= n  # every vertex, plus splits of edges over the spacing


@pytest.mark.parametrize(("spacing", "count"), [(1.0, 16), (1.5, 12), (4.0, 4), (10.0, 4)])
def test_split_edges_keeps_vertices(spacing, count):
    square = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]], float)
    pts = methods.split_edges(square, spacing)
    assert len(pts) == count
    assert all((pts == v).all(axis=1).any() for v in square[:4])


def test_floor_mask_counts_a_hole():
    a = np.zeros((60, 60), bool)
    a[10:50, 10:50] = True
    a[25:35, 25:35] = False
    out = methods.floor_mask(a, _stage)
    assert out["loops"] == 2
    assert out["interior"] == out["samples"] - 2 + 2  # S - 2 + 2h with one hole


def test_growth_per_doubling():
    assert report.growth_per_doubling([1, 2, 4], [1.0, 2.0, 8.0]) == [None, 2.0, 4.0]
    assert report.growth_per_doubling([10, 40], [1.0, 4.0])[1] == pytest.approx(2.0)
    assert report.growth_per_doubling([10, 20], [None, 1.0]) == [None, None]


def test_write_section_replaces_only_between_markers(tmp_path):
    p = tmp_path / "B.md"
    p.write_text(f"# T\nbefore\n{report.START}\nold\n{report.END}\nafter\n")
    report.write_section(p, "new table")
    assert p.read_text() == f"# T\nbefore\n{report.START}\nnew table\n{report.END}\nafter\n"
    q = tmp_path / "C.md"
    q.write_text("no markers\n")
    with pytest.raises(ValueError, match="markers"):
        report.write_section(q, "x")
    assert q.read_text() == "no markers\n"


def test_subprocess_case_measures_time_and_memory():
    sp = measure.spec("floor", measure.mask_input(96, "plain"), repeats=2)
    o = measure.run_case(sp, time_limit=60)
    assert o["status"] == "ok", o.get("detail")
    assert len(o["times"]) == 2 and all(t > 0 for t in o["times"])
    assert o["peak_bytes"] >= 0 and o["memory_method"] in ("VmHWM", "ru_maxrss")
    assert o["output"]["samples"] > 100


@pytest.mark.parametrize(
    ("limits", "status"),
    [({"time_limit": 0.01}, "timeout"), ({"time_limit": 60, "mem_limit": 1}, "memory")],
)
def test_subprocess_limits_kill_the_child(limits, status):
    sp = measure.spec("medial_axis", measure.mask_input(1024, "plain"), repeats=1)
    assert measure.run_case(sp, **limits)["status"] == status


def test_quick_machinery_on_tiny_sizes():
    plan = run.build_plan(TINY)
    assert {sp["method"] for _, sp, _ in plan} == {
        "floor",
        "ours",
        "medial_axis",
        "skeletonize",
        "ours+geometry",
        "centerline",
        "cli",
        "outputs",
    }
    for _, sp, _ in plan:
        sp["repeats"] = 2  # keep the smoke test short; the median of two is still a median
    outcomes = run.run_plan(plan, runner=measure.run_inline, log=None)
    by = report.index(outcomes)
    for o in outcomes:
        if o["method"] == "centerline" and o["status"] != "ok":
            assert "ModuleNotFoundError" in o["detail"]  # centerline is a bench extra
            continue
        assert o["status"] == "ok", (o["method"], o["input"], o.get("detail"))
    for size in TINY["mask_sizes"]:
        for v in TINY["variants"]:
            ours = by[("mask", size, v, "ours")]
            for peer in ("floor", "medial_axis", "skeletonize"):
                assert report.ratio(by[("mask", size, v, peer)], ours) > 0
    meta = {"date": "today", "command": "tiny", "elapsed": 1.0, "machine": {"cpu": "x"}}
    text = run.render(outcomes, meta, TINY)
    for name in (
        "floor s",
        "ours s",
        "medial_axis s",
        "skeletonize s",
        "skan on top s",
        "ours+geometry s",
        "centerline s",
        "ours/floor",
        "ours growth/doubling",
        "cli/ours",
        "figure s",
        "figure CPU s",
    ):
        assert name in text
    assert "| holes | 96² |" in text and "| 2,000 |" in text


def test_polygon_outputs_are_sane():
    poly, spacing = inputs.noisy_polygon(2000, rng=1)
    out = methods.ours_geometry((poly, spacing), _stage)
    assert 0.9 < out["area_ratio"] < 1.01  # noise removed, shape kept
    assert 0 < out["kept"] < out["nodes"]
    assert shapely.Polygon(poly).area > 0


@pytest.mark.parametrize("kind", ["mask", "polygon"])
def test_cli_method_writes_every_format(kind):
    if kind == "mask":
        data = inputs.blob_mask(96, rng=1)
        out = methods.cli_mask(data, _stage)
    else:
        data = inputs.noisy_polygon(500, rng=1)
        out = methods.cli_polygon(data, _stage)
    from medial_denoise.io import DEFAULT_FORMATS

    assert out["files"] == len(DEFAULT_FORMATS) and out["bytes"] > 1000


def test_outputs_method_times_each_format():
    from perf.child import _Stage

    timer = _Stage()
    out = methods.outputs_mask(inputs.blob_mask(96, rng=1), timer)
    from medial_denoise.io import DEFAULT_FORMATS

    assert list(timer.times) == ["denoise", *DEFAULT_FORMATS]
    assert all(n > 0 for n in out["bytes"].values())
