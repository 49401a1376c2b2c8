"""The SVG reader: fill rules, transforms, areas by geometry, a cairosvg round trip, bad input.

Expected areas and coordinates come from geometry worked out here (closed forms, matrices
composed with numpy), never from the reader; the round trip compares the reader's polygon
with cairosvg's rasterisation of the same file.
"""

import io
import math
import sys
import warnings

import numpy as np
import pytest
import shapely
from PIL import Image

from medial_denoise.errors import (
    DroppedPartsWarning,
    EmptyInputError,
    MissingDependencyError,
    ReadError,
)
from medial_denoise.io import read_inputs
from medial_denoise.io._fill_rule import fill_region, winding_numbers
from medial_denoise.io.read_svg import DEFAULT_TOLERANCE, read_svg

NS = 'xmlns="http://www.w3.org/2000/svg"'


def svg(body, *, view="0 0 100 100", extra=""):
    return f'<svg {NS} viewBox="{view}" {extra}>{body}</svg>'


def write(tmp_path, text, name="a.svg"):
    path = tmp_path / name
    path.write_text(text)
    return path


def read(tmp_path, text, **kwargs):
    return read_svg(write(tmp_path, text), **kwargs)


def circle_path(cx, cy, r, *, clockwise):
    """A circle as two arcs, drawn clockwise or counter-clockwise on screen."""
    sweep = 1 if clockwise else 0
    return (
        f"M{cx - r} {cy} A{r} {r} 0 0 {sweep} {cx + r} {cy} A{r} {r} 0 0 {sweep} {cx - r} {cy} Z"
    )


def square_path(x, y, s, *, clockwise):
    if clockwise:
        return f"M{x} {y} H{x + s} V{y + s} H{x} Z"
    return f"M{x} {y} V{y + s} H{x + s} V{y} Z"


def diagonal_tolerance(geom):
    x0, y0, x1, y1 = geom.bounds
    return DEFAULT_TOLERANCE * math.hypot(x1 - x0, y1 - y0)


# --- fill rules and holes ---------------------------------------------------------------------


@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
@pytest.mark.parametrize("inner_clockwise", [True, False])
def test_ring_glyph_holes_follow_the_fill_rule(tmp_path, rule, inner_clockwise):
    # An "O": outer circle r=40, counter r=20. Drawn the other way round (as fonts do) the
    # counter is a hole under both rules; drawn the same way, only under evenodd.
    outer = circle_path(50, 50, 40, clockwise=True)
    d = outer + circle_path(50, 50, 20, clockwise=inner_clockwise)
    g = read(tmp_path, svg(f'<path fill-rule="{rule}" d="{d}"/>'))
    hole = rule == "evenodd" or not inner_clockwise
    expected = math.pi * (40**2 - 20**2) if hole else math.pi * 40**2
    perimeter = 2 * math.pi * (40 + 20 if hole else 40)
    assert g.geom_type == "Polygon" and len(g.interiors) == int(hole)
    # Inscribed polylines: the area is short by at most perimeter x tolerance (and the
    # counter, inscribed too, can only add back as much).
    assert abs(g.area - expected) <= perimeter * diagonal_tolerance(g)


@pytest.mark.parametrize(("rule", "parts"), [("nonzero", 1), ("evenodd", 5)])
def test_self_intersecting_star(tmp_path, rule, parts):
    # A pentagram {5/2} of circumradius 1: the inner pentagon has circumradius
    # r = cos(72)/cos(36); the filled star is 10 triangles (R, r, 36 degrees) from the centre.
    big, small = 1.0, math.cos(math.radians(72)) / math.cos(math.radians(36))
    star = 5 * big * small * math.sin(math.radians(36))
    pentagon = 2.5 * small**2 * math.sin(math.radians(72))
    t = np.radians(90 + 144 * np.arange(5))
    pts = " ".join(f"{x:.15f},{y:.15f}" for x, y in zip(np.cos(t), np.sin(t), strict=True))
    g = read(tmp_path, svg(f'<polygon fill-rule="{rule}" points="{pts}"/>', view="-1 -1 2 2"))
    expected = star if rule == "nonzero" else star - pentagon
    assert g.area == pytest.approx(expected, rel=1e-9)
    # Under evenodd the inner pentagon is outside: five triangles meeting at its corners.
    assert len(shapely.get_parts(g)) == parts


