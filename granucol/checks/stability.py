"""Where the integrators fail: the elastic gas and the dense column at growing time steps.

Both scenes run through Simulation, so they test the kernels the runs use:
* ``gas_energy_error``: the frictionless elastic gas and pile of verify.elastic_gas (eps = 1,
  mu = 0, 36 disks in an open box under gravity). A symplectic integrator keeps its energy
  error bounded; past the stability limit the error grows without bound.
* ``column_blows_up``: a settled column with its walls removed, checked by the run-time Guard
  of the stages every 0.1 t*, as a real collapse is. Past the limit the contacts blow up
  within a few steps.
The measured limits are model.STABLE_OMEGA_DT, which the config checks enforce
(studies/stability_limits.py measures them; tests/test_stability.py checks both sides).
"""
from __future__ import annotations

import dataclasses

from granucol.errors import BlowUp
from granucol.core.model import ModelParameters
from granucol.core.simulation import Simulation, State
from granucol.checks.verify import elastic_gas


def gas_energy_error(dt_fraction: float, integrator: str = "verlet", seed: int = 0,
                     duration: float = 20.0) -> float:
    """Largest |E - E0| / E_k0 of the elastic gas over `duration` (t*); inf if it blew up."""
    try:
        return elastic_gas(dt_fraction, seed, duration=duration, integrator=integrator)
    except BlowUp:
        return float("inf")


def column_blows_up(state: State, params: ModelParameters, dt_fraction: float,
                    integrator: str = "verlet", duration: float = 10.0) -> str:
    """Remove the walls of a settled column (state is not modified) and run `duration` t*
    with dt = dt_fraction * params.collision_time. Returns the Guard's message when the run
    blew up, "" when it survived."""
    from granucol.core.config import Config   # the Guard wants a config only for its advice
    from granucol.pipeline.stages import Guard
    st = state.copy()
    st.step, st.time = 0, 0.0
    p = dataclasses.replace(params, integrator=integrator, dt=dt_fraction * params.collision_time)
    sim = Simulation(st, p)
    sim.set_side_walls(False)
    guard = Guard(sim, Config())
    chunk = max(int(round(0.1 / p.dt)), 1)
    try:
        while st.time < duration:
            sim.run(chunk)
            guard.check()
    except BlowUp as exc:
        return str(exc)
    return ""

