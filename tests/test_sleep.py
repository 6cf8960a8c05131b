"""Resting disks asleep (run.sleep, kernels/step.py "Sleep"): a disk at rest falls asleep and
stays exactly where it is, one that is hit wakes, the energy books still close, and a run with
sleep is the same whatever the thread count and when resumed from a snapshot."""
import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import TINY_TOML, contact_rows, params
from granucol.core.config import load_config
from granucol.errors import GranucolError
from granucol.core.model import model_parameters
from granucol.core.simulation import Simulation, State


def sleepy(p, steps=200, speed=0.02, wake=0.5):
    """ModelParameters p with sleep on."""
    return dataclasses.replace(p, sleep_speed=speed, sleep_steps=steps, wake_force=wake)


def total_energy(sim) -> float:
    return sim.energies().total


def test_a_disk_at_rest_falls_asleep_and_stays_put():
    st = State.at_rest(np.array([[0.0, 0.5]]), np.array([0.5]), side_walls=False)
    p = sleepy(params(kl=2e4))
    sim = Simulation(st, p)
    sim.run(3000)      # it settles into the floor (an undamped vibration of ~0.007 sqrt(g d) left)
    assert st.sleep[0, 0] >= p.sleep_steps
    here, e = st.pos.copy(), total_energy(sim)
    sim.run(500)
    assert np.array_equal(st.pos, here) and not st.vel.any() and st.omega[0] == 0.0
    assert total_energy(sim) == pytest.approx(e, abs=1e-12)


def test_a_sleeper_hit_wakes_and_the_books_close():
    """A disk asleep on the floor, another dropped on it: the sleeper wakes at the impact,
    both come to rest again where they rest without sleep, and the energy books close as well
    as without sleep (the kinetic energy a disk has when it falls asleep is booked with the
    friction work)."""
    def run(p):
        st = State.at_rest(np.array([[0.0, 0.5]]), np.array([0.5]), side_walls=False)
        sim = Simulation(st, p)
        sim.run(3000)
        asleep_before = st.sleep[0, 0] >= p.sleep_steps
        drop = State.at_rest(np.array([[0.0, 0.5], [0.0, 1.6]]), np.array([0.5, 0.5]),
                             side_walls=False)
        for name in ("pos", "vel", "omega", "sleep"):
            getattr(drop, name)[0] = getattr(st, name)[0]
        drop.adopt(tuple(st.wall_history), tuple(st.losses))
        for block in ("wall_history", "losses"):
            for name, values in getattr(st, block).items():
                getattr(drop, block)[name][0] = values[0]
        sim = Simulation(drop, p)
        e0 = total_energy(sim)
        woke = False
        for _ in range(3000):
            sim.run(20)
            woke |= bool(drop.sleep[0, 0] < (p.sleep_steps or 1))
        return asleep_before, woke, drop, total_energy(sim) - e0
    p = params(kl=2e4)
    # a wake force above the contacts' undamped vibration (~1 m g), far below the impact's
    asleep_before, woke, on, drift_on = run(sleepy(p, wake=2.0))
    _, _, off, drift_off = run(p)
    assert asleep_before and woke
    # the books close to the integrator's error at the impact (2.6e-5 m g d without sleep)
    assert abs(drift_on) < 1e-4 and abs(drift_off) < 1e-4
    assert (on.sleep[:, 0] >= 200).all()            # both asleep in the end
    assert np.abs(on.pos - off.pos).max() < 0.02    # where they rest without sleep


