"""What rolling resistance and the glued floor cost, side by side (issue 14).

Two measurements, both in rounds that time every variant once in turn (so that the load of a
shared machine hits all alike), as ratios:

1. "off costs nothing": the collapse kernels of this checkout with mu_r = 0 on the flat floor
   against those of the code before rolling resistance and the glued floor existed (git
   commit BASELINE, extracted beside the numba cache), each in its own process on the shared
   5000-disk scene, one thread;
2. "on": what `granucol bench --n 2000 --rolling-friction 0,0.1 --floor both` measures (the
   four variants in one process, on the 2000-disk column prepared on either floor), and a fifth:
   the rolling code at mu_r = CODE_ONLY, the cost of the code alone (mu_r = 0.1 also changes
   the flow: the contacts it keeps closed cost more than the open pairs of the free flow).
With one thread the rates are CPU time (time.process_time), which other processes on the
machine disturb less than wall time.

    python scripts/contact_cost.py [--rounds 5] [--steps 3000] [--threads 1]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BASELINE = "dd2f1c8"
# mu_r so small that the rolling couple (capped at mu_r R* F_n) vanishes against every other
# torque: the kernels with the rolling code run the trajectory of mu_r = 0, so the difference
# to mu_r = 0 is what the code costs, without the change of the flow that mu_r = 0.1 brings
CODE_ONLY = 1e-300
SCENE = Path(os.environ.get("GRANUCOL_SHARED", ROOT.parent / "shared")) / "scenes" / "lammps_column_N5000.txt"
CHILD = """
import json, sys, time
from granucol.checks import bench
r = bench.measure(0, {threads}, {steps}, 1, source={scene!r}, clock={clock})
print(json.dumps(r["particle_steps_per_second"]))
"""


def baseline_tree() -> Path:
    dest = ROOT / ".numba_cache" / f"baseline_{BASELINE}"
    if not (dest / "granucol" / "__init__.py").exists():
        dest.mkdir(parents=True, exist_ok=True)
        arch = subprocess.run(["git", "-C", str(ROOT), "archive", BASELINE, "granucol"],
                              capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", str(dest)], input=arch.stdout, check=True)
    return dest


def rate(tree: Path, threads: int, steps: int) -> float:
    """Particle-steps per second of the kernels of ``tree`` (CPU time for one thread: the
    machine is shared; wall time for more)."""
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_NUM_THREADS=str(threads),
               NUMBA_CACHE_DIR=str(tree / ".numba_cache"))
    clock = "time.process_time" if threads == 1 else "time.perf_counter"
    out = subprocess.run([sys.executable, "-c", CHILD.format(threads=threads, steps=steps,
                                                             scene=str(SCENE), clock=clock)],
                         env=env, capture_output=True, text=True, check=True,
                         cwd=str(tree))   # `python -c` puts its working folder first on sys.path
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    old, new = baseline_tree(), ROOT
    rate(old, args.threads, 50), rate(new, args.threads, 50)     # compile both once
    rounds = []
    for k in range(args.rounds):
        a = rate(old, args.threads, args.steps)
        b = rate(new, args.threads, args.steps)
        rounds.append((a, b))
        print(f"round {k + 1}: before {a:.3g}, now (mu_r = 0, flat) {b:.3g} particle-steps/s, "
              f"ratio {b / a:.3f}", flush=True)
    ratio = [b / a for a, b in rounds]
    print(f"off: now / before = {np.median(ratio):.3f} (median of {len(ratio)} rounds; "
          f"range {min(ratio):.3f}-{max(ratio):.3f})")
    import time
    sys.path.insert(0, str(ROOT))
    from granucol.checks import bench
    doc = bench.compare_variants(2000, args.threads, args.steps, args.rounds,
                                 [("flat", 0.0), ("flat", CODE_ONLY), ("flat", 0.1), ("glued", 0.0),
                                  ("glued", 0.1)],
                                 clock=time.process_time if args.threads == 1 else time.perf_counter)
    for r in doc["variants"]:
        print(f"on: floor {r['floor']:5s} mu_r {r['rolling_friction']:<6g} "
              f"{r['particle_steps_per_second']:.3g} particle-steps/s, {r['relative_to_first']:.3f} x "
              f"flat mu_r = 0 (rounds {min(r['relative_all']):.3f}-{max(r['relative_all']):.3f}); "
              f"{r['contacts_per_disk']:.2f} contacts, {r['pairs_per_disk']:.2f} pairs per disk, "
              f"{r['rebuilds_per_1000_steps']:.2f} rebuilds per 1000 steps")
    if args.json:
        Path(args.json).write_text(json.dumps({"off_rounds": rounds, "off_ratio": float(np.median(ratio)),
                                               "on": doc}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
