"""Writers: round trips, the axis JSON schema, GeoJSON structure, SVG, atomic writes."""

import json
import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_bench.holes import hole_points
from medial_denoise.errors import InputError
from medial_denoise.io import (
    DEFAULT_FORMATS,
    FORMATS,
    InputShape,
    axis_to_geojson,
    axis_to_json,
    axis_to_svg,
    raster_grid,
    rasterize_geometry,
    read_inputs,
    write_mask_png,
    write_outputs,
)

SVG = "{http://www.w3.org/2000/svg}"
ALL_NAMES = ["blob.mask.png", "blob.axis.json", "blob.axis.geojson", "blob.svg",
             "blob.figure.png", "blob.branches.csv", "blob.skeleton.png", "blob.gpkg"]  # fmt: skip


def blob_mask():
    """Two objects: a plate with a hole and a noisy edge, and a bar with a spike."""
    m = np.zeros((70, 90), dtype=bool)
    m[8:50, 6:46] = True
    m[20:32, 18:30] = False
    m[8:50:4, 46] = True  # comb of one-pixel noise along the right side
    m[55:64, 50:86] = True
    m[45:55, 70] = True  # a thin spike
    return m


def mask_input(mask, name="blob"):
    mask = mask.copy()
    mask.flags.writeable = False
    return InputShape(name, mask, "mask", {}, "npy", f"{name}.npy", "npy")


GEOM = shapely.Polygon(
    [(0, 0), (40, 0), (40, 4), (41, 5), (40, 6), (40, 20), (0, 20)],
    [[(10, 5), (10, 12), (18, 12), (18, 5)]],
)


@pytest.fixture(scope="module")
def mask_case():
    m = blob_mask()
    return mask_input(m), md.denoise(m, threshold=0.005)


@pytest.fixture(scope="module")
def geom_case():
    shape = InputShape("plate.0", GEOM, "geometry", {"name": "plate", "kind": "x"}, "geojson",
                       "plate.geojson", "geojson")  # fmt: skip
    return shape, md.denoise(GEOM, threshold=0.01)


def strict_json(path):
    def no_constant(name):
        raise AssertionError(f"{path} holds {name}, which is not JSON")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=no_constant)


# --- mask PNG -----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mask_png_round_trip(tmp_path, seed):
    rng = np.random.default_rng(seed)
    mask = rng.random((33, 47)) < 0.4  # speckle, touching every border
    mask[0, 0], mask[-1, -1] = True, False
    path = write_mask_png(mask, tmp_path / "r.mask.png")
    back = read_inputs(path, foreground="white")[0].data
    np.testing.assert_array_equal(back, mask)


def test_mask_png_is_8bit_object_255(tmp_path, mask_case):
    from PIL import Image

    shape, res = mask_case
    (path,) = write_outputs(res, shape, tmp_path, formats=["mask"])
    assert path.name == "blob.mask.png"
    with Image.open(path) as im:
        assert im.mode == "L" and im.size == (shape.data.shape[1], shape.data.shape[0])
        a = np.asarray(im)
    assert set(np.unique(a).tolist()) == {0, 255}
    np.testing.assert_array_equal(a == 255, res.mask)
    np.testing.assert_array_equal(read_inputs(path)[0].data, res.mask)


def test_geometry_mask_png_follows_the_raster_transform(tmp_path, geom_case):
    shape, res = geom_case
    paths = write_outputs(res, shape, tmp_path, formats="mask,axis")
    t = strict_json(paths[1])["raster_transform"]
    h, w = t["shape"]
    assert max(h, w) == 1024
    back = read_inputs(paths[0], foreground="white")[0].data
    assert back.shape == (h, w)
    s = t["pixel_size"]
    x0, y0 = t["origin"]
    a, b, c, d, e, f = t["affine"]
    assert (a, b, c, d, e, f) == (s, 0.0, x0, 0.0, -s, y0)
    # Independent check: pixel centres inside the reconstruction, by shapely.
    cx = x0 + (np.arange(w) + 0.5) * s
    cy = y0 - (np.arange(h) + 0.5) * s
    inside = shapely.contains_xy(res.geometry, *np.meshgrid(cx, cy))
    assert np.count_nonzero(back != inside) <= 0.001 * back.size
    # The grid covers the input with margin: no object pixel on the border.
    assert not (back[0].any() or back[-1].any() or back[:, 0].any() or back[:, -1].any())


