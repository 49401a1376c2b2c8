"""The options and the result of :func:`medial_denoise.denoise`.

Notation used throughout: ``N`` is the number of axis nodes (one per interior Delaunay
triangle, i.e. one per circle of the union of circles), ``S`` the number of boundary samples,
``K`` the number of objects. Coordinates are geometry coordinates ``(x, y)``; for a mask input
``x`` is the column and ``y`` the row, pixel centres at integers, origin at the top-left pixel.

A node's *status* is one of ``'pruned'`` (removed as noise), ``'kept'`` (survived pruning) and
``'restored'`` (removed by pruning, brought back by feature restoration). The *kept axis* is
the set of nodes that are kept or restored; it is what the reconstruction is made of.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ._arrays import freeze_arrays
from ._validate import check_axis, check_selection
from .axis import Axis
from .errors import InputTypeError, MissingDependencyError
from .options import DenoiseOptions

__all__ = ["DenoiseOptions", "DenoiseResult", "STATUS_NAMES", "PRUNED", "KEPT", "RESTORED"]

PRUNED, KEPT, RESTORED = 0, 1, 2
#: Status names indexed by the integer codes in :attr:`DenoiseResult.status`.
STATUS_NAMES = ("pruned", "kept", "restored")


def _from_axis(name, doc, source="axis"):
    """A read-only property that reads `name` from the result's axis (or its boundary)."""

    def get(self):
        owner = self.axis if source == "axis" else self.axis.boundary
        return getattr(owner, name)

    get.__name__ = name
    get.__doc__ = doc
    return property(get)


