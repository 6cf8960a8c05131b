"""Neighbour lists against all pairs; the history hash table."""
import numpy as np

from granucol.kernels import history
from granucol.kernels.cells import bin_disks, neighbor_list, neighbor_lists, spatial_order


def _brute(pos, radius, skin):
    n = len(radius)
    out = set()
    for i in range(n):
        for j in range(i + 1, n):
            if np.hypot(*(pos[j] - pos[i])) < radius[i] + radius[j] + skin:
                out.add((i, j))
    return out


def test_neighbor_list_equals_all_pairs_and_is_consistent():
    rng = np.random.default_rng(0)
    pos = rng.random((400, 2)) * [30.0, 12.0]
    pos[:5] += 1000.0       # far-flung disks force a coarse grid
    radius = 0.5 * (1 + 0.1 * (2 * rng.random(400) - 1))
    start, lst, pair, pi, pj = neighbor_list(pos, radius, 0.3)
    assert set(zip(pi.tolist(), pj.tolist())) == _brute(pos, radius, 0.3)
    for i in range(len(radius)):
        partners = lst[start[i]:start[i + 1]]
        assert np.all(np.diff(partners) > 0)
        for j, p in zip(partners, pair[start[i]:start[i + 1]]):
            assert {pi[p], pj[p]} == {i, j}


def test_lists_follow_ids_not_memory_order():
    """Shuffled slots with their ids give the same pairs, owned by the smaller id, and every
    partner list in id order: the force sums cannot depend on where disks sit in memory."""
    rng = np.random.default_rng(2)
    pos = rng.random((300, 2)) * [20.0, 10.0]
    radius = 0.5 * (1 + 0.1 * (2 * rng.random(300) - 1))
    perm = rng.permutation(300)
    start, lst, pair, split, pi, pj = neighbor_lists(pos[perm], radius[perm], 0.3, perm)
    ids = perm
    assert set(zip(ids[pi].tolist(), ids[pj].tolist())) == _brute(pos, radius, 0.3)
    assert np.all(ids[pi] < ids[pj])
    for i in range(300):
        partner_ids = ids[lst[start[i]:start[i + 1]]]
        assert np.all(np.diff(partner_ids) > 0)
        assert np.all(partner_ids[:split[i] - start[i]] < ids[i])
        assert np.all(partner_ids[split[i] - start[i]:] > ids[i])
    order = spatial_order(pos, radius, 0.3)
    assert sorted(order.tolist()) == list(range(300))


def test_binning_caps_the_number_of_cells():
    pos = np.array([[0.0, 0.0], [1e7, 1e7]])
    cs, cd, co, x0, y0, nx, ny, size = bin_disks(pos, 1.0, 100)
    assert nx * ny <= 100 and sorted(cd.tolist()) == [0, 1]


def test_history_table_round_trip():
    rng = np.random.default_rng(1)
    n = 1000
    a = rng.integers(0, n, 300)
    b = (a + 1 + rng.integers(0, n - 1, 300)) % n
    keys = np.unique(np.minimum(a, b) * n + np.maximum(a, b))
    xi = rng.standard_normal(keys.size)
    dmax = rng.random(keys.size)
    tk, tr, shift = history.build_table(keys, np.column_stack([dmax, xi]))
    for k, x, d in zip(keys, xi, dmax):
        s = history.lookup(tk, k, shift)
        assert s >= 0 and tr[s, 1] == x and tr[s, 0] == d
    assert history.lookup(tk, n * n + 5, shift) == -1


def test_disks_with_more_partners_than_the_scratch_holds_get_them_all():
    """build_neighbor_list writes partners into a fixed number of slots per disk and scans
    again when a disk has more: the lists are the same whatever that number."""
    from granucol.kernels.cells import Grid, build_neighbor_list, neighbor_capacity
    rng = np.random.default_rng(4)
    pos = rng.random((500, 2)) * [20.0, 8.0]
    radius = 0.5 * (1 + 0.1 * (2 * rng.random(500) - 1))
    ids = rng.permutation(500)
    skin = 0.5
    cs, cd, co, _, _, nx, ny, _ = bin_disks(pos, 2 * radius.max() + skin, 4 * 500 + 64)
    want = build_neighbor_list(pos, radius, skin, Grid(cs, cd, co, nx, ny), ids, 500, neighbor_capacity(radius, skin))
    assert np.diff(want[0]).max() > 3          # (random, overlapping disks: some beyond the estimate too)
    for cap in (0, 1, 3, 64):
        got = build_neighbor_list(pos, radius, skin, Grid(cs, cd, co, nx, ny), ids, 500, cap)
        for a, b in zip(want, got):
            assert np.array_equal(a, b)


def test_fixed_disks_are_partners_of_mobile_disks_only():
    """Disks of id >= fixed_from (a glued floor) partner every mobile disk in reach and no
    fixed one, whatever the scratch size and the order of the slots."""
    from granucol.kernels.cells import Grid, build_neighbor_list
    rng = np.random.default_rng(5)
    n, n_fixed, skin = 400, 120, 0.5
    pos = rng.random((n, 2)) * [20.0, 8.0]
    radius = 0.5 * (1 + 0.2 * (2 * rng.random(n) - 1))
    ids = rng.permutation(n)
    fixed_from = n - n_fixed
    want = {(min(a, b), max(a, b)) for a, b in _brute(pos, radius, skin)
            if min(ids[a], ids[b]) < fixed_from}
    cs, cd, co, _, _, nx, ny, _ = bin_disks(pos, 2 * radius.max() + skin, 4 * n + 64)
    for cap in (0, 2, 32):
        start, lst, pair, split, pi, pj = build_neighbor_list(
            pos, radius, skin, Grid(cs, cd, co, nx, ny), ids, fixed_from, cap)
        assert {(min(a, b), max(a, b)) for a, b in zip(pi.tolist(), pj.tolist())} == want
        assert np.all(ids[pi] < ids[pj])
        for i in range(n):
            partner_ids = ids[lst[start[i]:start[i + 1]]]
            assert np.all(np.diff(partner_ids) > 0)
            assert np.all(partner_ids[:split[i] - start[i]] < ids[i])