def test_rasterize_matches_point_in_polygon_on_nested_rings():
    # A plate with a hole holding an island (even-odd over all rings), turned by 7 degrees so
    # that no pixel centre falls exactly on an edge.
    outer = shapely.Polygon(
        shapely.box(0, 0, 30, 20).exterior, [shapely.box(5, 5, 25, 15).exterior]
    )
    island = shapely.box(10, 8, 20, 12)
    geom = shapely.affinity.rotate(shapely.MultiPolygon([outer, island]), 7, origin=(0, 0))
    t = raster_grid(geom.bounds, longest_side=97, margin=3)
    got = rasterize_geometry(geom, t)
    h, w = t["shape"]
    s, (x0, y0) = t["pixel_size"], t["origin"]
    cx, cy = np.meshgrid(x0 + (np.arange(w) + 0.5) * s, y0 - (np.arange(h) + 0.5) * s)
    np.testing.assert_array_equal(got, shapely.contains_xy(geom, cx, cy))
    assert got.sum() * s * s == pytest.approx(geom.area, rel=0.05)


# --- axis JSON ----------------------------------------------------------------------------


def test_axis_json_nodes_match_the_result(tmp_path, mask_case):
    shape, res = mask_case
    (path,) = write_outputs(res, shape, tmp_path, formats=("axis",))
    doc = strict_json(path)
    assert doc["schema"] == "medial-denoise/axis/2"
    assert doc["coordinates"] == "image" and doc["image_shape"] == list(res.mask.shape)
    assert doc["raster_transform"] is None and doc["source"] == "blob.npy"
    assert doc["options"] == res.options.as_dict() and doc["options"]["threshold"] == 0.005
    assert doc["objects"] == res.object_summary() and len(doc["objects"]) == 2
    nodes = doc["nodes"]
    assert [n["id"] for n in nodes] == list(range(len(res.radii)))
    np.testing.assert_array_equal([[n["x"], n["y"]] for n in nodes], res.centers)
    np.testing.assert_array_equal([n["radius"] for n in nodes], res.radii)
    np.testing.assert_array_equal([-1 if n["parent"] is None else n["parent"] for n in nodes],
                                  res.parents)  # fmt: skip
    assert [n["status"] for n in nodes] == [("pruned", "kept", "restored")[s] for s in res.status]
    assert {n["status"] for n in nodes} == {"pruned", "kept", "restored"}
    np.testing.assert_array_equal([n["object"] for n in nodes], res.objects)
    np.testing.assert_array_equal([n["gradient"] for n in nodes], res.gradients)
    np.testing.assert_array_equal([n["subtree_area"] for n in nodes], res.subtree_areas)
    assert sum(n["parent"] is None for n in nodes) == 2  # one root per object


def test_axis_json_geometry_input_and_properties(geom_case):
    shape, res = geom_case
    doc = axis_to_json(res, properties=shape.properties, source="x.geojson")
    assert doc["coordinates"] == "geometry" and doc["image_shape"] is None
    assert doc["properties"] == {"name": "plate", "kind": "x"}
    json.dumps(doc, allow_nan=False)


def test_axis_json_writes_non_finite_numbers_as_null(mask_case):
    _, res = mask_case
    grads = res.gradients.copy()
    grads[3] = np.inf
    fake = type("R", (), {})()
    for name in ("radii", "centers", "parents", "status", "objects", "subtree_areas",
                 "protected", "mask", "options", "object_summary", "edges", "axis",
                 "removed"):  # fmt: skip
        setattr(fake, name, getattr(res, name))
    fake.gradients = grads
    doc = axis_to_json(fake)
    assert doc["nodes"][3]["gradient"] is None
    json.dumps(doc, allow_nan=False)


