"""Property tests (hypothesis) of result objects, of the axis file, and of symmetries.

The promises checked are the README's ("Python API": the result is immutable and its arrays
are read-only, results pickle and compare equal; "Output files": ``STEM.axis.json`` reloads
with :func:`~medial_denoise.io.read_axis_json` and rewrites byte for byte) and what holds
exactly under the symmetries of the input (see the tests' comments for why, and where it is
not exact, what is asserted instead). The strategies are in _property_strategies.py.
"""

import dataclasses
import json
import pathlib
import pickle
import tempfile
import warnings

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st

import medial_denoise as md
from _property_strategies import PROPERTY, absolute, denoise, masks, options, polygons, shapes
from medial_denoise.io import InputShape, read_axis_json, write_outputs
from medial_denoise.samples import SAMPLE_NAMES, load_sample


def arrays_of(res):
    """Every ndarray a result holds or hands out, by name."""
    out = {}
    for owner, prefix in ((res.axis, "axis"), (res.axis.boundary, "boundary")):
        for field in dataclasses.fields(owner):
            value = getattr(owner, field.name)
            if isinstance(value, np.ndarray):
                out[f"{prefix}.{field.name}"] = value
    for k, loops in enumerate(res.loops):
        for i, ring in enumerate(loops):
            out[f"loops[{k}][{i}]"] = ring
    for k, pixels in enumerate(res.axis.boundary.pixels or ()):
        if pixels is not None:
            out[f"boundary.pixels[{k}]"] = pixels
    removed = res.removed
    out.update({"removed.holes": removed.holes, "removed.hole_area": removed.hole_area})
    for name in ("status", "centers", "radii", "parents", "kept", "object_thresholds"):
        out[name] = getattr(res, name)
    if res.mask is not None:
        out["mask"] = res.mask
    return out


@PROPERTY
@given(shape=shapes, opts=options())
def test_every_array_of_a_result_is_read_only_and_stays_so_through_pickle(shape, opts):
    res = denoise(shape, **absolute(shape, opts))
    _ = res.geometry  # a cached value travels too
    back = pickle.loads(pickle.dumps(res))
    assert back == res and back is not res
    for which in (res, back):
        # `kept` is computed on each access, so writing to it changes nothing held.
        writeable = [n for n, a in arrays_of(which).items() if a.flags.writeable and n != "kept"]
        assert not writeable, writeable
    assert back.geometry.equals_exact(res.geometry, 0)
    if res.mask is not None:
        assert back.mask.tobytes() == res.mask.tobytes()
    assert back.object_summary() == res.object_summary()
    assert repr(back) == repr(res)


def _lone_pixel():
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 2] = True
    return mask


@pytest.mark.parametrize("spacing", [2.0, 3.0])
@pytest.mark.parametrize("reload", [False, True])
def test_an_unprocessed_objects_pixels_are_read_only(tmp_path, spacing, reload):
    # Found by the property above (a lone pixel at a spacing too coarse to triangulate it):
    # boundary.pixels, which the mask of an object kept as it is is drawn from, was
    # writeable, so writing to it moved that object in res.mask of an "immutable" result.
    mask = _lone_pixel()
    res = md.denoise(mask, remove_specks=False, spacing=spacing)
    assert res.unprocessed == (0,)
    if reload:
        (path,) = write_outputs(res, InputShape("px", mask, "mask"), tmp_path, formats="axis")
        res = read_axis_json(path).result
    pixels = res.axis.boundary.pixels[0]
    assert not pixels.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        pixels[:] = 4
    np.testing.assert_array_equal(res.mask, mask)


@pytest.mark.parametrize(
    ("remove_specks", "fill_holes"), [(True, True), (False, True), (True, False)]
)
def test_what_was_removed_stays_read_only_through_pickle(remove_specks, fill_holes):
    # Found by the property above: Removed had no __setstate__, so the unpickled
    # removed.holes and removed.hole_area (written to the axis file) were writeable.
    mask = np.zeros((4, 4), dtype=bool)
    mask[:2, :2] = True
    res = md.denoise(mask, threshold=0.0, remove_specks=remove_specks, fill_holes=fill_holes)
    back = pickle.loads(pickle.dumps(res))
    for name in ("holes", "hole_area"):
        assert not getattr(back.removed, name).flags.writeable, name
    assert back.removed.as_dict() == res.removed.as_dict()


@PROPERTY
@given(shape=shapes, opts=options(), other=st.sampled_from(["status", "options"]))
def test_results_differing_in_status_or_options_are_not_equal(shape, opts, other):
    res = denoise(shape, **absolute(shape, opts))
    if other == "status":
        assume(len(res.status) > 0)  # not every object is triangulated (a lone pixel)
        status = res.status.copy()
        status[0] = (status[0] + 1) % 3
        changed = md.DenoiseResult(axis=res.axis, status=status, options=res.options)
    else:
        tolerance = res.options.tolerance + 0.5
        changed = dataclasses.replace(
            res, options=dataclasses.replace(res.options, tolerance=tolerance)
        )
    assert changed != res
    assert md.DenoiseResult(axis=res.axis, status=res.status, options=res.options) == res


def write_and_read(res, shape, folder, raster_transform=None):
    kind = "mask" if isinstance(shape, np.ndarray) else "geometry"
    paths = write_outputs(
        res,
        InputShape("shape", shape, kind),
        folder,
        formats="axis,geojson",
        raster_transform=raster_transform,
    )
    return paths, [p.read_bytes() for p in paths]


