"""Contact-force kernels: disk-disk pairs, then a per-disk gather with floor and walls.

Conventions (2D, z out of the plane). For a pair (i, j), i the disk of smaller persistent id:
n = (x_j - x_i)/|x_j - x_i|, t = (-n_y, n_x), overlap delta = r_i + r_j - |x_j - x_i|. The contact point is the middle of the
overlap, at lever arms l_i = r_i - delta/2 and l_j = r_j - delta/2 from the centres (the same
point seen from both disks, so angular momentum is conserved exactly). Relative tangential
velocity of j's surface against i's: v_t = (v_j - v_i).t - (omega_i l_i + omega_j l_j).
Force on i: -F_n n + F_t t; on j the opposite. Torques: l_i F_t on i and l_j F_t on j.

Walls are bodies at rest: the floor y = 0 and, while confining, x = -R0 and x = +R0, with
the same contact law (wall friction may differ). Their history is per disk: wall_xi[N, 3],
wall_dmax[N, 3], columns (floor, left, right).

Every kernel writes only its own index (pair p or disk i), so results do not depend on the
thread count.
"""
import numpy as np
from numba import njit, prange

from .contact import cundall_strack, walton_braun

FLOOR, LEFT, RIGHT = 0, 1, 2
FORCES_ONLY, KICK, KICK_DRIFT = 0, 1, 2   # what gather_kick does after the forces


@njit(cache=True, parallel=True)
def pair_forces(pos, vel, omega, radius, pair_i, pair_j, pair_xi, pair_dmax,
                k_load, k_unload, k_tan, mu, dt_slip, with_stored, out):
    """Per pair p, one record out[p, :] = (fx, fy on pair_i[p], torque on i, torque on j,
    this step's hysteresis loss, friction work, stored energy, unused): one cache line that
    the gather reads at once. Updates pair_xi, pair_dmax.
    dt_slip: time over which the tangential spring accumulates slip (dt, or 0 to evaluate
    forces without advancing the history). with_stored: also the stored spring energy
    (out[p, 6]; only read at the last step of a call, for the energies).
    A pair that was open and stays open keeps its zero record unwritten."""
    for p in prange(pair_i.size):
        i = pair_i[p]
        j = pair_j[p]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        rsum = radius[i] + radius[j]
        d2 = dx * dx + dy * dy
        if d2 >= rsum * rsum:
            if pair_dmax[p] == 0.0 and out[p, 5] == 0.0:
                continue          # open since the last step: the record is zero already
            # not touching: a contact that just opened loses its tangential spring energy
            out[p, 5] = 0.5 * k_tan * pair_xi[p] * pair_xi[p] if pair_dmax[p] > 0.0 else 0.0
            pair_xi[p] = 0.0
            pair_dmax[p] = 0.0
            out[p, 0] = 0.0
            out[p, 1] = 0.0
            out[p, 2] = 0.0
            out[p, 3] = 0.0
            out[p, 4] = 0.0
            out[p, 6] = 0.0
            continue
        dist = np.sqrt(d2)
        nx = dx / dist
        ny = dy / dist
        delta = rsum - dist
        li = radius[i] - 0.5 * delta
        lj = radius[j] - 0.5 * delta
        vt = ((vel[j, 0] - vel[i, 0]) * (-ny) + (vel[j, 1] - vel[i, 1]) * nx
              - (omega[i] * li + omega[j] * lj))
        fn, dmax, hyst, e_n = walton_braun(delta, pair_dmax[p], k_load, k_unload)
        ft, xi, fric, e_t = cundall_strack(pair_xi[p], vt * dt_slip, fn, k_tan, mu)
        pair_dmax[p] = dmax
        pair_xi[p] = xi
        out[p, 0] = -fn * nx - ft * ny
        out[p, 1] = -fn * ny + ft * nx
        out[p, 2] = li * ft
        out[p, 3] = lj * ft
        out[p, 4] = hyst
        out[p, 5] = fric
        out[p, 6] = e_n + e_t if with_stored else 0.0


@njit(cache=True, inline="always")
def _wall_contact(i, w, wnx, wny, delta, vel, omega, radius, wall_xi, wall_dmax,
                  k_load, k_unload, k_tan, mu, dt_slip):
    """One disk against a wall at rest; (wnx, wny) points from the disk to the wall.
    Returns (fx, fy, torque, hysteresis loss, friction work, stored energy)."""
    if delta <= 0.0:
        fric = 0.5 * k_tan * wall_xi[i, w] ** 2 if wall_dmax[i, w] > 0.0 else 0.0
        wall_xi[i, w] = 0.0
        wall_dmax[i, w] = 0.0
        return 0.0, 0.0, 0.0, 0.0, fric, 0.0
    li = radius[i] - 0.5 * delta
    vt = -(vel[i, 0] * (-wny) + vel[i, 1] * wnx) - omega[i] * li
    fn, dmax, hyst, e_n = walton_braun(delta, wall_dmax[i, w], k_load, k_unload)
    ft, xi, fric, e_t = cundall_strack(wall_xi[i, w], vt * dt_slip, fn, k_tan, mu)
    wall_dmax[i, w] = dmax
    wall_xi[i, w] = xi
    return -fn * wnx - ft * wny, -fn * wny + ft * wnx, li * ft, hyst, fric, e_n + e_t


