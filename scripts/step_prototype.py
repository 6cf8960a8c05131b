#!/usr/bin/env python3
"""Prototype of a faster step, side by side with the probe (issue 13, session 5).

Builds, in this file, variants of granucol's two per-step kernels (pair forces, and the
per-disk gather with the floor, the books and the kicks), runs each on the same arrays as
granucol's own kernels (the shared 5000-disk scene after 200 steps, skin 0.3 d), checks that
every variant gives the same bits as kernels/step.py over --check steps (positions, velocities,
spins, forces, histories, losses), then times each against the probe's kernels on the same
positions: CPU time per call on one thread, medians of --rounds rounds, alternated.

    NUMBA_NUM_THREADS=1 python scripts/step_prototype.py --rounds 5

Variants (pair kernel / gather), each checked for the same bits as kernels/step.py:
  cur     the kernels of kernels/step.py, called as they are (the reference)
  owner   pair kernel over owning disks (prange over disks, each looping over the pairs it
          owns, contiguous in the pair list), summing the owned pairs' losses of the step into
          two per-disk arrays in partner order: the record shrinks to 4 arrays and the gather
          reads the losses once per disk (same sums in the same order: the same bits)
  contig  owner + the gather reads the owned pairs' records from their contiguous range
          (pair_start[i] ... pair_start[i+1]) instead of through nbr_pair
  floor   owner + contig + the floor contact evaluated in the pair kernel (the owner loop
          visits every disk once, with its position and velocity in registers), its force and
          torque into three per-disk arrays that the gather adds after the partners (the floor
          comes first among the walls, and fx, fy, tq never hold -0.0, so adding an exact zero
          for a disk off the floor changes no bit); without side walls the pair kernel books
          the step's losses itself
  floor4  floor with the 4-slot record interleaved in one flat array rec[4 p + c]
  flat6   the flat pair loop with a 6-slot interleaved record, forces and losses in one line
  soa     the kernels (hot gather) on 1-D x, y, vx, vy, fx, fy instead of [N, 2]: adopted
          in kernels/step.py after this measurement, so it now runs cur's kernels
Gather-only variants (wrong physics on purpose, for timing): the current gather with one
feature taken out (books, the wall loop, the runtime mode, granucol's gravity form, the
conditional floor-history stores), all of them, all but one; floor4 with the mode and/or the
side walls fixed at compile time. They show the cost is not additive: each feature alone
costs nothing measurable, all together 30 %.
Two timing modes. The first one written (--frozen: each kernel called --calls times on the
same positions) gave cur 224, floor4 174, probe 156 us per step and looked like a 1.3x; it was
an artefact: called again and again on frozen positions a kernel runs up to 1.6x faster than
in a run (the branch predictor learns the exact sequence of in-contact, loading and sliding
branches). The default mode steps every variant's own copy of the column (pair kernel, gather,
pair kernel, ...) and gives, 1 thread, N = 5000, skin 0.3 d (2026-12-15, load ~5): cur 228,
owner 272, floor4 267, flat6 233, probe 169 us per step. The owner loop is slower (its inner
loop's variable trip count costs more mispredictions than it saves loads); nothing here was
adopted. A measuring instrument.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit, prange

import granucol  # noqa: F401  (TBB layer, source-keyed cache)
from granucol.checks import bench
from granucol.core.simulation import Simulation, State
from granucol.kernels.model import (DT, GRAVITY, H_CLOSE, H_OPEN, MU, MU_WALL, ContactModel)
from granucol.kernels.step import FLOOR, LEFT, FORCES_ONLY, KICK_DRIFT

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("GRANUCOL_SHARED", ROOT.parent / "shared"))


def build(model: ContactModel):
    nlaw, tlaw = model.laws[:2]
    PN, PT = model.offsets()[:2]
    normal_load, normal_force, normal_stored = nlaw.make(PN)
    tangential_load, tangential_force, tangential_stored = tlaw.make(PT)

    @njit(inline="always")
    def contact(delta, nx, ny, dvx, dvy, spin, inv_m_sum, mu, cn, ct, hn, ht, dt_slip):
        v_n = -(dvx * nx + dvy * ny)
        v_t = dvx * (-ny) + dvy * nx - spin
        fn, ln, hn = normal_force(delta, v_n, inv_m_sum, dt_slip, cn, hn)
        ft, lt, ht = tangential_force(v_t * dt_slip, v_t, abs(fn), mu, inv_m_sum, dt_slip, ct, ht)
        return -fn * nx - ft * ny, -fn * ny + ft * nx, ft, ln, lt, hn, ht

    @njit(inline="always")
    def wall_geometry(w, x, y, r, half_width):
        if w == FLOOR:
            return 0.0, -1.0, r - y
        if w == LEFT:
            return -1.0, 0.0, r - (x + half_width)
        return 1.0, 0.0, r - (half_width - x)

    @njit(inline="always")
    def one_pair(p, i, j, pos, vel, omega, radius, inv_mass, h_n, h_t, mu, cn, ct, dt_slip,
                 xi_, yi_, ri, vxi, vyi, wi, imi, r_fx, r_fy, r_ti, r_tj):
        """Writes pair p's record; returns its (normal, tangential) loss of the step."""
        dx = pos[j, 0] - xi_
        dy = pos[j, 1] - yi_
        rsum = ri + radius[j]
        d2 = dx * dx + dy * dy
        if d2 >= rsum * rsum:
            lt = 0.0
            if h_n[p] != 0.0 or h_t[p] != 0.0:
                lt = tangential_stored(ct, h_t[p])
                h_n[p] = 0.0
                h_t[p] = 0.0
            r_fx[p] = 0.0
            r_fy[p] = 0.0
            r_ti[p] = 0.0
            r_tj[p] = 0.0
            return 0.0, lt
        dist = np.sqrt(d2)
        inv = 1.0 / dist
        nx = dx * inv
        ny = dy * inv
        delta = rsum - dist
        li = ri - 0.5 * delta
        lj = radius[j] - 0.5 * delta
        fx, fy, ft, ln, lt, hn, ht = contact(delta, nx, ny, vel[j, 0] - vxi, vel[j, 1] - vyi,
                                             wi * li + omega[j] * lj, imi + inv_mass[j], mu,
                                             cn, ct, h_n[p], h_t[p], dt_slip)
        h_n[p] = hn
        h_t[p] = ht
        r_fx[p] = fx
        r_fy[p] = fy
        r_ti[p] = li * ft
        r_tj[p] = lj * ft
        return ln, lt

    @njit(parallel=True)
    def pair_owner(pos, vel, omega, radius, inv_mass, pair_start, pair_j, h_n, h_t,
                   r_fx, r_fy, r_ti, r_tj, loss_n, loss_t, prm, dt_slip):
        mu = prm[MU]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        for i in prange(pos.shape[0]):
            en = 0.0
            et = 0.0
            xi_ = pos[i, 0]
            yi_ = pos[i, 1]
            ri = radius[i]
            vxi = vel[i, 0]
            vyi = vel[i, 1]
            wi = omega[i]
            imi = inv_mass[i]
            for p in range(pair_start[i], pair_start[i + 1]):
                ln, lt = one_pair(p, i, pair_j[p], pos, vel, omega, radius, inv_mass, h_n, h_t,
                                  mu, cn, ct, dt_slip, xi_, yi_, ri, vxi, vyi, wi, imi,
                                  r_fx, r_fy, r_ti, r_tj)
                en += ln
                et += lt
            loss_n[i] = en
            loss_t[i] = et

    @njit(parallel=True)
    def pair_floor(pos, vel, omega, radius, inv_mass, pair_start, pair_j, h_n, h_t,
                   r_fx, r_fy, r_ti, r_tj, w_n, w_t, f_fx, f_fy, f_tq, loss_n, loss_t,
                   diss_n, diss_t, side_walls, prm, dt_slip):
        """owner loop + the floor contact of every disk (force, torque into f_*), losses of
        the owned pairs and the floor: into diss_* directly without side walls, else into
        loss_* for the gather to finish."""
        mu = prm[MU]
        mu_w = prm[MU_WALL]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        for i in prange(pos.shape[0]):
            en = 0.0
            et = 0.0
            xi_ = pos[i, 0]
            yi_ = pos[i, 1]
            ri = radius[i]
            vxi = vel[i, 0]
            vyi = vel[i, 1]
            wi = omega[i]
            imi = inv_mass[i]
            for p in range(pair_start[i], pair_start[i + 1]):
                ln, lt = one_pair(p, i, pair_j[p], pos, vel, omega, radius, inv_mass, h_n, h_t,
                                  mu, cn, ct, dt_slip, xi_, yi_, ri, vxi, vyi, wi, imi,
                                  r_fx, r_fy, r_ti, r_tj)
                en += ln
                et += lt
            delta = ri - yi_
            if delta <= 0.0:
                if w_n[i] != 0.0 or w_t[i] != 0.0:
                    et += tangential_stored(ct, w_t[i])
                    w_n[i] = 0.0
                    w_t[i] = 0.0
                f_fx[i] = 0.0
                f_fy[i] = 0.0
                f_tq[i] = 0.0
            else:
                li = ri - 0.5 * delta
                wfx, wfy, ft, ln, lt, hn, ht = contact(delta, 0.0, -1.0, -vxi, -vyi, wi * li,
                                                       imi, mu_w, cn, ct, w_n[i], w_t[i],
                                                       dt_slip)
                w_n[i] = hn
                w_t[i] = ht
                f_fx[i] = wfx
                f_fy[i] = wfy
                f_tq[i] = li * ft
                en += ln
                et += lt
            if side_walls:
                loss_n[i] = en
                loss_t[i] = et
            else:
                diss_n[i] += en
                diss_t[i] += et

    @njit(parallel=True)
    def gather_floor(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start,
                     nbr_split, nbr_pair, pair_start, r_fx, r_fy, r_ti, r_tj, f_fx, f_fy, f_tq,
                     loss_n, loss_t, w_n, w_t, side_walls, half_width, prm, dt_slip, force,
                     torque, diss_n, diss_t, mode, ref_pos):
        g = prm[GRAVITY]
        dt = prm[DT]
        mu_w = prm[MU_WALL]
        h_open = prm[H_OPEN]
        h_close = prm[H_CLOSE]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        n = pos.shape[0]
        dmax2 = 0.0
        for i in prange(n):
            fx = 0.0
            fy = -mass[i] * g
            tq = 0.0
            split = nbr_split[i]
            for k in range(nbr_start[i], split):
                p = nbr_pair[k]
                fx -= r_fx[p]
                fy -= r_fy[p]
                tq += r_tj[p]
            for p in range(pair_start[i], pair_start[i + 1]):
                fx += r_fx[p]
                fy += r_fy[p]
                tq += r_ti[p]
            fx += f_fx[i]
            fy += f_fy[i]
            tq += f_tq[i]
            x = pos[i, 0]
            y = pos[i, 1]
            if side_walls:
                en = loss_n[i]
                et = loss_t[i]
                r = radius[i]
                for w in range(1, 3):
                    wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                    row = w * n + i
                    if delta <= 0.0:
                        if w_n[row] != 0.0 or w_t[row] != 0.0:
                            et += tangential_stored(ct, w_t[row])
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                        continue
                    li = r - 0.5 * delta
                    wfx, wfy, ft, ln, lt, hn, ht = contact(delta, wnx, wny, -vel[i, 0],
                                                           -vel[i, 1], omega[i] * li,
                                                           inv_mass[i], mu_w, cn, ct,
                                                           w_n[row], w_t[row], dt_slip)
                    w_n[row] = hn
                    w_t[row] = ht
                    fx += wfx
                    fy += wfy
                    tq += li * ft
                    en += ln
                    et += lt
                diss_n[i] += en
                diss_t[i] += et
            force[i, 0] = fx
            force[i, 1] = fy
            torque[i] = tq
            if mode != FORCES_ONLY:
                ax = fx * inv_mass[i]
                ay = fy * inv_mass[i]
                al = tq * inv_inertia[i]
                vx = vel[i, 0] + ax * h_close
                vy = vel[i, 1] + ay * h_close
                om = omega[i] + al * h_close
                if mode == KICK_DRIFT:
                    vx += ax * h_open
                    vy += ay * h_open
                    om += al * h_open
                    x += vx * dt
                    y += vy * dt
                    pos[i, 0] = x
                    pos[i, 1] = y
                    ddx = x - ref_pos[i, 0]
                    ddy = y - ref_pos[i, 1]
                    dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                vel[i, 0] = vx
                vel[i, 1] = vy
                omega[i] = om
        return dmax2

    @njit(inline="always")
    def one_pair4(p, i, j, pos, vel, omega, radius, inv_mass, h_n, h_t, mu, cn, ct, dt_slip,
                 xi_, yi_, ri, vxi, vyi, wi, imi, rec):
        """Writes pair p's record; returns its (normal, tangential) loss of the step."""
        dx = pos[j, 0] - xi_
        dy = pos[j, 1] - yi_
        rsum = ri + radius[j]
        d2 = dx * dx + dy * dy
        if d2 >= rsum * rsum:
            lt = 0.0
            if h_n[p] != 0.0 or h_t[p] != 0.0:
                lt = tangential_stored(ct, h_t[p])
                h_n[p] = 0.0
                h_t[p] = 0.0
            rec[4 * p + 0] = 0.0
            rec[4 * p + 1] = 0.0
            rec[4 * p + 2] = 0.0
            rec[4 * p + 3] = 0.0
            return 0.0, lt
        dist = np.sqrt(d2)
        inv = 1.0 / dist
        nx = dx * inv
        ny = dy * inv
        delta = rsum - dist
        li = ri - 0.5 * delta
        lj = radius[j] - 0.5 * delta
        fx, fy, ft, ln, lt, hn, ht = contact(delta, nx, ny, vel[j, 0] - vxi, vel[j, 1] - vyi,
                                             wi * li + omega[j] * lj, imi + inv_mass[j], mu,
                                             cn, ct, h_n[p], h_t[p], dt_slip)
        h_n[p] = hn
        h_t[p] = ht
        rec[4 * p + 0] = fx
        rec[4 * p + 1] = fy
        rec[4 * p + 2] = li * ft
        rec[4 * p + 3] = lj * ft
        return ln, lt

    @njit(parallel=True)
    def pair_floor4(pos, vel, omega, radius, inv_mass, pair_start, pair_j, h_n, h_t,
                   rec, w_n, w_t, f_fx, f_fy, f_tq, loss_n, loss_t,
                   diss_n, diss_t, side_walls, prm, dt_slip):
        """owner loop + the floor contact of every disk (force, torque into f_*), losses of
        the owned pairs and the floor: into diss_* directly without side walls, else into
        loss_* for the gather to finish."""
        mu = prm[MU]
        mu_w = prm[MU_WALL]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        for i in prange(pos.shape[0]):
            en = 0.0
            et = 0.0
            xi_ = pos[i, 0]
            yi_ = pos[i, 1]
            ri = radius[i]
            vxi = vel[i, 0]
            vyi = vel[i, 1]
            wi = omega[i]
            imi = inv_mass[i]
            for p in range(pair_start[i], pair_start[i + 1]):
                ln, lt = one_pair4(p, i, pair_j[p], pos, vel, omega, radius, inv_mass, h_n, h_t,
                                  mu, cn, ct, dt_slip, xi_, yi_, ri, vxi, vyi, wi, imi,
                                  rec)
                en += ln
                et += lt
            delta = ri - yi_
            if delta <= 0.0:
                if w_n[i] != 0.0 or w_t[i] != 0.0:
                    et += tangential_stored(ct, w_t[i])
                    w_n[i] = 0.0
                    w_t[i] = 0.0
                f_fx[i] = 0.0
                f_fy[i] = 0.0
                f_tq[i] = 0.0
            else:
                li = ri - 0.5 * delta
                wfx, wfy, ft, ln, lt, hn, ht = contact(delta, 0.0, -1.0, -vxi, -vyi, wi * li,
                                                       imi, mu_w, cn, ct, w_n[i], w_t[i],
                                                       dt_slip)
                w_n[i] = hn
                w_t[i] = ht
                f_fx[i] = wfx
                f_fy[i] = wfy
                f_tq[i] = li * ft
                en += ln
                et += lt
            if side_walls:
                loss_n[i] = en
                loss_t[i] = et
            else:
                diss_n[i] += en
                diss_t[i] += et

    @njit(parallel=True)
    def gather_floor4(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start,
                     nbr_split, nbr_pair, pair_start, rec, f_fx, f_fy, f_tq,
                     loss_n, loss_t, w_n, w_t, side_walls, half_width, prm, dt_slip, force,
                     torque, diss_n, diss_t, mode, ref_pos):
        g = prm[GRAVITY]
        dt = prm[DT]
        mu_w = prm[MU_WALL]
        h_open = prm[H_OPEN]
        h_close = prm[H_CLOSE]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        n = pos.shape[0]
        dmax2 = 0.0
        for i in prange(n):
            fx = 0.0
            fy = -mass[i] * g
            tq = 0.0
            split = nbr_split[i]
            for k in range(nbr_start[i], split):
                p = nbr_pair[k]
                fx -= rec[4 * p + 0]
                fy -= rec[4 * p + 1]
                tq += rec[4 * p + 3]
            for p in range(pair_start[i], pair_start[i + 1]):
                fx += rec[4 * p + 0]
                fy += rec[4 * p + 1]
                tq += rec[4 * p + 2]
            fx += f_fx[i]
            fy += f_fy[i]
            tq += f_tq[i]
            x = pos[i, 0]
            y = pos[i, 1]
            if side_walls:
                en = loss_n[i]
                et = loss_t[i]
                r = radius[i]
                for w in range(1, 3):
                    wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                    row = w * n + i
                    if delta <= 0.0:
                        if w_n[row] != 0.0 or w_t[row] != 0.0:
                            et += tangential_stored(ct, w_t[row])
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                        continue
                    li = r - 0.5 * delta
                    wfx, wfy, ft, ln, lt, hn, ht = contact(delta, wnx, wny, -vel[i, 0],
                                                           -vel[i, 1], omega[i] * li,
                                                           inv_mass[i], mu_w, cn, ct,
                                                           w_n[row], w_t[row], dt_slip)
                    w_n[row] = hn
                    w_t[row] = ht
                    fx += wfx
                    fy += wfy
                    tq += li * ft
                    en += ln
                    et += lt
                diss_n[i] += en
                diss_t[i] += et
            force[i, 0] = fx
            force[i, 1] = fy
            torque[i] = tq
            if mode != FORCES_ONLY:
                ax = fx * inv_mass[i]
                ay = fy * inv_mass[i]
                al = tq * inv_inertia[i]
                vx = vel[i, 0] + ax * h_close
                vy = vel[i, 1] + ay * h_close
                om = omega[i] + al * h_close
                if mode == KICK_DRIFT:
                    vx += ax * h_open
                    vy += ay * h_open
                    om += al * h_open
                    x += vx * dt
                    y += vy * dt
                    pos[i, 0] = x
                    pos[i, 1] = y
                    ddx = x - ref_pos[i, 0]
                    ddy = y - ref_pos[i, 1]
                    dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                vel[i, 0] = vx
                vel[i, 1] = vy
                omega[i] = om
        return dmax2

    @njit(parallel=True)
    def g4_mode(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start,
                     nbr_split, nbr_pair, pair_start, rec, f_fx, f_fy, f_tq,
                     loss_n, loss_t, w_n, w_t, side_walls, half_width, prm, dt_slip, force,
                     torque, diss_n, diss_t, mode, ref_pos):
        g = prm[GRAVITY]
        dt = prm[DT]
        mu_w = prm[MU_WALL]
        h_open = prm[H_OPEN]
        h_close = prm[H_CLOSE]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        n = pos.shape[0]
        dmax2 = 0.0
        for i in prange(n):
            fx = 0.0
            fy = -mass[i] * g
            tq = 0.0
            split = nbr_split[i]
            for k in range(nbr_start[i], split):
                p = nbr_pair[k]
                fx -= rec[4 * p + 0]
                fy -= rec[4 * p + 1]
                tq += rec[4 * p + 3]
            for p in range(pair_start[i], pair_start[i + 1]):
                fx += rec[4 * p + 0]
                fy += rec[4 * p + 1]
                tq += rec[4 * p + 2]
            fx += f_fx[i]
            fy += f_fy[i]
            tq += f_tq[i]
            x = pos[i, 0]
            y = pos[i, 1]
            if side_walls:
                en = loss_n[i]
                et = loss_t[i]
                r = radius[i]
                for w in range(1, 3):
                    wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                    row = w * n + i
                    if delta <= 0.0:
                        if w_n[row] != 0.0 or w_t[row] != 0.0:
                            et += tangential_stored(ct, w_t[row])
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                        continue
                    li = r - 0.5 * delta
                    wfx, wfy, ft, ln, lt, hn, ht = contact(delta, wnx, wny, -vel[i, 0],
                                                           -vel[i, 1], omega[i] * li,
                                                           inv_mass[i], mu_w, cn, ct,
                                                           w_n[row], w_t[row], dt_slip)
                    w_n[row] = hn
                    w_t[row] = ht
                    fx += wfx
                    fy += wfy
                    tq += li * ft
                    en += ln
                    et += lt
                diss_n[i] += en
                diss_t[i] += et
            force[i, 0] = fx
            force[i, 1] = fy
            torque[i] = tq
            if True:
                ax = fx * inv_mass[i]
                ay = fy * inv_mass[i]
                al = tq * inv_inertia[i]
                vx = vel[i, 0] + ax * h_close
                vy = vel[i, 1] + ay * h_close
                om = omega[i] + al * h_close
                if True:
                    vx += ax * h_open
                    vy += ay * h_open
                    om += al * h_open
                    x += vx * dt
                    y += vy * dt
                    pos[i, 0] = x
                    pos[i, 1] = y
                    ddx = x - ref_pos[i, 0]
                    ddy = y - ref_pos[i, 1]
                    dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                vel[i, 0] = vx
                vel[i, 1] = vy
                omega[i] = om
        return dmax2

    @njit(parallel=True)
    def g4_side(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start,
                     nbr_split, nbr_pair, pair_start, rec, f_fx, f_fy, f_tq,
                     loss_n, loss_t, w_n, w_t, side_walls, half_width, prm, dt_slip, force,
                     torque, diss_n, diss_t, mode, ref_pos):
        g = prm[GRAVITY]
        dt = prm[DT]
        mu_w = prm[MU_WALL]
        h_open = prm[H_OPEN]
        h_close = prm[H_CLOSE]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        n = pos.shape[0]
        dmax2 = 0.0
        for i in prange(n):
            fx = 0.0
            fy = -mass[i] * g
            tq = 0.0
            split = nbr_split[i]
            for k in range(nbr_start[i], split):
                p = nbr_pair[k]
                fx -= rec[4 * p + 0]
                fy -= rec[4 * p + 1]
                tq += rec[4 * p + 3]
            for p in range(pair_start[i], pair_start[i + 1]):
                fx += rec[4 * p + 0]
                fy += rec[4 * p + 1]
                tq += rec[4 * p + 2]
            fx += f_fx[i]
            fy += f_fy[i]
            tq += f_tq[i]
            x = pos[i, 0]
            y = pos[i, 1]
            if False:
                en = loss_n[i]
                et = loss_t[i]
                r = radius[i]
                for w in range(1, 3):
                    wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                    row = w * n + i
                    if delta <= 0.0:
                        if w_n[row] != 0.0 or w_t[row] != 0.0:
                            et += tangential_stored(ct, w_t[row])
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                        continue
                    li = r - 0.5 * delta
                    wfx, wfy, ft, ln, lt, hn, ht = contact(delta, wnx, wny, -vel[i, 0],
                                                           -vel[i, 1], omega[i] * li,
                                                           inv_mass[i], mu_w, cn, ct,
                                                           w_n[row], w_t[row], dt_slip)
                    w_n[row] = hn
                    w_t[row] = ht
                    fx += wfx
                    fy += wfy
                    tq += li * ft
                    en += ln
                    et += lt
                diss_n[i] += en
                diss_t[i] += et
            force[i, 0] = fx
            force[i, 1] = fy
            torque[i] = tq
            if mode != FORCES_ONLY:
                ax = fx * inv_mass[i]
                ay = fy * inv_mass[i]
                al = tq * inv_inertia[i]
                vx = vel[i, 0] + ax * h_close
                vy = vel[i, 1] + ay * h_close
                om = omega[i] + al * h_close
                if mode == KICK_DRIFT:
                    vx += ax * h_open
                    vy += ay * h_open
                    om += al * h_open
                    x += vx * dt
                    y += vy * dt
                    pos[i, 0] = x
                    pos[i, 1] = y
                    ddx = x - ref_pos[i, 0]
                    ddy = y - ref_pos[i, 1]
                    dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                vel[i, 0] = vx
                vel[i, 1] = vy
                omega[i] = om
        return dmax2

    @njit(parallel=True)
    def g4_both(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start,
                     nbr_split, nbr_pair, pair_start, rec, f_fx, f_fy, f_tq,
                     loss_n, loss_t, w_n, w_t, side_walls, half_width, prm, dt_slip, force,
                     torque, diss_n, diss_t, mode, ref_pos):
        g = prm[GRAVITY]
        dt = prm[DT]
        mu_w = prm[MU_WALL]
        h_open = prm[H_OPEN]
        h_close = prm[H_CLOSE]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        n = pos.shape[0]
        dmax2 = 0.0
        for i in prange(n):
            fx = 0.0
            fy = -mass[i] * g
            tq = 0.0
            split = nbr_split[i]
            for k in range(nbr_start[i], split):
                p = nbr_pair[k]
                fx -= rec[4 * p + 0]
                fy -= rec[4 * p + 1]
                tq += rec[4 * p + 3]
            for p in range(pair_start[i], pair_start[i + 1]):
                fx += rec[4 * p + 0]
                fy += rec[4 * p + 1]
                tq += rec[4 * p + 2]
            fx += f_fx[i]
            fy += f_fy[i]
            tq += f_tq[i]
            x = pos[i, 0]
            y = pos[i, 1]
            if False:
                en = loss_n[i]
                et = loss_t[i]
                r = radius[i]
                for w in range(1, 3):
                    wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                    row = w * n + i
                    if delta <= 0.0:
                        if w_n[row] != 0.0 or w_t[row] != 0.0:
                            et += tangential_stored(ct, w_t[row])
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                        continue
                    li = r - 0.5 * delta
                    wfx, wfy, ft, ln, lt, hn, ht = contact(delta, wnx, wny, -vel[i, 0],
                                                           -vel[i, 1], omega[i] * li,
                                                           inv_mass[i], mu_w, cn, ct,
                                                           w_n[row], w_t[row], dt_slip)
                    w_n[row] = hn
                    w_t[row] = ht
                    fx += wfx
                    fy += wfy
                    tq += li * ft
                    en += ln
                    et += lt
                diss_n[i] += en
                diss_t[i] += et
            force[i, 0] = fx
            force[i, 1] = fy
            torque[i] = tq
            if True:
                ax = fx * inv_mass[i]
                ay = fy * inv_mass[i]
                al = tq * inv_inertia[i]
                vx = vel[i, 0] + ax * h_close
                vy = vel[i, 1] + ay * h_close
                om = omega[i] + al * h_close
                if True:
                    vx += ax * h_open
                    vy += ay * h_open
                    om += al * h_open
                    x += vx * dt
                    y += vy * dt
                    pos[i, 0] = x
                    pos[i, 1] = y
                    ddx = x - ref_pos[i, 0]
                    ddy = y - ref_pos[i, 1]
                    dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                vel[i, 0] = vx
                vel[i, 1] = vy
                omega[i] = om
        return dmax2

    @njit(parallel=True)
    def pair_flat6(pos, vel, omega, radius, inv_mass, pair_i, pair_j, h_n, h_t, rec, prm,
                   dt_slip):
        """The old flat pair loop (prange over pairs) into one interleaved record of six
        slots per pair, rec[6 p + c]: fx, fy, torque i, torque j, normal, tangential loss."""
        mu = prm[MU]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        for p in prange(pair_i.size):
            i = pair_i[p]
            j = pair_j[p]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            rsum = radius[i] + radius[j]
            d2 = dx * dx + dy * dy
            q = 6 * p
            if d2 >= rsum * rsum:
                lt = 0.0
                if h_n[p] != 0.0 or h_t[p] != 0.0:
                    lt = tangential_stored(ct, h_t[p])
                    h_n[p] = 0.0
                    h_t[p] = 0.0
                rec[q] = 0.0
                rec[q + 1] = 0.0
                rec[q + 2] = 0.0
                rec[q + 3] = 0.0
                rec[q + 4] = 0.0
                rec[q + 5] = lt
                continue
            dist = np.sqrt(d2)
            inv = 1.0 / dist
            nx = dx * inv
            ny = dy * inv
            delta = rsum - dist
            li = radius[i] - 0.5 * delta
            lj = radius[j] - 0.5 * delta
            fx, fy, ft, ln, lt, hn, ht = contact(delta, nx, ny, vel[j, 0] - vel[i, 0],
                                                 vel[j, 1] - vel[i, 1],
                                                 omega[i] * li + omega[j] * lj,
                                                 inv_mass[i] + inv_mass[j], mu, cn, ct, h_n[p],
                                                 h_t[p], dt_slip)
            h_n[p] = hn
            h_t[p] = ht
            rec[q] = fx
            rec[q + 1] = fy
            rec[q + 2] = li * ft
            rec[q + 3] = lj * ft
            rec[q + 4] = ln
            rec[q + 5] = lt

    @njit(parallel=True)
    def gather6(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start, nbr_split,
                nbr_pair, pair_start, rec, w_n, w_t, side_walls, half_width, prm, dt_slip,
                force, torque, diss_n, diss_t, mode, ref_pos):
        """The old gather reading the six-slot record: the partner's pairs through nbr_pair,
        the owned ones from their contiguous range (forces and losses in one cache line)."""
        g = prm[GRAVITY]
        dt = prm[DT]
        mu_w = prm[MU_WALL]
        h_open = prm[H_OPEN]
        h_close = prm[H_CLOSE]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        n_walls = 3 if side_walls else 1
        n = pos.shape[0]
        dmax2 = 0.0
        for i in prange(n):
            fx = 0.0
            fy = -mass[i] * g
            tq = 0.0
            en = 0.0
            et = 0.0
            for k in range(nbr_start[i], nbr_split[i]):
                q = 6 * nbr_pair[k]
                fx -= rec[q]
                fy -= rec[q + 1]
                tq += rec[q + 3]
            for p in range(pair_start[i], pair_start[i + 1]):
                q = 6 * p
                fx += rec[q]
                fy += rec[q + 1]
                tq += rec[q + 2]
                en += rec[q + 4]
                et += rec[q + 5]
            r = radius[i]
            x = pos[i, 0]
            y = pos[i, 1]
            for w in range(n_walls):
                wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                row = w * n + i
                if delta <= 0.0:
                    if w_n[row] != 0.0 or w_t[row] != 0.0:
                        et += tangential_stored(ct, w_t[row])
                        w_n[row] = 0.0
                        w_t[row] = 0.0
                    continue
                li = r - 0.5 * delta
                wfx, wfy, ft, ln, lt, hn, ht = contact(delta, wnx, wny, -vel[i, 0], -vel[i, 1],
                                                       omega[i] * li, inv_mass[i], mu_w, cn, ct,
                                                       w_n[row], w_t[row], dt_slip)
                w_n[row] = hn
                w_t[row] = ht
                fx += wfx
                fy += wfy
                tq += li * ft
                en += ln
                et += lt
            force[i, 0] = fx
            force[i, 1] = fy
            torque[i] = tq
            diss_n[i] += en
            diss_t[i] += et
            if mode != FORCES_ONLY:
                ax = fx * inv_mass[i]
                ay = fy * inv_mass[i]
                al = tq * inv_inertia[i]
                vx = vel[i, 0] + ax * h_close
                vy = vel[i, 1] + ay * h_close
                om = omega[i] + al * h_close
                if mode == KICK_DRIFT:
                    vx += ax * h_open
                    vy += ay * h_open
                    om += al * h_open
                    x += vx * dt
                    y += vy * dt
                    pos[i, 0] = x
                    pos[i, 1] = y
                    ddx = x - ref_pos[i, 0]
                    ddy = y - ref_pos[i, 1]
                    dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                vel[i, 0] = vx
                vel[i, 1] = vy
                omega[i] = om
        return dmax2

    def make_gather(contig, books=True, wall_loop=True, fixed_mode=False, probe_grav=False, floor_store=False):
        @njit(parallel=True)
        def gather(pos, vel, omega, radius, mass, inv_mass, inv_inertia, nbr_start, nbr_split,
                   nbr_pair, pair_start, r_fx, r_fy, r_ti, r_tj, loss_n, loss_t, w_n, w_t,
                   side_walls, half_width, prm, dt_slip, force, torque, diss_n, diss_t, mode,
                   ref_pos):
            g = prm[GRAVITY]
            dt = prm[DT]
            mu_w = prm[MU_WALL]
            h_open = prm[H_OPEN]
            h_close = prm[H_CLOSE]
            cn = normal_load(prm)
            ct = tangential_load(prm)
            n_walls = 3 if side_walls else 1
            n = pos.shape[0]
            dmax2 = 0.0
            for i in prange(n):
                fx = 0.0
                fy = 0.0 if probe_grav else -mass[i] * g
                tq = 0.0
                split = nbr_split[i]
                for k in range(nbr_start[i], split):
                    p = nbr_pair[k]
                    fx -= r_fx[p]
                    fy -= r_fy[p]
                    tq += r_tj[p]
                if contig:
                    for p in range(pair_start[i], pair_start[i + 1]):
                        fx += r_fx[p]
                        fy += r_fy[p]
                        tq += r_ti[p]
                else:
                    for k in range(split, nbr_start[i + 1]):
                        p = nbr_pair[k]
                        fx += r_fx[p]
                        fy += r_fy[p]
                        tq += r_ti[p]
                en = loss_n[i]
                et = loss_t[i]
                r = radius[i]
                x = pos[i, 0]
                y = pos[i, 1]
                for w in range(n_walls if wall_loop else 1):
                    if wall_loop:
                        wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                    else:
                        wnx, wny, delta = 0.0, -1.0, r - y
                    row = w * n + i
                    if delta <= 0.0:
                        if floor_store:
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                        elif w_n[row] != 0.0 or w_t[row] != 0.0:
                            et += tangential_stored(ct, w_t[row])
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                        continue
                    li = r - 0.5 * delta
                    wfx, wfy, ft, ln, lt, hn, ht = contact(delta, wnx, wny, -vel[i, 0],
                                                           -vel[i, 1], omega[i] * li,
                                                           inv_mass[i], mu_w, cn, ct,
                                                           w_n[row], w_t[row], dt_slip)
                    w_n[row] = hn
                    w_t[row] = ht
                    fx += wfx
                    fy += wfy
                    tq += li * ft
                    en += ln
                    et += lt
                force[i, 0] = fx
                force[i, 1] = fy
                torque[i] = tq
                if books:
                    diss_n[i] += en
                    diss_t[i] += et
                if fixed_mode or mode != FORCES_ONLY:
                    ax = fx * inv_mass[i]
                    ay = fy * inv_mass[i] - (g if probe_grav else 0.0)
                    al = tq * inv_inertia[i]
                    vx = vel[i, 0] + ax * h_close
                    vy = vel[i, 1] + ay * h_close
                    om = omega[i] + al * h_close
                    if fixed_mode or mode == KICK_DRIFT:
                        vx += ax * h_open
                        vy += ay * h_open
                        om += al * h_open
                        x += vx * dt
                        y += vy * dt
                        pos[i, 0] = x
                        pos[i, 1] = y
                        ddx = x - ref_pos[i, 0]
                        ddy = y - ref_pos[i, 1]
                        dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                    vel[i, 0] = vx
                    vel[i, 1] = vy
                    omega[i] = om
            return dmax2
        return gather

    return dict(pair_flat6=pair_flat6, gather6=gather6, g4_mode=g4_mode, g4_side=g4_side, g4_both=g4_both, pair_floor4=pair_floor4, gather_floor4=gather_floor4, pair_owner=pair_owner, pair_floor=pair_floor, gather_floor=gather_floor, gather_nbr=make_gather(False),
                gather_contig=make_gather(True),
                x_books=make_gather(False, True, False, True, True, True),
                x_wall=make_gather(False, False, True, True, True, True),
                x_mode=make_gather(False, False, False, False, True, True),
                x_grav=make_gather(False, False, False, True, False, True),
                x_fstore=make_gather(False, False, False, True, True, False),
                x_keep=make_gather(False, True, False, True, False, False),
                g_all=make_gather(False, False, False, True, True, True))


