"""The angle-of-repose study (docs/repose.md): run the poured heaps of configs/repose/*.toml,
then their table and figure.

    python studies/repose_study.py run configs/repose/grid.toml [more sweep files] [--rows docs/repose/repose.csv] [--stop-at 00:50]
    python studies/repose_study.py table [--out docs/repose] [--rows docs/repose/repose.csv]

``run`` writes every member's config as ``granucol sweep`` does and runs the members one after
another in this process (granucol.study.sweep.member_main: collapse with resume, then the
report <name>.json), so that the kernels are loaded once, not once per member; a member that
is finished is skipped, so running the command again continues the study (one member at a
time: run it with NUMBA_NUM_THREADS=1). With ``--rows repose.csv`` a member whose row is in that
table (the committed one) counts as finished too, with the row's angle, so that the study
continues from a table whose run files are gone. The order is the study's priority: the sweep
files in the order given; within a file the settings (the varied keys but the seed) in the
file's order, the first setting run until its interval is below TARGET_DEG (or its seeds run
out), then every setting to MIN_SEEDS seeds, then more seeds where an interval is still
TARGET_DEG or wider or rests on fewer than MIN_AT_TARGET heaps, the fewest seeds first.
``--stop-at HH:MM`` (UTC) starts no member after then; ``--first-only`` runs the first setting
of each file alone (a study's priority member first).

``table`` reads every member report of the sweeps under sweep_runs/ (``--runs``) and writes
``repose.csv`` (one row per heap), ``repose_summary.csv`` (per study and setting: seeds, mean
angle, its 95 % Student-t interval with its degrees of freedom n - 1, the seed standard
deviation, and over the heaps held 100 t* the hold's largest |drift| and flank creep) and
``repose.png``; with ``--rows`` the rows of a repose.csv written before (the committed one) are
kept as they are and the member reports add the heaps that table does not have.

The interval of a setting is mean +/- t(0.975, n - 1) s / sqrt(n) over its heaps, one value per
heap (the mean of its two flanks: the two flanks of one heap are not independent), from the
statistics module granucol.analysis.stats (mean_interval), as every study's.
"""
from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = ["grid", "size", "source_width", "source_narrow", "drop_height"]   # configs/repose/<name>.toml
TARGET_DEG = 1.0     # each angle's 95 % half-interval should be below this
MIN_SEEDS = 8        # every setting gets this many heaps before any gets more
MIN_AT_TARGET = 20   # an interval counts as below TARGET_DEG only from this many heaps: the seed sd of
                     # a few heaps can be low by chance (8 heaps gave 0.75 deg where 35 give 2-3 deg)
HOLD_CHECKED = 99.0  # t*: heaps held this long after they stopped enter the stationarity columns


def interval(values) -> dict:
    """{"n", "mean", "sd", "half" (95 % half-width t s / sqrt(n)), "dof" (n - 1)} of the finite
    values (granucol.analysis.stats.mean_interval); sd, half and dof None below two values."""
    from granucol.analysis.stats import mean_interval
    iv = mean_interval(values)
    ok = iv["half"] is not None
    return {"n": iv["n"], "mean": iv["mean"], "sd": iv["sd"], "half": iv["half"],
            "dof": iv["dof"] if ok else None}


def _setting(m) -> tuple:
    return tuple((k, v) for k, v in m.values.items() if k != "run.seed")


def _angle(m):
    """The mean angle of repose (deg) of a finished member, None when it has none."""
    try:
        rep = json.loads(m.report_path.read_text())
    except (OSError, ValueError):
        return None
    a = rep.get("repose_angle_deg") or {}
    return a.get("mean")


def next_member(members: list, done: dict = None):
    """The next unfinished member in the study's priority order (module docstring), or None.
    ``done``: member name -> angle of heaps that count as finished without their files (the
    rows of a committed table)."""
    done = done or {}

    def finished(m):
        return getattr(m, "name", None) in done or m.finished()

    def angle(m):
        name = getattr(m, "name", None)
        return done[name] if name in done else _angle(m)
    settings = {}
    for m in members:
        settings.setdefault(_setting(m), []).append(m)
    order = list(settings)

    def todo(s):
        return [m for m in settings[s] if not finished(m)]

    def state(s):
        return interval([angle(m) for m in settings[s] if finished(m)])
    first = order[0]
    st = state(first)
    if todo(first) and (st["n"] < MIN_SEEDS or st["half"] is None or st["half"] >= TARGET_DEG):
        return todo(first)[0]
    for s in order:
        if todo(s) and state(s)["n"] < MIN_SEEDS:
            return todo(s)[0]
    wide = [(state(s)["n"], i, s) for i, s in enumerate(order)
            if todo(s) and (state(s)["half"] is None or state(s)["half"] >= TARGET_DEG
                            or state(s)["n"] < MIN_AT_TARGET)]
    return todo(min(wide)[2])[0] if wide else None


