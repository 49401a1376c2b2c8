"""The unpruned medial axis: interior Delaunay triangles, their circles, and the traversal tree.

Each object's samples are triangulated on their own (scipy / Qhull). A triangle is *interior*
when its centroid lies inside the object's sampled polygon (holes excluded). Every interior
triangle is a *node*; its circumcircle is one circle of the union of circles. Two nodes are
*neighbours* when their triangles share an edge. The neighbour graph of an object is traversed
breadth-first from its largest circle (the *root*); edges the traversal does not use close
cycles around holes, and every node on such a cycle, or on the path from the root to one, is
*protected*.

Degenerate triangles, which pixel contours produce in numbers:

- *flat* triangles (zero area up to rounding, from collinear samples) are not nodes; each is
  merged into the triangle across its longest edge so that the graph stays connected;
- a *sliver* is an obtuse interior triangle whose circumcentre lies outside the object (along
  a nearly straight boundary its circle is huge and mostly outside): its circle is replaced by
  the triangle's smallest enclosing circle, centred on its longest edge;
- coincident circumcentres give zero-length segments, whose gradient is 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from ._arrays import freeze_arrays
from ._tree import preorder_sizes, subtree_sums
from .boundary import Boundary, sample_boundary

__all__ = ["Axis", "build_axis"]

#: A triangle is flat when twice its area is below this times its longest edge squared.
FLAT_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class Axis:
    """The unpruned axis of every object of one input (``N`` nodes, ``S`` samples, ``K`` objects).

    Attributes
    ----------
    boundary : Boundary
        The sampled boundary the axis was built from.
    samples : (S, 2) ndarray of float
        All samples, object after object.
    sample_objects : (S,) ndarray of int
        Object of each sample.
    triangles : (N, 3) ndarray of int
        Vertex indices (into `samples`) of each node's triangle.
    neighbors : (N, 3) ndarray of int
        Node across the edge opposite each vertex, -1 where there is none (the boundary, an
        exterior triangle or a flat one).
    centers : (N, 2) ndarray of float
        Circle centres.
    radii : (N,) ndarray of float
        Circle radii.
    clipped : (N,) ndarray of bool
        Slivers whose circumcircle was replaced by their smallest enclosing circle.
    triangle_areas : (N,) ndarray of float
        Triangle areas.
    objects : (N,) ndarray of int
        Object of each node.
    parents : (N,) ndarray of int
        Parent in the breadth-first tree, -1 at roots.
    gradients : (N,) ndarray of float
        Axial gradient of the segment from the parent to the node (0 at roots and on
        zero-length segments).
    subtree_areas : (N,) ndarray of float
        Summed triangle area of each node's subtree.
    protected : (N,) ndarray of bool
        Nodes on a cycle around a hole or on the path from the root to one.
    cycle_edges : (C, 2) ndarray of int
        The graph edges the traversal tree does not use, as node id pairs ``(a, b)`` with
        ``a < b``, sorted: each closes one cycle around a hole. The axis as a graph is the
        tree (``parents``) plus these edges.
    roots : (K,) ndarray of int
        Root of each object's tree, -1 for an object that could not be triangulated.
    object_areas : (K,) ndarray of float
        Area of each object's sampled polygon.
    unprocessed : tuple of int
        Objects that could not be triangulated (fewer than three non-collinear samples).

    Examples
    --------
    A 20 x 50 pixel rectangle: one object, circles up to half its width across.

    >>> import numpy as np
    >>> import medial_denoise as md
    >>> mask = np.zeros((40, 60), dtype=bool)
    >>> mask[10:30, 5:55] = True
    >>> axis = md.build_axis(mask)
    >>> axis.n_nodes, axis.centers.shape, axis.roots.shape
    (137, (137, 2), (1,))
    >>> round(float(axis.radii.max()), 2), round(float(axis.object_areas[0]))
    (10.01, 999)
    """

    boundary: Boundary
    samples: np.ndarray
    sample_objects: np.ndarray
    triangles: np.ndarray
    neighbors: np.ndarray
    centers: np.ndarray
    radii: np.ndarray
    clipped: np.ndarray
    triangle_areas: np.ndarray
    objects: np.ndarray
    parents: np.ndarray
    gradients: np.ndarray
    subtree_areas: np.ndarray
    protected: np.ndarray
    cycle_edges: np.ndarray
    roots: np.ndarray
    object_areas: np.ndarray
    unprocessed: tuple
    preorder: np.ndarray
    position: np.ndarray
    sizes: np.ndarray

    def __post_init__(self):
        freeze_arrays(self)

    def __setstate__(self, state):
        self.__dict__.update(state)
        freeze_arrays(self)

    @property
    def n_nodes(self):
        """int: Number of nodes ``N``."""
        return len(self.radii)

    def children_counts(self, selection=None):
        """Number of children of each node, counting only selected children if given."""
        child = np.flatnonzero(self.parents >= 0)
        if selection is not None:
            child = child[selection[child]]
        return np.bincount(self.parents[child], minlength=self.n_nodes)


def _object_polygon(loops):
    """The prepared polygon of an object's loops (repaired if invalid), and its validity."""
    if len(loops) > 1:  # all rings in one call: the Polygon constructor makes each in Python
        rings = shapely.linearrings(np.concatenate(loops), indices=_loop_ids(loops))
        poly = shapely.polygons(rings, indices=np.zeros(len(loops), dtype=np.int64))[0]
    else:
        poly = shapely.Polygon(loops[0])
    valid = bool(poly.is_valid)
    if not valid:
        poly = shapely.make_valid(poly)
    shapely.prepare(poly)
    return poly, valid


