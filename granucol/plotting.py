"""Figures of a collapse run: snapshots with tracer stripes (the paper's Fig. 1) and the
energy budget against time (Fig. 2). Disks are drawn as circles at their true radii."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

STRIPE_COLOURS = ("#1f4e79", "#e0a526")   # alternating bands


def draw_disks(ax, pos, radius, stripe, r0):
    """Disks as circles in units of R0, coloured by alternating tracer stripe."""
    colours = np.array(STRIPE_COLOURS)[stripe % 2]
    d = 2.0 * radius / r0
    ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), offsets=pos / r0,
                                        units="xy", offset_transform=ax.transData,
                                        facecolors=colours, edgecolors="none"))
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")


def snapshot_times(times, count=4):
    """Frame indices spread over the run (first and last included)."""
    idx = np.unique(np.linspace(0, len(times) - 1, count).round().astype(int))
    return [int(i) for i in idx]


def figure_snapshots(run, path: Path, frames=None):
    """Figure 1: the column at a few times, x and y in R0."""
    r0 = float(run.parameters["half_width"])
    times = run.frame_times()
    frames = snapshot_times(times) if frames is None else frames
    data = [run.frame(i) for i in frames]
    # frame the deposit, not the few disks rolling away (see analysis.deposit_mask)
    from .analysis import deposit_mask
    last = data[-1]
    dep = deposit_mask(last["pos"], last["radius"], last["vel"], last["omega"])
    if not dep.any():
        dep[:] = True
    xmax = 1.25 * float(np.max(np.abs(last["pos"][dep, 0]) + last["radius"][dep])) / r0
    ymax = max(float(np.max(f["pos"][:, 1] + f["radius"])) for f in data) / r0
    panel_h = min(max(8.0 * ymax / (2.2 * xmax), 0.8), 4.0)
    fig, axes = plt.subplots(len(data), 1, figsize=(8, 0.8 + (panel_h + 0.3) * len(data)),
                             sharex=True, squeeze=False)
    for ax, f in zip(axes[:, 0], data):
        draw_disks(ax, f["pos"], f["radius"], f["stripe"], r0)
        ax.set_xlim(-1.05 * xmax, 1.05 * xmax)
        ax.set_ylim(-0.05 * ymax, 1.05 * ymax)
        ax.set_ylabel("y / R0")
        ax.text(0.01, 0.9, f"t* = {f['time']:.1f}", transform=ax.transAxes, va="top")
    axes[-1, 0].set_xlabel("x / R0")
    a = run.parameters["aspect_ratio"]
    fig.suptitle(f"a = {a:.2f}, N = {run.parameters['n_particles']}, mu = {run.parameters['friction']:.2g}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def figure_energies(run, path: Path):
    """Figure 2: E_p*, E_k* and E_diss* = 1 - E_p* - E_k* against t*."""
    en = run.energies()
    e0 = float(run.attrs["initial_potential_energy"])
    t = en["time"]
    ep = en["potential_energy"] / e0
    ek = en["kinetic_energy"] / e0
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t, ep, "-", label="$E_p^*$")
    ax.plot(t, ek, "--", label="$E_k^*$")
    ax.plot(t, 1.0 - ep - ek, "-.", label="$E_{diss}^* = 1 - E_p^* - E_k^*$")
    direct = (en["dissipated_hysteresis"] + en["dissipated_friction"]) / e0
    ax.plot(t, direct, ":", color="grey", label="dissipated (direct)")
    ax.set_xlabel("t*")
    ax.set_ylabel("E / E0")
    ax.set_ylim(-0.02, 1.05)
    ax.legend(frameon=False)
    ax.set_title(f"a = {run.parameters['aspect_ratio']:.2f}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_figures(run, directory: Path) -> list:
    """Figures 1 and 2 of a run as PNG files in directory; returns their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    stem = Path(run.path).stem
    return [figure_snapshots(run, directory / f"{stem}_snapshots.png"),
            figure_energies(run, directory / f"{stem}_energies.png")]


