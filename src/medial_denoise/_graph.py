"""Vectorised operations on the axis as a graph: the traversal tree plus its cycle edges.

The axis of an object with holes is not a tree: the breadth-first traversal uses one edge
fewer than there are nodes, and each of the other edges (``Axis.cycle_edges``) closes a cycle
around a hole. Here the graph is a simple undirected graph of ``N`` nodes given as an
``(E, 2)`` array of node id pairs. A *stop* node is a node whose degree is not 2 (an end node
or a junction), or one named as such (a root); a *branch* is a path of the graph that starts
and ends at stop nodes and has none inside. A cycle with no stop node on it is a branch that
starts and ends at the same node.

Branches are found on *half-edges* (each edge once per direction): at a node of degree 2 the
half-edge coming in from one side continues as the half-edge leaving by the other, and the
chains so linked are resolved by pointer jumping (:mod:`._tree`), without a Python walk.
"""

import numpy as np

from ._tree import chain_tops, depths

__all__ = ["axis_edges", "edge_gradients", "split_graph_branches"]


def axis_edges(parents, cycle_edges, selection=None):
    """Return the edges of the axis graph: the tree segments, then the cycle edges.

    Parameters
    ----------
    parents : (N,) ndarray of int
        Parent in the traversal tree, -1 at roots.
    cycle_edges : (C, 2) ndarray of int
        The graph edges the tree does not use.
    selection : (N,) ndarray of bool, optional
        Keep only the edges whose both ends are selected.

    Returns
    -------
    edges : (E, 2) ndarray of int
        ``(child, parent)`` for the tree segments, by increasing child id, then the cycle
        edges in their order.
    is_cycle : (E,) ndarray of bool
        True for the cycle edges.

    Examples
    --------
    >>> e, c = axis_edges(np.array([-1, 0, 1, 0]), np.array([[2, 3]]))
    >>> e.tolist(), c.tolist()
    ([[1, 0], [2, 1], [3, 0], [2, 3]], [False, False, False, True])
    """
    child = np.flatnonzero(parents >= 0)
    tree = np.column_stack([child, parents[child]]).astype(np.int64)
    edges = np.concatenate([tree, np.asarray(cycle_edges, dtype=np.int64).reshape(-1, 2)])
    is_cycle = np.arange(len(edges)) >= len(tree)
    if selection is not None:
        both = selection[edges[:, 0]] & selection[edges[:, 1]]
        edges, is_cycle = edges[both], is_cycle[both]
    return edges, is_cycle


def edge_gradients(centers, radii, edges):
    """Axial gradient ``(r_b - r_a) / |c_b - c_a|`` along each edge ``(a, b)``, 0 if zero-length.

    Parameters
    ----------
    centers : (N, 2) ndarray of float
    radii : (N,) ndarray of float
    edges : (E, 2) ndarray of int

    Returns
    -------
    (E,) ndarray of float

    Examples
    --------
    >>> edge_gradients(np.array([[0.0, 0], [2, 0]]), np.array([1.0, 2.0]), np.array([[0, 1]]))
    array([0.5])
    """
    a, b = edges[:, 0], edges[:, 1]
    d = np.hypot(*(centers[b] - centers[a]).T)
    nz = d > 1e-12 * radii[b]  # relative, so that the gradients do not depend on scale
    out = np.zeros(len(edges))
    out[nz] = (radii[b] - radii[a])[nz] / d[nz]
    return out


