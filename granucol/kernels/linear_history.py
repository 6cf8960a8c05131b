"""Tangential law: spring-dashpot with a Coulomb cap, as LAMMPS pair gran/hooke/history
documents its tangential force.

Owns: the tangential force of a contact, its history column ``xi`` (the tangential
displacement, a length along t) and its loss channel (friction and dashpot work, its role
``friction``: State.losses["friction"]).

    F_t = kt xi + m_eff gamma_t v_t,   xi += v_t dt,
capped at mu |F_n| (F_n the total normal force, dashpot included); when capped, xi is reset so
that the spring and dashpot together give the capped force, xi = (F_t - m_eff gamma_t v_t)/kt
(LAMMPS: "the tangential displacement ... is truncated to satisfy a frictional yield
criterion"). LAMMPS's defaults are kt = 2/7 kn and gamma_t = gamma_n / 2 (dampflag 1); here
kt = contact.tangential_stiffness_ratio * kn and gamma_t = contact.tangential_damping * gamma_n
(0: LAMMPS's dampflag 0). In 2D the displacement is a scalar, so LAMMPS's rotation of the
shear vector into the tangent plane has nothing to do.

Loss this step: the dashpot's work m_eff gamma_t v_t^2 dt plus, when sliding, the spring work
booked as in cundall_strack, kt/2 (xi_old + xi_new)(xi_trial - xi_new) (first order in dt).
Inputs (internal units): slip = v_t dt_slip (d), v_t (sqrt(g d)), |F_n| (m g), mu,
inv_m_sum = 1/m_eff (1/m), dt_slip. Output: F_t (m g along t on the first disk), loss (m g d).
Parameters: k_tan, inv_k_tan, gamma_t (1/t*).
"""
import math

from numba import njit

from granucol.kernels.capped_spring import capped_spring

NAME = "linear_history"
CONFIG_KEYS = ("contact.tangential_stiffness_ratio", "contact.tangential_damping")
PARAMETERS = ("k_tan", "inv_k_tan", "gamma_t")
HISTORY = ("xi",)
LOSS = "friction"


def derive(cfg, normal: dict) -> dict:
    """ModelParameters fields from a Config and the normal law's (derive): kT = the
    stiffness ratio times kL, gamma_t = contact.tangential_damping times the normal law's
    gamma_n (0 without a normal dashpot)."""
    return {"kappa_tangential": cfg.contact.tangential_stiffness_ratio * normal["kappa_loading"],
            "damping_tangential": cfg.contact.tangential_damping * normal["damping_normal"]}


def check(cfg) -> list:
    return []


def parameters(p) -> tuple:
    return (p.kappa_tangential, 1.0 / p.kappa_tangential, p.damping_tangential)


# the shape of every law's make (kernels/model.py); each law stays one module of its own
def make(P):
    K_TAN, INV_K, GAMMA_T = P, P + 1, P + 2

    @njit(inline="always")
    def load(prm):
        return (prm[K_TAN], prm[INV_K], prm[GAMMA_T])

    @njit(inline="always")
    def force(slip, v_t, f_n, mu, inv_m_sum, dt_slip, c, xi_old):
        """(F_t, loss, new xi). c: load(prm). Spring and dashpot capped at mu |F_n|
        (capped_spring), the capped xi giving the capped force with the dashpot's share."""
        k_tan, inv_k_tan, gamma_t = c
        xi = xi_old + slip
        f_damp = gamma_t * v_t / inv_m_sum
        f_max = mu * f_n
        f = k_tan * xi + f_damp
        f, xi_new, slip_loss = capped_spring(k_tan, xi_old, xi, f, f_max,
                                             (math.copysign(f_max, f) - f_damp) * inv_k_tan)
        return f, f_damp * v_t * dt_slip + slip_loss, xi_new

    @njit(inline="always")
    def stored(c, xi):
        k_tan, _, _ = c
        return 0.5 * k_tan * xi * xi

    return load, force, stored
