"""Rolling law: an elastic-plastic rolling spring (Ai, Chen, Rotter & Ooi, Powder Technol. 206,
269, 2011, their type C without its damper; the stiffness of LIGGGHTS ``epsd2``), in 2D.

Owns: the rolling couple of a contact, its history column ``phi`` (the rolling spring's angle,
radians) and its loss channel (the rolling work, its role ``rolling``: State.losses["rolling"]).
The reasoning behind each choice is in docs/rolling_resistance.md (sections 2.1-2.5).

In 2D every rotation is about z, so the whole relative rotation of two disks is rolling:
    phi' = omega_i - omega_j   (pair i, j)      phi' = omega_i   (a disk on the floor or a wall)
The spring grows by that increment each step, phi* = phi + (omega_i - omega_j) dt, and is capped
at the full mobilisation torque mu_r R* |F_n| by shortening it, like the Cundall-Strack slider:
    k_r = kT R*^2,   R* = r_i r_j / (r_i + r_j) (pair), R* = r_i (wall),
    phi_new = clip(phi*, -Phi, Phi),  Phi = mu_r R* |F_n| / k_r = mu_r |F_n| / (kT R*),
    M_i = -k_r phi_new on disk i and +k_r phi_new on disk j: a pure couple (no force).
The loss is booked as the trapezoidal work of the couple over the step less the change of the
stored energy k_r phi^2 / 2 (the same booking as the tangential spring's, which keeps velocity
Verlet's energy balance closed):
    dW = k_r/2 (phi_old + phi_new)(phi* - phi_new),
zero below the cap and mu_r R* |F_n| |dphi| while rolling. When a contact opens, the spring's
energy is lost (booked as rolling work).

Inputs (internal units): dphi = (omega_i - omega_j) dt_slip (rad), |F_n| (m g), R* (d), mu_r.
Output: the torque on disk i (m g d) and the loss this call (m g d).
Parameters: mu_roll (disk-disk mu_r), mu_roll_wall (disk-floor/wall mu_r), k_roll = kT (k_r /
R*^2, m g / d).
"""
import math

from numba import njit

from granucol.kernels.capped_spring import capped_spring

NAME = "rolling_spring"
PARAMETERS = ("mu_roll", "mu_roll_wall", "k_roll")
HISTORY = ("phi",)
UNLOADED_ZERO = True    # F_n = 0 caps the spring at 0 (+-0.0): see walton_braun.MARKS_CONTACT
LOSS = "rolling"
ACTIVE = True


def parameters(p) -> tuple:
    return (p.rolling_friction, p.wall_rolling_friction, p.kappa_tangential)


# the shape of every law's make (kernels/model.py); each law stays one module of its own
def make(P):
    """Kernel functions (load, torque, stored) with the parameters at prm[P:]."""
    MU_ROLL, MU_ROLL_WALL, K_ROLL = P, P + 1, P + 2

    @njit(inline="always")
    def load(prm):
        """(mu_r disk-disk, mu_r disk-wall, kT)."""
        return (prm[MU_ROLL], prm[MU_ROLL_WALL], prm[K_ROLL])

    @njit(inline="always")
    def torque(dphi, f_n, r_star, wall, c, phi_old):
        """(torque on disk i, loss, new phi). c: load(prm); wall: a disk-wall contact (mu_r
        = mu_roll_wall; a constant at each call, so the select compiles out). The couple -k_r phi capped at mu_r R* F_n (capped_spring:
        without a branch, the same bits as `if |m| > cap: m = -+cap; phi = -m / k_r`)."""
        mu_roll, mu_roll_wall, k_roll = c
        mu_r = mu_roll_wall if wall else mu_roll
        k_r = k_roll * r_star * r_star
        phi = phi_old + dphi
        cap = mu_r * r_star * f_n
        m, phi_new, loss = capped_spring(k_r, phi_old, phi, -k_r * phi, cap,
                                         math.copysign(cap / k_r, phi))
        return m, loss, phi_new

    @njit(inline="always")
    def stored(r_star, c, phi):
        _, _, k_roll = c
        return 0.5 * k_roll * r_star * r_star * phi * phi

    return load, torque, stored


@njit(cache=True)
def rolling_spring(phi, dphi, normal_force, r_star, k_tan, mu_r):
    """The law as a scalar function (tests call it directly).

    phi: spring angle before the step; dphi: relative rotation this step. Returns (torque on
    disk i, new phi, rolling work this step, stored energy)."""
    k_r = k_tan * r_star * r_star
    phi_old = phi
    phi = phi + dphi
    cap = mu_r * r_star * normal_force
    loss = 0.0
    if k_r * abs(phi) > cap:
        phi_new = cap / k_r if phi > 0.0 else -cap / k_r
        loss = 0.5 * k_r * (phi_old + phi_new) * (phi - phi_new)
        phi = phi_new
    return -k_r * phi, phi, loss, 0.5 * k_r * phi * phi
