"""A committed sweep table is what its sweep file gives: members rerun from their configs
reproduce their rows bit for bit (slow tier: about a minute and a half; CI runs it): two
members of the fast sweep and one of the paper's settings.

Each case reruns one member (prepare and collapse, one thread, in a process of its own as the
sweep runs it) into a scratch folder and compares every column of its row that the run
determines, to the last bit of its printed value: all but the wall-clock seconds.
"""
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
CASES = [   # (sweep file, its committed table, member): one of each settings class
    ("configs/zenit2005/sweep_fast.toml", "docs/reproduction/fast/results.csv", "seed1_mu0.3_a3"),
    ("configs/zenit2005/sweep_fast.toml", "docs/reproduction/fast/results.csv", "seed3_mu0.3_a0.6"),
    ("configs/zenit2005/sweep.toml", "docs/reproduction/results.csv", "seed2_mu0.57_a0.2"),
]
CLOCK_COLUMNS = ("wall_seconds", "prepare_wall_seconds")   # and every timing_* column


def _deterministic(column: str) -> bool:
    return column not in CLOCK_COLUMNS and not column.startswith("timing_")


def committed_row(table: str, name: str) -> dict:
    with open(REPO / table, newline="") as f:
        return next(r for r in csv.DictReader(f) if r["name"] == name)


def rerun_row(sweep_file: str, name: str, folder: Path, columns) -> dict:
    """The member's table row from a fresh run of it in ``folder``: the text of each of
    ``columns`` as the sweep's csv writer prints it."""
    from granucol.study.sweep import load_sweep, member_row, write_members
    sw = load_sweep(str(REPO / sweep_file), output=str(folder))
    write_members(sw)
    m = next(m for m in sw.members if m.name == name)
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    subprocess.run([sys.executable, "-m", "granucol.study.sweep", str(m.toml)], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    row = member_row(m, json.loads(m.report_path.read_text()))
    return {c: ("" if row.get(c) is None else str(row[c])) for c in columns}


@pytest.mark.slow
@pytest.mark.parametrize("sweep_file,table,name", CASES, ids=[c[2] for c in CASES])
def test_member_reruns_bit_for_bit(sweep_file, table, name, tmp_path):
    want = committed_row(table, name)
    got = rerun_row(sweep_file, name, tmp_path, list(want))
    differ = {c: (want[c], got[c]) for c in want if _deterministic(c) and want[c] != got[c]}
    assert not differ, f"{name}: columns that differ from {table} (committed, rerun): {differ}"
