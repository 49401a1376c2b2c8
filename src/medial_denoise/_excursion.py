"""The boundary stretch a pruned subtree stands for, and how much the boundary turns across it.

Terms. A pruned subtree hangs from a kept node ``e`` (its *anchor*) through a pruned child
``f`` (its *head*). The triangles of ``e`` and ``f`` share an edge ``(a, b)``, the *chord*;
the subtree's triangles fill the region between the chord and the boundary *stretch* from
``a`` to ``b`` (the arc of their loop that holds ``f``'s third vertex). The stretch is what
restoring the subtree's nodes can bring back.

The *turn* across the stretch is the signed angle the boundary turns from its tangent just
before the stretch to its tangent just after it, unwrapped along the samples (so a limb's
round tip turns by about +180 degrees, a spike on a straight side by about 0). Each tangent
is the direction of the boundary over ``k`` samples next to the stretch, with ``k`` the
chord length (times `scale`) in sample spacings, and at least ``MIN_TANGENT_SAMPLES``:
noise is an excursion from a boundary that is smooth at the scale of the excursion's width.
Loops are stored with the object on their left, so a convex feature turns positively.
"""

import numpy as np

__all__ = ["MIN_TANGENT_SAMPLES", "chord_spreads", "loop_layout", "stretch_turns"]

#: Fewest samples a tangent next to a stretch is measured over (pixel jitter is ~1 spacing).
MIN_TANGENT_SAMPLES = 3


def loop_layout(boundary):
    """Start index and length of every loop in the flat sample array of an axis.

    Returns
    -------
    starts, lengths : (L,) ndarray of int
    sample_loop : (S,) ndarray of int
        Loop of each sample.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise import build_axis
    >>> mask = np.zeros((20, 30), dtype=bool)
    >>> mask[5:15, 5:25] = True
    >>> starts, lengths, _ = loop_layout(build_axis(mask).boundary)
    >>> starts.tolist(), bool(lengths[0] > 50)
    ([0], True)
    """
    lengths = np.fromiter((len(ring) for obj in boundary.loops for ring in obj), dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    return starts, lengths, np.repeat(np.arange(len(lengths)), lengths)


def _cumulative_turns(xy, starts, lengths, sample_loop):
    """Per sample, the summed turning angle of its loop from the loop's first sample to it."""
    pos = np.arange(len(xy)) - starts[sample_loop]
    n = lengths[sample_loop]
    prev = starts[sample_loop] + (pos - 1) % n
    nxt = starts[sample_loop] + (pos + 1) % n
    d0 = xy - xy[prev]
    d1 = xy[nxt] - xy
    tau = np.arctan2(d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0], (d0 * d1).sum(1))
    cs = np.cumsum(tau)
    base = np.concatenate([[0.0], cs])[starts]
    return cs - base[sample_loop], tau


def _angle(v):
    return np.arctan2(v[:, 1], v[:, 0])


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _chords(axis, anchors, heads):
    """The chord ``(a, b)`` of each pair, ``f``'s third vertex ``q``, and where it is defined."""
    tf = axis.triangles[heads]
    te = axis.triangles[anchors]
    shared = (tf[:, :, None] == te[:, None, :]).any(axis=2)  # (M, 3): f's vertices on e
    order = np.argsort(shared, axis=1, kind="stable")[:, ::-1]  # shared first
    v = np.take_along_axis(tf, order, axis=1)
    return v[:, 0], v[:, 1], v[:, 2], shared.sum(axis=1) == 2


def chord_spreads(axis, anchors, heads):
    """Angle (radians) between the spokes from each anchor's centre to its chord's ends.

    The anchor's circle touches the boundary at the chord's ends, so the spread is the turn
    of the circle's tangent between them: about ``180 - alpha`` degrees for a circle inscribed
    in a corner of angle ``alpha``, about ``w / r`` for a bump of width ``w`` on a side
    ``r`` away from the anchor's centre. NaN where the chord is not defined.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise import build_axis
    >>> axis = build_axis(np.pad(np.ones((20, 20), bool), 2))
    >>> v = np.flatnonzero(axis.parents >= 0)
    >>> bool(np.isfinite(chord_spreads(axis, axis.parents[v], v)).any())
    True
    """
    a, b, _, ok = _chords(axis, anchors, heads)
    c = axis.centers[anchors]
    va, vb = axis.samples[a] - c, axis.samples[b] - c
    cross = va[:, 0] * vb[:, 1] - va[:, 1] * vb[:, 0]
    return np.where(ok, np.abs(np.arctan2(cross, (va * vb).sum(1))), np.nan)


def stretch_turns(axis, anchors, heads, *, scale=1.0):
    """Signed turn (radians) of the boundary across the stretch of each (anchor, head) pair.

    Parameters
    ----------
    axis : Axis
    anchors, heads : (M,) ndarray of int
        Kept anchor nodes and their pruned children.
    scale : float, optional
        Tangent length as a multiple of the chord length.

    Returns
    -------
    turn : (M,) ndarray of float
        NaN where the stretch is not defined (the two triangles do not share exactly one
        edge, the chord's ends lie on different loops, or the loop is too short).
    """
    m = len(heads)
    turn = np.full(m, np.nan)
    if m == 0:
        return turn
    xy = axis.samples
    a, b, q, ok = _chords(axis, anchors, heads)
    starts, lengths, sample_loop = loop_layout(axis.boundary)
    la, lb, lq = sample_loop[a], sample_loop[b], sample_loop[q]
    ok &= (la == lb) & (lb == lq)
    n = lengths[la]
    s0 = starts[la]
    pa, pb, pq = a - s0, b - s0, q - s0
    forward = (pq - pa) % n < (pb - pa) % n  # the arc a -> b (increasing index) holds q
    ps = np.where(forward, pa, pb)
    span = np.where(forward, (pb - pa) % n, (pa - pb) % n)  # steps from start to end
    spacing = axis.boundary.spacings[axis.objects[anchors]]
    chord = np.hypot(*(xy[a] - xy[b]).T)
    k = np.maximum(MIN_TANGENT_SAMPLES, np.ceil(scale * chord / spacing)).astype(np.int64)
    k = np.minimum(k, (n - span - 2) // 2)
    ok &= (k >= 1) & (span >= 1)
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return turn
    ps, span, k, n, s0 = ps[idx], span[idx], k[idx], n[idx], s0[idx]
    cum, _ = _cumulative_turns(xy, starts, lengths, sample_loop)
    total = cum[s0 + n - 1]

    def at(p):  # sample index of (unrolled) loop position p
        return s0 + p % n

    def cum_u(p):  # cumulative turn at unrolled position p
        return cum[at(p)] + (p // n) * total

    pe = ps + span
    tb = xy[at(ps)] - xy[at(ps - k)]
    ta = xy[at(pe + k)] - xy[at(pe)]
    ds = xy[at(ps + 1)] - xy[at(ps)]
    de = xy[at(pe)] - xy[at(pe - 1)]
    inner = cum_u(pe - 1) - cum_u(ps)  # turns at the samples strictly inside the stretch
    turn[idx] = _wrap(_angle(ds) - _angle(tb)) + inner + _wrap(_angle(ta) - _angle(de))
    return turn
