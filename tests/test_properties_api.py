"""Property tests (hypothesis) of the public API's promises, with every option drawn.

tests/test_property_core.py draws shapes and a threshold; here the other options are drawn
too, within the ranges :class:`~medial_denoise.DenoiseOptions` documents, and so are bad
values and bad inputs. The properties are the promises of the README ("Python API",
"Method and decisions") and of the docstrings of :func:`~medial_denoise.denoise`,
:func:`~medial_denoise.prune`, :func:`~medial_denoise.restore_features`,
:func:`~medial_denoise.reconstruct_mask` and :class:`~medial_denoise.DenoiseResult`:

- only the library's errors (``md.MedialDenoiseError``), one line, naming what is wrong;
- the same input and options give equal results and equal bytes, and leave the input alone;
- statuses: the pipeline is its stages; restored nodes are nodes pruning removed;
  ``restore=False`` is the pruning stage; a zero threshold prunes nothing; protected nodes
  and roots are kept; pruning removes exactly the unprotected subtrees below the threshold,
  so the kept set shrinks as the threshold grows;
- reconstruction: the mask is the pixels whose centre is in a kept circle, inside the union
  of all circles; the polygon is inscribed in it within ``circle_tolerance``.

Runs are derandomized (the same examples on every run), so CI checks the same cases.
"""

import json
import math

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

import medial_denoise as md
from _property_strategies import (
    PROPERTY,
    RAW,
    absolute,
    denoise,
    masks,
    options,
    polygons,
    shapes,
    stage_options,
    thresholds,
)
from medial_denoise.io import axis_to_json
from medial_denoise.options import (
    CHAINS,
    CONNECTIVITIES,
    DIRECTIONS,
    FOLLOWS,
    GRADIENTS,
    PAPER_RULE,
    RESTORATIONS,
    SPREAD_AT,
)

# --- errors -------------------------------------------------------------------------------

NUMBER_OPTIONS = ("tolerance", "min_gain", "min_turn", "min_spread", "limb_ratio")
POSITIVE_OPTIONS = ("spacing", "circle_tolerance", "ligature", "max_slope", "limb_length")
CHOICE_OPTIONS = {
    "connectivity": CONNECTIVITIES,
    "direction": DIRECTIONS,
    "gradient": GRADIENTS,
    "restoration": RESTORATIONS,
    "chains": CHAINS,
    "follow": FOLLOWS,
    "spread_at": SPREAD_AT,
    "restore": (True, False),
    "remove_specks": (True, False),
    "fill_holes": (True, False),
}
not_a_number = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, True, False, "1", b"1", [1.0], 1j]),
    st.text(max_size=3),
)


@st.composite
def bad_options(draw):
    """(name, value): one option out of its documented range or of the wrong type."""
    kind = draw(st.sampled_from(["number", "positive", "choice", "threshold", "area"]))
    if kind == "number":
        name = draw(st.sampled_from(NUMBER_OPTIONS))
        value = draw(
            st.one_of(st.floats(max_value=-1e-9), st.integers(max_value=-1), not_a_number)
        )
    elif kind == "positive":
        name = draw(st.sampled_from(POSITIVE_OPTIONS))
        value = draw(st.one_of(st.floats(max_value=0.0), st.integers(max_value=0), not_a_number))
    elif kind == "choice":
        name = draw(st.sampled_from(sorted(CHOICE_OPTIONS)))
        value = draw(
            st.one_of(st.text(max_size=8), st.integers(3, 9), st.none(), st.floats(2, 9)).filter(
                lambda v, name=name: v not in CHOICE_OPTIONS[name]
            )
        )
    elif kind == "threshold":
        name = "threshold"
        value = draw(
            st.one_of(
                st.floats(max_value=-1e-9),
                st.floats(min_value=1.0),
                st.text(max_size=5).filter(lambda s: s != "auto"),
                not_a_number,
            )
        )
    else:
        name = "threshold_area"
        value = draw(st.one_of(st.floats(max_value=-1e-9), not_a_number))
    return name, value


