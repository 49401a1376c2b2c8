"""Draw a result as SVG: input outline, reconstructed outline and the axis by status.

The drawing has no legend; each element has an ``id``, a ``class`` and a ``<title>`` (shown as
a tooltip by browsers) saying what it is:

* ``reconstruction``: the reconstructed shape (:attr:`DenoiseResult.geometry`), filled light
  blue with a blue outline;
* ``input``: the input's boundary (the sampled loops, :attr:`DenoiseResult.loops`), grey;
* ``axis-pruned``, ``axis-kept``, ``axis-restored``: the axial segments whose child node has
  that status, light grey, black and red.

Image inputs are drawn as the image is (``y`` down, the view box is the pixel grid);
geometry inputs with ``y`` up. Strokes keep their width when the drawing is scaled.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import escape

import numpy as np

__all__ = ["STATUS_COLORS", "axis_to_svg", "write_svg"]

#: Colours of the axial segments by the status of their child node.
STATUS_COLORS = {"pruned": "#b0b0b0", "kept": "#000000", "restored": "#d62728"}


def _fmt(decimals):
    return f"%.{decimals}f"


def _ring_path(rings, fmt):
    parts = []
    for ring in rings:
        xy = np.asarray(ring, dtype=float)
        if len(xy) < 2:
            continue
        pts = " ".join(f"{fmt % x},{fmt % y}" for x, y in xy.tolist())
        parts.append(f"M{pts}Z")
    return "".join(parts)


def _segment_path(a, b, fmt):
    if not len(a):
        return ""
    arr = np.column_stack([a, b]).tolist()
    line = f"M{fmt},{fmt}L{fmt},{fmt}"
    return "".join(line % tuple(row) for row in arr)


def axis_to_svg(result, *, title=None, size=800):
    """Return an SVG document (a string) drawing a result.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    title : str, optional
        The document's ``<title>``; default ``"medial-denoise result"``.
    size : int, optional
        Width or height in pixels of the drawing's longer side.

    Returns
    -------
    str
        A standalone SVG 1.1 document.
    """
    import shapely

    loops = [ring for obj in result.loops for ring in obj]
    flip = result.mask is None
    if result.mask is not None:
        h, w = result.mask.shape
        box = (-0.5, -0.5, w - 0.5, h - 0.5)
    else:
        pts = [np.asarray(r, dtype=float).reshape(-1, 2) for r in loops]
        pts.append(result.centers.reshape(-1, 2))
        xy = np.concatenate(pts) if pts else np.zeros((0, 2))
        if not len(xy):
            xy = np.zeros((1, 2))
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        pad = 0.03 * max(float((hi - lo).max()), 1e-12)
        box = (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad)
    extent = max(box[2] - box[0], box[3] - box[1])
    fmt = _fmt(max(0, 4 - math.floor(math.log10(extent))) if extent > 0 else 3)
    sign = -1.0 if flip else 1.0

    def tr(xy):
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return np.column_stack([xy[:, 0], sign * xy[:, 1]])

    vy = -box[3] if flip else box[1]
    vw, vh = box[2] - box[0], box[3] - box[1]
    scale = size / max(vw, vh) if max(vw, vh) > 0 else 1.0
    head = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" '
        f'width="{vw * scale:.0f}" height="{vh * scale:.0f}" '
        f'viewBox="{fmt % box[0]} {fmt % vy} {fmt % vw} {fmt % vh}">\n'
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
    common = 'stroke-linejoin="round" stroke-linecap="round" vector-effect="non-scaling-stroke"'
    geom = result.geometry
    rec_rings = [shapely.get_coordinates(r) for r in shapely.get_rings(shapely.get_parts(geom))]
    body.append(
        f'<path id="reconstruction" class="reconstruction" fill="#1f77b4" fill-opacity="0.18" '
        f'fill-rule="evenodd" stroke="#1f77b4" stroke-width="1.5" {common} '
        f'd="{_ring_path([tr(r) for r in rec_rings], fmt)}">'
        "<title>reconstructed shape</title></path>"
    )
    body.append(
        f'<path id="input" class="input" fill="none" stroke="#7f7f7f" stroke-width="1" '
        f'stroke-dasharray="4 3" {common} d="{_ring_path([tr(r) for r in loops], fmt)}">'
        "<title>input outline</title></path>"
    )
    seg = result.edges(kept_only=False)  # tree segments, then cycle edges
    child_status = result.status_names[seg[:, 0]] if len(seg) else np.array([], dtype=str)
    widths = {"pruned": 1.0, "kept": 1.5, "restored": 2.0}
    for name, colour in STATUS_COLORS.items():
        sel = seg[child_status == name]
        d = _segment_path(tr(result.centers[sel[:, 0]]), tr(result.centers[sel[:, 1]]), fmt)
        body.append(
            f'<path id="axis-{name}" class="axis {name}" fill="none" stroke="{colour}" '
            f'stroke-width="{widths[name]}" {common} d="{d}">'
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
    """
    from .._atomic import write_bytes_atomic

    return write_bytes_atomic(path, axis_to_svg(result, title=title, size=size).encode())
