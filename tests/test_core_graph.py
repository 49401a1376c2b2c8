"""The axis as a graph: cycle edges, edges(), networkx cycles and branches that close at holes."""

import networkx as nx
import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_bench.holes import hole_points
from medial_denoise._graph import axis_edges, split_graph_branches
from medial_denoise._tree import depths
from medial_denoise.samples import load_sample


def square_with_holes(k):
    """A 120 x 60 square with `k` square holes of side 14 in a row."""
    holes = [shapely.box(15 + 35 * j, 23, 29 + 35 * j, 37).exterior.coords for j in range(k)]
    return shapely.Polygon(shapely.box(0, 0, 120, 60).exterior.coords, holes)


ANNULUS = shapely.Point(0, 0).buffer(50).difference(shapely.Point(0, 0).buffer(20))


def to_mask(poly, margin=4):
    """Pixels whose centre ``(x, y) = (col, row)`` lies in `poly`, translated to the grid."""
    x0, y0, x1, y1 = poly.bounds
    poly = shapely.affinity.translate(poly, margin - x0, margin - y0)
    rows, cols = np.mgrid[: int(y1 - y0) + 2 * margin, : int(x1 - x0) + 2 * margin]
    return shapely.contains_xy(poly, cols, rows)


CASES = {  # name: (make the input, its number of holes by construction)
    "holes-sample": (lambda: load_sample("holes"), 2),
    "annulus-polygon": (lambda: ANNULUS, 1),
    "annulus-mask": (lambda: to_mask(ANNULUS), 1),
    **{f"square-{k}-holes-polygon": ((lambda k=k: square_with_holes(k)), k) for k in (1, 2, 3)},
    **{
        f"square-{k}-holes-mask": ((lambda k=k: to_mask(square_with_holes(k))), k)
        for k in (1, 2, 3)
    },
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    make, built = CASES[request.param]
    shape = make()
    return shape, built, md.denoise(shape, threshold=0.0)


def test_cases_have_the_holes_they_are_built_with(case):
    shape, holes, _ = case
    assert len(hole_points(shape)) == holes


@pytest.mark.parametrize("threshold", [0.0, 0.005, 0.05])
def test_networkx_has_one_independent_cycle_per_hole(case, threshold):
    shape, holes, res0 = case
    res = res0 if threshold == 0 else md.denoise(shape, threshold=threshold)
    kept = len(hole_points(shape, threshold))  # holes smaller than the threshold are filled
    if threshold < 0.05:
        assert kept == holes  # all of them here; at 0.05 the 14 x 14 square holes go
    g = res.to_networkx()
    assert len(nx.cycle_basis(g)) == kept
    assert g.number_of_edges() - g.number_of_nodes() + nx.number_connected_components(g) == kept
    assert sum(c for _, _, c in g.edges(data="cycle")) == kept
    assert len(res.axis.cycle_edges) == kept


def branch_lines(res):
    return [shapely.LineString(res.centers[b]) for b in res.branches() if len(b) > 1]


def assert_faces_around_holes(faces, shape):
    """One face per hole of the input, each around exactly one hole."""
    points = hole_points(shape)
    assert len(faces) == len(points)
    inside = np.array([[face.contains(pt) for pt in points] for face in faces])
    assert (inside.sum(axis=0) == 1).all() and (inside.sum(axis=1) == 1).all()


# Along the straight sides of these polygons, four samples are often cocircular: the two
# triangles' circumcentres then differ by ~1e-15, the ring through them touches itself at
# that scale, and shapely.polygonize (which does not node) drops it as invalid.


@pytest.mark.parametrize("name", sorted(CASES))
def test_branch_lines_polygonize_to_one_ring_around_each_hole(name):
    shape = CASES[name][0]()
    faces = shapely.get_parts(shapely.polygonize(branch_lines(md.denoise(shape, threshold=0.0))))
    assert_faces_around_holes(faces, shape)


def test_noded_branch_lines_have_one_face_around_each_hole(case):
    shape, _, res = case
    noded = shapely.get_parts(shapely.node(shapely.MultiLineString(branch_lines(res))))
    faces = shapely.get_parts(shapely.polygonize(noded))
    tiny = shapely.area(faces) < 1e-9 * res.object_areas.sum()  # float-noise slivers
    assert_faces_around_holes(faces[~tiny], shape)


def test_every_edge_joins_nodes_whose_triangles_share_an_edge(case):
    _, _, res = case
    e = res.edges(kept_only=False)
    assert len(e) == res.axis.n_nodes - 1 + len(res.axis.cycle_edges)  # one object
    assert (res.axis.neighbors[e[:, 0]] == e[:, 1][:, None]).any(axis=1).all()
    assert (res.axis.neighbors[e[:, 1]] == e[:, 0][:, None]).any(axis=1).all()


def test_cycle_edges_are_sorted_pairs_off_the_tree(case):
    _, _, res = case
    c = res.axis.cycle_edges
    assert c.dtype == np.int64 and c.shape[1] == 2 and (c[:, 0] < c[:, 1]).all()
    assert np.array_equal(c, np.unique(c, axis=0))
    par = res.parents
    assert not ((par[c[:, 0]] == c[:, 1]) | (par[c[:, 1]] == c[:, 0])).any()
    assert res.protected[c.ravel()].all()
    every = res.edges(kept_only=False)
    np.testing.assert_array_equal(every[-len(c) :], c)
    np.testing.assert_array_equal(every[: -len(c)], res.segments(kept_only=False))


def test_branches_cover_every_kept_edge_once(case):
    _, _, res = case
    branches = res.branches()
    got = sorted(tuple(sorted(p)) for b in branches for p in zip(b[:-1], b[1:], strict=True))
    want = sorted(tuple(sorted(p)) for p in res.edges().tolist())
    assert got == want
    g = res.to_networkx()
    for b in branches:
        assert all(g.degree(v) == 2 and res.parents[v] >= 0 for v in b[1:-1].tolist())
        assert all(g.degree(v) != 2 or res.parents[v] < 0 for v in (b[0], b[-1]))


def test_graph_exports_are_deterministic(case):
    shape, _, res = case
    again = md.denoise(shape, threshold=0.0)
    np.testing.assert_array_equal(res.axis.cycle_edges, again.axis.cycle_edges)
    np.testing.assert_array_equal(res.edges(), again.edges())
    a, b = res.branches(), again.branches()
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_shapes_without_holes_have_no_cycle_edges_and_tree_branches():
    res = md.denoise(load_sample("pencil"))
    assert res.axis.cycle_edges.shape == (0, 2)
    np.testing.assert_array_equal(res.edges(), res.segments())
    for b in res.branches():
        assert (res.parents[b[1:]] == b[:-1]).all()  # from the root side outwards


def test_pruned_ends_drop_their_edges():
    res = md.denoise(load_sample("holes"))
    e = res.edges()
    assert res.kept[e].all() and len(e) < len(res.edges(kept_only=False))


# --- the graph kernels on small hand-made and random graphs ------------------------------


def test_split_graph_branches_by_hand():
    # Two triangles 0-1-2 and 2-3-4 sharing node 2, a tail 4-5, and a bare ring 6..9.
    e = np.array([[0, 1], [1, 2], [0, 2], [2, 3], [3, 4], [2, 4], [4, 5], [6, 7], [7, 8], [8, 9],
                  [6, 9]])  # fmt: skip
    depth = np.array([0, 1, 1, 2, 2, 3, 0, 1, 2, 1])
    stops = np.zeros(11, dtype=bool)
    stops[0] = True
    sel = np.ones(11, dtype=bool)  # node 10 has no edge
    got = [b.tolist() for b in split_graph_branches(e, sel, stops=stops, depth=depth)]
    assert got == [[0, 1, 2], [0, 2], [2, 3, 4], [2, 4], [4, 5], [6, 7, 8, 9, 6], [10]]
    sel[[1, 10]] = False  # without node 1 the first triangle is a path 0-2
    got = [b.tolist() for b in split_graph_branches(e, sel, stops=stops, depth=depth)]
    assert got == [[0, 2], [2, 3, 4], [2, 4], [4, 5], [6, 7, 8, 9, 6]]


def test_split_graph_branches_ring_through_a_root_starts_and_ends_there():
    e = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    stops = np.array([False, False, True, False])
    got = split_graph_branches(e, np.ones(4, bool), stops=stops, depth=np.array([2, 1, 0, 1]))
    assert [b.tolist() for b in got] == [[2, 1, 0, 3, 2]]


def random_graph(n, extra, seed):
    """A random forest on `n` shuffled ids plus `extra` random non-tree edges."""
    rng = np.random.default_rng(seed)
    par = (rng.random(n) * np.arange(n)).astype(np.int64)
    par[(np.arange(n) == 0) | (rng.random(n) < 0.05)] = -1
    perm = rng.permutation(n)
    parents = np.full(n, -1)
    parents[perm[par >= 0]] = perm[par[par >= 0]]
    pairs = np.sort(rng.integers(0, n, size=(extra, 2)), axis=1)
    pairs = np.unique(pairs[pairs[:, 0] != pairs[:, 1]], axis=0)
    child = np.flatnonzero(parents >= 0)
    tree = {tuple(sorted(p)) for p in zip(child.tolist(), parents[child].tolist(), strict=True)}
    cycle = np.array([p for p in pairs.tolist() if tuple(p) not in tree], dtype=np.int64)
    return parents, cycle.reshape(-1, 2)


@pytest.mark.parametrize("extra", [0, 3, 40])
@pytest.mark.parametrize("seed", range(6))
def test_split_graph_branches_covers_every_edge_once(seed, extra):
    parents, cycle = random_graph(60, extra, seed)
    sel = np.random.default_rng(seed).random(60) < 0.9
    edges, is_cycle = axis_edges(parents, cycle, sel)
    assert is_cycle.sum() == sel[cycle].all(axis=1).sum()
    g = nx.Graph()
    g.add_nodes_from(np.flatnonzero(sel).tolist())
    g.add_edges_from(edges.tolist())
    depth = depths(parents)
    branches = split_graph_branches(edges, sel, stops=parents < 0, depth=depth)
    got = sorted(tuple(sorted(p)) for b in branches for p in zip(b[:-1], b[1:], strict=True))
    assert got == sorted(tuple(sorted(p)) for p in g.edges)
    assert sorted(b[0] for b in branches if len(b) == 1) == sorted(nx.isolates(g))
    for b in branches:
        assert sel[b].all()
        inner = b[1:-1]
        assert all(g.degree(v) == 2 and parents[v] >= 0 for v in inner.tolist())
        if len(b) > 1 and b[0] != b[-1]:
            assert depth[b[0]] <= depth[b[-1]]
            assert all(g.degree(v) != 2 or parents[v] < 0 for v in (b[0], b[-1]))
    if extra == 0:  # a whole forest: every branch runs from parent to child
        every, _ = axis_edges(parents, cycle)
        for b in split_graph_branches(every, np.ones(60, bool), stops=parents < 0, depth=depth):
            assert (parents[b[1:]] == b[:-1]).all()
