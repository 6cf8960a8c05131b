"""The paper's model is unchanged bit for bit by the options added after it (issue 14).

A column is prepared and collapsed by this checkout with the new options spelled out at their
off values; every dataset the old code writes (frames, energy series, the final state, the
contact history) must hash the same as the old code's, under its name of today (RENAMED).

Slow tier (CI runs it after the quick tier): the old code itself, BASELINE (the last commit
before rolling resistance and the glued floor, taken from git into a cache folder, compiled
there), and this checkout both run in subprocesses. Without git history (a source archive) the
hashes recorded on the development machine are used instead (tests/data/baseline_hashes.json;
exact on x86-64 with the same numpy/numba).

Quick tier: this checkout in process (the session's compiled kernels) against those recorded
hashes, where numpy, numba and llvmlite are the versions they were checked with (RECORDED_WITH);
with other versions it compares with the old code's run as the slow test does.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from granucol.cli import main

REPO = Path(__file__).resolve().parent.parent
BASELINE = "dd2f1c8"     # the code before issue 14 (rolling resistance, glued floor)
STORED = Path(__file__).parent / "data" / "baseline_hashes.json"

CASES = {
    "walton_braun": """
[material]
restitution = 0.75
friction = 0.5
{material}
[contact]
stiffness = 1.0e5
{contact}
[column]
aspect_ratio = 2.0
n_particles = 120
stripes = 3
{floor}
[prepare]
max_time = 60.0
rest_kinetic_energy = 1e-5

[run]
seed = 12
output = "run.h5"
dt_fraction = 0.05
max_time = 8.0
output_interval = 1.0
arrest_window = 1.0
arrest_min_deposit = 0.25
""",
}
CASES["hooke"] = CASES["walton_braun"].replace("{contact}", 'normal = "hooke"\n{contact}')
NEW_KEYS = {"material": "", "contact": "rolling_friction = 0.0\n",
            "floor": "[floor]\nkind = \"flat\"\n"}
OLD_KEYS = {"material": "", "contact": "", "floor": ""}
# the versions with which the recorded hashes were checked against BASELINE's live run (all 47
# datasets of each case equal, 2026-12-21); the quick test trusts them only with these
RECORDED_WITH = {"numpy": "2.4.6", "numba": "0.68.1", "llvmlite": "0.50.0", "machine": "x86_64"}


def run_hashes(case: str, package_root: Path, keys: dict, work: Path) -> dict:
    """{dataset: sha256} of every dataset of the collapse run of ``case``, made by the
    granucol package under package_root (one thread), but the log."""
    work.mkdir(parents=True, exist_ok=True)
    (work / "case.toml").write_text(CASES[case].format(**keys))
    # this checkout's kernels from this session's cache (keyed by their sources: the quick tier
    # compiled them already); the old tree's in a folder of its own
    cache = os.environ["NUMBA_CACHE_DIR"] if package_root == REPO else str(package_root / ".numba_cache")
    env = dict(os.environ, NUMBA_NUM_THREADS="1", PYTHONPATH=str(package_root), NUMBA_CACHE_DIR=cache)
    where = subprocess.run([sys.executable, "-c", "import granucol; print(granucol.__file__)"],
                           cwd=work, env=env, capture_output=True, text=True, check=True)
    assert Path(where.stdout.strip()).is_relative_to(package_root), where.stdout   # not another copy
    out = subprocess.run([sys.executable, "-m", "granucol.cli", "collapse", "case.toml", "-q"],
                         cwd=work, env=env, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    return file_hashes(work / "run.h5")


def file_hashes(path: Path) -> dict:
    """{dataset: sha256} of every dataset of a run file but the log and the config text."""
    hashes = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name not in ("granucol/log", "parameters/config"):
                hashes[name] = hashlib.sha256(np.ascontiguousarray(obj[()]).tobytes()).hexdigest()
        f.visititems(visit)
    return hashes


def baseline_tree() -> Path | None:
    """The BASELINE package, extracted once into the (git-ignored) numba cache folder."""
    if shutil.which("git") is None:
        return None
    dest = REPO / ".numba_cache" / f"baseline_{BASELINE}"
    if not (dest / "granucol" / "__init__.py").exists():
        dest.mkdir(parents=True, exist_ok=True)
        arch = subprocess.run(["git", "-C", str(REPO), "archive", BASELINE, "granucol"],
                              capture_output=True)
        if arch.returncode != 0:
            return None
        subprocess.run(["tar", "-x", "-C", str(dest)], input=arch.stdout, check=True)
    return dest


def old_hashes(case: str, work: Path) -> dict:
    """The old code's hashes: its live run (from git), else the recorded ones."""
    tree = baseline_tree()
    if tree is not None:
        return run_hashes(case, tree, OLD_KEYS, work)
    return json.loads(STORED.read_text())[case]


