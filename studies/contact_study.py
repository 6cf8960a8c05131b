"""Issue 14's study of the contact properties: one table and the laws of every setting.

Reads the finished members of the study's sweep files (configs/contact_properties/*.toml) and
of the paper's fast sweep (its mu_r = 0 flat-floor members, the baseline), and writes

    docs/contact_properties/results.csv       every member: the columns of
                                               docs/reproduction/results.csv, then the varied
                                               keys (contact.rolling_friction, floor.kind,
                                               column.half_width)
    docs/contact_properties/dissipation.csv   every member: the booked losses by channel
                                               (hysteresis, friction, rolling; in E0)
    docs/contact_properties/width.csv         per setting and a with members at R0 = 18 and
                                               36 d: the deposit's height and runout at both,
                                               their ratio and difference in standard errors
    docs/contact_properties/laws.csv          per setting (floor, mu_r, mu, R0): a_crit and b
                                               (piecewise fit, bootstrap), the runout law (a
                                               broken power law: prefactor, exponents below
                                               and above its crossover), loose disks, arrest
                                               time, dissipation split, members not arrested
    docs/contact_properties/*.png             a_crit and b against mu_r; the runout laws

Settings are compared with the surface measures (README "Outputs": H0 and H_f from the same
window, the 99 % mass edge) over arrested members; a member that did not arrest is counted and
named, not fitted.

    python studies/contact_study.py \
        configs/zenit2005/sweep_fast.toml=PATH configs/contact_properties/rolling.toml ...
(``FILE=DIR``: the sweep's output folder is DIR instead of the one its file names.) Members
whose run files are gone come from the committed tables of an earlier run, ``--previous
docs/contact_properties``; a member finished in a sweep folder replaces its row there.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import tomllib
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from granucol.analysis import fit  # noqa: E402
from granucol.study import sweep as sweeps  # noqa: E402

OUT = ROOT / "docs" / "contact_properties"
VARIED = ("contact.rolling_friction", "floor.kind", "column.half_width")
DEFAULTS = {"contact.rolling_friction": 0.0, "floor.kind": "flat", "column.half_width": 18.0}
BASELINE_A = (0.3, 0.5, 0.8, 1.5, 3.0, 5.0, 8.0, 15.0)   # the study's aspect ratios
BASELINE_SEEDS = (1, 2)


def member_settings(text: str) -> dict:
    """The varied keys of a member, from its config text (defaults where it has none)."""
    cfg = tomllib.loads(text)
    out = {}
    for key in VARIED:
        table, name = key.split(".")
        out[key] = cfg.get(table, {}).get(name, DEFAULTS[key])
    return out


def load_members(spec: str) -> list:
    """(row, report) of every finished member of a sweep ``FILE[=OUTPUT_DIR]``."""
    path, _, where = spec.partition("=")
    sw = sweeps.load_sweep(Path(path), output=Path(where) if where else None)
    out = []
    baseline = Path(path).name == "sweep_fast.toml"
    for m in sw.members:
        if not m.finished():
            continue
        rep = json.loads(m.report_path.read_text())
        row = sweeps.member_row(m, rep)
        row.update(member_settings(m.text))
        if baseline and (row["seed"] not in BASELINE_SEEDS
                         or round(row["aspect_ratio_target"], 6) not in BASELINE_A):
            continue
        out.append((row, rep))
    return out


def load_table(spec: str) -> list:
    """(row, None) of every row of a results table ``CSV[:key=value,...]`` (a sweep's committed
    table whose run files are gone; the keys set the varied values its rows lack), typed as
    member_row's."""
    path, _, sets = spec.partition(":")
    fixed = dict(DEFAULTS)
    for item in filter(None, sets.split(",")):
        k, _, v = item.partition("=")
        fixed[k] = v if k == "floor.kind" else float(v)
    out = []
    for raw in csv.DictReader(open(path)):
        row = {}
        for k, v in raw.items():
            if v in ("True", "False"):
                row[k] = v == "True"
            else:
                try:
                    row[k] = None if v == "" else int(v) if v.lstrip("-").isdigit() else float(v)
                except ValueError:
                    row[k] = v
        row["arrested"] = bool(row.get("arrested"))
        for k, v in fixed.items():
            row.setdefault(k, v)
        out.append((row, None))
    return out


