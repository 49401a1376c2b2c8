"""The raster outputs of an SVG input show it the way up it is drawn; other geometry north up.

The reference picture of each shape is cairosvg's rendering of the SVG (an independent
renderer). An SVG input's ``STEM.mask.png``, ``STEM.skeleton.png`` and ``STEM.figure.png``
must look like it; a GeoJSON of the same shape with ``y`` negated (so that north up is the
drawing's up) must too, on a grid whose row 0 is at the largest ``y``.
"""

import io
import json

import numpy as np
import pytest
import shapely
from PIL import Image

import medial_denoise as md
from medial_denoise.io import InputShape, read_axis_json, read_inputs, write_outputs

cairosvg = pytest.importorskip("cairosvg")  # the test extra; needs the system libcairo2
pytest.importorskip("svgelements")

NS = 'xmlns="http://www.w3.org/2000/svg"'
#: Shapes that are not symmetric about a horizontal line, as (x, y) vertices in SVG user
#: coordinates (y down): an L whose foot is at the bottom of the drawing, and a triangle
#: pointing up.
SHAPES = {
    "ell": [(10, 10), (35, 10), (35, 65), (90, 65), (90, 90), (10, 90)],
    "triangle": [(50, 8), (92, 92), (8, 92)],
}
SIDE = 64  # pictures are compared on their bounding boxes resampled to SIDE x SIDE


def svg_text(points):
    d = "M" + " L".join(f"{x} {y}" for x, y in points) + " Z"
    return f'<svg {NS} viewBox="0 0 100 100" width="100" height="100"><path d="{d}"/></svg>'


def geojson_text(points):
    ring = [[x, -y] for x, y in [*points, points[0]]]  # y up: north is the drawing's up
    geometry = {"type": "Polygon", "coordinates": [ring]}
    return json.dumps({"type": "Feature", "properties": {}, "geometry": geometry})