def _loop_ids(loops):
    lengths = np.fromiter(map(len, loops), dtype=np.int64, count=len(loops))
    return np.repeat(np.arange(len(loops)), lengths)


#: Objects with more holes than this are tested hole by hole (see :class:`_Inside`).
GROUPED_HOLES = 32


class _Inside:
    """``shapely.contains_xy(poly, x, y)`` for the prepared polygon of one object's loops.

    A point-in-polygon query of GEOS counts the crossings of a ray with every edge at the
    point's height: on an object with many holes that is every hole across the object, so
    the cost grows with the object's width. For a valid polygon with more than
    ``GROUPED_HOLES`` holes, a point is inside exactly when it is inside the outer loop and
    on or inside no hole (holes are disjoint and within the outer loop); each point is tested
    against the outer loop and, exactly (GEOS), against the few holes whose bounding box
    holds it, found on a grid. Same answers, with work proportional to the points.
    """

    def __init__(self, loops, poly, valid):
        self.poly = poly
        self.grouped = valid and len(loops) - 1 > GROUPED_HOLES
        if self.grouped:
            self.shell = shapely.Polygon(loops[0])
            shapely.prepare(self.shell)
            holes = loops[1:]
            flat = np.concatenate(holes)
            ids = _loop_ids(holes)
            self.holes = shapely.polygons(shapely.linearrings(flat, indices=ids))
            starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
            self.lo = np.minimum.reduceat(flat, starts)
            self.hi = np.maximum.reduceat(flat, starts)
            self.origin = self.lo.min(axis=0)
            extent = (self.hi - self.lo).max(axis=1)
            self.cell = float(max(np.median(extent), np.finfo(float).tiny))

    def __call__(self, x, y):
        if not self.grouped:
            return shapely.contains_xy(self.poly, x, y)
        return shapely.contains_xy(self.shell, x, y) & ~self._in_holes(x, y)

    def _cells(self, xy, top=None):
        """Grid cell of each point; with `top`, -1 for points outside cells 0..top."""
        f = np.floor((xy - self.origin) / self.cell)
        if top is None:
            return f.astype(np.int64)
        ok = ((f >= 0) & (f <= top)).all(axis=1)
        return np.where(ok[:, None], f, -1).astype(np.int64)

    def _in_holes(self, x, y):
        """Whether each point is on or inside a hole."""
        out = np.zeros(len(x), dtype=bool)
        c0, c1 = self._cells(self.lo), self._cells(self.hi)
        span = c1 - c0 + 1
        ncol = int(c1[:, 1].max()) + 2
        # Every (hole, cell) pair of each hole's bounding box, as a cell key.
        count = span[:, 0] * span[:, 1]
        hole = np.repeat(np.arange(len(count)), count)
        k = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
        cx = c0[hole, 0] + k // span[hole, 1]
        cy = c0[hole, 1] + k % span[hole, 1]
        key = cx * ncol + cy
        pts = np.column_stack([x, y])
        pc = self._cells(pts, top=c1.max(axis=0))
        pkey = np.where(pc[:, 0] >= 0, pc[:, 0] * ncol + pc[:, 1], -1)
        order = np.argsort(pkey, kind="stable")
        sk = pkey[order]
        a, b = np.searchsorted(sk, key, "left"), np.searchsorted(sk, key, "right")
        n = b - a
        h = np.repeat(hole, n)
        p = order[np.repeat(a - np.cumsum(n) + n, n) + np.arange(int(n.sum()))]
        box = ((pts[p] >= self.lo[h]) & (pts[p] <= self.hi[h])).all(axis=1)
        p, h = p[box], h[box]
        hit = shapely.intersects_xy(self.holes[h], x[p], y[p])
        out[p[hit]] = True
        return out


