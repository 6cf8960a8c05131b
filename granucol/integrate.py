"""Time integration and the step loop that runs between neighbour rebuilds.

Two integrators (config key run.integrator), both written as: opening kick v += F/m h_open
and drift x += v dt; forces at the new positions with the velocities of the drift (so the
tangential spring grows by the exact relative displacement v_t dt of the drift); closing
kick v += F/m h_close.
* velocity Verlet (h_open = h_close = dt/2): second order, symplectic; velocities at the
  full steps, with the positions.
* symplectic Euler (h_open = dt, h_close = 0): v(n+1) = v(n) + F(x(n))/m dt, x(n+1) = x(n) +
  v(n+1) dt; first order in the velocities it reports. Its positions are those of Verlet
  (the same map, the velocity sampled half a step later), so the two differ only in the
  velocities and energies they report and in round-off.

``advance`` runs steps until it has done n_steps or a disk has moved more than half the skin
since the last rebuild; in the second case it returns after the drift, and the caller
rebuilds the list and completes the step with ``compute_forces(..., dt, KICK)``.
"""
from numba import njit, prange

from .forces import KICK, KICK_DRIFT, gather_kick, pair_forces

KICKS = {"verlet": (0.5, 0.5), "euler": (1.0, 0.0)}   # (h_open, h_close) in units of dt


@njit(cache=True, parallel=True)
def kick_drift(pos, vel, omega, force, torque, inv_mass, inv_inertia, dt, h, ref_pos, disp2):
    """v += F/m h, omega += T/I h, x += v dt; disp2[i] = |x_i - ref_pos_i|^2."""
    for i in prange(pos.shape[0]):
        vel[i, 0] += force[i, 0] * inv_mass[i] * h
        vel[i, 1] += force[i, 1] * inv_mass[i] * h
        omega[i] += torque[i] * inv_inertia[i] * h
        pos[i, 0] += vel[i, 0] * dt
        pos[i, 1] += vel[i, 1] * dt
        dx = pos[i, 0] - ref_pos[i, 0]
        dy = pos[i, 1] - ref_pos[i, 1]
        disp2[i] = dx * dx + dy * dy


@njit(cache=True)
def compute_forces(pos, vel, omega, force, torque, radius, mass, inv_mass, inv_inertia,
                   ref_pos, disp2, nbr, pairs, walls, prm, diss_hyst, diss_fric, elastic,
                   dt_slip, mode):
    """Pair forces, then the per-disk gather and, by mode, the kicks and drift (see
    forces.gather_kick). Tuples keep the signature short:
    nbr = (nbr_start, nbr_split, nbr_pair); pairs = (pair_i, pair_j, xi, dmax, out[P, 8]);
    walls = (wall_xi, wall_dmax, side_walls, half_width);
    prm = (k_load, k_unload, k_tan, mu, mu_wall, gravity, dt, skin, h_open, h_close)."""
    nbr_start, nbr_split, nbr_pair = nbr
    pi, pj, pxi, pdm, pout = pairs
    wall_xi, wall_dmax, side_walls, half_width = walls
    k_load, k_unload, k_tan, mu, mu_wall, gravity, dt, skin, h_open, h_close = prm
    pair_forces(pos, vel, omega, radius, pi, pj, pxi, pdm, k_load, k_unload, k_tan, mu,
                dt_slip, mode != KICK_DRIFT, pout)
    gather_kick(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start, nbr_split,
                nbr_pair, pout, wall_xi, wall_dmax, side_walls, half_width, k_load, k_unload,
                k_tan, mu_wall, gravity, dt, h_open, h_close, dt_slip, force, torque, diss_hyst, diss_fric,
                elastic, mode, ref_pos, disp2)


@njit(cache=True)
def advance(n_steps, pos, vel, omega, force, torque, radius, mass, inv_mass, inv_inertia,
            ref_pos, disp2, nbr, pairs, walls, prm, diss_hyst, diss_fric, elastic):
    """Run up to n_steps steps. Returns (completed steps, rebuild_needed);
    when rebuild_needed, one more step has been drifted and awaits its forces and closing kick.

    Two parallel regions per step: the pair forces, and the per-disk gather fused with the
    closing kick of this step and the opening kick and drift of the next (the last step of
    the call stops after its closing kick, so velocities are at full steps on return)."""
    dt = prm[6]
    quarter_skin2 = 0.25 * prm[7] * prm[7]
    if n_steps == 0:
        return 0, False
    kick_drift(pos, vel, omega, force, torque, inv_mass, inv_inertia, dt, prm[8], ref_pos, disp2)
    if disp2.max() > quarter_skin2:
        return 0, True
    for s in range(n_steps):
        last = s == n_steps - 1
        compute_forces(pos, vel, omega, force, torque, radius, mass, inv_mass, inv_inertia,
                       ref_pos, disp2, nbr, pairs, walls, prm, diss_hyst, diss_fric, elastic,
                       dt, KICK if last else KICK_DRIFT)
        if not last and disp2.max() > quarter_skin2:
            return s + 1, True
    return n_steps, False
