"""Normal law: linear spring-dashpot, as LAMMPS pair gran/hooke/history (and fix wall/gran
hooke/history) documents it.

Owns: the normal force of a contact from its overlap and approach speed, and its loss channel
(the work of the dashpot, its role ``damping``: State.losses["damping"], the run files'
dissipated_damping). No history column.

    F_n = kn delta + m_eff gamma_n v_n
with v_n the normal approach speed (> 0 closing) and m_eff = m_i m_j/(m_i + m_j) (m_i against a
wall). Like LAMMPS without its ``limit_damping`` keyword, F_n is not clipped at zero: a contact
that separates fast is briefly attractive, and it ends when the overlap does. The damping
constant follows from the restitution eps of a reference pair, two disks of diameter d
(m_eff = 1/2 in internal units), by the relation LAMMPS's ``damping coeff_restitution`` uses:
    gamma_n = 2 omega_0 |ln eps| / sqrt(pi^2 + ln^2 eps),  omega_0 = sqrt(kn / m_eff)
(gran/hooke/history itself takes gamma_n as a number; benchmarks/bench_vs_lammps.py derives the
same). For effective mass m the impact of the damped oscillator delta'' + gamma_n delta' +
(kn/m) delta = 0 lasts t_c = pi / sqrt(kn/m - gamma_n^2/4) and rebounds at
eps(m) = exp(-gamma_n t_c / 2): eps for the reference pair, less for heavier pairs (a disk on
the floor), more for lighter ones, as in LAMMPS.

Inputs (internal units): delta (d, > 0), v_n (sqrt(g d)), inv_m_sum = 1/m_eff (1/m), dt_slip (the step, or 0
for a first evaluation that books nothing). Output: F_n (m g) and the dashpot's work this
step, m_eff gamma_n v_n^2 dt_slip (m g d; first order in dt, as the force uses the drift's
velocity). Stored energy kn delta^2 / 2.
Parameters: k_n = kL* (contact.stiffness), gamma_n (1/t*).
"""
import math

from numba import njit

NAME = "hooke"
CONFIG_KEYS = ("contact.stiffness", "material.restitution")
TANGENTIAL_DEFAULT = "linear_history"    # contact.tangential when not given
PARAMETERS = ("k_n", "gamma_n")
HISTORY = ()
LOSS = "damping"
REFERENCE_MASS = 0.5     # m_eff of two disks of diameter d, whose restitution is eps


def damping(eps: float, kn: float, m_eff: float = REFERENCE_MASS) -> float:
    """gamma_n (1/t*) that gives restitution eps to an impact of effective mass m_eff."""
    if eps >= 1.0:
        return 0.0
    ln = math.log(eps)
    return 2.0 * math.sqrt(kn / m_eff) * (-ln) / math.sqrt(math.pi ** 2 + ln ** 2)


def derive(cfg) -> dict:
    """The law's ModelParameters fields from a Config: kn = contact.stiffness (kU = kn, no
    hysteresis), gamma_n from material.restitution for two disks of diameter d."""
    kn = cfg.contact.stiffness
    eps = cfg.material.restitution
    return {"kappa_loading": kn, "kappa_unloading": kn, "restitution": eps,
            "damping_normal": damping(eps, kn)}


def check(cfg) -> list:
    """The config's errors for this law (messages naming the keys)."""
    if cfg.contact.unloading_stiffness is not None:
        return ["contact.unloading_stiffness is a walton_braun key; with contact.normal = "
                "'hooke' the damping comes from material.restitution"]
    return []


def parameters(p) -> tuple:
    return (p.kappa_loading, p.damping_normal)


def collision_time(m_eff: float, p) -> float:
    """Duration of an impact with effective mass m_eff (to the end of the overlap; inf when
    overdamped: the overlap then never ends in a rebound)."""
    w2 = p.kappa_loading / m_eff - 0.25 * p.damping_normal ** 2
    return math.pi / math.sqrt(w2) if w2 > 0 else math.inf


def restitution(m_eff: float, p) -> float:
    """Analytic restitution of an impact with effective mass m_eff."""
    return math.exp(-0.5 * p.damping_normal * collision_time(m_eff, p))


# the shape of every law's make (kernels/model.py); each law stays one module of its own
def make(P):
    K_N, GAMMA_N = P, P + 1

    @njit(inline="always")
    def load(prm):
        return (prm[K_N], prm[GAMMA_N])

    @njit(inline="always")
    def force(delta, v_n, inv_m_sum, dt_slip, c, h):
        k_n, gamma_n = c
        f_damp = gamma_n * v_n / inv_m_sum
        return k_n * delta + f_damp, f_damp * v_n * dt_slip, h

    @njit(inline="always")
    def stored(delta, c, h):
        k_n, _ = c
        return 0.5 * k_n * delta * delta

    return load, force, stored
