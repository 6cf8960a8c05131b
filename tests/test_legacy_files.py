"""Files written before the named history block and the loss roles still open, analyse and
resume: a run file and a checkpoint of the same collapse made by granucol 610d7cb
(tests/data/legacy_610d7cb/README.md says how), whose states hold contact_dmax, contact_xi,
contact_phi, wall_dmax, wall_xi, wall_phi, diss_hyst, diss_fric and diss_roll."""
import gzip
import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from granucol.io.runfile import RunFile, RunWriter, damage
from runhelp import run_here

DATA = Path(__file__).parent / "data" / "legacy_610d7cb"
OLD_NAMES = ("contact_dmax", "contact_xi", "contact_phi", "wall_dmax", "wall_xi", "wall_phi",
             "diss_hyst", "diss_fric", "diss_roll")


def _unpack(name: str, folder: Path) -> Path:
    """The fixture file ``name`` (stored gzipped) in folder, with the config beside it."""
    folder.mkdir(exist_ok=True)
    shutil.copy(DATA / "legacy.toml", folder / "legacy.toml")
    with gzip.open(DATA / f"{name}.gz") as src, open(folder / name, "wb") as dst:
        shutil.copyfileobj(src, dst)
    return folder / name


def _same_state(a, b):
    for name in ("pos", "vel", "omega", "force", "torque", "elastic", "contact_keys"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for block in ("contact_history", "wall_history", "losses"):
        x, y = getattr(a, block), getattr(b, block)
        for k in y:
            assert np.array_equal(x[k], y[k]), (block, k)


def test_the_fixtures_are_of_the_old_layout():
    with h5py.File(gzip.open(DATA / "legacy.h5.gz"), "r") as f:
        assert set(OLD_NAMES) <= set(f["granucol/state"])
        assert "contact_history" not in f["granucol/state"]


def test_an_old_run_file_opens_with_its_history_and_losses_named(tmp_path, capsys):
    path = _unpack("legacy.h5", tmp_path)
    assert damage(path) is None
    with RunFile(path) as run:
        st = run.state()
        with h5py.File(path, "r") as f:
            s = f["granucol/state"]
            assert np.array_equal(st.contact_history["delta_max"], s["contact_dmax"][()])
            assert np.array_equal(st.wall_history["xi"], s["wall_xi"][()])
            assert np.array_equal(st.losses["hysteresis"], s["diss_hyst"][()])
            assert np.array_equal(st.losses["friction"], s["diss_fric"][()])
        assert st.losses["hysteresis"].sum() > 0 and st.contact_history["xi"].size
        assert list(run.energies())[-3:] == ["dissipated_hysteresis", "dissipated_friction",
                                             "dissipated_rolling"]
    for args in (["info", path], ["analyze", path]):
        rc, out, err = run_here(args)
        assert rc == 0, err
    rc, out, _ = run_here(["analyze", path, "--json"])
    energy = json.loads(out)["energy"]
    assert energy["dissipated_hysteresis"] > 0 and energy["dissipated_friction"] > 0
    assert energy["dissipated_direct"] == pytest.approx(
        energy["dissipated_hysteresis"] + energy["dissipated_friction"] + energy["dissipated_rolling"])


def test_an_old_checkpoint_resumes_to_the_old_codes_uninterrupted_run(tmp_path):
    """The checkpoint (t* = 2 of 3) is resumed by this code; the run ends bit for bit where the
    old code's uninterrupted run (legacy.h5) ended, frames and energy series included."""
    old = _unpack("legacy.h5", tmp_path / "old")
    ck = _unpack("legacy.h5.checkpoint", tmp_path / "new")
    assert damage(ck, checkpoint=True) is None
    rc, _, err = run_here(["collapse", ck.parent / "legacy.toml", "--resume", "--quiet"])
    assert rc == 0, err
    new = ck.parent / "legacy.h5"
    with RunFile(old) as a, RunFile(new) as b:
        _same_state(a.state(), b.state())
        ea, eb = a.energies(), b.energies()
        assert list(ea) == list(eb) and all(np.array_equal(ea[k], eb[k]) for k in ea)
        assert np.array_equal(a.frame_times(), b.frame_times())
        for i in range(a.frame_times().size):
            fa, fb = a.frame(i), b.frame(i)
            assert all(np.array_equal(fa[k], fb[k]) for k in ("pos", "vel", "omega"))
    with h5py.File(new, "r") as f:       # written in the new layout
        assert not set(OLD_NAMES) & set(f["granucol/state"])
        assert sorted(f["granucol/state/losses"]) == ["friction", "hysteresis", "rolling"]


def _as_hooke(path: Path):
    """The file's run as a hooke run of the old layout would have it (its normal loss under
    dissipated_hysteresis and diss_hyst): what the old code wrote for contact.normal = hooke."""
    with h5py.File(path, "r+") as f:
        f["parameters"].attrs["normal_law"] = "hooke"
        f["parameters"].attrs["tangential_law"] = "linear_history"


def test_an_old_hooke_file_reads_its_normal_loss_as_the_dashpots(tmp_path):
    path = _unpack("legacy.h5", tmp_path)
    _as_hooke(path)
    with RunFile(path) as run, h5py.File(path, "r") as f:
        assert run.loss_roles == ("damping", "friction", "rolling")
        assert np.array_equal(run.state().losses["damping"], f["granucol/state/diss_hyst"][()])
        en = run.energies()
        assert "dissipated_hysteresis" not in en
        assert np.array_equal(en["dissipated_damping"], f["observables/dissipated_hysteresis/value"][()])


def test_an_old_hooke_checkpoint_goes_on_with_its_series_under_the_dashpots_name(tmp_path):
    ck = _unpack("legacy.h5.checkpoint", tmp_path)
    _as_hooke(ck)
    with h5py.File(ck, "r") as f:
        want = f["observables/dissipated_hysteresis/value"][()]
    writer = RunWriter.reopen(ck, tmp_path / "run.h5", (tmp_path / "legacy.toml").read_text(),
                              ("damping", "friction", "rolling"))
    obs = writer.f["observables"]
    assert "dissipated_hysteresis" not in obs
    assert np.array_equal(obs["dissipated_damping/value"][()], want)
    writer.abandon()
