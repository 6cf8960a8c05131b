"""Contact history (tangential spring xi, maximum overlap delta_max) kept in a hash table.

Between neighbour-list rebuilds the history lives in per-pair arrays aligned with the pair
list. At a rebuild, the contacts still open-for-business (delta_max > 0) are inserted into an
open-addressing table keyed by the persistent pair id ``key = id_i * n + id_j`` (id_i < id_j,
power-of-two capacity, linear probing, Fibonacci hashing); each pair of the new list looks its
key up. Contacts that have opened are not inserted: that is the expiry. Checkpoints store the
same (key, xi, delta_max) rows.
"""
import numpy as np
from numba import njit, prange

EMPTY = -1
_FIB = np.uint64(0x9E3779B97F4A7C15)


@njit(cache=True, inline="always")
def _slot(key, shift):
    return np.int64((np.uint64(key) * _FIB) >> np.uint64(shift))


@njit(cache=True)
def build_table(keys, xi, dmax):
    """Insert rows (keys[K] int64, xi[K], dmax[K]) into a new table.

    Returns (table_keys, table_xi, table_dmax, shift) with capacity 2^(64-shift) >= 2K.
    """
    cap = 16
    bits = 4
    while cap < 2 * keys.size:
        cap *= 2
        bits += 1
    shift = 64 - bits
    tk = np.full(cap, EMPTY, np.int64)
    tx = np.zeros(cap)
    td = np.zeros(cap)
    mask = cap - 1
    for r in range(keys.size):
        s = _slot(keys[r], shift)
        while tk[s] != EMPTY and tk[s] != keys[r]:
            s = (s + 1) & mask
        tk[s] = keys[r]
        tx[s] = xi[r]
        td[s] = dmax[r]
    return tk, tx, td, shift


@njit(cache=True, inline="always")
def lookup(tk, key, shift):
    """Slot of key in the table, or -1."""
    mask = tk.size - 1
    s = _slot(key, shift)
    while tk[s] != EMPTY:
        if tk[s] == key:
            return s
        s = (s + 1) & mask
    return -1


@njit(cache=True, parallel=True)
def fetch(tk, tx, td, shift, pair_i, pair_j, ids, n, xi_out, dmax_out):
    """Fill the per-pair history of a new pair list from the table (zeros for new pairs)."""
    for p in prange(pair_i.size):
        a = ids[pair_i[p]]
        b = ids[pair_j[p]]
        key = min(a, b) * n + max(a, b)
        s = lookup(tk, key, shift)
        if s >= 0:
            xi_out[p] = tx[s]
            dmax_out[p] = td[s]
        else:
            xi_out[p] = 0.0
            dmax_out[p] = 0.0


@njit(cache=True)
def active_rows(pair_i, pair_j, ids, n, xi, dmax):
    """The live contacts of a pair list as table rows (keys, xi, dmax), in pair order."""
    count = 0
    for p in range(pair_i.size):
        if dmax[p] > 0.0:
            count += 1
    keys = np.empty(count, np.int64)
    rx = np.empty(count)
    rd = np.empty(count)
    r = 0
    for p in range(pair_i.size):
        if dmax[p] > 0.0:
            a = ids[pair_i[p]]
            b = ids[pair_j[p]]
            keys[r] = min(a, b) * n + max(a, b)
            rx[r] = xi[p]
            rd[r] = dmax[p]
            r += 1
    return keys, rx, rd
