#!/usr/bin/env python3
"""The neighbour-list skin as a speed knob (issue 6): the first t* of a collapse from a settled
column with several skins, CPU time and rebuilds per 1000 steps. The results are bit-identical
whatever the skin (checked here on the final state), so the skin costs no accuracy.

    python studies/skin_cost.py sweep_runs/speed_accuracy_reference/members/mu0.57_seed1 [--time 10]
"""
import argparse
import dataclasses
import hashlib
import time

import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("member", help="path of a member without suffix (<member>.toml, <member>_prepared.h5)")
    ap.add_argument("--time", type=float, default=10.0, help="collapse time to run, t*")
    ap.add_argument("--skins", default="0.1,0.2,0.3,0.5,0.8")
    ap.add_argument("--dt-fraction", type=float, default=None)
    args = ap.parse_args(argv)
    from granucol.core.config import load_config
    from granucol.core.model import model_parameters
    from granucol.io.runfile import RunFile
    from granucol.core.simulation import Simulation
    cfg = load_config(args.member + ".toml")
    with RunFile(args.member + "_prepared.h5") as f:
        state0 = f.state()
    base = model_parameters(cfg)
    if args.dt_fraction:
        base = dataclasses.replace(base, dt=args.dt_fraction * base.collision_time)
    print(f"N = {state0.n}, dt = {base.dt / base.collision_time:.4g} t_c, {args.time:g} t* of collapse")
    for skin in [float(s) for s in args.skins.split(",")]:
        st = state0.copy()
        st.step, st.time = 0, 0.0
        sim = Simulation(st, dataclasses.replace(base, neighbor_skin=skin))
        sim.set_side_walls(False)
        steps = int(round(args.time / base.dt))
        r0 = sim.rebuilds
        t0 = time.process_time()
        sim.run(steps)
        cpu = time.process_time() - t0
        digest = hashlib.sha256(np.concatenate([st.pos.ravel(), st.vel.ravel(), st.omega]).tobytes()).hexdigest()[:12]
        print(f"skin {skin:4.2f} d: {cpu:7.2f} s CPU, {steps * st.n / cpu:.3g} particle-steps/s, "
              f"{1000 * (sim.rebuilds - r0) / steps:5.2f} rebuilds per 1000 steps, "
              f"{sim.n_pairs / st.n:.2f} pairs per disk at the end, state {digest}", flush=True)


if __name__ == "__main__":
    main()