# -- verification figures (granucol verify --plot) --------------------------------------------
def figure_restitution(rows, path: Path):
    """Case 2: rebound ratio against eps for each impact speed, and the contact duration over
    the Walton-Braun t_c."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6))
    eps_line = np.linspace(0.05, 1.0, 50)
    ax1.plot(eps_line, eps_line, "k-", lw=0.8, label="theory: ratio = eps")
    speeds = sorted({r["v0"] for r in rows})
    for v0, marker in zip(speeds, "os^v"):
        sel = [r for r in rows if r["v0"] == v0]
        ax1.plot([r["eps"] for r in sel], [r["rebound"] for r in sel], marker, mfc="none",
                 label=f"v0 = {v0:g} sqrt(gd)")
        ax2.plot([r["eps"] for r in sel], [abs(r["rebound"] / r["eps"] - 1) for r in sel],
                 marker, mfc="none", label=f"rebound, v0 = {v0:g}")
        ax2.plot([r["eps"] for r in sel], [abs(r["duration"] / r["t_c"] - 1) for r in sel],
                 marker, ms=3, label=f"duration, v0 = {v0:g}")
    ax1.set(xlabel="eps = sqrt(kL/kU)", ylabel="rebound ratio v_out / v_in",
            title="Restitution, equal disks, dt = t_c/400")
    ax1.legend(fontsize=7)
    ax2.set_yscale("log")
    ax2.set(xlabel="eps", ylabel="relative error", title="Error of rebound and t_c")
    ax2.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def figure_oblique(rows, path: Path):
    """Case 4: normalised contact-point slip after the impact against before (Maw et al.'s
    Psi, for a disk: slip changes by 3 mu (1+eps) V_n while sliding), and tangential
    restitution and spin against the impact angle."""
    mu, eps = rows[0]["mu"], rows[0]["eps"]
    j = np.array([mu * (1 + eps) * r["vn"] for r in rows])
    psi1 = np.array([r["vt"] for r in rows]) / j
    psi2 = np.array([r["slip_out"] for r in rows]) / j
    theta = np.array([r["theta"] for r in rows])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6))
    x = np.linspace(0, psi1.max() * 1.05, 200)
    ax1.plot(x, np.where(x > 3, x - 3, 0.0), "k-", lw=0.8, label="rigid theory (slide / roll)")
    ax1.plot(psi1, psi2, "o", mfc="none", label="granucol")
    ax1.axvline(3.0, color="0.6", ls=":", lw=0.8)
    ax1.set(xlabel="Psi1 = V_t / (mu (1+eps) V_n)", ylabel="Psi2 = slip_out / (mu (1+eps) V_n)",
            title=f"Oblique impact on the floor, mu = {mu:g}, eps = {eps:g}")
    ax1.legend(fontsize=7)
    vt = np.array([r["vt"] for r in rows])
    vn = np.array([r["vn"] for r in rows])
    et_theory = np.where(vt > 3 * j, 1 - j / np.maximum(vt, 1e-12), 2.0 / 3.0)
    ax2.plot(theta, et_theory, "k-", lw=0.8, label="rigid theory, e_t")
    ax2.plot(theta, [r["vt_out"] / r["vt"] for r in rows], "o", mfc="none", label="e_t = v_t,out / V_t")
    spin_theory = np.where(vt > 3 * j, -2 * j, -2.0 / 3.0 * vt) / vn
    ax2.plot(theta, spin_theory, "k--", lw=0.8, label="rigid theory, omega r / V_n")
    ax2.plot(theta, [r["spin_out"] / r["vn"] for r in rows], "s", mfc="none",
             label="omega r / V_n")
    ax2.set(xlabel="impact angle from the normal (deg)", title="Tangential restitution and spin")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def figure_gas(errors: dict, path: Path):
    """Case 7: largest energy error of an elastic gas against dt, with a dt^2 line."""
    f = np.array(sorted(errors))
    e = np.array([errors[k] for k in f])
    fig, ax = plt.subplots(figsize=(4.6, 3.6))
    ax.loglog(f, e, "o-", mfc="none", label="granucol (mean of 8 gases)")
    ax.loglog(f, e[-1] * (f / f[-1]) ** 2, "k--", lw=0.8, label="slope 2")
    ax.set(xlabel="dt / t_c", ylabel="max |E - E0| / E_k0",
           title="Elastic gas, velocity Verlet")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_verification_figures(data: dict, directory) -> list[Path]:
    """The figures of the sweeps present in data (from verify.run_all) into directory."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    made = []
    if "restitution" in data:
        made.append(figure_restitution(data["restitution"], out / "verify_restitution.png"))
    if "oblique" in data:
        made.append(figure_oblique(data["oblique"], out / "verify_oblique.png"))
    if "gas" in data:
        made.append(figure_gas(data["gas"], out / "verify_gas_energy.png"))
    return made
