"""Vectorised operations on rooted forests given as parent arrays.

A forest of ``N`` nodes is an ``(N,)`` int array ``parents`` with -1 at roots. The operations
here run in compiled code (scipy's depth-first order) or by *pointer jumping*: every node keeps
a pointer to an ancestor ``2**k`` steps up and an aggregate over the nodes skipped, so that
``ceil(log2(depth))`` vectorised passes replace a Python walk along every path.
"""

import numpy as np

from .errors import InternalError

__all__ = [
    "children_csr",
    "depths",
    "preorder_sizes",
    "subtree_sums",
    "path_max_scaled",
    "chain_tops",
]


def children_csr(parents, *, reverse=False):
    """Return the forest as a directed CSR matrix with a virtual root ``N`` over the roots.

    Children of a node are listed by increasing id (decreasing with `reverse`), which fixes
    the order of depth-first traversals.
    """
    from scipy.sparse import csr_matrix

    n = len(parents)
    par = np.where(parents < 0, n, parents)
    child = np.arange(n)
    order = np.lexsort((-child if reverse else child, par))
    indptr = np.concatenate([[0], np.cumsum(np.bincount(par, minlength=n + 1))])
    return csr_matrix((np.ones(n, dtype=np.float64), child[order], indptr), shape=(n + 1, n + 1))


def depths(parents):
    """Depth of every node (0 at roots), by pointer jumping.

    Examples
    --------
    >>> depths(np.array([-1, 0, 1, 1, -1])).tolist()
    [0, 1, 2, 2, 0]
    """
    d = (parents >= 0).astype(np.int64)
    anc = parents.copy()
    while True:
        live = np.flatnonzero(anc >= 0)
        if len(live) == 0:
            return d
        a = anc[live]
        d[live] += d[a]
        anc[live] = anc[a]


def preorder_sizes(parents):
    """Depth-first preorder of the forest and the size of every node's subtree.

    Returns
    -------
    order : (N,) ndarray of int
        Nodes in preorder (children by increasing id).
    position : (N,) ndarray of int
        ``position[order] == arange(N)``.
    size : (N,) ndarray of int
        Number of nodes in each subtree, the node included.

    Notes
    -----
    With ``pre`` and ``post`` the positions of a node in a preorder and in the postorder with
    the same child order, ``size = post - pre + depth + 1``. The postorder is the reverse of
    the preorder that visits children in the reverse order.
    """
    from scipy.sparse.csgraph import depth_first_order

    n = len(parents)
    pre = depth_first_order(children_csr(parents), n, directed=True, return_predecessors=False)[1:]
    rev = depth_first_order(
        children_csr(parents, reverse=True), n, directed=True, return_predecessors=False
    )[1:]
    position = np.empty(n, dtype=np.int64)
    position[pre] = np.arange(n)
    post = np.empty(n, dtype=np.int64)
    post[rev[::-1]] = np.arange(n)
    size = post - position + depths(parents) + 1
    if size.min(initial=1) < 1 or size[parents < 0].sum() != n:  # pragma: no cover
        raise InternalError("depth-first orders are inconsistent; scipy changed child order")
    return pre, position, size


def subtree_sums(values, order, position, size):
    """Sum of `values` over each node's subtree, from a preorder and subtree sizes.

    The prefix sums are taken in extended precision so that a small subtree of a large tree
    keeps its exact area.
    """
    acc = np.concatenate([[0], np.cumsum(values[order].astype(np.longdouble))])
    return (acc[position + size] - acc[position]).astype(values.dtype)


def path_max_scaled(parents, values, scales):
    """``G[v] = max(values[v], scales[v] * G[parent[v]])`` for every node, by pointer jumping.

    Equivalently the largest of ``values[u]`` over the root path of ``v`` (``v`` included),
    each weighted by the product of `scales` on the nodes after ``u`` down to ``v``.
    `scales` must be >= 0.
    """
    g = values.astype(np.float64).copy()
    mul = scales.astype(np.float64).copy()
    anc = parents.copy()
    while True:
        live = np.flatnonzero(anc >= 0)
        if len(live) == 0:
            return g
        a = anc[live]
        g[live] = np.maximum(g[live], mul[live] * g[a])
        mul[live] = mul[live] * mul[a]
        anc[live] = anc[a]


def chain_tops(link, values):
    """Follow ``link`` pointers (a node linked to itself ends its chain) to each chain's top.

    Returns
    -------
    top : (N,) ndarray of int
        The node where each node's chain ends.
    vmax : (N,) ndarray
        The largest of `values` over the chain from the node up to its top, both included.
    """
    top = link.copy()
    vmax = np.maximum(values, values[top])
    while True:
        nxt = top[top]
        if np.array_equal(nxt, top):
            return top, vmax
        vmax = np.maximum(vmax, vmax[top])
        top = nxt
