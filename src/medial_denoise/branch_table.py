"""A table of the branches of the kept axis, one row per branch, like skan's ``summarize``.

Terms: the *kept axis graph* is :meth:`DenoiseResult.edges` on the nodes whose status is not
pruned. A node's *degree* is its number of neighbours in that graph: an *endpoint* has degree
1 (or 0, a kept axis of a single node), a *junction* 3 (a Delaunay node has at most three
neighbours, so the meeting of four arms is two junctions joined by a short branch). A *branch*
is a path between two nodes whose degree is not 2, with only degree-2 nodes inside; unlike
:meth:`DenoiseResult.branches`, roots do not cut branches, so the main axis of a rectangle is
one branch. A loop around a hole with no junction on it is one branch that starts and ends at
the same node (its lowest id).

Columns (``B`` rows, in the order of the branches):

=============  ==============================================================================
``branch``     the row index
``object``     the object the branch belongs to
``node_src``   first node id (the end nearer the root; ids as in ``STEM.axis.json``)
``node_dst``   last node id (equal to ``node_src`` for a ``cycle``)
``type``       ``'endpoint-endpoint'``, ``'endpoint-junction'``, ``'junction-junction'`` or
               ``'cycle'`` (the branch closes on itself)
``nodes``      number of nodes on the branch (a cycle's first node counted once)
``length``     length along the axis: the summed distances between consecutive circle centres
``euclidean``  straight distance between the first and last centre (0 for a cycle)
``width_mean`` mean of ``2 * radius`` over the branch's nodes (ends included)
``width_min``  smallest ``2 * radius``
``width_max``  largest ``2 * radius``
``restored``   share of the branch's nodes whose status is ``'restored'``, in [0, 1]
=============  ==============================================================================

Lengths and widths are in input units (pixels for an image). :func:`branch_columns` gives the
columns as NumPy arrays without pandas; :func:`branch_table` as a ``pandas.DataFrame``.
"""

from __future__ import annotations

import numpy as np

from .errors import MissingDependencyError

__all__ = ["BRANCH_COLUMNS", "BRANCH_TYPES", "branch_columns", "branch_table", "kept_branches"]

#: The column names, in order.
BRANCH_COLUMNS = (
    "branch",
    "object",
    "node_src",
    "node_dst",
    "type",
    "nodes",
    "length",
    "euclidean",
    "width_mean",
    "width_min",
    "width_max",
    "restored",
)

#: The values of the ``type`` column.
BRANCH_TYPES = ("endpoint-endpoint", "endpoint-junction", "junction-junction", "cycle")


def kept_branches(result):
    """Split the kept axis graph into branches between endpoints and junctions.

    Parameters
    ----------
    result : DenoiseResult

    Returns
    -------
    list of (L,) ndarray of int
        Node ids of each branch, from its end of lower tree depth (then lower id). Roots do
        not end branches; a loop with no junction on it starts and ends at the same node; a
        kept node without neighbours is a branch of one node (listed last).

    Examples
    --------
    >>> import numpy as np, medial_denoise as md
    >>> mask = np.zeros((30, 80), dtype=bool)
    >>> mask[5:25, 5:75] = True
    >>> len(kept_branches(md.denoise(mask)))   # the main axis and four corner branches
    5
    """
    from ._graph import split_graph_branches
    from ._tree import depths

    kept = result.kept
    return split_graph_branches(
        result.edges(),
        kept,
        stops=np.zeros(len(kept), dtype=bool),
        depth=depths(result.parents),
    )


def branch_columns(result):
    """Return the branch table of a result's kept axis as a dict of NumPy arrays.

    Parameters
    ----------
    result : DenoiseResult

    Returns
    -------
    dict of str to (B,) ndarray
        The columns of the module docstring, in :data:`BRANCH_COLUMNS` order; ``type`` is
        an array of str, the counts and ids int64, the rest float64.

    Examples
    --------
    >>> import numpy as np, medial_denoise as md
    >>> mask = np.zeros((30, 80), dtype=bool)
    >>> mask[5:25, 5:75] = True
    >>> cols = branch_columns(md.denoise(mask))
    >>> main = cols["type"] == "junction-junction"
    >>> int(main.sum()), round(float(cols["length"][main][0]))   # W - H = 70 - 20
    (1, 50)
    """
    from .result import RESTORED

    branches = kept_branches(result)
    if not branches:
        return _empty_columns()
    sizes = np.array([len(b) for b in branches], dtype=np.int64)
    flat = np.concatenate(branches)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    ends = starts + sizes - 1
    src, dst = flat[starts], flat[ends]
    centers, radii = result.centers, result.radii
    # Segment k joins flat[k] and flat[k + 1]; it is inside a branch unless k is a last node.
    seg = np.hypot(*(centers[flat[1:]] - centers[flat[:-1]]).T)
    inside = np.ones(len(flat) - 1, dtype=bool)
    inside[ends[:-1]] = False
    owner = np.repeat(np.arange(len(sizes)), sizes)[:-1]
    length = np.bincount(owner[inside], weights=seg[inside], minlength=len(sizes))
    cycle = (src == dst) & (sizes > 1)
    # A cycle lists its first node again at the end: count it once.
    once = np.ones(len(flat))
    once[ends[cycle]] = 0.0
    count = sizes - cycle
    width = 2.0 * radii[flat]
    restored = (result.status[flat] == RESTORED) * once
    degree = np.bincount(result.edges().ravel(), minlength=len(radii))
    junction = degree >= 3
    kind = junction[src].astype(np.int64) + junction[dst]
    types = np.asarray(BRANCH_TYPES)[kind]
    types[cycle] = "cycle"
    return {
        "branch": np.arange(len(sizes), dtype=np.int64),
        "object": result.objects[src].astype(np.int64),
        "node_src": src.astype(np.int64),
        "node_dst": dst.astype(np.int64),
        "type": types,
        "nodes": count,
        "length": length,
        "euclidean": np.hypot(*(centers[dst] - centers[src]).T),
        "width_mean": np.add.reduceat(width * once, starts) / count,
        "width_min": np.minimum.reduceat(width, starts),
        "width_max": np.maximum.reduceat(width, starts),
        "restored": np.add.reduceat(restored, starts) / count,
    }


def _empty_columns():
    ints = ("branch", "object", "node_src", "node_dst", "nodes")
    return {
        c: np.zeros(0, dtype=np.int64 if c in ints else str if c == "type" else np.float64)
        for c in BRANCH_COLUMNS
    }


def branch_table(result):
    """Return the branch table of a result's kept axis as a ``pandas.DataFrame``.

    pandas is imported here, lazily (``pip install 'medial-denoise[table]'``).

    Parameters
    ----------
    result : DenoiseResult

    Returns
    -------
    pandas.DataFrame
        One row per branch, the columns of the module docstring.

    Raises
    ------
    MissingDependencyError
        When pandas is not installed; :func:`branch_columns` needs no pandas.

    Examples
    --------
    >>> import numpy as np, medial_denoise as md
    >>> mask = np.zeros((30, 80), dtype=bool)
    >>> mask[5:25, 5:75] = True
    >>> df = branch_table(md.denoise(mask))
    >>> df["type"].value_counts().to_dict()
    {'endpoint-junction': 4, 'junction-junction': 1}
    """
    try:
        import pandas as pd
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "branch_table needs pandas: pip install 'medial-denoise[table]' "
            "(branch_columns gives the same columns without it)"
        ) from exc
    return pd.DataFrame(branch_columns(result), columns=list(BRANCH_COLUMNS))
