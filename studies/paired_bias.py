#!/usr/bin/env python3
"""The bias of a speed setting, measured with paired runs from one packing.

The final deposit is chaotic: one run's H_f and R_f scatter by 5-12 % between seeds, so a
chart of single runs (docs/speed_accuracy.png) cannot tell settings apart below that. Here
every setting collapses the *same* prepared packings (column.packing = "file") as the
reference, seed by seed, and the observables are the less chaotic early flow: the front
position x_f(t) (the 99 % mass edge of all disks, mean of both sides), the centre height h(t)
(the mean surface height over |x| <= 2 d, analysis.surface_height) and the kinetic energy
E_k(t), every 0.5 t* up to t* = 20. The bias of a setting is the mean over seeds of the
paired difference setting - reference, with its standard error; pairing removes the packing
noise, so a few seeds resolve biases well below the single-run scatter.

    python studies/paired_bias.py run  [--seeds 6] [--folder runs/paired]   # resumable
    python studies/paired_bias.py report [--folder runs/paired]    # docs/speed_accuracy_paired.{csv,png}

The column: R0 = 18 d, a = 3 (N = 1924 at seed 1), the paper's material, mu = 0.57; packings
prepared at the reference physics (kL* = 6.91e5).
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from granucol.analysis import stats  # noqa: E402

T_END, T_OUT = 20.0, 0.5
# name -> (contact.stiffness kL*, run.dt_fraction); the first is the reference
SETTINGS = {
    "reference": (6.91e5, 0.01),
    "paper (6.91e5, t_c/30)": (6.91e5, 1 / 30),
    "recommended (1e5, t_c/10)": (1.0e5, 0.1),
    "1e5, t_c/5": (1.0e5, 0.2),
    "1e5, t_c/30": (1.0e5, 1 / 30),
    "1e4, t_c/10": (1.0e4, 0.1),
}
BASE = """[material]
diameter = 3.5e-4
size_spread = 0.1
density = 2500.0
restitution = 0.75
friction = 0.57

[contact]
stiffness = {kl!r}
tangential_stiffness_ratio = 0.2857142857142857

