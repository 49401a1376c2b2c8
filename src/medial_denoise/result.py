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
from dataclasses import dataclass, field

import numpy as np

from ._arrays import read_only

__all__ = ["DenoiseOptions", "DenoiseResult", "STATUS_NAMES", "PRUNED", "KEPT", "RESTORED"]

PRUNED, KEPT, RESTORED = 0, 1, 2
#: Status names indexed by the integer codes in :attr:`DenoiseResult.status`.
STATUS_NAMES = ("pruned", "kept", "restored")


@dataclass(frozen=True)
class DenoiseOptions:
    """The options a result was computed with (see :func:`medial_denoise.denoise`).

    Attributes
    ----------
    threshold : float or None
        Pruning threshold as a fraction of each object's area, or None.
    threshold_area : float or None
        Pruning threshold as an absolute area in input units squared, or None.
        Exactly one of `threshold` and `threshold_area` is set.
    restore : bool
        Whether feature restoration ran after pruning.
    spacing : float or None
        Boundary sample spacing asked for; None means the default (1 pixel for masks,
        ``sqrt(area) / 100`` of each object for geometries).
    connectivity : {1, 2}
        Mask connectivity of the objects (1: edge contacts only, 2: diagonal contacts too).
    direction : {'stretch', 'segment'}
        How branch angles are measured during restoration.
    gradient : {'segment', 'stretch'}
        How restoration gradients are measured: single segments or over a stretch.
    tolerance : float
        Slack added to the largest gradient during restoration (0 is the paper's rule).
    circle_tolerance : float or None
        Largest distance between a circle and its polygon in the output geometry; None means
        ``spacing / 10``.
    """

    threshold: float | None = None
    threshold_area: float | None = None
    restore: bool = True
    spacing: float | None = None
    connectivity: int = 2
    direction: str = "stretch"
    gradient: str = "segment"
    tolerance: float = 0.2
    circle_tolerance: float | None = None

    def as_dict(self):
        """Return the options as a plain JSON-serialisable dict."""
        return {
            "threshold": self.threshold,
            "threshold_area": self.threshold_area,
            "restore": self.restore,
            "spacing": self.spacing,
            "connectivity": self.connectivity,
            "direction": self.direction,
            "gradient": self.gradient,
            "tolerance": self.tolerance,
            "circle_tolerance": self.circle_tolerance,
        }