#: An object whose mean width ``2 * area / perimeter`` is below this fraction of its sample
#: spacing is kept as it is: its samples are nearly collinear, which makes Qhull's run time
#: explode (a 3600 x 6 needle: minutes) for an axis that would be meaningless anyway.
THIN_FRACTION = 0.25


def _too_thin(boundary):
    """Per object, whether it is too thin for its spacing to triangulate (``THIN_FRACTION``)."""
    polys = np.asarray(boundary.polygons, dtype=object)
    if len(polys) == 0:
        return np.zeros(0, dtype=bool)
    area, length = shapely.area(polys), shapely.length(polys)
    with np.errstate(invalid="ignore", divide="ignore"):
        width = np.where(length > 0, 2.0 * area / length, 0.0)
    return width < THIN_FRACTION * np.asarray(boundary.spacings, dtype=np.float64)


#: Objects farther from the origin than this many times their extent are triangulated
#: about a corner of their own (Qhull works in absolute coordinates and collapses them).
FAR_FROM_ORIGIN = 16.0


def _triangulate(pts):
    """Delaunay triangulation of `pts`, or None if Qhull cannot make one.

    An object far from the origin compared with its size (a small island in projected
    coordinates, ~1e6 feet away) is moved to the origin first, by a whole-number offset so
    that the move is exact; Qhull on the raw coordinates silently loses most triangles. An
    object narrower than a unit that is still far from its corner after that move (a shape
    1e-5 wide at x = 0.5) is moved on by a multiple of a power of two below its extent,
    which is exact too (Sterbenz: the result is smaller than the coordinate).
    """
    from scipy.spatial import Delaunay, QhullError

    if len(pts) < 3:
        return None
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    extent = float((hi - lo).max())
    if np.abs(lo).max() > FAR_FROM_ORIGIN * max(extent, 1e-300):
        pts = pts - np.floor(lo)
        lo = lo - np.floor(lo)  # the new corner, in [0, 1)
        far = lo > FAR_FROM_ORIGIN * extent
        if far.any() and extent > 0:
            step = 2.0 ** np.floor(np.log2(extent))
            pts = pts - np.where(far, np.floor(lo / step) * step, 0.0)
    try:
        return Delaunay(pts)
    except QhullError:
        return None


def _circles(P):
    """Circumcentres and radii of triangles ``P`` of shape (T, 3, 2), relative to vertex 0."""
    b = P[:, 1] - P[:, 0]
    c = P[:, 2] - P[:, 0]
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    bb = (b**2).sum(1)
    cc = (c**2).sum(1)
    ux = (c[:, 1] * bb - b[:, 1] * cc) / d
    uy = (b[:, 0] * cc - c[:, 0] * bb) / d
    u = np.column_stack([ux, uy])
    return P[:, 0] + u, np.hypot(ux, uy)