# --- GeoJSON ------------------------------------------------------------------------------


def signed_area(ring):
    xy = np.asarray(ring, dtype=float)
    return 0.5 * np.sum(xy[:-1, 0] * xy[1:, 1] - xy[1:, 0] * xy[:-1, 1])


def is_position(p):
    return (
        isinstance(p, list)
        and len(p) in (2, 3)
        and all(isinstance(v, (int, float)) and math.isfinite(v) for v in p)
    )


def check_rings(rings):
    assert isinstance(rings, list) and rings
    for i, ring in enumerate(rings):
        assert len(ring) >= 4 and all(map(is_position, ring)) and ring[0] == ring[-1]
        # RFC 7946 3.1.6: exterior counter-clockwise, holes clockwise.
        assert (signed_area(ring) > 0) == (i == 0)


def check_geometry(g):
    kind = g["type"]
    c = g["coordinates"]
    if kind == "Point":
        assert is_position(c)
    elif kind == "LineString":
        assert len(c) >= 2 and all(map(is_position, c))
    elif kind == "Polygon":
        check_rings(c)
    elif kind == "MultiPolygon":
        assert c
        for poly in c:
            check_rings(poly)
    else:
        raise AssertionError(f"unexpected geometry type {kind}")


def check_feature_collection(doc):
    """Structural RFC 7946 checks (section numbers in the comments)."""
    assert doc["type"] == "FeatureCollection" and isinstance(doc["features"], list)  # 3.3
    for member in ("coordinates", "geometries", "geometry", "properties"):  # 7.1
        assert member not in doc
    for f in doc["features"]:
        assert f["type"] == "Feature" and set(f) >= {"geometry", "properties"}  # 3.2
        assert isinstance(f["properties"], dict)
        assert "coordinates" not in f and "geometries" not in f
        check_geometry(f["geometry"])


@pytest.mark.parametrize("case", ["mask_case", "geom_case"])
def test_geojson_validates_and_matches_the_result(tmp_path, request, case):
    shape, res = request.getfixturevalue(case)
    (path,) = write_outputs(res, shape, tmp_path, formats=["geojson"])
    assert path.name == f"{shape.name}.axis.geojson"
    doc = strict_json(path)
    check_feature_collection(doc)
    try:
        import geojson
    except ImportError:
        pass
    else:
        assert geojson.loads(path.read_text()).is_valid
    expected_system = "image" if case == "mask_case" else "geometry"
    assert doc["coordinate_system"] == expected_system and doc["coordinate_note"]
    shapes = [f for f in doc["features"] if f["properties"]["kind"] == "shape"]
    axes = [f for f in doc["features"] if f["properties"]["kind"] == "axis"]
    assert len(shapes) == 1 and len(axes) + 1 == len(doc["features"])
    poly = shapely.geometry.shape(shapes[0]["geometry"])
    assert poly.is_valid
    assert poly.symmetric_difference(res.geometry).area <= 1e-9 * res.geometry.area
    # The axis features cover exactly the kept axis, with radius and width along it.
    ids = np.concatenate([f["properties"]["nodes"] for f in axes])
    np.testing.assert_array_equal(np.unique(ids), np.flatnonzero(res.kept))
    for f in axes:
        p = f["properties"]
        nodes = np.asarray(p["nodes"])
        coords = f["geometry"]["coordinates"]
        np.testing.assert_array_equal(np.reshape(coords, (-1, 2)), res.centers[nodes])
        np.testing.assert_array_equal(p["radius"], res.radii[nodes])
        assert p["width_min"] == pytest.approx(2 * res.radii[nodes].min())
        assert p["width_max"] == pytest.approx(2 * res.radii[nodes].max())
        assert p["width_min"] <= p["width_mean"] <= p["width_max"]
        assert set(p["status"]) <= {"kept", "restored"}
        assert f["geometry"]["type"] == ("LineString" if len(nodes) > 1 else "Point")


