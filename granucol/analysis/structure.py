"""The structure of a settled column between its walls: packing fraction, contacts per disk,
and the share of the weight its walls carry (how one preparation is checked against another:
docs/preparation.md).

The walls' share above a cut is their vertical force on the disks above it over the weight of
those disks. It is computed from each disk's net force (gravity, contacts, floor and walls) less
what crosses the cut through contacts, so it holds at any instant: a column "at rest" by the
preparation's test still rings, its disks accelerating by a few per cent of g together, which
moves the contacts' load through a cut by as much but not the walls' friction.

Heights are measured from the floor's top, lengths in d (the mean diameter), masses in m (the
mean disk mass) and forces in m g. The interior band leaves out ``WALL_MARGIN`` next to each
wall, ``FLOOR_MARGIN`` above the floor and ``TOP_MARGIN`` below the column's top, where a
packing is ordered by the boundary or loose at its surface.
"""
from __future__ import annotations

import numpy as np

from granucol.analysis.deposit import column_height

WALL_MARGIN = 2.0       # d: band edge from each side wall
FLOOR_MARGIN = 2.0      # d: band bottom above the floor's top
TOP_MARGIN = 3.0        # d: band top below the column's top
LOAD_CUTS = (0.1, 0.25, 0.5, 0.75)   # heights of the cuts, fractions of the column height


def interior(x, y, half_width: float, height: float) -> np.ndarray:
    """Mask [N] of the centres inside the interior band (x, y [N] in d, from the floor's top)."""
    return ((np.abs(x) <= half_width - WALL_MARGIN) & (y >= FLOOR_MARGIN)
            & (y <= height - TOP_MARGIN))


def load_through(cut: float, y, mass, ids_i, ids_j, fy_on_j) -> tuple:
    """The vertical force (m g) the disks with centres below height ``cut`` exert, through their
    contacts, on those above it, and the weight above (m g): (load, weight). ``fy_on_j`` [C] is
    the vertical force on disk ``ids_j`` from ``ids_i`` of each contact."""
    yi, yj = y[ids_i], y[ids_j]
    up = (yi < cut) & (yj >= cut)       # i below, j above: the force on j
    down = (yj < cut) & (yi >= cut)     # j below, i above: the force on i, -fy_on_j
    load = float(fy_on_j[up].sum() - fy_on_j[down].sum())
    return load, float(mass[y >= cut].sum())


def column_structure(state, params, floor_top: float = 0.0) -> dict:
    """Packing fraction, contacts per disk and the load profile of a column at rest between
    its walls (a prepared file's State and its ModelParameters). Returns {'height' (d),
    'packing_fraction' (disk area over band area, the interior band's centres), 'contacts_per_disk'
    (closed disk-disk contacts of the band's disks, each counted at both disks), 'rattlers'
    (share of the band's disks with fewer than two), 'wall_share_<q>' (the walls' vertical force
    on the disks above the cut at q of the height over their weight: 0 when the walls carry
    none), 'n_band'}. ``state.force`` [N, 2] must be the net force of its positions (a run
    file's State is)."""
    from granucol.core.simulation import Simulation
    n = state.n
    sim = Simulation(state.copy(), params)
    sim.compute_forces(advance_history=False)
    ids_i, ids_j, f_n, f_t = sim.contact_forces()
    mobile = (ids_i < n) & (ids_j < n)
    ids_i, ids_j, f_n, f_t = ids_i[mobile], ids_j[mobile], f_n[mobile], f_t[mobile]
    x, y = state.pos[:, 0], state.pos[:, 1] - floor_top
    d = state.pos[ids_j] - state.pos[ids_i]
    nx, ny = (d / np.hypot(d[:, 0], d[:, 1])[:, None]).T
    fy_on_j = f_n * ny - f_t * nx       # on j: +F_n n - F_t t, t = (-n_y, n_x)
    height = column_height(np.column_stack([x, y]), state.radius, state.half_width)
    band = interior(x, y, state.half_width, height)
    area = (2.0 * (state.half_width - WALL_MARGIN)) * (height - TOP_MARGIN - FLOOR_MARGIN)
    contacts = np.bincount(ids_i, minlength=n) + np.bincount(ids_j, minlength=n)
    out = {"height": float(height), "n_band": int(band.sum()),
           "packing_fraction": float(np.pi * np.sum(state.radius[band] ** 2) / area),
           "contacts_per_disk": float(contacts[band].mean()),
           "rattlers": float(np.mean(contacts[band] < 2))}
    for q in LOAD_CUTS:
        load, weight = load_through(q * height, y, state.mass, ids_i, ids_j, fy_on_j)
        net = float(state.force[y >= q * height, 1].sum())    # load + walls - weight
        out[f"wall_share_{q:g}"] = (net - load) / weight + 1.0
    return out


def structure_of(path) -> dict:
    """column_structure of a prepared file (path)."""
    from granucol.core.model import model_parameters
    from granucol.io.runfile import RunFile
    with RunFile(path) as run:
        return column_structure(run.state(), model_parameters(run.config()), run.floor_top)
