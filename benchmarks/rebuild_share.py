#!/usr/bin/env python3
"""Where a collapse step's time goes beyond the two step kernels, against N (issue 13's
N-scaling): the neighbour-list rebuilds (Python and numba: slot reorder, cell lists, history
carried over), the copies between the State and the slots (_pull, _push) and the stored-energy
pass after each call, timed inside a run of the bench's collapse (the scene tiled to N,
the batches and stop checks of `granucol bench`), one thread, CPU time.

    NUMBA_NUM_THREADS=1 python benchmarks/rebuild_share.py --n 5000,100000,1000000 --steps 400

--scene DUMP: the settled column tiled to N (default benchmarks/data/lammps_column_N5000.txt,
5000 disks settled by LAMMPS). Prints one JSON line per N, then a summary line (--json: the
JSON lines only).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from granucol.checks import bench
from granucol.core.simulation import Simulation

SCENE = Path(__file__).resolve().parent / "data" / "lammps_column_N5000.txt"


def timed(obj, name, book):
    """Wrap obj.name so that its CPU time adds up in book[name]."""
    fn = getattr(obj, name)

    def wrapper(*a, **k):
        t0 = time.process_time()
        try:
            return fn(*a, **k)
        finally:
            book[name] = book.get(name, 0.0) + time.process_time() - t0
    setattr(obj, name, wrapper)


def measure(n: int, steps: int, scene=SCENE) -> dict:
    st = bench.scene_state(n, str(scene))
    sim = Simulation(st, bench.bench_parameters())
    sim.run(200)                                  # warm-up, as the bench
    book = dict.fromkeys(("_rebuild_now", "_pull", "_push", "_elastic"), 0.0)
    for name in ("_rebuild_now", "_pull", "_push", "_elastic"):
        timed(sim, name, book)
    r0 = sim.rebuilds
    t0 = time.process_time()
    bench.run_as_collapse(sim, steps)
    total = time.process_time() - t0
    out = {"n": st.n, "steps": steps, "seconds": total, "rebuilds": sim.rebuilds - r0,
           "particle_steps_per_second": steps * st.n / total}
    for k, v in book.items():
        out[f"share{k}"] = v / total
    out["share_kernels_and_rest"] = 1.0 - sum(v for v in book.values()) / total
    out["ms_per_rebuild"] = 1e3 * book.get("_rebuild_now", 0.0) / max(out["rebuilds"], 1)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", default="5000,100000,1000000")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--scene", default=str(SCENE), help="LAMMPS text dump of a settled column")
    ap.add_argument("--json", action="store_true", help="the JSON lines only")
    args = ap.parse_args(argv)
    for n in (int(v) for v in args.n.split(",")):
        r = measure(n, args.steps, args.scene)
        print(json.dumps(r), flush=True)
        if args.json:
            continue
        print(f"N = {r['n']}: {r['particle_steps_per_second']:.3g} particle-steps/s (CPU), "
              f"{r['rebuilds']} rebuilds in {r['steps']} steps, {r['ms_per_rebuild']:.1f} ms each: "
              f"rebuilds {100 * r['share_rebuild_now']:.1f} %, pull/push "
              f"{100 * (r['share_pull'] + r['share_push']):.1f} %, stored energy "
              f"{100 * r['share_elastic']:.1f} %", flush=True)


if __name__ == "__main__":
    main()