[column]
aspect_ratio = 3.0
half_width = 18.0
{packing}
[run]
seed = {seed}
output = "{output}"
dt_fraction = {dt!r}
max_time = {t_end!r}
output_interval = {t_out!r}
progress_interval = 60.0
"""


def slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name).strip("_")


def write_configs(folder: Path, seeds: int) -> list:
    folder.mkdir(parents=True, exist_ok=True)
    jobs = []
    for seed in range(1, seeds + 1):
        prep = folder / f"seed{seed}.toml"   # the packing: prepared at the reference physics
        prep.write_text(BASE.format(kl=SETTINGS["reference"][0], dt=1 / 30, seed=seed, packing="",
                                    output=f"seed{seed}.h5", t_end=T_END, t_out=T_OUT))
        jobs.append(("prepare", prep, folder / f"seed{seed}_prepared.h5"))
        for name, (kl, dt) in SETTINGS.items():
            cfg = folder / f"seed{seed}_{slug(name)}.toml"
            cfg.write_text(BASE.format(kl=kl, dt=dt, seed=seed, output=cfg.with_suffix(".h5").name,
                                       packing=f'packing = "file"\npacking_file = "seed{seed}_prepared.h5"\n',
                                       t_end=T_END, t_out=T_OUT))
            jobs.append(("collapse", cfg, cfg.with_suffix(".h5")))
    return jobs


def run(args):
    jobs = write_configs(Path(args.folder), args.seeds)
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    for k, (cmd, cfg, out) in enumerate(jobs):
        if out.exists():
            continue
        print(f"[{k + 1}/{len(jobs)}] granucol {cmd} {cfg.name}", flush=True)
        r = subprocess.run([sys.executable, "-m", "granucol.cli", cmd, str(cfg), "--resume", "-q"], env=env)
        if r.returncode not in (0,):
            print(f"  exit {r.returncode}", flush=True)
    return 0


def observables(path: Path) -> dict:
    """t [F], front x_f(t) (d), centre height h(t) (d), E_k(t) (m g d) of one run."""
    from granucol.analysis import deposit as analysis
    from granucol.io.runfile import RunFile
    with RunFile(path) as run:
        t = run.frame_times()
        radius = run.frame(0)["radius"]
        mass = run.frame(0)["mass"]
        every = np.ones(radius.size, bool)
        front, height = [], []
        for k in range(t.size):
            pos = run.frame(k)["pos"]
            left, right = analysis.mass_edge(pos, radius, mass, every)
            front.append(0.5 * (left + right))
            height.append(analysis.surface_height(pos, radius))
        ek = run.energies()["kinetic_energy"]
    return {"t": t, "front": np.array(front), "height": np.array(height), "ek": ek}


def report(args):
    folder = Path(args.folder)
    seeds = sorted({int(p.name[4:].split("_")[0]) for p in folder.glob("seed*_reference.h5")})
    data = {name: {} for name in SETTINGS}
    for seed in seeds:
        for name in SETTINGS:
            p = folder / f"seed{seed}_{slug(name)}.h5"
            if p.exists():
                data[name][seed] = observables(p)
    ref = data["reference"]
    rows = []
    curves = {}
    for name in list(SETTINGS)[1:]:
        paired = [s for s in seeds if s in data[name] and s in ref]
        if not paired:
            continue
        t = ref[paired[0]]["t"]
        diffs = {q: np.array([np.interp(t, data[name][s]["t"], data[name][s][q]) - ref[s][q] for s in paired])
                 for q in ("front", "height", "ek")}
        scale = {q: np.array([ref[s][q] for s in paired]) for q in ("front", "height")}
        curves[name] = (t, diffs, scale)
        row = {"setting": name, "stiffness": SETTINGS[name][0], "dt_fraction": SETTINGS[name][1],
               "seeds": len(paired)}
        for q in ("front", "height"):
            rel = diffs[q] / scale[q]
            for tt in (5.0, 10.0, 20.0):
                k = int(np.argmin(np.abs(t - tt)))
                iv = stats.mean_interval(rel[:, k])   # the paired differences, n - 1 dof
                row[f"{q}_bias_t{tt:g}"] = iv["mean"]
                row[f"{q}_bias_t{tt:g}_se"] = iv["se"] if iv["se"] is not None else math.nan
                row[f"{q}_bias_t{tt:g}_half95"] = iv["half"] if iv["half"] is not None else math.nan
        row["dof"] = len(paired) - 1
        ek_peak = np.array([ref[s]["ek"].max() for s in paired])
        row["ek_rms_over_peak"] = float(np.sqrt(np.mean(diffs["ek"] ** 2)) / ek_peak.mean())
        rows.append(row)
    out = ROOT / "docs" / "speed_accuracy_paired.csv"
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"{out}: {len(rows)} settings, seeds {seeds}")
    for r in rows:
        print(f"  {r['setting']:<28} front at t*=10: {100 * r['front_bias_t10']:+.2f} ± {100 * r['front_bias_t10_se']:.2f} %, "
              f"t*=20: {100 * r['front_bias_t20']:+.2f} ± {100 * r['front_bias_t20_se']:.2f} %; height t*=20: "
              f"{100 * r['height_bias_t20']:+.2f} ± {100 * r['height_bias_t20_se']:.2f} %; E_k rms/peak {r['ek_rms_over_peak']:.3f}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharex=True)
    for (name, (t, diffs, scale)), ls in zip(curves.items(), ["-", "--", "-.", ":", (0, (3, 1, 1, 1))]):
        for ax, q in zip(axes, ("front", "height")):
            rel = 100 * diffs[q] / scale[q]
            m = rel.mean(axis=0)
            half = np.array([stats.mean_interval(rel[:, k])["half"] or 0.0 for k in range(rel.shape[1])])
            ax.plot(t, m, ls=ls, label=name)
            ax.fill_between(t, m - half, m + half, alpha=0.15)
    axes[0].set_ylabel("front x_f: setting − reference (%)")
    axes[1].set_ylabel("centre height h: setting − reference (%)")
    for ax in axes:
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel("t*")
    axes[0].legend(fontsize=7, frameon=False)
    fig.suptitle(f"paired runs from {len(seeds)} packings (a = 3, N ≈ 1900, μ = 0.57); bands: 95 % t intervals ({len(seeds) - 1} dof)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "speed_accuracy_paired.png", dpi=110)
    print(f"figure: {ROOT / 'docs' / 'speed_accuracy_paired.png'}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=["run", "report"])
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--folder", default=str(ROOT / "runs" / "paired"))
    args = ap.parse_args(argv)
    return run(args) if args.what == "run" else report(args)


if __name__ == "__main__":
    sys.exit(main())