def load_previous(folder: str) -> list:
    """(row, report) of every member of an earlier run of this script (its results.csv and
    dissipation.csv in ``folder``): the members whose run files are gone. The report holds only
    what setting_laws reads of one (the booked losses)."""
    folder = Path(folder)
    losses = {}
    for raw in csv.DictReader(open(folder / "dissipation.csv")):
        key = (raw["name"],) + tuple(str(raw[k]) for k in VARIED)
        losses[key] = {k: float(raw[k]) for k in ("dissipated", "dissipated_hysteresis",
                                                  "dissipated_friction", "dissipated_rolling")}
    out = []
    for row, _ in load_table(str(folder / "results.csv")):
        key = (row["name"],) + tuple(str(row[k]) for k in VARIED)
        out.append((row, {"energy": losses[key]}))
    return out


def member_key(row: dict) -> tuple:
    """What tells members apart across sweeps: the name and the varied keys."""
    return (row["name"], float(row["contact.rolling_friction"]), row["floor.kind"],
            float(row["column.half_width"]))


def width_comparison(members: list) -> list:
    """Per (floor, mu_r, mu, a) with members at both R0 = 18 and 36 d: the means of the surface
    height H_f/R0 and the mass-edge runout (R_99 - R0)/R0 (the classic H_f and runout when a
    table lacks them) and their difference in units of its standard error (pooled seed
    deviation of the setting)."""
    groups = defaultdict(lambda: defaultdict(list))
    for row, _ in members:
        if not row["arrested"]:
            continue
        key = (row["floor.kind"], float(row["contact.rolling_friction"]), float(row["friction"]),
               round(float(row["aspect_ratio_target"]), 6))
        groups[key][float(row["column.half_width"])].append(row)
    out = []
    for key, by_r0 in sorted(groups.items()):
        if not (18.0 in by_r0 and 36.0 in by_r0):
            continue
        both = by_r0[18.0] + by_r0[36.0]
        surface = all(r.get("final_height_surface") is not None for r in both)
        res = {"floor": key[0], "rolling_friction": key[1], "friction": key[2], "aspect_ratio": key[3],
               "measures": "surface" if surface else "classic"}
        cols = (("height", "final_height_surface"), ("runout", "runout_mass99")) if surface else \
            (("height", "final_height"), ("runout", "runout"))     # a table without them
        for q, col in cols:
            a18 = np.array([r[col] for r in by_r0[18.0]], float)
            a36 = np.array([r[col] for r in by_r0[36.0]], float)
            var = [x.var(ddof=1) for x in (a18, a36) if x.size > 1]
            sd = math.sqrt(np.mean(var)) if var else math.nan
            se = sd * math.sqrt(1 / a18.size + 1 / a36.size)
            res.update({f"{q}_18": float(a18.mean()), f"{q}_36": float(a36.mean()),
                        f"{q}_ratio": float(a36.mean() / a18.mean()),
                        f"{q}_diff_se": float((a36.mean() - a18.mean()) / se) if se > 0 else math.nan,
                        "seeds": f"{a18.size}/{a36.size}"})
        out.append(res)
    return out


def broken_power_law(a, y, target, n_boot: int = 200, seed: int = 0) -> dict:
    """y = c a^b1 below a crossover a_x, continuous with slope b2 above it; least squares in
    log-log over a grid of a_x with at least three of the sweep's aspect ratios (``target``,
    one per member: the measured a differ between seeds) on each side, bootstrap errors."""
    a, y, target = np.asarray(a, float), np.asarray(y, float), np.asarray(target, float)
    ok = np.isfinite(a) & np.isfinite(y) & (a > 0) & (y > 0)
    la, ly, tg = np.log(a[ok]), np.log(y[ok]), target[ok]

    def best(la, ly, tg):
        top = (math.inf, None)
        levels = np.unique(tg)
        if levels.size < 6:
            return top
        for k in range(2, levels.size - 3):        # crossovers between levels k and k + 1
            lo_max = la[tg <= levels[k]].max()
            hi_min = la[tg >= levels[k + 1]].min()
            for lx in np.linspace(lo_max, hi_min, 25):
                lo, hi = la <= lx, la > lx
                # y = lc + b1 (la - lx) at or below lx, lc + b2 (la - lx) above: linear in (lc, b1, b2)
                design = np.column_stack([np.ones_like(la), np.where(lo, la - lx, 0.0),
                                          np.where(hi, la - lx, 0.0)])
                coef, *_ = np.linalg.lstsq(design, ly, rcond=None)
                res = float(np.sum((design @ coef - ly) ** 2))
                if res < top[0]:
                    lc, b1, b2 = coef
                    top = (res, {"crossover": math.exp(lx), "b_below": float(b1),
                                 "b_above": float(b2), "prefactor_below": math.exp(lc - b1 * lx),
                                 "prefactor_above": math.exp(lc - b2 * lx)})
        return top
    _, law = best(la, ly, tg)
    if law is None:
        return {"n_points": int(la.size)}
    rng = np.random.default_rng(seed)
    boots = []
    for _ in range(n_boot):
        idx = rng.integers(0, la.size, la.size)
        _, b = best(la[idx], ly[idx], tg[idx])
        if b is not None:
            boots.append([b["crossover"], b["b_below"], b["b_above"]])
    law["n_points"] = int(la.size)
    if len(boots) > 1:
        bo = np.array(boots)
        law.update(crossover_std=float(bo[:, 0].std(ddof=1)), b_below_std=float(bo[:, 1].std(ddof=1)),
                   b_above_std=float(bo[:, 2].std(ddof=1)))
    return law


