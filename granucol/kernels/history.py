"""Contact history carried over neighbour-list rebuilds in a hash table.

Owns: the per-pair history block's passage from one pair list to the next, and the rows a
checkpoint stores.

Between rebuilds the history lives in hist[H, P] (float64; row c is history column c of every
pair, aligned with the pair list, as laid out by the ContactModel). At a rebuild, the live contacts (any column
non-zero) are inserted into an open-addressing table keyed by the persistent pair id
``key = id_i * n + id_j`` (id_i < id_j, power-of-two capacity, linear probing, Fibonacci
hashing); each pair of the new list looks its key up. Contacts whose history is all zero are
not inserted: that is the expiry. Checkpoints store the same (key, row) pairs, sorted by key.

From one pair list to the next, ``carry`` does the same in one pass without the table: a pair
belongs to its disk of smaller id, and each disk's own pairs are sorted by the partner's id in
every list (cells.build_neighbor_list), so the old and the new pairs of one owner merge like
two sorted runs; a pair of the new list not in the old one starts from zeros.
"""
import numpy as np
from numba import njit, prange

EMPTY = -1
_FIB = np.uint64(0x9E3779B97F4A7C15)


@njit(cache=True, inline="always")
def _slot(key, shift):
    return np.int64((np.uint64(key) * _FIB) >> np.uint64(shift))


@njit(cache=True)
def build_table(keys, rows):
    """Insert rows (keys[K] int64, rows[K, H]) into a new table.

    Returns (table_keys[cap], table_rows[cap, H], shift) with capacity 2^(64-shift) >= 2K.
    """
    cap = 16
    bits = 4
    while cap < 2 * keys.size:
        cap *= 2
        bits += 1
    shift = 64 - bits
    tk = np.full(cap, EMPTY, np.int64)
    tr = np.zeros((cap, rows.shape[1]))
    mask = cap - 1
    for r in range(keys.size):
        s = _slot(keys[r], shift)
        while tk[s] != EMPTY and tk[s] != keys[r]:
            s = (s + 1) & mask
        tk[s] = keys[r]
        tr[s, :] = rows[r, :]
    return tk, tr, shift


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
def fetch(tk, tr, shift, pair_i, pair_j, ids, n, out):
    """Fill out[H, P], the history of a new pair list, from the table (zeros for new pairs)."""
    for p in prange(pair_i.size):
        a = ids[pair_i[p]]
        b = ids[pair_j[p]]
        key = min(a, b) * n + max(a, b)
        s = lookup(tk, key, shift)
        for c in range(out.shape[0]):
            out[c, p] = tr[s, c] if s >= 0 else 0.0


@njit(cache=True)
def active_rows(pair_i, pair_j, ids, n, hist):
    """The live contacts of a pair list, hist[H, P] (a non-zero history column), as
    (keys[K], rows[K, H]), in pair order."""
    h = hist.shape[0]
    live = np.zeros(pair_i.size, np.bool_)
    count = 0
    for p in range(pair_i.size):
        for c in range(h):
            if hist[c, p] != 0.0:
                live[p] = True
        if live[p]:
            count += 1
    keys = np.empty(count, np.int64)
    rows = np.empty((count, h))
    r = 0
    for p in range(pair_i.size):
        if live[p]:
            a = ids[pair_i[p]]
            b = ids[pair_j[p]]
            keys[r] = min(a, b) * n + max(a, b)
            rows[r, :] = hist[:, p]
            r += 1
    return keys, rows


@njit(cache=True, parallel=True)
def carry(old_start, old_partner, old_hist, old_slot, ids, start, pair_j, out):
    """Fill out[H, P], the history of a new pair list, from the previous list's.

    Previous list: old_start [M0+1] (the pairs owned by its slot s are old_start[s] ..
    old_start[s+1] - 1), old_partner [P0] (each pair's partner, by persistent id), old_hist
    [H, P0]; old_slot [ids]: the previous slot of each persistent id (-1: none). New list:
    ids [M] (persistent id of each slot), start [M+1] (as old_start), pair_j [P] (partner
    slots). The same values as build_table + fetch over the previous list's rows."""
    h = out.shape[0]
    for i in prange(ids.size):
        s = old_slot[ids[i]]
        q = old_start[s] if s >= 0 else 0
        q_end = old_start[s + 1] if s >= 0 else 0
        for k in range(start[i], start[i + 1]):
            b = ids[pair_j[k]]
            while q < q_end and old_partner[q] < b:
                q += 1
            if q < q_end and old_partner[q] == b:
                for c in range(h):
                    out[c, k] = old_hist[c, q]
            else:
                for c in range(h):
                    out[c, k] = 0.0