def test_geojson_carries_input_properties_into_the_shape_feature(geom_case):
    shape, res = geom_case
    doc = axis_to_geojson(res, properties=shape.properties)
    (feature,) = [f for f in doc["features"] if f["geometry"]["type"].endswith("Polygon")]
    assert feature["properties"]["name"] == "plate"
    assert feature["properties"]["kind"] == "shape"  # ours wins over the input's 'kind'
    assert feature["properties"]["area"] == pytest.approx(res.geometry.area)


# --- the axis as a graph: loops around holes in the JSON and the GeoJSON -------------------


def assert_one_ring_per_hole(doc, shape, threshold=0.0):
    axes = [f["geometry"] for f in doc["features"] if f["properties"]["kind"] == "axis"]
    lines = [shapely.geometry.shape(g) for g in axes if g["type"] == "LineString"]
    rings = shapely.get_parts(shapely.polygonize(lines))
    points = hole_points(shape, threshold)
    assert len(rings) == len(points)
    inside = np.array([[ring.contains(pt) for pt in points] for ring in rings]).reshape(
        len(rings), len(points)
    )
    assert (inside.sum(axis=0) == 1).all() and (inside.sum(axis=1) == 1).all()


@pytest.mark.parametrize("case", ["mask_case", "geom_case"])
def test_axis_json_edges_round_trip(tmp_path, request, case):
    shape, res = request.getfixturevalue(case)
    (path,) = write_outputs(res, shape, tmp_path, formats=("axis",))
    doc = strict_json(path)
    np.testing.assert_array_equal(doc["edges"], res.edges(kept_only=False))
    np.testing.assert_array_equal(np.reshape(doc["cycle_edges"], (-1, 2)), res.axis.cycle_edges)
    tree = [[n["id"], n["parent"]] for n in doc["nodes"] if n["parent"] is not None]
    assert doc["edges"] == tree + doc["cycle_edges"]
    # From the file alone: the kept graph has one independent cycle per hole of the input.
    import networkx as nx

    kept = {n["id"] for n in doc["nodes"] if n["status"] != "pruned"}
    g = nx.Graph([e for e in doc["edges"] if set(e) <= kept])
    assert len(doc["cycle_edges"]) == len(nx.cycle_basis(g)) == len(hole_points(shape.data)) == 1


@pytest.mark.parametrize("threshold", [0.0, 0.005])
@pytest.mark.parametrize("case", ["mask_case", "geom_case", "holes_case"])
def test_geojson_lines_close_a_ring_around_each_hole(request, case, threshold):
    if case == "holes_case":
        from medial_denoise.samples import load_sample

        data = load_sample("holes")
    else:
        data = request.getfixturevalue(case)[0].data
    res = md.denoise(data, threshold=threshold)
    assert_one_ring_per_hole(axis_to_geojson(res), data, threshold)


def test_geojson_lines_close_a_ring_around_each_lake_island(lakes_path):
    shapes = [s for s in read_inputs(lakes_path) if len(s.data.interiors)]
    assert len(shapes) >= 20  # 20 lakes hold 53 islands in the 1:50m file
    for shape in shapes:
        res = md.denoise(shape.data, threshold=0.0)  # at 0 every hole is kept
        assert_one_ring_per_hole(axis_to_geojson(res), shape.data)


# --- SVG ----------------------------------------------------------------------------------


