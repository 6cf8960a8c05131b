#!/usr/bin/env python3
"""Where the rolling law's cost goes (issue 14): the collapse kernels with parts of the rolling
code taken out, each timed against the two-law kernels (mu_r = 0) of its own copy of the code.

Every variant is a copy of this checkout's granucol package in a temporary folder with
kernels/step.py edited (the edits below; an AssertionError names a line that is no longer
there when step.py changes). Each copy runs, in its own process, `bench.replay_variants` on the
2000-disk settled column with mu_r = 0, 0.1 and 1e-300 (the rolling code on the flow of
mu_r = 0: what the code costs, without the denser flow that mu_r = 0.1 keeps), so every ratio
is taken inside one process, against the unchanged mu_r = 0 kernels of the same copy. Variants
that take the books out give wrong rolling losses (not the dynamics): they measure, no more.

    NUMBA_NUM_THREADS=1 python scripts/rolling_parts.py [--rounds 15] [--sittings 2]
    NUMBA_NUM_THREADS=1 python scripts/rolling_parts.py --variants current --checkout main=../main

Variants (of the kernels since session 12: pairs summed per owner, the open pairs of the last
step passed by; the variants of the per-pair loss record before them are in this script's
history, at commit ed7b353):
  current    kernels/step.py as it is
  no_gather  the gather without any rolling code (no rolling loss read, no floor rolling)
  no_books   no_gather, and the pair kernel sums no rolling loss (its couple stays)
  no_division  the pair kernel's R* taken as r_i (no division; wrong couple, same work)
  no_couple  the pair kernel reads and writes the rolling history but computes no couple
             (a closed pair's torque is its tangential one)
  no_pair_roll  the pair kernel without any rolling code (the gather's stays)
(Until session 14 a variant `rolling_select` wrote the rolling cap as selects, to time it
without a branch; LLVM compiled those selects back into a branch, so it timed the branch. The
laws take their caps without a branch since session 14: cundall_strack.BRANCH_FREE.)
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _segment(text, start, end, fn):
    i, j = text.index(start), text.index(end)
    return text[:i] + fn(text[i:j]) + text[j:]


def _no_gather(text):
    out = _segment(text, "    def make_gather", "    gather = make_gather(False)",
                   lambda s: s.replace("ROLL", "ROLL_IN_GATHER"))
    return out.replace("    def make_gather", "    ROLL_IN_GATHER = False\n\n    def make_gather", 1)


OPEN_BOOK = "                            er += rolling_stored(ri * rj / rsum, cr, phi)\n"
CLOSED_BOOK = "                    er += lr\n"
ROLLING_CALL = ("                    m_roll, lr, hr = rolling_torque((omi - omega[j]) * dt_slip, fn,\n"
                "                                                    ri * rj / rsum, cr[0], cr, h_r[p])\n")


def _pair_closed(text, old, new):
    """text with `old` replaced by `new` inside pair_forces."""
    def cut(s):
        assert old in s, old
        return s.replace(old, new)
    return _segment(text, "    def pair_forces", "    def wall_geometry", cut)


def _no_division(text):
    return _pair_closed(text, ROLLING_CALL, ROLLING_CALL.replace("ri * rj / rsum, cr[0]", "ri, cr[0]"))


def _no_couple(text):
    return _pair_closed(text, ROLLING_CALL, "                    m_roll, lr, hr = 0.0, 0.0, h_r[p]\n")


def _no_books(text):
    text = _pair_closed(text, OPEN_BOOK, "                            pass\n")
    return _no_gather(_pair_closed(text, CLOSED_BOOK, ""))


def _no_pair_roll(text):
    out = _segment(text, "    def pair_forces", "    def wall_geometry",
                   lambda s: s.replace("ROLL", "ROLL_IN_PAIRS"))
    return out.replace("    @jit(cache=True, parallel=True)\n    def pair_forces",
                       "    ROLL_IN_PAIRS = False\n\n    @jit(cache=True, parallel=True)\n    def pair_forces", 1)


VARIANTS = {"current": lambda t: t, "no_gather": _no_gather, "no_books": _no_books,
            "no_division": _no_division, "no_couple": _no_couple, "no_pair_roll": _no_pair_roll}

CHILD = """
import json, sys
import granucol
assert granucol.__file__.startswith(sys.argv[1]), granucol.__file__
from granucol.checks import bench
d = bench.replay_variants(2000, 1, 1000, int(sys.argv[2]), [("flat", 0.0), ("flat", 0.1), ("flat", 1e-300)])
print(json.dumps([v["relative_to_first"] for v in d["variants"]] + [d["variants"][0]["particle_steps_per_second"]]
                 + [[v["relative_per_phase"] for v in d["variants"]]]))
"""


def make_tree(base: Path, name: str, source: Path = None) -> Path:
    """A copy of this checkout's granucol package with the edit of variant `name`, or (source
    given: --checkout) of source's package as it is."""
    dest = base / name
    shutil.copytree((source or ROOT) / "granucol", dest / "granucol",
                    ignore=shutil.ignore_patterns("__pycache__"))
    if source is None:
        step = dest / "granucol" / "kernels" / "step.py"
        text = step.read_text()
        new = VARIANTS[name](text)
        assert name == "current" or new != text, name
        step.write_text(new)
    return dest


def run(tree: Path, rounds: int) -> list:
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_NUM_THREADS="1",
               NUMBA_CACHE_DIR=str(tree / ".numba_cache"))
    out = subprocess.run([sys.executable, "-c", CHILD, str(tree), str(rounds)], env=env,
                         cwd=str(tree), capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=15, help="replay rounds per sitting")
    ap.add_argument("--sittings", type=int, default=2, help="processes per variant, in turn")
    ap.add_argument("--variants", default=",".join(VARIANTS), help="which, comma-separated")
    ap.add_argument("--checkout", action="append", default=[], metavar="NAME=PATH",
                    help="also time another checkout's package as it is (e.g. main=../main), "
                         "with the same ratios inside its own process")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        names = [v for v in args.variants.split(",") if v]
        trees = {name: make_tree(Path(tmp), name) for name in names}
        for spec in args.checkout:
            name, path = spec.split("=", 1)
            trees[name] = make_tree(Path(tmp), name, Path(path).resolve())
            names.append(name)
        rows = {name: [] for name in names}
        for s in range(args.sittings):
            for name, tree in trees.items():
                rows[name].append(run(tree, args.rounds))
                r = rows[name][-1]
                phases = " / ".join(" ".join(f"{x:.3f}" for x in ph) for ph in r[4][1:])
                print(f"sitting {s}: {name:10s} mu_r 0.1 {r[1]:.3f}  mu_r 1e-300 {r[2]:.3f}  "
                      f"(mu_r = 0: {r[3]:.3g} particle-steps/s; per phase {phases})", flush=True)
    print(f"{'variant':10s} {'mu_r = 0.1':>11s} {'mu_r = 1e-300':>14s}  (medians over sittings; "
          f"rate relative to mu_r = 0 in the same process)")
    for name, v in rows.items():
        a = np.array(v)
        print(f"{name:10s} {np.median(a[:, 1]):11.3f} {np.median(a[:, 2]):14.3f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