def run(paths: list, stop_at: str = None, first_only: bool = False, rows_csv: Path = None) -> int:
    from granucol.study.sweep import load_sweep, member_main, write_members
    committed = read_rows(rows_csv) if rows_csv else []
    stop = None
    if stop_at:
        hh, mm = map(int, stop_at.split(":"))
        now = dt.datetime.now(dt.timezone.utc)
        stop = now.replace(hour=hh, minute=mm, second=0, microsecond=0)
        if stop < now - dt.timedelta(hours=12):
            stop += dt.timedelta(days=1)
    status = 0
    for path in paths:
        sw = load_sweep(path)
        write_members(sw)
        study = sw.name.removeprefix("repose_")
        done = {r["name"]: r["angle_mean_deg"] for r in committed if r["study"] == study}
        if done:
            print(f"{sw.name}: {sum(m.name in done for m in sw.members)} members counted done from {rows_csv}", flush=True)
        while True:
            if stop and dt.datetime.now(dt.timezone.utc) >= stop:
                print(f"stop time {stop_at} reached; run the same command again to continue", flush=True)
                return status
            m = next_member(sw.members, done)
            if m is None or (first_only and _setting(m) != _setting(sw.members[0])):
                break
            t0 = dt.datetime.now(dt.timezone.utc)
            code = member_main([str(m.toml)])
            secs = (dt.datetime.now(dt.timezone.utc) - t0).total_seconds()
            print(f"{sw.name} {m.name}: exit {code}, {secs:.1f} s, angle {_angle(m)}", flush=True)
            if code:
                status = 1
                m.failed_path.write_text(f"exit status {code}\n")
    return status


COLUMNS = ["study", "name", "n_particles", "friction", "rolling_friction", "source_width", "drop_height",
           "interval", "batch", "backed_up_batches", "seed", "angle_left_deg", "angle_right_deg", "angle_mean_deg", "band_lo_d", "band_hi_d",
           "heap_height_d", "hold_time", "drift_deg", "flank_disks", "flank_creep_max_d",
           "flank_creep_median_d", "loose_particles", "arrested", "arrest_time", "wall_seconds"]


def rows_of(study: str, runs: Path = None) -> list:
    import tomllib
    rows = []
    out = (runs or ROOT / "sweep_runs") / f"repose_{study}" / "members"
    for rep_path in sorted(out.glob("*.json")):
        toml = rep_path.with_suffix(".toml")
        if not toml.exists():
            continue
        rep, cfg = json.loads(rep_path.read_text()), tomllib.loads(toml.read_text())
        a, r = rep.get("repose_angle_deg"), rep.get("repose")
        if not a or not r:
            continue
        pour = cfg.get("pour", {})
        rows.append({"study": study, "name": rep_path.stem, "n_particles": rep["n_particles"],
                     "friction": rep["friction"], "rolling_friction": rep["physics"]["rolling_friction"],
                     "source_width": pour.get("source_width", 4.0), "drop_height": pour.get("drop_height", 2.0),
                     "interval": pour.get("interval", 4.0), "batch": pour.get("batch", 8),
                     "backed_up_batches": r.get("backed_up_batches"), "seed": cfg.get("run", {}).get("seed", 1),
                     "angle_left_deg": a["left"], "angle_right_deg": a["right"], "angle_mean_deg": a["mean"],
                     "band_lo_d": r["band_lo_d"], "band_hi_d": r["band_hi_d"], "heap_height_d": r["heap_height_d"],
                     "hold_time": r["hold_time"], "drift_deg": r["drift_deg"], "flank_disks": r["flank_disks"],
                     "flank_creep_max_d": r["flank_creep_max"], "flank_creep_median_d": r["flank_creep_median"],
                     "loose_particles": rep["loose_particles"], "arrested": rep["arrested"],
                     "arrest_time": rep["arrest_time"], "wall_seconds": rep["wall_seconds"]})
    return rows