@pytest.mark.parametrize("case", ["mask_case", "geom_case"])
def test_svg_is_valid_xml_with_title_and_axis_by_status(tmp_path, request, case):
    shape, res = request.getfixturevalue(case)
    (path,) = write_outputs(res, shape, tmp_path, formats=["svg"])
    root = ET.parse(path).getroot()
    assert root.tag == f"{SVG}svg"
    assert root.find(f"{SVG}title").text == f"{shape.name}: medial-denoise"
    paths = {p.get("id"): p for p in root.iter(f"{SVG}path")}
    assert set(paths) == {"reconstruction", "input", "axis-pruned", "axis-kept", "axis-restored"}
    seg = res.edges(kept_only=False)  # the tree segments and the edges closing the loops
    assert len(seg) > len(res.segments(kept_only=False))
    for code, name in enumerate(("pruned", "kept", "restored")):
        d = paths[f"axis-{name}"].get("d")
        assert d.count("M") == np.count_nonzero(res.status[seg[:, 0]] == code)
    colours = {paths[f"axis-{n}"].get("stroke") for n in ("pruned", "kept", "restored")}
    assert len(colours) == 3
    n_loops = sum(len(obj) for obj in res.loops)
    assert paths["input"].get("d").count("M") == n_loops
    n_rings = len(shapely.get_rings(shapely.get_parts(res.geometry)))
    assert paths["reconstruction"].get("d").count("M") == n_rings
    vx, vy, vw, vh = map(float, root.get("viewBox").split())
    assert vw > 0 and vh > 0


def test_svg_image_input_uses_the_pixel_grid(mask_case):
    _, res = mask_case
    root = ET.fromstring(axis_to_svg(res, title="a <b> & c"))
    assert root.find(f"{SVG}title").text == "a <b> & c"
    h, w = res.mask.shape
    s = 800 / max(h, w)
    assert [float(v) for v in root.get("viewBox").split()] == pytest.approx([0, 0, w * s, h * s])
    # pixel (row, col) covers [col, col + 1] x [row, row + 1] times the scale
    assert [float(v) for v in root.get("data-affine").split()] == pytest.approx(
        [s, 0, s / 2, 0, s, s / 2]
    )


# --- write_outputs ------------------------------------------------------------------------


def test_write_outputs_writes_all(tmp_path, mask_case):
    shape, res = mask_case
    out = tmp_path / "new" / "dir"
    paths = write_outputs(res, shape, out)
    assert [p.name for p in paths] == [
        "blob.mask.png", "blob.axis.json", "blob.axis.geojson", "blob.svg", "blob.figure.png",
        "blob.branches.csv", "blob.skeleton.png",
    ]  # fmt: skip
    assert sorted(os.listdir(out)) == sorted(p.name for p in paths)
    assert all(p.stat().st_size > 0 for p in paths)
    assert paths[4].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("formats", "names"),
    [
        (["svg", "mask"], ["blob.mask.png", "blob.svg"]),
        ("axis, geojson", ["blob.axis.json", "blob.axis.geojson"]),
        (("figure", "figure"), ["blob.figure.png"]),
        # "all", as the command line takes it (write_outputs raised on it)
        ("all", ALL_NAMES),
        (["all"], ALL_NAMES),
    ],
)
def test_write_outputs_subset(tmp_path, mask_case, formats, names):
    shape, res = mask_case
    paths = write_outputs(res, shape, tmp_path, formats=formats)
    assert [p.name for p in paths] == names
    assert sorted(os.listdir(tmp_path)) == sorted(names)


@pytest.mark.parametrize("formats", [["mask", "png"], "", ["axis", "Figure"]])
def test_write_outputs_unknown_format(tmp_path, mask_case, formats):
    shape, res = mask_case
    with pytest.raises(
        InputError, match="choose from mask, axis, geojson, svg, figure, branches, skeleton"
    ):
        write_outputs(res, shape, tmp_path, formats=formats)
    assert os.listdir(tmp_path) == []


def test_formats_constant():
    assert FORMATS == ("mask", "axis", "geojson", "svg", "figure", "branches", "skeleton", "gpkg")
    assert DEFAULT_FORMATS == FORMATS[:-1]


