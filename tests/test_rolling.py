"""Rolling resistance (contact.rolling_friction): the law, its kernels, its books and files."""
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import TINY_TOML, jammed_box, params
from granucol.cli import main
from granucol.core.config import config_from_text as load_config
from granucol.core.model import max_dt_fraction, model_parameters, tangential_mode_factor
from granucol.core.simulation import Simulation, State
from granucol.errors import GranucolError
from granucol.io.runfile import RunFile
from granucol.kernels.model import model_of
from granucol.kernels.rolling_spring import rolling_spring
from runhelp import assert_same_run, run_cli

ROLL_TOML = TINY_TOML.replace("stiffness = 1.0e5\n", "stiffness = 1.0e5\nrolling_friction = 0.1\n")


def test_scalar_law_below_and_at_the_cap():
    kt, r_star, fn, mu_r = 1e4, 0.25, 2.0, 0.1
    k_r = kt * r_star ** 2
    m, phi, loss, stored = rolling_spring(0.0, 1e-6, fn, r_star, kt, mu_r)
    assert (m, phi, loss) == (-k_r * 1e-6, 1e-6, 0.0) and stored == pytest.approx(0.5 * k_r * 1e-12)
    cap = mu_r * r_star * fn
    m, phi, loss, _ = rolling_spring(0.0, 1.0, fn, r_star, kt, mu_r)     # far past the cap
    assert m == pytest.approx(-cap) and phi == pytest.approx(cap / k_r)
    assert loss == pytest.approx(0.5 * k_r * phi * (1.0 - phi))     # trapezoid, from 0
    m, phi2, loss, _ = rolling_spring(phi, -2 * phi, fn, r_star, kt, mu_r)   # back through 0
    assert phi2 == pytest.approx(-phi) and m == pytest.approx(cap) and loss == 0.0


def test_the_model_has_a_rolling_slot_only_when_a_rolling_friction_is_set():
    cfg = load_config(ROLL_TOML)
    p = model_parameters(cfg)
    assert (p.rolling_friction, p.wall_rolling_friction) == (0.1, 0.1)
    assert model_of(p).rolling == "rolling_spring" and model_of(p).width == 3
    off = model_parameters(load_config(TINY_TOML))
    assert model_of(off).rolling == "none" and model_of(off).width == 2
    wall_only = load_config(TINY_TOML.replace("stiffness = 1.0e5\n",
                                              "stiffness = 1.0e5\nwall_rolling_friction = 0.2\n"))
    assert model_of(model_parameters(wall_only)).rolling == "rolling_spring"
    # the fastest tangential mode of a disk on a wall is faster with the rolling spring
    assert tangential_mode_factor(p) == pytest.approx(2.5 + 17 ** 0.5 / 2)
    assert tangential_mode_factor(off) == 3.0
    assert max_dt_fraction(p) <= max_dt_fraction(off)


@pytest.mark.parametrize("bad, msg", [("-0.1", "must be >= 0"), ("3.0", "must be <= 1")])
def test_bad_rolling_friction_is_one_line(bad, msg):
    with pytest.raises(GranucolError, match=msg):
        load_config(TINY_TOML.replace("stiffness = 1.0e5\n", f"stiffness = 1.0e5\nrolling_friction = {bad}\n"))


def _box(mu_r, steps=1500):
    pos, vel, omega, radius = jammed_box(n=300, seed=5, half_width=10.0)
    st = State.at_rest(pos, radius, half_width=10.0, side_walls=True)
    st.vel[:] = vel
    st.omega[:] = omega
    import dataclasses
    p = dataclasses.replace(params(kl=2e4), rolling_friction=mu_r, wall_rolling_friction=mu_r,
                            gravity=1.0)
    sim = Simulation(st, p)
    e0 = sim.energies().total
    sim.run(steps)
    return st, sim, e0


def test_a_rolling_box_closes_its_energy_balance_and_books_rolling_work():
    st, sim, e0 = _box(0.1)
    e = sim.energies()
    assert e.dissipated_rolling > 0.01 * e0
    assert np.any(st.wall_history["phi"] != 0.0) and np.any(sim.contact_history()[1]["phi"] != 0.0)
    off, sim_off, e0_off = _box(0.0)
    assert sim_off.energies().dissipated_rolling == 0.0 and "phi" not in off.wall_history
    # the box starts jammed (overlaps of 1e-2 d): Verlet's error of its first impacts sets
    # the level, the same with and without the rolling spring
    error_off = abs(sim_off.energies().total - e0_off) / e0_off
    assert error_off < 2e-4
    assert abs(e.total - e0) / e0 < 1.5 * error_off


def test_rolling_history_survives_rebuilds_and_snapshots():
    st, sim, _ = _box(0.1, steps=400)
    snap = sim.snapshot()
    again = Simulation(snap, sim.params)
    sim.run(300)
    again.run(300)
    for name in ("pos", "vel", "omega"):
        np.testing.assert_array_equal(getattr(sim.state, name), getattr(again.state, name))
    np.testing.assert_array_equal(sim.state.wall_history["phi"], again.state.wall_history["phi"])
    for role in ("rolling", "friction"):
        np.testing.assert_array_equal(sim.state.losses[role], again.state.losses[role])


