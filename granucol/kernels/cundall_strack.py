"""Tangential law: Cundall & Strack (Geotechnique 29, 47, 1979) spring and Coulomb slider.

Owns: the tangential force of a contact, its history column ``xi`` (the spring's elongation, a
length along the contact tangent t) and its loss channel (the friction work, its role
``friction``: State.losses["friction"]).

The spring grows by the relative tangential displacement of the step, xi += v_t dt; the trial
force kT xi is capped at mu F_n by shortening the spring (sliding). Friction work is booked as
the trapezoidal work of the spring force over the step minus the change of stored energy,
consistent with velocity Verlet:
    dW = kT/2 (xi_old + xi_new)(xi_trial - xi_new),
zero while sticking and mu F_n |v_t| dt in steady sliding. (Booking kT/2 (xi_trial^2 - xi_new^2)
instead adds a spurious kT (v_t dt)^2 / 2 every sliding step.) When a contact opens, the
spring's energy kT xi^2 / 2 is lost (booked as friction work too).

Inputs (internal units): slip = v_t dt_slip (d), v_t (sqrt(g d)), |F_n| (m g), mu,
inv_m_sum = 1/m_eff and dt_slip (v_t, inv_m_sum, dt_slip unused). Output: F_t (m g, along t on the first disk) and the loss
this call (m g d).
Parameters: k_tan = kT*, and its inverse.
"""
import math

from numba import njit

from granucol.kernels.capped_spring import capped_spring

NAME = "cundall_strack"
CONFIG_KEYS = ("contact.tangential_stiffness_ratio",)
PARAMETERS = ("k_tan", "inv_k_tan")
HISTORY = ("xi",)
UNLOADED_ZERO = True    # F_n = 0 caps the spring at 0 (+-0.0): see walton_braun.MARKS_CONTACT
LOSS = "friction"
# BRANCH_FREE: the kernel forms of the laws (this one, walton_braun's and rolling_spring's)
# take their caps and loading tests as selects (min, copysign, x if c else y on values computed
# before), which LLVM compiles without a branch; an `if` around the capped case compiled to a
# branch that the flows of a collapse mispredict (docs/performance.md, "Where the time goes").
# The same bits as the `if` forms: tests/test_laws.py compares them on random and edge-case
# inputs.


def derive(cfg, normal: dict) -> dict:
    """ModelParameters fields from a Config and the normal law's (derive): kT = the
    stiffness ratio times kL; no damping."""
    return {"kappa_tangential": cfg.contact.tangential_stiffness_ratio * normal["kappa_loading"],
            "damping_tangential": 0.0}


def check(cfg) -> list:
    return []


def parameters(p) -> tuple:
    return (p.kappa_tangential, 1.0 / p.kappa_tangential)


# the shape of every law's make (kernels/model.py); each law stays one module of its own
def make(P):
    """Kernel functions (load, force, stored) with the parameters at prm[P:]."""
    K_TAN, INV_K = P, P + 1

    @njit(inline="always")
    def load(prm):
        return (prm[K_TAN], prm[INV_K])

    @njit(inline="always")
    def force(slip, v_t, f_n, mu, inv_m_sum, dt_slip, c, xi_old):
        """(F_t, loss, new xi). c: load(prm). The spring capped at mu F_n (capped_spring:
        without a branch, the same bits as `if |f| > f_max: f = +-f_max; xi = f / kT`)."""
        k_tan, inv_k_tan = c
        xi = xi_old + slip
        f = k_tan * xi
        f_max = mu * f_n
        # the capped elongation copysign(f_max / kT, f): the same bits as f_capped / kT
        f, xi_new, loss = capped_spring(k_tan, xi_old, xi, f, f_max,
                                        math.copysign(f_max * inv_k_tan, f))
        return f, loss, xi_new

    @njit(inline="always")
    def stored(c, xi):
        k_tan, _ = c
        return 0.5 * k_tan * xi * xi

    return load, force, stored


@njit(cache=True)
def cundall_strack(xi, slip, normal_force, k_tan, mu):
    """The law as a scalar function (tests call it directly).

    xi: spring elongation before the step; slip: relative tangential displacement this step
    (v_t dt). Returns (tangential force kT*xi_new, new xi, friction work, stored energy).
    """
    xi_old = xi
    xi = xi + slip
    f = k_tan * xi
    f_max = mu * normal_force
    loss = 0.0
    if abs(f) > f_max:
        xi_new = f_max / k_tan if xi > 0.0 else -f_max / k_tan
        loss = 0.5 * k_tan * (xi_old + xi_new) * (xi - xi_new)
        xi = xi_new
        f = k_tan * xi
    return f, xi, loss, 0.5 * k_tan * xi * xi
