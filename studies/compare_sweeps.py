#!/usr/bin/env python3
"""A sub-sweep against the main sweep, with the main sweep's seed-to-seed spread as the
yardstick (issue 4: the restitution and stiffness checks the paper did not show).

For every member of the sub-sweep it finds the main-sweep members of the same friction and
target aspect ratio (all seeds), and prints their mean of H_f/R0 and R_f/R0, the
sub-sweep's value, and the difference in units of the seed-to-seed standard deviation. That
deviation is pooled over all aspect ratios of the friction (relative deviations from each
a's mean; a few seeds per a give no usable deviation on their own). Markdown, for
docs/reproduction.md.

    python studies/compare_sweeps.py docs/reproduction/before_flank/results.csv docs/reproduction/restitution/results.csv
"""
from __future__ import annotations

import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from granucol.analysis import stats  # noqa: E402

QUANTITIES = (("final_height", "H_f/R0"), ("final_spread", "R_f/R0"))   # R_f/R0 >= 1: relative deviations stay meaningful at small a


def read(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("main", help="results.csv of the main sweep")
    ap.add_argument("sub", help="results.csv of the sub-sweep")
    ap.add_argument("--label", default="restitution", help="the sub-sweep's varied column")
    ap.add_argument("--means", action="store_true",
                    help="compare the sub-sweep's seed mean per (μ, a) with the main sweep's (both "
                         "sweeps of the same design), in units of the standard error of the difference")
    args = ap.parse_args(argv)
    main_rows = [r for r in read(args.main) if r["arrested"] == "True"]
    sub_rows = read(args.sub)
    pooled = {}
    for mu in {r["friction"] for r in main_rows}:
        for key, _ in QUANTITIES:
            cells = []
            for a in {r["aspect_ratio_target"] for r in main_rows if r["friction"] == mu}:
                v = np.array([float(r[key]) for r in main_rows
                              if r["friction"] == mu and r["aspect_ratio_target"] == a])
                if v.size > 1 and abs(v.mean()) > 0:
                    cells.append(v / v.mean())   # relative deviations from each a's mean
            pooled[mu, key] = stats.pooled_sd(cells)
    if args.means:
        return compare_means(main_rows, sub_rows, pooled)
    print(f"| μ | a | {args.label} | " + " | ".join(
        f"{name}: main (mean ± std, n) | {name}: sub | Δ/std" for _, name in QUANTITIES) + " |")
    print("|---|---|---|" + "---|---|---|" * len(QUANTITIES))
    ratios = []
    for r in sorted(sub_rows, key=lambda r: (float(r["friction"]), float(r["aspect_ratio_target"]),
                                              float(r[args.label]))):
        same = [m for m in main_rows if m["friction"] == r["friction"]
                and float(m["aspect_ratio_target"]) == float(r["aspect_ratio_target"])]
        cells = []
        for key, _ in QUANTITIES:
            ref = np.array([float(m[key]) for m in same])
            value = float(r[key])
            rel, dof = pooled.get((r["friction"], key), (np.nan, 0))
            if ref.size and dof:
                std = rel * abs(ref.mean())
                z = (value - ref.mean()) / std
                ratios.append(abs(z))
                cells += [f"{ref.mean():.3f} ± {std:.3f} ({ref.size})", f"{value:.3f}", f"{z:+.1f}"]
            else:
                cells += ["—", f"{value:.3f}", "—"]
        print(f"| {float(r['friction']):g} | {float(r['aspect_ratio_target']):g} | "
              f"{float(r[args.label]):.3g} | " + " | ".join(cells) + " |")
    for (mu, key), (rel, dof) in sorted(pooled.items()):
        print(f"\npooled seed std of {key} at μ = {mu}: {rel:.1%} of the mean ({dof} dof)", end="")
    print()
    if ratios:
        print(f"\n|Δ|/std: median {np.median(ratios):.1f}, largest {max(ratios):.1f}, "
              f"{sum(z > 2 for z in ratios)} of {len(ratios)} above 2")


def compare_means(main_rows, sub_rows, pooled):
    """Per (μ, a): the two seed means, their difference relative to the main mean, and that
    difference over its standard error (pooled relative seed std x sqrt(1/n_main + 1/n_sub)),
    and the 95 % t interval of the relative difference with the pooled deviation's dof;
    sub-sweep members that did not arrest are counted apart."""
    print("| μ | a | " + " | ".join(f"{name}: main | {name}: sub | Δ (95 %, dof) | Δ/se" for _, name in QUANTITIES)
          + " | sub not arrested |")
    print("|---|---|" + "---|---|---|---|" * len(QUANTITIES) + "---|")
    ratios = []
    keys = sorted({(float(r["friction"]), float(r["aspect_ratio_target"])) for r in sub_rows})
    for mu, a in keys:
        same = lambda rows: [r for r in rows if float(r["friction"]) == mu  # noqa: E731
                             and float(r["aspect_ratio_target"]) == a]
        ref, sub = same(main_rows), [r for r in same(sub_rows) if r["arrested"] == "True"]
        lost = len(same(sub_rows)) - len(sub)
        cells = []
        for key, _ in QUANTITIES:
            x = np.array([float(r[key]) for r in ref])
            y = np.array([float(r[key]) for r in sub])
            rel, dof = pooled.get((f"{mu:g}" if f"{mu:g}" in {k[0] for k in pooled} else str(mu), key), (np.nan, 0))
            if x.size and y.size and dof:
                d = stats.difference_interval(x, y, rel * abs(x.mean()), dof)   # the pooled seed sd
                z = d["mean"] / d["se"]
                ratios.append(abs(z))
                half = d["half"] / abs(x.mean())
                cells += [f"{x.mean():.3f} ({x.size})", f"{y.mean():.3f} ({y.size})",
                          f"{y.mean() / x.mean() - 1:+.1%} ± {half:.1%} ({dof})", f"{z:+.1f}"]
            else:
                cells += [f"{x.mean():.3f} ({x.size})" if x.size else "—",
                          f"{y.mean():.3f} ({y.size})" if y.size else "—", "—", "—"]
        print(f"| {mu:g} | {a:g} | " + " | ".join(cells) + f" | {lost} |")
    for (mu, key), (rel, dof) in sorted(pooled.items()):
        print(f"\npooled seed std of {key} at μ = {mu}: {rel:.1%} of the mean ({dof} dof)", end="")
    print()
    if ratios:
        print(f"\n|Δ|/se: median {np.median(ratios):.1f}, largest {max(ratios):.1f}, "
              f"{sum(z > 2 for z in ratios)} of {len(ratios)} above 2")


if __name__ == "__main__":
    main()
