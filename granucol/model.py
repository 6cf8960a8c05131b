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

G_SI = 9.81  # m/s^2


def mean_disk_area(size_spread: float) -> float:
    """Mean disk area in d^2 for diameters uniform in [1-s, 1+s]: (pi/4)(1 + s^2/3)."""
    return math.pi / 4.0 * (1.0 + size_spread ** 2 / 3.0)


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

    def as_dict(self) -> dict:
        return asdict(self)


def collision_time(m_eff: float, kappa_loading: float, kappa_unloading: float) -> float:
    """Walton-Braun binary contact duration (pi/2)(sqrt(m*/kL) + sqrt(m*/kU))."""
    return 0.5 * math.pi * (math.sqrt(m_eff / kappa_loading) + math.sqrt(m_eff / kappa_unloading))


MAX_CONTACTS = 6   # most neighbours a disk of a dense 2D packing touches


def stable_time_step(params: ModelParameters, size_spread: float) -> float:
    """Largest stable time step of velocity Verlet (t*): dt < 2/omega_max, with omega_max an
    upper estimate of the fastest vibration, a disk of the smallest mass m_min held by
    MAX_CONTACTS neighbours: omega_max^2 = 2 z (kU + 3 kT) / m_min (unloading normal springs,
    and tangential springs acting on translation and rotation, 1/m + r^2/I = 3/m)."""
    m_min = (1.0 - size_spread) ** 2
    k = params.kappa_unloading + 3.0 * params.kappa_tangential
    return 2.0 / math.sqrt(2.0 * MAX_CONTACTS * k / m_min)


def model_parameters(cfg) -> ModelParameters:
    """Derive kL, kU, kT, t_c and dt from a Config."""
    kl = cfg.contact.stiffness
    ku = cfg.contact.unloading_stiffness
    if ku is None:
        # eps^2 underflows to 0 for absurd eps (1e-200): an infinite kU, which the config
        # checks report as a derived value that is not finite
        eps2 = cfg.material.restitution ** 2
        ku = kl / eps2 if eps2 > 0.0 else math.inf
    m_min = (1.0 - cfg.material.size_spread) ** 2
    tc = collision_time(m_min, kl, ku)
    return ModelParameters(
        kappa_loading=kl, kappa_unloading=ku,
        kappa_tangential=cfg.contact.tangential_stiffness_ratio * kl,
        friction=cfg.material.friction, wall_friction=cfg.wall_friction,
        restitution=math.sqrt(kl / ku), collision_time=tc,
        dt=cfg.run.dt_fraction * tc, neighbor_skin=cfg.run.neighbor_skin)


def si_scales(cfg) -> dict:
    """SI values of the internal units, for the record in run files."""
    d = cfg.material.diameter
    m = cfg.material.density * math.pi * d ** 3 / 6.0   # disk of diameter d weighs as a sphere
    return {"length_m": d, "mass_kg": m, "time_s": math.sqrt(d / G_SI),
            "energy_J": m * G_SI * d, "stiffness_N_per_m": m * G_SI / d}