def setup(skin):
    import dataclasses
    p = dataclasses.replace(bench.bench_parameters(), neighbor_skin=skin)
    pos, radius = bench.read_lammps_dump(SHARED / "scenes" / "lammps_column_N5000.txt")
    sim = Simulation(State.at_rest(pos, radius, side_walls=False), p)
    sim.run(200)
    return sim


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--steps", type=int, default=100, help="steps per round (evolving mode)")
    ap.add_argument("--check", type=int, default=300)
    ap.add_argument("--skin", type=float, default=0.3)
    ap.add_argument("--frozen", action="store_true",
                    help="time each kernel called --calls times on frozen positions (the first, "
                         "misleading method)")
    ap.add_argument("--calls", type=int, default=300)
    args = ap.parse_args(argv)
    sim = setup(args.skin)
    K = build(sim.model)
    k = sim.kernels
    disks, lists, contacts, books = sim._tuples()
    nbr_start, nbr_split, nbr_entry, pi, pj = lists
    nbr_pair = np.where(nbr_entry >= 0, nbr_entry, -nbr_entry - 1)   # the prototypes' unsigned form
    n = sim.state.n
    pair_start = np.concatenate([[0], np.cumsum(nbr_start[1:] - nbr_split)]).astype(np.int64)
    dt, prm = sim.params.dt, sim.prm
    radius, mass, inv_mass, inv_inertia, ref_x, ref_y = disks[8:]
    h_r, w_r, side, hw, reach = contacts[2], contacts[5], contacts[6], contacts[7], contacts[8]
    two = lambda a, b: np.ascontiguousarray(np.stack([a, b], axis=1))  # noqa: E731  [N, 2]
    ref_pos = two(ref_x, ref_y)      # the prototypes' [N, 2] layout

    def fresh():
        c = lambda a: a.copy()  # noqa: E731
        return dict(pos=two(disks[0], disks[1]), vel=two(disks[2], disks[3]), omega=c(disks[4]),
                    force=two(disks[5], disks[6]), torque=c(disks[7]), radius=radius, mass=mass,
                    inv_mass=inv_mass, inv_inertia=inv_inertia, ref_pos=ref_pos,
                    h_n=c(contacts[0]), h_t=c(contacts[1]), w_n=c(contacts[3]),
                    w_t=c(contacts[4]), side=side, hw=hw,
                    rec=[np.zeros(pi.size) for _ in range(7)], dn=c(books[7]), dtn=c(books[8]),
                    dr=c(books[9]), ln=np.zeros(n), lt=np.zeros(n), d2=np.zeros(n),
                    ff=[np.zeros(n) for _ in range(3)], rec4=np.zeros(4 * pi.size),
                    rec6=np.zeros(6 * pi.size))

    def sync(s, names):
        """The 1-D arrays back into the [N, 2] ones, for the bit check."""
        for t, a_, b_ in zip(("pos", "vel", "force"), names[0::2], names[1::2]):
            s[t][:, 0] = s[a_]
            s[t][:, 1] = s[b_]

    def cur(s):
        c = np.ascontiguousarray
        s.update(cx=c(s["pos"][:, 0]), cy=c(s["pos"][:, 1]), cvx=c(s["vel"][:, 0]),
                 cvy=c(s["vel"][:, 1]), cfx=c(s["force"][:, 0]), cfy=c(s["force"][:, 1]))

        def a():
            k.pair_forces(s["cx"], s["cy"], s["cvx"], s["cvy"], s["omega"], radius, inv_mass, pi,
                          pj, s["h_n"], s["h_t"], h_r, *s["rec"], prm, dt)

        def b():
            r = k.gather_hot(s["cx"], s["cy"], s["cvx"], s["cvy"], s["omega"], radius, mass,
                             inv_mass, inv_inertia, nbr_start, nbr_split, nbr_entry, *s["rec"],
                             s["w_n"], s["w_t"], w_r, side, hw, reach, prm, dt, s["cfx"], s["cfy"],
                             s["torque"], s["dn"], s["dtn"], s["dr"], KICK_DRIFT, ref_x, ref_y,
                             s["d2"])
            if s.get("checking"):
                sync(s, ("cx", "cy", "cvx", "cvy", "cfx", "cfy"))
            return r
        return a, b

    def owner(s, which="gather_nbr"):
        def a():
            K["pair_owner"](s["pos"], s["vel"], s["omega"], radius, inv_mass, pair_start, pj,
                            s["h_n"], s["h_t"], *s["rec"][:4], s["ln"], s["lt"], prm, dt)

        def b():
            return K[which](s["pos"], s["vel"], s["omega"], radius, mass, inv_mass, inv_inertia,
                            nbr_start, nbr_split, nbr_pair, pair_start, *s["rec"][:4], s["ln"],
                            s["lt"], s["w_n"], s["w_t"], side, hw, prm, dt, s["force"],
                            s["torque"], s["dn"], s["dtn"], KICK_DRIFT, s["ref_pos"])
        return a, b

    def floor(s, four=False):
        def a():
            if four:
                K["pair_floor4"](s["pos"], s["vel"], s["omega"], radius, inv_mass, pair_start, pj,
                                 s["h_n"], s["h_t"], s["rec4"], s["w_n"], s["w_t"], *s["ff"],
                                 s["ln"], s["lt"], s["dn"], s["dtn"], side, prm, dt)
            else:
                K["pair_floor"](s["pos"], s["vel"], s["omega"], radius, inv_mass, pair_start, pj,
                                s["h_n"], s["h_t"], *s["rec"][:4], s["w_n"], s["w_t"], *s["ff"],
                                s["ln"], s["lt"], s["dn"], s["dtn"], side, prm, dt)

        def b():
            rec = (s["rec4"],) if four else tuple(s["rec"][:4])
            g = K["gather_floor4"] if four else K["gather_floor"]
            return g(s["pos"], s["vel"], s["omega"], radius, mass, inv_mass, inv_inertia,
                     nbr_start, nbr_split, nbr_pair, pair_start, *rec, *s["ff"], s["ln"],
                     s["lt"], s["w_n"], s["w_t"], side, hw, prm, dt, s["force"], s["torque"],
                     s["dn"], s["dtn"], KICK_DRIFT, s["ref_pos"])
        return a, b

    def flat6(s):
        def a():
            K["pair_flat6"](s["pos"], s["vel"], s["omega"], radius, inv_mass, pi, pj, s["h_n"],
                            s["h_t"], s["rec6"], prm, dt)

        def b():
            return K["gather6"](s["pos"], s["vel"], s["omega"], radius, mass, inv_mass,
                                inv_inertia, nbr_start, nbr_split, nbr_pair, pair_start,
                                s["rec6"], s["w_n"], s["w_t"], side, hw, prm, dt, s["force"],
                                s["torque"], s["dn"], s["dtn"], KICK_DRIFT, s["ref_pos"])
        return a, b

    makers = {"cur": cur, "soa": cur,   # soa: adopted, the kernels' own layout now
              "owner": owner, "contig": lambda s: owner(s, "gather_contig"),
              "floor": floor, "floor4": lambda s: floor(s, True), "flat6": flat6}
    # bit-identity against kernels/step.py
    ref = fresh()
    ref["checking"] = True
    a, b = cur(ref)
    for _ in range(args.check):
        a()
        b()
    keys = ("pos", "vel", "omega", "force", "torque", "h_n", "h_t", "w_n", "w_t", "dn", "dtn")
    for name, mk in makers.items():
        s = fresh()
        s["checking"] = True
        a, b = mk(s)
        for _ in range(args.check):
            a()
            b()
        same = all(np.array_equal(s[q], ref[q]) for q in keys)
        print(f"[check] {name:8s} {'same bits' if same else 'DIFFERS'} after {args.check} steps",
              file=sys.stderr)
    # the probe on its own state (same positions, velocities and skin)
    sys.path.insert(0, str(SHARED / "ceiling"))
    import probe as pr
    x, y, vx, vy, w = (a.copy() for a in disks[:5])
    r = radius.copy()
    cs = 2 * r.max() + args.skin
    st = pr.rebuild(x, y, r, args.skin, cs, np.zeros(n + 1, np.int64), np.zeros(0, np.int64),
                    np.zeros(0), np.zeros(0))
    pprm = np.array([dt, sim.params.kappa_loading, sim.params.kappa_unloading,
                     sim.params.kappa_tangential, sim.params.friction, 1.0, args.skin, cs])
    pf = [np.zeros(st[3].size) for _ in range(3)]
    z = [np.zeros(n) for _ in range(5)]
    x0, y0 = x.copy(), y.copy()
    runs = {name: mk(fresh()) for name, mk in makers.items()}
    runs["probe"] = (lambda: pr.pair_forces(x, y, vx, vy, w, r, st[3], st[4], st[5], st[6], *pf,
                                            pprm),
                     lambda: pr.gather_integrate(x, y, vx, vy, w, r, inv_mass, inv_inertia,
                                                 st[0], st[1], *pf, *z, x0, y0, pprm, True))
    clock = time.process_time
    T = {name: ([], []) for name in runs}
    for _ in range(args.rounds):
        for name, (a, b) in runs.items():
            ta = tb = 0.0
            if args.frozen:      # each kernel alone, again and again on the same positions
                t0 = clock()
                for _ in range(args.calls):
                    a()
                ta = (clock() - t0) / args.calls
                t0 = clock()
                for _ in range(args.calls):
                    b()
                tb = (clock() - t0) / args.calls
            else:                # the column evolves: pair kernel, gather, pair kernel, ...
                for _ in range(args.steps):
                    t0 = clock()
                    a()
                    t1 = clock()
                    b()
                    t2 = clock()
                    ta += t1 - t0
                    tb += t2 - t1
                ta /= args.steps
                tb /= args.steps
            T[name][0].append(ta * 1e6)
            T[name][1].append(tb * 1e6)
    how = "frozen positions, median" if args.frozen else "evolving, min"
    pick = np.median if args.frozen else np.min
    print(f"N = {n}, pairs {pi.size}, skin {args.skin} d; CPU us per step ({how} of "
          f"{args.rounds} rounds; each call from Python includes ~10 us of argument unboxing)")
    for name, (ta, tb) in T.items():
        print(f"  {name:8s} pair {pick(ta):6.1f}  gather {pick(tb):6.1f}  sum {pick(ta) + pick(tb):6.1f}")


if __name__ == "__main__":
    main()