@dataclass(frozen=True, eq=False)
class DenoiseResult:
    """The denoised medial axis and shape of one input.

    A result is the unpruned :class:`~medial_denoise.Axis`, the status of each of its nodes
    and the options used; everything else is read from these. Make one with
    :func:`medial_denoise.denoise`, or from stages called one by one with
    :meth:`from_stages`. All arrays are read-only. Node arrays have length ``N``; object
    arrays length ``K``. Results pickle, and compare equal when their axis, status and
    options are equal.

    Attributes
    ----------
    axis : Axis
        The unpruned axis (which holds the sampled boundary, ``axis.boundary``).
    status : (N,) ndarray of uint8
        ``PRUNED`` (0), ``KEPT`` (1) or ``RESTORED`` (2); names in ``STATUS_NAMES``.
    options : DenoiseOptions
        The options used.

    Examples
    --------
    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> axis = md.build_axis(mask)
    >>> kept = md.prune(axis, threshold=0.01)
    >>> restored = md.restore_features(axis, kept, threshold=0.01)
    >>> res = md.DenoiseResult.from_stages(axis, kept, restored, threshold=0.01)
    >>> bool((res.mask == md.denoise(mask, threshold=0.01).mask).all())
    True
    """

    axis: Axis
    status: np.ndarray
    options: DenoiseOptions

    def __post_init__(self):
        check_axis(self.axis)
        if not isinstance(self.options, DenoiseOptions):
            raise InputTypeError(
                f"options must be a DenoiseOptions, got {type(self.options).__name__}"
            )
        status = np.asarray(self.status)
        if status.shape != (self.axis.n_nodes,) or not np.isin(status, (0, 1, 2)).all():
            raise InputTypeError(
                f"status must be an ({self.axis.n_nodes},) array of PRUNED, KEPT or RESTORED"
            )
        object.__setattr__(self, "status", status.astype(np.uint8, copy=False))
        freeze_arrays(self)

    def __setstate__(self, state):
        self.__dict__.update(state)
        freeze_arrays(self)

    @classmethod
    def from_stages(cls, axis, kept, restored=None, options=None, **kwargs):
        """Build a result from stages called one by one.

        Parameters
        ----------
        axis : Axis
            The unpruned axis, from :func:`~medial_denoise.build_axis`.
        kept : (N,) array_like of bool
            Nodes that survived pruning, from :func:`~medial_denoise.prune`.
        restored : (N,) array_like of bool, optional
            Nodes brought back by :func:`~medial_denoise.restore_features` (none if omitted);
            restored nodes that were also kept count as kept.
        options : DenoiseOptions, optional
            The options the stages were called with; else made from `kwargs` (the keyword
            options of :func:`~medial_denoise.denoise`), so that the result records them.

        Returns
        -------
        DenoiseResult
        """
        check_axis(axis)
        kept = check_selection("kept", kept, axis.n_nodes)
        status = np.full(axis.n_nodes, PRUNED, dtype=np.uint8)
        if restored is not None:
            restored = check_selection("restored", restored, axis.n_nodes)
            status[restored] = RESTORED
        status[kept] = KEPT
        if options is None:
            options = DenoiseOptions(**kwargs)
        elif kwargs:
            raise InputTypeError("give either options= or keyword options, not both")
        return cls(axis=axis, status=status, options=options)

    def __eq__(self, other):
        if not isinstance(other, DenoiseResult):
            return NotImplemented
        a, b = self.axis, other.axis
        return (
            self.options == other.options
            and np.array_equal(self.status, other.status)
            and a.boundary.kind == b.boundary.kind
            and a.boundary.image_shape == b.boundary.image_shape
            and a.unprocessed == b.unprocessed
            and all(np.array_equal(getattr(a, name), getattr(b, name)) for name in _AXIS_ARRAYS)
        )

    __hash__ = None

    centers = _from_axis("centers", "(N, 2) ndarray of float: Circle centres ``(x, y)``.")
    radii = _from_axis("radii", "(N,) ndarray of float: Circle radii.")
    triangle_areas = _from_axis(
        "triangle_areas", "(N,) ndarray of float: Area of each node's Delaunay triangle."
    )
    subtree_areas = _from_axis(
        "subtree_areas",
        "(N,) ndarray of float: Significance: summed triangle area of the node's subtree in "
        "the unpruned tree.",
    )
    parents = _from_axis(
        "parents", "(N,) ndarray of int: Parent node id in the traversal tree, -1 at a root."
    )
    objects = _from_axis("objects", "(N,) ndarray of int: Object index of each node.")
    gradients = _from_axis(
        "gradients",
        "(N,) ndarray of float: Axial gradient ``(r_node - r_parent) / |x_node - x_parent|`` "
        "of the segment from the parent to the node; 0 at roots and on zero-length segments.",
    )
    protected = _from_axis(
        "protected",
        "(N,) ndarray of bool: Nodes on a cycle around a hole, or on the path from the root "
        "to one: never pruned.",
    )
    triangles = _from_axis(
        "triangles", "(N, 3) ndarray of int: Each node's triangle as indices into `samples`."
    )
    neighbors = _from_axis(
        "neighbors",
        "(N, 3) ndarray of int: For each node, the nodes of the triangles across its three "
        "edges (edge ``i`` is opposite vertex ``i``), or -1 where there is none.",
    )
    samples = _from_axis("samples", "(S, 2) ndarray of float: All boundary samples ``(x, y)``.")
    sample_objects = _from_axis(
        "sample_objects", "(S,) ndarray of int: Object index of each sample."
    )
    object_areas = _from_axis(
        "object_areas", "(K,) ndarray of float: Area of each object's sampled polygon."
    )
    roots = _from_axis(
        "roots",
        "(K,) ndarray of int: Root node (largest circle) of each object; -1 for an object "
        "kept as it is.",
    )
    unprocessed = _from_axis(
        "unprocessed",
        "tuple of int: Objects too small to triangulate, kept unchanged in the reconstruction.",
    )
    loops = _from_axis(
        "loops",
        "tuple of tuple of (M, 2) ndarray: Per object, its sampled boundary loops: the outer "
        "loop first, then the holes.",
        source="boundary",
    )
    object_spacings = _from_axis(
        "spacings",
        "(K,) ndarray of float: The boundary sample spacing used for each object.",
        source="boundary",
    )

    @functools.cached_property
    def object_thresholds(self):
        """(K,) ndarray of float: The absolute area threshold applied to each object.

        With ``threshold='auto'``, the value chosen for each object.
        """
        from .pruning import _object_thresholds

        t = _object_thresholds(self.axis, self.options.threshold, self.options.threshold_area)
        t.flags.writeable = False
        return t

    @functools.cached_property
    def mask(self):
        """(H, W) ndarray of bool or None: The reconstruction on the input grid.

        For mask input, a pixel is set exactly when its centre lies in a circle of the kept
        axis. None for geometry input. Computed on first access.
        """
        if self.axis.boundary.kind != "mask":
            return None
        from .reconstruction import _mask

        m = _mask(self.axis, self.kept, self.axis.boundary.image_shape)
        m.flags.writeable = False
        return m

    def __repr__(self):
        counts = np.bincount(self.status, minlength=3)
        return (
            f"DenoiseResult(objects={len(self.object_areas)}, nodes={len(self.radii)}, "
            f"kept={counts[KEPT]}, restored={counts[RESTORED]}, pruned={counts[PRUNED]})"
        )

    @property
    def n_objects(self):
        """int: Number of objects ``K``."""
        return len(self.object_areas)

    @property
    def kept(self):
        """(N,) ndarray of bool: Nodes of the kept axis (status kept or restored)."""
        return self.status != PRUNED

    @property
    def status_names(self):
        """(N,) ndarray of str: The status of each node by name."""
        return np.asarray(STATUS_NAMES)[self.status]

    @functools.cached_property
    def geometry(self):
        """shapely.MultiPolygon: The union of the kept circles (and unprocessed objects).

        Circles are polygonised so that no point of a circle is farther than
        ``options.circle_tolerance`` from the polygon. Computed on first access.
        """
        from .reconstruction import _geometry

        return _geometry(self.axis, self.kept, self.options.circle_tolerance)

    def segments(self, *, kept_only=True):
        """Return the segments of the traversal tree as ``(child, parent)`` node id pairs.

        The tree leaves out one edge per hole; :meth:`edges` gives the whole axis graph.

        Parameters
        ----------
        kept_only : bool, optional
            Only segments whose child is on the kept axis (default), else all.

        Returns
        -------
        (E, 2) ndarray of int
        """
        child = np.flatnonzero(self.parents >= 0)
        if kept_only:
            child = child[self.kept[child]]
        return np.column_stack([child, self.parents[child]])

    def edges(self, *, kept_only=True):
        """Return the edges of the axis graph: the tree segments, then the cycle edges.

        The axis of an object with ``h`` holes has ``h`` independent cycles; the traversal
        tree breaks each one at an edge of ``axis.cycle_edges``, which this adds back.

        Parameters
        ----------
        kept_only : bool, optional
            Only edges whose both ends are on the kept axis (default), else all.

        Returns
        -------
        (E, 2) ndarray of int
            ``(child, parent)`` for the tree segments (as :meth:`segments`, by child id),
            followed by the cycle edges ``(a, b)``, ``a < b``, in ``axis.cycle_edges`` order.

        Examples
        --------
        >>> import medial_denoise as md
        >>> from medial_denoise.samples import load_sample
        >>> res = md.denoise(load_sample("holes"))
        >>> len(res.edges()) - len(res.segments()), len(res.axis.cycle_edges)
        (2, 2)
        """
        from ._graph import axis_edges

        edges, _ = axis_edges(
            self.parents, self.axis.cycle_edges, self.kept if kept_only else None
        )
        return edges

    def branches(self, *, kept_only=True):
        """Split the (kept) axis graph into branches between junctions, end nodes and roots.

        Returns
        -------
        list of (L,) ndarray of int
            Node ids of each branch. A branch starts at its end nearer the root (lower
            tree depth, then lower id) and runs through nodes with exactly two neighbours
            to an end node, a junction (three or more neighbours) or a root. Every edge of
            :meth:`edges` is in exactly one branch, so the branches close a loop around
            each hole; a loop with no junction on it is one branch whose first and last
            node are the same. A selected node without neighbours is a branch of one node.
            Branches are ordered by their second node; single nodes come last, by id.
        """
        from ._graph import split_graph_branches
        from ._tree import depths

        sel = self.kept if kept_only else np.ones(len(self.parents), dtype=bool)
        return split_graph_branches(
            self.edges(kept_only=kept_only),
            sel,
            stops=self.parents < 0,
            depth=depths(self.parents),
        )

    def branch_table(self):
        """Return the kept axis's branches as a ``pandas.DataFrame``, one row per branch.

        Columns and terms in :mod:`medial_denoise.branch_table` (pandas is imported lazily;
        :func:`~medial_denoise.branch_table.branch_columns` gives NumPy arrays without it).
        """
        from .branch_table import branch_table

        return branch_table(self)

    def axis_lines(self):
        """Return the kept axis as a ``shapely.MultiLineString`` in input coordinates.

        One line per branch of :meth:`branch_table`; see :mod:`medial_denoise.skeleton`.
        """
        from .skeleton import axis_lines

        return axis_lines(self)

    def skeleton_image(self, *, grid=None, y_down=False):
        """Return the kept axis as a 1-pixel-wide, 8-connected (H, W) bool skeleton image.

        On the input grid (the grid of ``STEM.mask.png`` for a geometry); the skeleton has
        the axis's topology. For a geometry, `grid` draws it on another raster transform,
        and ``y_down=True`` puts row 0 at the smallest ``y``, as for an SVG input's outputs.
        See :func:`medial_denoise.skeleton.skeleton_image`.
        """
        from .skeleton import skeleton_image

        return skeleton_image(self, grid=grid, y_down=y_down)

    @property
    def removed(self):
        """Removed: The specks dropped and the holes filled before the axis was built."""
        from .specks import Removed

        rec = self.axis.boundary.removed
        if rec is None:
            rec = Removed(
                holes=np.zeros(self.n_objects, np.int64), hole_area=np.zeros(self.n_objects)
            )
        return rec

    def object_summary(self):
        """Return per-object summary figures as a list of dicts (JSON-serialisable).

        Each holds ``object``, ``area``, ``threshold_area``, ``spacing``, ``root``, ``nodes``,
        ``kept``, ``restored``, ``pruned``, ``unprocessed``, and ``holes_filled`` and
        ``hole_area_filled`` (the object's holes filled as pinholes).
        """
        k_count = self.n_objects
        counts = np.zeros((3, k_count), dtype=np.int64)
        np.add.at(counts, (self.status, self.objects), 1)
        removed = self.removed
        unprocessed = set(self.unprocessed)
        return [
            {
                "object": k,
                "area": float(self.object_areas[k]),
                "threshold_area": float(self.object_thresholds[k]),
                "spacing": float(self.object_spacings[k]),
                "root": int(self.roots[k]),
                "nodes": int(counts[:, k].sum()),
                "kept": int(counts[KEPT, k]),
                "restored": int(counts[RESTORED, k]),
                "pruned": int(counts[PRUNED, k]),
                "unprocessed": k in unprocessed,
                "holes_filled": int(removed.holes[k]),
                "hole_area_filled": float(removed.hole_area[k]),
            }
            for k in range(k_count)
        ]

    def to_networkx(self, *, kept_only=True):
        """Return the axis as a ``networkx.Graph`` (networkx is imported here, lazily).

        Nodes carry ``x``, ``y``, ``radius``, ``object`` and ``status``; edges carry
        ``gradient``, ``length`` and ``cycle``. The graph is :meth:`edges`: the tree
        segments (``cycle=False``, ``gradient`` from the parent to the child) and the edges
        that close a cycle around a hole (``cycle=True``, ``gradient`` from the lower id
        to the higher), so ``networkx.cycle_basis`` finds one cycle per hole.
        """
        try:
            import networkx as nx
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise MissingDependencyError(
                "to_networkx needs networkx: pip install 'medial-denoise[graph]'"
            ) from exc
        from ._graph import axis_edges, edge_gradients

        g = nx.Graph()
        ids = np.flatnonzero(self.kept) if kept_only else np.arange(len(self.radii))
        names = self.status_names
        for i in ids.tolist():
            g.add_node(
                i,
                x=float(self.centers[i, 0]),
                y=float(self.centers[i, 1]),
                radius=float(self.radii[i]),
                object=int(self.objects[i]),
                status=str(names[i]),
            )
        edges, is_cycle = axis_edges(
            self.parents, self.axis.cycle_edges, self.kept if kept_only else None
        )
        lengths = np.hypot(*(self.centers[edges[:, 0]] - self.centers[edges[:, 1]]).T)
        gradients = np.where(
            is_cycle,
            edge_gradients(self.centers, self.radii, edges),
            self.gradients[edges[:, 0]],
        )
        columns = (edges.tolist(), lengths.tolist(), gradients.tolist(), is_cycle.tolist())
        for (a, b), ln, gr, cyc in zip(*columns, strict=True):
            g.add_edge(b, a, gradient=gr, length=ln, cycle=cyc)
        return g


_AXIS_ARRAYS = (
    "samples",
    "sample_objects",
    "triangles",
    "neighbors",
    "centers",
    "radii",
    "clipped",
    "triangle_areas",
    "objects",
    "parents",
    "gradients",
    "subtree_areas",
    "protected",
    "cycle_edges",
    "roots",
    "object_areas",
)
