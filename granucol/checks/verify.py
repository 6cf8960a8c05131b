"""Verification cases: impacts, rolling, a gas and resting stacks against analytic results.

Every case builds a small scene (two disks, one disk and the floor, a few dozen disks in a box)
and runs it through the same ``Simulation`` driver and kernels as a column collapse. A case
returns ``Check`` rows: a measured quantity, its analytic value, and a tolerance stated from the
theory (round-off, or the O(dt^2) error of velocity Verlet at the stated step). Internal units
(d, m, sqrt(d/g)); speeds in sqrt(g d).

Adapted to 2D disks (I = m r^2/2) from Chung & Ooi, Granular Matter 13, 643 (2011), tests 1-8.
For a disk, the contact-point slip changes by 3x the tangential impulse over m (1 from
translation, m r^2/I = 2 from rotation), so an impact slides throughout when
V_t/V_n > 3 mu (1 + eps) and otherwise ends rolling.

CASES binds every name of checks/registry.py (what --case accepts) to the function that runs
it; the rolling-resistance cases are in rolling_cases.py, the Check row and the parameters of a
hand-built scene in check.py.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from granucol.checks import registry, rolling_cases
from granucol.checks.check import KL, Check, crossing, scene_parameters
from granucol.core.model import ModelParameters
from granucol.kernels.walton_braun import contact_time as collision_time
from granucol.core.simulation import Simulation, State

GAP = 1e-4           # initial gap of impact scenes, d


def dt2_tolerance(dt_fraction: float) -> float:
    """Tolerance for quantities with the O(dt^2) error of velocity Verlet: 10 (dt/t_c)^2."""
    return 10.0 * dt_fraction ** 2


def lever_arm_moment(v_n: float, m_eff: float, kl: float, ku: float) -> float:
    """Integral of F_n * delta over a Walton-Braun impact at normal speed v_n (m g d t*).

    Loading delta = dm sin(wL t), F = kL delta; unloading delta = d0 + A cos(wU t),
    F = kU A cos(wU t), with dm = v_n sqrt(m*/kL), A = dm kL/kU, d0 = dm - A. The torque of a
    tangential force at the lever arm r - delta/2 falls short of r F_t by F_t delta/2; this
    integral is what that costs a sliding impact (mu/2 of it)."""
    dm = v_n * math.sqrt(m_eff / kl)
    amp = dm * kl / ku
    wl, wu = math.sqrt(kl / m_eff), math.sqrt(ku / m_eff)
    return kl * dm * dm * math.pi / (4 * wl) + ku * amp * ((dm - amp) + amp * math.pi / 4) / wu


@dataclass
class Impact:
    """Record of one impact: contact duration (first touch to the end of the normal force,
    both interpolated between steps), peak overlap, and the velocities after."""
    duration: float
    peak_overlap: float
    vel: np.ndarray
    omega: np.ndarray
    sim: Simulation
    energy0: float
    trace: tuple            # (overlap [steps], normal force [steps]) while in contact


def run_impact(state: State, params: ModelParameters, gap_fn, force_fn, max_time: float) -> Impact:
    """Step a scene one step at a time until the contact has opened again.

    gap_fn(state) -> surface gap (d, negative in contact); force_fn(state) -> normal force on
    the reference disk (for the force-overlap trace). The force ends before the overlap does:
    on the unloading line F = kU (delta - delta0), delta0 = delta_max (1 - kL/kU) > 0, so the
    end of contact is where delta - delta0 crosses zero."""
    sim = Simulation(state, params)
    e = sim.energies()
    energy0 = e.kinetic + e.rotational + e.potential
    dt = params.dt
    t_touch = math.nan
    times, overlaps, forces = [], [], []
    g_prev = gap_fn(state)
    for _ in range(int(max_time / dt) + 1):
        sim.run(1)
        g = gap_fn(state)
        if math.isnan(t_touch) and g < 0.0:
            t_touch = crossing(state.time - dt, g_prev, state.time, g)
        if g < 0.0:
            times.append(state.time)
            overlaps.append(-g)
            forces.append(force_fn(state))
        if not math.isnan(t_touch) and g >= 0.0 and g_prev < 0.0:
            times.append(state.time)
            overlaps.append(-g)
            forces.append(0.0)
            break
        g_prev = g
    sim.run(2)   # let the opened contact be seen once more, so its history is cleared
    overlaps = np.array(overlaps)
    peak = float(overlaps.max()) if overlaps.size else 0.0
    loaded = overlaps - peak * (1.0 - params.kappa_loading / params.kappa_unloading)
    k = int(np.argmax(overlaps)) + int(np.argmax(loaded[np.argmax(overlaps):] <= 0.0))
    t_end = crossing(times[k - 1], loaded[k - 1], times[k], loaded[k]) if k > 0 else math.nan
    return Impact(t_end - t_touch, peak, state.vel.copy(), state.omega.copy(), sim, energy0,
                  (overlaps[:-1], np.array(forces[:-1])))


def two_disks(r1=0.5, r2=0.5, m1=None, m2=None, v1=(0.0, 0.0), v2=(0.0, 0.0), w1=0.0, w2=0.0):
    """Disks 1 (left) and 2 (right) on the x axis at y = 10, GAP apart."""
    st = State.at_rest(np.array([[0.0, 10.0], [r1 + r2 + GAP, 10.0]]), np.array([r1, r2]),
                       side_walls=False)
    if m1 is not None:
        st.mass[0] = m1
    if m2 is not None:
        st.mass[1] = m2
    st.vel[0], st.vel[1] = v1, v2
    st.omega[:] = (w1, w2)
    return st


def pair_gap(st):
    return float(np.hypot(*(st.pos[1] - st.pos[0])) - st.radius[0] - st.radius[1])


def pair_force(st):
    return float(-st.force[0, 0])


def disk_above_floor(r=0.5, v=(0.0, -1.0), w=0.0):
    st = State.at_rest(np.array([[0.0, r + GAP]]), np.array([r]), side_walls=False)
    st.vel[0] = v
    st.omega[0] = w
    return st


def floor_gap(st):
    return float(st.pos[0, 1] - st.radius[0])


def floor_force(st):
    return float(st.force[0, 1])


def _energy_check(name, imp: Impact, inputs, tol=1e-5):
    """The losses of every channel (hysteresis or damping, friction, rolling) = lost kinetic
    energy (case 9)."""
    e = imp.sim.energies()
    lost = imp.energy0 - (e.kinetic + e.rotational + e.potential + e.elastic)
    booked = sum(e.dissipated.values())
    return Check(name, f"dissipated / E_k0 ({' + '.join(e.dissipated)})", booked / imp.energy0,
                 lost / imp.energy0, tol, inputs, scale=1.0)


# -- case 1 ----------------------------------------------------------------------------------
def case_elastic_impact():
    """Equal disks and a disk on the floor, eps = 1: peak overlap v0 sqrt(m*/kL), duration
    pi sqrt(m*/kL), rebound at v0, force on the loading line kL delta."""
    checks = []
    v0 = 1.0
    for label, st, m_eff, gap, force, vn in (
            ("disk-disk", two_disks(v1=(v0 / 2, 0), v2=(-v0 / 2, 0)), 0.5, pair_gap, pair_force,
             lambda imp: imp.vel[1, 0] - imp.vel[0, 0]),
            ("disk-floor", disk_above_floor(v=(0, -v0)), 1.0, floor_gap, floor_force,
             lambda imp: imp.vel[0, 1])):
        p = scene_parameters(eps=1.0, m_eff=m_eff)
        imp = run_impact(st, p, gap, force, 3 * p.collision_time + 1.0)
        inp = {"v0": v0, "m_eff": m_eff, "kL": KL, "dt/t_c": 1 / 200}
        name = f"1 elastic impact, {label}"
        tol = dt2_tolerance(1 / 200)
        checks += [
            Check(name, "peak overlap", imp.peak_overlap, v0 * math.sqrt(m_eff / KL), tol, inp),
            Check(name, "contact duration", imp.duration, math.pi * math.sqrt(m_eff / KL), tol, inp),
            Check(name, "rebound speed / v0", vn(imp) / v0, 1.0, tol, inp),
            Check(name, "max |F - kL delta| / (kL delta_max)",
                  float(np.max(np.abs(imp.trace[1] - KL * imp.trace[0]))) / (KL * imp.peak_overlap),
                  0.0, 1e-9, inp, scale=1.0),
        ]
    return checks


# -- case 2 ----------------------------------------------------------------------------------
RESTITUTIONS = (0.1, 0.3, 0.5, 0.75, 0.9, 1.0)
SPEEDS = (0.05, 0.5, 5.0)


def restitution_sweep(dt_fraction=1 / 400):
    """Equal-disk impacts for every eps in RESTITUTIONS and relative speed in SPEEDS.
    Returns a list of dicts (eps, v0, rebound ratio, duration, peak overlap, impact)."""
    rows = []
    for eps in RESTITUTIONS:
        for v0 in SPEEDS:
            p = scene_parameters(eps=eps, m_eff=0.5, dt_fraction=dt_fraction)
            st = two_disks(v1=(v0 / 2, 0), v2=(-v0 / 2, 0))
            imp = run_impact(st, p, pair_gap, pair_force, 3 * p.collision_time + GAP / v0)
            rows.append({"eps": eps, "v0": v0, "rebound": (imp.vel[1, 0] - imp.vel[0, 0]) / v0,
                         "duration": imp.duration, "peak": imp.peak_overlap,
                         "t_c": p.collision_time, "impact": imp})
    return rows


def case_restitution_sweep(rows=None):
    """Rebound ratio = eps at every speed; peak overlap and the Walton-Braun duration."""
    checks = []
    for row in rows or restitution_sweep():
        eps, v0, imp = row["eps"], row["v0"], row["impact"]
        inp = {"eps": eps, "v0": v0, "m_eff": 0.5, "kL": KL, "dt/t_c": 1 / 400}
        name = f"2 restitution eps={eps:g} v0={v0:g}"
        tol = dt2_tolerance(1 / 400)   # the unloading stage at eps = 0.1 is 1/11 of t_c
        checks += [
            Check(name, "rebound ratio", row["rebound"], eps, tol, inp),
            Check(name, "peak overlap", row["peak"], v0 * math.sqrt(0.5 / KL), tol, inp),
            Check(name, "contact duration", row["duration"], row["t_c"], tol, inp),
            _energy_check(name, imp, inp, tol),
        ]
    return checks


def case_repeated_impacts(n_impacts=6):
    """Two equal disks between the side walls, no gravity, meeting head-on: they bounce off
    each other, then off the walls, then off each other again... Every impact, first or
    repeated, returns eps of the incoming speed, which holds only if the contact history
    (delta_max, the spring) is cleared when a contact opens; after the last separation the
    history table holds no disk-disk rows."""
    eps, v0 = 0.75, 1.0
    p = scene_parameters(eps=eps, m_eff=0.5)
    gap = 0.005
    st = State.at_rest(np.array([[-0.5 - gap, 5.0], [0.5 + gap, 5.0]]), np.array([0.5, 0.5]),
                       half_width=1.0 + 3 * gap, side_walls=True)
    st.vel[0, 0], st.vel[1, 0] = v0 / 2, -v0 / 2
    sim = Simulation(st, p)
    speeds = [abs(st.vel[1, 0])]
    free = True
    while len(speeds) <= n_impacts and st.time < 10.0:
        sim.run(1)
        touching = bool(np.any(st.force[1] != 0.0))
        if free and touching:
            free = False
        elif not free and not touching:
            free = True
            speeds.append(abs(st.vel[1, 0]))
    sim.run(2)
    inp = {"eps": eps, "v0": v0, "wall gap": gap, "dt/t_c": 1 / 200}
    name = "2b repeated impacts, pair and walls"
    checks = [Check(name, f"impact {k} ({'pair' if k % 2 else 'walls'}): speed ratio",
                    speeds[k] / speeds[k - 1], eps, dt2_tolerance(1 / 200), inp)
              for k in range(1, len(speeds))]
    checks.append(Check(name, "impacts seen", float(len(speeds) - 1), float(n_impacts), 0.0, inp))
    checks.append(Check(name, "live disk-disk history rows after separation",
                        float(sim.contact_history()[0].size), 0.0, 0.0, inp, scale=1.0))
    return checks


# -- case 3 ----------------------------------------------------------------------------------
def case_unequal_disks():
    """Size ratio 2 and 10, density ratio 1 and 1000: momentum conserved, rebound of the
    relative velocity eps, duration with m* = m1 m2/(m1 + m2); the light-disk limit (size 10,
    density 1000: mass ratio 1e5) lasts as long as the same disk on a wall, to m1/m2."""
    eps, v0 = 0.75, 1.0
    checks = []
    for size_ratio in (2, 10):
        for density_ratio in (1, 1000):
            r1, r2 = 0.5, 0.5 * size_ratio
            m1, m2 = 1.0, density_ratio * size_ratio ** 2
            m_eff = m1 * m2 / (m1 + m2)
            p = scene_parameters(eps=eps, m_eff=m_eff)
            st = two_disks(r1, r2, m1, m2, v1=(v0, 0.0))
            p0 = m1 * v0
            imp = run_impact(st, p, pair_gap, pair_force, 3 * p.collision_time + 1.0)
            inp = {"r1": r1, "r2": r2, "m1": m1, "m2": m2, "eps": eps, "v0": v0}
            name = f"3 unequal disks size x{size_ratio} density x{density_ratio}"
            momentum = float(m1 * imp.vel[0, 0] + m2 * imp.vel[1, 0])
            tol = dt2_tolerance(1 / 200)
            checks += [
                Check(name, "momentum after / before", momentum / p0, 1.0, 1e-12, inp),
                Check(name, "relative rebound ratio", (imp.vel[1, 0] - imp.vel[0, 0]) / v0, eps,
                      tol, inp),
                Check(name, "contact duration", imp.duration, p.collision_time, tol, inp),
                _energy_check(name, imp, inp),
            ]
            if size_ratio == 10 and density_ratio == 1000:
                # sqrt(m*/m1) = 1 - m1/(2 m2) = 1 - 5e-6: within the O(dt^2) tolerance
                t_wall = collision_time(m1, KL, KL / eps ** 2)
                checks.append(Check(name, "duration / wall duration of the light disk",
                                    imp.duration / t_wall, 1.0, tol, inp))
    return checks


# -- case 4 ----------------------------------------------------------------------------------
OBLIQUE_ANGLES = tuple(range(5, 90, 5))


def oblique_sweep(mu=0.1, eps=0.75, speed=1.0, angles=OBLIQUE_ANGLES):
    """A disk without spin hits the floor at `speed`, angle theta from the normal.
    Returns dicts with the incident and rebound velocities, spin and contact-point slip."""
    rows = []
    for theta in angles:
        vt, vn = speed * math.sin(math.radians(theta)), speed * math.cos(math.radians(theta))
        p = scene_parameters(eps=eps, mu=mu, m_eff=1.0)
        st = disk_above_floor(v=(vt, -vn))
        imp = run_impact(st, p, floor_gap, floor_force, 3 * p.collision_time + GAP / vn)
        r = st.radius[0]
        rows.append({"theta": theta, "vt": vt, "vn": vn, "vt_out": float(imp.vel[0, 0]),
                     "vn_out": float(imp.vel[0, 1]), "spin_out": float(imp.omega[0] * r),
                     "slip_out": float(imp.vel[0, 0] + imp.omega[0] * r),
                     "wall_spring_after": float(np.abs(imp.sim.state.wall_history["xi"]).max()),
                     "mu": mu, "eps": eps, "impact": imp})
    return rows


def case_oblique_impact(rows=None):
    """Sliding regime (V_t/V_n > 3 mu (1+eps) with 20 % margin): tangential restitution
    1 - mu(1+eps) V_n/V_t, spin omega r = -2 mu (1+eps) V_n, rebound angle; every angle: normal
    restitution eps, the spring cleared after separation, energy booked. The spin includes the
    lever arm r - delta/2 (see lever_arm_moment), an O(delta_max/r) = 1e-3 correction."""
    checks = []
    for row in rows or oblique_sweep():
        mu, eps, vt, vn = row["mu"], row["eps"], row["vt"], row["vn"]
        inp = {"theta_deg": row["theta"], "mu": mu, "eps": eps, "speed": math.hypot(vt, vn)}
        name = f"4 oblique impact {row['theta']} deg"
        imp = row["impact"]
        checks += [
            Check(name, "normal restitution", row["vn_out"] / vn, eps, dt2_tolerance(1 / 200), inp),
            Check(name, "floor spring after separation", row["wall_spring_after"], 0.0, 0.0, inp,
                  scale=1.0),
            _energy_check(name, imp, inp),
        ]
        j = mu * (1 + eps) * vn
        tol = dt2_tolerance(1 / 200)
        if vt > 1.2 * 3 * j:
            et = 1 - j / vt
            p = imp.sim.params
            moment = lever_arm_moment(vn, 1.0, p.kappa_loading, p.kappa_unloading)
            spin = -2 * (j - mu * moment / (2 * 0.5))   # m = 1, r = 0.5
            checks += [
                Check(name, "tangential restitution", row["vt_out"] / vt, et, tol, inp),
                Check(name, "spin omega r / V_n (lever arm r - delta/2)", row["spin_out"] / vn,
                      spin / vn, tol, inp),
                Check(name, "rebound angle (deg)", math.degrees(math.atan2(row["vt_out"], row["vn_out"])),
                      math.degrees(math.atan2(vt * et, eps * vn)), tol, inp),
            ]
    return checks


# -- case 5 ----------------------------------------------------------------------------------
def case_spin_impacts():
    """(a) A spinning disk dropped on the floor slides throughout when omega0 r > 3 mu(1+eps)V_n:
    it leaves with v_t = -mu(1+eps)V_n sign(omega0) and loses 2 mu(1+eps) V_n of |omega r|
    (less the lever-arm correction of case 4); its angular momentum about the contact point, I omega - m r v_x, is conserved
    to O(delta_max / r). (b) Two disks meeting head-on with equal spins (surfaces slipping):
    mirror-symmetric outcome, zero total momentum, total angular momentum conserved to round-off;
    with opposite spins (surfaces moving together): no friction, spins unchanged."""
    checks = []
    mu, eps, vn = 0.3, 0.75, 1.0
    for w0 in (10.0, -10.0):
        p = scene_parameters(eps=eps, mu=mu, m_eff=1.0)
        st = disk_above_floor(v=(0.0, -vn), w=w0)
        r, m = st.radius[0], st.mass[0]
        inertia = 0.5 * m * r * r
        L0 = inertia * w0
        imp = run_impact(st, p, floor_gap, floor_force, 3 * p.collision_time + 1.0)
        j = mu * (1 + eps) * vn
        inp = {"omega0": w0, "V_n": vn, "mu": mu, "eps": eps}
        name = f"5a spinning disk on floor omega0={w0:g}"
        sgn = math.copysign(1.0, w0)
        L1 = inertia * imp.omega[0] - m * r * imp.vel[0, 0]
        moment = lever_arm_moment(vn, 1.0, p.kappa_loading, p.kappa_unloading)
        tol = dt2_tolerance(1 / 200)
        checks += [
            Check(name, "v_t after / (mu (1+eps) V_n)", imp.vel[0, 0] / j, -sgn, tol, inp),
            Check(name, "change of omega r / (mu (1+eps) V_n)", (imp.omega[0] - w0) * r / j,
                  -2 * sgn * (1 - mu * moment / (2 * r * m) / j), tol, inp),
            Check(name, "angular momentum about contact point", L1 / L0, 1.0,
                  2 * math.sqrt(m / KL) * vn / r, inp),
            _energy_check(name, imp, inp),
        ]
    for label, w1, w2 in (("equal", 5.0, 5.0), ("opposite", 5.0, -5.0)):
        p = scene_parameters(eps=eps, mu=mu, m_eff=0.5)
        st = two_disks(v1=(0.5, 0.0), v2=(-0.5, 0.0), w1=w1, w2=w2)

        def ang_mom(s):
            """Total angular momentum about the origin, and the sum of its terms' sizes."""
            terms = np.concatenate([s.inertia * s.omega, s.mass * s.pos[:, 0] * s.vel[:, 1],
                                    -s.mass * s.pos[:, 1] * s.vel[:, 0]])
            return float(np.sum(terms)), float(np.sum(np.abs(terms)))
        L0, L_scale = ang_mom(st)
        imp = run_impact(st, p, pair_gap, pair_force, 3 * p.collision_time + 1.0)
        s = imp.sim.state
        inp = {"omega1": w1, "omega2": w2, "v_rel": 1.0, "mu": mu, "eps": eps}
        name = f"5b two disks, {label} spins"
        pscale = 1.0  # m |v1| + m |v2| before the impact
        checks += [
            Check(name, "total momentum x", float(np.sum(s.mass * s.vel[:, 0])), 0.0, 1e-12, inp, scale=pscale),
            Check(name, "total momentum y", float(np.sum(s.mass * s.vel[:, 1])), 0.0, 1e-12, inp, scale=pscale),
            Check(name, "total angular momentum change / sum of |terms|", ang_mom(s)[0] - L0, 0.0,
                  1e-12, inp, scale=L_scale),
            Check(name, "spin change disk 1 - disk 2 (mirror symmetry)",
                  float((s.omega[0] - w1) - (s.omega[1] - w2) * (1 if label == "equal" else -1)),
                  0.0, 1e-12, inp, scale=abs(w1)),
            _energy_check(name, imp, inp),
        ]
        if label == "opposite":   # with slip, the line of centres turns: no clean normal value
            checks += [
                Check(name, "spin after / before (no slip, no friction)",
                      float(s.omega[0] / w1), 1.0, 1e-12, inp),
                Check(name, "relative rebound ratio", float(s.vel[1, 0] - s.vel[0, 0]), eps,
                      dt2_tolerance(1 / 200), inp)]
    return checks


