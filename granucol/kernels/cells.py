"""Linked-cell binning and Verlet neighbour lists (cell + skin).

Owns: which pairs of disks the step looks at, and the order in which a disk sums them.
Inputs: pos [N, 2] and radius [N] (d), the skin (d), ids [N] (persistent id of each slot).
Outputs (int64): nbr_start [N+1], nbr_list [M], nbr_pair [M], nbr_split [N], pair_i [P],
pair_j [P] (see build_neighbor_list).

Binning is a counting sort of disks into square cells of side >= 2 r_max + skin over the
disks' bounding box. The neighbour list is a full CSR list (every disk lists every partner
within r_i + r_j + skin), each disk's partners sorted by persistent id, plus the half list of
pairs, each owned by its disk of smaller id, that holds the per-pair state. ``nbr_pair[k]``
maps entry k of the full list to its pair. Because partners are sorted by id, pairs are owned
by id and disks out of contact contribute exact zeros, the force sums depend neither on when
the list was rebuilt, nor on the order of the disks in memory, nor on the number of threads.
"""
from collections import namedtuple

import numpy as np
from numba import njit, prange

# A binning as the neighbour scan reads it (bin_disks' first outputs): cell_start [ncell+1],
# cell_disks [N] (the disks of cell c are cell_disks[cell_start[c] .. cell_start[c+1] - 1]),
# cell_of [N] (each disk's cell, row by row), nx, ny (cells per row and per column)
Grid = namedtuple("Grid", ("cell_start", "cell_disks", "cell_of", "nx", "ny"))
# The disks in cell order as the scan reads them (build_neighbor_list): x, y, radius [N]
# (d), key [N] (id << 32 | slot), fixed [N] (bool), entry m for disk grid.cell_disks[m]
CellOrder = namedtuple("CellOrder", ("x", "y", "radius", "key", "fixed"))


@njit(cache=True)
def bin_disks(pos, cell_size, max_cells):
    """Counting sort of disks into cells.

    pos: [N,2]. Returns (cell_start[ncell+1], cell_disks[N], cell_of[N], x0, y0, nx, ny,
    cell_size); the cell size is enlarged when the bounding box would need more than
    max_cells cells (far-flung disks), which keeps memory O(N).
    """
    n = pos.shape[0]
    x0 = pos[:, 0].min()
    y0 = pos[:, 1].min()
    w = pos[:, 0].max() - x0
    h = pos[:, 1].max() - y0
    while True:
        nx = int(w / cell_size) + 1
        ny = int(h / cell_size) + 1
        if nx * ny <= max_cells:
            break
        cell_size *= 1.5
    cell_of = np.empty(n, np.int64)
    for i in range(n):
        cx = min(int((pos[i, 0] - x0) / cell_size), nx - 1)
        cy = min(int((pos[i, 1] - y0) / cell_size), ny - 1)
        cell_of[i] = cy * nx + cx
    counts = np.zeros(nx * ny + 1, np.int64)
    for i in range(n):
        counts[cell_of[i] + 1] += 1
    cell_start = np.cumsum(counts)
    fill = cell_start[:-1].copy()
    cell_disks = np.empty(n, np.int64)
    for i in range(n):
        c = cell_of[i]
        cell_disks[fill[c]] = i
        fill[c] += 1
    return cell_start, cell_disks, cell_of, x0, y0, nx, ny, cell_size


_LOW = np.int64(0xFFFFFFFF)   # a partner key's slot bits (key = id << 32 | slot)


@njit(cache=True, inline="always")
def _stencil_rows(i, grid):
    """Disk i's 3x3 cell stencil as three runs of the cell-ordered disks: (y range, first and
    last cell of each row); the three cells of a row are consecutive in cell order."""
    c = grid.cell_of[i]
    cx = c % grid.nx
    cy = c // grid.nx
    return (max(cy - 1, 0), min(cy + 2, grid.ny), max(cx - 1, 0), min(cx + 1, grid.nx - 1))


