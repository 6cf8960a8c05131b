#!/usr/bin/env python3
"""How the short columns' deposits change with the time they are measured at
(docs/reproduction.md, "The short columns' deposits in time").

For every member with a <= 1.5 of a finished sweep folder (the paper-settings sweep's,
sweep.toml's, by default) the deposit is measured from the run's frames, as the collapse measures
it at its end (analysis.deposit: the largest connected cluster of resting disks), at t* = 50,
100, 150, 200 and 250, together with the extent of its pile (the deposit and the disks touching
it, moving or not) and the spread of the largest connected cluster of all disks, at rest or
not (R_f_connected); and over every frame from t* = 200 to the run's end the mean and standard
deviation of R_f/R0 (the frame-to-frame flicker of the deposit's edge).

    python studies/short_column_drift.py [--members sweep_runs/zenit2005/members]
        [--out docs/reproduction/short_drift.csv]
"""
from __future__ import annotations

import argparse
import csv
import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from granucol.analysis import deposit as dep  # noqa: E402
from granucol.io.runfile import RunFile  # noqa: E402

TIMES = (50, 100, 150, 200, 250)
LATE = 200.0        # t*: the flicker is measured over the frames from here to the end
MEMBER = re.compile(r"^seed(\d+)_mu([\d.]+)_a([\d.]+)$")


def deposit_at(run, k: int, r0: float, connected: bool = False) -> tuple:
    """(H_f/R0, R_f/R0, pile half-extent/R0) of frame k, nan without a deposit; with
    ``connected`` also the spread/R0 of the largest connected cluster of all disks."""
    fr = run.frame(k)
    pos = dep.above_floor(fr["pos"], run.floor_top)
    mask = dep.deposit_mask(pos, fr["radius"], fr["vel"], fr["omega"])
    d = dep.measure_deposit(pos, fr["radius"], fr["vel"], fr["omega"], fr["mass"], mask=mask)
    pile = dep.pile_mask(pos, fr["radius"], mask)
    extent = float("nan")
    if pile.any():
        x, r = pos[pile, 0], fr["radius"][pile]
        extent = 0.5 * float((x + r).max() - (x - r).min()) / r0
    if not connected:
        return d.height / r0, d.spread / r0, extent
    return d.height / r0, d.spread / r0, extent, dep.measure_deposit(pos, fr["radius"]).spread / r0


def member_rows(path: Path) -> dict:
    seed, mu, a = MEMBER.match(path.stem).groups()
    with RunFile(path) as run:
        r0 = float(run.parameters["half_width"])
        t = run.frame_times()
        row = {"member": path.stem, "seed": int(seed), "friction": float(mu), "aspect_ratio_target": float(a),
               "arrested": bool(run.attrs["arrested"]), "end_time": float(run.attrs["end_time"])}
        for T in TIMES:
            h, s, p, c = deposit_at(run, int(np.argmin(np.abs(t - T))), r0, connected=True)
            row[f"H_f_{T}"], row[f"R_f_{T}"], row[f"pile_{T}"], row[f"R_f_connected_{T}"] = h, s, p, c
        late = [deposit_at(run, k, r0)[1] for k in np.flatnonzero(t >= LATE)]
        row["R_f_late_mean"] = float(np.nanmean(late)) if np.isfinite(late).any() else float("nan")
        row["R_f_late_sd"] = float(np.nanstd(late, ddof=1)) if np.isfinite(late).sum() > 1 else float("nan")
        row["late_frames"] = len(late)
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--members", default=str(ROOT / "sweep_runs/zenit2005/members"))
    ap.add_argument("--out", default=str(ROOT / "docs/reproduction/short_drift.csv"))
    args = ap.parse_args(argv)
    paths = sorted(p for p in Path(args.members).glob("seed*_mu*_a*.h5")
                   if MEMBER.match(p.stem) and float(MEMBER.match(p.stem).group(3)) <= 1.5)
    rows = []
    for p in paths:
        rows.append(member_rows(p))
        r = rows[-1]
        print(f"{r['member']}: arrested {r['arrested']}, R_f/R0 at t* = 100 / 250: {r['R_f_100']:.3f} / "
              f"{r['R_f_250']:.3f}, late {r['R_f_late_mean']:.3f} +- {r['R_f_late_sd']:.3f}", flush=True)
    with open(args.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
