"""Figures of a collapse run: snapshots with tracer stripes (the paper's Fig. 1) and the
energy budget against time (Fig. 2). Disks are drawn as circles at their true radii."""
from __future__ import annotations

import itertools
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import cm, colors as mcolors  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

STRIPE_COLOURS = ("#1f4e79", "#e0a526")   # alternating bands
COLOR_MODES = ("stripe", "speed", "rotation")
FLOOR_COLOUR = "0.55"
GLUED_COLOUR = "0.6"    # the glued floor's fixed disks, grey


def draw_disks(ax, pos, radius, stripe, r0, facecolors=None, loose=None):
    """Disks as circles at their true radii, in units of R0 (pos [N, 2] and radius [N] in d),
    coloured by alternating tracer stripe unless facecolors ([N] colours) are given; disks
    flagged in ``loose`` ([N] bool) hollow (their colour as the outline only); the floor
    y = 0 as a line. Returns the EllipseCollection."""
    if facecolors is None:
        facecolors = np.array(STRIPE_COLOURS)[stripe % 2]
    d = 2.0 * radius / r0
    faces = mcolors.to_rgba_array(facecolors, alpha=None)
    if faces.shape[0] == 1:
        faces = np.repeat(faces, len(d), axis=0)
    edges = np.zeros_like(faces)
    if loose is not None and np.any(loose):
        edges[loose] = faces[loose]
        faces = faces.copy()
        faces[loose, 3] = 0.0
    coll = EllipseCollection(d, d, np.zeros_like(d), offsets=pos / r0, units="xy",
                             offset_transform=ax.transData, facecolors=faces,
                             edgecolors=edges, linewidths=0.8)
    ax.add_collection(coll)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    return coll


def draw_glued(ax, run, r0):
    """The glued floor's fixed disks (RunFile.glued) as grey circles at true radii, in R0;
    nothing on a flat floor. Returns the collection or None."""
    gpos, grad = run.glued()
    if not grad.size:
        return None
    d = 2.0 * grad / r0
    coll = EllipseCollection(d, d, np.zeros_like(d), offsets=gpos / r0, units="xy",
                             offset_transform=ax.transData, facecolors=GLUED_COLOUR,
                             edgecolors="0.35", linewidths=0.5, zorder=1.5)
    ax.add_collection(coll)
    return coll


def draw_floor(ax, depth):
    """A grey band below y = 0 (depth in the axes' units) marking the floor."""
    ax.axhspan(-depth, 0.0, color=FLOOR_COLOUR, lw=0, zorder=0)


class DiskColours:
    """Face colours of the disks for one colour mode, with limits shared by all frames.

    stripe: alternating tracer stripes; speed: |v| in sqrt(g d), 0 to the largest speed of
    the frames given (viridis); rotation: omega in sqrt(g/d), symmetric about 0 up to the
    99th percentile of |omega| (coolwarm)."""

    def __init__(self, mode: str, frames: list):
        if mode not in COLOR_MODES:
            raise ValueError(f"colour mode '{mode}': use one of {', '.join(COLOR_MODES)}")
        self.mode = mode
        self.mappable = None
        if mode == "speed":
            vmax = max(float(np.max(np.hypot(f["vel"][:, 0], f["vel"][:, 1]))) for f in frames)
            self.mappable = cm.ScalarMappable(
                mcolors.Normalize(0.0, max(vmax, 1e-6)), "viridis")
            self.label = "speed |v| / sqrt(g d)"
        elif mode == "rotation":
            om = np.concatenate([np.abs(f["omega"]) for f in frames])
            vmax = float(np.percentile(om, 99)) if om.size else 1.0
            self.mappable = cm.ScalarMappable(
                mcolors.Normalize(-max(vmax, 1e-6), max(vmax, 1e-6)), "coolwarm")
            self.label = "angular velocity omega / sqrt(g/d) (counter-clockwise > 0)"

    def __call__(self, frame):
        if self.mode == "stripe":
            return np.array(STRIPE_COLOURS)[frame["stripe"] % 2]
        if self.mode == "speed":
            return self.mappable.to_rgba(np.hypot(frame["vel"][:, 0], frame["vel"][:, 1]))
        return self.mappable.to_rgba(frame["omega"])


