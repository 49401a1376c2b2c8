"""Read the filled shapes of an SVG drawing as one polygonal geometry (via svgelements).

*What is read.* Every filled shape element: ``<path>``, ``<polygon>``, ``<polyline>`` and
open subpaths (closed by the fill, as SVG paints them), ``<rect>`` (rounded corners too),
``<circle>`` and ``<ellipse>``, including those that ``<use>`` brings in, with the transforms
of their groups and nested ``<svg>`` viewports applied (a ``<symbol>`` is drawn only through
a ``<use>``, as a viewport of the use's ``width`` and ``height`` onto its ``viewBox``; see
:func:`_normalized`). Each element's subpaths become closed rings and its ``fill-rule``
(``nonzero``, the default, or ``evenodd``) decides which parts are filled
(:func:`._fill_rule.fill_region`): holes come from the rule, so a glyph's counters are holes
under either rule when drawn as fonts draw them.

*One geometry.* The filled regions of all elements are merged (their union) into one
Polygon or MultiPolygon: the drawing's silhouette, what a user skeletonising a glyph, an icon
or a logo expects. Its connected parts are the objects that
:func:`medial_denoise.denoise` processes. Paint order and colour are not looked at: a white
shape painted over a black one adds to the silhouette, it does not cut a hole (draw holes
with the fill rule). Elements with ``fill="none"`` (or a fully transparent fill) are
stroke-only and skipped, and so are ``<text>``, ``<image>`` and ``<line>`` elements and
elements without area; one :class:`~medial_denoise.errors.DroppedPartsWarning` per file
counts them, with the hidden ones (``visibility="hidden"``). Strokes, clip paths, masks and
``display="none"`` elements are not drawn.

*Coordinates.* The output is in the SVG's *user coordinates*: the coordinates of the root
``<svg>`` element's ``viewBox`` when it has one (the root's mapping of the view box onto its
``width`` and ``height`` is not applied; nested ``<svg>`` viewports are), else the root's
user units. Like images, SVG is *y down*: ``y`` grows downwards on screen, and it is kept
that way (no flip), so the outputs overlay the drawing in its own coordinates.

*Flattening.* Curves (Bezier segments and elliptical arcs) are replaced by polylines whose
distance to the curve is at most ``tolerance`` times the diagonal of the bounding box of
all filled elements (default ``1e-4``: a thousandth of a percent of the drawing's size,
far below the default sampling spacing of the boundary), from the bound
``max |curve''| * h**2 / 8`` on the chord error of a step ``h``.

*Bad input.* Malformed XML, entity declarations (never expanded), more than
``max_elements`` elements (``<use>`` expanded), deep nesting, more than ``max_vertices``
flattened vertices, an element whose outlines cross more than
:data:`._fill_rule.MAX_CROSSINGS` times, NaN or infinite coordinates:
:class:`~medial_denoise.errors.ReadError`.
No filled area at all: :class:`~medial_denoise.errors.EmptyInputError`. svgelements is
imported here, lazily (``pip install 'medial-denoise[svg]'``).
"""

from __future__ import annotations

import io
import math
import pathlib
import warnings

import numpy as np

from ..boundary import MAX_COORDINATE
from ..errors import (
    DroppedPartsWarning,
    EmptyInputError,
    GeometryError,
    InputError,
    MissingDependencyError,
    ReadError,
)
from ._fill_rule import FILL_RULES, fill_region
from ._svg_scan import MAX_ELEMENTS, scan_svg

__all__ = ["DEFAULT_TOLERANCE", "MAX_VERTICES", "read_svg"]

#: Default flattening tolerance, relative to the diagonal of the filled elements' bounds.
DEFAULT_TOLERANCE = 1e-4
#: Default cap on the vertices of the flattened rings of a file.
MAX_VERTICES = 2_000_000


def _svgelements():
    try:
        import svgelements
    except ImportError as exc:
        raise MissingDependencyError(
            "reading SVG files needs svgelements: pip install 'medial-denoise[svg]'"
        ) from exc
    return svgelements