def check_library_error(exc, *names):
    """The error is the library's, a ValueError or TypeError, one line, naming `names`."""
    assert isinstance(exc, md.MedialDenoiseError), f"{type(exc).__name__}: {exc}"
    assert isinstance(exc, (ValueError, TypeError)), type(exc).__name__
    message = str(exc)
    assert message and "\n" not in message, repr(message)
    for name in names:
        assert name in message, (name, message)


@PROPERTY
@given(shape=st.one_of(masks(max_side=20), polygons()), bad=bad_options())
def test_a_bad_option_value_raises_one_library_error_naming_it(shape, bad):
    name, value = bad
    kwargs = {name: value}
    if name == "threshold_area":
        kwargs["threshold"] = None
    with pytest.raises(md.MedialDenoiseError) as info:
        md.denoise(shape, **kwargs)
    check_library_error(info.value, name)
    # The options object makes the same check, and the stage functions share it.
    with pytest.raises(type(info.value)):
        md.DenoiseOptions(**kwargs)


@PROPERTY
@given(shape=masks(max_side=20), t=st.floats(0, 0.5), area=st.floats(0, 100))
def test_both_thresholds_at_once_are_refused(shape, t, area):
    with pytest.raises(md.ThresholdError) as info:
        md.denoise(shape, threshold=t, threshold_area=area)
    check_library_error(info.value, "threshold", "threshold_area")


# Inputs that are not a shape: the error must be the library's, never a bare builtin.
bad_arrays = st.one_of(
    st.integers(0, 4).flatmap(
        lambda nd: st.just(np.ones((3,) * nd, dtype=bool)) if nd != 2 else st.nothing()
    ),
    st.tuples(st.integers(1, 6), st.integers(1, 6)).map(lambda s: np.zeros(s, bool)),
    st.tuples(st.integers(1, 6), st.integers(1, 6), st.sampled_from([np.nan, np.inf])).map(
        lambda s: np.pad(np.full(s[:2], s[2]), 1)
    ),
    st.sampled_from(
        [
            np.array([["a", "b"], ["c", "d"]]),
            np.ones((4, 4), dtype=complex),
            np.array([[None, 1], [1, 1]], dtype=object),
            np.zeros((0, 5)),
        ]
    ),
)
bad_loops = st.one_of(
    # Fewer than three distinct points.
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=1, max_size=2).map(
        lambda pts: [np.array(pts + pts[:1])]
    ),
    # A NaN or infinite coordinate.
    st.sampled_from([math.nan, math.inf]).map(
        lambda v: [np.array([[0.0, 0.0], [4.0, 0.0], [4.0, v], [0.0, 4.0]])]
    ),
    st.just([]),
    st.just([np.zeros((4, 3))]),
)
not_shapes = st.one_of(
    st.none(),
    st.integers(),
    st.text(max_size=5),
    st.just({"x": 1}),
    st.just(shapely.Polygon()),
    st.just(shapely.MultiPolygon()),
    st.just(shapely.LineString([(0, 0), (1, 1)])),
    st.just(shapely.Point(0, 0).buffer(0)),
    st.just(shapely.Polygon([(0, 0), (1, 1), (0, 0)])),
)


@PROPERTY
@given(shape=st.one_of(bad_arrays, bad_loops, not_shapes))
def test_an_unusable_input_raises_one_library_error(shape):
    with pytest.raises(md.MedialDenoiseError) as info:
        md.denoise(shape)
    check_library_error(info.value)
    with pytest.raises(type(info.value)):  # the first stage checks the same way
        md.sample_boundary(shape)


STAGES = {
    "prune": lambda axis, sel: md.prune(axis, threshold=0.01),  # takes no selection
    "restore_features": lambda axis, sel: md.restore_features(axis, sel),
    "reconstruct_mask": lambda axis, sel: md.reconstruct_mask(axis, sel, image_shape=(5, 5)),
    "reconstruct_geometry": lambda axis, sel: md.reconstruct_geometry(axis, sel),
    "from_stages": lambda axis, sel: md.DenoiseResult.from_stages(axis, sel),
}


@st.composite
def bad_selections(draw, n):
    """Node selections that are not an (n,) array of bool."""
    wrong = draw(st.integers(0, n + 3).filter(lambda m: m != n))
    return draw(
        st.sampled_from(
            [
                np.ones(wrong, dtype=bool),
                np.ones((n, 2), dtype=bool),
                np.ones((), dtype=bool),
                [True] * wrong,
                "abc",
                {"a": 1},
            ]
        )
    )


