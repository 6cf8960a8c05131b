#!/usr/bin/env python3
"""A sweep's members at other settings against the same members at the reference settings
(docs/preparation.md, docs/reproduction.md "The short columns' settings").

A study sweep varies one setting over members of the fast sweep (same seeds, frictions and
aspect ratios): sweep_fast_preparation.toml the preparation's keys, sweep_short_settings.toml the
short columns' stiffness and step, sweep_fast_cut.toml the columns cut from a taller one
(prepare.cut_from; its members are other packings than their pairs', so the pairs are not
matched realisations, and only the cells' means compare). Its member <setting>_seed<s>_mu<m>_a<a> is paired with the
member seed<s>_mu<m>_a<a> of the first reference folder whose config for it differs only in
the ``--vary`` keys (members of another settings are named and passed over). Per pair: the deposit
(H_f/R0, R_f/R0, the loose count, whether it arrested), the cost (steps and particle-steps of
the preparation and the collapse: exact, unlike seconds on a shared machine; and the wall
seconds) and, with ``--structure``, the prepared column's structure (analysis/structure.py:
packing fraction, contacts per disk, the walls' share of the weight at 10 % of the height, the
settled aspect ratio).

    python studies/paired_sweeps.py --study sweep_runs/zenit2005_fast_preparation/members
        --reference sweep_runs/zenit2005_fast/members sweep_runs/zenit2005/members
        --vary prepare.placement_pitch prepare.rest_kinetic_energy --out docs/preparation --structure
    python studies/paired_sweeps.py --study sweep_runs/zenit2005_short_settings/members
        --reference sweep_runs/zenit2005/members --vary contact.stiffness run.dt_fraction
        --out docs/reproduction/short_settings
    python studies/paired_sweeps.py --study sweep_runs/zenit2005_fast_cut/members
        --reference sweep_runs/zenit2005_fast/members --vary prepare.cut_from
        --out docs/preparation/cut --structure

(The fast sweep's members for a >= 2, the paper-settings sweep's for a <= 1.5: the paper's
t_c/30, which sweep_fast_preparation.toml keeps there.)

It writes pairs.csv (one row per pair) and summary.csv: per setting, a and friction, the mean of
each measure for the reference and the setting over the seeds, their difference, and that
difference in units of its standard error from the two seed deviations (sqrt(s_ref^2 / n +
s_new^2 / n), n seeds, 2 (n - 1) dof: ``z``) and in units of the pooled one (``z_pooled``: the
seeds' relative deviations from their cell's mean pooled over every cell of the setting and
friction, both settings, as compare_sweeps.py pools them; ``dof_pooled``); the setting's steps
over the reference's; and it prints per setting the count of cells beyond 2 of each.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from granucol.analysis import stats  # noqa: E402
from granucol.analysis.structure import column_structure  # noqa: E402
from granucol.core.config import tomllib  # noqa: E402
from granucol.core.model import model_parameters  # noqa: E402
from granucol.io.runfile import RunFile  # noqa: E402

STRUCTURE = ("aspect_ratio", "packing_fraction", "contacts_per_disk", "wall_share_0.1")
DEPOSIT = ("final_height", "final_spread")
# a member's name: <setting>_seed<s>_mu<m>_a<a>, or seed<s>_mu<m>_a<a> in a study that sets its
# one setting for every member (sweep_fast_cut.toml): its setting is then the study's name
MEMBER = re.compile(r"^(?:(?P<setting>.+)_)?(?P<ref>seed\d+_mu[\d.]+_a[\d.]+)$")


def measure(members: Path, name: str, structure: bool) -> dict:
    """Deposit, cost and (``structure``) the prepared column's structure of one member
    (<name>.json, <name>.h5, <name>_prepared.h5)."""
    prepared = members / f"{name}_prepared.h5"
    rep = json.loads((members / f"{name}.json").read_text())
    with RunFile(prepared) as run:   # the prepared state read once, for N and the structure
        timing, attrs, state = run.timing(), run.attrs, run.state()
        measured = (column_structure(state, model_parameters(run.config()), run.floor_top)
                    if structure else {})
    with RunFile(members / f"{name}.h5") as run:
        collapse = run.timing()
    n = state.n
    out = {k: v for k, v in measured.items() if k in STRUCTURE}
    out.update(aspect_ratio=float(attrs["aspect_ratio"]), settle_time=float(attrs["settle_time"]),
               prepare_steps=int(timing["steps_done"]), prepare_particle_steps=int(timing["steps_done"]) * n,
               prepare_wall_seconds=float(attrs["wall_seconds"]), n_particles=n,
               collapse_steps=int(collapse["steps_done"]), collapse_wall_seconds=float(collapse["wall"]),
               end_time=float(rep["end_time"]), arrested=bool(rep["arrested"]),
               loose_particles=int(rep["loose_particles"]))
    for k in DEPOSIT:
        out[k] = float(rep[k])
    return out


def config_keys(toml: Path) -> dict:
    """A member config as {'table.key': value}, without run.output (it names the member)."""
    flat = {f"{t}.{k}": v for t, keys in tomllib.loads(toml.read_text()).items() for k, v in keys.items()}
    flat.pop("run.output", None)
    return flat


def reference_of(study: Path, name: str, ref_name: str, references: list, vary: tuple):
    """The first reference folder whose member ref_name has the study member's config but for
    the ``vary`` keys; None (and a line saying why) when none has."""
    mine = config_keys(study / f"{name}.toml")
    for folder in references:
        toml = folder / f"{ref_name}.toml"
        if not toml.exists() or not (folder / f"{ref_name}.json").exists():
            continue
        theirs = config_keys(toml)
        differ = {k for k in mine.keys() | theirs.keys() if mine.get(k) != theirs.get(k)} - set(vary)
        if not differ:
            return folder
        print(f"{name}: {folder}/{ref_name} differs in {sorted(differ)}; not its pair", flush=True)
    return None


def pairs(study: Path, references: list, structure: bool, vary: tuple) -> list:
    rows = []
    for report in sorted(study.glob("*.json")):
        m = MEMBER.match(report.stem)
        reference = reference_of(study, report.stem, m["ref"], references, vary) if m else None
        if reference is None:
            continue
        new, ref = measure(study, report.stem, structure), measure(reference, m["ref"], structure)
        seed, mu, a = re.match(r"seed(\d+)_mu([\d.]+)_a([\d.]+)", m["ref"]).groups()
        row = {"setting": m["setting"] or study.resolve().parent.name, "member": m["ref"], "seed": int(seed), "friction": float(mu),
               "aspect_ratio_target": float(a), "n_particles": ref["n_particles"]}
        for k in ref:
            if k != "n_particles":
                row[f"{k}_ref"], row[f"{k}_new"] = ref[k], new[k]
        rows.append(row)
        print(f"{report.stem}: steps {new['prepare_steps']} + {new['collapse_steps']} / "
              f"{ref['prepare_steps']} + {ref['collapse_steps']}, "
              f"H_f {new['final_height']:.3f} / {ref['final_height']:.3f}, "
              f"R_f {new['final_spread']:.3f} / {ref['final_spread']:.3f}", flush=True)
    return rows


def summary(rows: list, measures: tuple) -> list:
    cells = {}
    for r in rows:
        cells.setdefault((r["setting"], r["aspect_ratio_target"], r["friction"]), []).append(r)
    out = []
    for (setting, a, mu), rs in sorted(cells.items()):
        s = {"setting": setting, "aspect_ratio_target": a, "friction": mu, "seeds": len(rs),
             "prepare_steps_ratio": sum(r["prepare_steps_new"] for r in rs) / sum(r["prepare_steps_ref"] for r in rs),
             "collapse_steps_ratio": sum(r["collapse_steps_new"] for r in rs) / sum(r["collapse_steps_ref"] for r in rs),
             "arrested_ref": sum(r["arrested_ref"] for r in rs), "arrested_new": sum(r["arrested_new"] for r in rs)}
        for k in measures:
            ref = np.array([r[f"{k}_ref"] for r in rs], float)
            new = np.array([r[f"{k}_new"] for r in rs], float)
            n = len(rs)
            se = math.sqrt((ref.var(ddof=1) + new.var(ddof=1)) / n) if n > 1 else math.nan
            diff = float(new.mean() - ref.mean())
            s[f"{k}_ref"], s[f"{k}_new"], s[f"{k}_diff"] = float(ref.mean()), float(new.mean()), diff
            s[f"{k}_z"] = diff / se if se > 0 else math.nan
        s["dof"] = 2 * (len(rs) - 1)
        out.append(s)
    for s in out:   # the pooled yardstick: relative seed deviations of every cell of the friction
        rs = cells[s["setting"], s["aspect_ratio_target"], s["friction"]]
        for k in measures:
            groups = []
            for (setting, _, mu), other in cells.items():
                if setting == s["setting"] and mu == s["friction"]:
                    for side in ("ref", "new"):
                        v = np.array([r[f"{k}_{side}"] for r in other], float)
                        if np.isfinite(v).all() and abs(v.mean()) > 0:
                            groups.append(v / v.mean())
            sd, dof = stats.pooled_sd(groups)
            se = sd * abs(s[f"{k}_ref"]) * math.sqrt(2.0 / len(rs))
            s[f"{k}_z_pooled"] = s[f"{k}_diff"] / se if se > 0 else math.nan
            s[f"{k}_dof_pooled"] = dof
    return out


def write(path: Path, rows: list):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", required=True, help="the study sweep's member folder")
    ap.add_argument("--reference", nargs="+", required=True,
                    help="member folders of the reference settings; a pair's is the first whose member "
                         "has the study member's config but for the --vary keys")
    ap.add_argument("--vary", nargs="+", required=True, help="the keys the study varies (table.key)")
    ap.add_argument("--out", required=True, help="folder for pairs.csv and summary.csv")
    ap.add_argument("--structure", action="store_true", help="measure the prepared columns' structure too")
    args = ap.parse_args(argv)
    rows = pairs(Path(args.study), [Path(r) for r in args.reference], args.structure, tuple(args.vary))
    measures = (STRUCTURE if args.structure else ()) + DEPOSIT + ("loose_particles",)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write(out / "pairs.csv", rows)
    table = summary(rows, measures)
    write(out / "summary.csv", table)
    for setting in sorted({s["setting"] for s in table}):
        mine = [s for s in table if s["setting"] == setting]
        sel = [r for r in rows if r["setting"] == setting]
        print(f"\n{setting}: steps / reference over its {len(sel)} pairs: preparation "
              f"{sum(r['prepare_steps_new'] for r in sel) / sum(r['prepare_steps_ref'] for r in sel):.3f}, "
              f"collapse {sum(r['collapse_steps_new'] for r in sel) / sum(r['collapse_steps_ref'] for r in sel):.3f}")
        for k in measures:
            zs = [s[f"{k}_z"] for s in mine if not math.isnan(s[f"{k}_z"])]
            zp = [s[f"{k}_z_pooled"] for s in mine if not math.isnan(s[f"{k}_z_pooled"])]
            print(f"  {k}: {sum(abs(z) > 2 for z in zs)} of {len(zs)} cells beyond 2 se, "
                  f"{sum(abs(z) > 2 for z in zp)} of {len(zp)} beyond 2 pooled se; "
                  + " ".join(f"a{s['aspect_ratio_target']:g}/mu{s['friction']:g}:{s[f'{k}_z']:+.1f}" for s in mine))


if __name__ == "__main__":
    main()