KEYS = {"grid": ("friction", "rolling_friction"), "size": ("n_particles",),
        "source_width": ("source_width",), "source_narrow": ("source_width", "batch"),
        "drop_height": ("drop_height",)}
SUMMARY = ["study", "setting", "n_particles", "friction", "rolling_friction", "source_width", "drop_height",
           "interval", "batch", "backed_up_mean", "heaps", "angle_mean_deg", "ci95_half_deg", "dof", "seed_sd_deg", "heap_height_d",
           "heaps_held_100", "max_abs_drift_deg", "max_flank_creep_d", "held_min_t", "loose_mean"]


def summarise(rows: list) -> list:
    out = []
    for study, keys in KEYS.items():
        groups = {}
        for r in rows:
            if r["study"] == study:
                groups.setdefault(tuple(r[k] for k in keys), []).append(r)
        for key in sorted(groups):
            g = groups[key]
            iv = interval(r["angle_mean_deg"] for r in g)
            long = [r for r in g if r["hold_time"] is not None and r["hold_time"] >= HOLD_CHECKED]
            drift = [abs(r["drift_deg"]) for r in long]
            creep = [r["flank_creep_max_d"] for r in long]
            held = [r["hold_time"] for r in g if r["hold_time"] is not None]
            first = g[0]
            out.append({"study": study, "setting": ", ".join(f"{k} = {v:g}" for k, v in zip(keys, key)),
                        **{k: first[k] for k in ("n_particles", "friction", "rolling_friction", "source_width",
                                                 "drop_height", "interval", "batch")},
                        "backed_up_mean": (sum(r["backed_up_batches"] for r in g) / len(g)
                                           if all(r["backed_up_batches"] is not None for r in g) else None),
                        "heaps": iv["n"], "angle_mean_deg": iv["mean"], "ci95_half_deg": iv["half"],
                        "dof": iv["dof"], "seed_sd_deg": iv["sd"],
                        "heap_height_d": sum(r["heap_height_d"] for r in g) / len(g),
                        "max_abs_drift_deg": max(drift) if drift else None,
                        "max_flank_creep_d": max(creep) if creep else None,
                        "held_min_t": min(held) if held else None, "heaps_held_100": len(long),
                        "loose_mean": sum(r["loose_particles"] for r in g) / len(g)})
    return out


def _write(path: Path, header: list, rows: list):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow(["" if r.get(k) is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k])
                        for k in header])