def test_glyph_with_two_counters_and_a_dot(tmp_path):
    # A "B"-like glyph (a 40 x 60 bar with two 20 x 20 counters) and a separate dot.
    d = (
        square_path(10, 10, 40, clockwise=True)
        + square_path(10, 50, 40, clockwise=True)
        + square_path(20, 20, 20, clockwise=False)
        + square_path(20, 60, 20, clockwise=False)
    )
    g = read(tmp_path, svg(f'<path d="{d}"/><circle cx="80" cy="20" r="5"/>'))
    assert g.geom_type == "MultiPolygon" and len(g.geoms) == 2
    letter = max(g.geoms, key=lambda p: p.area)
    assert letter.area == pytest.approx(40 * 80 - 2 * 20 * 20, rel=1e-12)
    assert len(letter.interiors) == 2


def star_points(n):
    k = (n - 1) // 2
    t = 2 * np.pi * k * np.arange(n) / n
    return " ".join(f"{50 + 40 * np.cos(a):.12f},{50 + 40 * np.sin(a):.12f}" for a in t)


@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
def test_a_star_with_thousands_of_crossings_is_refused(tmp_path, rule):
    # 501 points, each edge crossing nearly every other: 62,000 crossings, as many faces.
    path = write(tmp_path, svg(f'<polygon fill-rule="{rule}" points="{star_points(501)}"/>'))
    with pytest.raises(ReadError, match="cross themselves or each other more than 10000") as info:
        read_svg(path)
    assert "<polygon>" in str(info.value) and "\n" not in str(info.value)


def test_a_star_with_few_crossings_is_filled(tmp_path):
    # 11 points, step 5: 44 crossings; nonzero fills the star and its centre.
    g = read(tmp_path, svg(f'<polygon points="{star_points(11)}"/>'))
    assert g.geom_type == "Polygon" and not g.interiors
    assert g.contains(shapely.Point(50, 50))


def test_winding_numbers_of_a_doubled_loop():
    # A square traversed twice: winding number 2 inside, 0 outside.
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    twice = np.vstack([square, square])
    assert winding_numbers(twice, np.array([[0.5, 0.5], [2, 2]])).tolist() == [2, 0]


@pytest.mark.parametrize(("rule", "area"), [("nonzero", 1.0), ("evenodd", 0.0)])
def test_fill_region_of_a_doubled_loop(rule, area):
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    assert fill_region([square, square], rule).area == pytest.approx(area)


# --- shapes and their areas -------------------------------------------------------------------