@njit(cache=True, inline="always")
def _scan_into(i, xi, yi, reach, fixed_i, grid, order, out, start, limit):
    """Write the keys of the first ``limit`` of disk i's partners (itself included when it
    is mobile) from out[start] and return their count: the disks of its stencil within
    reach + r_j, of which two fixed disks are not partners. The path of the fixed disks and
    of disks denser than neighbor_capacity's bound."""
    y_lo, y_hi, x_lo, x_hi = _stencil_rows(i, grid)
    k = 0
    for yy in range(y_lo, y_hi):
        for m in range(grid.cell_start[yy * grid.nx + x_lo], grid.cell_start[yy * grid.nx + x_hi + 1]):
            dx = order.x[m] - xi
            dy = order.y[m] - yi
            cut = reach + order.radius[m]
            if dx * dx + dy * dy < cut * cut and not (fixed_i and order.fixed[m]):
                if k < limit:
                    out[start + k] = order.key[m]
                k += 1
    return k


@njit(cache=True, parallel=True)
def build_neighbor_list(pos, radius, skin, grid, ids, fixed_from, cap):
    """Full and half neighbour lists from a binning (a Grid), ordered by the persistent ids.

    ids[N]: persistent id of each slot (< 2^31); disks of id >= fixed_from are fixed (the
    glued floor), and two fixed disks are never listed as partners. Every disk's partners are
    sorted by id; a pair belongs to its disk of smaller id (pair_i), so the lists, and every
    force sum over them, are the same whatever the order of the slots. Returns
    (nbr_start[N+1], nbr_list[M], nbr_pair[M], nbr_split[N], pair_i[P], pair_j[P]):
    nbr_split[i] is the first entry of i's list whose partner has a larger id than i (i owns
    those pairs). cap: the partners a disk is expected to have at most (neighbor_capacity);
    more are found all the same.

    The scan reads the disks in cell order (positions, radii and keys id << 32 | slot copied
    once), so each stencil row is one contiguous run, and stores every candidate's key
    without a branch, advancing only on a hit; a mobile disk finds itself (distance 0),
    which the sort by key puts exactly at its split, where it is dropped.
    """
    n = pos.shape[0]
    cell_disks = grid.cell_disks
    nd = cell_disks.size
    cx = np.empty(nd)
    cy = np.empty(nd)
    cr = np.empty(nd)
    ckey = np.empty(nd, np.int64)
    cfix = np.empty(nd, np.bool_)
    for m in prange(nd):
        j = cell_disks[m]
        cx[m] = pos[j, 0]
        cy[m] = pos[j, 1]
        cr[m] = radius[j]
        ckey[m] = (ids[j] << 32) | j
        cfix[m] = ids[j] >= fixed_from
    order = CellOrder(cx, cy, cr, ckey, cfix)
    # a disk's scratch: itself, ``cap`` partners and the slot the candidates past them
    # overwrite (a disk that fills it is scanned again)
    width = cap + 2
    scratch = np.empty(n * width, np.int64)
    found = np.zeros(n, np.int64)          # keys found, the disk itself included if mobile
    counts = np.zeros(n + 1, np.int64)
    for i in prange(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        reach = radius[i] + skin
        fixed_i = ids[i] >= fixed_from
        base = i * width
        if fixed_i:
            k = _scan_into(i, xi, yi, reach, fixed_i, grid, order, scratch, base, width - 1)
        else:                                   # the hot loop: no branch per candidate
            last = width - 1
            y_lo, y_hi, x_lo, x_hi = _stencil_rows(i, grid)
            k = 0
            for yy in range(y_lo, y_hi):
                for m in range(grid.cell_start[yy * grid.nx + x_lo],
                               grid.cell_start[yy * grid.nx + x_hi + 1]):
                    dx = cx[m] - xi
                    dy = cy[m] - yi
                    cut = reach + cr[m]
                    scratch[base + min(k, last)] = ckey[m]
                    k += dx * dx + dy * dy < cut * cut
        found[i] = k
        counts[i + 1] = k if fixed_i else k - 1
    nbr_start = np.cumsum(counts)
    keys = np.empty(nbr_start[n], np.int64)     # partner keys, sorted per disk
    nbr_list = np.empty(nbr_start[n], np.int64)
    nbr_split = np.empty(n, np.int64)
    n_above = np.zeros(n + 1, np.int64)
    for i in prange(n):
        k = found[i]
        run = scratch[i * width:(i + 1) * width]
        if k >= width:                          # denser than the capacity: scan again
            run = np.empty(k, np.int64)
            _scan_into(i, pos[i, 0], pos[i, 1], radius[i] + skin, ids[i] >= fixed_from,
                       grid, order, run, 0, k)
        for a in range(1, k):                   # insertion sort by key (short runs)
            v = run[a]
            b = a - 1
            while b >= 0 and run[b] > v:
                run[b + 1] = run[b]
                b -= 1
            run[b + 1] = v
        own = (ids[i] << 32) | i
        s = nbr_start[i]
        f = s
        for a in range(k):
            v = run[a]
            if v < own:
                f += 1
            if v != own:
                keys[s] = v
                nbr_list[s] = v & _LOW
                s += 1
        nbr_split[i] = f
        n_above[i + 1] = nbr_start[i + 1] - f
    pair_start = np.cumsum(n_above)
    n_pairs = pair_start[n]
    pair_i = np.empty(n_pairs, np.int64)
    pair_j = np.empty(n_pairs, np.int64)
    nbr_pair = np.empty(nbr_start[n], np.int64)
    for i in prange(n):
        own = ids[i] << 32
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_list[k]
            if k >= nbr_split[i]:
                p = pair_start[i] + (k - nbr_split[i])
                pair_i[p] = i
                pair_j[p] = j
                nbr_pair[k] = p
            else:
                # position of i among j's partners of larger id: binary search by key
                lo = nbr_split[j]
                hi = nbr_start[j + 1] - 1
                while lo < hi:
                    mid = (lo + hi) // 2
                    if keys[mid] < own:
                        lo = mid + 1
                    else:
                        hi = mid
                nbr_pair[k] = pair_start[j] + (lo - nbr_split[j])
    return nbr_start, nbr_list, nbr_pair, nbr_split, pair_i, pair_j


@njit(cache=True, parallel=True)
def signed_entries(nbr_start, nbr_split, nbr_pair):
    """The full list's pair indices with the owner in the sign: entry k of disk i holds p when
    i owns pair p (k >= nbr_split[i]) and -p - 1 when its partner does. The gather tests the
    sign instead of comparing k with nbr_split[i] (7 % of it as measured)."""
    out = np.empty_like(nbr_pair)
    for i in prange(nbr_split.size):
        for k in range(nbr_start[i], nbr_start[i + 1]):
            out[k] = nbr_pair[k] if k >= nbr_split[i] else -nbr_pair[k] - 1
    return out


MAX_PARTNERS = 32   # neighbor_capacity's ceiling (scratch of 256 bytes a disk)


def neighbor_capacity(radius, skin) -> int:
    """The partners a disk can have within r_i + r_j + skin when disks overlap by at most
    0.2 of their radius: centres at least 1.6 r_min apart, packed at most hexagonally (an
    estimate, not a bound: build_neighbor_list scans again when a disk has more)."""
    r_min, r_max = float(radius.min()), float(radius.max())
    reach = 2.0 * r_max + skin + 0.8 * r_min
    return int(min(MAX_PARTNERS, 0.9069 * (reach / (0.8 * r_min)) ** 2 + 1))


def neighbor_lists(pos, radius, skin, ids, fixed_from=None):
    """Bin and build in one call, slots ordered by ids (see build_neighbor_list); disks of
    id >= fixed_from (default: none) are fixed and not partners of each other."""
    cell = 2.0 * float(radius.max()) + skin
    cs, cd, co, _, _, nx, ny, _ = bin_disks(pos, cell, 4 * pos.shape[0] + 64)
    ff = pos.shape[0] if fixed_from is None else int(fixed_from)
    return build_neighbor_list(pos, radius, skin, Grid(cs, cd, co, nx, ny), ids, ff,
                               neighbor_capacity(radius, skin))


def neighbor_list(pos, radius, skin):
    """Neighbour lists of disks whose ids are their indices: (nbr_start, nbr_list, nbr_pair,
    pair_i, pair_j), pairs (i, j) with i < j."""
    start, lst, pair, _, pi, pj = neighbor_lists(pos, radius, skin, np.arange(pos.shape[0]))
    return start, lst, pair, pi, pj


def spatial_order(pos, radius, skin) -> np.ndarray:
    """A permutation of the disks that sorts them by linked cell (row by row), stable, so that
    disks near in space are near in memory."""
    cell = 2.0 * float(radius.max()) + skin
    _, _, cell_of, _, _, _, _, _ = bin_disks(pos, cell, 4 * pos.shape[0] + 64)
    return np.argsort(cell_of, kind="stable")
