"""Draw a result as SVG: input outline, reconstructed outline and the axis by status.

The drawing has no legend; each element has an ``id``, a ``class`` and a ``<title>`` (shown as
a tooltip by browsers) saying what it is:

* ``reconstruction``: the reconstructed shape (:attr:`DenoiseResult.geometry`), filled light
  blue with a blue outline;
* ``input``: the input's boundary (the sampled loops, :attr:`DenoiseResult.loops`), grey;
* ``axis-pruned``, ``axis-kept``, ``axis-restored``: the axial segments whose child node has
  that status, light grey, black and red.

*Drawing coordinates.* Coordinates are written in a pixel view box ``0 0 W H`` whose longer
side is `size` (800 by default), the document's width and height in pixels, and stroke widths
are real widths in those units (1 to 2 px). So every renderer draws the same lines, whatever
the input's units: a view box of a few lon/lat degrees with ``vector-effect`` strokes, as
written before, came out as solid blobs in librsvg and cairosvg. The map from input
coordinates ``(x, y)`` to drawing coordinates ``(X, Y)`` is an affine map with no rotation,
given on the root element as ``data-affine="a b c d e f"`` (full precision)::

    X = a * x + b * y + c        x = (X - c) / a
    Y = d * x + e * y + f        y = (Y - f) / e        (b = d = 0)

Image inputs keep the image's orientation (``e > 0``): pixel ``(row, col)`` covers
``[col, col + 1] x [row, row + 1]`` times the scale ``a``. Geometry inputs are drawn ``y`` up
(``e = -a``), with a margin of 3 % of the longer side, unless ``y_down=True`` (SVG inputs,
whose user coordinates point down): then ``e = a``, as in the input drawing. Drawing
coordinates are written with three decimals (a thousandth of a drawing pixel).
"""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

__all__ = ["STATUS_COLORS", "axis_to_svg", "svg_affine", "write_svg"]

#: Colours of the axial segments by the status of their child node.
STATUS_COLORS = {"pruned": "#b0b0b0", "kept": "#000000", "restored": "#d62728"}
#: Stroke widths of the axial segments by status, in drawing pixels.
_AXIS_WIDTHS = {"pruned": 1.0, "kept": 1.5, "restored": 2.0}
_FMT = "%.3f"


def _ring_path(rings):
    parts = []
    for xy in rings:
        if len(xy) < 2:
            continue
        pts = " ".join(f"{_FMT % x},{_FMT % y}" for x, y in xy.tolist())
        parts.append(f"M{pts}Z")
    return "".join(parts)


def _segment_path(a, b):
    if not len(a):
        return ""
    arr = np.column_stack([a, b]).tolist()
    line = f"M{_FMT},{_FMT}L{_FMT},{_FMT}"
    return "".join(line % tuple(row) for row in arr)


def svg_affine(result, *, size=800, y_down=False):
    """Return the map from a result's coordinates to the drawing's, and the drawing's size.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    size : int, optional
        Length in drawing pixels of the drawing's longer side.
    y_down : bool, optional
        Draw a geometry with ``y`` pointing down (an SVG input's coordinates); masks are
        always drawn that way.

    Returns
    -------
    affine : tuple of 6 float
        ``(a, b, c, d, e, f)``: ``X = a x + b y + c``, ``Y = d x + e y + f`` (see the module
        docstring); written on the SVG's root as ``data-affine``.
    width, height : float
        The view box ``0 0 width height``.

    Examples
    --------
    >>> import numpy as np, medial_denoise as md
    >>> m = np.zeros((20, 40), dtype=bool); m[5:15, 5:35] = True
    >>> (a, b, c, d, e, f), w, h = svg_affine(md.denoise(m, threshold=0.01), size=800)
    >>> a, c, e, f, w, h   # pixel (0, 0) covers [0, 20] x [0, 20]
    (20.0, 10.0, 20.0, 10.0, 800.0, 400.0)
    """
    if result.mask is not None:
        h, w = result.mask.shape
        s = size / max(h, w)
        return (s, 0.0, 0.5 * s, 0.0, s, 0.5 * s), w * s, h * s
    pts = [np.asarray(r, dtype=float).reshape(-1, 2) for obj in result.loops for r in obj]
    pts.append(np.asarray(result.centers, dtype=float).reshape(-1, 2))
    xy = np.concatenate(pts)
    if not len(xy):
        xy = np.zeros((1, 2))
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    extent = float((hi - lo).max())
    pad = 0.03 * extent if extent > 0 else 1.0
    lo, hi = lo - pad, hi + pad
    s = size / float((hi - lo).max())
    size_xy = (hi[0] - lo[0]) * s, (hi[1] - lo[1]) * s
    if y_down:
        return (s, 0.0, -s * lo[0], 0.0, s, -s * lo[1]), *size_xy
    return (s, 0.0, -s * lo[0], 0.0, -s, s * hi[1]), *size_xy


