"""Analytic predictions for the rolling-resistance law and its verification cases
(docs/rolling_resistance.md). numpy only; prints the numbers the document quotes.

Units are granucol's: lengths in d, masses in m (a disk of diameter d), times in sqrt(d/g),
g = 1, stiffnesses in m g/d, torques and energies in m g d. A disk of diameter D has mass
(D/d)^2 and I = m r^2/2.

    python studies/rolling_predictions.py            # all sections
    python studies/rolling_predictions.py --kl 6.91e5 --ratio 1

Nothing here is imported by granucol; the law itself is granucol/kernels/rolling_spring.py.
"""
from __future__ import annotations

import argparse
import math

import numpy as np


# --------------------------------------------------------------------------- parameters

def springs(kl: float, eps: float, ratio: float) -> dict:
    return {"kL": kl, "kU": kl / eps ** 2, "kT": ratio * kl}


def contact_time(m_eff: float, kl: float, ku: float) -> float:
    """Walton-Braun binary contact duration."""
    return 0.5 * math.pi * (math.sqrt(m_eff / kl) + math.sqrt(m_eff / ku))


def rolling_stiffness(form: str, kt: float, kl: float, mu_r: float, r_eff: float) -> float:
    """k_r in torque per radian (m g d / rad).
    'tangential': kT R*^2 (LIGGGHTS epsd2, PFC rrlinear, recommended);
    'ai2011':     2.25 kL mu_r^2 R*^2 (LIGGGHTS epsd, after Ai et al. 2011)."""
    if form == "tangential":
        return kt * r_eff ** 2
    if form == "ai2011":
        return 2.25 * kl * mu_r ** 2 * r_eff ** 2
    raise ValueError(form)


# --------------------------------------------------------------------------- (a) rolling

def rolling_stop(v0: float, mu_r: float, r: float = 0.5, g: float = 1.0,
                 inertia_ratio: float = 0.5) -> dict:
    """A disk rolling without slip on the floor, torque mu_r r m g against its rotation
    (R* = r for a wall). Deceleration a = mu_r g r^2/(I/m + r^2) = mu_r g/(1 + kappa),
    kappa = I/(m r^2) = 1/2 for a disk: a = 2 mu_r g/3."""
    a = mu_r * g / (1.0 + inertia_ratio)
    t_stop = v0 / a
    s_stop = v0 ** 2 / (2.0 * a)
    ek0 = 0.5 * v0 ** 2 * (1.0 + inertia_ratio)      # per unit mass: translation + rotation
    return {"decel": a, "t_stop": t_stop, "s_stop": s_stop, "E0_per_m": ek0,
            "rot_at_stop": s_stop / r}


# --------------------------------------------------------------------------- (b) rocking