def _enclosing_circles(P):
    """Smallest enclosing circle of obtuse (or right) triangles: the longest edge's circle."""
    e = np.stack([P[:, 2] - P[:, 1], P[:, 0] - P[:, 2], P[:, 1] - P[:, 0]], axis=1)
    L = np.hypot(e[..., 0], e[..., 1])
    i = np.argmax(L, axis=1)
    rows = np.arange(len(P))
    a = P[rows, (i + 1) % 3]
    b = P[rows, (i + 2) % 3]
    return 0.5 * (a + b), 0.5 * L[rows, i]


#: Neighbouring circles whose centres are closer than this times their radius are one circle.
COINCIDENT_TOLERANCE = 1e-9


def _merge_coincident_centres(centers, radii, edges):
    """Give neighbours that are one circle (four cocircular samples) one centre, in place.

    The two triangles of a cocircular quadrilateral have the same circumcircle, but their
    centres, computed from different vertices, differ by rounding (~1e-15). An axis through
    them then touches itself at that scale, which ``shapely.polygonize`` refuses. Each such
    group takes the centre and radius of its lowest node.
    """
    if len(edges) == 0:
        return
    a, b = np.minimum(edges[:, 0], edges[:, 1]), np.maximum(edges[:, 0], edges[:, 1])
    d = np.hypot(*(centers[a] - centers[b]).T)
    close = d <= COINCIDENT_TOLERANCE * np.maximum(radii[a], radii[b])
    if not close.any():
        return
    rep = np.arange(len(radii))
    a, b = a[close], b[close]
    for _ in range(64):  # lowest node of each group, by repeated min over the close pairs
        low = np.minimum(rep[a], rep[b])
        nxt = rep.copy()
        np.minimum.at(nxt, a, low)
        np.minimum.at(nxt, b, low)
        nxt = nxt[nxt]
        if np.array_equal(nxt, rep):
            break
        rep = nxt
    moved = rep != np.arange(len(radii))
    centers[moved] = centers[rep[moved]]
    radii[moved] = radii[rep[moved]]


def _object_triangles(loops, offset):
    """Interior triangles of one object, with flats merged; None if it cannot be triangulated."""
    pts = np.concatenate(loops)
    tri = _triangulate(pts)
    if tri is None:
        return None
    simp = tri.simplices
    nb = tri.neighbors
    P = pts[simp]
    e = np.stack([P[:, 2] - P[:, 1], P[:, 0] - P[:, 2], P[:, 1] - P[:, 0]], axis=1)
    L2 = (e**2).sum(-1)
    a2 = e[:, 2, 0] * (-e[:, 1, 1]) - e[:, 2, 1] * (-e[:, 1, 0])  # (p1-p0) x (p2-p0)
    flat = np.abs(a2) <= FLAT_TOLERANCE * L2.max(axis=1)
    poly, valid = _object_polygon(loops)
    contains = _Inside(loops, poly, valid)
    cen = P.mean(axis=1)
    inside = contains(cen[:, 0], cen[:, 1]) & ~flat
    # Merge each flat triangle into the triangle across its longest edge (chains resolved).
    rep = np.arange(len(simp))
    host = nb[np.arange(len(simp)), np.argmax(L2, axis=1)]
    fl = np.flatnonzero(flat)
    rep[fl] = host[fl]
    for _ in range(64):
        bad = rep >= 0
        nxt = rep.copy()
        nxt[bad] = rep[rep[bad]]
        if np.array_equal(nxt, rep):
            break
        rep = nxt
    rep[rep >= 0] = np.where(flat[rep[rep >= 0]], -1, rep[rep >= 0])  # flat cycles: drop
    interior = inside.copy()
    ok = rep >= 0
    interior[ok] = inside[rep[ok]]
    interior[~ok] = False
    nodes = np.flatnonzero(inside)
    node_of = -np.ones(len(simp), dtype=np.int64)
    node_of[nodes] = np.arange(len(nodes))
    # Graph edges through shared edges; a flat triangle stands for its host.
    t = np.repeat(np.arange(len(simp)), 3)
    u = nb.ravel()
    keep = interior[t] & (u >= 0)
    keep[keep] = interior[u[keep]]
    a = node_of[rep[t[keep]]]
    b = node_of[rep[u[keep]]]
    sel = a != b
    edges = np.column_stack([a[sel], b[sel]])
    # Direct neighbours for reconstruction: flats and exterior triangles are no neighbour.
    nbn = np.where(nb >= 0, node_of[np.maximum(nb, 0)], -1)[nodes]
    centers, radii = _circles(P[nodes])
    # Only an obtuse triangle's circle can be much larger than the triangle; an acute one's
    # circumradius is at most its longest edge over sqrt(3), and its smallest enclosing
    # circle is the circumcircle itself.
    l2 = L2[nodes]
    obtuse = 2 * l2.max(axis=1) > l2.sum(axis=1)
    clipped = obtuse & ~contains(centers[:, 0], centers[:, 1])
    if clipped.any():
        cc, rr = _enclosing_circles(P[nodes[clipped]])
        centers[clipped] = cc
        radii[clipped] = rr
    _merge_coincident_centres(centers, radii, edges)
    return {
        "triangles": simp[nodes] + offset,
        "neighbors": nbn,
        "centers": centers,
        "radii": radii,
        "clipped": clipped,
        "areas": 0.5 * np.abs(a2[nodes]),
        "edges": edges,
        "area": float(poly.area),
    }