# -- case 6 ----------------------------------------------------------------------------------
def case_sliding_to_rolling():
    """A disk resting on the floor (gravity on) launched at v0 without spin: friction mu g
    decelerates it, rolling starts at t = v0/(3 mu g) with v = omega r = 2 v0/3; the lost energy
    v0^2/6 is booked as friction work."""
    mu, v0 = 0.4, 1.0
    p = scene_parameters(eps=0.75, mu=mu, m_eff=1.0, dt_fraction=1 / 50, gravity=1.0)
    st = State.at_rest(np.array([[0.0, 0.5 - 1.0 / KL]]), np.array([0.5]), side_walls=False)
    st.vel[0, 0] = v0
    sim = Simulation(st, p)
    r = st.radius[0]
    t_roll = v0 / (3 * mu)
    slip_prev, t_prev, t_stop = v0, 0.0, math.nan
    late_v, late_w = [], []
    while st.time < 2 * t_roll:
        sim.run(1)
        slip = st.vel[0, 0] + st.omega[0] * r
        if math.isnan(t_stop) and slip <= 0.0:
            t_stop = crossing(t_prev, slip_prev, st.time, slip)
        slip_prev, t_prev = slip, st.time
        if st.time > 1.5 * t_roll:
            late_v.append(st.vel[0, 0])
            late_w.append(-st.omega[0] * r)
    e = sim.energies()
    inp = {"v0": v0, "mu": mu, "dt/t_c": 1 / 50}
    name = "6 sliding disk starts rolling"
    ke0 = 0.5 * st.mass[0] * v0 ** 2
    lost = ke0 - e.kinetic - e.rotational - e.elastic
    return [
        Check(name, "time rolling starts", t_stop, t_roll, 2 * p.dt / t_roll, inp),  # 2 steps
        # once stuck, the tangential spring rings undamped around the rolling state, at
        # ~1e-3 of v0: compare the means over the last quarter of the run
        Check(name, "mean velocity when rolling / v0", float(np.mean(late_v)) / v0, 2 / 3,
              1e-4, inp),
        Check(name, "mean omega r when rolling / v0", float(np.mean(late_w)) / v0, 2 / 3,
              1e-4, inp),
        Check(name, "friction work / E_k0", e.dissipated_friction / ke0, lost / ke0, 1e-4, inp),
    ]