@njit(cache=True, inline="always")
def _disk_force(i, pos, vel, omega, radius, mass, nbr_start, nbr_split, nbr_pair,
                pair_out,
                wall_xi, wall_dmax, side_walls, half_width,
                k_load, k_unload, k_tan, mu_wall, gravity, dt_slip, with_stored):
    """Total force and torque on disk i: gravity, then its pairs in partner order, then the
    floor and (if side_walls) the two walls at x = -/+ half_width. Pair losses and stored
    energy (if with_stored, else 0) are split half-and-half between the two disks. Updates
    disk i's wall history; a wall the disk neither touches nor touched the step before is
    skipped (its contact would add zeros).
    Returns (fx, fy, torque, hysteresis loss, friction work, stored energy)."""
    fx = 0.0
    fy = -mass[i] * gravity
    tq = 0.0
    eh = 0.0
    ef = 0.0
    es = 0.0
    split = nbr_split[i]
    for k in range(nbr_start[i], nbr_start[i + 1]):   # partners in id order
        p = nbr_pair[k]
        if k >= split:           # i owns the pair (smaller id)
            fx += pair_out[p, 0]
            fy += pair_out[p, 1]
            tq += pair_out[p, 2]
        else:
            fx -= pair_out[p, 0]
            fy -= pair_out[p, 1]
            tq += pair_out[p, 3]
        eh += 0.5 * pair_out[p, 4]
        ef += 0.5 * pair_out[p, 5]
        if with_stored:
            es += 0.5 * pair_out[p, 6]
    r = radius[i]
    for w in range(3 if side_walls else 1):     # floor, then left and right walls
        if w == FLOOR:
            wnx, wny, delta = 0.0, -1.0, r - pos[i, 1]
        elif w == LEFT:
            wnx, wny, delta = -1.0, 0.0, r - (pos[i, 0] + half_width)
        else:
            wnx, wny, delta = 1.0, 0.0, r - (half_width - pos[i, 0])
        if delta <= 0.0 and wall_dmax[i, w] == 0.0:
            continue
        wfx, wfy, wtq, h, f, s = _wall_contact(i, w, wnx, wny, delta, vel, omega, radius,
                                               wall_xi, wall_dmax, k_load, k_unload, k_tan,
                                               mu_wall, dt_slip)
        fx += wfx
        fy += wfy
        tq += wtq
        eh += h
        ef += f
        if with_stored:
            es += s
    return fx, fy, tq, eh, ef, es


@njit(cache=True, parallel=True)
def gather_kick(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start, nbr_split,
                nbr_pair, pair_out,
                wall_xi, wall_dmax, side_walls, half_width,
                k_load, k_unload, k_tan, mu_wall, gravity, dt, h_open, h_close, dt_slip,
                force, torque, diss_hyst, diss_fric, elastic, mode, ref_pos, disp2):
    """Total force and torque on every disk (see _disk_force), then by mode:
    FORCES_ONLY, KICK (the closing kick of this step, v += F/m h_close) or KICK_DRIFT (that,
    then the opening kick v += F/m h_open and drift x += v dt of the next step, with
    disp2[i] = |x_i - ref_pos_i|^2). Velocity Verlet: h_open = h_close = dt/2; symplectic
    Euler: h_open = dt, h_close = 0 (see integrate.KICKS).
    diss_hyst and diss_fric accumulate (cumulative per disk); elastic is overwritten, with the
    stored energy in FORCES_ONLY and KICK (the last step of a call) and 0 in KICK_DRIFT.
    dt_slip: see pair_forces. The arithmetic is the same, operation for operation, as
    separate gather, kick and kick-drift kernels."""
    with_stored = mode != KICK_DRIFT
    for i in prange(pos.shape[0]):
        fx, fy, tq, eh, ef, es = _disk_force(
            i, pos, vel, omega, radius, mass, nbr_start, nbr_split, nbr_pair, pair_out, wall_xi,
            wall_dmax, side_walls, half_width, k_load, k_unload, k_tan, mu_wall, gravity, dt_slip,
            with_stored)
        force[i, 0] = fx
        force[i, 1] = fy
        torque[i] = tq
        diss_hyst[i] += eh
        diss_fric[i] += ef
        elastic[i] = es
        if mode == FORCES_ONLY:
            continue
        vel[i, 0] += fx * inv_mass[i] * h_close
        vel[i, 1] += fy * inv_mass[i] * h_close
        omega[i] += tq * inv_inertia[i] * h_close
        if mode == KICK_DRIFT:
            vel[i, 0] += fx * inv_mass[i] * h_open
            vel[i, 1] += fy * inv_mass[i] * h_open
            omega[i] += tq * inv_inertia[i] * h_open
            pos[i, 0] += vel[i, 0] * dt
            pos[i, 1] += vel[i, 1] * dt
            dx = pos[i, 0] - ref_pos[i, 0]
            dy = pos[i, 1] - ref_pos[i, 1]
            disp2[i] = dx * dx + dy * dy