@PROPERTY
@given(shape=shapes, stage=st.sampled_from(sorted(STAGES)), data=st.data())
def test_the_stages_refuse_a_bad_axis_or_selection_with_one_library_error(shape, stage, data):
    axis = md.build_axis(shape)
    call = STAGES[stage]
    not_an_axis = data.draw(st.sampled_from([None, "axis", shape, axis.boundary]))
    with pytest.raises(md.MedialDenoiseError) as info:
        call(not_an_axis, np.ones(axis.n_nodes, bool))
    check_library_error(info.value, "axis")
    if stage != "prune":
        with pytest.raises(md.MedialDenoiseError) as info:
            call(axis, data.draw(bad_selections(axis.n_nodes)))
        check_library_error(info.value)


@PROPERTY
@given(shape=shapes, opts=options())
def test_any_documented_options_give_a_result_that_records_them(shape, opts):
    opts = absolute(shape, opts)
    res = denoise(shape, **opts)
    assert isinstance(res, md.DenoiseResult)
    assert set(np.unique(res.status).tolist()) <= {md.PRUNED, md.KEPT, md.RESTORED}
    recorded = res.options.as_dict()
    paper = opts["restoration"] == "paper"
    for name, value in opts.items():
        if paper and name in PAPER_RULE:
            assert recorded[name] == PAPER_RULE[name], name
        else:
            assert recorded[name] == value, name
    if not opts["restore"]:
        assert not (res.status == md.RESTORED).any()
    # The result reads as it says: counts per object add up to the nodes.
    summary = res.object_summary()
    assert [s["nodes"] for s in summary] == np.bincount(
        res.objects, minlength=res.n_objects
    ).tolist()
    assert sum(s["kept"] + s["restored"] + s["pruned"] for s in summary) == len(res.status)


# --- determinism --------------------------------------------------------------------------


def result_bytes(res):
    """Everything a result is, as bytes: its arrays, its reconstruction and its axis file."""
    arrays = [res.status, res.centers, res.radii, res.parents, res.gradients, res.subtree_areas]
    out = [a.tobytes() for a in arrays]
    out.append(res.geometry.wkb)
    if res.mask is not None:
        out.append(res.mask.tobytes())
    out.append(json.dumps(axis_to_json(res), allow_nan=False).encode())
    return out


@PROPERTY
@given(shape=shapes, opts=options())
def test_the_same_input_and_options_give_the_same_bytes_and_leave_the_input(shape, opts):
    opts = absolute(shape, opts)
    before = shape.copy() if isinstance(shape, np.ndarray) else shapely.to_wkb(shape)
    a = denoise(shape, **opts)
    denoise(np.eye(7, dtype=bool), threshold=0.2)  # no state carried between calls
    b = denoise(shape, **opts)
    assert a == b
    assert result_bytes(a) == result_bytes(b)
    if isinstance(shape, np.ndarray):
        np.testing.assert_array_equal(shape, before)
        assert shape.flags.writeable
    else:
        assert shapely.to_wkb(shape) == before


# --- statuses -----------------------------------------------------------------------------


@PROPERTY
@given(shape=shapes, opts=options())
def test_the_pipeline_is_its_stages_and_restores_only_pruned_nodes(shape, opts):
    opts = absolute(shape, {**opts, **RAW})
    res = denoise(shape, **opts)
    axis = md.build_axis(shape, spacing=opts["spacing"], connectivity=opts["connectivity"])
    t = {k: opts[k] for k in ("threshold", "threshold_area") if k in opts}
    kept = md.prune(axis, **t)
    restored = md.restore_features(axis, kept, **stage_options(opts)) if opts["restore"] else None
    staged = md.DenoiseResult.from_stages(axis, kept, restored, **opts)
    assert staged == res
    # Kept by pruning, and only those, are KEPT; RESTORED ones were pruned.
    np.testing.assert_array_equal(res.status == md.KEPT, kept)
    if restored is None:
        assert not (res.status == md.RESTORED).any()
    else:
        assert not (restored & kept).any()
        np.testing.assert_array_equal(res.status == md.RESTORED, restored)
    # Protected nodes (cycles around holes and paths to them) and roots are never pruned.
    assert res.kept[res.protected].all()
    roots = res.roots[res.roots >= 0]
    assert (res.status[roots] == md.KEPT).all()
    # The kept axis stays one tree per object: every kept node's parent is kept.
    child = np.flatnonzero((res.parents >= 0) & res.kept)
    assert res.kept[res.parents[child]].all()
    # Every kept edge joins two kept nodes.
    edges = res.edges()
    assert res.kept[edges].all()