# -- case 7 ----------------------------------------------------------------------------------
GAS_DT_FRACTIONS = (1 / 20, 1 / 40, 1 / 80, 1 / 160)
GAS_SEEDS = tuple(range(8))
GAS_STIFFNESS = 1.0e4      # softer than the paper's so that t_c/160 over 10 t* stays cheap


def elastic_gas(dt_fraction, seed=0, n_side=6, duration=10.0, kl=GAS_STIFFNESS, integrator="verlet"):
    """Frictionless elastic disks (eps = 1, mu = 0) in a box with walls at x = +/-5 and the
    floor, under gravity (which keeps them in the open box), random velocities ~ sqrt(g d).
    Returns the largest total-energy error over `duration` (t*), relative to the initial
    kinetic energy, sampled every 0.05 t*."""
    rng = np.random.default_rng(seed)
    n = n_side * n_side
    radius = 0.5 * (1.0 + 0.1 * (2 * rng.random(n) - 1))
    gx, gy = np.meshgrid(np.arange(n_side), np.arange(n_side))
    pos = np.column_stack([-5 + 0.8 + 1.6 * gx.ravel(), 0.8 + 1.6 * gy.ravel()])
    st = State.at_rest(pos, radius, half_width=5.0, side_walls=True)
    st.vel[:] = rng.standard_normal((n, 2))
    p = scene_parameters(eps=1.0, mu=0.0, m_eff=float(st.mass.min()), dt_fraction=dt_fraction,
                         gravity=1.0, kl=kl, integrator=integrator)
    sim = Simulation(st, p)
    e = sim.energies()
    e0, ek0 = e.total, e.kinetic
    worst = 0.0
    chunk = max(int(0.05 / p.dt), 1)
    while st.time < duration:
        sim.run(chunk)
        worst = max(worst, abs(sim.energies().total - e0) / ek0)
    return worst


