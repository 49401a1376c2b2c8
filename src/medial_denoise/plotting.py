"""Plot results the way the paper shows them (matplotlib is imported lazily).

:func:`plot_axis` draws the axial segments of a result coloured by the status of their child
node, :func:`plot_shape` the reconstructed shape with the input boundary over it, and
:func:`plot_figure` the paper's four panels side by side: (1) the unpruned axis, (2) the
pruned axis, (3) the pruned axis with the restored features in a second colour, (4) the final
shape with the original boundary superimposed. Results of mask inputs are drawn as images are
(``y`` pointing down, pixel centres at integers); results of geometry inputs with ``y`` up.

Everything is drawn at display resolution, so that a figure costs about the same for a
256² mask and a 16384² one: a mask is cropped to the panel's view and, where it has more
pixels than twice the panel's, shown as the share of object pixels in square blocks (a mask
that fits is drawn pixel for pixel); the segments of each status and the boundary are each
one compound path, drawn in one call.

References
----------
R. Tam and W. Heidrich, "Feature-Preserving Medial Axis Noise Removal", ECCV 2002,
LNCS 2351, pp. 672-686 (figures 6 to 9 use this layout).
"""

from __future__ import annotations

import contextlib
import io as _io
import threading

import numpy as np

__all__ = [
    "STATUS_COLORS",
    "figure_bytes",
    "plot_axis",
    "plot_figure",
    "plot_shape",
    "render_figure",
]

#: Default colour of the axial segments by the status of their child node.
STATUS_COLORS = {"kept": "#000000", "restored": "#d62728", "pruned": "#b0b0b0"}
_STATUSES = ("pruned", "kept", "restored")
_REGION = "#d9d9d9"
_SHAPE = "#9ecae1"
_BOUNDARY = "#e6550d"


