#!/usr/bin/env python3
"""The tables of docs/performance.md, in Markdown, from the benchmarks' JSON output.

    python benchmarks/bench_vs_lammps.py ... --json > side.json
    python benchmarks/tables.py side-by-side side.json [more.json ...]    # granucol, probe, LAMMPS
    python benchmarks/ablation.py --replay ... --json ablation.json
    python benchmarks/tables.py ablation ablation.json                    # variants against the probe
    granucol bench --floor both --rolling-friction 0,0.1 --replay --json > options.json
    python benchmarks/tables.py options options.json [more.json ...]      # what each option costs

Several files of one kind are merged row by row (e.g. one per worker count, or one per
independent measurement: an option's ratios are then listed side by side). Each table is
followed by a line naming the machine of its first file.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _rate(x: float) -> str:
    """1.63e7, as the docs write rates."""
    mant, exp = f"{x:.3g}e0".split("e")[:2] if "e" not in f"{x:.3g}" else f"{x:.3g}".split("e")
    return f"{mant}e{int(exp)}" if int(exp) else mant


def _markdown(head: list, rows: list, note: str) -> str:
    """A Markdown table of rows (lists of cells) under head, then the note."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(cells) + " |" for cells in rows]
    return "\n".join(lines + ["", note])


def _machine(doc: dict) -> str:
    m = doc.get("machine") or {}
    if not m:
        return ""
    return (f"machine: {m.get('cpu')}, {m.get('cores')} cores, Python {m.get('python')}, "
            f"numba {m.get('numba')} ({m.get('threading_layer')})")


def side_by_side(docs: list) -> str:
    """bench_vs_lammps.py --json documents: one row per (N, workers)."""
    rows = [r for d in docs for r in d["rows"]]
    codes = []
    for r in rows:
        codes += [c for c in r["rate"] if c not in codes]
    others = [c for c in codes if c != "granucol"]
    head = ["N", "workers"] + codes + [f"granucol / {c}" for c in others]
    table = []
    for r in sorted(rows, key=lambda r: (r["workers"], r["n_particles"])):
        cells = [f"{r['n_particles']:,}".replace(",", " "), str(r["workers"])]
        cells += [_rate(r["rate"][c]) if c in r["rate"] else "—" for c in codes]
        for c in others:
            if c not in r["granucol_over"]:
                cells.append("—")
                continue
            per = [q["granucol"] / q[c] for q in r["rounds"]]
            rng = f" ({min(per):.2f}–{max(per):.2f})" if len(per) > 1 else ""
            cells.append(f"{r['granucol_over'][c]:.2f}{rng}")
        table.append(cells)
    clock = docs[0].get("clock", "wall")
    return _markdown(head, table, f"particle-steps/s, medians of the rounds ({clock} time); ratios: "
                                  f"medians of the per-round ratios (their range). {_machine(docs[0])}")


def ablation(docs: list) -> str:
    """ablation.py --replay --json documents: {threads: {variant: {...}}}."""
    merged = {}
    for d in docs:
        for t, variants in d.items():
            merged.setdefault(str(t), {}).update(variants)
    threads = sorted(merged, key=int)
    names = []
    for t in threads:
        names += [v for v in merged[t] if v not in names]
    head = ["variant"] + [x for t in threads for x in (f"{t} thread(s)", "/ probe")]
    table = []
    for name in names:
        cells = [name]
        for t in threads:
            v = merged[t].get(name)
            if v is None:
                cells += ["—", "—"]
                continue
            cells += [_rate(v["rate"]), "—" if v["ratio"] is None else f"{v['ratio']:.3f}"]
        table.append(cells)
    return _markdown(head, table, "particle-steps/s from the least times over the rounds; / probe: "
                                  "the probe's summed least time over the variant's.")


def options(docs: list) -> str:
    """granucol bench --rolling-friction ... [--replay] --json documents: one row per option,
    one column per (N, threads), the values of every document side by side."""
    cols, found = [], {}
    for d in docs:
        for v in d["variants"]:
            col = (v["n_particles"], v["threads"])
            if col not in cols:
                cols.append(col)
            key = (v["floor"], v["rolling_friction"])
            found.setdefault(key, {}).setdefault(col, []).append(v["relative_to_first"])
    cols.sort()
    head = ["floor, μr"] + [f"N = {n}, {t} thread(s)" for n, t in cols]
    table = [[f"{floor}, {mu_r:g}"] + [", ".join(f"{x:.3f}" for x in vals.get(c, [])) or "—"
                                       for c in cols]
             for (floor, mu_r), vals in found.items()]
    how = "replayed: least times" if docs[0].get("method") == "replay" else "medians over rounds"
    return _markdown(head, table, f"rate relative to the first variant ({how}). {_machine(docs[0])}")


KINDS = {"side-by-side": side_by_side, "ablation": ablation, "options": options}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kind", choices=list(KINDS))
    ap.add_argument("files", nargs="+", type=Path, help="JSON output of the benchmark")
    args = ap.parse_args(argv)
    docs = []
    for f in args.files:
        try:
            docs.append(json.loads(f.read_text()))
        except (OSError, ValueError) as exc:
            sys.exit(f"tables.py: {f}: {exc}")
    print(KINDS[args.kind](docs))


if __name__ == "__main__":
    main()