def gas_errors():
    """{dt_fraction: mean over GAS_SEEDS of the largest energy error}."""
    return {f: float(np.mean([elastic_gas(f, seed) for seed in GAS_SEEDS]))
            for f in GAS_DT_FRACTIONS}


def case_elastic_gas(errors=None):
    """The energy error of velocity Verlet falls as dt^2: the exponent fitted over
    dt = t_c/20 ... t_c/160 (each point the mean over 8 gases of the largest error in 10 t*)
    is 2 within 0.25 (the seed-to-seed scatter of single collisions' phases); and the error
    at t_c/160 is below 1e-3 of the kinetic energy."""
    errors = errors or gas_errors()
    f = np.array(sorted(errors))
    e = np.array([errors[k] for k in f])
    slope = float(np.polyfit(np.log(f), np.log(e), 1)[0])
    inp = {"dt/t_c": [float(x) for x in f], "mean max energy error / E_k0": [float(x) for x in e],
           "n_disks": 36, "duration": 10.0, "seeds": len(GAS_SEEDS), "kL": GAS_STIFFNESS}
    return [Check("7 elastic gas in a box", "order of the energy error in dt", slope, 2.0,
                  0.125, inp),
            Check("7 elastic gas in a box", "max energy error / E_k0 at dt = t_c/160",
                  float(e[0]), 0.0, 1e-3, inp, scale=1.0)]


