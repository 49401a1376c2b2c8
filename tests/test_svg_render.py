"""The SVG output rendered by a real renderer (cairosvg) matches the shape it draws.

Each SVG is rasterised at its natural size by cairosvg and compared with the input shape
rasterised here independently (skimage.draw.polygon of the input rings, or the input mask
sampled at the rendered pixels' centres), mapped through the ``data-affine`` the SVG
declares. Pixels of the reconstruction's fill colour must cover the input shape (IoU), and
stroke pixels (outlines and axis) must stay a small part of the drawing: a view box in lon/lat
degrees with strokes sized for screen pixels once rendered as solid black blobs.
"""

import io
import xml.etree.ElementTree as ET

import cairosvg  # the test extra; needs the system libcairo2
import numpy as np
import pytest
import shapely
from PIL import Image
from skimage.draw import polygon as fill_polygon

import medial_denoise as md
from medial_denoise.io import read_inputs
from medial_denoise.io.svg import axis_to_svg
from medial_denoise.samples import load_sample

#: The reconstruction's fill (#1f77b4 at opacity 0.18) composited over white.
FILL = 255 * (1 - 0.18) + 0.18 * np.array([0x1F, 0x77, 0xB4])


def render(svg):
    """Rasterise an SVG with cairosvg at its natural size, on white: (H, W, 3) uint8."""
    png = cairosvg.svg2png(bytestring=svg.encode(), background_color="white")
    with Image.open(io.BytesIO(png)) as im:
        return np.asarray(im.convert("RGB"))


def affine_of(svg):
    a, b, c, d, e, f = map(float, ET.fromstring(svg).get("data-affine").split())
    assert b == d == 0
    return a, c, e, f


def classify(rgb):
    """Return (fill, stroke) masks: pixels of the fill colour, and drawn pixels that are not."""
    rgb = rgb.astype(float)
    fill = (np.abs(rgb - FILL) <= 10).all(axis=2)
    white = (rgb >= 250).all(axis=2)
    return fill, ~fill & ~white


def polygon_raster(geom, shape, affine):
    """Rasterise a shapely polygonal geometry, mapped by ``affine``, at pixel centres."""
    a, c, e, f = affine
    out = np.zeros(shape, dtype=bool)
    for poly in shapely.get_parts(geom):
        for k, ring in enumerate(shapely.get_rings(poly)):
            xy = shapely.get_coordinates(ring)
            # pixel (r, q) has its centre at (q + 0.5, r + 0.5) in drawing units
            rr, cc = fill_polygon(e * xy[:, 1] + f - 0.5, a * xy[:, 0] + c - 0.5, shape)
            out[rr, cc] = k == 0  # exterior fills, holes clear
    return out


def check_render(svg, expected_of, *, min_iou, max_stroke):
    rgb = render(svg)
    root = ET.fromstring(svg)
    vb = [float(v) for v in root.get("viewBox").split()]
    assert vb[:2] == [0, 0] and max(vb[2:]) == pytest.approx(800)
    assert rgb.shape[:2] == (round(vb[3]), round(vb[2]))
    fill, stroke = classify(rgb)
    expected = expected_of(rgb.shape[:2], affine_of(svg))
    counted = ~stroke  # pixels under a stroke cannot show the fill: leave them out
    inter = np.count_nonzero(fill & expected & counted)
    union = np.count_nonzero((fill | expected) & counted)
    iou = inter / union
    share = np.count_nonzero(stroke) / max(1, np.count_nonzero(expected | fill))
    assert iou >= min_iou, f"IoU {iou:.3f}"
    assert share <= max_stroke, f"stroke pixels are {share:.1%} of the shape's"
    return iou, share


@pytest.fixture(scope="module")
def huron(lakes_path):
    (shape,) = [s for s in read_inputs(lakes_path) if s.properties.get("name") == "Lake Huron"]
    return shape.data, md.denoise(shape.data, threshold=0.005)


def test_lake_in_lon_lat_renders_as_its_outline(huron):
    poly, res = huron
    assert max(np.subtract(poly.bounds[2:], poly.bounds[:2])) < 10  # degrees: a tiny box
    check_render(
        axis_to_svg(res),
        lambda shape, aff: polygon_raster(poly, shape, aff),
        min_iou=0.93,
        max_stroke=0.2,
    )


@pytest.mark.parametrize("name", ["holes", "pencil"])
def test_shipped_sample_renders_as_its_mask(name):
    mask = load_sample(name)
    res = md.denoise(mask, threshold=0.005)

    def expected(shape, aff):
        a, c, e, f = aff
        rows = np.floor(((np.arange(shape[0]) + 0.5) - f) / e + 0.5).astype(int)
        cols = np.floor(((np.arange(shape[1]) + 0.5) - c) / a + 0.5).astype(int)
        return mask[np.clip(rows, 0, mask.shape[0] - 1)][:, np.clip(cols, 0, mask.shape[1] - 1)]

    check_render(axis_to_svg(res), expected, min_iou=0.93, max_stroke=0.35)


NOTCHED = shapely.Polygon(
    [(0, 0), (10, 0), (10, 4), (7, 5), (10, 6), (10, 10), (0, 10)], [[(2, 2), (4, 2), (4, 4)]]
)


@pytest.mark.parametrize("scale", [1e-4, 1.0, 1e6])
def test_any_geometry_units_render_the_same(scale):
    poly = shapely.affinity.scale(NOTCHED, scale, scale, origin=(0, 0))
    poly = shapely.affinity.translate(poly, 3 * scale, -7 * scale)
    svg = axis_to_svg(md.denoise(poly, threshold=0.01))
    check_render(
        svg, lambda shape, aff: polygon_raster(poly, shape, aff), min_iou=0.97, max_stroke=0.15
    )
    root = ET.fromstring(svg)
    assert root.get("width") == "800.000"


def test_data_affine_recovers_the_input_coordinates(huron):
    poly, res = huron
    svg = axis_to_svg(res)
    a, c, e, f = affine_of(svg)
    (path,) = [p for p in ET.fromstring(svg).iter() if p.get("id") == "input"]
    first = path.get("d").split("Z")[0].lstrip("M").split()
    xy = np.array([[float(v) for v in p.split(",")] for p in first])
    back = np.column_stack([(xy[:, 0] - c) / a, (xy[:, 1] - f) / e])
    loop = np.asarray(res.loops[0][0])
    assert back.shape == loop.shape
    np.testing.assert_allclose(back, loop, rtol=0, atol=0.5e-3 / a + 1e-12)
