"""Scalar contact laws (small @njit functions the kernels inline and tests call directly).

Normal: Walton & Braun (J. Rheol. 30, 949, 1986) hysteretic linear spring. Loading along
F = kL*delta, unloading and reloading along F = kU (delta - delta0) with
delta0 = delta_max (1 - kL/kU); never attractive. Written compactly as
    F = max(0, min(kL delta, kU (delta - delta0)))
which is the loading line when delta >= delta_max and the unloading line below it.
The energy lost per cycle is the area between the lines; it is booked as delta_max grows:
    dE_hyst = kL/2 (1 - kL/kU) (delta_max_new^2 - delta_max_old^2).
The recoverable energy stored in the spring is kU/2 (delta - delta0)^2 for delta > delta0.

Tangential: Cundall & Strack (Geotechnique 29, 47, 1979) linear spring in series with a
Coulomb slider. The spring xi (a length along the contact tangent) grows by the relative
tangential displacement v_t dt; the trial force kT xi is capped at mu F_n by shortening the
spring. Friction work is booked as the trapezoidal work of the spring force over the step
minus the change of stored energy, which is consistent with velocity Verlet:
    dW = kT/2 (xi_old + xi_new)(xi_trial - xi_new),
zero while sticking and mu F_n |v_t| dt in steady sliding. (Booking kT/2 (xi_trial^2 - xi_new^2)
instead adds a spurious kT (v_t dt)^2 / 2 every sliding step, which with stiff springs
exceeds the true work.)
"""
from numba import njit


@njit(cache=True, inline="always")
def walton_braun(delta, delta_max, k_load, k_unload):
    """Normal force of a hysteretic spring.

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


@njit(cache=True, inline="always")
def cundall_strack(xi, slip, normal_force, k_tan, mu):
    """Tangential spring in series with a Coulomb slider.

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
