"""granucol with its step kernels edited, importable beside granucol in one process (for
ablation.py --replay: every variant replayed in the same process as the probe and granucol).

package(edit) copies this checkout's granucol package as ``granucol_<edit>`` (every import
of granucol renamed, kernels/step.py edited as below) into one folder of the temporary
directory, rewriting only the files that changed (so numba's cache of the kernels is reused,
not grown), and imports it. Each edit is a measurement, not a model: some give wrong energy books or other
lever arms; all run the same steps and rebuild at the same pace as granucol.

Edits (of kernels/step.py; an AssertionError names a line that is no longer there):
  no_pair_books  the pair kernel sums no normal or tangential loss and the gather reads none
                 (the wall contacts' losses are still booked into diss_n, diss_t)
  no_books       no_pair_books, and the gather keeps no per-disk books at all (no read-modify-
                 write of diss_n, diss_t)
  one_torque     the probe's torque record: one slot per pair (F_t), each disk's torque its
                 radius times the sum (lever arm r instead of r - delta/2: other dynamics at
                 round-off, the same work as the probe; the two-law kernels only: with a
                 rolling law the couple would be wrong)
  full_floor     the collapse's gather takes the floor into account for every disk, not only
                 for the slots below Simulation._floor_reach (the code before session 11; the
                 same bits)
"""
from __future__ import annotations

import importlib
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HOME = Path(tempfile.gettempdir()) / "granucol_kernel_edits"


def _cut(text, old, new, count=1):
    assert text.count(old) == count, (old, text.count(old))
    return text.replace(old, new)


def _no_pair_books(text):
    text = _cut(text, "                    et += tangential_stored(ct, h_t[p])\n", "")
    text = _cut(text, "                en += ln\n                et += lt\n", "")
    text = _cut(text, "            own[o] = en\n            own[o + U(1)] = et\n", "")
    return _cut(text, "                en = own[o]\n                et = own[o + U(1)]\n",
                "                en = 0.0\n                et = 0.0\n")


def _no_books(text):
    text = _no_pair_books(text)
    return _cut(text, "                diss_n[i] += en\n                diss_t[i] += et\n", "")


def _one_torque(text):
    text = _cut(text, "                    rec[q + U(REC_TI)] = li * ft\n"
                "                    rec[q + U(REC_TJ)] = lj * ft\n",
                "                    rec[q + U(REC_TI)] = ft\n")
    text = _cut(text, "                    rec[q + U(REC_TJ)] = 0.0\n", "")
    text = _cut(text, "                        tq += rec[q + U(REC_TJ)]\n",
                "                        tq += rec[q + U(REC_TI)]\n")
    return _cut(text, "                r = radius[i]\n", "                r = radius[i]\n                tq *= r\n")


def _full_floor(text):
    return _cut(text, "n_walls_i = (1 if i < floor_reach else 0) if HOT else n_walls",
                "n_walls_i = n_walls")


EDITS = {"no_pair_books": _no_pair_books, "no_books": _no_books, "one_torque": _one_torque,
         "full_floor": _full_floor}


def package(edit: str):
    """The module granucol_<edit>: this checkout's package with kernels/step.py edited."""
    name = f"granucol_{edit}"
    if name in sys.modules:
        return sys.modules[name]
    if str(HOME) not in sys.path:
        sys.path.insert(0, str(HOME))
    dest, src = HOME / name, ROOT / "granucol"
    wanted = {f.relative_to(src) for f in src.rglob("*.py")}
    for f in dest.rglob("*.py"):             # files the package no longer has
        if f.relative_to(dest) not in wanted:
            f.unlink()
    for rel in wanted:
        new = re.sub(r"\bgranucol(?=[.\s])", name, (src / rel).read_text())
        if rel.as_posix() == "kernels/step.py":
            edited = EDITS[edit](new)
            assert edited != new, edit
            new = edited
        out = dest / rel
        if not out.exists() or out.read_text() != new:   # unchanged files keep their cache
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(new)
    return importlib.import_module(name)