# -- case 8 ----------------------------------------------------------------------------------
def case_resting_stack(n_stack=5, n_collision_times=1000):
    """One disk, and a stack of n_stack equal disks, resting on the floor under gravity: the
    overlap under disk k (counted from the top, 1-based) is k m g / kL; after many collision
    times nothing has moved beyond the random walk of position round-off."""
    checks = []
    for n in (1, n_stack):
        overlap = np.arange(n, 0, -1) * 1.0 / KL          # under disk i (0 = bottom)
        y = np.empty(n)
        y[0] = 0.5 - overlap[0]
        for i in range(1, n):
            y[i] = y[i - 1] + 1.0 - overlap[i]
        st = State.at_rest(np.column_stack([np.zeros(n), y]), np.full(n, 0.5), side_walls=False)
        p = scene_parameters(eps=0.75, mu=0.5, m_eff=1.0, dt_fraction=1 / 50, gravity=1.0)
        sim = Simulation(st, p)
        steps = n_collision_times * 50
        sim.run(steps)
        meas = np.concatenate([[0.5 - st.pos[0, 1]], 1.0 - np.diff(st.pos[:, 1])])
        # undamped (unloading-line) vibration driven by round-off of the positions: a random
        # walk of sqrt(steps) position ulps, in units of m g / kL
        tol = 4.0 * math.sqrt(steps) * np.finfo(float).eps * float(y[-1]) * KL
        inp = {"n_disks": n, "kL": KL, "t / t_c": n_collision_times, "steps": steps}
        name = f"8 resting {'disk' if n == 1 else f'stack of {n}'}"
        checks += [
            Check(name, "floor overlap / (n m g / kL)", float(meas[0] / overlap[0]), 1.0,
                  tol / n, inp),
            Check(name, "max overlap error / (m g / kL)",
                  float(np.max(np.abs(meas - overlap)) * KL), 0.0, tol, inp, scale=1.0),
            Check(name, "max speed / (g t_c)",
                  float(np.max(np.abs(st.vel)) / p.collision_time), 0.0, tol, inp, scale=1.0),
        ]
    return checks