@dataclass(frozen=True, eq=False)
class DenoiseResult:
    """The denoised medial axis and shape of one input.

    All arrays are read-only. Node arrays have length ``N``; object arrays length ``K``.

    Attributes
    ----------
    centers : (N, 2) ndarray of float
        Circle centres ``(x, y)``.
    radii : (N,) ndarray of float
        Circle radii.
    triangle_areas : (N,) ndarray of float
        Area of each node's Delaunay triangle.
    subtree_areas : (N,) ndarray of float
        Significance: summed triangle area of the node's subtree in the unpruned tree.
    parents : (N,) ndarray of int
        Parent node id in the traversal tree, -1 at a root.
    objects : (N,) ndarray of int
        Object index of each node.
    status : (N,) ndarray of uint8
        ``PRUNED`` (0), ``KEPT`` (1) or ``RESTORED`` (2); names in ``STATUS_NAMES``.
    gradients : (N,) ndarray of float
        Axial gradient ``(r_node - r_parent) / |x_node - x_parent|`` of the segment from the
        parent to the node; 0 at roots and on zero-length segments.
    protected : (N,) ndarray of bool
        Nodes on a cycle around a hole, or on the path from the root to one: never pruned.
    triangles : (N, 3) ndarray of int
        Each node's triangle as indices into `samples`.
    samples : (S, 2) ndarray of float
        All boundary samples ``(x, y)``.
    sample_objects : (S,) ndarray of int
        Object index of each sample.
    loops : tuple of tuple of (M, 2) ndarray
        Per object, its sampled boundary loops: the outer loop first, then the holes.
    object_areas : (K,) ndarray of float
        Area of each object (of its sampled boundary polygon).
    object_thresholds : (K,) ndarray of float
        The absolute area threshold applied to each object.
    object_spacings : (K,) ndarray of float
        The boundary sample spacing used for each object.
    roots : (K,) ndarray of int
        Root node (largest circle) of each object; -1 for an object kept as it is.
    unprocessed : tuple of int
        Objects too small to triangulate, kept unchanged in the reconstruction.
    mask : (H, W) ndarray of bool or None
        For mask input, the reconstruction on the input grid: a pixel is set exactly when its
        centre lies in a circle of the kept axis. None for geometry input.
    options : DenoiseOptions
        The options used.
    neighbors : (N, 3) ndarray of int
        For each node, the nodes of the triangles across its three edges (edge ``i`` is
        opposite vertex ``i``), or -1 where there is none (boundary, exterior, degenerate).
    """

    centers: np.ndarray
    radii: np.ndarray
    triangle_areas: np.ndarray
    subtree_areas: np.ndarray
    parents: np.ndarray
    objects: np.ndarray
    status: np.ndarray
    gradients: np.ndarray
    protected: np.ndarray
    triangles: np.ndarray
    samples: np.ndarray
    sample_objects: np.ndarray
    loops: tuple
    object_areas: np.ndarray
    object_thresholds: np.ndarray
    object_spacings: np.ndarray
    roots: np.ndarray
    unprocessed: tuple
    mask: np.ndarray | None
    options: DenoiseOptions
    neighbors: np.ndarray
    _geometry_factory: object = field(default=None, repr=False)

    def __post_init__(self):
        for name in (
            "centers",
            "radii",
            "triangle_areas",
            "subtree_areas",
            "parents",
            "objects",
            "status",
            "gradients",
            "protected",
            "triangles",
            "samples",
            "sample_objects",
            "object_areas",
            "object_thresholds",
            "object_spacings",
            "roots",
            "neighbors",
        ):
            object.__setattr__(self, name, read_only(getattr(self, name), copy=False))
        if self.mask is not None:
            object.__setattr__(self, "mask", read_only(self.mask, copy=False))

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
        return self._geometry_factory(self)

    def segments(self, *, kept_only=True):
        """Return the axial segments as ``(child, parent)`` node id pairs.

        Parameters
        ----------
        kept_only : bool, optional
            Only segments whose both ends are on the kept axis (default), else all.

        Returns
        -------
        (E, 2) ndarray of int
        """
        child = np.flatnonzero(self.parents >= 0)
        if kept_only:
            child = child[self.kept[child]]
        return np.column_stack([child, self.parents[child]])

    def branches(self, *, kept_only=True):
        """Split the (kept) axis into branches between branch, end and root nodes.

        Returns
        -------
        list of (L,) ndarray of int
            Node ids of each branch, from the end nearer the root outwards. Each branch
            starts at the root or a branch node and ends at an end node or a branch node.
        """
        from ._tree import split_branches

        sel = self.kept if kept_only else np.ones(len(self.parents), dtype=bool)
        return split_branches(self.parents, sel)

    def object_summary(self):
        """Return per-object summary figures as a list of dicts (JSON-serialisable)."""
        out = []
        for k in range(self.n_objects):
            on = self.objects == k
            st = self.status[on]
            out.append(
                {
                    "object": k,
                    "area": float(self.object_areas[k]),
                    "threshold_area": float(self.object_thresholds[k]),
                    "spacing": float(self.object_spacings[k]),
                    "root": int(self.roots[k]),
                    "nodes": int(on.sum()),
                    "kept": int((st == KEPT).sum()),
                    "restored": int((st == RESTORED).sum()),
                    "pruned": int((st == PRUNED).sum()),
                    "unprocessed": k in self.unprocessed,
                }
            )
        return out

    def to_networkx(self, *, kept_only=True):
        """Return the axis as a ``networkx.Graph`` (networkx is imported here, lazily).

        Nodes carry ``x``, ``y``, ``radius``, ``object`` and ``status``; edges carry
        ``gradient`` and ``length``.
        """
        try:
            import networkx as nx
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError(
                "to_networkx needs networkx: pip install 'medial-denoise[graph]'"
            ) from exc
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
        seg = self.segments(kept_only=kept_only)
        lengths = np.hypot(*(self.centers[seg[:, 0]] - self.centers[seg[:, 1]]).T)
        for (c, p), ln in zip(seg.tolist(), lengths.tolist(), strict=True):
            g.add_edge(p, c, gradient=float(self.gradients[c]), length=ln)
        return g