def build_axis(shape, *, spacing=None, connectivity=2):
    """Build the unpruned medial axis of every object of `shape`.

    Parameters
    ----------
    shape : Boundary or anything :func:`sample_boundary` accepts
        The input; it is sampled first unless it is a Boundary already.
    spacing, connectivity
        Passed to :func:`sample_boundary` when `shape` is not a Boundary.

    Returns
    -------
    Axis

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((20, 30), dtype=bool)
    >>> mask[5:15, 5:25] = True
    >>> axis = build_axis(mask)
    >>> bool((axis.radii < 6).all()), int((axis.parents < 0).sum())
    (True, 1)
    """
    boundary = sample_boundary(shape, spacing=spacing, connectivity=connectivity)
    parts, sample_parts, sample_obj, unprocessed = [], [], [], []
    offset = 0
    object_areas = np.zeros(boundary.n_objects)
    thin = _too_thin(boundary)
    for k, loops in enumerate(boundary.loops):
        pts = np.concatenate(loops)
        sample_parts.append(pts)
        sample_obj.append(np.full(len(pts), k))
        res = None if thin[k] else _object_triangles(loops, offset)
        if res is None or len(res["radii"]) == 0:
            unprocessed.append(k)
            object_areas[k] = boundary.polygons[k].area
            parts.append(None)
        else:
            object_areas[k] = res["area"]
            parts.append(res)
        offset += len(pts)
    return _assemble(boundary, parts, sample_parts, sample_obj, object_areas, unprocessed)


