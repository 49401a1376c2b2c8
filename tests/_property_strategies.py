"""Hypothesis strategies and helpers shared by the tests/test_properties_*.py files.

Shapes: small masks (several blobs, holes, one-pixel specks, the border touched) and
star-shaped polygons (sorted angles and radii, some with a hole, scaled and moved);
option values within the ranges :class:`~medial_denoise.DenoiseOptions` documents.
"""

import math
import warnings

import numpy as np
import shapely
from hypothesis import assume, settings
from hypothesis import strategies as st

import medial_denoise as md
from medial_denoise.options import (
    CHAINS,
    CONNECTIVITIES,
    DIRECTIONS,
    FOLLOWS,
    GRADIENTS,
    RESTORATIONS,
    SPREAD_AT,
)

# deadline=None: an example is a few denoise calls, whose time on a shared machine varies
# more than hypothesis' 200 ms default allows. database=None: nothing saved between runs.
PROPERTY = settings(max_examples=25, derandomize=True, deadline=None, database=None)


@st.composite
def masks(draw, max_side=48):
    """(H, W) bool masks with several blobs, holes, one-pixel specks and border contact."""
    h = draw(st.integers(4, max_side))
    w = draw(st.integers(4, max_side))
    yy, xx = np.mgrid[0:h, 0:w]
    m = np.zeros((h, w), dtype=bool)
    for _ in range(draw(st.integers(1, 4))):
        # Centres may lie on or off the edge, so blobs are cut by the border.
        cy = draw(st.floats(-2, h + 1, allow_nan=False))
        cx = draw(st.floats(-2, w + 1, allow_nan=False))
        ry = draw(st.floats(0.5, max(h / 2, 1)))
        rx = draw(st.floats(0.5, max(w / 2, 1)))
        if draw(st.booleans()):
            m |= ((yy - cy) / ry) ** 2 + ((xx - cx) / rx) ** 2 <= 1
        else:
            m |= (abs(yy - cy) <= ry) & (abs(xx - cx) <= rx)
    for _ in range(draw(st.integers(0, 3))):  # holes and notches
        r, c = draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))
        size = draw(st.integers(0, 4))
        m[max(r - size, 0) : r + size + 1, max(c - size, 0) : c + size + 1] = False
    for _ in range(draw(st.integers(0, 5))):  # one-pixel specks and pinholes
        m[draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))] ^= True
    if draw(st.booleans()):  # a strip along one side of the image
        side, width = draw(st.sampled_from("tblr")), draw(st.integers(1, 3))
        index = {"t": np.s_[:width], "b": np.s_[-width:]}
        if side in index:
            m[index[side], : draw(st.integers(1, w))] = True
        else:
            m[: draw(st.integers(1, h)), {"l": np.s_[:width], "r": np.s_[-width:]}[side]] = True
    assume(m.any())
    return m


def _star(draw, n_max, r_min, r_max):
    """(n, 2) vertices of a star-shaped ring about the origin, from sorted angles and radii."""
    n = draw(st.integers(3, n_max))
    # Angles from positive gaps: sorted, none two in (nearly) the same direction.
    gaps = np.array(draw(st.lists(st.floats(0.1, 1.0), min_size=n, max_size=n)))
    angles = 2 * np.pi * np.cumsum(gaps) / gaps.sum() + draw(st.floats(0, 2 * np.pi))
    radii = np.array(draw(st.lists(st.floats(r_min, r_max), min_size=n, max_size=n)))
    return np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


@st.composite
def polygons(draw, offset=None):
    """Star-shaped simple polygons, some with a star-shaped hole, scaled and moved.

    Moved by up to 1000 in x and y, or with `offset`, by up to `offset` times their scale.
    """
    poly = shapely.Polygon(_star(draw, 24, 0.4, 1.0))
    if draw(st.booleans()):
        hole = shapely.Polygon(_star(draw, 8, 0.05, 0.25))
        if poly.buffer(-0.02).contains(hole):
            poly = shapely.Polygon(poly.exterior.coords, [hole.exterior.coords])
    scale = 10 ** draw(st.floats(-1, 3))
    poly = shapely.affinity.scale(poly, scale, scale, origin=(0, 0))
    reach = 1e3 if offset is None else offset * scale
    dx, dy = draw(st.floats(-reach, reach)), draw(st.floats(-reach, reach))
    poly = shapely.affinity.translate(poly, dx, dy)
    assume(poly.is_valid)
    return poly


