"""The kernels against the plain float64 reference path (all pairs, dict history)."""
import numpy as np
import pytest

from granucol.checks.reference import ReferenceModel
from granucol.core.simulation import Simulation, State

from conftest import jammed_box, params


def _box_and_reference(p, **reference_options):
    """The jammed box between walls at +/-3 d as a Simulation and as the reference model."""
    pos, vel, omega, radius = jammed_box()
    st = State.at_rest(pos, radius, half_width=3.0, side_walls=True)
    st.vel[:] = vel
    st.omega[:] = omega
    ref = ReferenceModel(pos, vel, omega, radius, p.kappa_loading, p.kappa_unloading,
                         p.kappa_tangential, p.friction, p.wall_friction, p.dt, half_width=3.0,
                         **reference_options)
    return st, Simulation(st, p), ref


@pytest.mark.parametrize("integrator", ["verlet", "euler"])
def test_kernels_match_reference_with_walls_friction_and_hysteresis(integrator):
    p = params(mu=0.4, mu_wall=0.6, dt_fraction=1 / 40, kl=2e4, skin=0.2, integrator=integrator)
    st, sim, ref = _box_and_reference(p, integrator=integrator)
    loaded = 0   # most contacts seen at once with a stretched tangential spring
    for _ in range(30):
        sim.run(10)
        for _ in range(10):
            ref.step()
        loaded = max(loaded, sum(h[0] != 0.0 for h in ref.pairs.values()))
    assert sim.rebuilds > 1, "the test should cross neighbour-list rebuilds"
    assert loaded > 15, "the test should have many frictional contacts"
    scale = np.abs(ref.pos).max()
    np.testing.assert_allclose(st.pos, ref.pos, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(st.vel, ref.vel, rtol=0, atol=1e-8)
    np.testing.assert_allclose(st.omega, ref.omega, rtol=0, atol=1e-7)
    keys, cols = sim.contact_history()
    xi, dmax = cols["xi"], cols["delta_max"]
    n = st.n
    got = {(int(k) // n, int(k) % n): (x, d) for k, x, d in zip(keys, xi, dmax)}
    assert set(got) == set(ref.pairs)
    for key, (x, d) in got.items():
        assert abs(x - ref.pairs[key][0]) < 1e-12 and abs(d - ref.pairs[key][1]) < 1e-12
    # the energy books: losses summed over the run, and the energy stored in the springs now
    e = sim.energies()
    assert ref.dissipated_hysteresis > 0 and ref.dissipated_friction > 0
    got = (e.dissipated_hysteresis, e.dissipated_friction, e.elastic)
    want = (ref.dissipated_hysteresis, ref.dissipated_friction, ref.elastic)
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_kernels_match_reference_with_rolling_resistance():
    import dataclasses
    p = dataclasses.replace(params(mu=0.4, mu_wall=0.6, dt_fraction=1 / 40, kl=2e4, skin=0.2),
                            rolling_friction=0.1, wall_rolling_friction=0.2)
    st, sim, ref = _box_and_reference(p, mu_roll=0.1, mu_roll_wall=0.2)
    rolling = 0   # most contacts seen at once with a loaded rolling spring
    for _ in range(30):
        sim.run(10)
        for _ in range(10):
            ref.step()
        rolling = max(rolling, sum(h[2] != 0.0 for h in ref.pairs.values()))
    assert sim.rebuilds > 1 and rolling > 15
    scale = np.abs(ref.pos).max()
    np.testing.assert_allclose(st.pos, ref.pos, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(st.omega, ref.omega, rtol=0, atol=1e-7)
    keys, cols = sim.contact_history()
    n = st.n
    got = {(int(k) // n, int(k) % n): phi for k, phi in zip(keys, cols["phi"])}
    assert set(got) == set(ref.pairs)
    for key, phi in got.items():
        assert abs(phi - ref.pairs[key][2]) < 1e-12
    phi = st.wall_history["phi"]
    wall = {(i, w): phi[i, w] for i in range(n) for w in range(3) if phi[i, w] != 0.0}
    assert wall and set(wall) == {k for k, h in ref.walls.items() if h[2] != 0.0}
    e = sim.energies()
    assert ref.dissipated_rolling > 0
    got = (e.dissipated_hysteresis, e.dissipated_friction, e.dissipated_rolling, e.elastic)
    want = (ref.dissipated_hysteresis, ref.dissipated_friction, ref.dissipated_rolling, ref.elastic)
    np.testing.assert_allclose(got, want, rtol=1e-9)