def recorded_versions_here() -> bool:
    import platform

    import llvmlite
    import numba
    here = {"numpy": np.__version__, "numba": numba.__version__,
            "llvmlite": llvmlite.__version__, "machine": platform.machine()}
    return here == RECORDED_WITH


# where the old code's datasets are now: the State's history block and losses became named
# groups (runfile.LEGACY_STATE), and each law's loss is booked under its own role (hooke's
# normal loss, which the old code kept as the hysteresis, is the dashpot's damping); the bits
# are the same
RENAMED = {"granucol/state/contact_dmax": "granucol/state/contact_history/delta_max",
           "granucol/state/contact_xi": "granucol/state/contact_history/xi",
           "granucol/state/wall_dmax": "granucol/state/wall_history/delta_max",
           "granucol/state/wall_xi": "granucol/state/wall_history/xi",
           "granucol/state/diss_hyst": "granucol/state/losses/{normal}",
           "granucol/state/diss_fric": "granucol/state/losses/friction",
           "observables/dissipated_hysteresis/value": "observables/dissipated_{normal}/value",
           "observables/dissipated_hysteresis/step": "observables/dissipated_{normal}/step",
           "observables/dissipated_hysteresis/time": "observables/dissipated_{normal}/time"}
NORMAL_LOSS = {"walton_braun": "hysteresis", "hooke": "damping"}
# the old code's zeros for a history column the model does not have (hooke keeps no delta_max):
# the history block holds the model's columns only
NOT_KEPT = {"walton_braun": (), "hooke": ("granucol/state/contact_dmax", "granucol/state/wall_dmax")}


def _assert_same(old: dict, new: dict, case: str):
    assert len(old) > 30                      # frames, energies, the final state, history
    where = {k: RENAMED.get(k, k).format(normal=NORMAL_LOSS[case]) for k in old
             if k not in NOT_KEPT[case]}
    assert where["granucol/state/contact_xi"] in new and where["granucol/state/diss_hyst"] in new
    changed = sorted(k for k in where if new.get(where[k]) != old[k])
    assert not changed, f"datasets differ from the code before issue 14: {changed}"


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_off_options_leave_the_paper_model_bit_for_bit(case, tmp_path):
    new = run_hashes(case, REPO, NEW_KEYS, tmp_path / "new")
    _assert_same(old_hashes(case, tmp_path / "old"), new, case)


@pytest.mark.parametrize("case", sorted(CASES))
def test_off_options_give_the_recorded_bits_of_the_paper_model(case, tmp_path):
    """The quick form: this checkout in process (as many threads as numba has; the bits do
    not depend on it), against the recorded hashes of the old code's run."""
    work = tmp_path / "new"
    work.mkdir()
    (work / "case.toml").write_text(CASES[case].format(**NEW_KEYS))
    assert main(["collapse", str(work / "case.toml"), "-q"]) == 0
    new = file_hashes(work / "run.h5")
    if recorded_versions_here():
        old = json.loads(STORED.read_text())[case]
    else:   # the recorded bits may not hold with other versions: run the old code
        old = old_hashes(case, tmp_path / "old")
    _assert_same(old, new, case)
