#!/usr/bin/env python3
"""granucol against LAMMPS (GRANULAR package) on the very same settled column, in one run.

Both codes start from identical positions (--scene DUMP, by default
benchmarks/data/lammps_column_N5000.txt, 5000 disks settled by LAMMPS, tiled side by side to
N; an N below its size runs granucol's own settled column of N disks, prepared once and
cached), with kn d/(m g) = 7e5, kt = 2/7 kn, eps = 0.75, mu = 0.57, dt = t_c/50 (granucol's
dt, used by both), gravity, a frictional floor, no side walls, disks with I = m r^2/2. LAMMPS
runs in its reduced (lj) units with d = m = g = 1, which are granucol's internal units, so
every number is the same in both input decks. LAMMPS's laws are spring-dashpots (hooke),
granucol's the Walton-Braun hysteretic spring: the same cost class per contact, not the same
physics.

The ceiling probe (--probe PATH, a bare Numba step of granucol's law that is not part of this
repository; default $GRANUCOL_PROBE or ../shared/ceiling/probe.py beside it) runs on the
same disks in this process (its own skin, 0.1 d by default; granucol's dt), so the table
holds granucol, the probe and LAMMPS side by side: each round runs every code once, and the
ratios are medians of the ratios within a round. Without the probe's file, or without a
LAMMPS executable, those columns are left out with a message.

LAMMPS with GRANULAR: e.g. `pip install lammps mpich` (in any venv: give its `lmp` with
--lmp, or have it on PATH; mpiexec from the same place runs 2 processes).

    python benchmarks/bench_vs_lammps.py --n 5000,20000 --steps 5000 --lmp /path/to/lmp
    python benchmarks/bench_vs_lammps.py --styles gran/hooke/history --repeats 3 --steps 10000
    python benchmarks/bench_vs_lammps.py --n 5000 --procs 1 --styles '' --no-probe --json
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granucol.checks import bench

STYLES = {
    "gran/hooke/history": "pair_style gran/hooke/history {kn} {kt} {gn} {gt} {mu} 1\npair_coeff * *",
    "granular": ("pair_style granular\n"
                 "pair_coeff * * hooke {kn} {gn_g} tangential linear_history {kt} 0.5 {mu} "
                 "damping mass_velocity"),
}


def damping(eps: float, kn: float, m_eff: float) -> float:
    """gamma_n (1/time) of a linear spring-dashpot F = kn delta + m_eff gamma_n v_n giving
    restitution eps for an impact with effective mass m_eff."""
    ln = math.log(eps)
    w0 = math.sqrt(kn / m_eff)
    return 2.0 * w0 * (-ln) / math.sqrt(math.pi ** 2 + ln ** 2)


def write_data(path: Path, pos, radius):
    lo, hi = pos.min(axis=0) - 2.0, pos.max(axis=0) + 2.0
    with open(path, "w") as f:
        f.write("granucol bench scene (d = m = g = 1)\n\n")
        f.write(f"{len(radius)} atoms\n1 atom types\n\n")
        f.write(f"{lo[0]:.10g} {hi[0]:.10g} xlo xhi\n{min(lo[1], -1.0):.10g} {hi[1]:.10g} ylo yhi\n")
        f.write("-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n")
        density = 4.0 / math.pi     # the input deck's density/disc makes it a mass per area
        for k, (p, r) in enumerate(zip(pos, radius), start=1):
            f.write(f"{k} 1 {2 * r:.12g} {density:.12g} {p[0]:.12g} {p[1]:.12g} 0\n")


def write_input(path: Path, data: Path, style: str, steps: int, dt: float):
    kn = bench.STIFFNESS
    kt = 2.0 / 7.0 * kn
    gn = damping(0.75, kn, 0.5)          # equal disks of mass 1: m_eff = 1/2
    text = f"""units lj
