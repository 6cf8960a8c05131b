"""A law is the unit of change: a normal law kept in tests/ (constant_dashpot_law.py) is
registered through granucol.kernels.model.register and runs a collapse; its history column,
of a name of its own, goes through the State, checkpoints and run files by that name."""
import dataclasses
import json
import math
import shutil
import sys
import types

import numpy as np
import pytest

import constant_dashpot_law
from granucol.core.config import config_from_text
from granucol.core.model import model_parameters
from granucol.core.simulation import Simulation, State
from granucol.io.checkpoint import Checkpointer
from granucol.io.runfile import RunFile
from granucol.kernels import model
from runhelp import assert_same_run, run_here

LAWS = """
[material]
restitution = 0.5
friction = 0.4
[contact]
normal = "constant_dashpot"
stiffness = 2e4
"""
CONFIG = "[column]\nn_particles = 60\n" + LAWS


@pytest.fixture
def registered():
    model.register("normal", constant_dashpot_law)
    yield
    model.NORMAL_LAWS.pop(constant_dashpot_law.NAME)


def _collapse(p):
    """A column of 6 x 10 disks (diameters 0.9-0.95, set off by up to 0.025 d) between the
    walls x = -3, 3, settled for 2 t* and released for 6 t*: (state, E0, energies at the end)."""
    rng = np.random.default_rng(3)
    x, y = np.meshgrid(np.arange(6) - 2.5, 0.5 + 1.02 * np.arange(10))
    pos = np.column_stack([x.ravel(), y.ravel()]) + rng.uniform(-0.025, 0.025, (60, 2))
    state = State.at_rest(pos, rng.uniform(0.45, 0.475, 60), half_width=3.0, side_walls=True)
    sim = Simulation(state, p)
    e0 = sim.energies().total
    sim.run(int(2.0 / p.dt))
    sim.set_side_walls(False)
    sim.run(int(6.0 / p.dt))
    return state, e0, sim.energies()


def test_a_law_from_outside_the_package_runs_a_collapse(registered):
    cfg = config_from_text(CONFIG)
    p = model_parameters(cfg)
    assert (p.normal_law, p.tangential_law) == ("constant_dashpot", "cundall_strack")
    assert p.collision_time == constant_dashpot_law.collision_time(
        (1.0 - cfg.material.size_spread) ** 2, p)
    assert model.model_of(p).laws[0] is constant_dashpot_law
    errors = []
    for fraction in (0.1, 0.02):        # dt / t_c
        state, e0, e = _collapse(dataclasses.replace(p, dt=fraction * p.collision_time))
        assert np.abs(state.pos[:, 0]).max() > 8.0          # the column spread beyond its walls
        assert e.potential < 0.5 * e0
        assert e.dissipated_damping > 0.1 * e0              # the dashpot's work, its loss role
        assert e.dissipated_friction > 0.1 * e0
        errors.append(abs(e.total - e0) / e0)
    # the balance closes as dt -> 0, at first order (the dashpot's force takes the drift's
    # velocity, as hooke's: kernels/hooke.py); measured 3.7e-2 and 8.6e-3
    assert errors[1] < 1e-2 and 3.0 < errors[0] / errors[1] < 8.0


def test_the_registered_law_rebounds_as_its_own_dashpot_says(registered):
    """Two disks of diameter d (the reference pair) rebound at eps; a disk on the floor (m_eff
    = 1, twice the reference) at exp(-gamma t_c / 2) with gamma = eta / m: faster than
    hooke's, whose dashpot scales with the mass."""
    p = model_parameters(config_from_text(CONFIG))
    for pos, v0, m_eff in (([[0.0, 5.0], [1.05, 5.0]], [[0.5, 0.0], [-0.5, 0.0]], 0.5),
                           ([[0.0, 0.55]], [[0.0, -1.0]], 1.0)):
        st = State.at_rest(np.array(pos), np.full(len(pos), 0.5), half_width=10.0,
                           side_walls=False)
        st.vel[:] = v0
        # dt = t_c / 100: the dashpot acts on the drift's velocity, first order in dt
        sim = Simulation(st, dataclasses.replace(p, gravity=0.0, dt=0.01 * p.collision_time))
        sim.run(int((0.05 + 3 * constant_dashpot_law.collision_time(m_eff, p)) / sim.params.dt))
        speed = abs(st.vel[0, 1] if len(pos) == 1 else st.vel[1, 0] - st.vel[0, 0])
        eta = 0.5 * p.damping_normal
        want = math.exp(-0.5 * eta / m_eff * constant_dashpot_law.collision_time(m_eff, p))
        assert speed == pytest.approx(want, rel=2e-2)      # of the approach speed 1
    assert want > 0.5        # the heavier contact is less damped than the reference pair