def axis_to_svg(result, *, title=None, size=800, y_down=False):
    """Return an SVG document (a string) drawing a result.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    title : str, optional
        The document's ``<title>``; default ``"medial-denoise result"``.
    size : int, optional
        Width or height in pixels of the drawing's longer side, and of its view box.
    y_down : bool, optional
        Draw a geometry ``y`` down, as an SVG input is (:func:`svg_affine`).

    Returns
    -------
    str
        A standalone SVG 1.1 document, in drawing coordinates (:func:`svg_affine`).

    Examples
    --------
    A 60 x 40 pixel mask drawn 300 pixels wide, so 200 high:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> svg = axis_to_svg(md.denoise(mask), size=300)
    >>> svg.startswith("<?xml"), 'width="300.000" height="200.000"' in svg
    (True, True)
    """
    import shapely

    (a, _, c, _, e, f), width, height = svg_affine(result, size=size, y_down=y_down)
    a, c, e, f = float(a), float(c), float(e), float(f)

    def tr(xy):
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return np.column_stack([a * xy[:, 0] + c, e * xy[:, 1] + f])

    affine = " ".join(repr(v) for v in (a, 0.0, c, 0.0, e, f))
    head = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" '
        f'width="{width:.3f}" height="{height:.3f}" viewBox="0 0 {width:.3f} {height:.3f}" '
        f'data-affine="{affine}">\n'
        f"<!-- drawing coordinates X = {a!r} * x + {c!r}, Y = {e!r} * y + {f!r} "
        "of the input's (x, y); inverse x = (X - c) / a, y = (Y - f) / e "
        "with (a, b, c, d, e, f) = data-affine -->\n"
    )
    counts = {name: int((result.status_names == name).sum()) for name in STATUS_COLORS}
    body = [
        f"<title>{escape(title or 'medial-denoise result')}</title>",
        "<desc>"
        + escape(
            f"{result.n_objects} object(s), {len(result.radii)} axis nodes: "
            f"{counts['kept']} kept, {counts['restored']} restored, "
            f"{counts['pruned']} pruned. Grey: input outline; blue: reconstructed shape; "
            "black: kept axis; red: restored features; light grey: pruned axis."
        )
        + "</desc>",
    ]
    common = 'stroke-linejoin="round" stroke-linecap="round"'
    geom = result.geometry
    rec_rings = [shapely.get_coordinates(r) for r in shapely.get_rings(shapely.get_parts(geom))]
    loops = [ring for obj in result.loops for ring in obj]
    body.append(
        f'<path id="reconstruction" class="reconstruction" fill="#1f77b4" fill-opacity="0.18" '
        f'fill-rule="evenodd" stroke="#1f77b4" stroke-width="1.5" {common} '
        f'd="{_ring_path([tr(r) for r in rec_rings])}">'
        "<title>reconstructed shape</title></path>"
    )
    body.append(
        f'<path id="input" class="input" fill="none" stroke="#7f7f7f" stroke-width="1" '
        f'stroke-dasharray="4 3" {common} d="{_ring_path([tr(r) for r in loops])}">'
        "<title>input outline</title></path>"
    )
    seg = result.edges(kept_only=False)  # tree segments, then cycle edges
    child_status = result.status_names[seg[:, 0]] if len(seg) else np.array([], dtype=str)
    for name, colour in STATUS_COLORS.items():
        sel = seg[child_status == name]
        d = _segment_path(tr(result.centers[sel[:, 0]]), tr(result.centers[sel[:, 1]]))
        body.append(
            f'<path id="axis-{name}" class="axis {name}" fill="none" stroke="{colour}" '
            f'stroke-width="{_AXIS_WIDTHS[name]:g}" {common} d="{d}">'
            f"<title>{name} axis ({len(sel)} segments)</title></path>"
        )
    return head + "\n".join(body) + "\n</svg>\n"


def write_svg(result, path, *, title=None, size=800):
    """Write :func:`axis_to_svg` of a result to `path`, atomically.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    path : str or os.PathLike
        Destination.
    title : str, optional
        The document's ``<title>``.
    size : int, optional
        Width or height in pixels of the drawing's longer side.

    Returns
    -------
    pathlib.Path
        `path`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import medial_denoise as md
    >>> from medial_denoise.samples import load_sample
    >>> res = md.denoise(load_sample("holes"))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = write_svg(res, pathlib.Path(tmp) / "holes.svg", title="holes")
    ...     text = path.read_text()
    >>> path.name, "<title>holes</title>" in text, text.rstrip().endswith("</svg>")
    ('holes.svg', True, True)
    """
    from .._atomic import write_bytes_atomic

    return write_bytes_atomic(path, axis_to_svg(result, title=title, size=size).encode())
