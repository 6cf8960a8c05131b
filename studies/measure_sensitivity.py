"""How much the deposit measures and a_crit move with the thresholds behind them.

Re-measures the final state of every finished member of a sweep with each threshold halved
and doubled, one at a time: REST_SPEED (a disk at rest), CONTACT_GAP (a disk in the deposit),
the centre window (classic: CENTRE_HALF_WIDTH, the highest top within 1 d of the axis;
surface: SURFACE_WINDOW, the mean envelope over |x| <= 2 d), and the flat-top tolerance. For
each variant: the median and largest relative change of H_f and R_f over the members (classic
and threshold-free measures), and the fitted a_crit and b per friction (both measures).

    python studies/measure_sensitivity.py configs/zenit2005/sweep_fast.toml [--output DIR]
        [--csv docs/reproduction/fast/sensitivity.csv]

Prints a Markdown table; --csv writes one row per (variant, friction).
"""
from __future__ import annotations

import argparse
import csv
import math
import sys

import numpy as np

from granucol.analysis import deposit as analysis
from granucol.analysis import fit
from granucol.study import sweep
from granucol.io.runfile import RunFile

VARIANTS = [("baseline", {}),
            ("REST_SPEED x0.5", {"rest_speed": 0.5}), ("REST_SPEED x2", {"rest_speed": 2.0}),
            ("CONTACT_GAP x0.5", {"contact_gap": 0.5}), ("CONTACT_GAP x2", {"contact_gap": 2.0}),
            ("window x0.5", {"window": 0.5}), ("window x2", {"window": 2.0}),
            ("flat-top tolerance x0.5", {"flat": 0.5}), ("flat-top tolerance x2", {"flat": 2.0})]


def load(path):
    """(final state, parameters, positions at t* = 0, arrested) of one finished collapse."""
    with RunFile(path) as run:
        return run.state(), run.parameters, run.frame(0)["pos"], bool(run.attrs["arrested"])


def measure(loaded, scale: dict) -> dict:
    """The measures of one finished collapse under the thresholds scaled by ``scale``."""
    st, prm, pos0, arrested = loaded
    r0 = float(prm["half_width"])
    mask = analysis.deposit_mask(st.pos, st.radius, st.vel, st.omega,
                                 rest_speed=analysis.REST_SPEED * scale.get("rest_speed", 1.0),
                                 contact_gap=analysis.CONTACT_GAP * scale.get("contact_gap", 1.0))
    w = scale.get("window", 1.0)
    dep = analysis.measure_deposit(st.pos, st.radius, mask=mask,
                                   centre_half_width=analysis.CENTRE_HALF_WIDTH * w)
    free = analysis.threshold_free(pos0, st.radius, st.pos, st.mass, mask,
                                   window=analysis.SURFACE_WINDOW * w)
    h0, h0s = float(prm["initial_height"]), free["initial_height_surface"]
    f = scale.get("flat", 1.0)
    return {"friction": float(prm["friction"]), "arrested": arrested,
            "a": h0 / r0, "H_f": dep.height / r0, "R_f": dep.spread / r0,
            "flat": h0 - dep.height < sweep.FLAT_TOP_TOLERANCE * f,
            "a_s": h0s / r0, "H_s": free["final_height_surface"] / r0,
            "R_99": free["spread_mass"] / r0,
            "flat_s": free["final_height_surface"] > (1.0 - sweep.FLAT_TOP_FRACTION * f) * h0s}


def _rel(new, base):
    new, base = np.asarray(new, float), np.asarray(base, float)
    ok = np.isfinite(new) & np.isfinite(base) & (base != 0)
    d = np.abs(new[ok] / base[ok] - 1.0)
    return (float(np.median(d)), float(d.max())) if d.size else (math.nan, math.nan)


def _g(v) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3g}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--output", help="the sweep's output folder, if not the file's")
    ap.add_argument("--csv", help="write the table here")
    args = ap.parse_args(argv)
    sw = sweep.load_sweep(args.sweep, quick=args.quick, output=args.output)
    runs = [m.run for m in sw.members if m.run.exists()]
    if not runs:
        print(f"{sw.output}: no finished member", file=sys.stderr)
        return 2
    loaded = [load(p) for p in runs]
    table = {name: [measure(x, scale) for x in loaded] for name, scale in VARIANTS}
    base = table["baseline"]
    out = []
    for name, rows in table.items():
        for mu in sorted({r["friction"] for r in rows}):
            sel = [r for r, b in zip(rows, base) if r["friction"] == mu and r["arrested"]]
            bsel = [b for b in base if b["friction"] == mu and b["arrested"]]
            row = {"variant": name, "friction": mu, "members": len(sel)}
            for key in ("H_f", "R_f", "H_s", "R_99"):
                row[f"{key}_median_change"], row[f"{key}_max_change"] = _rel(
                    [r[key] for r in sel], [b[key] for b in bsel])
            for tag, ak, hk, fk in (("classic", "a", "H_f", "flat"), ("surface", "a_s", "H_s", "flat_s")):
                f = fit.fit_piecewise([r[ak] for r in sel], [r[hk] for r in sel])
                row[f"a_crit_{tag}"], row[f"a_crit_std_{tag}"] = f["a_crit"], f.get("a_crit_std")
                row[f"b_{tag}"] = f["b"]
                d = fit.direct_a_crit([r[ak] for r in sel], [r[fk] for r in sel])
                row[f"flat_bracket_{tag}"] = f"{_g(d['largest_flat'])}-{_g(d['smallest_not_flat'])}"
            out.append(row)
    g = _g
    print(f"{len(runs)} members of {sw.source} ({sw.output})\n")
    print("| variant | μ | H_f median/max change | R_f | H_f surface | R_99 | a_crit classic | a_crit surface | b classic / surface | flat-top bracket classic / surface |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in out:
        print(f"| {r['variant']} | {r['friction']:g} | {g(r['H_f_median_change'])} / {g(r['H_f_max_change'])} | "
              f"{g(r['R_f_median_change'])} / {g(r['R_f_max_change'])} | {g(r['H_s_median_change'])} / "
              f"{g(r['H_s_max_change'])} | {g(r['R_99_median_change'])} / {g(r['R_99_max_change'])} | "
              f"{g(r['a_crit_classic'])} ± {g(r['a_crit_std_classic'])} | {g(r['a_crit_surface'])} ± "
              f"{g(r['a_crit_std_surface'])} | {g(r['b_classic'])} / {g(r['b_surface'])} | "
              f"{r['flat_bracket_classic']} / {r['flat_bracket_surface']} |")
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(out[0]))
            w.writeheader()
            w.writerows(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
