"""The records the step kernels take: named tuples of arrays, the only place their fields and
their order are written.

Owns: which arrays travel together into the kernels (kernels/step.py), under which names.
core/simulation.py builds them (Simulation._records) from its slot arrays; the kernels read
their fields by name before their parallel loops, so a loop sees the same 1-D arrays as with
positional arguments (the same machine code, the same bits). Numba compiles a kernel once
per combination of field types (float64 arrays; int64 or int32 lists, kernels.index).

A kernel reads one field per statement (``pos_x = disks.pos_x``), never a field inside a
parallel loop nor several in one tuple assignment (``pos_x, vel_x = disks.pos_x,
disks.vel_x``): in a ``parallel=True`` function numba 0.68 then writes into copies, and the
stores are lost without an error (numba issues 5872 and 7135; the tuple assignment did it
to kick_drift's velocities here).

Arrays are in slot order, C-contiguous and 1-D; N the number of slots, P the pairs, internal
units d, m, sqrt(d/g) (kernels/step.py has the conventions and the layouts' reasons).

Disks [N] each: pos_x, pos_y (d), vel_x, vel_y (sqrt(g d)), omega (sqrt(g/d)), force_x,
    force_y (m g), torque (m g d), radius (d), mass (m), inv_mass, inv_inertia (0 for a glued
    disk), ref_x, ref_y (positions at the last rebuild, d), sleep (quiet steps in a row, a
    whole number; asleep from the model's sleep_steps on; infinite for a glued disk; never
    read by kernels built without the sleep code).
Lists: nbr_start [N+1], nbr_split [N], nbr_entry [M] (the full neighbour list with the owner
    in the sign, cells.signed_entries), pair_i, pair_j [P], pair_start [N+1] (the pairs each
    disk owns).
History: h_n, h_t, h_r [P] (per-pair history of the normal, tangential and rolling law: rows
    of the [H, P] block, kernels/model.py), w_n, w_t, w_r [3N] (wall history, index w N + i);
    h_r and w_r are empty, never read, in a model without a rolling law.
Walls: side_walls (bool: the confining walls stand), half_width (d, R0), floor_reach (int:
    the hot gather tests the floor for slots below it, Simulation._floor_reach).
Books: rec [RECORD P] (the per-pair force record), own [L N] (this step's losses per owner),
    diss_n, diss_t, diss_r [N] (cumulative losses of the normal, tangential and rolling law,
    m g d; diss_r empty without a rolling law).
"""
from collections import namedtuple

Disks = namedtuple("Disks", ("pos_x", "pos_y", "vel_x", "vel_y", "omega", "force_x", "force_y",
                             "torque", "radius", "mass", "inv_mass", "inv_inertia", "ref_x",
                             "ref_y", "sleep"))
Lists = namedtuple("Lists", ("nbr_start", "nbr_split", "nbr_entry", "pair_i", "pair_j",
                             "pair_start"))
History = namedtuple("History", ("h_n", "h_t", "h_r", "w_n", "w_t", "w_r"))
Walls = namedtuple("Walls", ("side_walls", "half_width", "floor_reach"))
Books = namedtuple("Books", ("rec", "own", "diss_n", "diss_t", "diss_r"))