@PROPERTY
@given(shape=shapes, opts=options())
def test_the_axis_is_the_tree_its_docstring_defines(shape, opts):
    res = denoise(shape, **absolute(shape, opts))
    axis = res.axis
    child = np.flatnonzero(axis.parents >= 0)
    parent = axis.parents[child]
    # Tree edges and cycle edges join neighbours: triangles that share an edge.
    assert (axis.neighbors[child] == parent[:, None]).any(axis=1).all()
    for a, b in axis.cycle_edges.tolist():
        assert a < b and b in axis.neighbors[a]
    # Breadth-first from the largest circle, the lowest id on ties.
    for k in range(res.n_objects):
        on = np.flatnonzero(axis.objects == k)
        if k in res.unprocessed:
            assert axis.roots[k] == -1 and len(on) == 0
            continue
        assert axis.roots[k] == on[np.argmax(axis.radii[on])]
        # An object with h holes (those left after pinholes are filled) has h cycle edges.
        cycles = int((axis.objects[axis.cycle_edges[:, 0]] == k).sum())
        assert cycles == len(res.loops[k]) - 1, (k, cycles)
    # Gradient (r - r_parent) / |c - c_parent| (0 at roots and on zero-length segments).
    d = np.hypot(*(axis.centers[child] - axis.centers[parent]).T)
    dr = axis.radii[child] - axis.radii[parent]
    moved = d > 0
    g = axis.gradients[child]
    np.testing.assert_allclose(g[moved], dr[moved] / d[moved], rtol=1e-9, atol=1e-12)
    assert (g[~moved] == 0).all() and (axis.gradients[axis.parents < 0] == 0).all()
    # Significance: a node's triangle area plus its children's significance.
    below = np.zeros(axis.n_nodes)
    np.add.at(below, parent, axis.subtree_areas[child])
    scale = max(float(axis.object_areas.max(initial=0.0)), 1e-300)
    np.testing.assert_allclose(
        axis.subtree_areas, axis.triangle_areas + below, rtol=1e-9, atol=1e-12 * scale
    )


@PROPERTY
@given(shape=shapes, opts=options(threshold=False), area=st.booleans())
def test_a_zero_threshold_prunes_and_restores_nothing(shape, opts, area):
    t = {"threshold_area": 0.0} if area else {"threshold": 0.0}
    res = denoise(shape, **absolute(shape, opts), **t)
    assert (res.status == md.KEPT).all()
    # Specks and pinholes are removed below the threshold (equal is kept): none at 0.
    assert res.removed.specks == 0 and not res.removed.holes.any()


@PROPERTY
@given(shape=shapes, t=thresholds)
def test_pruning_removes_exactly_the_unprotected_subtrees_below_the_threshold(shape, t):
    t = absolute(shape, t)
    res = denoise(shape, restore=False, **RAW, **t)
    if "threshold_area" in t:
        per_object = np.full(res.n_objects, t["threshold_area"])
    elif t["threshold"] == "auto":
        per_object = np.asarray(res.object_thresholds)
        # 'auto' chooses inside the paper's range, 0.1 % to 2 % of each object's area.
        processed = res.roots >= 0
        relative = per_object[processed] / res.object_areas[processed]
        assert ((relative >= 0.001 * (1 - 1e-12)) & (relative <= 0.02 * (1 + 1e-12))).all()
    else:
        per_object = t["threshold"] * np.asarray(res.object_areas)
    below = res.subtree_areas < per_object[res.objects]  # equal is kept
    pruned = below & ~res.protected & (res.parents >= 0)
    np.testing.assert_array_equal(res.status == md.PRUNED, pruned)


