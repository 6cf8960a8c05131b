"""The kernels against stored data made by an independent script (tests/data/
make_reference_data.py, which imports nothing of granucol): the default contact laws case by
case, and two-disk impacts frame by frame (Walton-Braun + Cundall-Strack, and hooke +
linear_history), positions, velocities, spins, energies and losses.

Tolerances: the script and the kernels do the same arithmetic in a different order, so they
agree to round-off (relative 1e-9 over 800 steps of a chaotic-free two-body problem); a
change of the model's conventions (lever arm, when the spring grows, what is booked when a
contact opens) moves these numbers by 1e-4 or more and fails."""
import json
from pathlib import Path

import numpy as np
import pytest

from granucol.kernels.cundall_strack import cundall_strack
from granucol.kernels.walton_braun import walton_braun
from granucol.core.model import ModelParameters
from granucol.core.simulation import Simulation, State

DATA = json.loads((Path(__file__).parent / "data" / "reference_cases.json").read_text())
P = DATA["parameters"]
RTOL, ATOL = 1e-9, 1e-12


def test_walton_braun_cases():
    dm = 0.0
    for case in DATA["walton_braun"]:
        if case["delta"] <= 0.0:   # the contact opened: a new one starts from zero
            dm = 0.0
            continue
        f, dm, loss, stored = walton_braun(case["delta"], dm, P["k_load"], P["k_unload"])
        assert (f, dm, loss, stored) == pytest.approx(
            (case["force"], case["delta_max"], case["loss"], case["stored"]), rel=RTOL, abs=ATOL), case


def test_cundall_strack_cases():
    xi = 0.0
    for case in DATA["cundall_strack"]:
        f, xi, loss, stored = cundall_strack(xi, case["slip"], case["normal_force"], P["k_tangential"], case["mu"])
        assert (f, xi, loss, stored) == pytest.approx(
            (case["force"], case["xi"], case["loss"], case["stored"]), rel=RTOL, abs=ATOL), case


CASES = [("walton_braun", n) for n in sorted(DATA["trajectories"])] + \
        [("hooke", n) for n in sorted(DATA["trajectories_hooke"])]


@pytest.mark.parametrize("law,name", CASES)
def test_two_disk_trajectory(law, name):
    traj = DATA["trajectories" if law == "walton_braun" else "trajectories_hooke"][name]
    disks = traj["initial"]
    pos = np.array([[d["x"], d["y"]] for d in disks])
    st = State.at_rest(pos, np.array([d["r"] for d in disks]), half_width=0.0, side_walls=False)
    st.vel[:] = [[d["vx"], d["vy"]] for d in disks]
    st.omega[:] = [d["w"] for d in disks]
    if law == "walton_braun":
        params = ModelParameters(kappa_loading=P["k_load"], kappa_unloading=P["k_unload"],
                                 kappa_tangential=P["k_tangential"], friction=traj["mu"],
                                 wall_friction=traj["mu"], restitution=P["restitution"],
                                 collision_time=P["collision_time"], dt=P["dt"], neighbor_skin=0.3,
                                 gravity=0.0)
    else:
        H = DATA["hooke_parameters"]
        params = ModelParameters(kappa_loading=H["k_n"], kappa_unloading=H["k_n"],
                                 kappa_tangential=H["k_tangential"], friction=traj["mu"],
                                 wall_friction=traj["mu"], restitution=H["restitution"],
                                 collision_time=H["collision_time"], dt=H["dt"], neighbor_skin=0.3,
                                 gravity=0.0, normal_law="hooke", tangential_law="linear_history",
                                 damping_normal=H["gamma_n"], damping_tangential=H["gamma_t"])
    sim = Simulation(st, params)
    touched = False
    for frame in traj["frames"]:
        if frame["step"]:
            sim.run(traj["every"])
        s, e = sim.state, sim.energies()
        np.testing.assert_allclose(s.pos, frame["pos"], rtol=RTOL, atol=ATOL)
        np.testing.assert_allclose(s.vel, frame["vel"], rtol=RTOL, atol=1e-10)
        np.testing.assert_allclose(s.omega, frame["omega"], rtol=RTOL, atol=1e-10)
        # the data's "dissipated_hysteresis" is the normal law's loss (hooke's: its damping)
        got = (e.kinetic, e.rotational, e.dissipated[sim.model.loss_roles[0]], e.dissipated_friction)
        want = (frame["kinetic"], frame["rotational"], frame["dissipated_hysteresis"], frame["dissipated_friction"])
        np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-12)
        touched |= frame["dissipated_hysteresis"] > 0
    assert touched   # the stored trajectory contains the impact