# -- case 13: a disk resting on two fixed disks (the glued floor's pocket) --------------------
TWO_SUPPORT_TILTS = (0.0, 10.0, 20.0)   # degrees


def two_support_forces(alpha: float, beta: float, m: float = 1.0, g: float = 1.0) -> tuple:
    """Static normal forces (m g) on a disk resting on two fixed disks whose contact normals lie
    at alpha (rad) either side of the vertical, gravity tilted by beta towards support 2, zero
    tangential force: N1 = m g sin(alpha - beta)/sin 2 alpha, N2 = m g sin(alpha + beta)/sin 2 alpha
    (beta = 0: m g / (2 cos alpha) each)."""
    s2a = math.sin(2.0 * alpha)
    return m * g * math.sin(alpha - beta) / s2a, m * g * math.sin(alpha + beta) / s2a


def two_supports(alpha: float, beta: float, kl: float, r: float = 0.5, big_r: float = 0.5,
                 height: float = 3.0) -> State:
    """A disk of radius r at (0, height) on two glued disks of radius big_r, each at its static
    overlap delta_k = N_k / kL (the loading line) along its contact normal, no history.
    Gravity stays -y: the tilt beta is the supports turned by -beta about the disk (the same
    statics), support 1 at alpha + beta left of the downward vertical, support 2 at
    alpha - beta right of it."""
    n1, n2 = two_support_forces(alpha, beta, m=(2.0 * r) ** 2)
    top = np.array([0.0, height])
    dirs = [(-math.sin(alpha + beta), -math.cos(alpha + beta)),
            (math.sin(alpha - beta), -math.cos(alpha - beta))]
    glued = np.array([top + (r + big_r - n / kl) * np.array(u) for n, u in zip((n1, n2), dirs)])
    st = State.at_rest(top[None, :], np.array([r]), side_walls=False)
    st.glued_pos, st.glued_radius = glued, np.full(2, big_r)
    return st


