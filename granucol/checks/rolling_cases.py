"""Verification cases of the rolling resistance (contact.rolling_friction, kernels/rolling_spring.py)
against analytic results: docs/rolling_resistance.md section 3 (a) and (b).

A disk of diameter d (r = 1/2, m = 1, I = 1/8) on the flat floor, kL* = 1e5, kT = (2/7) kL,
mu = 0.57, k_r = kT R*^2 with R* = r on the floor. Internal units (d, m, sqrt(d/g)).

11 rolling to a stop: launched rolling without slip at v0, the rolling couple mu_r r m g
   decelerates it at (2/3) mu_r g; it stops after 3 v0/(2 mu_r g), at 3 v0^2/(4 mu_r g), having
   booked its whole kinetic energy (3/4) m v0^2 as rolling work; with mu_r = 0 it never slows.
12 rocked by a torque: a step torque T0 below half the cap M_m = mu_r r m g rocks the disk
   elastically about theta_s = T0/k_r with the two modes of the coupled tangential and rolling
   springs, booking nothing; above the cap it rolls away at alpha = (T0 - M_m)/(I + m r^2), and
   the work of the torque is the kinetic energy + the rolling work + the stored energy.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from granucol.checks.check import Check, crossing, scene_parameters
from granucol.core.simulation import Simulation, State

ROLL_KL = 1.0e5
ROLL_MU = 0.57
ROLL_DT_FRACTION = 1 / 50
STOP_FRICTIONS = (0.05, 0.1, 0.2)


def _parameters(mu_r: float, dt_fraction: float = ROLL_DT_FRACTION):
    p = scene_parameters(eps=0.75, mu=ROLL_MU, kl=ROLL_KL, m_eff=1.0, dt_fraction=dt_fraction,
                         gravity=1.0)
    return dataclasses.replace(p, rolling_friction=mu_r, wall_rolling_friction=mu_r)


def _disk_on_floor() -> State:
    """A disk of diameter d at its static overlap m g / kL on the floor."""
    return State.at_rest(np.array([[0.0, 0.5 - 1.0 / ROLL_KL]]), np.array([0.5]),
                         side_walls=False)


# -- case 11 ---------------------------------------------------------------------------------
def rolling_stop(mu_r: float, v0: float = 0.5, chunk: int = 50):
    """Run a disk launched rolling at v0 until it has stopped (or for 1.5 t_stop). Returns
    (times, x, v, state, sim) sampled every chunk steps."""
    p = _parameters(mu_r)
    st = _disk_on_floor()
    st.vel[0, 0] = v0
    st.omega[0] = -v0 / (st.radius[0] - 0.5 / ROLL_KL)   # no slip at the lever arm r - delta/2
    sim = Simulation(st, p)
    t_end = 1.5 * 1.5 * v0 / mu_r if mu_r > 0 else 10.0
    times, xs, vs = [0.0], [0.0], [v0]
    while st.time < t_end:
        sim.run(chunk)
        times.append(st.time)
        xs.append(st.pos[0, 0])
        vs.append(st.vel[0, 0])
    return np.array(times), np.array(xs), np.array(vs), st, sim


def case_rolling_stop():
    checks = []
    v0 = 0.5
    for mu_r in STOP_FRICTIONS:
        t, x, v, st, sim = rolling_stop(mu_r, v0)
        k = int(np.argmax(v <= 0.0))
        t_stop = crossing(t[k - 1], v[k - 1], t[k], v[k])
        decel = v[: k // 2 + 1]
        slope = np.polyfit(t[: k // 2 + 1], decel, 1)[0]
        e = sim.energies()
        name = f"11 disk rolls to a stop mu_r={mu_r:g}"
        inp = {"v0": v0, "mu_r": mu_r, "mu": ROLL_MU, "kL": ROLL_KL, "dt/t_c": ROLL_DT_FRACTION}
        # corrections: the lever arm r - delta/2 (1e-5), the spring's loading and recoil
        # (r Phi ~ 1e-5 d) and the stop found between samples (chunk steps, v ~ 2/3 mu_r g dt)
        checks += [
            Check(name, "deceleration / g", -slope, 2 / 3 * mu_r, 1e-4, inp),
            Check(name, "stopping time", t_stop, 1.5 * v0 / mu_r, 2e-3, inp),
            Check(name, "stopping distance", float(x[-1]), 0.75 * v0 ** 2 / mu_r, 1e-3, inp),
            Check(name, "rolling work / (3/4 m v0^2)", e.dissipated_rolling / (0.75 * v0 ** 2),
                  1.0, 1e-3, inp),
            Check(name, "friction work / (3/4 m v0^2)", e.dissipated_friction / (0.75 * v0 ** 2),
                  0.0, 1e-3, inp, scale=1.0),
        ]
    t, x, v, st, sim = rolling_stop(0.0, v0)
    # no slip at the contact point: only the round-off of the resting contact's vibration
    checks.append(Check("11 disk rolls on, mu_r=0", "speed after 10 t* / v0", float(v[-1]) / v0,
                        1.0, 1e-9, {"v0": v0, "mu_r": 0.0}))
    return checks


# -- case 12 ---------------------------------------------------------------------------------
def rocking_modes(p, r=0.5, m=1.0):
    """(omega_k [2], mass-normalised modes [2, 2]) of a disk on the floor in (x, u = r theta):
    M = diag(m, I/r^2), K = [[kT, kT], [kT, kT + k_r/r^2]], k_r = kT r^2."""
    kt = p.kappa_tangential
    inertia = 0.5 * m * r * r
    mass = np.diag([m, inertia / r ** 2])
    stiff = np.array([[kt, kt], [kt, kt + kt]])
    ml = np.diag(1.0 / np.sqrt(np.diag(mass)))
    w2, vec = np.linalg.eigh(ml @ stiff @ ml)
    return np.sqrt(w2), ml @ vec, mass


ROCK_DT_FRACTION = 1 / 200


def rocked_disk(mu_r: float, torque: float, duration: float):
    """A disk on the floor under a constant external torque, applied as an impulse torque dt
    before every step. Returns (times, spring angle phi, omega, external work, energy change of
    the disk and its contact) per step, and the Simulation; the work of an impulse is exactly
    the kinetic energy it adds, T0 dt (omega + kick/2)."""
    p = _parameters(mu_r, ROCK_DT_FRACTION)
    st = _disk_on_floor()
    sim = Simulation(st, p)
    inertia = 0.5 * st.mass[0] * st.radius[0] ** 2
    kick = torque * p.dt / inertia
    e0 = sim.energies().total
    n = int(duration / p.dt)
    times, phi, omega, work, change = (np.empty(n) for _ in range(5))
    w = 0.0
    for s in range(n):
        w += torque * p.dt * (st.omega[0] + 0.5 * kick)
        st.omega[0] += kick
        sim.run(1)
        times[s], phi[s], omega[s], work[s] = st.time, st.wall_history["phi"][0, 0], st.omega[0], w
        change[s] = sim.energies().total - e0
    return times, phi, omega, work, change, sim


def case_rocking():
    checks = []
    mu_r = 0.1
    p = _parameters(mu_r)
    r, m = 0.5, 1.0
    cap = mu_r * r * m * 1.0                     # M_m = mu_r R* F_n, F_n = m g, R* = r
    k_r = p.kappa_tangential * r * r
    w, modes, mass = rocking_modes(p)
    period = 2 * math.pi / w[0]
    inp = {"mu_r": mu_r, "mu": ROLL_MU, "kL": ROLL_KL, "k_r": k_r, "dt/t_c": ROCK_DT_FRACTION}

    # below the cap: a step torque of a quarter of the cap (the overshoot reaches half of it)
    t0 = 0.25 * cap
    t, phi, omega, work, change, sim = rocked_disk(mu_r, t0, 3 * period)
    theta_s = t0 / k_r
    q_s = np.array([-r * theta_s, r * theta_s])              # (x, u = r theta) at rest
    amp = modes.T @ mass @ q_s
    exact = (q_s[1] - np.cos(np.outer(t, w)) @ (modes[1] * amp)) / r
    name = "12 disk rocked below the rolling cap"
    checks += [
        Check(name, "max |theta - exact| / theta_s", float(np.max(np.abs(phi - exact)) / theta_s),
              0.0, 0.01, inp, scale=1.0),
        Check(name, "mean theta / theta_s", float(np.mean(phi) / theta_s),
              float(np.mean(exact) / theta_s), 0.01, inp),
        Check(name, "rolling work / (T0 theta_s)",
              sim.energies().dissipated_rolling / (t0 * theta_s), 0.0, 1e-12, inp, scale=1.0),
        Check(name, "max |work - energy change| / (T0 theta_s)",
              float(np.max(np.abs(work - change)) / (t0 * theta_s)), 0.0, 1e-3, inp, scale=1.0),
    ]
    # above the cap: twice the cap rolls it away at (T0 - M_m) / (I + m r^2)
    t0 = 2.0 * cap
    t, phi, omega, work, change, _ = rocked_disk(mu_r, t0, 2.0)
    late = t > 4 * period     # after the transient; its rocking (undamped) averages out
    alpha = np.polyfit(t[late], omega[late], 1)[0]
    name = "12 disk rocked above the rolling cap"
    checks += [
        Check(name, "angular acceleration", float(alpha), (t0 - cap) / (1.5 * m * r * r), 2e-3,
              inp),
        Check(name, "spring torque / cap at the end", float(k_r * abs(phi[-1]) / cap), 1.0, 1e-9,
              inp),
        Check(name, "|work - energy change| / work at the end",
              float(abs(work[-1] - change[-1]) / work[-1]), 0.0, 1e-4, inp, scale=1.0),
    ]
    return checks