SHAPES = {
    # element, exact area, perimeter (bounds the flattening error), chords of curves
    "rect": ('<rect x="10" y="20" width="30" height="40"/>', 1200.0, 0.0),
    "rounded-rect": (
        '<rect x="10" y="20" width="30" height="40" rx="5"/>',
        1200 - (4 - math.pi) * 25,
        2 * math.pi * 5,
    ),
    "circle": ('<circle cx="50" cy="50" r="30"/>', math.pi * 900, 2 * math.pi * 30),
    "ellipse": ('<ellipse cx="50" cy="50" rx="40" ry="10"/>', math.pi * 400, 2 * math.pi * 40),
    "polygon": ('<polygon points="0,0 40,0 40,30"/>', 600.0, 0.0),
    # A polyline and an open subpath are closed by the fill.
    "polyline": ('<polyline points="0,0 40,0 40,30"/>', 600.0, 0.0),
    "open-path": ('<path d="M0 0 L40 0 L40 30"/>', 600.0, 0.0),
    "quadratic": ('<path d="M0 0 Q50 100 100 0 Z"/>', 2 / 3 * 100 * 50, 150.0),
    "cubic": ('<path d="M0 0 C0 60 100 60 100 0 Z"/>', 0.6 * 100 * 60, 150.0),
    # A shear keeps areas (determinant 1); svgelements' own transformed arcs got this wrong.
    "skewed-ellipse": (
        '<ellipse cx="40" cy="50" rx="10" ry="6" transform="skewX(30)"/>',
        math.pi * 60,
        2 * math.pi * 10 * 2,
    ),
    "scaled-circle": (
        '<g transform="scale(3 0.5)"><circle cx="20" cy="50" r="10"/></g>',
        math.pi * 10 * 10 * 1.5,
        2 * math.pi * 30,
    ),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_areas_match_geometry_within_the_flattening_tolerance(tmp_path, name):
    element, exact, curved_length = SHAPES[name]
    g = read(tmp_path, svg(element))
    error = abs(g.area - exact)
    assert error <= curved_length * diagonal_tolerance(g) + 1e-9 * exact
    if curved_length:
        assert g.area <= exact + 1e-9 * exact  # chords of convex curves cut inside


def test_a_smaller_tolerance_gives_a_closer_circle(tmp_path):
    path = write(tmp_path, svg('<circle cx="50" cy="50" r="30"/>'))
    errors = [abs(read_svg(path, tolerance=t).area - math.pi * 900) for t in (1e-2, 1e-3, 1e-5)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] <= 2 * math.pi * 30 * 1e-5 * 60 * math.sqrt(2)


def test_flattened_circle_vertices_are_within_the_tolerance(tmp_path):
    g = read(tmp_path, svg('<circle cx="50" cy="50" r="30"/>'))
    xy = np.asarray(g.exterior.coords)
    radius = np.hypot(xy[:, 0] - 50, xy[:, 1] - 50)
    np.testing.assert_allclose(radius, 30, rtol=1e-12)
    # The chord's midpoint is its farthest point from the circle.
    mid = (xy[1:] + xy[:-1]) / 2
    assert (30 - np.hypot(mid[:, 0] - 50, mid[:, 1] - 50)).max() <= diagonal_tolerance(g)


# --- transforms and coordinates -----------------------------------------------------------------


def affine(a, b, c, d, e, f):
    return np.array([[a, c, e], [b, d, f], [0, 0, 1]], dtype=float)


def rotate(deg, cx=0.0, cy=0.0):
    t = math.radians(deg)
    about = affine(1, 0, 0, 1, cx, cy) @ affine(math.cos(t), math.sin(t), -math.sin(t),
                                                 math.cos(t), 0, 0)  # fmt: skip
    return about @ affine(1, 0, 0, 1, -cx, -cy)


def test_nested_group_transforms(tmp_path):
    body = (
        '<g transform="translate(30 10)">'
        '<g transform="scale(2 0.5) rotate(30 5 5)">'
        '<g transform="matrix(1 0.2 -0.3 1 4 -2)">'
        '<rect x="1" y="2" width="6" height="3"/>'
        "</g></g></g>"
    )
    g = read(tmp_path, svg(body))
    m = affine(1, 0, 0, 1, 30, 10) @ affine(2, 0, 0, 0.5, 0, 0) @ rotate(30, 5, 5)
    m = m @ affine(1, 0.2, -0.3, 1, 4, -2)
    corners = np.array([[1, 2, 1], [7, 2, 1], [7, 5, 1], [1, 5, 1]], dtype=float)
    expected = shapely.Polygon((corners @ m.T)[:, :2])
    assert g.symmetric_difference(expected).area < 1e-9 * expected.area
    assert g.area == pytest.approx(18 * abs(np.linalg.det(m[:2, :2])), rel=1e-12)


def test_outputs_are_in_the_root_view_box_coordinates_y_down(tmp_path):
    # The root's view box maps 20 x 10 user units onto 100 mm x 50 mm: not applied. A nested
    # viewport maps its 0..1 view box onto 10..20 x 0..10: applied.
    body = (
        '<rect x="2" y="1" width="3" height="2"/>'
        '<svg x="10" y="0" width="10" height="10" viewBox="0 0 1 1">'
        '<rect x="0" y="0.5" width="1" height="0.5"/></svg>'
    )
    g = read(tmp_path, svg(body, view="0 0 20 10", extra='width="100mm" height="50mm"'))
    parts = sorted(g.geoms, key=lambda p: p.bounds)
    np.testing.assert_allclose(parts[0].bounds, (2, 1, 5, 3), atol=1e-12)
    np.testing.assert_allclose(parts[1].bounds, (10, 5, 20, 10), atol=1e-12)


@pytest.mark.parametrize(
    ("body", "bounds"),
    [
        # x and y default to 0 (SVG 1.1, 9.2 and 5.6): an element without them is at the
        # origin of its nested viewport, not at the viewport's own x, y (svgelements passes
        # a nested <svg>'s x, y on to its children, so these were drawn at 280 and 80)
        (
            '<svg x="70" y="0" width="30" height="30" viewBox="0 0 10 10">'
            '<rect width="10" height="10"/></svg>',
            (70, 0, 100, 30),
        ),
        (
            '<svg x="0" y="20" width="30" height="30" viewBox="0 0 10 10">'
            '<rect x="0" width="10" height="10"/></svg>',
            (0, 20, 30, 50),
        ),
        (
            '<svg x="50" y="0" width="50" height="50" viewBox="0 0 10 10">'
            '<svg width="5" height="5" viewBox="0 0 1 1"><rect x="0" y="0" width="1" '
            'height="1"/></svg></svg>',
            (50, 0, 75, 25),
        ),
        (
            '<defs><rect id="r" width="2" height="2"/></defs>'
            '<svg x="50" y="10" width="50" height="50" viewBox="0 0 10 10"><use href="#r"/></svg>',
            (50, 10, 60, 20),
        ),
        (
            '<svg x="70" y="10" width="30" height="30" viewBox="0 0 10 10">'
            '<rect x="1" y="2" width="3" height="4"/></svg>',
            (73, 16, 82, 28),
        ),
    ],
    ids=["rect-without-x-y", "rect-without-y", "svg-in-svg", "use-in-svg", "explicit-x-y"],
)
def test_positions_in_a_nested_viewport_default_to_its_origin(tmp_path, body, bounds):
    g = read(tmp_path, svg(body, view="0 0 100 50"))
    np.testing.assert_allclose(g.bounds, bounds, atol=1e-9)


SYMBOL = '<symbol id="s" viewBox="0 0 10 10"><rect width="10" height="10"/></symbol>'


@pytest.mark.parametrize(
    ("body", "bounds"),
    [
        # a <symbol> is drawn only through a <use>, as a viewport of the use's width and
        # height (default 100 %) onto the symbol's view box (SVG 1.1, 5.5 and 5.6); it was
        # drawn where it stood, unscaled
        (SYMBOL + '<rect x="50" y="0" width="5" height="5"/>', (50, 0, 55, 5)),
        (
            f"<defs>{SYMBOL}</defs>" + '<use href="#s" x="30" y="10" width="20" height="20"/>',
            (30, 10, 50, 30),
        ),
        (SYMBOL + '<use href="#s" x="30" y="10" width="20" height="20"/>', (30, 10, 50, 30)),
        (
            SYMBOL + '<use href="#s" transform="translate(5 5)" width="4" height="4"/>',
            (5, 5, 9, 9),
        ),
        # 100 % of the 100 x 50 view box, the 10 x 10 symbol fitted and centred (xMidYMid meet)
        (f"<defs>{SYMBOL}</defs>" + '<use href="#s"/>', (25, 0, 75, 50)),
        # no view box: nothing to scale
        (
            '<defs><symbol id="t"><rect width="10" height="10"/></symbol></defs>'
            '<use href="#t" x="30" y="10" width="20" height="20"/>',
            (30, 10, 40, 20),
        ),
    ],
    ids=[
        "not-drawn-alone",
        "in-defs",
        "top-level",
        "use-transform",
        "default-size",
        "no-view-box",
    ],
)
def test_symbols_are_drawn_through_use_as_viewports(tmp_path, body, bounds):
    g = read(tmp_path, svg(body, view="0 0 100 50"))
    np.testing.assert_allclose(g.bounds, bounds, atol=1e-9)


def _diagonal(w, h):
    return math.sqrt((w * w + h * h) / 2)  # SVG 1.1, 7.10: percentages of a radius


def _disc(cx, cy, r):
    return (cx - r, cy - r, cx + r, cy + r)


@pytest.mark.parametrize(
    ("root", "body", "bounds"),
    [
        # a circle's percentage radius is of the viewport's normalised diagonal, in both
        # directions (svgelements took it of the width along x and of the height along y,
        # so these circles were ellipses, 40 x 20 in the first)
        (
            'viewBox="0 0 200 100"',
            '<circle cx="100" cy="50" r="10%"/>',
            _disc(100, 50, 0.1 * _diagonal(200, 100)),
        ),
        (
            'width="200" height="100"',
            '<circle cx="100" cy="50" r="10%"/>',
            _disc(100, 50, 0.1 * _diagonal(200, 100)),
        ),
        (
            'width="2in" height="1in"',
            '<circle cx="96" cy="48" r="25%"/>',
            _disc(96, 48, 0.25 * _diagonal(192, 96)),
        ),
        (
            # a nested viewport of 100 x 50 showing a 40 x 10 view box: scale 2.5, centred
            # vertically (12.5 down); the percentage is of the inner view box
            'viewBox="0 0 200 100"',
            '<svg width="100" height="50" viewBox="0 0 40 10">'
            '<circle cx="50%" cy="50%" r="10%"/></svg>',
            _disc(50, 12.5 + 2.5 * 5, 2.5 * 0.1 * _diagonal(40, 10)),
        ),
        (
            # a nested viewport without a view box: a percentage of its own size, whose
            # width and height are percentages of the root's
            'viewBox="0 0 200 100"',
            '<svg width="50%" height="100%"><circle cx="50" cy="50" r="20%"/></svg>',
            _disc(50, 50, 0.2 * _diagonal(100, 100)),
        ),
        (
            'viewBox="0 0 200 100"',
            '<circle cx="100" cy="50" r="12"/>',
            _disc(100, 50, 12),
        ),
    ],
    ids=["view-box", "width-height", "inches", "nested-view-box", "nested-percent", "absolute"],
)
def test_percentage_radius_is_of_the_normalised_diagonal(tmp_path, root, body, bounds):
    g = read(tmp_path, f"<svg {NS} {root}>{body}</svg>", tolerance=1e-7)
    np.testing.assert_allclose(g.bounds, bounds, atol=1e-3)


def test_percentage_radius_matches_cairosvg_in_a_wide_viewport(tmp_path):
    pytest.importorskip("cairosvg")
    import cairosvg

    text = f'<svg {NS} width="200" height="100"><circle cx="100" cy="50" r="20%"/></svg>'
    png = cairosvg.svg2png(bytestring=text.encode(), output_width=800, output_height=400)
    with Image.open(io.BytesIO(png)) as im:
        painted = np.asarray(im.convert("RGBA"))[:, :, 3] >= 128
    g = read(tmp_path, text)
    assert painted.sum() / 16 == pytest.approx(g.area, rel=0.01)
    assert g.area == pytest.approx(math.pi * (0.2 * _diagonal(200, 100)) ** 2, rel=1e-3)


@pytest.mark.parametrize("root", ["", 'width="50%" height="100"', 'width="10em" height="5em"'])
def test_percentage_radius_of_an_unsized_viewport_is_an_error(tmp_path, root):
    path = write(tmp_path, f'<svg {NS} {root}><circle cx="5" cy="5" r="10%"/></svg>')
    with pytest.raises(ReadError, match=r"a\.svg: circle r='10%' is a percentage") as info:
        read_svg(path)
    assert "\n" not in str(info.value)


def test_without_a_view_box_user_units_are_kept(tmp_path):
    text = f'<svg {NS} width="5in" height="5in"><rect x="1" y="2" width="3" height="4"/></svg>'
    np.testing.assert_allclose(read(tmp_path, text).bounds, (1, 2, 4, 6), atol=1e-12)


def test_use_elements_are_drawn_with_their_offsets(tmp_path):
    body = (
        '<defs><rect id="r" width="2" height="2"/></defs>'
        '<use href="#r" x="10"/><use href="#r" x="20" y="5"/>'
    )
    g = read(tmp_path, svg(body))
    assert sorted(p.bounds for p in g.geoms) == [(10, 0, 12, 2), (20, 5, 22, 7)]


def test_overlapping_elements_merge_into_one_object(tmp_path):
    body = '<rect width="10" height="10"/><rect x="5" y="5" width="10" height="10" fill="white"/>'
    g = read(tmp_path, svg(body))
    assert g.geom_type == "Polygon" and g.area == pytest.approx(175)


# --- skipped elements -------------------------------------------------------------------------


def test_stroke_only_elements_are_skipped_with_one_warning(tmp_path):
    body = (
        '<rect width="10" height="10"/>'
        '<path id="outline" d="M20 20 H40 V40 Z" fill="none" stroke="black"/>'
        '<circle cx="70" cy="70" r="5" style="fill:none;stroke:red"/>'
        '<line x1="0" y1="0" x2="9" y2="9" stroke="black"/><text x="1" y="1">A</text>'
    )
    with pytest.warns(DroppedPartsWarning) as record:
        g = read(tmp_path, svg(body))
    assert g.area == pytest.approx(100)
    assert len(record) == 1
    message = str(record[0].message)
    assert "skipped 4 element(s)" in message and "<path id='outline'>" in message
    assert "\n" not in message


def test_hidden_and_transparent_elements_are_not_drawn(tmp_path):
    body = (
        '<g style="display:none"><rect width="4" height="3"/></g>'
        '<rect x="50" width="2" height="2" fill-opacity="0"/>'
        '<g visibility="hidden"><rect x="60" width="2" height="2"/></g>'
        '<rect x="70" width="2" height="2" opacity="0"/>'
        '<rect x="80" y="80" width="5" height="4"/>'
    )
    with pytest.warns(DroppedPartsWarning, match="skipped 3 element"):
        g = read(tmp_path, svg(body))
    assert g.bounds == (80, 80, 85, 84)


def test_a_file_with_only_strokes_is_empty(tmp_path):
    path = write(tmp_path, svg('<path d="M0 0 H9 V9 Z" fill="none" stroke="black"/>'))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DroppedPartsWarning)
        with pytest.raises(EmptyInputError, match="no filled shape"):
            read_inputs(path)