def calm_box(n=200, seed=5, cols=20):
    """(pos [n, 2], radius [n]): disks in rows 0.02 d apart between walls 10.3 d from the
    centre, at rest; they settle within ~8000 steps of t_c/10."""
    rng = np.random.default_rng(seed)
    r = 0.5 * (1 - 0.1 * rng.random(n))
    x = (np.arange(n) % cols) * 1.02 - cols / 2 * 1.02 + 0.5 + 0.01 * rng.standard_normal(n)
    y = 0.5 + (np.arange(n) // cols) * 1.02
    return np.column_stack([x, y]), r


def settling(p) -> Simulation:
    pos, r = calm_box()
    return Simulation(State.at_rest(pos, r, side_walls=True, half_width=10.3), p)


SETTLING = sleepy(params(kl=2e4, dt_fraction=0.1), steps=100, speed=0.05, wake=1.0)

SCRIPT = r"""
import hashlib, json, sys
import numpy as np
sys.path.insert(0, {tests!r})
from conftest import contact_rows
from test_sleep import SETTLING, settling
import numba
sim = settling(SETTLING)
sim.run(7000)
st = sim.state
h = hashlib.sha256()
for a in (st.pos, st.vel, st.omega, st.force, *st.losses.values(), st.sleep, *contact_rows(sim)):
    h.update(np.ascontiguousarray(a).tobytes())
print(json.dumps({{"hash": h.hexdigest(), "threads": numba.get_num_threads(),
                  "asleep": int((st.sleep[:, 0] >= SETTLING.sleep_steps).sum())}}))
"""


def test_sleep_does_not_depend_on_the_thread_count():
    rows = []
    for threads in (1, 2):
        env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
        res = subprocess.run([sys.executable, "-c", SCRIPT.format(tests=str(Path(__file__).parent))],
                             env=env, capture_output=True, text=True, check=True, timeout=600)
        rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
    assert [r["threads"] for r in rows] == [1, 2]
    assert rows[0]["hash"] == rows[1]["hash"]
    assert 0 < rows[0]["asleep"] < 200        # some asleep, some not: both paths ran


def test_a_run_with_sleep_resumes_bit_for_bit():
    """From a snapshot taken while some disks sleep (their dormant pairs' records are not in
    the State and are rebuilt), the run continues as the uninterrupted one, bit for bit."""
    whole = settling(SETTLING)
    whole.run(7500)
    half = settling(SETTLING)
    half.run(6500)
    snap = half.snapshot()
    asleep = int((snap.sleep[:, 0] >= SETTLING.sleep_steps).sum())
    assert 0 < asleep < snap.n
    then = snap.sleep.copy()
    resumed = Simulation(snap, SETTLING)
    resumed.run(1000)
    a, b = whole.state, resumed.state
    assert not np.array_equal(a.sleep[:, 0] >= 100, then[:, 0] >= 100)    # disks fell asleep or woke since
    for name in ("pos", "vel", "omega", "force", "torque", "sleep"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for block in ("losses", "wall_history"):
        x, y = getattr(a, block), getattr(b, block)
        assert x.keys() == y.keys() and all(np.array_equal(x[k], y[k]) for k in x), block
    assert all(np.array_equal(x, y) for x, y in zip(contact_rows(whole), contact_rows(resumed)))


def test_sleep_keys_are_checked(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY_TOML.replace("[run]", "[run]\nsleep = 1"))
    with pytest.raises(GranucolError, match="sleep"):
        load_config(bad)
    good = tmp_path / "good.toml"
    good.write_text(TINY_TOML.replace("[run]", "[run]\nsleep = true\nsleep_time = 0.5"))
    cfg = load_config(good)
    off, on = model_parameters(cfg), model_parameters(cfg, collapse=True)
    assert not off.sleeps                     # a column is prepared awake
    assert on.sleeps and on.sleep_steps == int(np.ceil(0.5 / on.dt))


def test_a_collapse_with_sleep_says_how_many_rest_asleep(tmp_path, capsys):
    from granucol.cli import main
    from granucol.io.runfile import RunFile
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(TINY_TOML.replace("[run]", "[run]\nsleep = true"))
    assert main(["collapse", str(cfg)]) == 0
    err = capsys.readouterr().err
    with RunFile(tmp_path / "tiny.h5") as f:
        asleep = f.attrs["asleep_final"]
        assert f.state().sleep.shape == (f.state().n, 4)
    assert f"({asleep} of 120 disks asleep)" in err