def case_two_supports(tilts=TWO_SUPPORT_TILTS, n_collision_times=1000, rolling_friction=None):
    """A disk (d = 1, m = 1) resting on two touching fixed disks (d = 1: alpha = 30 deg), placed
    at its static overlaps with zero tangential history, under gravity tilted by beta in
    ``tilts`` (degrees, < 30): an exact equilibrium for every mu (and every rolling friction,
    there being no relative rotation; ``rolling_friction`` is passed to the parameters once
    the law has it). Through the glued-floor path of the Simulation (fixed disks as slots of
    inverse mass 0), for 1000 t_c: normal forces against N1, N2 (two_support_forces), tangential
    forces, net force and torque on the disk zero, the fixed disks and the disk not moved.
    Tolerance: the round-off random walk of case 8, 4 sqrt(steps) eps y kL in m g."""
    kl, frac = 1.0e5, 1 / 50
    alpha = math.radians(30.0)
    p = scene_parameters(eps=0.75, mu=0.5, kl=kl, m_eff=1.0, dt_fraction=frac, gravity=1.0)
    if rolling_friction is not None:
        import dataclasses
        p = dataclasses.replace(p, rolling_friction=rolling_friction,
                                wall_rolling_friction=rolling_friction)
    checks = []
    for beta_deg in tilts:
        beta = math.radians(beta_deg)
        st = two_supports(alpha, beta, kl)
        glued0, pos0 = st.glued_pos.copy(), st.pos.copy()
        sim = Simulation(st, p)
        steps = int(round(n_collision_times / frac))
        sim.run(steps)
        ids_i, ids_j, f_n, f_t = sim.contact_forces()
        by_support = {int(j) - 1: (float(fn), float(ft)) for j, fn, ft in zip(ids_j, f_n, f_t)}
        n_exp = two_support_forces(alpha, beta)
        tol = 4.0 * math.sqrt(steps) * np.finfo(float).eps * 3.0 * kl
        inp = {"alpha_deg": 30.0, "beta_deg": beta_deg, "kL": kl, "mu": p.friction,
               "t / t_c": n_collision_times, "steps": steps}
        if rolling_friction is not None:
            inp["rolling_friction"] = rolling_friction
        name = f"13 disk on two fixed disks beta={beta_deg:g}" + (
            f" mu_r={rolling_friction:g}" if rolling_friction else "")
        n_meas = [by_support.get(k, (math.nan, math.nan)) for k in (0, 1)]
        checks += [
            Check(name, "contacts closed", float(len(by_support)), 2.0, 0.0, inp),
            Check(name, "N1 / (m g sin(a-b)/sin 2a)", n_meas[0][0] / n_exp[0], 1.0, tol / n_exp[0], inp),
            Check(name, "N2 / (m g sin(a+b)/sin 2a)", n_meas[1][0] / n_exp[1], 1.0, tol / n_exp[1], inp),
            Check(name, "max |T| / (m g)", max(abs(n_meas[0][1]), abs(n_meas[1][1])), 0.0, tol, inp, scale=1.0),
            Check(name, "net force on the disk / (m g)", float(np.hypot(*st.force[0])), 0.0, tol, inp, scale=1.0),
            Check(name, "net torque on the disk / (m g r)", float(abs(st.torque[0]) / 0.5), 0.0, tol, inp, scale=1.0),
            Check(name, "disk displacement / (m g / kL)", float(np.hypot(*(st.pos[0] - pos0[0])) * kl), 0.0,
                  tol, inp, scale=1.0),
            Check(name, "fixed disks' displacement (d)", float(np.max(np.abs(sim.glued_positions() - glued0))),
                  0.0, 0.0, inp, scale=1.0),
        ]
    return checks


# -- case 10: the hooke law (LAMMPS gran/hooke/history) ---------------------------------------
HOOKE_RESTITUTIONS = (0.3, 0.75, 0.95)
HOOKE_SPEEDS = (0.05, 5.0)


def hooke_parameters(eps=0.75, kn=KL, m_eff=0.5, dt_fraction=1 / 400, mu=0.0,
                     gravity=0.0) -> ModelParameters:
    """contact.normal = "hooke" with linear_history: gamma_n from eps for the reference pair
    (two disks of diameter d, m* = 1/2), gamma_t = gamma_n / 2, dt = dt_fraction * t_c(m_eff)."""
    from granucol.kernels import hooke
    gamma_n = hooke.damping(eps, kn)
    tc = math.pi / math.sqrt(kn / m_eff - 0.25 * gamma_n ** 2)
    return ModelParameters(kappa_loading=kn, kappa_unloading=kn, kappa_tangential=2 / 7 * kn,
                           friction=mu, wall_friction=mu, restitution=eps, collision_time=tc,
                           dt=dt_fraction * tc, neighbor_skin=0.3, gravity=gravity,
                           normal_law="hooke", tangential_law="linear_history",
                           damping_normal=gamma_n, damping_tangential=0.5 * gamma_n)


def damped_impact(kn, gamma_n, m_eff, v0):
    """Analytic head-on impact of the spring-dashpot delta'' + gamma delta' + (kn/m) delta = 0,
    delta(0) = 0, delta'(0) = v0, to the end of the overlap: (restitution, duration, peak
    overlap). delta = v0/w e^(-gamma t/2) sin(w t), w = sqrt(kn/m - gamma^2/4)."""
    w = math.sqrt(kn / m_eff - 0.25 * gamma_n ** 2)
    tc = math.pi / w
    t_peak = math.atan2(2.0 * w, gamma_n) / w
    peak = v0 / w * math.exp(-0.5 * gamma_n * t_peak) * math.sin(w * t_peak)
    return math.exp(-0.5 * gamma_n * tc), tc, peak