# --- bad input --------------------------------------------------------------------------------

LAUGHS = (
    '<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY a "lol">'
    + "".join(f'<!ENTITY {chr(98 + i)} "{("&" + chr(97 + i) + ";") * 10}">' for i in range(9))
    + f"]><svg {NS}><text>&j;</text></svg>"
)


def use_bomb(levels=12):
    groups = "".join(
        f'<g id="g{k + 1}">' + f'<use href="#g{k}"/>' * 10 + "</g>" for k in range(levels)
    )
    return svg(f'<defs><g id="g0"><rect width="1" height="1"/></g>{groups}</defs>'
               f'<use href="#g{levels}"/>')  # fmt: skip


BAD = {
    "malformed": (svg("<rect>"), ReadError, "malformed XML"),
    "truncated": (svg('<rect width="1" height="1"/>')[:-4], ReadError, "malformed XML"),
    "not-svg": (f'<?xml version="1.0"?><html {NS}/>', ReadError, "not an SVG document"),
    "html": (f"<html {NS}><body/></html>", ReadError, "not recognised"),
    "svg-in-another-namespace": ('<svg xmlns="urn:x"><rect/></svg>', ReadError, "not an SVG"),
    "billion-laughs": (LAUGHS, ReadError, "declares the XML entity"),
    "external-entity": (
        f'<!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]><svg {NS}>&x;</svg>',
        ReadError,
        "declares the XML entity 'x'",
    ),
    "external-dtd-entity": (
        f'<!DOCTYPE svg SYSTEM "http://example.invalid/a.dtd"><svg {NS}>&x;</svg>',
        ReadError,
        "undeclared entity",
    ),
    "use-bomb": (use_bomb(), ReadError, "expand it to more than"),
    "use-cycle": (
        svg(
            '<g id="a"><rect width="1" height="1"/><use href="#b"/></g>'
            '<g id="b"><use href="#a"/></g>'
        ),
        ReadError,
        "cycle",
    ),  # fmt: skip
    "deep": (svg("<g>" * 500 + "</g>" * 500), ReadError, "nested deeper"),
    "no-shape": (svg("<g/>"), EmptyInputError, "no filled shape"),
    "zero-area": (
        svg('<rect width="0" height="5"/><path d="M0 0 L5 5 Z"/><polygon points="1,1 2,2 3,3"/>'),
        EmptyInputError,
        "no filled shape",
    ),
    "huge-coordinates": (svg('<rect x="1e300" width="1e300" height="5"/>'), ReadError, "beyond"),
    "infinite": (svg('<rect x="1e400" width="1" height="5"/>'), ReadError, "NaN or infinite"),
    "overflowing-curve": (svg('<path d="M0 0 C1e308 0 -1e308 4 4 4 Z"/>'), ReadError, "beyond"),
    # Found by the fuzzer: svgelements' bounding box of this curve warned (RuntimeWarning).
    "infinite-control-point": (svg('<path d="M8 6 C12 1e400 12 6 12 10 Z"/>'), ReadError, "NaN"),
    "zero-viewport": (
        svg('<rect width="4" height="4"/>', extra='width="0" height="0"'),
        EmptyInputError,
        "no filled shape",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_svg_is_one_line_error_naming_the_file(tmp_path, name):
    text, error, words = BAD[name]
    path = write(tmp_path, text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DroppedPartsWarning)
        with pytest.raises(error, match=words) as info:
            read_inputs(path)
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message


def test_a_million_elements_are_refused_quickly(tmp_path):
    # Refused by the pre-pass at the cap, long before svgelements would parse them all.
    path = tmp_path / "many.svg"
    path.write_text(svg('<rect width="1" height="1"/>' * 10**6))
    with pytest.raises(ReadError, match="more than 50000 elements"):
        read_inputs(path)


def test_too_many_flattened_vertices_are_refused(tmp_path):
    path = write(tmp_path, svg('<circle cx="50" cy="50" r="30"/>'))
    with pytest.raises(ReadError, match="more than 100 vertices"):
        read_svg(path, max_vertices=100)


def test_extension_and_content_must_agree(tmp_path):
    png = tmp_path / "a.svg"
    Image.fromarray(np.eye(8, dtype=np.uint8) * 255).save(png, format="PNG")
    with pytest.raises(ReadError, match="content is PNG"):
        read_inputs(png)
    text = write(tmp_path, svg('<rect width="1" height="1"/>'), name="a.png")
    with pytest.raises(ReadError, match="content is SVG"):
        read_inputs(text)


def test_missing_svgelements_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "svgelements", None)  # import raises ImportError
    path = write(tmp_path, svg('<rect width="1" height="1"/>'))
    with pytest.raises(MissingDependencyError, match=r"medial-denoise\[svg\]") as info:
        read_inputs(path)
    assert "\n" not in str(info.value)


def test_svg_through_read_inputs(tmp_path):
    path = write(tmp_path, svg('<rect x="1" y="2" width="3" height="4"/>'), name="icon.svg")
    (shape,) = read_inputs(path)
    assert (shape.name, shape.kind, shape.reader, shape.format) == (
        "icon",
        "geometry",
        "svg",
        "svg",
    )
    assert shape.data.area == pytest.approx(12)


def test_reading_is_deterministic(tmp_path):
    d = circle_path(50, 50, 40, clockwise=True) + circle_path(45, 50, 20, clockwise=False)
    path = write(tmp_path, svg(f'<path d="{d}"/><ellipse cx="20" cy="80" rx="9" ry="4"/>'))
    assert shapely.to_wkb(read_svg(path)) == shapely.to_wkb(read_svg(path))


# --- round trip through a real renderer -------------------------------------------------------

ROUND_TRIP = {
    "glyph-evenodd": '<path fill-rule="evenodd" d="{o}{i}"/>',
    "glyph-nonzero": '<path d="{o}{j}"/>',
    "transformed": (
        '<g transform="translate(50 50) rotate(25)"><g transform="scale(1.5 0.8)">'
        '<rect x="-20" y="-15" width="40" height="30" rx="6"/>'
        '<circle cx="0" cy="0" r="8" fill="none" stroke="black"/></g></g>'
        '<ellipse cx="15" cy="85" rx="10" ry="6" transform="skewX(15)"/>'
    ),
    "star-and-dots": (
        '<polygon fill-rule="evenodd" points="50,5 78,90 5,35 95,35 22,90"/>'
        '<circle cx="8" cy="8" r="4"/><circle cx="92" cy="8" r="4"/>'
    ),
}


def rasterise_with_cairosvg(text, scale):
    import cairosvg

    png = cairosvg.svg2png(bytestring=text.encode(), output_width=100 * scale,
                           output_height=100 * scale)  # fmt: skip
    with Image.open(io.BytesIO(png)) as im:
        return np.asarray(im.convert("RGBA"))[:, :, 3] >= 128


@pytest.mark.parametrize("name", sorted(ROUND_TRIP))
def test_round_trip_against_cairosvg(tmp_path, name):
    pytest.importorskip("cairosvg")
    o = circle_path(50, 50, 40, clockwise=True)
    body = ROUND_TRIP[name].format(
        o=o,
        i=circle_path(50, 50, 22, clockwise=True),
        j=circle_path(50, 50, 22, clockwise=False),
    )
    text = svg(body)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DroppedPartsWarning)
        g = read(tmp_path, text)
    scale = 8  # pixels per user unit
    painted = rasterise_with_cairosvg(text, scale)
    centres = (np.arange(100 * scale) + 0.5) / scale
    x, y = np.meshgrid(centres, centres)  # y down, like the SVG and the image rows
    inside = shapely.contains_xy(g, x, y)
    iou = (painted & inside).sum() / (painted | inside).sum()
    assert iou > 0.99, iou
    assert painted.sum() / scale**2 == pytest.approx(g.area, rel=0.01)