SCRIPT = r"""
import hashlib, json, sys, dataclasses
import numpy as np
sys.path.insert(0, {tests!r})
from conftest import jammed_box, params
from granucol.core.simulation import Simulation, State
import numba
out = []
for skin in {skins!r}:   # one box after the other in this process
    pos, vel, omega, radius = jammed_box(n=300, seed=5, half_width=10.0)
    st = State.at_rest(pos, radius, half_width=10.0, side_walls=True)
    st.vel[:] = vel; st.omega[:] = omega
    p = dataclasses.replace(params(kl=2e4, skin=skin), rolling_friction=0.1, wall_rolling_friction=0.05)
    sim = Simulation(st, p)
    sim.run(1500)
    h = hashlib.sha256()
    keys, cols = sim.contact_history()
    for a in (st.pos, st.vel, st.omega, st.torque, st.losses["rolling"], st.wall_history["phi"], keys, cols["phi"]):
        h.update(np.ascontiguousarray(a).tobytes())
    out.append([numba.get_num_threads(), sim.rebuilds, h.hexdigest()])
print(json.dumps(out))
"""


def _hashes(threads, skins):
    """[(threads used, rebuilds, hash)] of the rolling box at each skin, in one process."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", SCRIPT.format(tests=str(Path(__file__).parent), skins=skins)],
                         env=env, capture_output=True, text=True, check=True, timeout=600)
    return [tuple(r) for r in json.loads(out.stdout.strip().splitlines()[-1])]


def test_rolling_is_bit_identical_for_any_thread_count_and_skin():
    (one,), (two, two_wide) = _hashes(1, [0.3]), _hashes(2, [0.3, 0.6])
    assert (one[0], two[0], two_wide[0]) == (1, 2, 2) and two[1] != two_wide[1]
    assert one[2] == two[2] == two_wide[2]


def test_a_rolling_run_resumes_bit_identically_and_reports_the_rolling_work(tmp_path, capsys):
    text = ROLL_TOML.replace("arrest_window = 1.0\n", "arrest_window = 1.0\ncheckpoint_interval = 2.0\n")
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    for d in (ref, cut):
        d.mkdir()
        (d / "tiny.toml").write_text(text)
    assert main(["collapse", str(ref / "tiny.toml"), "-q"]) == 0
    # SIGKILLed while writing its third checkpoint (of the settling), then resumed
    rc, _, _ = run_cli(["collapse", "tiny.toml", "-q"], cut,
                       env={"GRANUCOL_TEST_CRASH_CHECKPOINT": "3:rename"})
    assert rc == -9 and list(cut.glob("*.checkpoint"))
    assert main(["collapse", str(cut / "tiny.toml"), "-q", "--resume"]) == 0
    for name in ("tiny_prepared.h5", "tiny.h5"):
        assert_same_run(ref / name, cut / name)
    capsys.readouterr()
    assert main(["analyze", str(ref / "tiny.h5"), "--json"]) == 0
    energy = json.loads(capsys.readouterr().out)["energy"]
    assert energy["dissipated_rolling"] > 0.0
    assert energy["balance_error_max"] < 1e-3
    assert energy["dissipated_direct"] == pytest.approx(
        energy["dissipated_hysteresis"] + energy["dissipated_friction"] + energy["dissipated_rolling"])


def test_files_written_before_rolling_resistance_still_open(tiny_run, tmp_path):
    old = tmp_path / "old.h5"
    old.write_bytes((tiny_run / "tiny.h5").read_bytes())
    with h5py.File(old, "r+") as f:          # what a file of the code before looked like
        del f["observables/dissipated_rolling"]
        del f["granucol/state/losses/rolling"]
    with RunFile(old) as f:
        st = f.state()
        assert "rolling" not in st.losses and "phi" not in st.wall_history
        assert not f.energies()["dissipated_rolling"].any()
        sim = Simulation(st, model_parameters(f.config()))     # the channel adopted as zeros
        assert not sim.state.losses["rolling"].any()
    assert main(["analyze", str(old), "--json"]) == 0


def test_rolling_on_the_glued_floor_closes_the_balance(tmp_path, capsys):
    text = ROLL_TOML.replace("[prepare]", '[floor]\nkind = "glued"\n\n[prepare]')
    (tmp_path / "tiny.toml").write_text(text)
    assert main(["collapse", str(tmp_path / "tiny.toml"), "-q"]) == 0
    capsys.readouterr()
    assert main(["analyze", str(tmp_path / "tiny.h5"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["floor"] == "glued" and rep["energy"]["dissipated_rolling"] > 0.0
    assert rep["energy"]["balance_error_max"] < 1e-3