def case_hooke_impact():
    """The linear spring-dashpot of LAMMPS gran/hooke/history (contact.normal = "hooke"),
    head-on, no gravity: equal disks (m* = 1/2, the pair gamma_n is derived for, so the
    rebound is eps itself) and a disk on the floor (m* = 1: eps(1) = exp(-gamma_n t_c/2) <
    eps, as in LAMMPS), for eps in HOOKE_RESTITUTIONS and speeds HOOKE_SPEEDS. Rebound ratio,
    contact duration (to the end of the overlap: the force is not clipped, as LAMMPS without
    limit_damping) and peak overlap against the analytic damped oscillator. The dashpot force
    is evaluated with the drift's velocity, half a step old, which makes the error first
    order: tolerance 10 (dt/t_c)."""
    from granucol.kernels import hooke
    checks = []
    frac = 1 / 400
    for eps in HOOKE_RESTITUTIONS:
        for label, m_eff in (("disk-disk", 0.5), ("disk-floor", 1.0)):
            for v0 in HOOKE_SPEEDS:
                p = hooke_parameters(eps=eps, m_eff=m_eff, dt_fraction=frac)
                if m_eff == 0.5:
                    st, gap, force = two_disks(v1=(v0 / 2, 0), v2=(-v0 / 2, 0)), pair_gap, pair_force
                    vn = lambda imp: imp.vel[1, 0] - imp.vel[0, 0]  # noqa: E731
                else:
                    st, gap, force = disk_above_floor(v=(0, -v0)), floor_gap, floor_force
                    vn = lambda imp: imp.vel[0, 1]  # noqa: E731
                imp = run_impact(st, p, gap, force, 3 * p.collision_time + GAP / v0)
                e, tc, peak = damped_impact(KL, p.damping_normal, m_eff, v0)
                inp = {"eps": eps, "v0": v0, "m_eff": m_eff, "kn": KL,
                       "gamma_n": p.damping_normal, "dt/t_c": frac}
                name = f"10 hooke {label} eps={eps:g} v0={v0:g}"
                tol = 10 * frac
                checks += [
                    Check(name, "rebound ratio", vn(imp) / v0, e, tol, inp),
                    Check(name, "contact duration", imp.duration, tc, tol, inp),
                    Check(name, "peak overlap", imp.peak_overlap, peak, tol, inp),
                ]
    e_ref = hooke.restitution(0.5, hooke_parameters(eps=0.75))
    checks.append(Check("10 hooke reference pair", "analytic eps(m* = 1/2) / eps", e_ref / 0.75,
                        1.0, 1e-12, {"eps": 0.75}))
    return checks


CASES = {
    "elastic": case_elastic_impact,
    "restitution": case_restitution_sweep,
    "repeated": case_repeated_impacts,
    "unequal": case_unequal_disks,
    "oblique": case_oblique_impact,
    "spin": case_spin_impacts,
    "rolling": case_sliding_to_rolling,
    "gas": case_elastic_gas,
    "resting": case_resting_stack,
    "hooke": case_hooke_impact,
    "rolling-stop": rolling_cases.case_rolling_stop,
    "rocking": rolling_cases.case_rocking,
    "two-supports": lambda: case_two_supports() + case_two_supports(rolling_friction=0.1),
}
if tuple(CASES) != registry.NAMES:   # the registry is what --case accepts and --help lists
    raise RuntimeError(f"verify.CASES {list(CASES)} and checks/registry.py {list(registry.NAMES)} "
                       f"must name the same cases in the same order")


SWEEPS = {"restitution": restitution_sweep, "oblique": oblique_sweep, "gas": gas_errors}


def run_all(names=None, progress=None):
    """Run the named cases (all by default; '_' in a name is read as '-'). Returns (checks,
    data) with data the raw sweeps of cases 2, 4 and 7 (for the figures), keyed by case name.
    ``progress(name, checks, seconds)``, when given, is called as each case finishes."""
    keys = [registry.canonical(n) for n in names] if names else list(CASES)
    unknown = {n for n, k in zip(names or (), keys) if k not in CASES}
    if unknown:
        raise ValueError(f"unknown verification case(s) {sorted(unknown)}; known: {list(CASES)}")
    checks, data = [], {}
    for key in keys:
        start = time.perf_counter()
        if key in SWEEPS:
            data[key] = SWEEPS[key]()
            done = CASES[key](data[key])
        else:
            done = CASES[key]()
        checks += done
        if progress is not None:
            progress(key, done, time.perf_counter() - start)
    return checks, data


def format_table(checks) -> str:
    head = f"{'case':44s} {'quantity':46s} {'measured':>12s} {'expected':>12s} {'rel.err':>9s} {'tol':>8s}  pass"
    lines = [head, "-" * len(head)]
    for c in checks:
        lines.append(f"{c.name:44s} {c.quantity:46s} {c.measured:12.6g} {c.expected:12.6g} "
                     f"{c.rel_error:9.2e} {c.tolerance:8.1e}  {'yes' if c.passed else 'NO'}")
    n_pass = sum(c.passed for c in checks)
    lines.append(f"{n_pass} of {len(checks)} checks passed")
    return "\n".join(lines)
