#!/usr/bin/env python3
"""What each part of granucol's gather costs: the gather kernel of kernels/step.py, compiled
again here with one part changed at a time (its source text edited), each variant stepping
its own copy of the same state (granucol's pair kernel, then the variant gather with the
kicks) on the shared 5000-disk scene after 200 steps, one thread, CPU time per step, the
minimum over rounds (the same work in every round).

    NUMBA_NUM_THREADS=1 python scripts/gather_parts.py --rounds 12 --steps 100

Timed while the column evolves: the same kernel called again and again on frozen positions
runs much faster than in a run (the branch predictor learns the exact sequence), see
scripts/pair_variants.py. Variants marked (books) change only the energy books, (same)
nothing a collapse without side walls computes, the others the dynamics (wrong physics on
purpose: they measure, the column still evolves). It reads kernels/step.py's source, so it
breaks (with an AssertionError naming the line it looked for) when the gather is rewritten;
update the edits below with it.
"""
import argparse
import os
import time
from pathlib import Path

import numpy as np
from numba import njit, prange

from granucol.checks import bench
from granucol.core.simulation import Simulation, State
from granucol.kernels.model import DT, GRAVITY, H_CLOSE, H_OPEN, MU_WALL
from granucol.kernels.step import FLOOR, LEFT, RIGHT, FORCES_ONLY, KICK_DRIFT
import granucol.kernels.step as stp

SRC = open(stp.__file__).read()


def _piece(start, end):
    return SRC[SRC.index(start):SRC.index(end)]


CONTACT = _piece('    @jit(inline="always")\n    def contact(', '    @jit(cache=True, parallel=True)\n    def pair_forces(')
GATHER = _piece('    @jit(inline="always")\n    def wall_geometry(', '    @jit(cache=True, parallel=True)\n    def kick_drift(')

VARIANTS = {       # name -> edits (old text, new text) of the gather's source
    "current": [],
    "no loss reads (books)": [("                    en += r_ln[p]\n                    et += r_lt[p]\n", "")],
    "no books RMW (books)": [("            diss_n[i] += en\n            diss_t[i] += et\n", "")],
    "no books at all (books)": [("                    en += r_ln[p]\n                    et += r_lt[p]\n", ""),
                                ("            diss_n[i] += en\n            diss_t[i] += et\n", "")],
    "floor without the wall loop (same)": [
        ("            for w in range(n_walls):\n                wnx, wny, delta = wall_geometry(w, x, y, r, half_width)",
         "            for w in range(1):\n                wnx, wny, delta = 0.0, -1.0, r - y")],
    "mode fixed at compile time (same)": [("            if mode != FORCES_ONLY:", "            if True:"),
                                          ("                if mode == KICK_DRIFT:", "                if True:")],
    "floor-history stores as the probe (books)": [
        ("                    if w_n[row] != 0.0 or w_t[row] != 0.0 or (ROLL and w_r[row] != 0.0):",
         "                    w_n[row] = 0.0\n                    w_t[row] = 0.0\n                    if False:")],
    "gravity after the mass, as the probe": [("            fy = -mass[i] * g\n", "            fy = 0.0\n"),
                                             ("                ay = fy * inv_mass[i]\n", "                ay = fy * inv_mass[i] - g\n")],
    "one torque slot for both sides": [("                    tq += r_tj[p]\n", "                    tq += r_ti[p]\n")],
    "hot path: no wall loop, mode fixed (same)": [
        ("            for w in range(n_walls):\n                wnx, wny, delta = wall_geometry(w, x, y, r, half_width)",
         "            for w in range(1):\n                wnx, wny, delta = 0.0, -1.0, r - y"),
        ("            if mode != FORCES_ONLY:", "            if True:"),
        ("                if mode == KICK_DRIFT:", "                if True:")],
    "hot path + opening loss unconditional (same)": [
        ("            for w in range(n_walls):\n                wnx, wny, delta = wall_geometry(w, x, y, r, half_width)",
         "            for w in range(1):\n                wnx, wny, delta = 0.0, -1.0, r - y"),
        ("            if mode != FORCES_ONLY:", "            if True:"),
        ("                if mode == KICK_DRIFT:", "                if True:"),
        ("                    if w_n[row] != 0.0 or w_t[row] != 0.0 or (ROLL and w_r[row] != 0.0):\n                        et += tangential_stored(ct, w_t[row])    # it just opened",
         "                    et += tangential_stored(ct, w_t[row])\n                    if True:")],
    "all of the above at once": "ALL",
    "no kicks (positions frozen)": [("            if mode != FORCES_ONLY:", "            if False:")],
}


def _indent(text):
    """The edits are written at the gather's indentation before make_gather wrapped it."""
    return "\n".join(("    " + line) if line else line for line in text.split("\n"))