@PROPERTY
@given(shape=shapes, areas=st.lists(st.floats(0.0, 500.0), min_size=2, max_size=4))
def test_the_kept_set_shrinks_as_an_absolute_threshold_grows(shape, areas):
    # Pruning removes a node when its subtree area is below the threshold; a subtree holds
    # its children's, so a larger threshold removes a superset, and the pruned shape of the
    # raw input (no specks or pinholes removed first) shrinks with it.
    axis = md.build_axis(shape)
    results = [denoise(shape, threshold_area=a, restore=False, **RAW) for a in sorted(areas)]
    for low, high in zip(results, results[1:], strict=False):
        assert not (high.kept & ~low.kept).any()
        if low.mask is not None:
            assert not (high.mask & ~low.mask).any()
    np.testing.assert_array_equal(results[0].kept, md.prune(axis, threshold_area=min(areas)))


# --- reconstruction -----------------------------------------------------------------------


def pixels_in_circles(shape, centers, radii):
    """Pixels whose centre (col, row) lies in one of the circles, by brute force."""
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w]
    out = np.zeros((h, w), dtype=bool)
    for (cx, cy), r in zip(centers, radii, strict=True):
        out |= (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
    return out


def near_circle_edge(shape, centers, radii, eps=1e-9):
    """Pixels whose centre lies within `eps` (relative) of some circle's edge."""
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w]
    out = np.zeros((h, w), dtype=bool)
    for (cx, cy), r in zip(centers, radii, strict=True):
        out |= abs(np.hypot(xx - cx, yy - cy) - r) <= eps * max(r, 1.0)
    return out


@PROPERTY
@given(mask=masks(), opts=options())
def test_the_mask_is_the_pixels_in_kept_circles_inside_the_union_of_all(mask, opts):
    opts = absolute(mask, opts)
    res = denoise(mask, **opts)
    kept = res.kept
    expected = pixels_in_circles(mask.shape, res.centers[kept], res.radii[kept])
    differ = res.mask != expected
    if res.unprocessed:  # objects kept as they are are drawn as they were: not compared
        differ &= ~md.reconstruct_mask(res.axis, np.zeros_like(kept))
    # A centre on a circle's edge up to rounding may go either way.
    differ &= ~near_circle_edge(mask.shape, res.centers[kept], res.radii[kept])
    assert not differ.any(), np.argwhere(differ)[:5].tolist()
    union = md.reconstruct_mask(res.axis)  # every circle of the unpruned axis
    assert not (res.mask & ~union).any()
    # With the same raw input, the whole axis at threshold 0 is that union.
    if not (opts["remove_specks"] or opts["fill_holes"]):
        same = {k: opts[k] for k in ("spacing", "connectivity")}
        whole = denoise(mask, threshold=0.0, restore=False, **same, **RAW)
        np.testing.assert_array_equal(whole.mask, union)


@PROPERTY
@given(mask=masks(), connectivity=st.sampled_from(CONNECTIVITIES))
def test_the_whole_axis_covers_every_pixel_of_the_input(mask, connectivity):
    res = denoise(mask, threshold=0.0, connectivity=connectivity)
    assert not (mask & ~res.mask).any(), np.argwhere(mask & ~res.mask)[:5].tolist()


@PROPERTY
@given(mask=masks(), opts=options())
def test_the_polygon_is_inscribed_in_the_mask_within_the_circle_tolerance(mask, opts):
    res = denoise(mask, **absolute(mask, opts))
    geom = res.geometry
    assert geom.is_valid
    h, w = mask.shape
    yy, xx = np.mgrid[0:h, 0:w]
    inside = shapely.contains_xy(geom, xx.ravel(), yy.ravel()).reshape(h, w)
    points = shapely.points(np.column_stack([xx.ravel(), yy.ravel()])).reshape(h, w)
    # Inscribed: a pixel centre inside the polygon is in a kept circle (up to rounding at
    # the polygon's edge).
    depth = shapely.distance(geom.boundary, points) if not geom.is_empty else np.zeros((h, w))
    assert not (inside & ~res.mask & (depth > 1e-9)).any()
    # Within tolerance: a pixel centre in a kept circle is at most circle_tolerance away.
    tol = res.options.circle_tolerance
    tol = tol if tol is not None else 0.1 * res.object_spacings.max()
    gap = shapely.distance(geom, points[res.mask & ~inside])
    assert (gap <= tol * (1 + 1e-9) + 1e-9).all(), gap.max()


