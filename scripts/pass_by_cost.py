#!/usr/bin/env python3
"""The pair kernel alone on one state, the two-law model against the rolling one (issue 14,
session 13): what the rolling kernel pays on the pairs where its rolling code never runs.

The state: the bench's 2000-disk column after 5200 collapse steps with mu_r = 0. Both models
get a copy of it (the rolling one with mu_r = 1e-6). With --shrink 0.9 every radius is scaled
by 0.9 and the pair history zeroed, so that every pair is open and passed by (no contact and
no rolling code runs: what is left is the loop); with --shrink 1 the state as it is. Each
round calls each kernel --calls times in turn; the least time per call over the rounds is
reported (a shared machine's slow spells only add time). One thread.

    python scripts/pass_by_cost.py --shrink 0.9
    python scripts/pass_by_cost.py --shrink 1

Session 13: before the record and the per-owner losses were interleaved, open pairs only
20.5 us (two laws) against 26.1 us (rolling), 1.27x, the real state 23.5 against 29.7 us;
after it 20.7 against 17.9 us, and 21.1 against 24.2 us (docs/performance.md, session 13).
"""
from __future__ import annotations

import argparse
import dataclasses
import time

import numba
import numpy as np

from granucol.checks import bench
from granucol.core.simulation import Simulation


def kernel_arguments(sim: Simulation, shrink: float) -> tuple:
    """pair_forces' arguments on copies of sim's arrays (radii scaled, history zeroed if
    shrink < 1)."""
    disks, lists, contacts, books = sim._tuples()
    x, y, vx, vy, omega = (a.copy() for a in disks[:5])
    radius = disks[8] * shrink
    hist = [np.zeros_like(a) if shrink < 1 else a.copy() for a in contacts[:3]]
    rec, own = (a.copy() for a in books[:2])
    return (x, y, vx, vy, omega, radius, disks[10], lists[5], lists[4], *hist, rec, own,
            sim.prm, 0.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shrink", type=float, default=0.9, help="radius factor (< 1: all open)")
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--calls", type=int, default=50)
    args = ap.parse_args(argv)
    numba.set_num_threads(1)
    base = bench.bench_parameters()
    sim0 = Simulation(bench.scene_state(2000), base)
    sim0.run(5200)
    snap = sim0.snapshot()
    runs = {}
    for mu_r in (0.0, 1e-6):
        sim = Simulation(snap.copy(), dataclasses.replace(base, rolling_friction=mu_r,
                                                          wall_rolling_friction=mu_r))
        sim.run(1)
        runs[mu_r] = (sim.kernels.pair_forces, kernel_arguments(sim, args.shrink))
    least = {mu_r: np.inf for mu_r in runs}
    for fn, a in runs.values():
        fn(*a)
    for _ in range(args.rounds):
        for mu_r, (fn, a) in runs.items():
            t0 = time.perf_counter()
            for _ in range(args.calls):
                fn(*a)
            least[mu_r] = min(least[mu_r], (time.perf_counter() - t0) / args.calls)
    n_pairs = runs[0.0][1][8].size
    for mu_r, t in least.items():
        print(f"mu_r {mu_r:g}: {1e6 * t:.2f} us per call, {1e9 * t / n_pairs:.2f} ns per pair "
              f"({n_pairs} pairs, radii x {args.shrink:g})")
    print(f"rolling / two-law: {least[1e-6] / least[0.0]:.3f}")


if __name__ == "__main__":
    main()