def _assemble(boundary, parts, sample_parts, sample_obj, object_areas, unprocessed):
    good = [(k, p) for k, p in enumerate(parts) if p is not None]
    sizes = [len(p["radii"]) for _, p in good]
    starts = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    n = int(starts[-1])

    def cat(key, empty):
        return np.concatenate([p[key] for _, p in good]) if good else empty

    triangles = cat("triangles", np.zeros((0, 3), np.int64))
    neighbors = (
        np.concatenate(
            [
                np.where(p["neighbors"] >= 0, p["neighbors"] + s, -1)
                for (_, p), s in zip(good, starts, strict=False)
            ]
        )
        if good
        else np.zeros((0, 3), np.int64)
    )
    centers = cat("centers", np.zeros((0, 2)))
    radii = cat("radii", np.zeros(0))
    clipped = cat("clipped", np.zeros(0, bool))
    areas = cat("areas", np.zeros(0))
    objects = np.repeat([k for k, _ in good], sizes).astype(np.int64)
    edges = (
        np.concatenate([p["edges"] + s for (_, p), s in zip(good, starts, strict=False)])
        if good
        else np.zeros((0, 2), np.int64)
    )
    # One root per object: its largest circle (lowest id on ties).
    roots = -np.ones(len(parts), dtype=np.int64)
    for (k, _), s, m in zip(good, starts, sizes, strict=False):
        roots[k] = s + int(np.argmax(radii[s : s + m]))
    # Only an object whose own polygon has a hole has cycles; any other cycle of its
    # neighbour graph comes from triangles that do not follow its boundary (a sliver of
    # the outside between two near edges, left out of the kept triangles; or a sampled
    # ring crossing itself at a thin notch): it is cut for good, not protected.
    polys = np.asarray(boundary.polygons, dtype=object)
    has_hole = shapely.get_num_interior_rings(polys) > 0 if len(polys) else np.zeros(0, bool)
    holed = has_hole[objects]
    parents, gradients, protected, (order, position, size), cycle_edges = _traverse(
        n, edges, roots[roots >= 0], centers, radii, holed
    )
    subtree = subtree_sums(areas, order, position, size)
    samples = np.concatenate(sample_parts) if sample_parts else np.zeros((0, 2))
    return Axis(
        boundary=boundary,
        samples=samples,
        sample_objects=np.concatenate(sample_obj).astype(np.int64),
        triangles=triangles,
        neighbors=neighbors,
        centers=centers,
        radii=radii,
        clipped=clipped,
        triangle_areas=areas,
        objects=objects,
        parents=parents,
        gradients=gradients,
        subtree_areas=subtree,
        protected=protected,
        cycle_edges=cycle_edges,
        roots=roots,
        object_areas=object_areas,
        unprocessed=tuple(unprocessed),
        preorder=order,
        position=position,
        sizes=size,
    )


def _traverse(n, edges, roots, centers, radii, holed):
    """Breadth-first forest over the neighbour graph from `roots` through a virtual node.

    `holed` tells, per node, whether its object has a hole: only there are non-tree edges
    kept as cycle edges and protected.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    a = np.concatenate([edges[:, 0], np.full(len(roots), n)])
    b = np.concatenate([edges[:, 1], roots])
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(n + 1, n + 1)).tocsr()
    graph = graph + graph.T
    _, pred = breadth_first_order(graph, n, directed=False, return_predecessors=True)
    parents = pred[:n].astype(np.int64)
    parents[parents == n] = -1
    unreached = np.flatnonzero(parents < 0)
    unreached = unreached[~np.isin(unreached, roots)]
    if len(unreached):
        # Pieces not connected to their object's root become trees of their own.
        # Each gets its largest circle (lowest id on ties) as root, by component label.
        _, comp = connected_components(graph[:n, :n], directed=False)
        members = np.flatnonzero(np.isin(comp, comp[unreached]))
        members = members[np.lexsort((members, -radii[members], comp[members]))]
        first = np.concatenate([[True], comp[members[1:]] != comp[members[:-1]]])
        return _traverse(n, edges, np.concatenate([roots, members[first]]), centers, radii, holed)
    child = np.flatnonzero(parents >= 0)
    gradients = np.zeros(n)
    d = np.hypot(*(centers[child] - centers[parents[child]]).T)
    dr = radii[child] - radii[parents[child]]
    nz = d > 1e-12 * radii[child]  # relative, so that the gradients do not depend on scale
    gradients[child[nz]] = dr[nz] / d[nz]
    # Non-tree edges close cycles: protect their ends and every ancestor of them.
    tree = np.zeros(len(edges), dtype=bool)
    if len(edges):
        e0, e1 = edges[:, 0], edges[:, 1]
        tree = (parents[e0] == e1) | (parents[e1] == e0)
    # Each cycle edge is listed once per direction (and again through merged flats).
    cycle = np.unique(np.sort(edges[~tree], axis=1), axis=0).reshape(-1, 2).astype(np.int64)
    cycle = cycle[holed[cycle[:, 0]]] if len(cycle) else cycle
    marks = np.zeros(n)
    marks[cycle.ravel()] = 1.0
    orders = preorder_sizes(parents)
    protected = subtree_sums(marks, *orders) > 0
    return parents, gradients, protected, orders, cycle