def setting_laws(members: list) -> list:
    """One row per setting (floor, mu_r, R0, mu)."""
    groups = defaultdict(list)
    for row, rep in members:
        key = (row["floor.kind"], float(row["contact.rolling_friction"]),
               float(row["column.half_width"]), float(row["friction"]))
        groups[key].append((row, rep))
    laws = []
    for (floor, mu_r, r0, mu), group in sorted(groups.items()):
        rows = [r for r, _ in group]
        done = [r for r in rows if r["arrested"]]
        a = [r["aspect_ratio_surface"] for r in done]
        height = fit.fit_piecewise(a, [r["final_height_surface"] for r in done])
        runout = broken_power_law(a, [r["runout_mass99"] for r in done],
                                  [r["aspect_ratio_target"] for r in done])
        energy = [rep["energy"] for r, rep in group if r["arrested"]]
        split = {k: float(np.mean([e.get(k, 0.0) for e in energy])) if energy else math.nan
                 for k in ("dissipated_hysteresis", "dissipated_friction", "dissipated_rolling")}
        total = sum(split.values())
        laws.append({
            "floor": floor, "rolling_friction": mu_r, "half_width": r0, "friction": mu,
            "members": len(rows), "arrested": len(done),
            "not_arrested": " ".join(r["name"] for r in rows if not r["arrested"]),
            "a_crit": height.get("a_crit"), "a_crit_std": height.get("a_crit_std"),
            "b": height.get("b"), "b_std": height.get("b_std"),
            "runout_crossover": runout.get("crossover"),
            "runout_prefactor_below": runout.get("prefactor_below"),
            "runout_exponent_below": runout.get("b_below"),
            "runout_exponent_below_std": runout.get("b_below_std"),
            "runout_prefactor_above": runout.get("prefactor_above"),
            "runout_exponent_above": runout.get("b_above"),
            "runout_exponent_above_std": runout.get("b_above_std"),
            "loose_mean": float(np.mean([r["loose_particles"] for r in rows])),
            "arrest_time_mean": float(np.mean([r["arrest_time"] for r in done])) if done else math.nan,
            "share_hysteresis": split["dissipated_hysteresis"] / total if total else math.nan,
            "share_friction": split["dissipated_friction"] / total if total else math.nan,
            "share_rolling": split["dissipated_rolling"] / total if total else math.nan,
        })
    return laws


def write_csv(path: Path, rows: list, columns: list):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})


