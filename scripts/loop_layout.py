#!/usr/bin/env python3
"""What the data layout costs the pair loop: one loop body (Walton-Braun + Cundall-Strack on
every candidate pair of the shared 5000-disk scene, skin 0.3 d), written eight ways.

Session 4's instrument, kept as it was run: it times each variant on frozen positions (which
flatters every variant, docs/performance.md session 5) and calls granucol's pair kernel with
the signature of 55a286f-be30583 (before the rolling slot and the 1-D arrays), so its
"granucol" row fails on the current kernels; scripts/step_prototype.py is its successor.

Each variant computes the same forces; only where the per-pair record and history live and
how the laws are called differ. Timings are CPU time per call on one thread (a busy machine
disturbs them less than wall time), medians of --rounds rounds of --calls calls, in one
process, variants alternated inside each round.

    NUMBA_NUM_THREADS=1 python scripts/loop_layout.py --rounds 5

Variants:
  probe          the probe's pair kernel (x, y arrays; three output arrays fx, fy, Ft)
  granucol       granucol.kernels.step's pair_forces (pos[N,2]; six record arrays and two
                 history rows as arguments; laws inlined, scalars in and out)
  arrays         the same loop written here (the reference for the rows below)
  soa            arrays, with x, y, vx, vy as separate arrays instead of pos[N,2], vel[N,2]
  block2d        arrays, record as one [P, 6] block and history as one [P, 2] block
  tuple          arrays, record and history handed in as tuples of 1-D arrays
  array_inline   arrays, each law an inlined function that reads and writes the history
                 array itself (an array argument to an inlined function)
  flag_branch    arrays, history loads and stores under `if HAS_HISTORY:` (a closed-over
                 flag) and a ternary `h[p] if HAS_HISTORY else 0.0`
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit, prange

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("GRANUCOL_SHARED", ROOT.parent / "shared"))


@njit(inline="always")
def _wb(delta, dm, kl, ku, drop, hy):
    loss = 0.0
    if delta > dm:
        loss = hy * (delta * delta - dm * dm)
        dm = delta
    fl = kl * delta
    fu = ku * (delta - dm * drop)
    f = fl if fl < fu else fu
    return (f if f > 0.0 else 0.0), dm, loss


@njit(inline="always")
def _cs(xi_old, slip, fn, kt, ikt, mu):
    xi = xi_old + slip
    f = kt * xi
    fm = mu * fn
    loss = 0.0
    if abs(f) > fm:
        f = fm if f > 0.0 else -fm
        xn = f * ikt
        loss = 0.5 * kt * (xi_old + xn) * (xi - xn)
        xi = xn
    return f, xi, loss


@njit(inline="always")
def _wb_arr(delta, h, p, kl, ku, drop, hy):
    dm = h[p]
    loss = 0.0
    if delta > dm:
        loss = hy * (delta * delta - dm * dm)
        dm = delta
        h[p] = dm
    fl = kl * delta
    fu = ku * (delta - dm * drop)
    f = fl if fl < fu else fu
    return (f if f > 0.0 else 0.0), loss


@njit(inline="always")
def _cs_arr(h, p, slip, fn, kt, ikt, mu):
    xi_old = h[p]
    xi = xi_old + slip
    f = kt * xi
    fm = mu * fn
    loss = 0.0
    if abs(f) > fm:
        f = fm if f > 0.0 else -fm
        xn = f * ikt
        loss = 0.5 * kt * (xi_old + xn) * (xi - xn)
        xi = xn
    h[p] = xi
    return f, loss



@njit(parallel=True)
def k_arrays(pos, vel, om, rad, pi, pj, hd, hx, f0, f1, f2, f3, f4, f5, c, dts):
    kl, ku, drop, hy, kt, ikt, mu = c
    for p in prange(pi.size):
        i = pi[p]
        j = pj[p]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        rs = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        if d2 >= rs * rs:
            e = 0.0
            if hd[p] != 0.0 or hx[p] != 0.0:
                e = 0.5 * kt * hx[p] * hx[p]
                hd[p] = 0.0
                hx[p] = 0.0
            f0[p] = 0.0; f1[p] = 0.0; f2[p] = 0.0; f3[p] = 0.0; f4[p] = 0.0; f5[p] = e  # noqa: E702
            continue
        d = np.sqrt(d2)
        inv = 1.0 / d
        nx = dx * inv
        ny = dy * inv
        delta = rs - d
        li = rad[i] - 0.5 * delta
        lj = rad[j] - 0.5 * delta
        vt = (vel[j, 0] - vel[i, 0]) * (-ny) + (vel[j, 1] - vel[i, 1]) * nx - (om[i] * li + om[j] * lj)
        fn, dm, ln = _wb(delta, hd[p], kl, ku, drop, hy)
        ft, xi, lt = _cs(hx[p], vt * dts, fn, kt, ikt, mu)
        hd[p] = dm
        hx[p] = xi
        f0[p] = -fn * nx - ft * ny; f1[p] = -fn * ny + ft * nx; f2[p] = li * ft  # noqa: E702
        f3[p] = lj * ft; f4[p] = ln; f5[p] = lt  # noqa: E702


@njit(parallel=True)
def k_soa(x, y, vx, vy, om, rad, pi, pj, hd, hx, f0, f1, f2, f3, f4, f5, c, dts):
    kl, ku, drop, hy, kt, ikt, mu = c
    for p in prange(pi.size):
        i = pi[p]
        j = pj[p]
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        rs = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        if d2 >= rs * rs:
            e = 0.0
            if hd[p] != 0.0 or hx[p] != 0.0:
                e = 0.5 * kt * hx[p] * hx[p]
                hd[p] = 0.0
                hx[p] = 0.0
            f0[p] = 0.0; f1[p] = 0.0; f2[p] = 0.0; f3[p] = 0.0; f4[p] = 0.0; f5[p] = e  # noqa: E702
            continue
        d = np.sqrt(d2)
        inv = 1.0 / d
        nx = dx * inv
        ny = dy * inv
        delta = rs - d
        li = rad[i] - 0.5 * delta
        lj = rad[j] - 0.5 * delta
        vt = (vx[j] - vx[i]) * (-ny) + (vy[j] - vy[i]) * nx - (om[i] * li + om[j] * lj)
        fn, dm, ln = _wb(delta, hd[p], kl, ku, drop, hy)
        ft, xi, lt = _cs(hx[p], vt * dts, fn, kt, ikt, mu)
        hd[p] = dm
        hx[p] = xi
        f0[p] = -fn * nx - ft * ny; f1[p] = -fn * ny + ft * nx; f2[p] = li * ft  # noqa: E702
        f3[p] = lj * ft; f4[p] = ln; f5[p] = lt  # noqa: E702


@njit(parallel=True)
def k_block2d(pos, vel, om, rad, pi, pj, hist, rec, c, dts):
    kl, ku, drop, hy, kt, ikt, mu = c
    for p in prange(pi.size):
        i = pi[p]
        j = pj[p]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        rs = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        if d2 >= rs * rs:
            e = 0.0
            if hist[p, 0] != 0.0 or hist[p, 1] != 0.0:
                e = 0.5 * kt * hist[p, 1] * hist[p, 1]
                hist[p, 0] = 0.0
                hist[p, 1] = 0.0
            for c_ in range(5):
                rec[p, c_] = 0.0
            rec[p, 5] = e
            continue
        d = np.sqrt(d2)
        inv = 1.0 / d
        nx = dx * inv
        ny = dy * inv
        delta = rs - d
        li = rad[i] - 0.5 * delta
        lj = rad[j] - 0.5 * delta
        vt = (vel[j, 0] - vel[i, 0]) * (-ny) + (vel[j, 1] - vel[i, 1]) * nx - (om[i] * li + om[j] * lj)
        fn, dm, ln = _wb(delta, hist[p, 0], kl, ku, drop, hy)
        ft, xi, lt = _cs(hist[p, 1], vt * dts, fn, kt, ikt, mu)
        hist[p, 0] = dm
        hist[p, 1] = xi
        rec[p, 0] = -fn * nx - ft * ny; rec[p, 1] = -fn * ny + ft * nx; rec[p, 2] = li * ft  # noqa: E702
        rec[p, 3] = lj * ft; rec[p, 4] = ln; rec[p, 5] = lt  # noqa: E702


@njit(parallel=True)
def k_tuple(pos, vel, om, rad, pi, pj, hist, rec, c, dts):
    kl, ku, drop, hy, kt, ikt, mu = c
    for p in prange(pi.size):
        i = pi[p]
        j = pj[p]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        rs = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        if d2 >= rs * rs:
            e = 0.0
            if hist[0][p] != 0.0 or hist[1][p] != 0.0:
                e = 0.5 * kt * hist[1][p] * hist[1][p]
                hist[0][p] = 0.0
                hist[1][p] = 0.0
            rec[0][p] = 0.0; rec[1][p] = 0.0; rec[2][p] = 0.0; rec[3][p] = 0.0  # noqa: E702
            rec[4][p] = 0.0; rec[5][p] = e  # noqa: E702
            continue
        d = np.sqrt(d2)
        inv = 1.0 / d
        nx = dx * inv
        ny = dy * inv
        delta = rs - d
        li = rad[i] - 0.5 * delta
        lj = rad[j] - 0.5 * delta
        vt = (vel[j, 0] - vel[i, 0]) * (-ny) + (vel[j, 1] - vel[i, 1]) * nx - (om[i] * li + om[j] * lj)
        fn, dm, ln = _wb(delta, hist[0][p], kl, ku, drop, hy)
        ft, xi, lt = _cs(hist[1][p], vt * dts, fn, kt, ikt, mu)
        hist[0][p] = dm
        hist[1][p] = xi
        rec[0][p] = -fn * nx - ft * ny; rec[1][p] = -fn * ny + ft * nx; rec[2][p] = li * ft  # noqa: E702
        rec[3][p] = lj * ft; rec[4][p] = ln; rec[5][p] = lt  # noqa: E702


@njit(parallel=True)
def k_array_inline(pos, vel, om, rad, pi, pj, hd, hx, f0, f1, f2, f3, f4, f5, c, dts):
    kl, ku, drop, hy, kt, ikt, mu = c
    for p in prange(pi.size):
        i = pi[p]
        j = pj[p]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        rs = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        if d2 >= rs * rs:
            e = 0.0
            if hd[p] != 0.0 or hx[p] != 0.0:
                e = 0.5 * kt * hx[p] * hx[p]
                hd[p] = 0.0
                hx[p] = 0.0
            f0[p] = 0.0; f1[p] = 0.0; f2[p] = 0.0; f3[p] = 0.0; f4[p] = 0.0; f5[p] = e  # noqa: E702
            continue
        d = np.sqrt(d2)
        inv = 1.0 / d
        nx = dx * inv
        ny = dy * inv
        delta = rs - d
        li = rad[i] - 0.5 * delta
        lj = rad[j] - 0.5 * delta
        vt = (vel[j, 0] - vel[i, 0]) * (-ny) + (vel[j, 1] - vel[i, 1]) * nx - (om[i] * li + om[j] * lj)
        fn, ln = _wb_arr(delta, hd, p, kl, ku, drop, hy)
        ft, lt = _cs_arr(hx, p, vt * dts, fn, kt, ikt, mu)
        f0[p] = -fn * nx - ft * ny; f1[p] = -fn * ny + ft * nx; f2[p] = li * ft  # noqa: E702
        f3[p] = lj * ft; f4[p] = ln; f5[p] = lt  # noqa: E702


def make_flag_branch(HAS_HISTORY=True):
    @njit(parallel=True)
    def k(pos, vel, om, rad, pi, pj, hd, hx, f0, f1, f2, f3, f4, f5, c, dts):
        kl, ku, drop, hy, kt, ikt, mu = c
        for p in prange(pi.size):
            i = pi[p]
            j = pj[p]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            rs = rad[i] + rad[j]
            d2 = dx * dx + dy * dy
            h0 = hd[p] if HAS_HISTORY else 0.0
            h1 = hx[p] if HAS_HISTORY else 0.0
            if d2 >= rs * rs:
                e = 0.0
                if h0 != 0.0 or h1 != 0.0:
                    e = 0.5 * kt * h1 * h1
                    if HAS_HISTORY:
                        hd[p] = 0.0
                        hx[p] = 0.0
                f0[p] = 0.0; f1[p] = 0.0; f2[p] = 0.0; f3[p] = 0.0; f4[p] = 0.0; f5[p] = e  # noqa: E702
                continue
            d = np.sqrt(d2)
            inv = 1.0 / d
            nx = dx * inv
            ny = dy * inv
            delta = rs - d
            li = rad[i] - 0.5 * delta
            lj = rad[j] - 0.5 * delta
            vt = (vel[j, 0] - vel[i, 0]) * (-ny) + (vel[j, 1] - vel[i, 1]) * nx - (om[i] * li + om[j] * lj)
            fn, dm, ln = _wb(delta, h0, kl, ku, drop, hy)
            ft, xi, lt = _cs(h1, vt * dts, fn, kt, ikt, mu)
            if HAS_HISTORY:
                hd[p] = dm
                hx[p] = xi
            f0[p] = -fn * nx - ft * ny; f1[p] = -fn * ny + ft * nx; f2[p] = li * ft  # noqa: E702
            f3[p] = lj * ft; f4[p] = ln; f5[p] = lt  # noqa: E702
    return k


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--calls", type=int, default=300)
    ap.add_argument("--scene", default=str(SHARED / "scenes" / "lammps_column_N5000.txt"))
    args = ap.parse_args(argv)
    sys.path.insert(0, str(SHARED / "ceiling"))
    import probe
    from granucol.checks import bench
    from granucol.kernels.model import ContactModel
    from granucol.kernels.step import kernels
    from granucol.core.simulation import Simulation, State

    pos, rad = bench.read_lammps_dump(args.scene)
    p = bench.bench_parameters()
    sim = Simulation(State.at_rest(pos, rad, side_walls=False), p)
    sim.run(200)                       # some history, some motion
    d = sim.slots
    pos, vel = np.ascontiguousarray(d["pos"].T), np.ascontiguousarray(d["vel"].T)   # [N, 2]
    om, rad, inv_mass = d["omega"], d["radius"], sim.inv_mass
    pi, pj = sim._lists[3:]
    n_pairs = pi.size
    kl, ku, kt, mu = p.kappa_loading, p.kappa_unloading, p.kappa_tangential, p.friction
    c = (kl, ku, 1 - kl / ku, 0.5 * kl * (1 - kl / ku), kt, 1 / kt, mu)
    dts = p.dt
    z = lambda: np.zeros(n_pairs)  # noqa: E731
    h2 = [sim._hist[0].copy(), sim._hist[1].copy()]
    rec = [z() for _ in range(6)]
    x, y = pos[:, 0].copy(), pos[:, 1].copy()
    vx, vy = vel[:, 0].copy(), vel[:, 1].copy()
    hist2d = np.ascontiguousarray(np.column_stack(h2))
    rec2d = np.zeros((n_pairs, 6))
    flag = make_flag_branch(True)
    k = kernels(ContactModel())
    pf = [z() for _ in range(3)]
    prm_probe = np.array([p.dt, kl, ku, kt, mu, 1.0, p.neighbor_skin, 1.0])
    xi_p, dm_p = h2[1].copy(), h2[0].copy()
    variants = {
        "probe": lambda: probe.pair_forces(x, y, vx, vy, om, rad, pi, pj, xi_p, dm_p, *pf, prm_probe),
        "granucol": lambda: k.pair_forces(pos, vel, om, rad, inv_mass, pi, pj, *h2, *rec, sim.prm, dts),
        "arrays": lambda: k_arrays(pos, vel, om, rad, pi, pj, *h2, *rec, c, dts),
        "soa": lambda: k_soa(x, y, vx, vy, om, rad, pi, pj, *h2, *rec, c, dts),
        "block2d": lambda: k_block2d(pos, vel, om, rad, pi, pj, hist2d, rec2d, c, dts),
        "tuple": lambda: k_tuple(pos, vel, om, rad, pi, pj, tuple(h2), tuple(rec), c, dts),
        "array_inline": lambda: k_array_inline(pos, vel, om, rad, pi, pj, *h2, *rec, c, dts),
        "flag_branch": lambda: flag(pos, vel, om, rad, pi, pj, *h2, *rec, c, dts),
    }
    for fn in variants.values():
        fn()                                 # compile
    times = {name: [] for name in variants}
    for _ in range(args.rounds):
        for name, fn in variants.items():
            t0 = time.process_time()
            for _ in range(args.calls):
                fn()
            times[name].append((time.process_time() - t0) / args.calls)
    ref = np.median(times["arrays"])
    print(f"{n_pairs} candidate pairs; CPU time per call, median of {args.rounds} x {args.calls}")
    print(f"{'variant':14s} {'us/call':>8s} {'ns/pair':>8s} {'/arrays':>8s}")
    for name, ts in times.items():
        m = np.median(ts)
        print(f"{name:14s} {m * 1e6:8.1f} {m * 1e9 / n_pairs:8.2f} {m / ref:8.2f}")


if __name__ == "__main__":
    main()
