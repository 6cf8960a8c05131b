#!/usr/bin/env python3
"""Speed against accuracy: the chart and table from the sweeps in configs/speed_accuracy/.

Run the sweeps first (both resumable):
    granucol sweep configs/speed_accuracy/reference.toml
    granucol sweep configs/speed_accuracy/grid.toml
then
    python scripts/speed_accuracy.py [--out docs]

For each grid member (time step dt_fraction x loading stiffness, its own prepared column) it
takes from the member's report and run file: H_f/R0, R_f/R0, the largest energy-balance error,
the time of the kinetic-energy peak, the largest overlap of the contacts left in the deposit
(delta_max / d), and the wall time of the collapse (one numba thread). Errors are against
the mean of the reference members (dt = t_c/100, paper stiffness, seeds 1-3), whose spread
(half the max - min range) is printed and drawn as the noise floor. Writes
<out>/speed_accuracy.png and <out>/speed_accuracy.csv.
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
QUANTITIES = ("final_height", "final_spread", "kinetic_peak_time")


def members(directory: Path) -> list[dict]:
    """The finished members of a sweep: report dict plus settings and derived numbers."""
    from granucol.config import load_config
    from granucol.runfile import RunFile
    rows = []
    for js in sorted((directory / "members").glob("*.json")):
        rep = json.loads(js.read_text())
        cfg = load_config(js.with_suffix(".toml"))
        with RunFile(js.with_suffix(".h5")) as run:
            st = run.state()
        overlap = max(float(st.contact_dmax.max()) if st.contact_dmax.size else 0.0,
                      float(st.wall_dmax.max()))
        rows.append({
            "name": js.stem, "stiffness": cfg.contact.stiffness,
            "dt_fraction": cfg.run.dt_fraction, "seed": cfg.run.seed,
            "final_height": rep["final_height"], "final_spread": rep["final_spread"],
            "kinetic_peak_time": rep["energy"]["kinetic_peak_time"],
            "balance_error_max": rep["energy"]["balance_error_max"],
            "max_overlap": overlap, "wall_seconds": rep["wall_seconds"],
            "arrested": rep["arrested"],
            "steps_per_t": 1.0 / (cfg.run.dt_fraction * _collision_time(cfg)),
        })
    return rows


def _collision_time(cfg) -> float:
    from granucol.model import model_parameters
    return model_parameters(cfg).collision_time


def pareto(points):
    """Indices of the points not beaten on both cost and error (lower is better)."""
    order = sorted(range(len(points)), key=lambda k: (points[k][0], points[k][1]))
    front, best = [], np.inf
    for k in order:
        if points[k][1] < best:
            front.append(k)
            best = points[k][1]
    return front


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", default=str(ROOT / "sweep_runs" / "speed_accuracy_grid"))
    ap.add_argument("--reference", default=str(ROOT / "sweep_runs" / "speed_accuracy_reference"))
    ap.add_argument("--out", default=str(ROOT / "docs"))
    args = ap.parse_args(argv)
    ref = members(Path(args.reference))
    grid = members(Path(args.grid))
    if not ref or not grid:
        sys.exit("run the reference and grid sweeps first (see the docstring)")
    mean = {q: float(np.mean([r[q] for r in ref])) for q in QUANTITIES}
    noise = {q: 0.5 * float(np.ptp([r[q] for r in ref])) / abs(mean[q]) for q in QUANTITIES}
    for r in grid:
        for q in QUANTITIES:
            r[f"error_{q}"] = abs(r[q] - mean[q]) / abs(mean[q])
        r["error"] = max(r["error_final_height"], r["error_final_spread"])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fields = ["name", "stiffness", "dt_fraction", "wall_seconds", "steps_per_t", "final_height",
              "final_spread", "kinetic_peak_time", "error_final_height", "error_final_spread",
              "error_kinetic_peak_time", "balance_error_max", "max_overlap", "arrested"]
    with open(out / "speed_accuracy.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in sorted(grid, key=lambda r: (-r["stiffness"], -r["dt_fraction"])):
            w.writerow(r)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    markers = {6.91e5: "o", 1.0e5: "s", 1.0e4: "^"}
    for k in sorted({r["stiffness"] for r in grid}, reverse=True):
        sel = sorted([r for r in grid if r["stiffness"] == k], key=lambda r: r["wall_seconds"])
        ax1.plot([r["wall_seconds"] for r in sel], [max(r["error"], 1e-4) for r in sel],
                 markers.get(k, "x") + "-", mfc="none", label=f"kL* = {k:.3g}")
        for r in sel:
            ax1.annotate(f"1/{1 / r['dt_fraction']:.0f}", (r["wall_seconds"], max(r["error"], 1e-4)),
                         fontsize=6, xytext=(3, 3), textcoords="offset points")
        by_dt = sorted(sel, key=lambda r: r["dt_fraction"])
        ax2.plot([r["dt_fraction"] for r in by_dt], [r["max_overlap"] for r in by_dt],
                 markers.get(k, "x") + "-", mfc="none", label=f"kL* = {k:.3g}")
    pts = [(r["wall_seconds"], max(r["error"], 1e-4)) for r in grid]
    front = pareto(pts)
    ax1.plot([pts[k][0] for k in front], [pts[k][1] for k in front], "k:", lw=1, label="Pareto front")
    floor = max(noise["final_height"], noise["final_spread"])
    ax1.axhspan(1e-4, floor, color="0.85", label=f"seed spread of the reference ({floor:.1%})")
    ax1.set(xscale="log", yscale="log", xlabel="collapse wall time (s, 1 thread)",
            ylabel="max relative error of H_f/R0, R_f/R0",
            title="N = 600, a = 3, mu = 0.57 (labels: dt/t_c)")
    ax1.legend(fontsize=7)
    ax2.set(xscale="log", yscale="log", xlabel="dt / t_c", ylabel="largest deposit overlap / d",
            title="Overlaps in the final deposit")
    ax2.axhline(0.01, color="0.5", ls="--", lw=0.8)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "speed_accuracy.png", dpi=110)
    print("reference (3 seeds): " + ", ".join(f"{q} {mean[q]:.3f} (spread {noise[q]:.1%})" for q in QUANTITIES))
    print(f"{'member':28s} {'wall s':>7s} {'H_f err':>8s} {'R_f err':>8s} {'t_peak err':>10s} {'balance':>8s} {'overlap/d':>9s}")
    for r in sorted(grid, key=lambda r: (-r["stiffness"], -r["dt_fraction"])):
        print(f"{r['name']:28s} {r['wall_seconds']:7.1f} {r['error_final_height']:8.1%} "
              f"{r['error_final_spread']:8.1%} {r['error_kinetic_peak_time']:10.1%} "
              f"{r['balance_error_max']:8.1e} {r['max_overlap']:9.2e}")
    print(f"wrote {out / 'speed_accuracy.png'} and {out / 'speed_accuracy.csv'}")


if __name__ == "__main__":
    main()