def build(model, edits):
    """The variant of the gather the collapse's steps run (make_gather(True): no side walls,
    mode KICK_DRIFT), with the edits made (the hot path's own specialisations do what two of
    the variants below do by hand, so those two measure nothing more on it)."""
    nlaw, tlaw, rlaw = model.laws
    PN, PT, PR = model.offsets()
    g = GATHER
    for old, new in edits:
        old, new = _indent(old), _indent(new)
        assert old in g, old[:60]
        g = g.replace(old, new)
    code = "def mk():\n" + (CONTACT + g).replace("@jit(", "@njit(").replace("cache=True, ", "") + "    return gather_hot\n"
    ns = dict(jit=lambda **o: (lambda f: njit(**{k: v for k, v in o.items() if k != "cache"})(f)),
              njit=njit, prange=prange, np=np, DT=DT, GRAVITY=GRAVITY, H_CLOSE=H_CLOSE, H_OPEN=H_OPEN,
              MU_WALL=MU_WALL, FLOOR=FLOOR, LEFT=LEFT, RIGHT=RIGHT, FORCES_ONLY=FORCES_ONLY,
              KICK_DRIFT=KICK_DRIFT, ROLL=bool(rlaw.ACTIVE))
    for prefix, law, P in (("normal", nlaw, PN), ("tangential", tlaw, PT), ("rolling", rlaw, PR)):
        load, f, stored = law.make(P)
        ns.update({f"{prefix}_load": load, f"{prefix}_stored": stored})
        ns["normal_force" if prefix == "normal" else "tangential_force" if prefix == "tangential" else "rolling_torque"] = f
    exec(code, ns)
    return ns["mk"]()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--n", type=int, default=0,
                    help="the scene tiled side by side to about this many disks (bench.scene)")
    args = ap.parse_args()
    shared = Path(os.environ.get("GRANUCOL_SHARED", Path(__file__).resolve().parents[2] / "shared"))
    pos, radius = bench.scene(args.n, shared / "scenes" / "lammps_column_N5000.txt")
    sim = Simulation(State.at_rest(pos, radius, side_walls=False), bench.bench_parameters())
    sim.run(200)
    k, prm, dt = sim.kernels, sim.prm, sim.params.dt
    disks, lists, contacts, books = sim._tuples()
    radius, mass, inv_mass, inv_inertia, ref_x, ref_y = disks[8:]
    nbr_start, nbr_split, nbr_pair, pi, pj = lists
    side, hw, reach = contacts[6:]

    def fresh():
        c = lambda a: a.copy()  # noqa: E731
        return dict(disks=[c(a) for a in disks[:8]], hist=[c(a) for a in contacts[:6]],
                    rec=[c(a) for a in books[:7]], diss=[c(a) for a in books[7:10]], d2=c(books[10]))

    everything = [e for name, edits in VARIANTS.items() if edits != "ALL"
                  and not name.startswith(("no books at all", "hot path", "no kicks")) for e in edits]
    runs = {}
    for name, edits in VARIANTS.items():
        edits = everything if edits == "ALL" else edits
        gather, s = build(sim.model, edits), fresh()
        h_n, h_t, h_r, w_n, w_t, w_r = s["hist"]

        def a(s=s, h_n=h_n, h_t=h_t, h_r=h_r):
            k.pair_forces(*s["disks"][:5], radius, inv_mass, pi, pj, h_n, h_t, h_r, *s["rec"],
                          prm, dt)

        entries = nbr_pair      # signed: p where i owns the pair, -p - 1 where the partner does

        def b(s=s, w_n=w_n, w_t=w_t, w_r=w_r, gather=gather, entries=entries):
            gather(*s["disks"][:5], radius, mass, inv_mass, inv_inertia, nbr_start, nbr_split,
                   entries, *s["rec"], w_n, w_t, w_r, side, hw, reach, prm, dt, *s["disks"][5:],
                   *s["diss"], KICK_DRIFT, ref_x, ref_y, s["d2"])
        runs[name] = (a, b)
    for a, b in runs.values():
        for _ in range(50):
            a()
            b()
    T = {name: [] for name in runs}
    for _ in range(args.rounds):
        for name, (a, b) in runs.items():
            t = 0.0
            for _ in range(args.steps):
                a()
                t0 = time.process_time()
                b()
                t += time.process_time() - t0
            T[name].append(t / args.steps * 1e6)
    ref = min(T["current"])
    print(f"gather, CPU us per step, min of {args.rounds} rounds of {args.steps} steps "
          f"(each call from Python: includes ~10 us of argument unboxing)")
    for name, v in T.items():
        print(f"  {name:42s} {min(v):7.1f}  ({min(v) / ref:4.2f})")


if __name__ == "__main__":
    main()
