"""Runs that blow up stop with what went wrong and what to change, keeping the last good
checkpoint: non-finite numbers, overlaps too deep, kinetic energy from nowhere."""
import numpy as np
import pytest

from conftest import jammed_box, params
from granucol.cli import main
from granucol.core.config import build_config
from granucol.errors import BlowUp
from granucol.core.progress import Reporter
from granucol.io.runfile import RunFile
from granucol.core.simulation import Simulation, State
from granucol.pipeline.stages import Guard, Stepper
from runhelp import survival_toml

CFG = build_config({"column": {"n_particles": 50}})


def _scene(dt_fraction=1 / 50, jammed=True):
    """Disks in a box with random velocities; jammed: placed with overlaps."""
    pos, vel, omega, radius = jammed_box(n=40, seed=3)
    if not jammed:
        k = np.arange(40)
        pos = np.column_stack([-2.4 + 1.2 * (k % 5), 0.6 + 1.2 * (k // 5)])
    st = State.at_rest(pos, radius, half_width=3.0, side_walls=True)
    st.vel[:] = vel
    st.omega[:] = omega
    return Simulation(st, params(kl=2e4, dt_fraction=dt_fraction))


def test_a_healthy_scene_passes_the_guard():
    sim = _scene()
    stepper = Stepper(sim, Reporter("test", quiet=True, interval=1e9), guard=Guard(sim, CFG))
    assert stepper.run(3000) is False


def test_unstable_time_step_is_caught():
    sim = _scene(dt_fraction=1.5)   # far above the stable limit (the config would refuse it)
    stepper = Stepper(sim, Reporter("test", quiet=True, interval=1e9), guard=Guard(sim, CFG))
    with pytest.raises(BlowUp, match="blew up|overlap|kinetic energy"):
        stepper.run(20000)


def test_energy_from_nowhere_and_non_finite_numbers():
    sim = _scene(jammed=False)
    guard = Guard(sim, CFG)
    guard.check()
    sim.state.vel *= 30.0
    with pytest.raises(BlowUp, match="kinetic energy .* exceeds what gravity can supply"):
        guard.check()
    sim = _scene(jammed=False)
    guard = Guard(sim, CFG)
    sim.state.omega[5] = np.nan
    with pytest.raises(BlowUp, match="non-finite omega"):
        guard.check()
    sim.state.pos[3, 0] = np.inf       # the neighbour grid cannot take it: stop, not crash
    with pytest.raises(BlowUp, match="non-finite positions"):
        sim.rebuild()


def test_soft_contacts_stop_the_run_and_keep_the_checkpoint(tiny_run, tmp_path, capsys):
    """A settled column collapsed with contacts too soft for its weight overlaps past 0.2 of
    the radius while it runs (its preparation at that stiffness is refused up front: below)."""
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(survival_toml("checkpoint_interval = 0.05\n").replace("stiffness = 1.0e5", "stiffness = 40.0")
                   .replace("[column]", f"[column]\npacking = \"file\"\npacking_file = \"{tiny_run / 'tiny_prepared.h5'}\""))
    assert main(["collapse", str(cfg), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "overlap by" in err and "contact.stiffness (now 40)" in err and "the last good checkpoint" in err
    assert "warning: contact.stiffness = 40 is below" in err   # outside the accuracy range
    assert len([line for line in err.splitlines() if "warning:" not in line]) == 1
    assert not (tmp_path / "tiny.h5").exists()
    with RunFile(tmp_path / "tiny.h5.checkpoint", checkpoint=True) as f:
        assert f.checkpoint_attrs["time"] > 0


def test_a_column_too_heavy_for_its_contacts_is_not_prepared(tmp_path, capsys):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(survival_toml("").replace("stiffness = 1.0e5", "stiffness = 40.0"))
    assert main(["prepare", str(cfg), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "prepare.placement_pitch = 1.15: " in err and "raise contact.stiffness (now 40)" in err
    assert not list(tmp_path.glob("tiny*.h5*"))