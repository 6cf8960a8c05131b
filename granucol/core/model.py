"""Derived model parameters and the units used inside the simulation.

Internal units: length d (mean diameter), mass m (mass of a disk of diameter d), time
sqrt(d/g) (so g = 1 and t = t*). A disk of diameter D has mass (D/d)^2 (m proportional to r^2,
a uniform 2D disk) and moment of inertia I = m r^2 / 2. Stiffnesses are the paper's
kappa* = kappa d/(m g). Energies are in m g d. SI values are derived from material.diameter
and material.density only to be written out; no result depends on them.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from types import SimpleNamespace

G_SI = 9.81  # m/s^2
INTEGRATORS = ("verlet", "euler")   # run.integrator; their kicks are in kernels.step.KICKS


def mean_disk_area(size_spread: float) -> float:
    """Mean disk area in d^2 for diameters uniform in [1-s, 1+s]: (pi/4)(1 + s^2/3)."""
    return math.pi / 4.0 * (1.0 + size_spread ** 2 / 3.0)


MAX_OVERLAP = 0.2   # a contact deeper than this fraction of the smaller radius is a blow-up


def placement_drop(n: int, half_width: float, size_spread: float, pitch: float,
                   aspect_ratio: float) -> tuple[float, float]:
    """(top of the placement grid, the largest fall onto the settling column), in d, for
    the grid of pipeline.stages.place_disks: rows of cells pitch * d_max high, the column
    settling to about H0 = aspect_ratio * R0."""
    dmax = 1.0 + size_spread
    ncols = max(int(2.0 * half_width / (pitch * dmax)), 1)
    top = math.ceil(n / ncols) * pitch * dmax
    return top, max(top - aspect_ratio * half_width, 0.0)


def impact_overlap(drop: float, size_spread: float, stiffness: float) -> float:
    """Overlap, as a fraction of the radius, of the smallest disk after falling ``drop`` d
    onto resting disks or the floor: the linear loading spring's delta = v sqrt(m / kL) with
    v = sqrt(2 g drop) (m* = m: the disk hit is held by those under it; an upper estimate)."""
    r = 0.5 * (1.0 - size_spread)
    return math.sqrt(2.0 * drop) * math.sqrt((2.0 * r) ** 2 / stiffness) / r


def column_geometry(cfg) -> tuple[int, float]:
    """(N, R0 in d) from [column]: N from half_width and the target a, or R0 from N.

    Uses N * mean_area = packing_fraction * 2 R0 * H0 with H0 = a R0.
    """
    col = cfg.column
    area = mean_disk_area(cfg.material.size_spread)
    a, phi = col.aspect_ratio, col.packing_fraction
    if col.n_particles is not None:
        n = int(col.n_particles)
        return n, math.sqrt(n * area / (2.0 * a * phi))
    if col.half_width is not None:
        r0 = float(col.half_width)
        return max(int(round(2.0 * a * r0 * r0 * phi / area)), 0), r0
    raise ValueError("give column.half_width or column.n_particles")


@dataclass(frozen=True)
class ModelParameters:
    """Everything the kernels need, in internal units (d, m, sqrt(d/g))."""
    kappa_loading: float        # kL*
    kappa_unloading: float      # kU*
    kappa_tangential: float     # kT*
    friction: float             # mu, disk-disk
    wall_friction: float        # mu, disk-floor and disk-wall
    restitution: float          # sqrt(kL/kU), as used
    collision_time: float       # t_c of the stiffest pair (smallest disk on a wall), t*
    dt: float                   # time step, t*
    neighbor_skin: float        # d
    gravity: float = 1.0        # g in internal units
    integrator: str = "verlet"  # run.integrator: a key of kernels.step.KICKS
    normal_law: str = "walton_braun"        # contact.normal: a module of granucol.kernels
    tangential_law: str = "cundall_strack"  # contact.tangential
    damping_normal: float = 0.0             # gamma_n of the hooke law, 1/t*
    damping_tangential: float = 0.0         # gamma_t of the linear_history law, 1/t*
    rolling_friction: float = 0.0           # mu_r, disk-disk (contact.rolling_friction)
    wall_rolling_friction: float = 0.0      # mu_r, disk-floor and disk-wall
    # resting disks asleep (run.sleep; kernels/step.py "Sleep"): off when sleep_steps is 0
    sleep_speed: float = 0.0    # sqrt(g d): a disk slower than this (|v| + |omega| r), its
    #                             contacts' disks too, is quiet...
    sleep_steps: int = 0        # ... and falls asleep after this many quiet steps in a row
    wake_force: float = 0.0     # m g: a sleeper wakes when a contact is stirred or its net force
    #                             (torque / r) moves by more than this from the one it slept with

    @property
    def sleeps(self) -> bool:
        """Whether resting disks fall asleep (the kernels are then built with the sleep code)."""
        return self.sleep_steps > 0

    def as_dict(self) -> dict:
        return asdict(self)


# Measured stability limits (studies/stability_limits.py, docs/speed_accuracy.md) as the
# largest stable dt * omega_fast, omega_fast = sqrt(max(kU, 3 kT) / m) the fastest contact
# vibration of a disk of mass m on a wall (3 kT/m: a tangential spring acts on translation
# and rotation, 1/m + r^2/I = 3/m). The same for both integrators (they share one map).
# "dissipative": settled columns (600 disks, mu = 0.57; 2000 disks, mu = 0.3 and 0.57;
# eps = 0.75) with their walls removed, stable at dt = 0.40 t_c (dt omega = 1.47) for 30 t*,
# blown up at once at 0.42 t_c (1.54);
# "elastic": the frictionless elastic gas and pile of verify.elastic_gas (eps = 1), energy
# error bounded at dt = 0.15 t_c (dt omega = 0.47), growing without bound from 0.2 t_c (0.63).
STABLE_OMEGA_DT = {"dissipative": 1.47, "elastic": 0.47}
MEASURED_RESTITUTION = 0.75   # less dissipative contacts than this get the elastic limit


def tangential_mode_factor(params: ModelParameters) -> float:
    """lambda of the fastest tangential mode of a disk on a wall, omega^2 = lambda kT / m: 3
    without rolling resistance (1/m + r^2/I = 3/m), and with the rolling spring k_r = kT r^2
    the larger root of the coupled translation-rotation problem, 5/2 + sqrt(17)/2 = 4.56
    (docs/rolling_resistance.md section 2.4)."""
    if max(params.rolling_friction, params.wall_rolling_friction) > 0.0:
        c = 1.0
        return 1.5 + c + math.sqrt((1.5 + c) ** 2 - 2.0 * c)
    return 3.0


def max_dt_fraction(params: ModelParameters) -> float:
    """Largest run.dt_fraction = dt / t_c inside the measured stability limit (STABLE_OMEGA_DT)
    for these springs: W / (t_c omega_fast), where t_c omega_fast = (pi/2)(sqrt(k_fast/kL) +
    sqrt(k_fast/kU)) does not depend on the mass."""
    k_fast = max(params.kappa_unloading, tangential_mode_factor(params) * params.kappa_tangential)
    tc_omega = 0.5 * math.pi * (math.sqrt(k_fast / params.kappa_loading)
                                + math.sqrt(k_fast / params.kappa_unloading))
    regime = "dissipative" if params.restitution <= MEASURED_RESTITUTION + 1e-12 else "elastic"
    return STABLE_OMEGA_DT[regime] / tc_omega


def model_parameters(cfg, collapse: bool = False) -> ModelParameters:
    """Derive the springs, t_c and dt from a Config: each law derives its own fields (its
    module's derive: kernels/walton_braun.py, hooke.py, cundall_strack.py, ...), the normal
    law's collision_time gives t_c of the stiffest pair (the smallest disk on a wall), and
    dt = run.dt_fraction t_c. collapse: the parameters of the collapse stage, with run.sleep's
    thresholds when it is on (a column is prepared without sleep: the paper's procedure)."""
    from granucol.kernels.model import law_module
    normal = law_module("normal", cfg.contact.normal)
    tangential_law = cfg.contact.tangential or normal.TANGENTIAL_DEFAULT
    derived = normal.derive(cfg)
    derived.update(law_module("tangential", tangential_law).derive(cfg, derived))
    m_min = (1.0 - cfg.material.size_spread) ** 2
    tc = normal.collision_time(m_min, SimpleNamespace(**derived))
    return ModelParameters(
        **derived, friction=cfg.material.friction, wall_friction=cfg.wall_friction,
        collision_time=tc, dt=cfg.run.dt_fraction * tc, neighbor_skin=cfg.run.neighbor_skin,
        integrator=cfg.run.integrator, normal_law=cfg.contact.normal,
        tangential_law=tangential_law, **_rolling_parameters(cfg),
        **(_sleep_parameters(cfg, tc) if collapse else {}))


def _sleep_parameters(cfg, tc: float) -> dict:
    """run.sleep's thresholds (sleep_steps 0: off); the quiet time in whole steps."""
    r = cfg.run
    if not r.sleep:
        return {}
    return {"sleep_speed": r.sleep_speed, "wake_force": r.wake_force,
            "sleep_steps": max(1, math.ceil(r.sleep_time / (r.dt_fraction * tc)))}


def _rolling_parameters(cfg) -> dict:
    return {"rolling_friction": cfg.contact.rolling_friction,
            "wall_rolling_friction": cfg.wall_rolling_friction}


def si_scales(cfg) -> dict:
    """SI values of the internal units, for the record in run files."""
    d = cfg.material.diameter
    m = cfg.material.density * math.pi * d ** 3 / 6.0   # disk of diameter d weighs as a sphere
    return {"length_m": d, "mass_kg": m, "time_s": math.sqrt(d / G_SI),
            "energy_J": m * G_SI * d, "stiffness_N_per_m": m * G_SI / d}