def figures(laws: list, members: list, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    flat = [w for w in laws if w["floor"] == "flat" and w["half_width"] == 18.0]
    fig, ax = plt.subplots(1, 2, figsize=(8, 3.2))
    for mu, marker in ((0.3, "o"), (0.57, "s")):
        sel = sorted((w for w in flat if w["friction"] == mu), key=lambda w: w["rolling_friction"])
        x = [w["rolling_friction"] for w in sel]
        for k, (key, label) in enumerate((("a_crit", "$a_{crit}$"), ("b", "$b$"))):
            y = [w[key] if w[key] is not None else math.nan for w in sel]
            e = [w[key + "_std"] or 0.0 for w in sel]
            ax[k].errorbar(x, y, yerr=e, marker=marker, capsize=2, label=f"μ = {mu}")
            ax[k].set_xlabel("rolling friction $μ_r$")
            ax[k].set_ylabel(label)
    ax[0].legend(frameon=False)
    glued = [w for w in laws if w["floor"] == "glued" and w["half_width"] == 18.0
             and w["rolling_friction"] == 0.0]
    for w in glued:
        ax[0].plot([0.0], [w["a_crit"]], "k*", ms=9)
    fig.tight_layout()
    fig.savefig(out / "height_law.png", dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(1, 2, figsize=(8, 3.4), sharey=True)
    for k, mu in enumerate((0.3, 0.57)):
        by = defaultdict(list)
        for row, _ in members:
            if row["friction"] == mu and row["arrested"] and float(row["column.half_width"]) == 18.0:
                by[(row["floor.kind"], float(row["contact.rolling_friction"]))].append(row)
        for (floor, mu_r), rows in sorted(by.items()):
            rows.sort(key=lambda r: r["aspect_ratio_surface"])
            ax[k].loglog([r["aspect_ratio_surface"] for r in rows], [r["runout_mass99"] for r in rows],
                         "*-" if floor == "glued" else ".-", lw=0.8,
                         label=f"{floor}, $μ_r$ = {mu_r:g}")
        ax[k].set_title(f"μ = {mu}")
        ax[k].set_xlabel("a")
    ax[0].set_ylabel("runout $(R_{99} - R_0)/R_0$")
    ax[1].legend(frameon=False, fontsize="x-small")
    fig.tight_layout()
    fig.savefig(out / "runout_laws.png", dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweeps", nargs="*", help="sweep files, FILE or FILE=OUTPUT_DIR")
    ap.add_argument("--table", action="append", default=[], metavar="CSV[:key=value,...]",
                    help="also the rows of a committed results table (e.g. the R0 = 36 d one)")
    ap.add_argument("--previous", metavar="DIR",
                    help="also the members of an earlier run of this script (its results.csv and "
                         "dissipation.csv in DIR, e.g. docs/contact_properties) whose run files "
                         "are gone; a member found in a sweep folder replaces its row")
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--no-figures", action="store_true")
    args = ap.parse_args(argv)
    out = Path(args.out)
    members = [m for spec in args.sweeps for m in load_members(spec)]
    if args.previous:
        fresh = {member_key(r) for r, _ in members}
        kept = [m for m in load_previous(args.previous) if member_key(m[0]) not in fresh]
        print(f"{len(kept)} members from {args.previous}, {len(members)} from sweep folders")
        members = kept + members
    members.sort(key=lambda m: (float(m[0]["column.half_width"]), m[0]["floor.kind"],
                                float(m[0]["contact.rolling_friction"]), float(m[0]["friction"]),
                                float(m[0]["aspect_ratio_target"]), int(m[0]["seed"])))
    tables = [m for spec in args.table for m in load_table(spec)]
    rows = [r for r, _ in members]
    columns = list(sweeps.TABLE_COLUMNS) + list(VARIED)
    write_csv(out / "results.csv", rows, columns)
    split = []
    for row, rep in members:
        e = rep["energy"]
        split.append({"name": row["name"], **{k: row[k] for k in VARIED}, "friction": row["friction"],
                      "aspect_ratio_target": row["aspect_ratio_target"], "seed": row["seed"],
                      **{k: e.get(k, 0.0) for k in ("dissipated", "dissipated_hysteresis",
                                                      "dissipated_friction", "dissipated_rolling")}})
    write_csv(out / "dissipation.csv", split, list(split[0]) if split else ["name"])
    laws = setting_laws(members)
    write_csv(out / "laws.csv", laws, list(laws[0]) if laws else ["floor"])
    width = width_comparison(members + tables)
    write_csv(out / "width.csv", width, list(width[0]) if width else ["floor"])
    for w in width:
        print(f"width: {w['floor']:5s} mu_r={w['rolling_friction']:<4g} mu={w['friction']:<4g} "
              f"a={w['aspect_ratio']:<4g} H_f 36/18 = {w['height_ratio']:.3f} ({w['height_diff_se']:+.1f} se), "
              f"runout 36/18 = {w['runout_ratio']:.3f} ({w['runout_diff_se']:+.1f} se) [{w['seeds']}]")
    if not args.no_figures and laws:
        figures(laws, members, out)
    for w in laws:
        print(f"{w['floor']:5s} mu_r={w['rolling_friction']:<5g} R0={w['half_width']:<4g} "
              f"mu={w['friction']:<5g} {w['arrested']:3d}/{w['members']:<3d} "
              f"a_crit={w['a_crit'] or math.nan:.3f} b={w['b'] or math.nan:.3f} "
              f"runout: x={w['runout_crossover'] or math.nan:.2f} "
              f"b<={w['runout_exponent_below'] or math.nan:.2f} b>={w['runout_exponent_above'] or math.nan:.2f} "
              f"loose={w['loose_mean']:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