shapes = st.one_of(masks(), polygons())

none_or_positive = st.one_of(st.none(), st.floats(0.05, 3.0))


@st.composite
def options(draw, threshold=True):
    """Keyword options of md.denoise within the ranges DenoiseOptions documents."""
    opts = {
        # spacing, circle_tolerance and threshold_area are factors of the default spacing
        # (1 pixel; sqrt(area) / 100) and its square: see absolute().
        "spacing": draw(st.one_of(st.none(), st.floats(0.5, 2.0))),
        "restore": draw(st.booleans()),
        "connectivity": draw(st.sampled_from(CONNECTIVITIES)),
        "direction": draw(st.sampled_from(DIRECTIONS)),
        "gradient": draw(st.sampled_from(GRADIENTS)),
        "tolerance": draw(st.floats(0.0, 1.0)),
        "restoration": draw(st.sampled_from(RESTORATIONS)),
        "chains": draw(st.sampled_from(CHAINS)),
        "follow": draw(st.sampled_from(FOLLOWS)),
        "min_gain": draw(st.floats(0.0, 3.0)),
        "ligature": draw(none_or_positive),
        "max_slope": draw(none_or_positive),
        "min_turn": draw(st.floats(0.0, 180.0)),
        "min_spread": draw(st.floats(0.0, 180.0)),
        "spread_at": draw(st.sampled_from(SPREAD_AT)),
        "limb_length": draw(none_or_positive),
        "limb_ratio": draw(st.floats(0.0, 2.0)),
        # Up to 3 times the default (a tenth of the spacing); beyond about 0.47 a one-pixel
        # hole leaves the polygon (test_a_large_circle_tolerance_keeps_a_pinhole...).
        "circle_tolerance": draw(st.one_of(st.none(), st.floats(0.01, 0.3))),
        "remove_specks": draw(st.booleans()),
        "fill_holes": draw(st.booleans()),
    }
    if threshold:
        opts.update(draw(thresholds))
    return opts


thresholds = st.one_of(
    st.fixed_dictionaries({"threshold": st.floats(0.0, 0.3)}),
    st.fixed_dictionaries({"threshold": st.just("auto")}),
    st.fixed_dictionaries({"threshold_area": st.floats(0.0, 200.0)}),
)

RAW = {"remove_specks": False, "fill_holes": False}  # the stage functions take the raw shape


def denoise(shape, **kwargs):
    # Random polygons are valid by construction: a repair would be a finding, not noise.
    with warnings.catch_warnings():
        warnings.simplefilter("error", md.GeometryRepairWarning)
        return md.denoise(shape, **kwargs)


def absolute(shape, opts):
    """`opts` with the factors of `shape`'s length unit made lengths and areas.

    The unit is the default spacing: 1 pixel for a mask, ``sqrt(area) / 100`` for a
    polygon, so that a polygon at any scale gets options of the same effect.
    """
    unit = 1.0 if isinstance(shape, np.ndarray) else math.sqrt(shape.area) / 100
    out = dict(opts)
    for name, power in (("spacing", 1), ("circle_tolerance", 1), ("threshold_area", 2)):
        if out.get(name) is not None:
            out[name] = out[name] * unit**power
    return out


def stage_options(opts):
    """The options of `opts` that restore_features takes."""
    skip = {
        "spacing",
        "restore",
        "connectivity",
        "circle_tolerance",
        "remove_specks",
        "fill_holes",
    }
    return {k: v for k, v in opts.items() if k not in skip}