def view_limits(run, frames: list) -> tuple:
    """(xmax, ymax) in R0 for a view of frames: x frames the final deposit of the last frame,
    not the few disks rolling away (see analysis.deposit_mask); y the highest disk top."""
    from granucol.analysis.deposit import deposit_mask
    r0 = float(run.parameters["half_width"])
    last = frames[-1]
    dep = deposit_mask(last["pos"], last["radius"], last["vel"], last["omega"])
    if not dep.any():
        dep[:] = True
    xmax = 1.25 * float(np.max(np.abs(last["pos"][dep, 0]) + last["radius"][dep])) / r0
    ymax = max(float(np.max(f["pos"][:, 1] + f["radius"])) for f in frames) / r0
    return max(xmax, 1.1), ymax


def frames_at_times(run, times) -> list[int]:
    """Frame indices nearest to each requested time t* (in the order given)."""
    ft = run.frame_times()
    return [int(np.argmin(np.abs(ft - t))) for t in times]


def snapshot_times(times, count=4):
    """Frame indices spread over the run (first and last included)."""
    idx = np.unique(np.linspace(0, len(times) - 1, count).round().astype(int))
    return [int(i) for i in idx]


def figure_snapshots(run, path: Path, frames=None, color: str = "stripe", dpi: int = 110):
    """Figure 1: the column at a few frames (indices; default four spread over the run), one
    panel each, x and y in R0, disks at true radii coloured by ``color`` (see DiskColours),
    the floor, and the walls x = +/-R0 for a prepared column. The format follows the suffix
    of path (PNG, PDF, SVG, ...)."""
    r0 = float(run.parameters["half_width"])
    times = run.frame_times()
    frames = snapshot_times(times) if frames is None else frames
    data = [run.frame(i) for i in frames]
    colours = DiskColours(color, data)
    xmax, ymax = view_limits(run, data)
    panel_h = min(max(8.0 * ymax / (2.2 * xmax), 0.8), 4.0)
    fig, axes = plt.subplots(len(data), 1, figsize=(8, 0.8 + (panel_h + 0.3) * len(data)),
                             sharex=True, squeeze=False, layout="compressed")
    last = len(times) - 1
    for ax, f, index in zip(axes[:, 0], data, frames):
        loose = None
        if run.stage == "collapse":   # loose disks (outside the deposit) hollow
            from granucol.analysis.deposit import deposit_mask
            dep = deposit_mask(f["pos"], f["radius"], f["vel"], f["omega"])
            loose = ~dep if dep.any() else None
        draw_disks(ax, f["pos"], f["radius"], f["stripe"], r0, colours(f), loose=loose)
        draw_glued(ax, run, r0)
        draw_floor(ax, 0.05 * ymax)
        if run.stage == "prepared":
            for x in (-1.0, 1.0):
                ax.axvline(x, color="k", lw=1.2)
        ax.set_xlim(-1.05 * xmax, 1.05 * xmax)
        ax.set_ylim(-0.05 * ymax, 1.05 * ymax)
        mark_cropped(ax, f["pos"], f["radius"], r0, 1.05 * xmax, 1.05 * ymax)
        if run.stage == "collapse" and index == last:
            draw_height_spread(ax, f, r0, floor_top(run.parameters))
        ax.set_ylabel("y / R0")
        ax.set_title(f"t* = {f['time']:.1f}", loc="left", fontsize="medium")
    axes[-1, 0].set_xlabel("x / R0")
    key = legend_key(colours.mode, run.stage == "collapse", bool(run.glued()[1].size))
    fig.legend(*zip(*key), loc="outside lower center", ncol=min(len(key), 4), fontsize="x-small",
               frameon=False)
    if colours.mappable is not None:
        fig.colorbar(colours.mappable, ax=axes[:, 0].tolist(), label=colours.label,
                     shrink=min(1.0, 0.9 / len(data) + 0.3))
    from granucol.analysis.deposit import title_of
    fig.suptitle(title_of(run.parameters))
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def mark_cropped(ax, pos, radius, r0, xlim, ylim) -> dict:
    """Disks wholly outside the view |x| <= xlim, y <= ylim (in R0): a grey triangle on the
    frame's edge at the height of each (its x for those above), and a count per side, so that
    no disk leaves the picture unmarked. Returns {'left', 'right', 'top'} counts."""
    x, y, r = pos[:, 0] / r0, pos[:, 1] / r0, radius / r0
    right, left = x - r > xlim, x + r < -xlim
    top = (y - r > ylim) & ~right & ~left
    counts = {}
    for name, sel, marker, xy, text_at, ha in (
            ("right", right, ">", lambda: (np.full(sel.sum(), xlim), np.minimum(y[sel], ylim)), (0.995, 0.93), "right"),
            ("left", left, "<", lambda: (np.full(sel.sum(), -xlim), np.minimum(y[sel], ylim)), (0.005, 0.93), "left"),
            ("top", top, "^", lambda: (x[sel], np.full(sel.sum(), ylim)), (0.5, 0.93), "center")):
        counts[name] = int(sel.sum())
        if not sel.any():
            continue
        px, py = xy()
        ax.plot(px, py, marker, color="0.35", ms=4, ls="none", clip_on=False, label=f"cropped {name}")
        ax.text(*text_at, f"{sel.sum()} disk{'s' if sel.sum() > 1 else ''} beyond the frame",
                transform=ax.transAxes, ha=ha, va="top", fontsize="x-small", color="0.3")
    return counts