@pytest.mark.parametrize("spacing", [None, 2.0])
def test_a_large_circle_tolerance_keeps_a_pinhole_that_the_mask_keeps(spacing):
    # Found by the property above at circle_tolerance=0.5 (drawn up to 0.5 then; now 0.3):
    # the union of circles around a one-pixel hole leaves a hole of 0.22 px², which
    # _close_pinholes filled as an artefact once circle_tolerance**2 exceeded it (tolerance
    # >= 0.47), so the polygon covered the pixel centre (2, 2) that no kept circle holds,
    # while the mask and the axis (one cycle edge) keep the hole. Small rings inside a hole
    # loop of the input are now kept: only the gaps between chords are closed.
    mask = np.pad(np.array([[1, 1, 1], [1, 0, 1], [1, 1, 1]], bool), 1)
    res = md.denoise(mask, threshold=0.0, fill_holes=False, spacing=spacing, circle_tolerance=0.5)
    assert not res.mask[2, 2] and len(res.axis.cycle_edges) == 1
    assert not shapely.contains_xy(res.geometry, 2.0, 2.0)


def _block_and_speck():
    mask = np.zeros((3, 11), dtype=bool)
    mask[:, 6:] = True
    mask[1, 0] = True
    return mask


@pytest.mark.parametrize("connectivity", [1, 2])
@pytest.mark.parametrize("threshold_area", [7.0, 10.0])
def test_the_polygon_keeps_a_kept_triangle_beside_its_cap(connectivity, threshold_area):
    # Found by the property above. One kept circle of the block (r = 1.60): its cap over an
    # edge through about its centre ended an ulp off the triangle's vertex (the arc's end
    # was computed from its angle), and GEOS's union of the parts returned the cap without
    # the triangle: pixel centres (8, 1) and (8, 2), inside the triangle, were 0.27 and 0.29
    # from the polygon, circle_tolerance 0.11.
    mask = _block_and_speck()
    res = md.denoise(
        mask,
        spacing=1.125,
        threshold_area=threshold_area,
        restore=False,
        connectivity=connectivity,
        remove_specks=False,
        fill_holes=False,
    )
    assert res.mask[1:3, 8].all()
    points = shapely.points([(8.0, 1.0), (8.0, 2.0)])
    assert (shapely.distance(res.geometry, points) <= 0.1 * 1.125).all()  # the tolerance
    kept = np.flatnonzero(res.kept)
    corners = res.samples[res.triangles[kept]]
    triangles = shapely.polygons(np.concatenate([corners, corners[:, :1]], axis=1))
    assert shapely.union_all(triangles).difference(res.geometry).area <= 1e-12


@PROPERTY
@given(poly=polygons(), opts=options())
def test_a_polygon_gives_a_valid_geometry_of_the_kept_circles(poly, opts):
    res = denoise(poly, **absolute(poly, opts))
    geom = res.geometry
    assert res.mask is None
    assert geom.is_valid and not geom.is_empty
    assert isinstance(geom, shapely.MultiPolygon)
    # The polygon is the union of the kept circles, inscribed within circle_tolerance
    # (default a tenth of the spacing): every kept centre is in it, up to that.
    tol = res.options.circle_tolerance
    tol = tol if tol is not None else 0.1 * res.object_spacings.max()
    centres = shapely.points(res.centers[res.kept])
    assert (shapely.distance(geom, centres) <= tol * (1 + 1e-9)).all()
    # The kept circles are some of all the circles: the pruned polygon lies within the
    # tolerance of the whole axis's (a cap over an edge the pruning freed may reach up to
    # that much beyond the whole polygon's inscribed arcs).
    whole = md.reconstruct_geometry(res.axis, tolerance=res.options.circle_tolerance)
    beyond = geom.difference(whole.buffer(1.01 * tol, quad_segs=16))
    assert beyond.area <= 1e-9 * poly.area, beyond.area / poly.area