def read_svg(
    path, *, tolerance=DEFAULT_TOLERANCE, max_elements=MAX_ELEMENTS, max_vertices=MAX_VERTICES
):
    """Read the union of the filled shapes of an SVG file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    tolerance : float, optional
        Flattening tolerance of curves, relative to the diagonal of the bounding box of the
        filled elements (see the module docstring).
    max_elements : int, optional
        Refuse documents with more elements (``<use>`` references expanded).
    max_vertices : int, optional
        Refuse drawings whose flattened rings have more vertices.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        In the SVG's user coordinates, y down.

    Raises
    ------
    ReadError
        When the file is not a readable SVG or is refused (see the module docstring).
    EmptyInputError
        When no element fills any area.
    MissingDependencyError
        When svgelements is not installed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> p = pathlib.Path(tmp.name) / "frame.svg"
    >>> _ = p.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'
    ...     '<path fill-rule="evenodd" d="M1 1 H9 V9 H1 Z M3 3 H7 V7 H3 Z"/></svg>')
    >>> g = read_svg(p)
    >>> g.geom_type, g.area, len(g.interiors)
    ('Polygon', 48.0, 1)
    >>> tmp.cleanup()
    """
    if not (isinstance(tolerance, int | float) and 0 < tolerance < 1):
        raise InputError(f"tolerance must be a number in (0, 1), got {tolerance!r}")
    path = pathlib.Path(path)
    where = str(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ReadError(f"{where}: cannot read the file ({exc.strerror or exc})") from exc
    scan_svg(data, where=where, max_elements=max_elements)
    svgelements = _svgelements()
    shapes, skipped, to_user = _filled_shapes(svgelements, data, where)
    matrices = [_matrix(shape.transform, to_user) for shape in shapes]
    segments = [_segments(shape, where) for shape in shapes]
    tol = tolerance * _diagonal(svgelements, segments, matrices, where)
    budget = [max_vertices]
    regions = []
    for shape, m, segs in zip(shapes, matrices, segments, strict=True):
        # Flattened in the element's own coordinates (svgelements' transformed arcs are
        # wrong under skews), at the tolerance divided by the map's largest stretch.
        stretch = _stretch(m)
        rings = []
        if stretch > 0 and math.isfinite(stretch):
            local = _rings(svgelements, segs, tol / stretch, budget, where)
            rings = [_apply(m, ring, where) for ring in local]
        if budget[0] < 0:
            raise ReadError(
                f"{where}: the flattened shapes need more than {max_vertices} vertices; "
                f"the cap is {max_vertices}"
            )
        rule = str(shape.values.get("fill-rule", "nonzero")).strip().lower()
        try:
            region = fill_region(rings, rule if rule in FILL_RULES else "nonzero")
        except GeometryError as exc:
            raise ReadError(f"{where}: {_label(shape, 'filled')}: {exc}") from None
        if region.is_empty or region.area <= 0:
            skipped.append(_label(shape, "without area"))
        else:
            regions.append(region)
    _warn_skipped(where, skipped)
    if not regions:
        raise EmptyInputError(f"{where}: no filled shape with an area (nothing to denoise)")
    geom = _union(regions)
    from ..boundary import polygonal_parts

    if geom.geom_type not in ("Polygon", "MultiPolygon"):
        try:
            geom = polygonal_parts(geom, where=where)
        except GeometryError as exc:
            raise ReadError(str(exc)) from None
    if geom.is_empty or geom.area <= 0:
        raise EmptyInputError(f"{where}: the filled shapes have no area (nothing to denoise)")
    return geom


#: Elements whose ``x`` and ``y`` default to 0 (SVG 1.1, 5.6, 9.2, 5.1.2 and 5.7).
_POSITIONED = frozenset({"rect", "use", "svg", "image"})


def _local_name(tag):
    return tag.rpartition("}")[2]


_HREFS = ("href", "{http://www.w3.org/1999/xlink}href")
#: Attributes of a ``<use>`` that place its viewport instead of styling its content.
_USE_GEOMETRY = frozenset({"x", "y", "width", "height", "transform", "id", *_HREFS})


def _symbol_instances(root, ET):
    """Draw each ``<symbol>`` only through the ``<use>`` elements that reference it.

    svgelements draws a ``<symbol>`` where it stands and, through a ``<use>``, ignores its
    ``viewBox``. SVG draws it only through a ``<use>``, as a nested ``<svg>`` viewport of the
    use's ``width`` and ``height`` (default ``100%``) at its ``x``, ``y`` (SVG 1.1, 5.5). So
    every ``<symbol>`` is moved into a ``<defs>`` (its ids stay resolvable), and every
    ``<use>`` of one is replaced by a ``<g>`` (the use's transform and style) holding that
    ``<svg>`` with a copy of the symbol's content (ids left out).
    """
    import copy

    parents = {child: parent for parent in root.iter() for child in parent}
    symbols = [e for e in root.iter() if _local_name(e.tag) == "symbol"]
    by_id = {e.get("id"): e for e in symbols if e.get("id") is not None}
    ns = root.tag[: -len("svg")] if root.tag.endswith("}svg") else ""
    for use in [e for e in root.iter() if _local_name(e.tag) == "use"]:
        href = next((use.get(h) for h in _HREFS if use.get(h) is not None), "")
        symbol = by_id.get(href[1:]) if href.startswith("#") else None
        if symbol is None:
            continue
        group = ET.Element(
            ns + "g", {k: v for k, v in use.attrib.items() if k not in _USE_GEOMETRY}
        )
        moves = [use.get("transform", ""), f"translate({use.get('x', '0')} {use.get('y', '0')})"]
        group.set("transform", " ".join(m for m in moves if m))
        viewport = {"x": "0", "y": "0"}
        viewport["width"] = use.get("width", "100%")
        viewport["height"] = use.get("height", "100%")
        for key in ("viewBox", "preserveAspectRatio"):
            if symbol.get(key) is not None:
                viewport[key] = symbol.get(key)
        inner = ET.SubElement(group, ns + "svg", viewport)
        for child in symbol:
            clone = copy.deepcopy(child)
            for element in clone.iter():
                element.attrib.pop("id", None)
            inner.append(clone)
        parent = parents[use]
        parent[list(parent).index(use)] = group
    if symbols:
        defs = ET.SubElement(root, ns + "defs")
        for symbol in symbols:
            parents[symbol].remove(symbol)
            defs.append(symbol)


#: CSS pixels per unit of the absolute SVG length units.
_UNITS = {
    "": 1.0,
    "px": 1.0,
    "in": 96.0,
    "cm": 96 / 2.54,
    "mm": 9.6 / 2.54,
    "pt": 4 / 3,
    "pc": 16.0,
}


def _length(text, reference):
    """An SVG length in user units (a percentage of `reference`), or None if not absolute."""
    text = (text or "").strip()
    try:
        if text.endswith("%"):
            return None if reference is None else float(text[:-1]) / 100 * reference
        number = text.rstrip("abcdefghijklmnopqrstuvwxyz")
        return float(number) * _UNITS[text[len(number) :]]
    except (KeyError, ValueError):
        return None


def _viewport_size(svg, parent_size):
    """``(width, height)`` in user units inside the ``<svg>`` viewport `svg`, or None."""
    box = (svg.get("viewBox") or "").replace(",", " ").split()
    if len(box) == 4:
        try:
            return float(box[2]), float(box[3])
        except ValueError:
            return None
    pw, ph = parent_size if parent_size is not None else (None, None)
    w = _length(svg.get("width", "100%"), pw)
    h = _length(svg.get("height", "100%"), ph)
    return None if w is None or h is None else (w, h)


def _resolve_percent_radii(root, where):
    """Write each ``<circle>``'s percentage ``r`` out in user units; return how many.

    SVG takes a percentage radius of its nearest viewport's normalised diagonal,
    ``sqrt((w**2 + h**2) / 2)`` (SVG 1.1, 7.10); svgelements takes it of the width along x and
    of the height along y, which draws an ellipse. A circle whose viewport has no size that
    can be known (no ``viewBox``, and a width or height in ``%``, ``em`` or ``ex`` at the
    root) is an error, not a guess.
    """
    count = 0
    stack = [(root, None)]
    while stack:
        element, size = stack.pop()
        name = _local_name(element.tag)
        if name == "svg":
            size = _viewport_size(element, size)
        elif name == "circle" and element.get("r", "").strip().endswith("%"):
            r = element.get("r")
            if size is None:
                raise ReadError(
                    f"{where}: circle r={r!r} is a percentage of a viewport of unknown size; "
                    "give its <svg> a viewBox, or a width and height in absolute units"
                )
            value = _length(r, math.sqrt((size[0] ** 2 + size[1] ** 2) / 2))
            if value is None:
                raise ReadError(f"{where}: circle r={r!r} is not a length")
            element.set("r", repr(value))
            count += 1
        stack.extend((child, size) for child in element)
    return count


def _normalized(data, where):
    """`data` rewritten where svgelements would draw it otherwise than SVG does.

    Three rewrites, in :mod:`xml.etree.ElementTree`: ``<symbol>`` elements are drawn only
    through ``<use>``, as viewports (:func:`_symbol_instances`); a ``<circle>``'s percentage
    radius is written out in user units (:func:`_resolve_percent_radii`); and ``x="0"``,
    ``y="0"`` are written out where a ``<rect>``, ``<use>``, ``<svg>`` or ``<image>`` leaves
    them out, since svgelements passes an ``<svg>`` element's ``x`` and ``y`` on to its
    descendants (so such an element inside a nested viewport was placed at the viewport's
    ``x``, ``y``, scaled by its view box, instead of at its origin). Documents with none of
    these are returned as they are.
    """
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(data)  # scan_svg has refused entities and malformed XML
    except ET.ParseError:
        return data  # svgelements reports it
    symbols = any(_local_name(e.tag) == "symbol" for e in root.iter())
    if symbols:
        _symbol_instances(root, ET)
    svgs = [e for e in root.iter() if _local_name(e.tag) == "svg"]
    radii = _resolve_percent_radii(root, where)
    if not symbols and not radii and not any("x" in e.attrib or "y" in e.attrib for e in svgs):
        return data
    for element in root.iter():
        if element is not root and _local_name(element.tag) in _POSITIONED:
            element.attrib.setdefault("x", "0")
            element.attrib.setdefault("y", "0")
    return ET.tostring(root)


def _filled_shapes(svgelements, data, where):
    """The filled Shape elements (user coordinates pending) and labels of skipped elements."""
    data = _normalized(data, where)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # svgelements' own complaints about odd values
            doc = svgelements.SVG.parse(io.BytesIO(data), reify=False)
            elements = list(doc.elements())
    except RecursionError:
        raise ReadError(f"{where}: cannot parse the SVG (nested too deeply)") from None
    except Exception as exc:  # svgelements raises many types on malformed attribute values
        message = " ".join(str(exc).split())[:200]
        reason = f"{type(exc).__name__}: {message}"
        raise ReadError(f"{where}: cannot parse the SVG ({reason})") from exc
    to_user = _to_user(svgelements, doc)
    shapes, skipped = [], []
    for element in elements:
        if isinstance(element, svgelements.SimpleLine):
            skipped.append(_label(element, "a line"))
        elif isinstance(element, svgelements.Shape):
            hidden = str(element.values.get("visibility", "visible")).strip().lower()
            if hidden in ("hidden", "collapse"):
                skipped.append(_label(element, "hidden"))
            elif _is_filled(element):
                shapes.append(element)
            else:
                skipped.append(_label(element, "not filled"))
        elif isinstance(element, svgelements.Text | svgelements.Image):
            skipped.append(_label(element, "not a shape"))
    return shapes, skipped, to_user


def _to_user(svgelements, doc):
    """The 3 x 3 map from svgelements' viewport coordinates to the root's user coordinates."""
    if not isinstance(doc, svgelements.SVG) or doc.viewbox is None:
        return np.eye(3)
    try:
        transform = doc.viewbox_transform
    except ZeroDivisionError:
        return np.eye(3)
    if not transform:
        return np.eye(3)
    forward = _matrix(svgelements.Matrix(transform), np.eye(3))
    try:
        return np.linalg.inv(forward)
    except np.linalg.LinAlgError:  # a zero-sized viewport: svgelements drew nothing anyway
        return np.eye(3)


def _matrix(m, to_user):
    """``to_user @ M`` for an svgelements Matrix `m` (``x' = a x + c y + e``...)."""
    own = np.array([[m.a, m.c, m.e], [m.b, m.d, m.f], [0, 0, 1]], dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        return to_user @ own


def _apply(m, ring, where):
    with np.errstate(over="ignore", invalid="ignore"):
        out = ring @ m[:2, :2].T + m[:2, 2]
    if not np.isfinite(out).all():
        raise ReadError(f"{where}: NaN or infinite coordinates")
    return out


def _is_filled(shape):
    raw = str(shape.values.get("fill", "black")).strip().lower()
    if raw == "none":
        return False
    fill = shape.fill
    if fill is not None and fill.value is not None and fill.alpha == 0:
        return False
    try:
        opacity = float(shape.values.get("opacity", 1))
    except (TypeError, ValueError):
        opacity = 1.0
    return opacity != 0


def _label(element, why):
    tag = element.values.get("tag", type(element).__name__.lower())
    ident = element.values.get("id")
    return f"<{tag}{f' id={ident!r}' if ident else ''}> ({why})"


def _warn_skipped(where, skipped):
    if not skipped:
        return
    shown = ", ".join(skipped[:3]) + (f" and {len(skipped) - 3} more" if len(skipped) > 3 else "")
    warnings.warn(
        f"{where}: skipped {len(skipped)} element(s) that fill no area: {shown}",
        DroppedPartsWarning,
        stacklevel=3,
    )


def _segments(shape, where):
    try:
        with np.errstate(all="ignore"):
            return list(shape.segments(transformed=False))
    except (ValueError, ZeroDivisionError, OverflowError, TypeError) as exc:
        raise ReadError(f"{where}: cannot read a shape's geometry ({exc})") from None


def _control_points(svgelements, segs):
    """Points whose bounding box holds the segments (Bezier hulls; an arc's full ellipse)."""
    pts = []
    for seg in segs:
        if isinstance(seg, svgelements.Arc):
            r = max(abs(seg.rx), abs(seg.ry))
            c = seg.center
            pts += [(c.x - r, c.y - r), (c.x + r, c.y + r)]
        for name in ("start", "control", "control1", "control2", "end"):
            q = getattr(seg, name, None)
            if q is not None:
                pts.append((q.x, q.y))
    return pts


def _diagonal(svgelements, segments, matrices, where):
    """Diagonal of a box holding every filled shape (its control points, mapped)."""
    corners = []
    for segs, m in zip(segments, matrices, strict=True):
        local = np.array(_control_points(svgelements, segs), dtype=float).reshape(-1, 2)
        if len(local):
            with np.errstate(over="ignore", invalid="ignore"):
                lo, hi = local.min(axis=0), local.max(axis=0)
                box = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
                corners.append(box @ m[:2, :2].T + m[:2, 2])
    if not corners:
        raise EmptyInputError(f"{where}: no filled shape with an area (nothing to denoise)")
    corners = np.vstack(corners)
    if not np.isfinite(corners).all():
        raise ReadError(f"{where}: NaN or infinite coordinates")
    if np.abs(corners).max() > MAX_COORDINATE:
        raise ReadError(f"{where}: coordinates beyond {MAX_COORDINATE:.0e} (areas would overflow)")
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    diagonal = math.hypot(*(hi - lo))
    if diagonal == 0:
        raise EmptyInputError(f"{where}: the filled shapes have no area (nothing to denoise)")
    return diagonal


def _stretch(m):
    """Largest singular value of the 2 x 2 linear part of `m` (closed form)."""
    a, b, c, d = m[0, 0], m[0, 1], m[1, 0], m[1, 1]
    with np.errstate(over="ignore", invalid="ignore"):
        sq = a * a + b * b + c * c + d * d
        det = a * d - b * c
        return math.sqrt(max(0.0, (sq + math.sqrt(max(0.0, sq * sq - 4 * det * det))) / 2))


def _union(regions):
    """Union of the regions, merging only those that touch (a plain union is slow for many)."""
    import shapely
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    regions = np.asarray(regions, dtype=object)
    tree = shapely.STRtree(regions)
    i, j = tree.query(regions, predicate="intersects")
    n = len(regions)
    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    order = np.argsort(label, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(label[order]) != 0])
    parts = []
    for group in np.split(order, starts[1:]):
        merged = regions[group[0]] if len(group) == 1 else shapely.union_all(regions[group])
        parts.extend(shapely.get_parts(merged))
    parts = [p for p in parts if p.geom_type == "Polygon" and not p.is_empty]
    # Parts of different groups do not intersect: together they are a valid MultiPolygon.
    return shapely.MultiPolygon(parts) if len(parts) > 1 else parts[0]


def _steps(svgelements, seg, tol):
    """Number of chords for a curve segment, from the bound on its second derivative."""
    if isinstance(seg, svgelements.CubicBezier):
        p = np.array([seg.start, seg.control1, seg.control2, seg.end], dtype=float)
        bend = max(np.hypot(*(p[0] - 2 * p[1] + p[2])), np.hypot(*(p[1] - 2 * p[2] + p[3])))
        return math.sqrt(6 * bend / (8 * tol))
    if isinstance(seg, svgelements.QuadraticBezier):
        p = np.array([seg.start, seg.control, seg.end], dtype=float)
        return math.sqrt(2 * np.hypot(*(p[0] - 2 * p[1] + p[2])) / (8 * tol))
    # An elliptical arc, parametrised by angle: |curve''| <= max(rx, ry) per radian squared.
    return abs(float(seg.sweep)) * math.sqrt(max(abs(seg.rx), abs(seg.ry)) / (8 * tol))


def _rings(svgelements, segments, tol, budget, where):
    """The closed rings (arrays of points) of a path's subpaths, curves flattened."""
    rings, current = [], []  # current: the subpath's points, (x, y) tuples
    line_types = (svgelements.Line, svgelements.Close)
    for seg in segments:
        if isinstance(seg, svgelements.Move):
            if len(current) > 1:
                rings.append(current)
            current = [(seg.end.x, seg.end.y)]
            continue
        if not current and seg.start is not None:
            current = [(seg.start.x, seg.start.y)]
        if isinstance(seg, line_types):
            if seg.end is not None:
                current.append((seg.end.x, seg.end.y))
            if isinstance(seg, svgelements.Close):
                if len(current) > 1:
                    rings.append(current)
                current = []
            budget[0] -= 1
        else:
            with np.errstate(over="ignore", invalid="ignore"):
                steps = _steps(svgelements, seg, tol)
            if not math.isfinite(steps):
                raise ReadError(f"{where}: NaN or infinite coordinates in a curve")
            n = max(1, math.ceil(steps))
            budget[0] -= n
            if budget[0] < 0:
                return []
            with np.errstate(all="ignore"):  # overflow gives inf: refused with the ring
                pts = np.asarray(seg.npoint(np.arange(1, n + 1) / n), dtype=float)
            current.extend(map(tuple, pts.tolist()))
        if budget[0] < 0:
            return []
    if len(current) > 1:
        rings.append(current)
    out = []
    for points in rings:
        ring = np.array(points, dtype=float)
        if not np.isfinite(ring).all():
            raise ReadError(f"{where}: NaN or infinite coordinates")
        keep = np.r_[True, (np.diff(ring, axis=0) != 0).any(axis=1)]
        ring = ring[keep]
        if len(ring) > 1 and (ring[0] == ring[-1]).all():
            ring = ring[:-1]
        if len(ring) >= 3:
            out.append(ring)
    return out
