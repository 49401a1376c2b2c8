"""Tests on how a regrown chain leaves its anchor, on the axis geometry (see :mod:`._chains`).

A chain's *head* is its first pruned node, a child of its *anchor* ``e`` (a kept node). Its
*first stretch* runs along the chain from the head to the first node ``v`` at least
``reach = max(r_e, 2 h)`` from the anchor (``h`` the sample spacing), or to the chain's end.
Its *first slope* is ``(r_e - r_v) / |c_v - c_e|``, the rate at which the circles shrink as
the chain leaves the anchor: ``sin(alpha / 2)`` along the bisector of a corner of interior
angle ``alpha`` (0.71 for a right angle, 0.77 at 100 degrees), and close to 1 where the
circles slide along a boundary that is flat at the anchor's scale (object angle near 0, the
*ligature* of a small excursion from that boundary).

- *Departure test* (side chains: the anchor has a parent, and the kept axis goes on past
  it: its heaviest kept descendants reach at least ``2 h`` from it): ``theta`` is
  the angle between the anchor's incoming direction (from the node ``reach`` up its root
  path) and the first stretch (from ``e`` to ``v``). The paper scales ``gmax`` by
  ``max(0, (90 - theta) / 90)`` at every branch node of the root path; a side chain leaves
  the kept axis at a branch too, so its first slope must be at most
  ``scale * gmax_e + tolerance``. A chain leaving a straight kept axis at a right angle
  (a bump on a flat side) gets ``scale = 0``. The second corner at an end of the kept axis
  is not a side chain (the kept axis stops within ``2 h`` of its anchor) and is not tested;
  measured against stopping within ``r_e``, that keeps less noise for the same corners.
  With ``chains='departure'``, a chain from a node that has kept children (a side chain, or
  one from the root or from near an end) none of whose circles reaches more than one sample
  spacing beyond its anchor's circle adds nothing to the shape and is dropped too (see
  :mod:`._chains`): the zero-length chains of circles that share the root's centre, the
  one-pixel stubs off a ring, which would only add spurious ends to the axis.
- *Ligature test* (every chain, when asked): the first slope must be at most ``ligature``.

A rejected chain is not restored at all.
"""

import numpy as np

__all__ = ["departure_scales", "first_stretch", "rejected_heads"]


def first_stretch(axis, heads, anchors, step):
    """Last node of each chain's first stretch and its first slope (module docstring).

    Parameters
    ----------
    axis : Axis
    heads, anchors : (H,) ndarray of int
        First node of each chain and the kept node it hangs from.
    step : (N,) ndarray of int
        The next node of a chain after each node (-1 where it ends).

    Returns
    -------
    last : (H,) ndarray of int
    slope : (H,) ndarray of float
        0 where the stretch has no length.
    """
    from .restoration import _walk  # imported here: restoration imports this module's users

    spacing = axis.boundary.spacings[axis.objects[anchors]]
    reach = np.maximum(axis.radii[anchors], 2.0 * spacing)
    last = _walk(axis, heads, anchors, step, reach)
    d = np.hypot(*(axis.centers[last] - axis.centers[anchors]).T)
    dr = axis.radii[anchors] - axis.radii[last]
    slope = np.where(d > 0, dr / np.where(d > 0, d, 1.0), 0.0)
    return last, slope


def departure_scales(axis, anchors, last):
    """``max(0, (90 - theta) / 90)`` of chains leaving `anchors` towards `last` (degrees).

    ``theta`` is measured between the anchor's incoming direction, over the anchor's reach up
    its root path, and the direction from the anchor to `last`. 1 for anchors that are roots.

    Returns
    -------
    (H,) ndarray of float
    """
    from .restoration import _walk

    scales = np.ones(len(anchors))
    inner = axis.parents[anchors] >= 0
    a = anchors[inner]
    if len(a) == 0:
        return scales
    reach = np.maximum(axis.radii[a], 2.0 * axis.boundary.spacings[axis.objects[a]])
    back = _walk(axis, axis.parents[a], a, axis.parents, reach)
    c = axis.centers
    vin = c[a] - c[back]
    vout = c[last[inner]] - c[a]
    norm = np.hypot(*vin.T) * np.hypot(*vout.T)
    cos = np.where(norm > 0, (vin * vout).sum(1) / np.where(norm > 0, norm, 1.0), 1.0)
    theta = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    scales[inner] = np.maximum(0.0, (90.0 - theta) / 90.0)
    return scales


def _axis_goes_on(axis, kept, anchors):
    """Whether the kept axis goes on at least two sample spacings past each of `anchors`."""
    from .restoration import _heaviest_child, _walk

    reach = 2.0 * axis.boundary.spacings[axis.objects[anchors]]
    far = _walk(axis, anchors, anchors, _heaviest_child(axis, kept), reach)
    return np.hypot(*(axis.centers[far] - axis.centers[anchors]).T) >= reach


def rejected_heads(axis, kept, heads, step, gmax, *, departure, tolerance, ligature):
    """Which chains, given by their `heads`, fail the departure or the ligature test.

    Parameters
    ----------
    axis : Axis
    kept : (N,) ndarray of bool
    heads : (H,) ndarray of int
        First (pruned) node of each candidate chain; its parent is the chain's anchor.
    step : (N,) ndarray of int
        The next node of a chain after each node (-1 where it ends).
    gmax : (N,) ndarray of float
        ``gmax`` of the kept nodes.
    departure : bool
        Apply the departure test to side chains.
    tolerance : float
        Slack of the departure test.
    ligature : float or None
        Largest first slope of any chain; None: no ligature test.

    Returns
    -------
    rejected : (H,) ndarray of bool
    side : (H,) ndarray of bool
        Which chains are side chains (all False unless `departure`).
    """
    anchors = axis.parents[heads]
    last, slope = first_stretch(axis, heads, anchors, step)
    out = np.zeros(len(heads), dtype=bool)
    side = np.zeros(len(heads), dtype=bool)
    if ligature is not None:
        out |= slope > ligature
    if departure:
        side = _axis_goes_on(axis, kept, anchors) & (axis.parents[anchors] >= 0)
        scale = departure_scales(axis, anchors[side], last[side])
        out[side] |= slope[side] > scale * gmax[anchors[side]] + tolerance
    return out, side
