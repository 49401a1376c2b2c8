"""Plot results the way the paper shows them (matplotlib is imported lazily).

:func:`plot_axis` draws the axial segments of a result coloured by the status of their child
node, :func:`plot_shape` the reconstructed shape with the input boundary over it, and
:func:`plot_figure` the paper's four panels side by side: (1) the unpruned axis, (2) the
pruned axis, (3) the pruned axis with the restored features in a second colour, (4) the final
shape with the original boundary superimposed. Results of mask inputs are drawn as images are
(``y`` pointing down, pixel centres at integers); results of geometry inputs with ``y`` up.

References
----------
R. Tam and W. Heidrich, "Feature-Preserving Medial Axis Noise Removal", ECCV 2002,
LNCS 2351, pp. 672-686 (figures 6 to 9 use this layout).
"""

from __future__ import annotations

import io as _io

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


def _geometry_patch(geometry, **kwargs):
    """Return a PathPatch of a polygonal shapely geometry (holes cut out)."""
    import shapely
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path
    from shapely.geometry.polygon import orient

    verts, codes = [], []
    for poly in shapely.get_parts(geometry):
        for ring in shapely.get_rings(orient(poly, sign=1.0)):
            xy = shapely.get_coordinates(ring)
            if len(xy) < 3:
                continue
            verts.append(xy)
            c = np.full(len(xy), Path.LINETO, dtype=Path.code_type)
            c[0], c[-1] = Path.MOVETO, Path.CLOSEPOLY
            codes.append(c)
    if not verts:
        verts, codes = [np.zeros((1, 2))], [np.array([Path.MOVETO], dtype=Path.code_type)]
    return PathPatch(Path(np.concatenate(verts), np.concatenate(codes)), **kwargs)


def _loops_geometry(result):
    import shapely

    polys = []
    for obj in result.loops:
        if len(obj) and len(obj[0]) >= 3:
            holes = [h for h in obj[1:] if len(h) >= 3]
            polys.append(shapely.Polygon(obj[0], holes))
    return shapely.MultiPolygon(polys) if polys else shapely.MultiPolygon()


def _draw_region(ax, region, color, *, zorder=0):
    """Fill a mask (bool array) or a polygonal geometry in one flat colour."""
    from matplotlib.colors import to_rgba

    if isinstance(region, np.ndarray):
        rgba = np.zeros((*region.shape, 4))
        rgba[region.astype(bool)] = to_rgba(color)
        ax.imshow(rgba, interpolation="nearest", zorder=zorder)
    else:
        ax.add_patch(_geometry_patch(region, facecolor=color, edgecolor="none", zorder=zorder))


def _draw_boundary(ax, result, *, color=_BOUNDARY, linewidth=1.0, zorder=3):
    from matplotlib.collections import LineCollection

    rings = [np.vstack([r, r[:1]]) for obj in result.loops for r in obj if len(r) >= 2]
    ax.add_collection(
        LineCollection(rings, colors=color, linewidths=linewidth, zorder=zorder),
        autolim=False,
    )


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
    """
    from matplotlib.collections import LineCollection

    from .errors import InputError

    bad = [s for s in show if s not in _STATUSES]
    if bad:
        raise InputError(f"show must hold statuses out of {_STATUSES}, got {bad!r}")
    ax = _gca(ax)
    palette = {**STATUS_COLORS, **(colors or {})}
    if isinstance(background, str) and background == "input":
        background = _loops_geometry(result)
    if background is not None:
        _draw_region(ax, background, _REGION)
    seg = result.edges(kept_only=False)  # tree segments, then cycle edges
    names = result.status_names[seg[:, 0]] if len(seg) else np.array([], dtype=str)
    zorder = {"pruned": 1, "kept": 2, "restored": 2.5}
    for name in _STATUSES:
        if name not in show:
            continue
        sel = seg[names == name]
        lines = np.stack([result.centers[sel[:, 0]], result.centers[sel[:, 1]]], axis=1)
        ax.add_collection(
            LineCollection(
                lines,
                colors=palette[name],
                linewidths=linewidth,
                zorder=zorder[name],
                capstyle="round",
                label=f"{name} ({len(sel)})",
            ),  # fmt: skip
            autolim=False,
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
    """
    ax = _gca(ax)
    _draw_region(ax, result.mask if result.mask is not None else result.geometry, color)
    if boundary:
        _draw_boundary(ax, result, color=boundary_color)
    _frame(ax, result)
    return ax


def _threshold_text(result):
    opts = result.options
    if opts.threshold is not None:
        return f"t = {100 * opts.threshold:g}% of area"
    return f"t = {opts.threshold_area:g} units\N{SUPERSCRIPT TWO}"


def _draw_panels(fig, result, original, linewidth):
    axes = fig.subplots(1, 4)
    bg = original if original is not None else "input"
    if isinstance(bg, np.ndarray):
        bg = np.asarray(bg) != 0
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


def _new_figure(result, *, pyplot):
    pw, ph = _panel_size(result)
    size = (4 * pw, ph + 0.7)
    if pyplot:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=size, layout="constrained")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def plot_figure(result, *, original=None, path=None, dpi=150, linewidth=0.8):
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

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _new_figure(result, pyplot=path is None)
    _draw_panels(fig, result, original, linewidth)
    if path is not None:
        import pathlib

        from ._atomic import write_bytes_atomic

        path = pathlib.Path(path)
        fmt = path.suffix.lstrip(".").lower() or "png"
        write_bytes_atomic(path, figure_bytes(fig, format=fmt, dpi=dpi))
    return fig


def render_figure(result, *, original=None, format="png", dpi=150, linewidth=0.8):
    """Return the four-panel figure of :func:`plot_figure` as file content (Agg backend).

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

    Returns
    -------
    bytes
    """
    fig = _new_figure(result, pyplot=False)
    _draw_panels(fig, result, original, linewidth)
    return figure_bytes(fig, format=format, dpi=dpi)


def figure_bytes(fig, *, format="png", dpi=150):
    """Render a matplotlib figure to bytes in the given format (PNG by default).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    format : str, optional
    dpi : float, optional

    Returns
    -------
    bytes
    """
    buf = _io.BytesIO()
    fig.savefig(buf, format=format, dpi=dpi, bbox_inches="tight", pad_inches=0.08)
    return buf.getvalue()