def rocking_modes(m: float, r: float, kt: float, kr: float) -> tuple[float, float]:
    """Angular frequencies (low, high) of a disk on the floor held by the tangential spring kT
    (on the slip x + r theta) and the rolling spring kr (on theta). Coordinates (x, u = r theta):
    M = diag(m, I/r^2) = diag(m, m/2), K = [[kT, kT], [kT, kT + kr/r^2]]."""
    mass = np.diag([m, 0.5 * m])
    stiff = np.array([[kt, kt], [kt, kt + kr / r ** 2]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real)
    return math.sqrt(max(w2[0], 0.0)), math.sqrt(w2[1])


def rocking_step_torque(m: float, r: float, kt: float, kr: float, torque: float,
                        t: np.ndarray) -> dict:
    """Exact response (x, theta) of the linear two-mode system to a step torque from rest at
    equilibrium: q(t) = q_s - sum_k phi_k (phi_k^T M q_s) cos(w_k t), mass-normalised modes.
    Returns theta(t), the static theta_s = T/kr, and the peak spring torque kr max|theta|."""
    mass = np.diag([m, 0.5 * m])
    stiff = np.array([[kt, kt], [kt, kt + kr / r ** 2]])
    force = np.array([0.0, torque / r])             # generalised force on u = r theta
    q_s = np.linalg.solve(stiff, force)
    # symmetric generalised problem via M^-1/2 K M^-1/2
    mh = np.diag(1.0 / np.sqrt(np.diag(mass)))
    w2, vec = np.linalg.eigh(mh @ stiff @ mh)
    phi = mh @ vec                                  # mass-normalised: phi^T M phi = I
    q = q_s[:, None] - sum(np.outer(phi[:, k], np.cos(math.sqrt(w2[k]) * t))
                           * (phi[:, k] @ mass @ q_s) for k in range(2))
    theta = q[1] / r
    return {"theta": theta, "theta_static": q_s[1] / r, "x_static": q_s[0],
            "peak_spring_torque": kr * np.max(np.abs(theta)),
            "omegas": np.sqrt(w2)}


# --------------------------------------------------------------------------- (c) statics

def two_support_statics(m: float, r: float, big_r: float, half_gap: float, kl: float,
                        kt: float) -> dict:
    """A disk of radius r on two fixed disks of radius R whose centres are 2 s apart
    (s = R + half_gap; touching supports: half_gap = 0), gravity vertical.
    alpha: angle of each contact normal from the vertical, sin(alpha) = s/(R + r).
    Two static solutions (the problem is statically indeterminate with friction):
      'zero history' (placed at its overlap with xi = 0): T = 0, N = m g/(2 cos alpha);
      'settled quasi-statically straight down' by u: N = kL u cos(alpha), T = kT u sin(alpha),
      u = m g/(2 (kL cos^2 + kT sin^2)); T/N = (kT/kL) tan(alpha) must be <= mu.
    Rolling torques are zero in both (no relative rotation), with or without mu_r."""
    s = big_r + half_gap
    alpha = math.asin(s / (big_r + r))
    n0 = m / (2.0 * math.cos(alpha))
    u = m / (2.0 * (kl * math.cos(alpha) ** 2 + kt * math.sin(alpha) ** 2))
    n1 = kl * u * math.cos(alpha)
    t1 = kt * u * math.sin(alpha)
    return {"alpha_deg": math.degrees(alpha), "N_zero_history": n0,
            "overlap_zero_history": n0 / kl, "N_settled": n1, "T_settled": t1,
            "T_over_N_settled": t1 / n1, "drop_settled": u}


def tilted_pocket(alpha: float, beta: float) -> tuple[float, float]:
    """Frictionless (T = 0, M = 0) contact forces, in m g, on a disk in a symmetric pocket
    (normals at +-alpha from the vertical) under gravity tilted by beta towards support 2."""
    s2a = math.sin(2.0 * alpha)
    return math.sin(alpha - beta) / s2a, math.sin(alpha + beta) / s2a


def single_support(gamma: float, r: float, big_r: float, mu: float, mu_r: float) -> dict:
    """A disk of radius r resting on one fixed disk of radius R, the line of centres at gamma
    from the vertical. Statically determinate: N = m g cos(gamma), T = m g sin(gamma), rolling
    torque M = l T (l = r - delta/2 ~ r) against the rotation. Holds iff
    tan(gamma) <= mu (no sliding) and tan(gamma) <= mu_r R*/r (no rolling off)."""
    r_eff = r * big_r / (r + big_r)
    return {"N": math.cos(gamma), "T": math.sin(gamma), "M": r * math.sin(gamma),
            "M_cap": mu_r * r_eff * math.cos(gamma),
            "gamma_max_deg": math.degrees(math.atan(min(mu, mu_r * r_eff / r)))}


# --------------------------------------------------------------------------- stability

def caged_disk_omega_max(m: float, r: float, angles: np.ndarray, kn: float, kt: float,
                         kr: float) -> float:
    """Largest angular frequency of one disk (x, y, theta) held by fixed neighbours at the
    given contact angles: normal springs kn, tangential kT on u.t + r theta, rolling kr on
    theta (neighbours at rest)."""
    k = np.zeros((3, 3))
    for a in angles:
        n = np.array([math.cos(a), math.sin(a), 0.0])
        t = np.array([-math.sin(a), math.cos(a), r])
        rot = np.array([0.0, 0.0, 1.0])
        k += kn * np.outer(n, n) + kt * np.outer(t, t) + kr * np.outer(rot, rot)
    mass = np.array([m, m, 0.5 * m * r * r])
    mh = np.diag(1.0 / np.sqrt(mass))
    return math.sqrt(np.max(np.linalg.eigvalsh(mh @ k @ mh)))


def pair_omega_max(m: float, r: float, kn: float, kt: float, kr: float) -> float:
    """Largest angular frequency of two equal free disks in contact (6 DOF) along x."""
    # dofs: x1 y1 th1 x2 y2 th2 ; n = +x from 1 to 2, t = +y
    k = np.zeros((6, 6))
    bn = np.array([-1, 0, 0, 1, 0, 0], float)           # normal relative displacement
    bt = np.array([0, -1, -r, 0, 1, -r], float)          # v_t = (v2 - v1).t - (w1 r + w2 r)
    br = np.array([0, 0, 1, 0, 0, -1], float)            # phi = theta1 - theta2
    k += kn * np.outer(bn, bn) + kt * np.outer(bt, bt) + kr * np.outer(br, br)
    mass = np.array([m, m, 0.5 * m * r * r] * 2)
    mh = np.diag(1.0 / np.sqrt(mass))
    return math.sqrt(np.max(np.linalg.eigvalsh(mh @ k @ mh)))


# --------------------------------------------------------------------------- booking check

def booking_check(inertia: float = 0.125, kr: float = 7142.857, cap: float = 0.05,
                  omega0: float = 2.0, dt: float = 7.8e-4, steps: int = 200000) -> dict:
    """One rotor (inertia I) on a rolling spring kr with a constant cap, kick-drift-kick Verlet
    as granucol runs it (spring advanced with the half-step omega). Returns the largest
    |E_rot + E_roll + D - E0| / E0 with the trapezoidal booking of the document and with the
    naive booking kr/2 (phi*^2 - phi_new^2)."""
    omega, phi = omega0, 0.0
    torque = 0.0
    e0 = 0.5 * inertia * omega0 ** 2
    d_trap = d_naive = 0.0
    err_trap = err_naive = 0.0
    phi_c = cap / kr
    for _ in range(steps):
        omega += 0.5 * dt * torque / inertia          # opening kick
        trial = phi + omega * dt                      # spring grows with the drift rotation
        new = min(max(trial, -phi_c), phi_c)
        d_trap += 0.5 * kr * (phi + new) * (trial - new)
        d_naive += 0.5 * kr * (trial ** 2 - new ** 2)
        phi = new
        torque = -kr * phi
        omega += 0.5 * dt * torque / inertia          # closing kick
        e = 0.5 * inertia * omega ** 2 + 0.5 * kr * phi ** 2
        err_trap = max(err_trap, abs(e + d_trap - e0) / e0)
        err_naive = max(err_naive, abs(e + d_naive - e0) / e0)
    return {"err_trapezoid": err_trap, "err_naive": err_naive, "D_trapezoid": d_trap,
            "E0": e0}


# --------------------------------------------------------------------------- report

def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kl", type=float, default=1e5, help="loading stiffness kL* (default 1e5)")
    ap.add_argument("--eps", type=float, default=0.75, help="restitution (kU = kL/eps^2)")
    ap.add_argument("--ratio", type=float, default=2.0 / 7.0, help="kT/kL (default 2/7)")
    ap.add_argument("--mu", type=float, default=0.57, help="Coulomb friction")
    args = ap.parse_args(argv)
    sp = springs(args.kl, args.eps, args.ratio)
    kl, ku, kt = sp["kL"], sp["kU"], sp["kT"]
    mu_rs = (0.02, 0.05, 0.1, 0.2)
    print(f"kL* = {kl:.4g}, kU* = {ku:.4g} (eps = {args.eps}), kT* = {kt:.4g} (ratio {args.ratio:.4g})")

    # time step of the code: t_c of the smallest disk (D = 0.9 d, m = 0.81) on a wall
    m_min, r_min = 0.81, 0.45
    tc = contact_time(m_min, kl, ku)
    print(f"t_c (D = 0.9 d on a wall) = {tc:.4e}; dt = t_c/10 = {tc / 10:.4e}, t_c/30 = {tc / 30:.4e}")

    print("\n== rolling stiffness, torque cap and elastic range (mean disk, r = 0.5, m = 1) ==")
    for label, r_eff, fn in (("floor (R* = r)", 0.5, 1.0), ("equal pair (R* = r/2)", 0.25, 1.0)):
        for form in ("tangential", "ai2011"):
            for mu_r in mu_rs:
                kr = rolling_stiffness(form, kt, kl, mu_r, r_eff)
                cap = mu_r * r_eff * fn
                print(f"  {label:22s} {form:10s} mu_r={mu_r:<5} k_r={kr:9.4g}  "
                      f"cap(F_n = m g)={cap:.4g}  phi_c={cap / kr:.3e} rad")

    print("\n== (a) disk rolling on the floor, v0 in sqrt(g d), r = 0.5 ==")
    for mu_r in mu_rs:
        for v0 in (0.5, 1.0, 2.0):
            p = rolling_stop(v0, mu_r)
            print(f"  mu_r={mu_r:<5} v0={v0:<4} decel={p['decel']:.5f} g  t_stop={p['t_stop']:8.3f}"
                  f"  s_stop={p['s_stop']:8.3f} d  rotation={p['rot_at_stop']:8.2f} rad"
                  f"  dissipated_rolling={p['E0_per_m']:.4f} m g d")
    kr = rolling_stiffness("tangential", kt, kl, 0.1, 0.5)
    print(f"  elastic corrections (k_r = kT r^2, mu_r = 0.1): final rocking amplitude r phi_c = "
          f"{0.5 * 0.05 / kr:.2e} d, stored {0.05 ** 2 / (2 * kr):.2e} m g d")

    print("\n== (b) rocking on the floor, mean disk r = 0.5, m = 1 ==")
    for form, mu_r in (("tangential", 0.1), ("ai2011", 0.1), ("ai2011", 0.02), ("ai2011", 0.2)):
        kr = rolling_stiffness(form, kt, kl, mu_r, 0.5)
        lo, hi = rocking_modes(1.0, 0.5, kt, kr)
        rigid = math.sqrt(kr / (1.5 * 0.25))
        cap = mu_r * 0.5
        t = np.linspace(0.0, 20 * 2 * math.pi / lo, 20001)
        step = rocking_step_torque(1.0, 0.5, kt, kr, 0.25 * cap, t)
        print(f"  {form:10s} mu_r={mu_r:<5} k_r={kr:9.4g}: low mode w={lo:8.3f} (period {2 * math.pi / lo:.5f}),"
              f" high w={hi:8.3f} (period {2 * math.pi / hi:.5f}); rigid-contact w=sqrt(k_r/(3/2 m r^2))={rigid:8.3f}"
              f" (period {2 * math.pi / rigid:.5f})")
        print(f"      step torque 0.25 cap = {0.25 * cap:.4g}: theta_s = {step['theta_static']:.3e} rad,"
              f" x_s = {step['x_static']:.3e} d, peak spring torque {step['peak_spring_torque'] / cap:.3f} cap")
        t2 = 2.0 * cap
        alpha = (t2 - cap) / (1.5 * 0.25)
        print(f"      step torque 2 cap: rolls away, angular acceleration (T - cap)/(I + m r^2) = {alpha:.4f},"
              f" friction needed {(2 / 3) * (t2 - cap) / 0.5:.4f} m g (< mu m g)")

    print("\n== (c) disk on two fixed equal touching disks (R = r = 0.5, m = 1) ==")
    st = two_support_statics(1.0, 0.5, 0.5, 0.0, kl, kt)
    for key, val in st.items():
        print(f"  {key:22s} {val:.6g}")
    print(f"  settled: T/N = {st['T_over_N_settled']:.4f} < mu = {args.mu}: sticks")
    alpha = math.radians(st["alpha_deg"])
    for beta_deg in (0.0, 10.0, 20.0, 29.0):
        n1, n2 = tilted_pocket(alpha, math.radians(beta_deg))
        print(f"  gravity tilted {beta_deg:4.1f} deg: N1 = {n1:.4f}, N2 = {n2:.4f} m g (T = M = 0)")
    print("  rolling over the downhill support: beta_c = alpha + atan(min(mu, mu_r R*/r))")
    for mu_r in (0.0,) + mu_rs:
        ss = single_support(0.0, 0.5, 0.5, args.mu, mu_r)
        print(f"    mu_r={mu_r:<5} gamma_max = {ss['gamma_max_deg']:.3f} deg, "
              f"beta_c = {st['alpha_deg'] + ss['gamma_max_deg']:.3f} deg")

    print("\n== stability: largest contact frequency, w dt at dt = t_c/10 (smallest disk) ==")
    for form, mu_r in (("none", 0.0), ("tangential", 0.2), ("ai2011", 0.2)):
        def kr_of(r_eff):
            return 0.0 if form == "none" else rolling_stiffness(form, kt, kl, mu_r, r_eff)
        w_wall_t = rocking_modes(m_min, r_min, kt, kr_of(r_min))[1]
        w_wall_n = math.sqrt(ku / m_min)
        w_pair = pair_omega_max(m_min, r_min, ku, kt, kr_of(r_min / 2))
        w_cage = caged_disk_omega_max(m_min, r_min, np.radians(np.arange(0, 360, 60)), ku, kt,
                                      kr_of(r_min / 2))
        print(f"  {form:10s} mu_r={mu_r:<4}: wall tangential-rotational {w_wall_t:8.1f} (normal {w_wall_n:8.1f}),"
              f" pair {w_pair:8.1f}, disk caged by 6 {w_cage:8.1f};"
              f" w dt: {max(w_wall_t, w_wall_n) * tc / 10:.3f} / {w_pair * tc / 10:.3f} / {w_cage * tc / 10:.3f}")
    print("  Verlet is stable for w dt < 2; the code's measured limits (model.STABLE_OMEGA_DT) are"
          " w_fast dt = 1.47 (dissipative columns) and 0.47 (elastic gas).")

    print("\n== energy booking of the rolling spring under kick-drift-kick Verlet ==")
    bc = booking_check()
    print(f"  rotor I = 1/8, k_r = kT r^2, cap 0.05, omega0 = 2, dt = 7.8e-4, 2e5 steps:"
          f" max balance error {bc['err_trapezoid']:.2e} (trapezoid, the document's formula),"
          f" {bc['err_naive']:.2e} (naive kr/2 (phi*^2 - phi^2)); D = {bc['D_trapezoid']:.6f} of E0 = {bc['E0']}")


if __name__ == "__main__":
    main()
