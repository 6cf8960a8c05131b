#!/usr/bin/env python3
"""Measure where each integrator fails (issue 6) and write docs/stability_limits.csv.

(1) The frictionless elastic gas and pile (granucol.checks.stability.gas_energy_error, 4 seeds):
    the median largest energy error over 10 t* and over 40 t*, relative to the initial
    kinetic energy. Fails when the 40 t* error exceeds 0.5 and has grown from 10 to 40 t*
    (drift without bound rather than the bounded error of a symplectic map).
(2) The dense column: settled columns (by default the 2000-disk seed-1 columns, a ~ 3,
    eps = 0.75, paper stiffness, mu = 0.3 and 0.57, of configs/speed_accuracy/reference.toml;
    or --column, repeatable) with their walls removed, 30 t*, checked by the run-time Guard.
    Fails when it blows up.

    python studies/stability_limits.py [--column members/mu0.57_seed1_prepared.h5] [--out docs]
"""
from __future__ import annotations

import argparse
import csv
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GAS_FRACTIONS = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4)
COLUMN_FRACTIONS = (0.2, 0.3, 0.36, 0.38, 0.4, 0.42, 0.45, 0.5)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--column", action="append", help="settled column (a *_prepared.h5 file, its "
                    "config the .toml beside it); repeatable")
    ap.add_argument("--out", default=str(ROOT / "docs"))
    ap.add_argument("--seeds", type=int, default=4)
    args = ap.parse_args(argv)
    from granucol.core.config import load_config
    from granucol.core.model import INTEGRATORS, model_parameters
    from granucol.io.runfile import RunFile
    from granucol.checks.stability import column_blows_up, gas_energy_error
    rows = []
    for integ in INTEGRATORS:
        for f in GAS_FRACTIONS:
            e10 = statistics.median(gas_energy_error(f, integ, s, 10.0) for s in range(args.seeds))
            e40 = statistics.median(gas_energy_error(f, integ, s, 40.0) for s in range(args.seeds))
            fails = e40 > 0.5 and e40 > 1.2 * e10
            rows.append({"scene": "elastic gas", "integrator": integ, "dt_fraction": f,
                         "energy_error_10": e10, "energy_error_40": e40, "fails": fails, "reason": ""})
            print(f"gas    {integ:7s} dt = {f:5.3f} t_c: energy error {e10:9.3g} (10 t*) {e40:9.3g} (40 t*)"
                  f"{'  FAILS' if fails else ''}", flush=True)
    members = ROOT / "sweep_runs" / "speed_accuracy_reference" / "members"
    columns = [Path(c) for c in args.column] if args.column else [
        members / "mu0.3_seed1_prepared.h5", members / "mu0.57_seed1_prepared.h5"]
    for col in columns:
        if not col.exists():
            print(f"no settled column at {col}: run configs/speed_accuracy/reference.toml first", file=sys.stderr)
            continue
        cfg = load_config(col.with_name(col.name.replace("_prepared.h5", ".toml")))
        with RunFile(col) as fh:
            state = fh.state()
        params = model_parameters(cfg)
        scene = f"dense column N = {state.n}, mu = {cfg.material.friction:g}"
        for integ in INTEGRATORS:
            for f in COLUMN_FRACTIONS:
                why = column_blows_up(state, params, f, integ, duration=30.0)
                rows.append({"scene": scene, "integrator": integ, "dt_fraction": f,
                             "energy_error_10": "", "energy_error_40": "", "fails": bool(why), "reason": why[:120]})
                print(f"column mu = {cfg.material.friction:g} {integ:7s} dt = {f:5.3f} t_c: "
                      f"{'BLOWS UP: ' + why[:70] if why else 'stable for 30 t*'}", flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "stability_limits.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {out / 'stability_limits.csv'}")


if __name__ == "__main__":
    main()
