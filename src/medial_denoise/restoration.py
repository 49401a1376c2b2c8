"""Feature restoration: regrow pruned branches along the axial gradient (Tam & Heidrich, sec. 3.3).

Terms, on the tree of an :class:`~medial_denoise.axis.Axis` and a selection of kept nodes:

- an *end node* of the pruned axis is a kept node with no kept child; it is *restorable* when
  it had children before pruning;
- ``gmax`` of a kept node is the largest ``|g|`` over the segments of its root path, scaled
  by ``max(0, (90 - theta) / 90)`` at every branch node of the pruned axis on the way, where
  ``theta`` (degrees) is the angle between the path's incoming and outgoing directions;
- the *smoothest child* of a node is its child whose segment has the smallest ``|g|``.

The paper's rule (``restoration='segment'``): from each restorable end node, the chain of
smoothest children is restored while each segment has ``g >= 0`` or
``|g| <= gmax + tolerance``; the chain stops at the first segment that fails. ``gmax`` is not
updated along the chain. The default, ``restoration='average'``, tests each chain node on the
gradient averaged from the end node instead, ``(r_e - r_v) / |c_v - c_e|``, which single
segments' jitter does not reach, and stops where the circles grow again (a chain whose
circles grow is entering a bulge, not a tip). ``chains='all'`` regrows from every kept node
with a pruned child, not just from end nodes. The rules are stated in :mod:`._chains`.

Directions at branch nodes are measured over a *stretch* of the axis (``direction='stretch'``,
default): from the node to the first node along the path at least one local radius away
(at least two sample spacings), following the branch's heaviest child downwards. The paper's
reference, ``direction='segment'``, uses the single segments next to the node (skipping
zero-length ones).
"""

import numpy as np

from ._chains import best_child, restore_chains
from ._tree import path_max_scaled
from ._validate import check_axis, check_choice, check_selection
from .options import DIRECTIONS, GRADIENTS, DenoiseOptions
from .pruning import _object_thresholds

__all__ = ["restore_features", "end_node_gmax", "axial_gradients"]

_MAX_WALK = 4096


def _heaviest_child(axis, selection):
    """For each node, its selected child of largest subtree area (-1 if none)."""
    child = np.flatnonzero((axis.parents >= 0) & selection)
    return best_child(axis.parents, child, -axis.subtree_areas)


def _walk(axis, start, anchor, step, min_dist):
    """From `start`, follow `step` pointers until ``|x - x_anchor| >= min_dist`` (vectorised)."""
    cur = start.copy()
    c = axis.centers
    dist = np.hypot(*(c[cur] - c[anchor]).T)
    for _ in range(_MAX_WALK):
        nxt = step[cur]
        live = (dist < min_dist) & (nxt >= 0)
        if not live.any():
            break
        cur[live] = nxt[live]
        dist[live] = np.hypot(*(c[cur[live]] - c[anchor[live]]).T)
    return cur


def _branch_scales(axis, kept, direction):
    """Scale factor applied to gmax when the path passes from each node's parent to it."""
    n = axis.n_nodes
    scales = np.ones(n)
    nkids = axis.children_counts(kept)
    child = np.flatnonzero(kept & (axis.parents >= 0))
    p = axis.parents[child]
    at_branch = (nkids[p] >= 2) & (axis.parents[p] >= 0)
    child, p = child[at_branch], p[at_branch]
    if len(child) == 0:
        return scales
    spacing = axis.boundary.spacings[axis.objects[p]]
    if direction == "stretch":
        reach = np.maximum(axis.radii[p], 2.0 * spacing)
    else:
        reach = 1e-12 * axis.radii[p]  # the next node that is not at the same centre
    up = axis.parents.copy()
    back = _walk(axis, axis.parents[p], p, up, reach)
    fwd = _walk(axis, child, p, _heaviest_child(axis, kept), reach)
    vin = axis.centers[p] - axis.centers[back]
    vout = axis.centers[fwd] - axis.centers[p]
    norm = np.hypot(*vin.T) * np.hypot(*vout.T)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.where(norm > 0, (vin * vout).sum(1) / norm, 1.0)
    theta = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    scales[child] = np.maximum(0.0, (90.0 - theta) / 90.0)
    return scales


def axial_gradients(axis, *, gradient=DenoiseOptions.gradient):
    """Axial gradient of every node's incoming segment, per segment or over a stretch.

    With ``gradient='stretch'`` the gradient at a node is measured from the first ancestor at
    least two sample spacings away: ``(r_v - r_a) / |x_v - x_a|``, which averages out the
    jitter of single segments on pixel data. With ``'segment'`` it is the paper's
    single-segment gradient (:attr:`Axis.gradients`).

    Parameters
    ----------
    axis : Axis
    gradient : {'segment', 'stretch'}, optional
        Per segment (the paper's) or over a stretch of at least two sample spacings.

    Returns
    -------
    (N,) ndarray of float
        0 at roots.

    Examples
    --------
    ``'segment'`` gives the axis's own gradients; a rectangle's corner branches grow at up to
    about 0.7 (radius per unit length: 45 degree bisectors):

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> axis = md.build_axis(mask)
    >>> g = axial_gradients(axis)
    >>> g.shape, bool(np.array_equal(g, axis.gradients)), float(g[axis.roots[0]])
    ((137,), True, 0.0)
    >>> round(float(np.abs(axial_gradients(axis, gradient="stretch")).max()), 2)
    0.71
    """
    check_axis(axis)
    return _axial_gradients(axis, check_choice("gradient", gradient, GRADIENTS))


