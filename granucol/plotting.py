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