@pytest.mark.parametrize("failing", ["render", "stage", "replace"])
def test_failed_write_leaves_nothing_partial(tmp_path, mask_case, monkeypatch, failing):
    import medial_denoise._atomic as atomic
    import medial_denoise.io.outputs as outputs
    import medial_denoise.io.svg as svg

    shape, res = mask_case
    (old,) = write_outputs(res, shape, tmp_path, formats=["mask"])
    before = old.read_bytes()
    calls = []

    def boom(*args, **kwargs):
        raise OSError("disk full")

    if failing == "render":
        monkeypatch.setattr(svg, "axis_to_svg", boom)
    elif failing == "stage":
        real = atomic.stage_bytes

        def stage(path, data):
            calls.append(path)
            if len(calls) == 3:
                raise OSError("disk full")
            return real(path, data)

        monkeypatch.setattr(atomic, "stage_bytes", stage)
    else:
        real_replace = os.replace

        def replace(src, dst):
            calls.append(dst)
            if len(calls) == 2:
                raise OSError("disk full")
            return real_replace(src, dst)

        monkeypatch.setattr(outputs.os, "replace", replace)
    with pytest.raises(OSError, match="disk full"):
        write_outputs(res, shape, tmp_path)
    left = sorted(os.listdir(tmp_path))
    assert not [n for n in left if n.endswith(".tmp") or n.startswith(".")]
    if failing == "replace":  # the first file was already renamed into place, complete
        assert left == ["blob.mask.png"]
        np.testing.assert_array_equal(read_inputs(old)[0].data, res.mask)
    else:
        assert left == ["blob.mask.png"] and old.read_bytes() == before


def test_written_files_are_readable_by_others(tmp_path, mask_case):
    shape, res = mask_case
    old = os.umask(0o022)
    try:
        (path,) = write_outputs(res, shape, tmp_path, formats=["svg"])
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644


# --- real data ----------------------------------------------------------------------------


def test_mpeg7_gif_writes_all_outputs(tmp_path, mpeg7_dir):
    (shape,) = read_inputs(mpeg7_dir / "device0-1.gif")
    res = md.denoise(shape.data, threshold=0.005)
    paths = write_outputs(res, shape, tmp_path)
    assert len(paths) == len(DEFAULT_FORMATS) and all(p.is_file() for p in paths)
    np.testing.assert_array_equal(read_inputs(paths[0])[0].data, res.mask)
    check_feature_collection(strict_json(paths[2]))
    assert len(strict_json(paths[1])["nodes"]) == len(res.radii)


def test_lake_writes_all_outputs(tmp_path, lakes_path):
    shapes = read_inputs(lakes_path)
    shape = max(shapes[:40], key=lambda s: len(getattr(s.data, "interiors", ())))
    assert len(shape.data.interiors) > 0  # a lake with islands
    res = md.denoise(shape.data, threshold=0.005)
    paths = write_outputs(res, shape, tmp_path)
    assert [p.name.removeprefix(shape.name) for p in paths] == [
        ".mask.png", ".axis.json", ".axis.geojson", ".svg", ".figure.png", ".branches.csv",
        ".skeleton.png",
    ]  # fmt: skip
    doc = strict_json(paths[2])
    check_feature_collection(doc)
    (feature,) = [f for f in doc["features"] if f["properties"]["kind"] == "shape"]
    assert feature["properties"]["name"] == shape.properties["name"]
    recon = shapely.geometry.shape(feature["geometry"])
    assert recon.intersection(shape.data).area / recon.union(shape.data).area > 0.9


@pytest.mark.parametrize("shape", [None, "name", shapely.box(0, 0, 4, 4)])
def test_write_outputs_names_a_shape_that_is_not_an_input_shape(tmp_path, shape):
    from medial_denoise.errors import InputTypeError

    res = md.denoise(shapely.box(0, 0, 40, 20))
    with pytest.raises(InputTypeError, match="must be a medial_denoise.io.InputShape"):
        write_outputs(res, shape, tmp_path / "out")
    assert not (tmp_path / "out").exists()  # nothing written
