#!/usr/bin/env python3
"""Local exponents of the deposit height: H_f/R0 ~ a^b fitted over ranges of a (issue 4).

The sweep's piecewise fit gives one exponent above a_crit. This fits b separately over each
range of target aspect ratios given (least squares of log H_f/R0 against log a over the
arrested members of a friction, every seed), with the standard error of the slope, to see
whether the power law holds over the whole range or bends. Markdown, for docs/reproduction.md.

    python scripts/height_exponents.py docs/reproduction/results.csv --ranges 0.5-3,3-15,5-15
"""
from __future__ import annotations

import argparse
import csv

import numpy as np


def fit_slope(a: np.ndarray, h: np.ndarray) -> tuple:
    """Slope b and its standard error of log h = log c + b log a; a, h: shape (n,), n >= 3."""
    x, y = np.log(a), np.log(h)
    design = np.vstack([np.ones_like(x), x]).T
    coef, res, _, _ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    sigma2 = resid @ resid / (len(x) - 2)
    cov = sigma2 * np.linalg.inv(design.T @ design)
    return float(coef[1]), float(np.sqrt(cov[1, 1]))


def parse_range(text: str) -> tuple:
    lo, hi = text.split("-")
    return float(lo), float(hi)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="results.csv of a sweep")
    ap.add_argument("--ranges", default="0.5-3,3-15,5-15",
                    help="comma-separated ranges lo-hi of the target aspect ratio, both ends included")
    args = ap.parse_args(argv)
    with open(args.results, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["arrested"] == "True"]
    ranges = [parse_range(t) for t in args.ranges.split(",")]
    print("| μ | " + " | ".join(f"b over a = {lo:g}–{hi:g} (members)" for lo, hi in ranges) + " |")
    print("|---|" + "---|" * len(ranges))
    for mu in sorted({r["friction"] for r in rows}, key=float):
        cells = []
        for lo, hi in ranges:
            sel = [r for r in rows if r["friction"] == mu and lo <= float(r["aspect_ratio_target"]) <= hi]
            if len(sel) < 3:
                cells.append("—")
                continue
            b, err = fit_slope(np.array([float(r["aspect_ratio"]) for r in sel]),
                               np.array([float(r["final_height"]) for r in sel]))
            cells.append(f"{b:.3f} ± {err:.3f} ({len(sel)})")
        print(f"| {mu} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