def normalised(image):
    """`image` (bool) cropped to its object's bounding box and resampled to SIDE x SIDE."""
    rows, cols = np.flatnonzero(image.any(axis=1)), np.flatnonzero(image.any(axis=0))
    crop = image[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    small = Image.fromarray(crop.astype(np.uint8) * 255).resize((SIDE, SIDE), Image.BILINEAR)
    return np.asarray(small) >= 128


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


def drawing(points):
    """cairosvg's rendering of the shape's SVG, object pixels True (y down, as drawn)."""
    png = cairosvg.svg2png(bytestring=svg_text(points).encode(), output_width=400,
                           output_height=400)  # fmt: skip
    with Image.open(io.BytesIO(png)) as im:
        return normalised(np.asarray(im.convert("RGBA"))[:, :, 3] >= 128)


def png(path):
    with Image.open(path) as im:
        return np.asarray(im.convert("L")) >= 128


def write(tmp_path, name, points, kind, formats):
    src = tmp_path / f"{name}.{kind}"
    src.write_text(svg_text(points) if kind == "svg" else geojson_text(points))
    (shape,) = read_inputs(src)
    result = md.denoise(shape.data)
    out = tmp_path / "out"
    return shape, result, {p.name.split(".", 1)[1]: p for p in write_outputs(
        result, shape, out, formats=formats)}  # fmt: skip


@pytest.mark.parametrize("kind", ["svg", "geojson"])
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_mask_looks_like_the_drawing_and_not_its_mirror(tmp_path, name, kind):
    want = drawing(SHAPES[name])
    _, _, paths = write(tmp_path, name, SHAPES[name], kind, "mask,axis")
    got = normalised(png(paths["mask.png"]))
    assert iou(got, want) > 0.9
    assert iou(got[::-1], want) < 0.7  # the vertically flipped mask does not match
    grid = json.loads(paths["axis.json"].read_text())["raster_transform"]
    # The grid's orientation: y down for the SVG, north up for the GeoJSON.
    assert (grid["affine"][4] > 0) is (kind == "svg")


@pytest.mark.parametrize("kind", ["svg", "geojson"])
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_raster_transform_maps_the_mask_pixels_to_the_shape(tmp_path, name, kind):
    _, result, paths = write(tmp_path, name, SHAPES[name], kind, "mask,axis,skeleton")
    mask = png(paths["mask.png"])
    grid = json.loads(paths["axis.json"].read_text())["raster_transform"]
    a, b, c, d, e, f = grid["affine"]
    h, w = grid["shape"]
    assert mask.shape == (h, w) and b == d == 0 and abs(e) == a == grid["pixel_size"]
    assert grid["origin"] == [c, f]
    # Pixel centres by the affine (GDAL order, pixel corners), tested against the
    # reconstruction by shapely: the affine maps the written pixels to user coordinates.
    col, row = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    inside = shapely.contains_xy(result.geometry, a * col + c, e * row + f)
    assert np.count_nonzero(mask != inside) <= 0.002 * mask.size
    # The skeleton is on the same grid: inside the mask, and not inside its mirror image.
    skeleton = png(paths["skeleton.png"])
    assert skeleton.any() and not (skeleton & ~mask).any()
    assert (skeleton & ~mask[::-1]).sum() > 0.2 * skeleton.sum()


def final_shape_panel(path):
    """The final shape of a figure's panel (4), which fills it light blue (#9ecae1)."""
    with Image.open(path) as im:
        rgb = np.asarray(im.convert("RGB")).astype(int)
    return normalised((np.abs(rgb - [0x9E, 0xCA, 0xE1]) <= 12).all(axis=2))


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_figure_of_an_svg_input_shows_it_as_drawn(tmp_path, name):
    want = drawing(SHAPES[name])
    _, _, paths = write(tmp_path, name, SHAPES[name], "svg", "figure")
    got = final_shape_panel(paths["figure.png"])
    assert iou(got, want) > 0.85
    assert iou(got[::-1], want) < 0.7


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_outputs_rewritten_from_the_axis_json_keep_the_orientation(tmp_path, name):
    _, _, paths = write(tmp_path, name, SHAPES[name], "svg", "mask,axis,svg,skeleton")
    saved = read_axis_json(paths["axis.json"])
    again = write_outputs(saved.result, saved.shape, tmp_path / "again",
                          formats="mask,axis,svg,skeleton",
                          raster_transform=saved.raster_transform)  # fmt: skip
    for path in again:
        assert path.read_bytes() == paths[path.name.split(".", 1)[1]].read_bytes(), path.name
    # The figure (drawn from the saved boundary, so not the same bytes) is still y down.
    (figure,) = write_outputs(saved.result, saved.shape, tmp_path / "again", formats="figure",
                              raster_transform=saved.raster_transform)  # fmt: skip
    want = drawing(SHAPES[name])
    assert iou(final_shape_panel(figure), want) > 0.85


def test_a_y_down_grid_rasterises_the_mirror_of_a_y_up_one():
    from medial_denoise.io import raster_grid, rasterize_geometry

    geom = shapely.Polygon([(0, 0), (7, 0), (7, 2), (2, 2), (2, 9), (0, 9)])  # an L
    up = raster_grid(geom.bounds, longest_side=40, margin=3)
    down = raster_grid(geom.bounds, longest_side=40, margin=3, y_down=True)
    assert up["shape"] == down["shape"] and up["pixel_size"] == down["pixel_size"]
    assert (up["affine"][4], down["affine"][4]) == (-up["pixel_size"], up["pixel_size"])
    a, b = rasterize_geometry(geom, up), rasterize_geometry(geom, down)
    assert a.any() and not np.array_equal(a, b)
    np.testing.assert_array_equal(a[::-1], b)
    # Row 0 is the top of the picture: at the largest y for up, the smallest for down.
    assert b[3, 15:24].all() and not a[3, 15:24].any()  # the foot: 3 < x < 6


def test_mask_input_mask_is_untouched_by_the_orientation(tmp_path):
    mask = np.zeros((30, 40), dtype=bool)
    mask[5:25, 5:12] = True
    mask[18:25, 5:35] = True
    shape = InputShape("ell", mask, "mask", {}, "npy", "ell.npy", "npy")
    (path,) = write_outputs(md.denoise(mask), shape, tmp_path, formats="mask")
    np.testing.assert_array_equal(png(path), md.denoise(mask).mask)


@pytest.mark.parametrize("fmt", ["mask", "skeleton", "svg"])
def test_viewer_downloads_of_an_svg_input_are_the_files_denoise_writes(tmp_path, fmt):
    import threading
    import urllib.request

    from medial_denoise.viewer import make_server

    shape, result, paths = write(tmp_path, "ell", SHAPES["ell"], "svg", fmt)
    srv = make_server([shape], host="127.0.0.1", port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        url = f"http://127.0.0.1:{srv.server_address[1]}/api/download?input=0&format={fmt}"
        with urllib.request.urlopen(url, timeout=60) as resp:
            body = resp.read()
    finally:
        srv.shutdown()
        srv.server_close()
        thread.join(timeout=5)
    (path,) = paths.values()
    assert body == path.read_bytes()
    if fmt == "mask":  # and so the right way up
        assert iou(normalised(png(io.BytesIO(body))), drawing(SHAPES["ell"])) > 0.9


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_skeleton_image_y_down_from_python_is_the_svg_inputs_skeleton_png(tmp_path, name):
    # A result made in Python does not know its geometry came from an SVG: y_down=True asks
    # for the grid write_outputs uses for one, so the picture is the way up it is drawn.
    _, result, paths = write(tmp_path, name, SHAPES[name], "svg", "skeleton,mask")
    written = png(paths["skeleton.png"])
    np.testing.assert_array_equal(result.skeleton_image(y_down=True), written)
    north_up = result.skeleton_image()
    assert north_up.shape == written.shape and not np.array_equal(north_up, written)
    assert not (written & ~png(paths["mask.png"])).any()


@pytest.mark.parametrize(
    "kwargs", [{"y_down": True}, {"grid": "default"}, {"grid": "default", "y_down": True}]
)
def test_skeleton_image_rejects_grid_options_it_cannot_use(kwargs):
    from medial_denoise.errors import InputError
    from medial_denoise.io import raster_grid

    geom = shapely.Polygon(SHAPES["ell"])
    grid = raster_grid(geom.bounds)
    kw = {k: (grid if v == "default" else v) for k, v in kwargs.items()}
    if len(kw) == 1:  # an image input has its own grid: neither option applies
        mask = np.zeros((20, 30), dtype=bool)
        mask[4:16, 5:25] = True
        with pytest.raises(InputError, match="only for geometry inputs"):
            md.denoise(mask).skeleton_image(**kw)
    else:
        with pytest.raises(InputError, match="not both"):
            md.denoise(geom).skeleton_image(**kw)