dimension 2
atom_style sphere
boundary m m p
comm_modify vel yes
read_data {data}
set group all density/disc {4.0 / math.pi:.15g}
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
{STYLES[style].format(kn=kn, kt=kt, gn=gn, gt=0.5 * gn, mu=0.57, gn_g=gn)}
fix grav all gravity 1.0 vector 0 -1 0
fix floor all wall/gran hooke/history {kn} {kt} {gn} {0.5 * gn} 0.57 1 yplane 0.0 NULL
fix move all nve/sphere disc
fix flat all enforce2d
timestep {dt:.12g}
thermo {steps}
run 200
run {steps}
"""
    path.write_text(text)


def run_lammps(lmp: str, procs: int, pos, radius, style: str, steps: int, dt: float,
               cpu_time: bool = False) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        write_data(tmp / "scene.data", pos, radius)
        write_input(tmp / "in.bench", tmp / "scene.data", style, steps, dt)
        cmd = [lmp, "-in", "in.bench", "-log", "none"]
        if procs > 1:
            mpiexec = str(Path(lmp).with_name("mpiexec"))
            cmd = [mpiexec if os.path.exists(mpiexec) else "mpiexec", "-n", str(procs)] + cmd
        env = dict(os.environ)
        lib = Path(lmp).resolve().parent.parent / "lib"
        env["LD_LIBRARY_PATH"] = f"{lib}:{env.get('LD_LIBRARY_PATH', '')}"
        env["OMP_NUM_THREADS"] = "1"
        out = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError(f"LAMMPS failed:\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}")
    loops = re.findall(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                       out.stdout)
    seconds, _, nsteps, atoms = loops[-1]
    pair = re.findall(r"^Pair\s*\|.*\|\s*([\d.]+)\s*$", out.stdout, re.M)
    cpu = re.findall(r"^([\d.]+)% CPU use with", out.stdout, re.M)
    if cpu_time:   # the loop's CPU time: its wall time times the CPU use LAMMPS reports
        seconds = float(seconds) * float(cpu[-1]) / 100.0
    return {"code": "lammps", "style": style, "procs": procs, "steps": int(nsteps),
            "n_particles": int(atoms),
            "particle_steps_per_second": int(nsteps) * int(atoms) / float(seconds),
            "pair_percent": float(pair[-1]) if pair else None}


sys.path.insert(0, str(Path(__file__).resolve().parent))
import ablation  # noqa: E402  (the probe's driver, benchmarks/ablation.py)


def run_probe(pos, radius, threads, steps, dt, skin, clock):
    """The ceiling probe (ablation.PROBE) on the same disks, in this process (ablation.probe_on:
    internal units, granucol's dt)."""
    import numba
    from ablation import probe_on
    numba.set_num_threads(threads)
    out = probe_on(pos, radius, dt, steps, skin=skin, clock=clock)
    return out["rates"][0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", default="5000", help="column sizes, comma-separated (default 5000)")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=3, help="rounds per point; medians reported")
    ap.add_argument("--procs", default="1,2", help="LAMMPS MPI processes and granucol threads")
    ap.add_argument("--styles", default="gran/hooke/history,granular",
                    help="LAMMPS pair styles, comma-separated; empty: no LAMMPS")
    ap.add_argument("--lmp", default=shutil.which("lmp") or "lmp")
    ap.add_argument("--no-probe", action="store_true", help="leave out the ceiling probe")
    ap.add_argument("--probe", default=ablation.PROBE_DEFAULT, metavar="PATH",
                    help="the probe's probe.py (default: $GRANUCOL_PROBE or "
                         "../shared/ceiling/probe.py beside the repository)")
    ap.add_argument("--probe-skin", type=float, default=0.1,
                    help="the probe's neighbour skin in d (its own default 0.1)")
    ap.add_argument("--scene", default=str(ablation.SCENE),
                    help="LAMMPS text dump of a settled column (id radius mass x y, SI), tiled to "
                         "N; an N below its size runs granucol's own column (default: "
                         "benchmarks/data/lammps_column_N5000.txt)")
    ap.add_argument("--cpu-time", action="store_true",
                    help="rates from CPU time instead of wall time (all codes): less disturbed "
                         "by other load on the machine; use with --procs 1")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    sizes = [int(v) for v in args.n.split(",")]
    procs = [int(v) for v in args.procs.split(",")]
    styles = [s for s in args.styles.split(",") if s]
    if styles and not (shutil.which(args.lmp) or os.access(args.lmp, os.X_OK)):
        print(f"[bench_vs_lammps] no LAMMPS executable {args.lmp!r}: its columns are left out "
              f"(give it with --lmp)", file=sys.stderr, flush=True)
        styles = []
    ablation.set_probe(None if args.no_probe else args.probe)
    if not args.no_probe and not ablation.probe_available():
        print(f"[bench_vs_lammps] no probe at {args.probe or '(none given)'}: its column is left "
              f"out (give its file with --probe)", file=sys.stderr, flush=True)
        args.no_probe = True
    dt = bench.bench_parameters().dt
    clock = time.process_time if args.cpu_time else time.perf_counter
    rows = []
    for n in sizes:
        # below the dump's size: granucol's own settled column of n disks (bench.base_column)
        source = args.scene if args.scene and n >= bench.read_lammps_dump(args.scene)[0].shape[0] else None
        pos, radius = bench.scene(n, source)
        for p in procs:
            # one round = every code once, in this order; ratios are taken within a round
            rounds = []
            for rep in range(args.repeats):
                rnd = {}
                for style in styles:
                    rnd[style] = run_lammps(args.lmp, p, pos, radius, style, args.steps, dt,
                                            args.cpu_time)["particle_steps_per_second"]
                g = bench.measure(len(radius), p, args.steps, 1, source, quiet=True,
                                  clock=clock, shares=False)
                rnd["granucol"] = g["particle_steps_per_second"]
                if not args.no_probe:
                    rnd["probe"] = run_probe(pos, radius, p, args.steps, dt, args.probe_skin, clock)
                rounds.append(rnd)
                print(f"[bench_vs_lammps] N={len(radius)} workers={p} round {rep}: "
                      + ", ".join(f"{k} {v:.3g}" for k, v in rnd.items())
                      + f" (load {os.getloadavg()[0]:.1f})", file=sys.stderr, flush=True)
            codes = list(rounds[0])
            row = {"n_particles": int(len(radius)), "workers": p, "steps": args.steps,
                   "rounds": rounds, "bytes_per_particle": g["bytes_per_particle"],
                   "rate": {c: float(np.median([r[c] for r in rounds])) for c in codes},
                   "granucol_over": {c: float(np.median([r["granucol"] / r[c] for r in rounds]))
                                     for c in codes if c != "granucol"}}
            rows.append(row)
    if args.json:
        print(json.dumps({"rows": rows, "machine": bench.machine(),
                          "clock": "cpu" if args.cpu_time else "wall"}, indent=2))
        return
    codes = ["granucol"] + (["probe"] if not args.no_probe else []) + styles
    print(f"particle-steps/s, medians of {args.repeats} rounds of {args.steps} steps "
          f"({'CPU' if args.cpu_time else 'wall'} time); granucol/x: median of the per-round ratios")
    print(f"{'N':>8s} {'workers':>7s} " + " ".join(f"{c:>18s}" for c in codes) + " "
          + " ".join(f"{'granucol/' + c:>18s}" for c in codes[1:]))
    for r in rows:
        print(f"{r['n_particles']:8d} {r['workers']:7d} "
              + " ".join(f"{r['rate'][c]:18.3g}" for c in codes) + " "
              + " ".join(f"{r['granucol_over'][c]:18.3f}" for c in codes[1:]))


if __name__ == "__main__":
    main()
