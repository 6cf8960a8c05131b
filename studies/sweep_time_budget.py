"""Where the minutes of a sweep go (issue 15 part 2): from a committed results table.

For every member the table has the collapse's wall seconds, the preparation's, N, the end and
the arrest time, and (tables with the timing_* columns) the collapse's particle-steps per
second; without those, its particle-steps follow from its end time and the step of the
member's settings (kL*, dt/t_c; the fast sweep's where-rule). This prints, per range of a:
member minutes in preparation, in the collapse before and after the deposit stopped (the arrest window the run waits out), the particle-steps
of the collapse and the rate they ran at, and what the collapse would have cost at the kernel
rate `granucol bench` measures (``--rate``, particle-steps/s on one thread); then the wall
time of the sweep on ``--cores`` cores if members packed perfectly.

    python studies/sweep_time_budget.py docs/reproduction/fast/results.csv --rate 2.5e7
"""
from __future__ import annotations

import argparse
import csv
import math
import sys

GROUPS = (("a <= 1.5", 0.0, 1.5), ("2 <= a <= 5", 1.6, 5.0), ("8 <= a <= 15", 5.1, 99.0))


def step(a: float, fast: bool, spread: float = 0.1) -> float:
    """dt (t*) of a member: the fast sweep's settings (kL* = 1e5, t_c/10 for a >= 2; the
    paper's 6.91e5 at t_c/15 below) or the paper's everywhere (6.91e5, t_c/30); t_c of the
    smallest disk on a wall. Only for tables without the timing_* columns."""
    kl, frac = (1.0e5, 0.1) if fast and a > 1.5 else (6.91e5, 1 / 15 if fast else 1 / 30)
    ku, m = kl / 0.75 ** 2, (1.0 - spread) ** 2
    return frac * 0.5 * math.pi * (math.sqrt(m / kl) + math.sqrt(m / ku))


def budget(rows, fast: bool, rate: float) -> list:
    out = []
    for name, lo, hi in GROUPS:
        sel = [r for r in rows if lo <= float(r["aspect_ratio_target"]) <= hi]
        if not sel:
            continue
        coll = sum(float(r["wall_seconds"]) for r in sel) / 60
        prep = sum(float(r["prepare_wall_seconds"] or 0) for r in sel) / 60
        after = psteps = 0.0
        for r in sel:
            a, n = float(r["aspect_ratio_target"]), float(r["n_particles"])
            arrest = float(r["arrest_time"] or "nan")          # empty: did not arrest
            end = float(r.get("end_time") or r["arrest_time"] or "nan")
            if end != end:
                continue
            measured = r.get("timing_particle_steps_per_second")
            psteps += float(measured) * float(r["wall_seconds"]) if measured else n * end / step(a, fast)
            if end > 0 and arrest == arrest:
                after += float(r["wall_seconds"]) / 60 * max(end - arrest, 0.0) / end
        out.append({"group": name, "members": len(sel), "prepare": prep, "collapse": coll,
                    "after_arrest": after, "particle_steps": psteps,
                    "rate": psteps / (coll * 60), "at_kernel_rate": psteps / rate / 60})
    return out


MINUTE_COLUMNS = ("prepare", "steps_at_kernel_rate", "steps_above_kernel_rate", "rebuilds_and_history",
                  "frames_and_checkpoints", "arrest_checks", "rest")


def member_minutes(r: dict, rate: float) -> dict:
    """Where the minutes of one member (a table row with the timing_* columns) go."""
    wall = float(r["wall_seconds"])
    t = {k: float(r[f"timing_{k}"] or 0.0) for k in ("steps", "rebuild", "history", "frames",
                                                     "checkpoints", "checks")}
    psteps = float(r["timing_particle_steps_per_second"]) * wall
    at_rate = psteps / rate
    end = float(r["end_time"])
    arrest = float(r["arrest_time"] or "nan")
    out = {"name": r["name"], "aspect_ratio_target": float(r["aspect_ratio_target"]),
           "friction": float(r["friction"]), "n_particles": int(r["n_particles"]),
           "arrested": r["arrested"] == "True", "end_time": end,
           "prepare": float(r["prepare_wall_seconds"] or 0.0) / 60,
           "steps_at_kernel_rate": at_rate / 60, "steps_above_kernel_rate": (t["steps"] - at_rate) / 60,
           "rebuilds_and_history": (t["rebuild"] + t["history"]) / 60,
           "frames_and_checkpoints": (t["frames"] + t["checkpoints"]) / 60,
           "arrest_checks": t["checks"] / 60,
           "rest": (wall - sum(t.values())) / 60}
    out["member"] = sum(out[k] for k in MINUTE_COLUMNS)
    out["after_arrest"] = wall / 60 * max(end - arrest, 0.0) / end if arrest == arrest else 0.0
    out["to_max_time"] = 0.0 if out["arrested"] else wall / 60
    return out


def write_members(rows: list, rate: float, path: str) -> list:
    table = [member_minutes(r, rate) for r in rows]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows(table)
    tot = {k: sum(m[k] for m in table) for k in MINUTE_COLUMNS + ("member", "after_arrest", "to_max_time")}
    print("\nmember minutes by cause (all members): " + ", ".join(f"{k} {v:.1f}" for k, v in tot.items()))
    return table


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("table")
    ap.add_argument("--paper-settings", action="store_true",
                    help="every member at the paper's kL* and dt (sweep.toml), not the fast rule")
    ap.add_argument("--rate", type=float, default=2.5e7, help="kernel particle-steps/s, one thread")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--members", help="write the member-by-member minutes here (csv)")
    args = ap.parse_args(argv)
    rows = list(csv.DictReader(open(args.table)))
    table = budget(rows, not args.paper_settings, args.rate)
    print(f"{'members':>16s} {'n':>3s} {'prepare':>8s} {'collapse':>9s} {'(after arrest)':>14s} "
          f"{'p-steps':>9s} {'rate/s':>8s} {'at kernel rate':>14s}   (minutes of member time)")
    for g in table:
        print(f"{g['group']:>16s} {g['members']:3d} {g['prepare']:8.1f} {g['collapse']:9.1f} "
              f"{g['after_arrest']:14.1f} {g['particle_steps']:9.3g} {g['rate']:8.3g} "
              f"{g['at_kernel_rate']:14.1f}")
    tot = {k: sum(g[k] for g in table) for k in ("members", "prepare", "collapse", "after_arrest",
                                                  "particle_steps", "at_kernel_rate")}
    print(f"{'all':>16s} {tot['members']:3d} {tot['prepare']:8.1f} {tot['collapse']:9.1f} "
          f"{tot['after_arrest']:14.1f} {tot['particle_steps']:9.3g} "
          f"{tot['particle_steps'] / (tot['collapse'] * 60):8.3g} {tot['at_kernel_rate']:14.1f}")
    member = tot["prepare"] + tot["collapse"]
    print(f"member time {member:.1f} min; on {args.cores} cores at best {member / args.cores:.1f} min "
          f"of wall; the collapses at the kernel rate alone {tot['at_kernel_rate'] / args.cores:.1f} min")
    if args.members:
        write_members(rows, args.rate, args.members)
    return 0


if __name__ == "__main__":
    sys.exit(main())
