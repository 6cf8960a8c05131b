#!/usr/bin/env python3
"""A sweep's deposits per (μ, a) as a Markdown table, for docs/reproduction.md: the seed mean
± standard deviation of H_f/R0 and of (R_f − R0)/R0 over the members the sweep's height fit
takes (granucol.study.sweep.analyse and held_rows: the arrested ones and those held to run.max_time with a
resting deposit that covers the column's base), and how many of each kind there are: arrested
/ held / out (the members that enter no fit).

The standard deviation is over the seeds of one cell (n − 1 dof, 0–2 here): a description of
the seeds, not an interval. ``--measures`` picks the estimators (default: the fit's).

    python studies/seed_means.py docs/reproduction/results.json
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from granucol.study import sweep  # noqa: E402


def cell(values: list) -> str:
    """'mean ± sd' (sd from two or more values), '—' from none; values: floats."""
    if not values:
        return "—"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{np.mean(values):.3f} ± {np.std(values, ddof=1):.3f}"


def table(doc: dict, measures: str = None) -> str:
    """The Markdown table of a results.json document ``doc``: one row per target a, the
    frictions side by side."""
    rows = doc["rows"]
    measures = measures or sweep.measures_of(rows)
    keys = sweep.MEASURES[measures]
    held = {r["name"] for r in sweep.held_rows(rows, keys)}
    mus = sorted({r["friction"] for r in rows})
    head = "| a (target) | N | " + " | ".join(
        f"μ = {mu:g}: arrested / held / out | H_f/R0 | (R_f − R0)/R0" for mu in mus) + " |"
    lines = [head, "|---|---|" + "---|---|---|" * len(mus)]
    for a in sorted({r["aspect_ratio_target"] for r in rows}):
        at = [r for r in rows if r["aspect_ratio_target"] == a]
        line = f"| {a:g} | {at[0]['n_particles']} |"
        for mu in mus:
            grp = [r for r in at if r["friction"] == mu]
            sel = [r for r in grp if r["arrested"] or r["name"] in held]
            n_held = sum(r["name"] in held for r in sel)
            line += (f" {len(sel) - n_held} / {n_held} / {len(grp) - len(sel)} |"
                     f" {cell([r[keys['height']] for r in sel])} |"
                     f" {cell([r[keys['runout']] for r in sel])} |")
        lines.append(line)
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="results.json of a sweep")
    ap.add_argument("--measures", choices=sorted(sweep.MEASURES), default=None,
                    help="estimators of H_f and R_f (default: the sweep fit's)")
    args = ap.parse_args(argv)
    with open(args.results) as f:
        print(table(json.load(f), args.measures))


if __name__ == "__main__":
    main()
