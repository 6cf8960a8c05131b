"""Normal law: Walton & Braun (J. Rheol. 30, 949, 1986) hysteretic linear spring.

Owns: the normal force of a contact from its overlap, its history column ``delta_max`` and its
loss channel (the hysteresis loss, its role ``hysteresis``: State.losses["hysteresis"]).

Loading along F = kL delta (delta_max grows with delta), unloading and reloading along
F = kU (delta - delta0), delta0 = delta_max (1 - kL/kU); never attractive. Written compactly as
    F = max(0, min(kL delta, kU (delta - delta0))).
The energy lost per cycle is the area between the lines, booked as delta_max grows:
    dE = kL/2 (1 - kL/kU) (delta_max_new^2 - delta_max_old^2).
The recoverable energy stored in the spring is kU/2 (delta - delta0)^2 for delta > delta0.
A binary impact at speed v0 rebounds at eps v0, eps = sqrt(kL/kU), for every v0, after
t_c = (pi/2)(sqrt(m*/kL) + sqrt(m*/kU)).

Inputs (internal units d, m, sqrt(d/g)): delta overlap (d, > 0), v_n normal approach speed,
m_eff effective mass and dt_slip the step (all three unused). Output: F_n >= 0 (m g) and the
loss this call (m g d).
Parameters (packed array, see model.py): k_load = kL*, k_unload = kU*, plus the derived
``drop`` = 1 - kL/kU and ``hyst`` = kL/2 (1 - kL/kU), so that the hot loop divides nothing.
"""
import math

from numba import njit

NAME = "walton_braun"
CONFIG_KEYS = ("contact.stiffness", "contact.unloading_stiffness", "material.restitution")
TANGENTIAL_DEFAULT = "cundall_strack"    # contact.tangential when not given
PARAMETERS = ("k_load", "k_unload", "drop", "hyst")
HISTORY = ("delta_max",)
LOSS = "hysteresis"
# delta_max > 0 after every step with an overlap, and F_n = 0 after a step without (an
# overlap that rounds to exactly 0 in a pair counted as closed): kernels/step.py reads a zero
# delta_max of an open pair as "open at the last step too" (with a tangential and a rolling
# law whose springs are zero after a step without normal force, UNLOADED_ZERO)
MARKS_CONTACT = True


def derive(cfg) -> dict:
    """The law's ModelParameters fields from a Config: kL = contact.stiffness, kU =
    contact.unloading_stiffness or else kL / eps^2 (eps = material.restitution), and the
    restitution sqrt(kL/kU) they give; no damping."""
    kl = cfg.contact.stiffness
    ku = cfg.contact.unloading_stiffness
    if ku is None:
        # eps^2 underflows to 0 for absurd eps (1e-200): an infinite kU, which the config
        # checks report as a derived value that is not finite
        eps2 = cfg.material.restitution ** 2
        ku = kl / eps2 if eps2 > 0.0 else math.inf
    return {"kappa_loading": kl, "kappa_unloading": ku, "restitution": math.sqrt(kl / ku),
            "damping_normal": 0.0}


def check(cfg) -> list:
    """The config's errors for this law (messages naming the keys)."""
    ku, kl = cfg.contact.unloading_stiffness, cfg.contact.stiffness
    if ku is not None and ku < kl:
        return [f"contact.unloading_stiffness = {ku!r}: must be >= contact.stiffness ({kl!r}), "
                "else restitution > 1"]
    return []


def parameters(p) -> tuple:
    """Values of PARAMETERS from ModelParameters p."""
    kl, ku = p.kappa_loading, p.kappa_unloading
    return (kl, ku, 1.0 - kl / ku, 0.5 * kl * (1.0 - kl / ku))


def contact_time(m_eff: float, k_load: float, k_unload: float) -> float:
    """Duration (t*) of a binary impact with effective mass m_eff (m), independent of the
    speed: (pi/2)(sqrt(m*/kL) + sqrt(m*/kU))."""
    return 0.5 * math.pi * (math.sqrt(m_eff / k_load) + math.sqrt(m_eff / k_unload))


def collision_time(m_eff: float, p) -> float:
    """contact_time of ModelParameters (or derive's fields) p."""
    return contact_time(m_eff, p.kappa_loading, p.kappa_unloading)


def make(P):
    """The law's kernel functions (load, force, stored), with its parameters at prm[P:]. The
    kernels read the law's history value (delta_max) and store the one force returns."""
    K_LOAD, K_UNLOAD, DROP, HYST = P, P + 1, P + 2, P + 3

    @njit(inline="always")
    def load(prm):
        """The parameters as a tuple of scalars (read once, before a kernel's loop)."""
        return (prm[K_LOAD], prm[K_UNLOAD], prm[DROP], prm[HYST])

    @njit(inline="always")
    def force(delta, v_n, inv_m_sum, dt_slip, c, dm):
        """(F_n, loss, new delta_max) from the old delta_max dm. c: load(prm). The loading
        test selects (no branch: cundall_strack.BRANCH_FREE), the same bits as an `if`."""
        k_load, k_unload, drop, hyst = c
        up = delta > dm
        grow = hyst * (delta * delta - dm * dm)
        loss = grow if up else 0.0
        dm = delta if up else dm
        f_load = k_load * delta
        f_unload = k_unload * (delta - dm * drop)
        f = f_load if f_load < f_unload else f_unload
        return (f if f > 0.0 else 0.0), loss, dm

    @njit(inline="always")
    def stored(delta, c, dm):
        """Recoverable energy kU/2 (delta - delta0)^2."""
        _, k_unload, drop, _ = c
        s = delta - dm * drop
        return 0.5 * k_unload * s * s if s > 0.0 else 0.0

    return load, force, stored


@njit(cache=True)
def walton_braun(delta, delta_max, k_load, k_unload):
    """The law as a scalar function (tests call it directly).

    Returns (force >= 0, new delta_max, hysteresis loss this call, stored elastic energy).
    delta: overlap (> 0); delta_max: largest overlap so far in this contact (0 for a new one).
    """
    if delta > delta_max:
        loss = 0.5 * k_load * (1.0 - k_load / k_unload) * (delta * delta - delta_max * delta_max)
        delta_max = delta
    else:
        loss = 0.0
    delta0 = delta_max * (1.0 - k_load / k_unload)
    f_unload = k_unload * (delta - delta0)
    f_load = k_load * delta
    force = f_load if f_load < f_unload else f_unload
    if force < 0.0:
        force = 0.0
    stored = 0.5 * k_unload * (delta - delta0) ** 2 if delta > delta0 else 0.0
    return force, delta_max, loss, stored