def _gca(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.gca()
    return ax


def _bounds(result):
    """Return ``(lo, hi)`` corners of the input loops and axis, with a 4 % margin."""
    pts = [np.asarray(r, dtype=float).reshape(-1, 2) for obj in result.loops for r in obj]
    pts.append(result.centers.reshape(-1, 2))
    xy = np.concatenate(pts)
    if not len(xy):
        return np.zeros(2), np.ones(2)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    pad = 0.04 * max(float((hi - lo).max()), 1e-12)
    if result.mask is not None:
        pad = max(pad, 2.0)
    return lo - pad, hi + pad


def _frame(ax, result):
    """Set equal aspect and limits around the shape; image results get y pointing down."""
    ax.set_aspect("equal")
    lo, hi = _bounds(result)
    ax.set_xlim(lo[0], hi[0])
    if result.mask is not None:
        ax.set_ylim(hi[1], lo[1])
    else:
        ax.set_ylim(lo[1], hi[1])


def _rings_path(rings):
    """Return one matplotlib Path of closed rings (each a ``(M, 2)`` array, M >= 2).

    One compound path is drawn in one call, where a collection of N lines costs a Python
    object and a draw call per line: the figure of an input with a million boundary samples
    stays within a second or two.
    """
    from matplotlib.path import Path

    rings = [np.asarray(r, dtype=float).reshape(-1, 2) for r in rings]
    rings = [r for r in rings if len(r) >= 2]
    if not rings:
        return Path(np.zeros((0, 2)))
    lengths = np.array([len(r) + 1 for r in rings])
    ends = np.cumsum(lengths)
    verts = np.empty((int(ends[-1]), 2))
    codes = np.full(len(verts), Path.LINETO, dtype=Path.code_type)
    codes[ends - lengths] = Path.MOVETO
    codes[ends - 1] = Path.CLOSEPOLY
    closed = np.ones(len(verts), dtype=bool)
    closed[ends - 1] = False
    verts[closed] = np.concatenate(rings)
    verts[ends - 1] = verts[ends - lengths]
    return Path(verts, codes)


def _segments_path(a, b):
    """Return one matplotlib Path of the segments from ``a[i]`` to ``b[i]`` (``(E, 2)`` each)."""
    from matplotlib.path import Path

    verts = np.empty((2 * len(a), 2))
    verts[0::2], verts[1::2] = a, b
    codes = np.tile(np.array([Path.MOVETO, Path.LINETO], dtype=Path.code_type), len(a))
    return Path(verts, codes)


def _add_path(ax, path, **kwargs):
    """Add a PathPatch without letting it change the data limits (set by :func:`_frame`).

    ``Axes.add_patch`` walks the path segment by segment in Python to update the limits.
    """
    from matplotlib.patches import PathPatch

    patch = PathPatch(path, **kwargs)
    ax.add_artist(patch)
    return patch


def _geometry_path(geometry):
    """Return the Path of a polygonal shapely geometry: shells counter-clockwise, holes cut out."""
    import shapely
    from shapely.geometry.polygon import orient

    rings = [
        shapely.get_coordinates(ring)[:-1]
        for poly in shapely.get_parts(geometry)
        for ring in shapely.get_rings(orient(poly, sign=1.0))
    ]
    return _rings_path([r for r in rings if len(r) >= 2])


def _loops_geometry(result):
    import shapely

    polys = []
    for obj in result.loops:
        if len(obj) and len(obj[0]) >= 3:
            holes = [h for h in obj[1:] if len(h) >= 3]
            polys.append(shapely.Polygon(obj[0], holes))
    return shapely.MultiPolygon(polys) if polys else shapely.MultiPolygon()


#: Image pixels drawn per display pixel of an Axes: masks larger than the view at this
#: resolution are block-averaged (:func:`_coverage`) before they are drawn.
_OVERSAMPLE = 2


def _display_side(ax):
    """Return the longer side, in image pixels worth drawing, of Axes `ax` at its figure's dpi.

    That is :data:`_OVERSAMPLE` times the Axes' longer side in display pixels (at least 64).
    """
    fig = ax.get_figure()
    w, h = fig.get_size_inches() * fig.dpi
    pos = ax.get_position()
    return max(64, int(np.ceil(_OVERSAMPLE * max(pos.width * w, pos.height * h))))


def _coverage(mask, k, *, band=64):
    """Return the share of True pixels in each `k` x `k` block of a mask.

    Parameters
    ----------
    mask : (H, W) ndarray of bool
        Any strides (a cropped view is not copied).
    k : int
        Block side, at least 1. The last row and column of blocks may stick out of the mask;
        the pixels outside count as False.
    band : int, optional
        Block rows summed at once, which bounds the temporaries to ``band * k * W`` counts.

    Returns
    -------
    (ceil(H / k), ceil(W / k)) ndarray of float32
        Values in [0, 1].
    """
    height, width = mask.shape
    h, w = -(-height // k), -(-width // k)
    out = np.empty((h, w), dtype=np.float32)
    m8 = mask.view(np.uint8)
    wk = (width // k) * k
    for i in range(0, h, band):
        sub = m8[i * k : min(height, (i + band) * k)]
        full = (len(sub) // k) * k
        rows = np.empty((-(-len(sub) // k), width), dtype=np.uint16)
        rows[: full // k] = sub[:full].reshape(-1, k, width).sum(axis=1, dtype=np.uint16)
        if full < len(sub):
            rows[-1] = sub[full:].sum(axis=0, dtype=np.uint16)
        blocks = np.empty((len(rows), w), dtype=np.uint32)
        blocks[:, : wk // k] = rows[:, :wk].reshape(len(rows), -1, k).sum(axis=2, dtype=np.uint32)
        if wk < width:
            blocks[:, -1] = rows[:, wk:].sum(axis=1, dtype=np.uint32)
        out[i : i + len(rows)] = blocks / np.float32(k * k)
    return out


def _draw_mask(ax, mask, color, *, view=None, zorder=0):
    """Draw the True pixels of a mask in one flat colour, at the Axes' display resolution.

    The mask is cropped to `view` (``(lo, hi)`` corners in ``(x, y)`` = ``(col, row)``
    units) and, when the crop has more pixels than :func:`_display_side` worth drawing,
    reduced to the share of True pixels in square blocks, drawn as the colour's opacity. So a
    figure costs about the same whatever the size of the mask; a mask that already fits is
    drawn pixel for pixel, as it is.
    """
    from matplotlib.colors import to_rgba

    mask = mask if mask.dtype == bool else mask != 0
    height, width = mask.shape
    r0, c0, r1, c1 = 0, 0, height, width
    if view is not None:
        (x0, y0), (x1, y1) = view
        c0, c1 = max(0, int(np.floor(x0 + 0.5))), min(width, int(np.ceil(x1 + 0.5)))
        r0, r1 = max(0, int(np.floor(y0 + 0.5))), min(height, int(np.ceil(y1 + 0.5)))
        if c1 <= c0 or r1 <= r0:
            return
    crop = mask[r0:r1, c0:c1]
    k = max(1, -(-max(crop.shape) // _display_side(ax)))
    alpha = crop if k == 1 else _coverage(crop, k)
    rgba = np.zeros((*alpha.shape, 4), dtype=np.uint8)
    rgba[..., :3] = np.round(np.asarray(to_rgba(color)[:3]) * 255)
    rgba[..., 3] = np.round(alpha * (255 * to_rgba(color)[3]))
    h, w = alpha.shape
    extent = (c0 - 0.5, c0 + w * k - 0.5, r0 + h * k - 0.5, r0 - 0.5)
    ax.imshow(rgba, interpolation="nearest", extent=extent, zorder=zorder)


def _draw_region(ax, region, color, *, view=None, zorder=0):
    """Fill a mask (bool array) or a polygonal geometry in one flat colour."""
    if isinstance(region, np.ndarray):
        _draw_mask(ax, region, color, view=view, zorder=zorder)
    else:
        _add_path(ax, _geometry_path(region), facecolor=color, edgecolor="none", zorder=zorder,
                  gid="region")  # fmt: skip


def _draw_boundary(ax, result, *, color=_BOUNDARY, linewidth=1.0, zorder=3):
    rings = [r for obj in result.loops for r in obj]
    _add_path(ax, _rings_path(rings), facecolor="none", edgecolor=color, linewidth=linewidth,
              joinstyle="round", zorder=zorder, gid="boundary")  # fmt: skip


def plot_axis(
    result,
    *,
    ax=None,
    show=("kept", "restored", "pruned"),
    colors=None,
    linewidth=1.0,
    background=None,
):
    """Draw the axial segments of a result, coloured by the status of their child node.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    ax : matplotlib.axes.Axes, optional
        Where to draw; default the current Axes of pyplot.
    show : sequence of {'kept', 'restored', 'pruned'}, optional
        Which statuses to draw.
    colors : dict, optional
        Colour by status, overriding :data:`STATUS_COLORS`.
    linewidth : float, optional
        Line width in points.
    background : {(H, W) ndarray of bool, shapely geometry, 'input', None}, optional
        A region filled light grey under the axis: a mask, a geometry, or ``'input'`` for
        the input as sampled (:attr:`DenoiseResult.loops`).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    One compound path per status, labelled with its number of nodes:

    >>> import medial_denoise as md
    >>> from matplotlib.figure import Figure
    >>> from medial_denoise.samples import load_sample
    >>> res = md.denoise(load_sample("noisy-rectangle"))
    >>> res
    DenoiseResult(objects=1, nodes=596, kept=88, restored=55, pruned=453)
    >>> ax = Figure().add_subplot()
    >>> plot_axis(res, ax=ax, background="input") is ax
    True
    >>> [patch.get_label() for patch in ax.patches[-3:]], bool(ax.yaxis_inverted())
    (['pruned (453 nodes)', 'kept (88 nodes)', 'restored (55 nodes)'], True)
    """
    from .errors import InputError

    bad = [s for s in show if s not in _STATUSES]
    if bad:
        raise InputError(f"show must hold statuses out of {_STATUSES}, got {bad!r}")
    ax = _gca(ax)
    palette = {**STATUS_COLORS, **(colors or {})}
    if isinstance(background, str) and background == "input":
        background = _loops_geometry(result)
    if background is not None:
        _draw_region(ax, background, _REGION, view=_bounds(result))
    seg = result.edges(kept_only=False)  # tree segments, then cycle edges
    names = result.status_names[seg[:, 0]] if len(seg) else np.array([], dtype=str)
    zorder = {"pruned": 1, "kept": 2, "restored": 2.5}
    for name in _STATUSES:
        if name not in show:
            continue
        sel = seg[names == name]
        _add_path(
            ax,
            _segments_path(result.centers[sel[:, 0]], result.centers[sel[:, 1]]),
            facecolor="none",
            edgecolor=palette[name],
            linewidth=linewidth,
            zorder=zorder[name],
            capstyle="round",
            joinstyle="round",
            label=f"{name} ({int(np.count_nonzero(result.status_names == name))} nodes)",
            gid=f"axis-{name}",
        )
    _frame(ax, result)
    return ax


def plot_shape(result, *, ax=None, boundary=True, color=_SHAPE, boundary_color=_BOUNDARY):
    """Draw the reconstructed shape, with the input boundary over it.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    ax : matplotlib.axes.Axes, optional
        Where to draw; default the current Axes of pyplot.
    boundary : bool, optional
        Draw the input boundary (:attr:`DenoiseResult.loops`).
    color, boundary_color : color, optional
        Fill of the shape and colour of the boundary.

    Returns
    -------
    matplotlib.axes.Axes
        The shape is ``result.mask`` for a mask input, else ``result.geometry``.

    Examples
    --------
    A mask result is drawn as an image, its input boundary as one path over it:

    >>> import medial_denoise as md
    >>> from matplotlib.figure import Figure
    >>> from medial_denoise.samples import load_sample
    >>> ax = plot_shape(md.denoise(load_sample("leaf")), ax=Figure().add_subplot())
    >>> len(ax.images), len(ax.patches), bool(ax.yaxis_inverted())
    (1, 1, True)
    """
    ax = _gca(ax)
    region = result.mask if result.mask is not None else result.geometry
    _draw_region(ax, region, color, view=_bounds(result))
    if boundary:
        _draw_boundary(ax, result, color=boundary_color)
    _frame(ax, result)
    return ax


def _threshold_text(result):
    opts = result.options
    if opts.threshold == "auto":
        return "t = auto (per object)"
    if opts.threshold is not None:
        return f"t = {100 * opts.threshold:g}% of area"
    return f"t = {opts.threshold_area:g} units\N{SUPERSCRIPT TWO}"


def _draw_panels(fig, result, original, linewidth, y_down=False):
    axes = fig.subplots(1, 4)
    bg = original if original is not None else "input"
    if isinstance(bg, np.ndarray) and bg.dtype != bool:
        bg = bg != 0
    n = np.bincount(result.status, minlength=3)
    black = {s: STATUS_COLORS["kept"] for s in _STATUSES}
    plot_axis(result, ax=axes[0], show=_STATUSES, colors=black, linewidth=linewidth,
              background=bg)  # fmt: skip
    axes[0].set_title(f"(1) unpruned axis\n{len(result.radii)} nodes")
    plot_axis(result, ax=axes[1], show=("kept",), linewidth=linewidth, background=bg)
    axes[1].set_title(f"(2) pruned axis\n{_threshold_text(result)}, {n[1]} kept")
    plot_axis(result, ax=axes[2], show=("kept", "restored"), linewidth=linewidth,
              background=bg)  # fmt: skip
    restored = f"{n[2]} restored (red)" if result.options.restore else "restoration off"
    axes[2].set_title(f"(3) restored features\n{restored}")
    plot_shape(result, ax=axes[3])
    axes[3].set_title("(4) final shape\noriginal boundary in orange")
    for ax in axes:
        if y_down and result.mask is None:  # an SVG input: y points down, as drawn
            ax.invert_yaxis()
        ax.set_xticks([])
        ax.set_yticks([])
        for spine in ax.spines.values():
            spine.set_color("#cccccc")
    return axes


def _panel_size(result):
    lo, hi = _bounds(result)
    w, h = hi - lo
    aspect = float(h) / float(w) if w > 0 else 1.0
    return 3.6, float(np.clip(3.6 * aspect, 1.0, 6.0))


def _new_figure(result, *, pyplot, dpi):
    pw, ph = _panel_size(result)
    size = (4 * pw, ph + 0.7)
    if pyplot:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=size, layout="constrained")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained", dpi=dpi)  # the dpi it is saved at
    FigureCanvasAgg(fig)
    return fig


def plot_figure(result, *, original=None, path=None, dpi=150, linewidth=0.8, y_down=False):
    """Draw the paper's four panels side by side; optionally save them.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    original : (H, W) ndarray of bool or shapely geometry, optional
        The input shape, filled light grey under the axes of panels 1 to 3; default the input
        as sampled (:attr:`DenoiseResult.loops`).
    path : str or os.PathLike, optional
        Where to save the figure (PNG, or any format matplotlib infers from the suffix),
        written atomically. When given, the figure is drawn with the Agg backend outside
        pyplot's state (nothing is shown, nothing is left open); when None, it is made with
        ``pyplot.figure`` for interactive use.
    dpi : float, optional
        Resolution of the saved file.
    linewidth : float, optional
        Line width of the axes, in points.
    y_down : bool, optional
        Draw a geometry with ``y`` pointing down (an SVG input's coordinates), as masks are.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    Saved to a file, the figure is drawn outside pyplot (nothing is left open):

    >>> import pathlib, tempfile
    >>> import medial_denoise as md
    >>> from medial_denoise.samples import load_sample
    >>> res = md.denoise(load_sample("noisy-rectangle"))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     fig = plot_figure(res, path=pathlib.Path(tmp) / "figure.png", dpi=50)
    ...     saved = (pathlib.Path(tmp) / "figure.png").read_bytes()
    >>> len(fig.axes), saved[1:4]
    (4, b'PNG')
    >>> print(fig.axes[1].get_title())
    (2) pruned axis
    t = 0.5% of area, 88 kept
    """
    fig = _new_figure(result, pyplot=path is None, dpi=dpi)
    _draw_panels(fig, result, original, linewidth, y_down)
    if path is not None:
        import pathlib

        from ._atomic import write_bytes_atomic

        path = pathlib.Path(path)
        fmt = path.suffix.lstrip(".").lower() or "png"
        write_bytes_atomic(path, figure_bytes(fig, format=fmt, dpi=dpi))
    return fig


def render_figure(result, *, original=None, format="png", dpi=150, linewidth=0.8, y_down=False):
    """Return the four-panel figure of :func:`plot_figure` as file content (Agg backend).

    It is drawn in matplotlib's default style, whatever the ``matplotlibrc`` or ``rcParams``
    in effect, so that a result gives the same bytes in every session (``STEM.figure.png``);
    :func:`plot_figure` draws in the style in effect.

    Parameters
    ----------
    result : DenoiseResult
        The result of :func:`medial_denoise.denoise`.
    original : (H, W) ndarray of bool or shapely geometry, optional
        As in :func:`plot_figure`.
    format : str, optional
        Any format matplotlib writes; default PNG.
    dpi : float, optional
        Resolution.
    linewidth : float, optional
        Line width of the axes, in points.
    y_down : bool, optional
        Draw a geometry with ``y`` pointing down (an SVG input's coordinates), as masks are.

    Returns
    -------
    bytes

    Examples
    --------
    The four panels side by side, in a figure more than four times as wide as it is high:

    >>> import io
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> from PIL import Image
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> data = render_figure(md.denoise(mask), dpi=50)
    >>> image = Image.open(io.BytesIO(data))
    >>> image.format, image.size[0] > 4 * image.size[1]
    ('PNG', True)
    >>> render_figure(md.denoise(mask), format="svg", dpi=50).startswith(b"<?xml")
    True
    """
    with _default_style():
        fig = _new_figure(result, pyplot=False, dpi=dpi)
        _draw_panels(fig, result, original, linewidth, y_down)
        return figure_bytes(fig, format=format, dpi=dpi)


# matplotlib's settings (rcParams) are process-wide: one figure is rendered at a time, so that
# a thread's style change cannot reach another's figure midway.
_STYLE_LOCK = threading.Lock()


@contextlib.contextmanager
def _default_style():
    """Draw in matplotlib's own defaults, whatever matplotlibrc or rcParams say.

    A user's ``matplotlibrc`` (``MATPLOTLIBRC``, ``MPLCONFIGDIR``) or ``rcParams`` set in the
    session changed the bytes of ``STEM.figure.png``: fonts, line widths, colours.
    """
    import matplotlib.style

    with _STYLE_LOCK, matplotlib.style.context("default"):
        yield


def figure_bytes(fig, *, format="png", dpi=150):
    """Render a matplotlib figure to bytes in the given format (PNG by default).

    The figure is cropped to what is drawn on it, plus 0.08 inch on each side.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    format : str, optional
        Any format matplotlib writes (``'png'``, ``'svg'``, ``'pdf'``...).
    dpi : float, optional
        Resolution, in dots per inch.

    Returns
    -------
    bytes

    Examples
    --------
    An empty 2 x 1 inch figure at 100 dpi: 200 x 100 pixels and the 8-pixel margins.

    >>> import io
    >>> from matplotlib.figure import Figure
    >>> from PIL import Image
    >>> data = figure_bytes(Figure(figsize=(2, 1)), dpi=100)
    >>> data[1:4], Image.open(io.BytesIO(data)).size
    (b'PNG', (216, 116))
    """
    buf = _io.BytesIO()
    fig.savefig(buf, format=format, dpi=dpi, bbox_inches="tight", pad_inches=0.08)
    return buf.getvalue()