def test_register_refuses_what_is_no_law_and_a_name_taken():
    with pytest.raises(ValueError, match="lacks .*make"):
        model.register("normal", types.SimpleNamespace(
            __name__="half_law", **{a: None for a in model.REQUIRED["normal"] if a != "make"}))
    impostor = types.SimpleNamespace(__name__="impostor",
                                     **{a: None for a in model.REQUIRED["normal"]})
    impostor.NAME = "hooke"
    with pytest.raises(ValueError, match="'hooke' is granucol.kernels.hooke"):
        model.register("normal", impostor)
    with pytest.raises(ValueError, match="unknown kind"):
        model.register("sideways", constant_dashpot_law)


PIPELINE = LAWS + """
[column]
aspect_ratio = 2.0
n_particles = 40
stripes = 2
[prepare]
max_time = 60.0
rest_kinetic_energy = 1e-5
output_interval = 100.0
[run]
seed = 3
output = "dash.h5"
dt_fraction = 0.05
max_time = 3.0
output_interval = 1.0
checkpoint_interval = 1.0
checkpoint_wall_seconds = 0.0
arrest_window = 1.0
arrest_min_deposit = 0.25
arrest_max_creeping = 1.0
"""
COLUMN = constant_dashpot_law.HISTORY[0]     # stroke_start: no law of the package has it


def test_the_registered_laws_history_column_is_checkpointed_resumed_and_stored(
        registered, tmp_path, monkeypatch):
    """prepare + collapse through the command line (in process), each collapse checkpoint
    kept aside; the run resumed from the second (t* = 2) ends bit for bit as the uninterrupted
    run, and the run file holds the law's history column and loss role by their names."""
    kept = []
    write = Checkpointer.write

    def write_and_keep(self, *args, **kw):
        write(self, *args, **kw)
        if self.stage == "collapse":
            kept.append(tmp_path / f"collapse_{len(kept)}.checkpoint")
            shutil.copy(self.path, kept[-1])
    monkeypatch.setattr(Checkpointer, "write", write_and_keep)
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    for d in (ref, cut):
        d.mkdir()
        (d / "dash.toml").write_text(PIPELINE)
    rc, _, err = run_here(["collapse", ref / "dash.toml", "--quiet"])
    assert rc == 0, err
    assert len(kept) >= 2
    with RunFile(kept[1], checkpoint=True) as ck:
        st = ck.state()
        assert ck.checkpoint_attrs["time"] == pytest.approx(2.0, abs=0.01)
        assert st.contact_history[COLUMN].size and np.any(st.contact_history[COLUMN] > 0)
        assert np.any(st.wall_history[COLUMN] > 0)           # the floor's contacts
    shutil.copy(kept[1], cut / "dash.h5.checkpoint")
    monkeypatch.undo()
    rc, _, err = run_here(["collapse", cut / "dash.toml", "--resume", "--quiet"])
    assert rc == 0, err
    assert_same_run(ref / "dash.h5", cut / "dash.h5")
    with RunFile(ref / "dash.h5") as run:
        st = run.state()
        assert sorted(st.contact_history) == sorted(st.wall_history) == [COLUMN, "xi"]
        assert sorted(st.losses) == ["damping", "friction", "rolling"]
        assert "dissipated_damping" in run.energies() and "dissipated_hysteresis" not in run.energies()
    assert run_here(["info", ref / "dash.h5"])[0] == 0
    rc, out, _ = run_here(["analyze", ref / "dash.h5", "--json"])
    energy = json.loads(out)["energy"]
    assert rc == 0 and energy["dissipated_damping"] > 0 and "dissipated_hysteresis" not in energy


def test_two_laws_may_not_share_a_history_column_or_a_loss_role(monkeypatch):
    """The State keeps one array per name: a normal law that names its history column and its
    loss as the tangential law does is refused when the model is laid out."""
    alike = types.ModuleType("alike_law")
    for a in model.REQUIRED["normal"]:
        setattr(alike, a, getattr(constant_dashpot_law, a))
    alike.NAME, alike.HISTORY, alike.LOSS = "alike", ("xi",), "friction"
    monkeypatch.setitem(sys.modules, "alike_law", alike)
    model.register("normal", alike)
    try:
        m = model.ContactModel("alike", "cundall_strack")
        with pytest.raises(ValueError, match="history column 'xi' twice"):
            m.history_columns
        with pytest.raises(ValueError, match="loss role 'friction' twice"):
            m.loss_roles
    finally:
        model.NORMAL_LAWS.pop("alike")
