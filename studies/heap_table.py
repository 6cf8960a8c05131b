"""The heap study's table and figure (docs/contact_properties.md, "Angle of repose of a heap").

Reads the member reports (<name>.json, written by `granucol sweep`) of the heap sweeps
(configs/contact_properties/heap.toml, flat floor, and heap_glued.toml, glued floor), writes one
row per member to a CSV (floor, mu, mu_r, a, seed, N, flank angles left/right/mean in deg, heap
height in d, loose disks, arrest), prints the seed means and scatter per setting, and draws the
mean flank angle against mu_r for both mu (one panel per aspect ratio).

    python studies/heap_table.py sweep_runs/contact_heap sweep_runs/contact_heap_glued \
        --csv docs/contact_properties/heap.csv --png docs/contact_properties/heap.png
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from granucol.analysis import stats  # noqa: E402

COLUMNS = ["name", "floor", "friction", "rolling_friction", "aspect_ratio_target", "aspect_ratio",
           "seed", "n_particles", "angle_left_deg", "angle_right_deg", "angle_mean_deg",
           "heap_height_d", "final_height_d", "loose_particles", "arrested", "arrest_time"]


def rows_of(out_dir: Path) -> list:
    """One row per finished member of the sweep output folder ``out_dir``."""
    import tomllib
    rows = []
    for rep_path in sorted((out_dir / "members").glob("*.json")):
        toml = rep_path.with_suffix(".toml")
        if not toml.exists() or not rep_path.with_suffix(".h5").exists():
            continue
        rep = json.loads(rep_path.read_text())
        cfg = tomllib.loads(toml.read_text())
        f = rep["flank_angle_deg"]
        r0 = rep["half_width"]
        rows.append({
            "name": rep_path.stem,
            "floor": rep.get("floor", cfg.get("floor", {}).get("kind", "flat")),
            "friction": rep["friction"],
            "rolling_friction": cfg.get("contact", {}).get("rolling_friction", 0.0),
            "aspect_ratio_target": cfg["column"]["aspect_ratio"],
            "aspect_ratio": round(rep["aspect_ratio"], 4),
            "seed": cfg["run"]["seed"],
            "n_particles": rep["n_particles"],
            "angle_left_deg": round(f["left"], 2),
            "angle_right_deg": round(f["right"], 2),
            "angle_mean_deg": round(f["mean"], 2),
            "heap_height_d": round(rep["heap_height"] * r0, 2),
            "final_height_d": round(rep["final_height"] * r0, 2),
            "loose_particles": rep["loose_particles"],
            "arrested": rep["arrested"],
            "arrest_time": None if rep["arrest_time"] is None else round(rep["arrest_time"], 2),
        })
    return rows


def _key(r: dict) -> tuple:
    return (r["floor"], r["aspect_ratio_target"], r["friction"], r["rolling_friction"])


def summary(rows: list) -> list:
    """Per (floor, a, mu, mu_r): the seed mean of the mean flank angle with the half-width of
    its 95 % t interval ('half95', 'dof') from the seed scatter pooled over the settings of the
    same floor and a (pooled_seed_std), the four flanks' standard deviation, and the mean heap
    height and loose count."""
    groups = {}
    for r in rows:
        groups.setdefault(_key(r), []).append(r)
    pooled = {}
    out = []
    for key in sorted(groups):
        g = groups[key]
        if key[:2] not in pooled:
            pooled[key[:2]] = pooled_seed_std([r for r in rows if _key(r)[:2] == key[:2]])
        sd, dof = pooled[key[:2]]
        means = [r["angle_mean_deg"] for r in g]
        iv = stats.pooled_mean_interval(means, sd, dof)
        flanks = np.array([v for r in g for v in (r["angle_left_deg"], r["angle_right_deg"])], float)
        out.append({"floor": key[0], "a": key[1], "mu": key[2], "mu_r": key[3], "seeds": len(g),
                    "angle": iv["mean"], "half95": iv["half"] if iv["half"] is not None else math.nan,
                    "dof": iv["dof"],
                    "flank_std": float(np.nanstd(flanks, ddof=1)) if flanks.size > 1 else math.nan,
                    "height_d": float(np.mean([r["heap_height_d"] for r in g])),
                    "loose": float(np.mean([r["loose_particles"] for r in g]))})
    return out


def pooled_seed_std(rows: list) -> tuple:
    """(sd, dof): the seed-to-seed standard deviation of one run's mean flank angle (deg),
    pooled over the settings of ``rows`` (stats.pooled_sd; one dof per two-seed setting)."""
    groups = {}
    for r in rows:
        groups.setdefault(_key(r), []).append(r["angle_mean_deg"])
    return stats.pooled_sd(groups.values())


def rows_of_table(path: Path) -> list:
    """The member rows of a committed table written by --csv (docs/contact_properties/heap.csv)."""
    out = []
    for raw in csv.DictReader(open(path)):
        row = dict(raw)
        for k in COLUMNS:
            v = raw.get(k)
            if k in ("name", "floor"):
                continue
            if k == "arrested":
                row[k] = v == "True"
            elif v in (None, ""):
                row[k] = None
            else:
                row[k] = int(v) if k in ("seed", "n_particles", "loose_particles") else float(v)
        out.append(row)
    return out


def figure(rows: list, path: Path):
    """Mean flank angle against mu_r, both mu (filled: mu = 0.3, open: 0.57), flat floor solid
    and glued floor dashed, one panel per aspect ratio; each seed a small dot."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    s = summary(rows)
    aspect = sorted({r["a"] for r in s})
    fig, axes = plt.subplots(1, len(aspect), figsize=(4.2 * len(aspect), 3.4), squeeze=False, sharey=True)
    for ax, a in zip(axes[0], aspect):
        for floor, ls in (("flat", "-"), ("glued", "--")):
            for mu, mk, col in ((0.3, "o", "C0"), (0.57, "s", "C3")):
                pts = [p for p in s if p["a"] == a and p["floor"] == floor and p["mu"] == mu]
                if not pts:
                    continue
                x = [p["mu_r"] for p in pts]
                y = [p["angle"] for p in pts]
                e = [0.0 if math.isnan(p["half95"]) else p["half95"] for p in pts]
                ax.errorbar(x, y, yerr=e, ls=ls, marker=mk, color=col, capsize=2, ms=5,
                            mfc=col if mu == 0.3 else "white", label=f"$\\mu$ = {mu}, {floor} floor")
                raw = [r for r in rows if r["aspect_ratio_target"] == a and r["floor"] == floor and r["friction"] == mu]
                ax.plot([r["rolling_friction"] for r in raw], [r["angle_mean_deg"] for r in raw], ".",
                        color=col, ms=2, alpha=0.6)
        ax.set_title(f"a = {a:g} (N = {rows[0]['n_particles']})", fontsize=10)
        ax.set_xlabel(r"rolling friction $\mu_r$")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("flank angle (deg), 20-80 % of heap height")
    axes[0][-1].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def band_sensitivity(out_dirs: list, bands=((0.1, 0.9), (0.3, 0.7), (0.2, 0.6), (0.4, 0.8))) -> list:
    """Per (floor, a): the mean and largest change of the members' mean flank angle (deg) when
    the fit band (default 20-80 % of the heap height) is replaced by each of ``bands``,
    measured anew from the run files."""
    from granucol.analysis.deposit import final_deposit, flank_angles
    from granucol.io.runfile import RunFile
    diffs = {}
    for d in out_dirs:
        for rep_path in sorted((d / "members").glob("*.json")):
            h5 = rep_path.with_suffix(".h5")
            if not h5.exists():
                continue
            rep = json.loads(rep_path.read_text())
            import tomllib
            a = tomllib.loads(rep_path.with_suffix(".toml").read_text())["column"]["aspect_ratio"]
            with RunFile(h5) as run:
                dep = final_deposit(run)
            base = flank_angles(dep["x"], dep["h"])["mean"]
            key = (rep.get("floor", "flat"), a)
            for band in bands:
                diffs.setdefault(key + (band,), []).append(flank_angles(dep["x"], dep["h"], band)["mean"] - base)
    return [{"floor": k[0], "a": k[1], "band": k[2], "mean_change": float(np.mean(v)),
             "largest_change": float(np.max(np.abs(v))), "members": len(v)} for k, v in sorted(diffs.items())]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outputs", nargs="+", type=Path,
                    help="sweep output folders (holding members/), or a member table written by --csv")
    ap.add_argument("--csv", type=Path, help="write the member table here")
    ap.add_argument("--png", type=Path, help="write the figure here")
    ap.add_argument("--bands", action="store_true", help="also: the angles' change with the fit band")
    args = ap.parse_args(argv)
    rows = [r for d in args.outputs for r in (rows_of_table(d) if d.is_file() else rows_of(d))]
    if not rows:
        print(f"heap_table: no finished members in {', '.join(map(str, args.outputs))}", file=sys.stderr)
        return 2
    rows.sort(key=lambda r: (r["floor"], r["aspect_ratio_target"], r["friction"], r["rolling_friction"], r["seed"]))
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=COLUMNS, lineterminator="\n")
            w.writeheader()
            w.writerows(rows)
    if args.png:
        figure(rows, args.png)
    print("floor  a    mu    mu_r  seeds  angle(deg)  +/-95%  dof  flank_sd  H(d)  loose")
    for p in summary(rows):
        print(f"{p['floor']:<6} {p['a']:<4g} {p['mu']:<5g} {p['mu_r']:<5g} {p['seeds']:>5}  {p['angle']:>9.1f}  "
              f"{p['half95']:>6.1f}  {p['dof']:>3}  {p['flank_std']:>8.1f}  {p['height_d']:>4.1f}  {p['loose']:>5.0f}")
    for floor, a in sorted({(r["floor"], r["aspect_ratio_target"]) for r in rows}):
        sel = [r for r in rows if r["floor"] == floor and r["aspect_ratio_target"] == a]
        sd, dof = pooled_seed_std(sel)
        print(f"pooled seed-to-seed sd of one run's mean angle, {floor} floor, a = {a:g}: "
              f"{sd:.2f} deg ({dof} dof, {len(sel)} members); 95 % interval of a two-seed mean "
              f"± {stats.interval(0.0, sd / math.sqrt(2), dof)['half']:.2f} deg, of a difference of two "
              f"± {stats.interval(0.0, sd, dof)['half']:.2f} deg")
    if args.bands:
        for b in band_sensitivity(args.outputs):
            print(f"band {b['band'][0]:.0%}-{b['band'][1]:.0%} against 20%-80%, {b['floor']} floor, a = {b['a']:g}: "
                  f"mean change {b['mean_change']:+.2f} deg, largest {b['largest_change']:.2f} deg ({b['members']} members)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