def _break_free_cycles(n, src, dst, sel, stop):
    """Mark the lowest node of every component without a stop node (a bare cycle) as a stop."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    graph = coo_matrix((np.ones(len(src)), (src, dst)), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    has_stop = np.zeros(comp.max(initial=0) + 1, dtype=bool)
    has_stop[comp[stop]] = True
    free = np.flatnonzero(sel & ~has_stop[comp])
    _, first = np.unique(comp[free], return_index=True)
    stop[free[first]] = True


def split_graph_branches(edges, selection, *, stops, depth):
    """Split the selected part of a graph into branches between its stop nodes.

    Parameters
    ----------
    edges : (E, 2) ndarray of int
        A simple undirected graph (no repeated edge, no self-loop); only the edges whose
        both ends are selected are used.
    selection : (N,) ndarray of bool
        The nodes to split.
    stops : (N,) ndarray of bool
        Nodes that end branches whatever their degree (the roots).
    depth : (N,) ndarray of int
        Orientation: each branch starts at its end of lower `depth` (then lower id; a closed
        branch goes first to the lower of its two neighbours of the start node).

    Returns
    -------
    list of (L,) ndarray of int
        Node ids of each branch, ordered by the branch's second node, then by its first;
        then every selected node without an edge as a branch of one node, by id. A branch
        that closes a cycle with no other stop node on it has the same first and last node.

    Examples
    --------
    A triangle 0-1-2 with a tail 2-3, rooted at 0:

    >>> e = np.array([[0, 1], [1, 2], [2, 0], [2, 3]])
    >>> sel = np.ones(4, bool)
    >>> stops = np.array([True, False, False, False])
    >>> out = split_graph_branches(e, sel, stops=stops, depth=np.array([0, 1, 1, 2]))
    >>> [b.tolist() for b in out]
    [[0, 1, 2], [0, 2], [2, 3]]
    """
    sel = np.asarray(selection, dtype=bool)
    n = len(sel)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    e = e[sel[e[:, 0]] & sel[e[:, 1]]]
    m = len(e)
    # Half-edge h runs src[h] -> dst[h]; its twin (the other direction) is (h + m) % 2m.
    src = np.concatenate([e[:, 0], e[:, 1]])
    dst = np.concatenate([e[:, 1], e[:, 0]])
    deg = np.bincount(src, minlength=n)
    stop = sel & ((deg != 2) | np.asarray(stops, dtype=bool))
    lone = [np.array([v]) for v in np.flatnonzero(sel & (deg == 0)).tolist()]
    if m == 0:
        return lone
    _break_free_cycles(n, src, dst, sel, stop)
    # At an inner node v (degree 2) with incoming half-edges h1, h2: h1 continues as the
    # twin of h2 and h2 as the twin of h1.
    incoming = np.argsort(dst, kind="stable")
    first_in = np.concatenate([[0], np.cumsum(np.bincount(dst, minlength=n))])
    inner = np.flatnonzero(sel & ~stop)
    h1 = incoming[first_in[inner]]
    h2 = incoming[first_in[inner] + 1]
    pred = -np.ones(2 * m, dtype=np.int64)
    pred[(h2 + m) % (2 * m)] = h1
    pred[(h1 + m) % (2 * m)] = h2
    link = np.where(pred >= 0, pred, np.arange(2 * m))
    top, _ = chain_tops(link, np.zeros(2 * m))
    pos = depths(pred)
    length = np.bincount(top, minlength=2 * m)
    starts = np.flatnonzero(pred < 0)
    last = np.empty(2 * m, dtype=np.int64)
    at_end = pos == length[top] - 1
    last[top[at_end]] = np.flatnonzero(at_end)
    last = last[starts]
    # Each branch is traversed once from each end: keep the traversal from the lower end.
    a, second = src[starts], dst[starts]
    b, penult = dst[last], src[last]
    ka = (depth[a], a, second)
    kb = (depth[b], b, penult)
    keep = (ka[0] < kb[0]) | (
        (ka[0] == kb[0]) & ((ka[1] < kb[1]) | ((ka[1] == kb[1]) & (ka[2] < kb[2])))
    )
    starts = starts[keep][np.lexsort((a[keep], second[keep]))]
    rank = -np.ones(2 * m, dtype=np.int64)
    rank[starts] = np.arange(len(starts))
    used = np.flatnonzero(rank[top] >= 0)
    used = used[np.lexsort((pos[used], rank[top[used]]))]
    # Lay out each branch as its first node followed by the heads of its half-edges.
    sizes = length[starts] + 1
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    flat = np.empty(offsets[-1], dtype=np.int64)
    head = np.ones(offsets[-1], dtype=bool)
    head[offsets[:-1]] = False
    flat[offsets[:-1]] = src[starts]
    flat[head] = dst[used]
    return np.split(flat, offsets[1:-1]) + lone
