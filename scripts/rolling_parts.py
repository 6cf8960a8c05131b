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

Variants:
  current    kernels/step.py as it is
  no_gather  the gather without any rolling code (no rolling loss read, no floor rolling)
  no_books   no_gather, and the pair kernel stores no rolling loss (its torque stays)
  no_division  the pair kernel's R* taken as r_i (no division; wrong couple, same work)
  no_couple  the pair kernel keeps reading and writing the rolling history but computes no
             couple (a closed pair's torque is its tangential one)
  open_zero  an open pair stores a zero rolling loss without reading its rolling history
             (the opening loss is lost from the books; the history is still zeroed)
  closed_zero  a closed pair stores a zero rolling loss (its loss arithmetic unused)
  zero_stores  open_zero and closed_zero: every pair stores a zero rolling loss
  no_pair_store  the pair kernel stores no rolling loss (the gather still reads the record)
  no_gather_read  the gather reads no pair's rolling loss (the floor's rolling stays)
  open_by_dmax  an open pair reads its normal history only (walton_braun's delta_max: not zero
             while closed) and reads, books and clears the others only when it just opened
             (the same bits for walton_braun)
  open_store_always  every open pair stores its rolling history (a zero), whether it just
             opened or not (the code before session 11, which measured it at 0-3 % slower)
  accumulate  the rolling loss added to a per-pair accumulator where it occurs (closed pairs,
             pairs that just opened), the gather reading none: a book folded once per call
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


# the pair kernel's two stores of the rolling loss: an open pair's (its opening loss, with the
# clearing of its history) and a closed pair's
OPEN_STORE = ("                    if phi != 0.0:\n"
              "                        r_lr[p] = rolling_stored(radius[i] * radius[j] / rsum, cr, phi)\n"
              "                        h_r[p] = 0.0\n"
              "                    else:\n"
              "                        r_lr[p] = 0.0\n")
CLOSED_STORE = "                r_lr[p] = lr\n"


def _pair_closed(text, old, new):
    """text with `old` replaced by `new` inside pair_forces."""
    def cut(s):
        assert old in s, old
        return s.replace(old, new)
    return _segment(text, "    def pair_forces", "    def wall_geometry", cut)


ROLLING_CALL = ("                m_roll, lr, hr = rolling_torque((omega[i] - omega[j]) * dt_slip, fn,\n"
                "                                                radius[i] * radius[j] / rsum, cr[0], cr, h_r[p])\n")


def _no_division(text):
    return _pair_closed(text, ROLLING_CALL, ROLLING_CALL.replace("radius[i] * radius[j] / rsum", "radius[i]"))


def _no_couple(text):
    return _pair_closed(text, ROLLING_CALL, "                m_roll, lr, hr = 0.0, 0.0, h_r[p]\n")


def _open_zero(text):
    return _pair_closed(text, OPEN_STORE, "                    r_lr[p] = 0.0\n                    h_r[p] = 0.0\n")


def _closed_zero(text):
    return _pair_closed(text, CLOSED_STORE, "                r_lr[p] = 0.0\n")


def _zero_stores(text):
    return _closed_zero(_open_zero(text))


def _no_pair_store(text):
    return _pair_closed(_pair_closed(text, OPEN_STORE, "                    h_r[p] = 0.0\n"), CLOSED_STORE, "")


def _no_books(text):
    return _no_pair_store(_no_gather(text))


def _no_gather_read(text):
    old = "                        if ROLL:\n                            er += r_lr[p]\n"
    assert old in text, old
    return text.replace(old, "")


def _accumulate(text):
    """The rolling loss added to a per-pair accumulator where it occurs (closed pairs, and an
    open pair that just opened) and not read by the gather: the cost of a book folded into
    the disks once per run call (the fold itself, once per 1000 steps, is not included)."""
    def cut(s):
        s = s.replace(OPEN_STORE, "                    if phi != 0.0:\n                        r_lr[p] += "
                      "rolling_stored(radius[i] * radius[j] / rsum, cr, phi)\n"
                      "                        h_r[p] = 0.0\n")
        assert CLOSED_STORE in s, CLOSED_STORE
        return s.replace(CLOSED_STORE, "                r_lr[p] += lr\n")
    return _no_gather_read(_segment(text, "    def pair_forces", "    def wall_geometry", cut))


