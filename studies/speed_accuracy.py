#!/usr/bin/env python3
"""Speed against accuracy (issue 6): the chart, the table and the recommended settings, from
the sweeps in configs/speed_accuracy/.

Run the sweeps first (all resumable; about 40 min of one core in all):
    granucol sweep configs/speed_accuracy/reference.toml      # dt = t_c/100, Verlet, paper kL, 3 seeds
    granucol sweep configs/speed_accuracy/grid.toml           # Verlet, dt = t_c/5 ... t_c/50
    granucol sweep configs/speed_accuracy/grid_stiffness.toml # kL* = 1e5, 1e4
    granucol sweep configs/speed_accuracy/grid_euler.toml     # symplectic Euler
then
    python studies/speed_accuracy.py [--out docs]

Every member is a 2000-disk column with a ~ 3, at friction 0.3 and 0.57, that prepares and
collapses itself with its own settings. For each it takes H_f/R0, R_f/R0 and the time of the
kinetic-energy peak (from frames 0.25 t* apart) and gives their error against the mean of the
three reference seeds of its friction; also the largest energy-balance error, the largest
overlap of the contacts left in the deposit (delta_max / d), the collapse cost in
particle-steps (N x steps, what the wall time is proportional to on an idle machine) and the
wall time (one numba thread, on the shared machine). The seed-to-seed standard deviation of
the reference is the noise floor: a grid error below it cannot be told from a change of seed.
Writes <out>/speed_accuracy.png, <out>/speed_accuracy.csv and prints the recommended rows.
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from granucol.analysis.stats import pooled_sd, t_two_sided  # noqa: E402

RUNS = ROOT / "sweep_runs"
GRIDS = ("speed_accuracy_grid", "speed_accuracy_grid_stiffness", "speed_accuracy_grid_euler",
         "speed_accuracy_grid_seeds")
DEPOSIT = ("final_height", "final_spread")
QUANTITIES = ("final_height", "final_spread", "kinetic_peak_time")
PAPER_STIFFNESS = 6.91e5
EXPLORATION_ERROR = 0.05
MAX_PUBLICATION_OVERLAP = 0.01   # d: beyond ~1 % bulk behaviour starts to depend on the stiffness


def members(directory: Path) -> list[dict]:
    """The finished members of a sweep: report numbers plus their settings."""
    from granucol.core.config import load_config
    from granucol.core.model import model_parameters
    from granucol.io.runfile import RunFile
    rows = []
    for js in sorted((directory / "members").glob("*.json")):
        rep = json.loads(js.read_text())
        cfg = load_config(js.with_suffix(".toml"))
        with RunFile(js.with_suffix(".h5")) as run:
            st = run.state()
            steps = run.attrs.get("steps")
        params = model_parameters(cfg)
        dmax = st.contact_history["delta_max"]
        overlap = max(float(dmax.max()) if dmax.size else 0.0,
                      float(st.wall_history["delta_max"].max()))
        n = int(rep["n_particles"])
        if steps is None:
            steps = int(round(rep["end_time"] / params.dt))
        rows.append({
            "name": js.stem, "friction": cfg.material.friction, "integrator": cfg.run.integrator,
            "stiffness": cfg.contact.stiffness, "dt_fraction": cfg.run.dt_fraction,
            "seed": cfg.run.seed, "n_particles": n,
            "final_height": rep["final_height"], "final_spread": rep["final_spread"],
            "kinetic_peak_time": rep["energy"]["kinetic_peak_time"],
            "balance_error_max": rep["energy"]["balance_error_max"],
            "max_overlap": overlap, "wall_seconds": rep["wall_seconds"],
            "arrested": rep["arrested"], "arrest_time": rep["arrest_time"],
            "steps_per_t": 1.0 / params.dt,
            "particle_steps_per_t": n / params.dt,
        })
    return rows


def pareto(points):
    """Indices of the points not beaten on both cost and error (lower is better)."""
    order = sorted(range(len(points)), key=lambda k: (points[k][0], points[k][1]))
    front, best = [], np.inf
    for k in order:
        if points[k][1] < best:
            front.append(k)
            best = points[k][1]
    return front


def setting(r) -> tuple:
    return (r["integrator"], r["stiffness"], r["dt_fraction"])


def label(s) -> str:
    integ, k, f = s
    return f"{integ}, kL* = {k:.3g}, dt = t_c/{1 / f:.3g}"


def reference_stats(ref: list[dict], grid: list[dict]) -> dict:
    """{friction: {quantity: (reference mean, relative seed std)}, 'n': reference seeds}. The
    std pools the seed-to-seed spread of the reference and of every grid setting run with
    several seeds (deviations from each group's own mean), relative to the reference mean."""
    out = {}
    for mu in sorted({r["friction"] for r in ref}):
        sel = [r for r in ref if r["friction"] == mu]
        groups = [sel] + [g for g in group_settings([r for r in grid if r["friction"] == mu]).values()
                          if len(g) > 1]
        out[mu] = {"n": len(sel)}
        for q in QUANTITIES:
            mean = float(np.mean([r[q] for r in sel]))
            sd, dof = pooled_sd([[r[q] for r in g] for g in groups])
            out[mu][q] = (mean, sd / abs(mean))
        out[mu]["dof"] = dof
    return out


def group_settings(rows: list[dict]) -> dict:
    """{(friction, integrator, stiffness, dt_fraction): [members]}."""
    groups = {}
    for r in rows:
        groups.setdefault((r["friction"],) + setting(r), []).append(r)
    return groups


def settings_table(grid: list[dict], stats: dict) -> list[dict]:
    """One row per setting and friction: the bias of its seed mean against the reference mean
    (relative), the bias's standard error from the pooled seed noise, the worst overlap and
    energy-balance error, and the cost against Verlet at t_c/50 with the paper's stiffness."""
    # steps per t* of Verlet at t_c/50 with the paper's stiffness (1/t_c = steps_per_t * dt_fraction)
    base_steps = next((r["steps_per_t"] * r["dt_fraction"] / 0.02 for r in grid
                       if r["stiffness"] == PAPER_STIFFNESS), float("nan"))
    rows = []
    for (mu, integ, k, f), rs in sorted(group_settings(grid).items()):
        st = stats[mu]
        row = {"friction": mu, "integrator": integ, "stiffness": k, "dt_fraction": f,
               "seeds": len(rs), "steps_per_t": rs[0]["steps_per_t"],
               "max_overlap": max(r["max_overlap"] for r in rs),
               "balance_error_max": max(r["balance_error_max"] for r in rs),
               "arrested": all(r["arrested"] for r in rs)}
        row["speedup_vs_dt_1_50"] = base_steps / row["steps_per_t"]
        for q in QUANTITIES:
            mean_ref, sigma = st[q]
            row[f"bias_{q}"] = (float(np.mean([r[q] for r in rs])) - mean_ref) / mean_ref
            row[f"bias_{q}_se"] = sigma * np.sqrt(1.0 / len(rs) + 1.0 / st["n"])
        row["bias_dof"] = st["dof"]   # of the pooled seed noise behind every bias_*_se
        row["bias"] = max(abs(row[f"bias_{q}"]) for q in DEPOSIT)
        # beyond its 95 % t interval (the quantile of the pooled noise's dof)
        row["significant"] = any(abs(row[f"bias_{q}"]) > t_two_sided(st["dof"]) * row[f"bias_{q}_se"]
                                 for q in DEPOSIT)
        rows.append(row)
    return rows


def recommend(table: list[dict]) -> dict:
    """The cheapest setting, among those run with at least 3 seeds at every friction, whose
    seed-mean H_f/R0 and R_f/R0 are within 2 standard errors of the reference means (no bias
    the noise can tell) with deposit overlaps below 1 % of d ('publication'), or within 5 %
    ('exploration')."""
    frictions = {r["friction"] for r in table}
    by = {}
    for r in table:
        by.setdefault((r["integrator"], r["stiffness"], r["dt_fraction"]), []).append(r)
    out = {}
    for name in ("publication", "exploration"):
        ok = []
        for s, rs in by.items():
            if {r["friction"] for r in rs} != frictions or min(r["seeds"] for r in rs) < 3:
                continue
            if name == "publication":
                good = all(not r["significant"] and r["max_overlap"] <= MAX_PUBLICATION_OVERLAP
                           and r["arrested"] for r in rs)
            else:
                good = all(r["bias"] <= EXPLORATION_ERROR and r["arrested"] for r in rs)
            if good:
                ok.append((rs[0]["steps_per_t"], s))
        if ok:
            out[name] = min(ok)[1]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default=str(RUNS), help="folder holding the sweeps' outputs")
    ap.add_argument("--out", default=str(ROOT / "docs"))
    ap.add_argument("--quick", action="store_true", help="from the sweeps' --quick variants")
    args = ap.parse_args(argv)
    runs = Path(args.runs)
    sfx = "_quick" if args.quick else ""
    ref = members(runs / ("speed_accuracy_reference" + sfx))
    grid = [r for g in GRIDS for r in members(runs / (g + sfx))]
    if not ref or not grid:
        sys.exit("run the reference and grid sweeps first (see the docstring)")
    stats = reference_stats(ref, grid)
    for r in grid + ref:
        st = stats[r["friction"]]
        for q in QUANTITIES:
            r[f"error_{q}"] = abs(r[q] - st[q][0]) / abs(st[q][0])
        r["error"] = max(r["error_final_height"], r["error_final_spread"])
    base = {r["friction"]: r for r in grid
            if setting(r) == ("verlet", PAPER_STIFFNESS, 0.02)}
    for r in grid:
        b = base.get(r["friction"])
        r["speedup_vs_dt_1_50"] = b["steps_per_t"] / r["steps_per_t"] if b else float("nan")
        r["wall_speedup_vs_dt_1_50"] = b["wall_seconds"] / r["wall_seconds"] if b else float("nan")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fields = ["name", "friction", "integrator", "stiffness", "dt_fraction", "seed", "n_particles",
              "steps_per_t", "wall_seconds", "speedup_vs_dt_1_50", "wall_speedup_vs_dt_1_50",
              "final_height", "final_spread", "kinetic_peak_time", "error_final_height",
              "error_final_spread", "error_kinetic_peak_time", "balance_error_max", "max_overlap",
              "arrested", "arrest_time"]
    with open(out / "speed_accuracy.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in sorted(ref, key=lambda r: (r["friction"], r["seed"])):
            w.writerow({**r, "name": "reference/" + r["name"]})
        for r in sorted(grid, key=lambda r: (r["friction"], r["integrator"], -r["stiffness"], -r["dt_fraction"])):
            w.writerow(r)

    table = settings_table(grid, stats)
    tfields = ["friction", "integrator", "stiffness", "dt_fraction", "seeds", "steps_per_t",
               "speedup_vs_dt_1_50", "bias_final_height", "bias_final_height_se", "bias_final_spread",
               "bias_final_spread_se", "bias_kinetic_peak_time", "bias_kinetic_peak_time_se", "bias_dof",
               "significant", "max_overlap", "balance_error_max", "arrested"]
    with open(out / "speed_accuracy_settings.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=tfields, extrasaction="ignore")
        w.writeheader()
        w.writerows(table)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    styles = {("verlet", 6.91e5): ("o", "C0"), ("verlet", 1.0e5): ("s", "C1"),
              ("verlet", 1.0e4): ("^", "C2"), ("euler", 6.91e5): ("D", "C3")}
    for ax, mu in zip(axes[0], sorted(stats)):
        sel = [r for r in table if r["friction"] == mu]
        n_disks = next((r["n_particles"] for r in grid if r["friction"] == mu), 0)
        for (integ, k), (mk, col) in styles.items():
            line = sorted([r for r in sel if r["integrator"] == integ and r["stiffness"] == k],
                          key=lambda r: r["steps_per_t"])
            if not line:
                continue
            x = [n_disks * r["steps_per_t"] for r in line]
            y = [max(r["bias"], 1e-4) for r in line]
            ax.plot(x, y, "-", color=col, lw=0.8)
            for r, xi, yi in zip(line, x, y):
                ax.plot([xi], [yi], mk, color=col, mfc=col if r["seeds"] >= 3 else "none")
                ax.annotate(f"1/{1 / r['dt_fraction']:.0f}" + (f" ({r['seeds']})" if r["seeds"] > 1 else ""),
                            (xi, yi), fontsize=6, xytext=(3, 3), textcoords="offset points")
            ax.plot([], [], mk, color=col, mfc="none", label=f"{integ}, kL* = {k:.3g}")
        pts = [(n_disks * r["steps_per_t"], max(r["bias"], 1e-4)) for r in sel]
        front = sorted(pareto(pts), key=lambda k: pts[k][0])
        ax.plot([pts[k][0] for k in front], [pts[k][1] for k in front], "k:", lw=1, label="Pareto front")
        one = max(stats[mu]["final_height"][1], stats[mu]["final_spread"][1]) * np.sqrt(1 + 1 / stats[mu]["n"])
        three = one * np.sqrt((1 / 3 + 1 / stats[mu]["n"]) / (1 + 1 / stats[mu]["n"]))
        ax.axhspan(1e-4, 2 * one, color="0.92", zorder=0, label=f"2 std of seed noise, one run ({2 * one:.1%})")
        ax.axhspan(1e-4, 2 * three, color="0.8", zorder=0, label=f"... mean of 3 seeds ({2 * three:.1%})")
        ax.axhline(EXPLORATION_ERROR, color="0.5", ls="--", lw=0.8)
        ax.set(xscale="log", yscale="log", xlabel="cost: particle-steps per t* (N / dt)",
               ylabel="deposit bias (worst of H_f/R0, R_f/R0)", ylim=(1e-3, 0.5),
               title=f"N = {n_disks}, a = 3, mu = {mu:g}: labels dt/t_c (seeds)", )
        ax.legend(fontsize=6, loc="lower left")
    def by_dt():
        """(marker, colour, label, members sorted by dt) per integrator and stiffness."""
        for (integ, k), (mk, col) in styles.items():
            line = sorted([r for r in grid if r["integrator"] == integ and r["stiffness"] == k],
                          key=lambda r: r["dt_fraction"])
            if line:
                yield mk, col, f"{integ}, kL* = {k:.3g}", line

    ax = axes[1][0]
    for mk, col, name, line in by_dt():
        ax.plot([r["dt_fraction"] for r in line], [r["max_overlap"] for r in line], mk,
                color=col, mfc="none", label=name)
    ax.axhline(0.01, color="0.5", ls="--", lw=0.8)
    ax.set(xscale="log", yscale="log", xlabel="dt / t_c", ylabel="largest deposit overlap / d",
           title="Overlaps left in the deposits (both frictions)")
    ax.legend(fontsize=7)
    ax = axes[1][1]
    for mk, col, name, line in by_dt():
        ax.plot([r["dt_fraction"] for r in line], [r["balance_error_max"] for r in line], mk,
                color=col, mfc="none", label=name)
        ax.plot([r["dt_fraction"] for r in line], [max(r["error_kinetic_peak_time"], 1e-4) for r in line],
                mk, color=col, alpha=0.35)
    ax.set(xscale="log", yscale="log", xlabel="dt / t_c",
           ylabel="energy-balance error / E0; KE-peak time error",
           title="Energy balance (open), KE-peak time error (faint)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "speed_accuracy.png", dpi=100)

    for mu in sorted(stats):
        s = stats[mu]
        print(f"reference mu = {mu:g} ({s['n']} seeds): " + ", ".join(
            f"{q} {s[q][0]:.3f} (pooled seed std {s[q][1]:.1%}, {s['dof']} dof)" for q in QUANTITIES))
    print(f"{'member':44s} {'steps/t*':>9s} {'wall s':>7s} {'H_f err':>8s} {'R_f err':>8s} "
          f"{'t_pk err':>8s} {'balance':>8s} {'ovl/d':>8s}")
    for r in sorted(grid, key=lambda r: (r["friction"], r["integrator"], -r["stiffness"], -r["dt_fraction"])):
        print(f"mu{r['friction']:g} {label(setting(r)):39s} {r['steps_per_t']:9.0f} {r['wall_seconds']:7.1f} "
              f"{r['error_final_height']:8.1%} {r['error_final_spread']:8.1%} "
              f"{r['error_kinetic_peak_time']:8.1%} {r['balance_error_max']:8.1e} {r['max_overlap']:8.2e}")
    print(f"\n{'setting':44s} {'seeds':>5s} {'speed-up':>8s} {'H_f bias':>15s} {'R_f bias':>15s} {'ovl/d':>8s}")
    for r in table:
        print(f"mu{r['friction']:g} {label(setting(r)):39s} {r['seeds']:5d} {r['speedup_vs_dt_1_50']:8.2f} "
              f"{r['bias_final_height']:+7.1%} ± {r['bias_final_height_se']:4.1%} "
              f"{r['bias_final_spread']:+7.1%} ± {r['bias_final_spread_se']:4.1%} {r['max_overlap']:8.2e}"
              + (f"  (beyond its 95 % interval, {r['bias_dof']} dof)" if r["significant"] else ""))
    for name, s in recommend(table).items():
        rs = [r for r in table if setting(r) == s]
        print(f"{name}: {label(s)}: {rs[0]['speedup_vs_dt_1_50']:.2f}x fewer steps per t* than Verlet "
              f"at t_c/50 with the paper's stiffness; bias " + ", ".join(
                  f"H_f {r['bias_final_height']:+.1%}, R_f {r['bias_final_spread']:+.1%} at mu = {r['friction']:g}"
                  for r in rs))
    print(f"wrote {out / 'speed_accuracy.png'}, {out / 'speed_accuracy.csv'} and {out / 'speed_accuracy_settings.csv'}")


if __name__ == "__main__":
    main()