def _axial_gradients(axis, gradient):
    """Kernel of :func:`axial_gradients` for a checked `gradient`."""
    if gradient == "segment":
        return np.asarray(axis.gradients, dtype=np.float64)
    out = np.zeros(axis.n_nodes)
    v = np.flatnonzero(axis.parents >= 0)
    reach = 2.0 * axis.boundary.spacings[axis.objects[v]]
    a = _walk(axis, axis.parents[v], v, axis.parents, reach)
    d = np.hypot(*(axis.centers[v] - axis.centers[a]).T)
    dr = axis.radii[v] - axis.radii[a]
    nz = d > 1e-12 * axis.radii[v]  # relative: a shape 1e-12 wide has gradients too
    out[v[nz]] = dr[nz] / d[nz]
    return out


def end_node_gmax(
    axis, kept, *, direction=DenoiseOptions.direction, gradient=DenoiseOptions.gradient
):
    """``gmax`` of every kept node along its root path (see the module docstring).

    Parameters
    ----------
    axis : Axis
    kept : (N,) ndarray of bool
        The nodes kept by pruning (:func:`medial_denoise.prune`).
    direction : {'stretch', 'segment'}, optional
        As in :func:`restore_features`.
    gradient : {'segment', 'stretch'}, optional
        As in :func:`restore_features` (:func:`axial_gradients`).

    Returns
    -------
    (N,) ndarray of float
        ``gmax`` for kept nodes; 0 for others.

    Examples
    --------
    The largest gradient on each kept node's root path, 0 off the kept axis:

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> from medial_denoise.samples import load_sample
    >>> axis = md.build_axis(load_sample("pencil"))
    >>> kept = md.prune(axis, threshold=0.005)
    >>> gmax = end_node_gmax(axis, kept)
    >>> gmax.shape == (axis.n_nodes,), bool((gmax[~kept] == 0).all()), bool((gmax >= 0).all())
    (True, True, True)
    """
    check_axis(axis)
    kept = check_selection("kept", kept, axis.n_nodes)
    check_choice("direction", direction, DIRECTIONS)
    check_choice("gradient", gradient, GRADIENTS)
    return _gmax(axis, kept, direction, _axial_gradients(axis, gradient))


def _gmax(axis, kept, direction, g):
    """Kernel of :func:`end_node_gmax`: `g` holds the gradient of every node's segment."""
    scales = _branch_scales(axis, kept, direction)
    par = np.where(kept, axis.parents, -1)
    values = np.where(kept & (axis.parents >= 0), np.abs(g), 0.0)
    g = path_max_scaled(par, values, scales)
    return np.where(kept, g, 0.0)