def legend_key(mode: str, collapse: bool, glued: bool) -> list:
    """[(handle, label)] of what a snapshot figure draws: the stripe colours (colour mode
    'stripe'), hollow disks (outside the deposit: rolling away or a creeping flank), the
    glued floor's disks, the edge triangles of disks beyond the frame, and on the last frame
    of a collapse H_f and the extents whose mean is R_f."""
    from matplotlib.lines import Line2D
    disk = dict(marker="o", ls="none", ms=7)
    key = []
    if mode == "stripe":
        key += [(Line2D([], [], mfc=STRIPE_COLOURS[0], mec=STRIPE_COLOURS[0], **disk),
                 "tracer stripes (alternating colours, bottom band first)"),
                (Line2D([], [], mfc=STRIPE_COLOURS[1], mec=STRIPE_COLOURS[1], **disk), "")]
    if collapse:
        key.append((Line2D([], [], mfc="none", mec=STRIPE_COLOURS[0], **disk),
                    "hollow: not in the deposit (rolling away, or a flank still creeping)"))
    if glued:
        key.append((Line2D([], [], mfc=GLUED_COLOUR, mec="0.35", **disk), "glued floor (fixed disks)"))
    key.append((Line2D([], [], marker=">", color="0.35", ls="none", ms=5), "disk beyond the frame (at its height)"))
    if collapse:
        key += [(Line2D([], [], color="crimson", lw=1.5), "$H_f$ (last frame)"),
                (Line2D([], [], color="crimson", lw=1.0, ls="--"), "deposit extents; $R_f$ their mean")]
    return key


def floor_top(prm) -> float:
    from granucol.analysis.deposit import floor_top as top
    return top(prm)


def draw_height_spread(ax, frame, r0, top: float = 0.0):
    """H_f (a short line over the axis, 1 d either side) and the deposit's left and right
    extents (whose mean is R_f) on the last frame, in R0 (analysis.measure_deposit). H_f is
    measured, as the report does, from the floor's top ``top`` (d: the glued row's top) and
    drawn at that height above it."""
    from granucol.analysis.deposit import CENTRE_HALF_WIDTH, above_floor, measure_deposit
    dep = measure_deposit(above_floor(frame["pos"], top), frame["radius"], frame["vel"], frame["omega"],
                          frame["mass"])
    if not dep.n_deposit:
        return
    w = 3 * CENTRE_HALF_WIDTH / r0
    y = (top + dep.height) / r0
    ax.plot([-w, w], [y] * 2, "-", color="crimson", lw=1.5, label=f"H_f = {dep.height / r0:.2f} R0")
    for x in (-dep.spread_left / r0, dep.spread_right / r0):
        ax.axvline(x, color="crimson", lw=1.0, ls="--", label=f"R_f = {dep.spread / r0:.2f} R0 (mean of the extents)")
    above = " above the row" if top else ""
    ax.text(0.0, y, f" $H_f$ = {dep.height / r0:.2f} R0{above}", color="crimson", fontsize="x-small",
            ha="left", va="bottom")
    ax.text(dep.spread_right / r0, 0.5 * y, f" $R_f$ = {dep.spread / r0:.2f} R0",
            color="crimson", fontsize="x-small", ha="left", va="center")


# the legend's name of a loss role (kernels/model.py); another role is named as it is
LOSS_LABELS = {"hysteresis": "hysteresis", "damping": "viscous damping",
               "friction": "sliding friction", "rolling": "rolling resistance"}


