import numpy as np
import pytest

from medial_denoise._tree import (
    chain_tops,
    depths,
    path_max_scaled,
    preorder_sizes,
    subtree_sums,
)


def random_forest(n, seed):
    """A random forest on n nodes with ids shuffled so parents are not always smaller."""
    rng = np.random.default_rng(seed)
    par = np.array([-1 if i == 0 or rng.random() < 0.1 else rng.integers(0, i) for i in range(n)])
    perm = rng.permutation(n)
    out = np.full(n, -1)
    has = par >= 0
    out[perm[has]] = perm[par[has]]
    return out


def ancestors(par, v):
    out = []
    while par[v] >= 0:
        v = par[v]
        out.append(v)
    return out


@pytest.mark.parametrize("seed", range(25))
def test_subtree_sizes_and_sums_match_brute_force(seed):
    par = random_forest(int(np.random.default_rng(seed).integers(1, 80)), seed)
    vals = np.random.default_rng(seed + 100).random(len(par))
    order, pos, size = preorder_sizes(par)
    sums = subtree_sums(vals, order, pos, size)
    exp_size = np.ones(len(par), int)
    exp_sum = vals.copy()
    for v in range(len(par)):
        for a in ancestors(par, v):
            exp_size[a] += 1
            exp_sum[a] += vals[v]
    np.testing.assert_array_equal(size, exp_size)
    np.testing.assert_allclose(sums, exp_sum, rtol=1e-12)
    np.testing.assert_array_equal(depths(par), [len(ancestors(par, v)) for v in range(len(par))])
    assert sorted(order.tolist()) == list(range(len(par)))


@pytest.mark.parametrize("seed", range(15))
def test_path_max_scaled_matches_recurrence(seed):
    par = random_forest(60, seed)
    rng = np.random.default_rng(seed)
    vals, scales = rng.random(60), rng.random(60) * 1.2
    got = path_max_scaled(par, vals, scales)

    def g(v):
        return vals[v] if par[v] < 0 else max(vals[v], scales[v] * g(par[v]))

    np.testing.assert_allclose(got, [g(v) for v in range(60)])


def test_chain_tops_follows_links_and_takes_max():
    link = np.array([0, 0, 1, 3, 2, 5])  # chains 4->2->1->0, 3, 5
    vals = np.array([0.0, 5.0, 1.0, 7.0, 2.0, 3.0])
    top, vmax = chain_tops(link, vals)
    assert top.tolist() == [0, 0, 0, 3, 0, 5]
    assert vmax.tolist() == [0.0, 5.0, 5.0, 7.0, 5.0, 3.0]
