"""A normal law that lives outside the package: a linear spring with a constant dashpot.

    F_n = kn delta + eta v_n,   eta = m_ref gamma_n,
the dashpot's coefficient eta (m / t*) the same for every pair, where hooke's is m_eff gamma_n:
the two laws agree for the reference pair (two disks of diameter d, m_ref = 1/2), and a pair
heavier than it rebounds faster here than with hooke. gamma_n from material.restitution as
hooke.damping gives it. Its history column ``stroke_start`` (d), a name no law of the package
uses, is the overlap at the end of the last step (0 for a contact that opened since): the
dashpot's work is booked along the stroke it made this step, eta v_n (delta - stroke_start)
(m g d; hooke books eta v_n^2 dt), under its loss role ``damping``. Stored energy kn delta^2 / 2.

tests/test_law_registry.py registers it (granucol.kernels.model.register) and runs a collapse
with it: adding a law needs this module and that call, nothing else (its history column is
carried by the State, checkpoints and run files by its name).
"""
import math

from numba import njit

from granucol.kernels import hooke

NAME = "constant_dashpot"
CONFIG_KEYS = ("contact.stiffness", "material.restitution")
TANGENTIAL_DEFAULT = "cundall_strack"
PARAMETERS = ("k_n", "eta_n")
HISTORY = ("stroke_start",)
LOSS = "damping"


def derive(cfg) -> dict:
    """kn = contact.stiffness (kU = kn), gamma_n of the reference pair from the restitution."""
    kn = cfg.contact.stiffness
    eps = cfg.material.restitution
    return {"kappa_loading": kn, "kappa_unloading": kn, "restitution": eps,
            "damping_normal": hooke.damping(eps, kn)}


def check(cfg) -> list:
    if cfg.contact.unloading_stiffness is not None:
        return ["contact.unloading_stiffness is a walton_braun key; constant_dashpot has none"]
    return []


def parameters(p) -> tuple:
    return (p.kappa_loading, hooke.REFERENCE_MASS * p.damping_normal)


def collision_time(m_eff: float, p) -> float:
    """Duration of an impact of effective mass m_eff: pi / sqrt(kn/m - (eta / 2m)^2)."""
    eta = hooke.REFERENCE_MASS * p.damping_normal
    w2 = p.kappa_loading / m_eff - (0.5 * eta / m_eff) ** 2
    return math.pi / math.sqrt(w2) if w2 > 0 else math.inf


def make(P):
    """Kernel functions (load, force, stored) with the parameters at prm[P:]. (The shape of
    hooke's and of every law's make, kernels/model.py: the dashpot's form and its booking
    differ.)"""
    K_N, ETA_N = P, P + 1

    @njit(inline="always")
    def load(prm):
        return (prm[K_N], prm[ETA_N])

    @njit(inline="always")
    def force(delta, v_n, inv_m_sum, dt_slip, c, start):
        """(F_n, the dashpot's work along this step's stroke, the overlap now); a first
        evaluation (dt_slip = 0) books nothing."""
        k_n, eta_n = c
        f_damp = eta_n * v_n
        work = f_damp * (delta - start) if dt_slip > 0.0 else 0.0
        return k_n * delta + f_damp, work, delta

    @njit(inline="always")
    def stored(delta, c, h):
        k_n, _ = c
        return 0.5 * k_n * delta * delta

    return load, force, stored