def figure_energies(run, path: Path):
    """Figure 2: E_p*, E_k*, E_rot* and E_diss* = 1 - E_p* - E_k* (the paper's balance, E_rot
    inside it) against t*, and the losses booked in the kernels, one curve per loss role
    (hysteresis or the dashpot's damping, friction and, where it is not zero, rolling
    resistance), and their sum."""
    en = run.energies()
    e0 = float(run.attrs["initial_potential_energy"])
    t = en["time"]
    ep = en["potential_energy"] / e0
    ek = en["kinetic_energy"] / e0
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, ep, "-", label="$E_p^*$")
    ax.plot(t, ek, "--", label="$E_k^*$ (translation)")
    ax.plot(t, en["rotational_energy"] / e0, "--", lw=1, label="$E_{rot}^*$")
    ax.plot(t, 1.0 - ep - ek, "-.", label="$E_{diss}^* = 1 - E_p^* - E_k^*$")
    channels = [(k, "lost: " + LOSS_LABELS.get(k[len("dissipated_"):], k[len("dissipated_"):]))
                for k in en if k.startswith("dissipated_")]      # one per loss role
    direct = sum(en[k] for k, _ in channels) / e0
    for (k, label), style in zip(channels, itertools.cycle(((0, (1, 1)), (0, (3, 1, 1, 1)), (0, (5, 2))))):
        if k == "dissipated_rolling" and not np.any(en[k]):
            continue
        ax.plot(t, en[k] / e0, ls=style, lw=1, label=label)
    ax.plot(t, direct, ":", color="grey", label="lost, booked (sum of the above)")
    ax.set_xlabel("t*")
    ax.set_ylabel("E / E0")
    ax.set_ylim(-0.02, 1.05)
    # outside the axes, so that no curve is hidden (E_p runs along the top at first)
    ax.legend(frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    from granucol.analysis.deposit import title_of
    ax.set_title(title_of(run.parameters), fontsize="small")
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


# -- sweeps: the paper's Figures 3 and 4 --------------------------------------------------------
FRICTION_STYLE = {0.3: dict(marker="o", mfc="k", mec="k", ls="none"),     # filled circles
                  0.57: dict(marker="s", mfc="none", mec="k", ls="none")}  # open squares
_OTHER_MARKERS = "^vD<>p"


def _style(mu: float, k: int) -> dict:
    for m, st in FRICTION_STYLE.items():
        if abs(mu - m) < 1e-9:
            return dict(st)
    return dict(marker=_OTHER_MARKERS[k % len(_OTHER_MARKERS)], mfc="0.5", mec="k", ls="none")


CLASSIC_KEYS = {"a": "aspect_ratio", "height": "final_height", "runout": "runout"}


def _sweep_axes(rows, ylabel, a_key="aspect_ratio"):
    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("a = H0/R0")
    ax.set_ylabel(ylabel)
    a = np.array([r[a_key] for r in rows], float)
    # the data's range: the literature's laws are drawn (clipped) over it, not beyond
    grid = np.geomspace(a.min() / 1.25, a.max() * 1.25, 200)
    ax.set_xlim(grid[0], grid[-1])
    return fig, ax, grid


def _save(fig, base: Path) -> list:
    base = Path(base)
    base.parent.mkdir(parents=True, exist_ok=True)
    paths = [base.with_suffix(".png"), base.with_suffix(".pdf")]
    fig.tight_layout()
    fig.savefig(paths[0], dpi=110)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def _groups(rows) -> list:
    """[(legend label, style key, rows)]: the members by their setting (the row's ``group``,
    set by sweep.write_results from friction and every varied key but a and the seed), or
    by friction alone in rows without it."""
    if any("group" in r for r in rows):
        names = sorted({r["group"] for r in rows}, key=lambda g: [r.get("group") == g for r in rows].index(True))
        return [(g, None, [r for r in rows if r["group"] == g]) for g in names]
    return [(f"μ = {mu:g}", mu, [r for r in rows if r["friction"] == mu])
            for mu in sorted({r["friction"] for r in rows})]


GROUP_COLOURS = ("k", "tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def _points(ax, rows, key, a_key="aspect_ratio", held=()):
    """The members, by setting (_groups). Arrested members whose measure is not positive (a
    deposit narrower than the column: negative runout), which a log axis cannot show, as
    triangles on the bottom edge. Members that did not arrest by run.max_time: those named in
    ``held`` (in the figure's fit: sweep.analyse) as pluses in their setting's colour, the
    others as grey crosses (left out of the fit), where their measure is positive."""
    for k, (label, mu, grp) in enumerate(_groups(rows)):
        sel = [r for r in grp if r["arrested"] and r[key] > 0]
        style = _style(mu, k) if mu is not None else dict(
            marker=_OTHER_MARKERS[k % len(_OTHER_MARKERS)], mfc="none",
            mec=GROUP_COLOURS[k % len(GROUP_COLOURS)], ls="none")
        ax.plot([r[a_key] for r in sel], [r[key] for r in sel], ms=5, label=f"granucol, {label}", **style)
        kept = [r for r in grp if not r["arrested"] and r.get("name") in held and r[key] > 0]
        if kept:
            ax.plot([r[a_key] for r in kept], [r[key] for r in kept], "+", ms=6,
                    color=style.get("mec", "k"), label=f"{label}, not arrested by t* max (in the fit)")
    below = [r for r in rows if r["arrested"] and not r[key] > 0]
    if below:
        ax.plot([r[a_key] for r in below], [0.03] * len(below), "v", color="0.3", ms=5,
                transform=ax.get_xaxis_transform(), clip_on=False,
                label=f"{len(below)} at or below zero (on the axis)")
    lost = [r for r in rows if not r["arrested"] and r.get("name") not in held and r[key] > 0]
    if lost:
        ax.plot([r[a_key] for r in lost], [r[key] for r in lost], "x", color="0.6", ms=5,
                label="not arrested by t* max (left out of the fit)")


def figure_height(rows, fits, base, keys=CLASSIC_KEYS) -> list:
    """Figure 3: H_f/R0 against a, log-log; the experimental laws of Lube et al. (2004,
    dashed: 0.88 a^(1/6) above a = 1.7) and Lajeunesse et al. (2004, solid: a up to 0.74, then
    0.74), and the fitted law (dotted) above a_crit for each friction. ``keys`` name the rows'
    a, height and runout measures (sweep.MEASURES)."""
    fig, ax, g = _sweep_axes(rows, "$H_f$ / $R_0$", keys["a"])
    _points(ax, rows, keys["height"], keys["a"],
            held={name for f in fits.values() for name in f.get("held", ())})
    ax.plot(g[g >= 1.7], 0.88 * g[g >= 1.7] ** (1 / 6), "k--", lw=1, label="Lube et al. (2004)")
    ax.plot(g, np.where(g <= 0.74, g, 0.74), "k-", lw=1, label="Lajeunesse et al. (2004)")
    for key, f in fits.items():
        h = f["height_fit"]
        if h["a_crit"] is None:
            continue
        sel = g >= h["a_crit"]
        extrapolated = " (a_crit extrapolated)" if f.get("caveat") and "extrapolated" in f["caveat"] else ""
        ax.plot(g[sel], h["c"] * g[sel] ** h["b"], ":", color="k" if abs(f["friction"] - 0.3) < 1e-9 else "0.45",
                lw=1.3, label=f"fit {f.get('label', 'μ = ' + key)}: a_crit = {h['a_crit']:.2f}, "
                              f"b = {h['b']:.2f}{extrapolated}")
    ax.legend(fontsize=7, frameon=False)
    return _save(fig, base)


def figure_spread(rows, fits, base, keys=CLASSIC_KEYS) -> list:
    """Figure 4: the runout (R_f - R0)/R0 against a, log-log, with Lube et al. (dashed:
    1.24 a below 1.7, 1.6 a^(1/2) above) and Lajeunesse et al. (solid: 1.35 a below 0.74,
    2.0 a^(1/2) above), and the fitted power law above a_crit (dotted) for each friction.
    The x axis spans the members' aspect ratios (the laws are clipped to it)."""
    fig, ax, g = _sweep_axes(rows, "($R_f$ − $R_0$) / $R_0$", keys["a"])
    _points(ax, rows, keys["runout"], keys["a"])
    ax.plot(g, np.where(g < 1.7, 1.24 * g, 1.6 * np.sqrt(g)), "k--", lw=1, label="Lube et al. (2004)")
    ax.plot(g, np.where(g < 0.74, 1.35 * g, 2.0 * np.sqrt(g)), "k-", lw=1, label="Lajeunesse et al. (2004)")
    for key, f in fits.items():   # the runout's power law above a_crit (results.json)
        rf = f.get("runout_fit") or {}
        if rf.get("b") is None:
            continue
        sel = g >= rf.get("a_min", 0.0)
        ax.plot(g[sel], rf["c"] * g[sel] ** rf["b"], ":", color="k" if abs(f["friction"] - 0.3) < 1e-9 else "0.45",
                lw=1.3, label=f"fit {f.get('label', 'μ = ' + key)}: runout ∝ a^{rf['b']:.2f}")
    ax.legend(fontsize=7, frameon=False)
    return _save(fig, base)


def _numeric(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _x_key(summary: list, by: list, a_key: str) -> str:
    """The x axis of figure_axes: of the varied keys but a (a when it is the only one), the
    numeric one with the most values (the first of those in the sweep file on a tie); a text
    key (floor kind, law) only when no key is numeric."""
    keys = [k for k in by if k != a_key] or list(by)

    def rank(k):
        vals = {json.dumps(e["values"][k], default=str) for e in summary}
        return (not all(_numeric(e["values"][k]) for e in summary), -len(vals), keys.index(k))
    return min(keys, key=rank)


def figure_axes(summary: list, by: list, base, title: str = "") -> list:
    """The sweep against the axes it varied: one panel per quantity (sweep.SUMMARY_QUANTITIES
    with a value), the seed mean of each setting (sweep.summarise) against one varied key
    (_x_key: a numeric key but a, with the most values), one line per setting of the others, bars
    the 95 % interval of the mean over the seeds (none from one seed). Text values (floor
    kinds, laws) are spaced evenly and named on the axis."""
    from granucol.study.sweep import A_KEY, SUMMARY_QUANTITIES, SYMBOL, label_of
    xkey = _x_key(summary, by, A_KEY)
    others = [k for k in by if k != xkey]
    xs = []
    for e in summary:
        if e["values"][xkey] not in xs:
            xs.append(e["values"][xkey])
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs)
    where = (lambda v: v) if numeric else (lambda v: xs.index(v))
    quantities = [q for q in SUMMARY_QUANTITIES if any(e[q]["mean"] is not None for e in summary)]
    if not quantities:   # no member arrested: nothing to draw (summary.csv says so)
        return []
    ncol = 2 if len(quantities) > 1 else 1
    nrow = max(-(-len(quantities) // ncol), 1)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 2.8 * nrow + 0.6), squeeze=False)
    lines = {}
    for e in summary:
        lines.setdefault(json.dumps({k: e["values"][k] for k in others}, default=str), []).append(e)
    for ax, q in zip(axes.flat, quantities):
        for k, (key, grp) in enumerate(lines.items()):
            grp = sorted(grp, key=lambda e: where(e["values"][xkey]))
            x = [where(e["values"][xkey]) for e in grp]
            y = [np.nan if e[q]["mean"] is None else e[q]["mean"] for e in grp]
            err = [0.0 if e[q]["ci95"] is None else e[q]["ci95"] for e in grp]
            label = label_of(json.loads(key)) or "mean over the seeds"
            ax.errorbar(x, y, yerr=err, marker=_OTHER_MARKERS[k % len(_OTHER_MARKERS)], ms=4, capsize=3,
                        color=GROUP_COLOURS[k % len(GROUP_COLOURS)], lw=1, label=label)
        ax.set_ylabel(SUMMARY_QUANTITIES[q])
        ax.set_xlabel(SYMBOL.get(xkey, xkey))
        if not numeric:
            ax.set_xticks(range(len(xs)), [str(v) for v in xs])
    for ax in list(axes.flat)[len(quantities):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if labels:
        fig.legend(handles, labels, loc="upper center", ncol=min(len(labels), 3), fontsize="small",
                   frameon=False, title="seed means, bars: 95 % t interval of the mean (n − 1 dof)", title_fontsize="small")
    none = [e["label"] for e in summary if not e["arrested"]]
    if none:   # settings with no deposit to average: said on the figure, not left blank
        title = (title + "; " if title else "") + f"no member arrested, not drawn: {'; '.join(none)}"
    if title:
        fig.suptitle(title, y=0.995, fontsize="small", x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 1.0 - min(0.9 / (2.8 * nrow + 0.6), 0.2)))
    return _save_tight(fig, base)


def _save_tight(fig, base: Path) -> list:
    base = Path(base)
    base.parent.mkdir(parents=True, exist_ok=True)
    paths = [base.with_suffix(".png"), base.with_suffix(".pdf")]
    fig.savefig(paths[0], dpi=110)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths
