"""Restoration variants beyond the paper's single greedy chain (see :mod:`.restoration`).

Terms, on the tree of an axis and a selection of kept nodes:

- a *pruned subtree* hangs from a kept node ``e`` (its *anchor*) through one pruned child;
- its *chain* starts at that child and follows, at each node, the child chosen by the
  ``chain`` rule: ``'smooth'`` (smallest ``|g|``, the paper's) or ``'heavy'`` (largest
  subtree area, i.e. the path that goes deepest into the pruned part);
- a chain node ``v`` *passes* the ``'average'`` test when the circles have not grown again,
  ``r_v <= h + min(r_u)`` over the nodes ``u`` from the anchor down to ``v`` (``h`` the
  sample spacing: a chain whose circles grow past a narrowing enters a bulge, not a tip),
  and the gradient averaged from the anchor,
  ``(r_e - r_v) / |c_v - c_e|``, is at most ``gmax_e + tolerance``; nodes closer than two
  spacings to the anchor are tested on growth only. The ``'segment'`` test is the paper's:
  each segment has ``g >= 0`` or ``|g| <= gmax_e + tolerance``.
- a chain is restored up to its first failing node; with ``min_gain > 0`` a restored chain
  none of whose circles reaches more than ``min_gain`` spacings beyond the anchor's circle
  (``|c_v - c_e| + r_v - r_e``) is dropped whole: it adds nothing to the shape.
- with ``max_slope`` set, the limit ``gmax_e + tolerance`` of either test is at most
  ``max_slope``: a node whose circles shrink faster than that, on average from the anchor,
  lies inside the anchor's circle once both are scaled by ``1 / max_slope``
  (``|c_v - c_e| + r_v / m <= r_e / m``): it is not significant at that scale (the *scale
  axis* of Giesen, Miklos, Pauly and Wormser, 2009). A right-angle corner shrinks at 0.71.

- with ``min_turn > 0`` a chain is restored only when the boundary stretch of its pruned
  subtree turns the boundary by at least ``min_turn`` degrees, and with ``min_spread > 0``
  only when the spokes from its anchor's centre to the chord's ends spread by at least
  ``min_spread`` degrees (:mod:`._excursion`): a corner or a limb's tip turns the boundary,
  a noise excursion from a side that is smooth at the excursion's scale does not. With
  ``spread_at='links'`` the spread test applies at every link of the chain: a node whose
  chord (the edge its triangle shares with its parent's) spreads by less than ``min_spread``
  seen from its parent's centre fails, so the chain is restored up to it. A rounded end
  passes (its chords span the end, seen from circles inside it) and a bump on that end
  does not (its base is a short chord seen from a large circle).

With ``limbs`` (a length per object) a pruned subtree whose *whole chain* (from its first
pruned node, the chosen children down to where the circles grow again, every other test
aside) reaches farther than that beyond its anchor's circle (``|c_v - c_e| + r_v - r_e``)
is a *limb*, and that whole chain is restored whatever the other tests say. The length is a
multiple of ``sqrt`` of the object's threshold area: a pruned part smaller than the threshold
area that stands out farther than its square root is longer than it is wide, a limb (an
antler's prong, a toe) and not a bump. With ``limb_ratio`` it must also stand out farther
than that many times its anchor's radius (``r_e``): the threshold area alone sets no scale
when it is small, the anchor's circle, the width of what the limb hangs from, does.

``starts='ends'`` regrows chains only from the end nodes of the pruned axis (the paper);
``'all'`` from every kept node, so pruned side branches (claws, toes, the second corner
under one end node) are candidates too, each tested on its own. ``'departure'`` is ``'all'``
with a side chain (one whose anchor has kept children) also rejected when its first stretch
fails the test against ``gmax`` scaled by its departure angle, and ``ligature`` rejects any
chain whose first stretch shrinks faster than that slope (both in :mod:`._side`).
"""

import numpy as np

from ._excursion import chord_spreads, stretch_turns
from ._side import rejected_heads
from ._tree import chain_tops

__all__ = ["best_child", "restore_chains"]

# Sample spacings a chain not from an end node (chains='departure') must reach beyond its
# anchor's circle.
_SIDE_MIN_GAIN = 1.0


def best_child(parents, candidates, key):
    """For each node, its child among `candidates` of smallest `key` (lowest id on ties), else -1.

    Examples
    --------
    >>> parents = np.array([-1, 0, 0, 1])
    >>> best_child(parents, np.array([1, 2, 3]), np.array([0.0, 2.0, 1.0, 5.0])).tolist()
    [2, 3, -1, -1]
    """
    best = -np.ones(len(parents), dtype=np.int64)
    if len(candidates):
        c = candidates[np.lexsort((candidates, key[candidates], parents[candidates]))]
        p = parents[c]
        first = np.concatenate([[True], p[1:] != p[:-1]])
        best[p[first]] = c[first]
    return best


def _heads(link, first):
    """Head (first pruned node) of the chain of every node."""
    link_head = link.copy()
    link_head[first] = np.flatnonzero(first)
    head, _ = chain_tops(link_head, np.zeros(len(link)))
    return head


def _turn_ok(axis, first, par, min_turn, scale):
    """Per node, whether it heads a chain whose stretch passes the turn test."""
    ok = np.zeros(len(par), dtype=bool)
    heads = np.flatnonzero(first)
    # an undefined stretch (NaN) is not tested
    ok[heads] = ~(np.degrees(stretch_turns(axis, par[heads], heads, scale=scale)) < min_turn)
    return ok


def restore_chains(
    axis,
    kept,
    gmax,
    g,
    *,
    chain="smooth",
    test="average",
    starts="ends",
    tolerance=0.1,
    min_gain=0.0,
    ligature=None,
    max_slope=None,
    min_turn=0.0,
    min_spread=0.0,
    spread_at="head",
    turn_scale=1.0,
    limbs=None,
    limb_ratio=0.0,
):
    """Select the pruned nodes restored by the chain rule (module docstring); vectorised.

    Parameters
    ----------
    axis : Axis
    kept : (N,) ndarray of bool
        Nodes that survived pruning.
    gmax : (N,) ndarray of float
        ``gmax`` of every kept node.
    g : (N,) ndarray of float
        Gradient of every node's incoming segment.
    ligature : float or None
        Reject chains whose first stretch has a larger slope (:func:`._side.rejected_heads`).
    max_slope : float or None
        Ceiling of the test's limit (module docstring); None: no ceiling.
    spread_at : {'head', 'links'}
        Test `min_spread` at a chain's first link only, or at every link (module docstring).
    chain, test, starts, tolerance, min_gain, min_turn, min_spread
        The rules of the module docstring.
    turn_scale : float, optional
        Tangent length of the turn test, as a multiple of the chord length
        (:func:`._excursion.stretch_turns`).
    limbs : (K,) ndarray of float or None
        Per object, how far beyond its anchor's circle a whole chain must reach to be
        restored as a limb (module docstring); None restores no chain that way.
    limb_ratio : float, optional
        A limb must also reach farther than this many times its anchor's radius
        (module docstring); 0 sets no such floor.

    Returns
    -------
    (N,) ndarray of bool
    """
    n = axis.n_nodes
    par = axis.parents
    pruned = ~kept
    has_par = par >= 0
    safe_par = np.maximum(par, 0)
    cand = np.flatnonzero(pruned & has_par)
    key = np.abs(g) if chain == "smooth" else -axis.subtree_areas
    chosen = best_child(par, cand, key)
    # Anchors: kept nodes chains may start from.
    total_kids = axis.children_counts()
    if starts == "ends":
        anchor_ok = kept & (axis.children_counts(kept) == 0) & (total_kids > 0)
    else:
        anchor_ok = kept & (total_kids > axis.children_counts(kept))
    link, first = _links(par, kept, chosen, starts)
    top, _ = chain_tops(link, np.zeros(n))
    on = pruned & kept[top] & anchor_ok[top] & (top != np.arange(n))
    spacing = axis.boundary.spacings[axis.objects]
    c, r = axis.centers, axis.radii
    e = top
    d = np.hypot(*(c - c[e]).T)
    limit = gmax[e] + tolerance
    if max_slope is not None:
        limit = np.minimum(limit, max_slope)
    if test == "average":
        near = d < 2.0 * spacing
        with np.errstate(invalid="ignore", divide="ignore"):
            slope = np.where(near, 0.0, (r[e] - r) / np.where(near, 1.0, d))
        _, neg_min = chain_tops(link, -r)  # smallest radius from the anchor down to the node
        fail = (r > spacing - neg_min) | (slope > limit)
    else:
        fail = (g < 0) & (np.abs(g) > limit)
    if min_spread > 0:
        # A node fails when the chord it hangs from spreads by less than min_spread seen
        # from its parent's centre: tested at each chain's head, or at every link.
        tested = np.flatnonzero(on if spread_at == "links" else on & first)
        with np.errstate(invalid="ignore"):  # an undefined chord (NaN) is not tested
            narrow = np.degrees(chord_spreads(axis, par[tested], tested)) < min_spread
        fail = fail.copy()
        fail[tested[narrow]] = True
    if starts == "departure" or ligature is not None:
        heads = np.flatnonzero(first & anchor_ok[safe_par])
        out, side = rejected_heads(
            axis,
            kept,
            heads,
            chosen,
            gmax,
            departure=starts == "departure",
            tolerance=tolerance,
            ligature=ligature,
        )
        fail = fail.copy()
        fail[heads[out]] = True
        # Chains from nodes with kept children (side chains, and chains from the root or
        # from near an end, which the departure test leaves alone) must add to the shape.
        side_head = np.zeros(n, dtype=bool)
        side_head[heads[(axis.children_counts(kept)[par[heads]] > 0) | side]] = True
    bad = np.where(on, fail.astype(np.float64), 0.0)
    _, worst = chain_tops(link, bad)
    restored = on & (worst == 0)
    need_heads = min_turn > 0 or min_gain > 0 or starts == "departure"
    head = _heads(link, first) if need_heads and restored.any() else None
    if min_turn > 0 and restored.any():
        restored &= _turn_ok(axis, first, par, min_turn, turn_scale)[head]
    if (min_gain > 0 or starts == "departure") and restored.any():
        # A chain whose circles all stay within its anchor's circle (up to min_gain spacings)
        # adds nothing to the shape: a spoke of a disc, not a feature. Drop it whole. With
        # chains='departure', chains not from an end node must gain more than one spacing.
        gain = (d + r - r[e]) / spacing
        best = np.full(n, -np.inf)
        ids = np.flatnonzero(restored)
        np.maximum.at(best, head[ids], gain[ids])
        if min_gain > 0:
            restored &= best[head] > min_gain
        if starts == "departure":
            restored &= ~side_head[head] | (best[head] > _SIDE_MIN_GAIN)
    if limbs is not None:
        # chains from every kept node: the links above unless they were end chains only
        shared = (link, first, top) if starts != "ends" else None
        restored |= _limb_chains(axis, kept, chosen, limbs, limb_ratio, shared)
    return restored


def _links(par, kept, chosen, starts):
    """The chain links of every node, and which nodes head a chain.

    A pruned node links to its parent when it is the parent's chosen child; the first pruned
    node under a kept node links to it (with ``starts='ends'`` only when it is that kept
    node's chosen child). Every other node links to itself.
    """
    n = len(par)
    pruned = ~kept
    has_par = par >= 0
    safe_par = np.maximum(par, 0)
    is_chosen = chosen[safe_par] == np.arange(n)
    under_kept = pruned & has_par & kept[safe_par]
    first = under_kept & is_chosen if starts == "ends" else under_kept
    deep = pruned & has_par & pruned[safe_par] & is_chosen
    link = np.arange(n)
    link[first | deep] = par[first | deep]
    return link, first


def _limb_chains(axis, kept, chosen, limbs, ratio, shared=None):
    """The whole chains, from every kept node, that reach farther than `limbs` and `ratio`.

    `limbs` is a length per object, `ratio` a multiple of the chain's anchor's radius. A whole
    chain runs from its first pruned node down the chosen children to where the
    circles grow again (the growth test of ``'average'``, no other). `shared` is
    ``(link, first, top)`` of :func:`restore_chains` when it chained from every kept node.
    """
    n = axis.n_nodes
    if shared is None:
        link, first = _links(axis.parents, kept, chosen, "all")
        top, _ = chain_tops(link, np.zeros(n))
    else:
        link, first, top = shared
    on = ~kept & kept[top]  # below a kept node (the top of an unanchored run is pruned)
    if not on.any():
        return on
    c, r = axis.centers, axis.radii
    spacing = axis.boundary.spacings[axis.objects]
    _, neg_min = chain_tops(link, -r)  # smallest radius from the anchor down to the node
    _, worst = chain_tops(link, np.where(on, r > spacing - neg_min, False).astype(np.float64))
    whole = on & (worst == 0)
    head = _heads(link, first)
    gain = np.hypot(*(c - c[top]).T) + r - r[top]
    best = np.full(n, -np.inf)
    ids = np.flatnonzero(whole)
    np.maximum.at(best, head[ids], gain[ids])
    floor = np.maximum(np.asarray(limbs, dtype=np.float64)[axis.objects], ratio * r[top])
    return whole & (best[head] > floor)