def figure(summary: list, path: Path):
    """Left: the angle against mu_r for each mu (grid), with the 2D references; middle: against
    N; right: against the source's width and the drop height. Error bars: 95 % intervals."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), sharey=True)
    ax = axes[0]
    for mu, marker in ((0.3, "o"), (0.5, "s"), (0.57, "^")):
        g = sorted((s for s in summary if s["study"] == "grid" and s["friction"] == mu),
                   key=lambda s: s["rolling_friction"])
        if g:
            ax.errorbar([s["rolling_friction"] for s in g], [s["angle_mean_deg"] for s in g],
                        yerr=[s["ci95_half_deg"] or 0 for s in g], marker=marker, capsize=3, label=f"μ = {mu:g}")
    ax.axhline(15.0, color="grey", ls="--", lw=1)
    ax.text(0.0, 15.3, "Deboeuf et al. θr ≈ 15° (μ = 0.5, μr = 0)", fontsize=7, color="grey")
    ax.axhline(22.0, color="grey", ls=":", lw=1)
    ax.text(0.0, 22.3, "critical state 22° (μ = 0.53)", fontsize=7, color="grey")
    ax.set_xlabel("rolling resistance μr")
    ax.set_ylabel("angle of repose (deg), 20–80 % of heap height")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    ref = [s for s in summary if s["study"] == "size" and s["n_particles"] == 400]   # w = 4 d, drop 2 d
    ax = axes[1]
    g = sorted((s for s in summary if s["study"] == "size"), key=lambda s: s["n_particles"])
    if g:
        ax.errorbar([s["n_particles"] for s in g], [s["angle_mean_deg"] for s in g],
                    yerr=[s["ci95_half_deg"] or 0 for s in g], marker="o", capsize=3)
        ax.set_xscale("log")
        ax.set_xticks([s["n_particles"] for s in g])
        ax.set_xticklabels([f"{s['n_particles']:g}" for s in g])
        ax.minorticks_off()
    ax.set_xlabel("disks poured N")
    ax = axes[2]
    for study, key, marker, label in (("source_width", "source_width", "o", "source width (d), 8 per batch"),
                                      ("source_narrow", "source_width", "D", "source width 2 d, 4 per batch"),
                                      ("drop_height", "drop_height", "s", "drop height (d)")):
        g = sorted([s for s in summary if s["study"] == study] + (ref if study != "source_narrow" else []),
                   key=lambda s: s[key])
        if any(s["study"] == study for s in g):
            ax.errorbar([s[key] for s in g], [s["angle_mean_deg"] for s in g],
                        yerr=[s["ci95_half_deg"] or 0 for s in g], marker=marker, capsize=3,
                        ls="-" if study != "source_narrow" else "none", label=label)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    ax.set_xlabel("source width or drop height (d)")
    axes[1].set_title("μ = 0.5, μr = 0, source 4 d, drop 2 d", fontsize=9)
    axes[2].set_title("μ = 0.5, μr = 0, N = 400 (drop 8 d: a batch every 6 t*)", fontsize=9)
    axes[0].set_title("glued floor, N = 400, source 4 d, drop 2 d", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def read_rows(path: Path) -> list:
    """The per-heap rows of a repose.csv written by ``table`` (numbers as numbers)."""
    def value(k, v):
        if v == "":
            return None
        if k in ("study", "name"):
            return v
        if k == "arrested":
            return v == "True"
        return float(v)
    with open(path, newline="") as fh:
        return [{k: value(k, v) for k, v in r.items()} for r in csv.DictReader(fh)]


def merged_rows(rows_csv: Path = None, runs: Path = None) -> list:
    """The rows of ``rows_csv`` as they are, and those of the member reports under ``runs`` whose
    heap (study, name) it does not have; by study (KEYS' order), then name."""
    rows = read_rows(rows_csv) if rows_csv else []
    have = {(r["study"], r["name"]) for r in rows}
    rows += [r for study in KEYS for r in rows_of(study, runs) if (study, r["name"]) not in have]
    order = list(KEYS)
    return sorted(rows, key=lambda r: (order.index(r["study"]), r["name"]))


def table(out: Path, rows_csv: Path = None, runs: Path = None):
    rows = merged_rows(rows_csv, runs)
    out.mkdir(parents=True, exist_ok=True)
    _write(out / "repose.csv", COLUMNS, rows)
    summary = summarise(rows)
    _write(out / "repose_summary.csv", SUMMARY, summary)
    figure(summary, out / "repose.png")
    for s in summary:
        half = "-" if s["ci95_half_deg"] is None else f"{s['ci95_half_deg']:.2f}"
        print(f"{s['study']:<13} {s['setting']:<40} n = {s['heaps']:>2}  {s['angle_mean_deg']:6.2f} +/- {half} "
              f"(dof {s['dof']})  sd {s['seed_sd_deg'] or float('nan'):.2f}  |drift| <= "
              f"{s['max_abs_drift_deg'] or 0:.3g}  creep <= {s['max_flank_creep_d'] or 0:.3g} d")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("sweeps", nargs="+")
    r.add_argument("--stop-at", help="HH:MM UTC: start no member after then")
    r.add_argument("--first-only", action="store_true", help="run the first setting of each file only")
    r.add_argument("--rows", help="a repose.csv whose heaps count as finished (the committed table)")
    t = sub.add_parser("table")
    t.add_argument("--out", default=str(ROOT / "docs" / "repose"))
    t.add_argument("--rows", help="a repose.csv whose rows are kept; the member reports add the heaps it lacks")
    t.add_argument("--runs", default=str(ROOT / "sweep_runs"), help="the sweeps' output folder (sweep_runs/)")
    a = ap.parse_args(argv)
    if a.cmd == "run":
        return run(a.sweeps, a.stop_at, a.first_only, Path(a.rows) if a.rows else None)
    table(Path(a.out), Path(a.rows) if a.rows else None, Path(a.runs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