def restore_features(
    axis,
    kept,
    *,
    direction=DenoiseOptions.direction,
    gradient=DenoiseOptions.gradient,
    tolerance=DenoiseOptions.tolerance,
    restoration=DenoiseOptions.restoration,
    chains=DenoiseOptions.chains,
    follow=DenoiseOptions.follow,
    min_gain=DenoiseOptions.min_gain,
    ligature=DenoiseOptions.ligature,
    max_slope=DenoiseOptions.max_slope,
    min_turn=DenoiseOptions.min_turn,
    min_spread=DenoiseOptions.min_spread,
    spread_at=DenoiseOptions.spread_at,
    limb_length=DenoiseOptions.limb_length,
    limb_ratio=DenoiseOptions.limb_ratio,
    threshold=None,
    threshold_area=None,
):
    """Select the pruned nodes that feature restoration brings back.

    Parameters
    ----------
    axis : Axis
        The unpruned axis.
    kept : (N,) array_like of bool
        Nodes that survived pruning (from :func:`medial_denoise.prune`).
    direction : {'stretch', 'segment'}, optional
        How branch angles are measured: over a stretch of about one local radius
        (default) or over single segments, as in the paper.
    gradient : {'segment', 'stretch'}, optional
        Gradients of single segments, as in the paper, or measured over about two sample
        spacings of axis (see :func:`axial_gradients`).
    tolerance : float, optional
        Slack added to ``gmax`` when testing a chain (default 0.15); 0 is the paper's
        rule. Single-segment gradients on pixel data jitter, so the exact rule often stops a
        few segments short of a sharp corner.
    restoration : {'average', 'segment', 'paper'}, optional
        The chain test (module docstring); ``'paper'`` is the paper's rule with its own
        direction and tolerance (see :class:`~medial_denoise.DenoiseOptions`).
    chains : {'ends', 'all', 'departure'}, optional
        Regrow from end nodes only (the paper) or from every kept node with a pruned child;
        ``'departure'`` (default) also tests each side chain's first stretch against
        ``gmax`` scaled by its departure angle (:class:`~medial_denoise.DenoiseOptions`).
    follow : {'smooth', 'heavy'}, optional
        Follow the smoothest child (default) or the heaviest.
    min_gain : float, optional
        Drop a restored chain whose circles reach at most this many sample spacings beyond
        its anchor's circle (it adds nothing to the shape); 0 (default) drops none.
    ligature : float, optional
        Reject chains whose first stretch shrinks at a slope above this (1: circles
        sliding along a flat boundary); None (default) rejects none.
    max_slope : float, optional
        Ceiling of ``gmax + tolerance`` in the chain test (the scale axis's test at scale
        ``1 / max_slope``, :mod:`._chains`); default 0.9; None: no ceiling.
    min_turn : float, optional
        Degrees: restore a chain only when the boundary turns by at least this much across
        the stretch its pruned subtree stands for (:mod:`._excursion`); 0 (default) tests
        nothing.
    min_spread : float, optional
        Degrees: restore a chain only when the spokes from its anchor's centre to the ends
        of the chord its subtree hangs from spread by at least this much
        (:func:`._excursion.chord_spreads`); default 50, 0 tests nothing.
    spread_at : {'links', 'head'}, optional
        Apply the `min_spread` test at every link of a chain (default: the chain stops
        before the first node whose chord spreads too little seen from its parent), or at
        its first link only (:class:`~medial_denoise.DenoiseOptions`).
    limb_length : float, optional
        Restore whole every pruned branch whose chain reaches farther beyond its anchor's
        circle than this times the square root of the object's threshold area (a limb:
        smaller than the threshold, longer than it is wide); default 1.0, None: none.
    limb_ratio : float, optional
        A limb must also reach farther beyond its anchor's circle than this times the
        anchor's radius (default 0.5; 0: no such floor).
    threshold, threshold_area : float or 'auto', optional
        The pruning threshold `kept` comes from, as given to :func:`~medial_denoise.prune`:
        the limb test is measured against it. When neither is given it is
        ``DEFAULT_THRESHOLD`` (0.5 %), the default of :func:`~medial_denoise.denoise`.

    Returns
    -------
    (N,) ndarray of bool
        True for restored nodes (all of them pruned nodes).

    References
    ----------
    .. [1] R. Tam and W. Heidrich, "Feature-Preserving Medial Axis Noise Removal", ECCV 2002,
       LNCS 2351, pp. 672-686.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise import build_axis, prune
    >>> mask = np.zeros((40, 80), dtype=bool)
    >>> mask[10:30, 10:70] = True
    >>> axis = build_axis(mask)
    >>> kept = prune(axis, threshold=0.05)
    >>> restored = restore_features(axis, kept, threshold=0.05)
    >>> bool((restored & kept).any())
    False
    """
    check_axis(axis)
    kept = check_selection("kept", kept, axis.n_nodes)
    opts = DenoiseOptions(
        direction=direction,
        gradient=gradient,
        tolerance=tolerance,
        restoration=restoration,
        chains=chains,
        follow=follow,
        min_gain=min_gain,
        ligature=ligature,
        max_slope=max_slope,
        min_turn=min_turn,
        min_spread=min_spread,
        spread_at=spread_at,
        limb_length=limb_length,
        limb_ratio=limb_ratio,
        threshold=threshold,
        threshold_area=threshold_area,
    )
    thresholds = None  # only the limb test needs them ('auto' has a cost)
    if opts.limb_length is not None:
        thresholds = _object_thresholds(axis, opts.threshold, opts.threshold_area)
    return _restore(axis, kept, opts, thresholds)


def _restore(axis, kept, options, thresholds):
    """Kernel of :func:`restore_features`: checked `options`, per-object threshold areas.

    `thresholds` is needed only when ``options.limb_length`` is set (else it may be None).
    """
    g = _axial_gradients(axis, options.gradient)
    gmax = _gmax(axis, kept, options.direction, g)
    limbs = None
    if options.limb_length is not None:
        limbs = options.limb_length * np.sqrt(np.asarray(thresholds, dtype=np.float64))
    return restore_chains(
        axis,
        kept,
        gmax,
        g,
        chain=options.follow,
        test=options.restoration,
        starts=options.chains,
        tolerance=options.tolerance,
        min_gain=options.min_gain,
        ligature=options.ligature,
        max_slope=options.max_slope,
        min_turn=options.min_turn,
        min_spread=options.min_spread,
        spread_at=options.spread_at,
        limbs=limbs,
        limb_ratio=options.limb_ratio,
    )