OPEN_BRANCH = ("                lt = tangential_stored(ct, h_t[p])\n"
               "                h_n[p] = 0.0\n"
               "                h_t[p] = 0.0\n"
               "                if ROLL:\n")
OPEN_ROLL_END = OPEN_STORE


def _open_by_dmax(text):
    """With a rolling law, an open pair reads only its normal history (walton_braun's delta_max,
    not zero while a contact is closed) and books, reads and clears the others only when it
    just opened; a pair that stays open writes its two loss records and nothing else."""
    def cut(s):
        i = s.index(OPEN_BRANCH)
        j = s.index(OPEN_ROLL_END, i) + len(OPEN_ROLL_END)
        return s[:i] + (
            "                if ROLL:\n"
            "                    if h_n[p] != 0.0:    # it just opened\n"
            "                        lt = tangential_stored(ct, h_t[p])\n"
            "                        phi = h_r[p]\n"
            "                        r_lr[p] = rolling_stored(radius[i] * radius[j] / rsum, cr, phi) \\\n"
            "                            if phi != 0.0 else 0.0\n"
            "                        h_n[p] = 0.0\n"
            "                        h_t[p] = 0.0\n"
            "                        h_r[p] = 0.0\n"
            "                    else:\n"
            "                        lt = 0.0\n"
            "                        r_lr[p] = 0.0\n"
            "                else:\n"
            "                    lt = tangential_stored(ct, h_t[p])\n"
            "                    h_n[p] = 0.0\n"
            "                    h_t[p] = 0.0\n") + s[j:]
    return _segment(text, "    def pair_forces", "    def wall_geometry", cut)


def _open_store_always(text):
    """The code before session 11: every open pair stores its rolling history (a zero) and its
    loss, whether it just opened or not."""
    old = ("                    r_lr[p] = rolling_stored(radius[i] * radius[j] / rsum, cr, phi) \\\n"
           "                        if phi != 0.0 else 0.0\n"
           "                    h_r[p] = 0.0\n")
    return _pair_closed(text, OPEN_STORE, old)


VARIANTS = {"current": lambda t: t, "open_by_dmax": _open_by_dmax,
            "open_store_always": _open_store_always, "no_gather": _no_gather, "no_books": _no_books,
            "accumulate": _accumulate,
            "zero_stores": _zero_stores, "no_pair_store": _no_pair_store,
            "no_gather_read": _no_gather_read,
            "no_division": _no_division, "no_couple": _no_couple, "open_zero": _open_zero,
            "closed_zero": _closed_zero}

CHILD = """
import json, sys
import granucol
assert granucol.__file__.startswith(sys.argv[1]), granucol.__file__
from granucol.checks import bench
d = bench.replay_variants(2000, 1, 1000, int(sys.argv[2]), [("flat", 0.0), ("flat", 0.1), ("flat", 1e-300)])
print(json.dumps([v["relative_to_first"] for v in d["variants"]] + [d["variants"][0]["particle_steps_per_second"]]))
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
                print(f"sitting {s}: {name:10s} mu_r 0.1 {r[1]:.3f}  mu_r 1e-300 {r[2]:.3f}  "
                      f"(mu_r = 0: {r[3]:.3g} particle-steps/s)", flush=True)
    print(f"{'variant':10s} {'mu_r = 0.1':>11s} {'mu_r = 1e-300':>14s}  (medians over sittings; "
          f"rate relative to mu_r = 0 in the same process)")
    for name, v in rows.items():
        a = np.array(v)
        print(f"{name:10s} {np.median(a[:, 1]):11.3f} {np.median(a[:, 2]):14.3f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