@PROPERTY
@given(shape=shapes, opts=options())
def test_the_axis_file_reads_back_as_the_result_and_rewrites_byte_for_byte(shape, opts):
    res = denoise(shape, **absolute(shape, opts))
    with tempfile.TemporaryDirectory() as tmp:  # not tmp_path: one folder per example
        first, second = pathlib.Path(tmp, "a"), pathlib.Path(tmp, "b")
        (axis_path, _), written = write_and_read(res, shape, first)
        saved = read_axis_json(axis_path)
        assert saved.result == res
        np.testing.assert_array_equal(saved.result.status, res.status)
        assert saved.result.options == res.options
        if res.mask is not None:
            assert saved.result.mask.tobytes() == res.mask.tobytes()
        _, again = write_and_read(saved.result, shape, second, saved.raster_transform)
    assert again == written


SMALL_AT_COARSE_SPACING = {
    # Found by the round-trip property: an L of three pixels at spacing 3 has 3 samples,
    # a triangle too thin to triangulate though its outline is not, so the file built no
    # axis for it on reading back and was refused ('its nodes and edges differ').
    "L-3px": (np.array([[0, 1], [1, 1]], bool), 3.0),
    "bar-2px": (np.array([[1, 1]], bool), 2.0),
    "L-and-bar": (np.array([[0, 1, 0, 0], [1, 1, 0, 0], [0, 0, 0, 0], [1, 1, 0, 0]], bool), 2.0),
}


@pytest.mark.parametrize("name", sorted(SMALL_AT_COARSE_SPACING))
def test_a_small_object_at_a_coarse_spacing_reloads(tmp_path, name):
    mask, spacing = SMALL_AT_COARSE_SPACING[name]
    mask = np.pad(mask, 1)
    res = md.denoise(mask, spacing=spacing, remove_specks=False)
    (path,) = write_outputs(res, InputShape(name, mask, "mask"), tmp_path, formats="axis")
    saved = read_axis_json(path)
    assert saved.result == res
    again = write_outputs(
        saved.result, InputShape(name, mask, "mask"), tmp_path / "b", formats="axis"
    )
    assert again[0].read_bytes() == path.read_bytes()


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_an_axis_file_holds_outlines_only_where_they_decide(tmp_path, name):
    # At the default spacing the samples decide as the outline does: no 'outlines' member.
    mask = load_sample(name)
    res = md.denoise(mask)
    (path,) = write_outputs(res, InputShape(name, mask, "mask"), tmp_path, formats="axis")
    assert "outlines" not in json.loads(path.read_text())["boundary"]


D4 = {
    "transpose": lambda m: m.T,
    "flip-lr": np.fliplr,
    "flip-ud": np.flipud,
    "rot90": np.rot90,
    "rot180": lambda m: np.rot90(m, 2),
}


@PROPERTY
@given(mask=masks(), name=st.sampled_from(sorted(D4)), connectivity=st.sampled_from([1, 2]))
def test_a_turned_or_flipped_mask_keeps_its_counts_and_its_whole_axis(mask, name, connectivity):
    turn = D4[name]
    raw = {"remove_specks": False, "fill_holes": False, "connectivity": connectivity}
    a = denoise(mask, threshold=0.0, restore=False, **raw)
    b = denoise(np.ascontiguousarray(turn(mask)), threshold=0.0, restore=False, **raw)
    # Exact: the objects, their loops, and the number of samples and of nodes. Each loop is
    # resampled from its lowest vertex, which a turn moves, so the samples themselves move
    # along the contour; but a loop gets as many samples as its length asks for, and an
    # object's interior triangles triangulate its sampled polygon: S + 2h - 2 of them for S
    # samples and h holes, whichever diagonals Delaunay picks among cocircular samples.
    assert a.n_objects == b.n_objects
    assert sorted(map(len, a.loops)) == sorted(map(len, b.loops))
    assert len(a.samples) == len(b.samples)
    assert len(a.radii) == len(b.radii)
    for res in (a, b):
        for k, loops in enumerate(res.loops):
            if k not in res.unprocessed:
                count = sum(map(len, loops)) + 2 * (len(loops) - 1) - 2
                assert (res.objects == k).sum() == count, (k, count)
    # Not exact: the whole axis's mask (the samples moved, so the circles did). It covers
    # the input in both orientations, and the two differ only at a few boundary pixels.
    assert not (turn(mask) & ~b.mask).any() and not (mask & ~a.mask).any()
    differ = int((turn(a.mask) != b.mask).sum())
    assert differ <= max(2, 0.01 * mask.sum()), differ


@PROPERTY
# Within 4 times its size of the origin: not moved before triangulating.
@given(poly=polygons(offset=4.0), k=st.integers(-8, 8), opts=options())
def test_scaling_a_polygon_by_a_power_of_two_scales_the_result_exactly(poly, k, opts):
    # Multiplying every coordinate by 2**k is exact in floating point, and so is everything
    # computed from them (the default spacing sqrt(area) / 100, the samples, the circles, the
    # areas, every comparison of Delaunay and of the tests, up to the same roundings),
    # unless the object is far from the origin, where it is moved by a whole number first.
    # Absolute thresholds and spacings scale by 4**k and 2**k; relative ones do not.
    s = 2.0**k
    opts = absolute(poly, opts)
    scaled = dict(opts)
    if "threshold_area" in opts:
        scaled["threshold_area"] = opts["threshold_area"] * s * s
    for name in ("spacing", "circle_tolerance"):
        if opts[name] is not None:
            scaled[name] = opts[name] * s
    big = shapely.affinity.scale(poly, s, s, origin=(0, 0))
    a = denoise(poly, **opts)
    b = denoise(big, **scaled)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.parents, b.parents)
    np.testing.assert_array_equal(a.radii * s, b.radii)
    np.testing.assert_array_equal(a.centers * s, b.centers)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert shapely.affinity.scale(a.geometry, s, s, origin=(0, 0)).equals_exact(b.geometry, 0)
