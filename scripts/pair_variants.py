#!/usr/bin/env python3
"""What granucol's pair kernel pays for that the probe's does not, measured while the column
evolves (issue 13, session 5).

Every variant is granucol's flat pair loop (kernels/step.py, walton_braun + cundall_strack,
no rolling) with one thing changed; each steps its own copy of the same state (the shared
5000-disk scene after 200 steps, skin 0.3 d): its pair kernel, then granucol's own gather with
the kicks. Variants that change only the books keep the dynamics bit for bit; the others
change them at round-off. Per-kernel CPU time per step, one thread, the minimum over rounds
(the work is the same in every round, so the minimum is the least disturbed).

    NUMBA_NUM_THREADS=1 python scripts/pair_variants.py --rounds 15 --steps 100

Why timed while evolving: the same kernel called again and again on frozen positions runs
up to 1.6x faster (the branch predictor learns the sequence of in-contact, loading and sliding
branches when it repeats exactly); in a run it never repeats. scripts/step_prototype.py's
first timings were taken that way and misled (docs/performance.md, session 5).

Variants:
  granucol     the flat pair loop as in kernels/step.py (6 output arrays)
  no_losses    no loss outputs or loss arithmetic (books only: same dynamics)
  no_open_read an open pair's history zeroed without reading it first (books only)
  open_uncond  an open pair's opening loss computed from its spring whether or not it just
               opened (0.5 kT 0 0 = +0.0 for one that stays open): the same bits, no branch
  probe_laws   the laws written as the probe writes them (copysign cap, spring from -F/kT)
  one_torque   one torque slot F_t instead of the two lever-arm torques (gather: r_i F_t)
  probe        the probe's own pair kernel and fused gather on its own state, same skin
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit, prange

import granucol  # noqa: F401
from granucol.checks import bench
from granucol.core.simulation import Simulation, State
from granucol.kernels.model import MU, ContactModel
from granucol.kernels.step import KICK_DRIFT

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("GRANUCOL_SHARED", ROOT.parent / "shared"))


def build(model, losses=True, open_read=True, probe_laws=False, one_torque=False,
          open_unconditional=False):
    nlaw, tlaw = model.laws[:2]
    PN, PT = model.offsets()[:2]
    normal_load, normal_force, _ = nlaw.make(PN)
    tangential_load, tangential_force, tangential_stored = tlaw.make(PT)

    @njit(parallel=True)
    def pair(pos_x, pos_y, vel_x, vel_y, omega, radius, pair_i, pair_j, h_n, h_t, r_fx, r_fy, r_ti, r_tj, r_ln,
             r_lt, prm, dt_slip):
        mu = prm[MU]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        for p in prange(pair_i.size):
            i = pair_i[p]
            j = pair_j[p]
            dx = pos_x[j] - pos_x[i]
            dy = pos_y[j] - pos_y[i]
            rsum = radius[i] + radius[j]
            d2 = dx * dx + dy * dy
            if d2 >= rsum * rsum:
                lt = 0.0
                if open_unconditional:      # stored(0) is +0.0: the same bits as the test
                    lt = tangential_stored(ct, h_t[p])
                    h_n[p] = 0.0
                    h_t[p] = 0.0
                elif open_read:
                    if h_n[p] != 0.0 or h_t[p] != 0.0:
                        lt = tangential_stored(ct, h_t[p])
                        h_n[p] = 0.0
                        h_t[p] = 0.0
                else:
                    h_n[p] = 0.0
                    h_t[p] = 0.0
                r_fx[p] = 0.0
                r_fy[p] = 0.0
                r_ti[p] = 0.0
                if not one_torque:
                    r_tj[p] = 0.0
                if losses:
                    r_ln[p] = 0.0
                    r_lt[p] = lt
                continue
            dist = np.sqrt(d2)
            inv = 1.0 / dist
            nx = dx * inv
            ny = dy * inv
            delta = rsum - dist
            dvx = vel_x[j] - vel_x[i]
            dvy = vel_y[j] - vel_y[i]
            if one_torque:
                spin = omega[i] * radius[i] + omega[j] * radius[j]
            else:
                li = radius[i] - 0.5 * delta
                lj = radius[j] - 0.5 * delta
                spin = omega[i] * li + omega[j] * lj
            v_t = dvx * (-ny) + dvy * nx - spin
            if probe_laws:
                dm = h_n[p]
                if delta >= dm:
                    fn = cn[0] * delta
                    h_n[p] = delta
                else:
                    fn = cn[1] * delta - (cn[1] - cn[0]) * dm
                    if fn < 0.0:
                        fn = 0.0
                s = h_t[p] + v_t * dt_slip
                ft = ct[0] * s
                fmax = mu * fn
                if abs(ft) > fmax:
                    ft = math.copysign(fmax, ft)
                    s = ft / ct[0]
                h_t[p] = s
                ln = 0.0
                lt = 0.0
            else:
                fn, ln, hn = normal_force(delta, 0.0, 0.0, dt_slip, cn, h_n[p])
                ft, lt, ht = tangential_force(v_t * dt_slip, v_t, abs(fn), mu, 0.0, dt_slip, ct,
                                              h_t[p])
                h_n[p] = hn
                h_t[p] = ht
            r_fx[p] = -fn * nx - ft * ny
            r_fy[p] = -fn * ny + ft * nx
            if one_torque:
                r_ti[p] = ft
            else:
                r_ti[p] = li * ft
                r_tj[p] = lj * ft
            if losses:
                r_ln[p] = ln
                r_lt[p] = lt
    return pair


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--skin", type=float, default=0.3)
    ap.add_argument("--n", type=int, default=0,
                    help="the scene tiled side by side to about this many disks (bench.scene)")
    ap.add_argument("--probe-order", choices=("granucol", "own"), default="granucol",
                    help="the probe's disks in granucol's slot order, or in its own (one "
                         "lexsort by cell row, as probe.py)")
    args = ap.parse_args(argv)
    import dataclasses
    p = dataclasses.replace(bench.bench_parameters(), neighbor_skin=args.skin)
    pos0, rad0 = bench.scene(args.n, SHARED / "scenes" / "lammps_column_N5000.txt")
    sim = Simulation(State.at_rest(pos0, rad0, side_walls=False), p)
    sim.run(200)
    k = sim.kernels
    disks, lists, contacts, books = sim._tuples()
    nbr_start, nbr_split, nbr_pair, pi, pj = lists
    n, dt, prm = sim.state.n, p.dt, sim.prm
    model = sim.model
    variants = {"granucol": build(model), "no_losses": build(model, losses=False),
                "no_open_read": build(model, open_read=False),
                "open_uncond": build(model, open_unconditional=True),
                "probe_laws": build(model, probe_laws=True),
                "one_torque": build(model, one_torque=True)}

    def fresh():
        c = lambda a: a.copy()  # noqa: E731
        h_n, h_t, h_r, w_n, w_t, w_r, side, hw, _ = contacts
        return dict(disks=[c(a) for a in disks[:8]], h_n=c(h_n), h_t=c(h_t), w_n=c(w_n),
                    w_t=c(w_t), rec=[np.zeros(pi.size) for _ in range(7)], dn=c(books[7]),
                    dtn=c(books[8]), dr=c(books[9]), d2=np.zeros(n))
    radius, mass, inv_mass, inv_inertia, ref_x, ref_y = disks[8:]
    h_r, w_r, side, hw, reach = contacts[2], contacts[5], contacts[6], contacts[7], contacts[8]

    def stepper(fn, s, one_torque):
        rec = s["rec"]
        rtj = rec[2] if one_torque else rec[3]      # one torque slot: F_t on both sides

        def a():
            x, y, vx, vy, omega = s["disks"][:5]
            fn(x, y, vx, vy, omega, radius, pi, pj, s["h_n"], s["h_t"], *rec[:6], prm, dt)
            if one_torque:     # the gather then sums r_i F_t (here: scaled in place, untimed)
                pass

        def b():
            x, y, vx, vy, omega, fx, fy, torque = s["disks"]
            k.gather_hot(x, y, vx, vy, omega, radius, mass, inv_mass, inv_inertia, nbr_start,
                         nbr_split, nbr_pair, rec[0], rec[1], rec[2], rtj, rec[4], rec[5],
                         rec[6], s["w_n"], s["w_t"], w_r, side, hw, reach, prm, dt, fx, fy, torque,
                         s["dn"], s["dtn"], s["dr"], KICK_DRIFT, ref_x, ref_y, s["d2"])
        return a, b

    runs = {name: stepper(fn, fresh(), name == "one_torque") for name, fn in variants.items()}
    # the probe on its own state (same positions and velocities, same skin)
    sys.path.insert(0, str(SHARED / "ceiling"))
    import probe as pr
    x, y, vx, vy, w = (a.copy() for a in disks[:5])
    r = radius.copy()
    cs = 2 * r.max() + args.skin
    p_inv_mass, p_inv_inertia = inv_mass, inv_inertia
    if args.probe_order == "own":
        order = np.lexsort((np.floor((x - x.min()) / cs), np.floor((y - y.min()) / cs)))
        x, y, vx, vy, w, r = (a[order].copy() for a in (x, y, vx, vy, w, r))
        p_inv_mass, p_inv_inertia = inv_mass[order].copy(), inv_inertia[order].copy()
    st = pr.rebuild(x, y, r, args.skin, cs, np.zeros(n + 1, np.int64), np.zeros(0, np.int64),
                    np.zeros(0), np.zeros(0))
    pprm = np.array([dt, p.kappa_loading, p.kappa_unloading, p.kappa_tangential, p.friction,
                     1.0, args.skin, cs])
    pf = [np.zeros(st[3].size) for _ in range(3)]
    z = [np.zeros(n) for _ in range(5)]
    x0, y0 = x.copy(), y.copy()
    runs["probe"] = (lambda: pr.pair_forces(x, y, vx, vy, w, r, st[3], st[4], st[5], st[6], *pf, pprm),
                     lambda: pr.gather_integrate(x, y, vx, vy, w, r, p_inv_mass, p_inv_inertia, st[0],
                                                 st[1], *pf, *z, x0, y0, pprm, True))
    for a, b in runs.values():          # compile, and 50 steps of each
        for _ in range(50):
            a()
            b()
    T = {name: ([], []) for name in runs}
    clock = time.process_time
    for _ in range(args.rounds):
        for name, (a, b) in runs.items():
            ta = tb = 0.0
            for _ in range(args.steps):
                t0 = clock()
                a()
                t1 = clock()
                b()
                t2 = clock()
                ta += t1 - t0
                tb += t2 - t1
            T[name][0].append(ta / args.steps * 1e6)
            T[name][1].append(tb / args.steps * 1e6)
    print(f"N = {n}, skin {args.skin} d, {pi.size} pairs; CPU us per step, min of {args.rounds} "
          f"rounds of {args.steps} steps (each kernel call from Python: includes ~10 us of "
          f"argument unboxing)")
    ref = min(T["granucol"][0])
    for name, (ta, tb) in T.items():
        print(f"  {name:14s} pair {min(ta):6.1f} ({min(ta) / ref:4.2f})   gather {min(tb):6.1f}")


if __name__ == "__main__":
    main()
