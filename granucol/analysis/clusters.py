"""Clusters of disks: the connected components of a graph of pairs (union-find with path
halving), which the deposit (deposit.py) takes as the disks linked by gaps below CONTACT_GAP.

Input: the pairs (pair_i [P], pair_j [P], int64, from kernels/cells.neighbor_list) and N.
Output: label [N] (int64), the smallest disk index of each disk's component, so a label is
the same whatever the order of the pairs.
"""
import numpy as np
from numba import njit


@njit(cache=True)
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True)
def cluster_labels(pair_i, pair_j, n):
    """Connected components of the graph given by pairs: label[N] (a root index per disk)."""
    parent = np.arange(n)
    for p in range(pair_i.size):
        a = _find(parent, pair_i[p])
        b = _find(parent, pair_j[p])
        if a != b:
            if a < b:
                parent[b] = a
            else:
                parent[a] = b
    for i in range(n):
        parent[i] = _find(parent, i)
    return parent
