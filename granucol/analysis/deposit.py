"""Measurements of columns and deposits, and the report of a finished run.

Deposit: the largest set of resting disks (speed |v| + |omega| r below ``REST_SPEED``,
0.02 sqrt(g d)) connected through disk-disk gaps below ``CONTACT_GAP`` (0.05 d). Disks outside
it are loose and disregarded: in this model (no rolling resistance) a disk that leaves the
pile rolling on the flat floor never stops, and such rollers would otherwise be counted as
deposit while they touch it. Its centre height H_f is the top
(y + r) of the highest deposit disk whose centre lies within 1 d of the axis x = 0; its spread
R_f is the mean of its left and right extents from x = 0 (outermost x -/+ r).
Every height is measured from the floor's top y_top (``floor_top``: 0 on the flat floor, the
row top d_g on a glued floor, whose fixed disks are never part of any measure: run files and
States keep them apart from the column's disks).
Column height H0 (settled column): the median over 2 d wide bins across the column of the
highest disk top in each bin.

Measures that lean less on thresholds (the report's ``*_surface`` and ``*_mass99`` keys):
the same statistic for H0 and H_f, the mean over the central window |x| <= SURFACE_WINDOW
(2 d) of the upper envelope h(x) of the disks (all disks of the settled column; the deposit's
disks at the end), so that their ratio compares like with like; and beside the outermost-disk
R_f, the edges that hold the central MASS_FRACTION (99 %) of the deposit's mass (0.5 % beyond
each; R_99 the mean of the two), which one roller resting for a moment cannot move far.

Flank angle (the report's ``flank_angle_deg``): the heap's slope with no threshold in d. On
the deposit profile h(x), H = max h; each free flank is the contiguous run of samples from
its outermost rise above FLANK_BAND[0] H to its first reach of FLANK_BAND[1] H (20 % and
80 %), and its angle is atan of the slope of a least-squares line through them. The band
leaves out the foot (the thin front and rollers resting at it) and the crest (the rounded apex
or, on a flat-topped deposit, the plateau, which lies above 0.8 H and so never enters the fit).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from granucol.analysis.clusters import cluster_labels
from granucol.kernels.cells import neighbor_list

CONTACT_GAP = 0.05   # d: disks closer than this belong to the same deposit
REST_SPEED = 0.02    # sqrt(g d): disks slower than this (|v| + |omega| r) are at rest
HOLD_SPEED = 2 * REST_SPEED   # sqrt(g d): a deposit member of the last arrest check stays one below this
CENTRE_HALF_WIDTH = 1.0  # d: centre height uses disks with |x| below this
LOOSE_WARNING = 0.1      # a report warns when more than this share of the disks is loose
PROFILE_STEP = 0.25      # d: spacing of the points of the deposit profile h(x)
SURFACE_WINDOW = 2.0     # d: H0 and H_f (surface) are the mean of h(x) over |x| <= this
MASS_FRACTION = 0.99     # the mass edge holds this fraction of each side's deposit mass
FLANK_BAND = (0.2, 0.8)  # the flank fit uses the profile between these fractions of the heap height
FLANK_MIN_POINTS = 3     # fewer profile samples than this in a flank's band: no angle (nan)


@dataclass
class Deposit:
    height: float          # H_f at the centre, d
    spread: float          # R_f, mean of left and right extents, d
    spread_left: float     # d
    spread_right: float    # d
    n_deposit: int         # disks in the deposit
    n_loose: int           # disks outside it
    kinetic_per_disk: float  # mean translational + rotational energy of deposit disks, m g d

    def as_dict(self):
        return asdict(self)


def above_floor(pos, top: float):
    """Positions [N, 2] with y measured from the floor's top ``top`` (d); ``pos`` itself when
    top is 0 (the flat floor: no arithmetic at all)."""
    if not top:
        return pos
    out = np.array(pos, dtype=float)
    out[:, 1] -= top
    return out


def floor_top(prm: dict) -> float:
    """y_top (d) from run-file parameters: 0 on the flat floor and in files written before the
    glued floor."""
    return float(prm.get("floor_top", 0.0))


def deposit_mask(pos, radius, vel=None, omega=None, rest_speed: float = REST_SPEED,
                 contact_gap: float = CONTACT_GAP) -> np.ndarray:
    """Boolean [N]: the largest gap-connected cluster of resting disks (of all disks when
    no velocities are given); the thresholds default to REST_SPEED and CONTACT_GAP."""
    n = pos.shape[0]
    resting = np.ones(n, bool)
    if vel is not None:
        resting = np.hypot(vel[:, 0], vel[:, 1]) + np.abs(omega) * radius < rest_speed
        if not resting.any():
            return resting
    idx = np.flatnonzero(resting)
    if idx.size == 1:
        return resting
    _, _, _, pi, pj = neighbor_list(np.ascontiguousarray(pos[idx]), radius[idx], contact_gap)
    labels = cluster_labels(pi, pj, idx.size)
    counts = np.bincount(labels, minlength=idx.size)
    mask = np.zeros(n, bool)
    mask[idx[labels == int(np.argmax(counts))]] = True
    return mask


def measure_deposit(pos, radius, vel=None, omega=None, mass=None, mask=None,
                    centre_half_width: float = CENTRE_HALF_WIDTH) -> Deposit:
    """Height at the centre and spread of the deposit (lengths in d); with velocities, only
    resting disks count (see the module docstring); ``mask``: the deposit_mask when known."""
    mask = deposit_mask(pos, radius, vel, omega) if mask is None else mask
    if not mask.any():
        return Deposit(math.nan, math.nan, math.nan, math.nan, 0, pos.shape[0], math.nan)
    x, y, r = pos[mask, 0], pos[mask, 1], radius[mask]
    near = np.abs(x) < centre_half_width
    if not near.any():   # no disk at the axis: take the disk nearest to it
        near = np.abs(x) == np.abs(x).min()
    height = float(np.max(y[near] + r[near]))
    left = float(-(x - r).min())
    right = float((x + r).max())
    ke = 0.0
    if vel is not None and mass is not None:
        m = mass[mask]
        ke = float(np.sum(0.5 * m * np.sum(vel[mask] ** 2, axis=1)
                          + 0.25 * m * r ** 2 * omega[mask] ** 2) / mask.sum())
    return Deposit(height=height, spread=0.5 * (left + right), spread_left=left,
                   spread_right=right, n_deposit=int(mask.sum()), n_loose=int((~mask).sum()),
                   kinetic_per_disk=ke)


def pile_mask(pos, radius, mask, contact_gap: float = CONTACT_GAP) -> np.ndarray:
    """Boolean [N]: the pile the deposit ``mask`` belongs to, the gap-connected cluster of all
    disks, moving or not, that holds the most deposit disks; the deposit itself when it is
    empty. Its disks outside the deposit touch it and still move: a creeping flank (a roller
    that has left is not connected)."""
    if not mask.any():
        return mask.copy()
    _, _, _, pi, pj = neighbor_list(np.ascontiguousarray(pos), radius, contact_gap)
    labels = cluster_labels(pi, pj, pos.shape[0])
    return labels == int(np.argmax(np.bincount(labels[mask])))


def _extent(pos, radius, sel) -> tuple:
    if not sel.any():
        return math.nan, math.nan
    return float(-(pos[sel, 0] - radius[sel]).min()), float((pos[sel, 0] + radius[sel]).max())


def arrest_record(pos, radius, vel, omega, mass, prev: dict = None) -> dict:
    """What an arrest check keeps of the deposit at one check (JSON-able: checkpoints keep the
    last one): Deposit.as_dict, its members as hex of the packed mask (``members``), and the
    pile's (pile_mask) size and left and right extents (d).

    With the record of the previous check (``prev``), membership has hysteresis: a disk joins
    when it rests (deposit_mask, REST_SPEED) and a member of ``prev`` stays one while it is in
    the largest cluster of disks slower than HOLD_SPEED. Without it, a deposit at rest whose
    tip disks rock at about REST_SPEED swaps them in and out at every check and moves its
    extent by a disk each time (measured: a 3207-disk a = 5 column, E_kin/N ~ 4e-7 m g d, never
    quiet to t* = 250; with the hysteresis arrested at t* = 74).
    ``n_creeping``: the disks of the pile outside the deposit (moving while they touch it).
    The final deposit (measure_deposit) has no hysteresis."""
    mask = deposit_mask(pos, radius, vel, omega)
    if prev is not None and "members" in prev and mask.any():
        held = members_of(prev, pos.shape[0]) & deposit_mask(pos, radius, vel, omega, rest_speed=HOLD_SPEED)
        mask = mask | held
    dep = measure_deposit(pos, radius, vel, omega, mass, mask)
    pile = pile_mask(pos, radius, mask)
    left, right = _extent(pos, radius, pile)
    return dict(dep.as_dict(), members=np.packbits(mask).tobytes().hex(), n_pile=int(pile.sum()),
                pile_left=left, pile_right=right, n_creeping=int(np.count_nonzero(pile & ~mask)))


def members_of(record: dict, n: int) -> np.ndarray:
    """The deposit mask [n] an arrest_record keeps."""
    return np.unpackbits(np.frombuffer(bytes.fromhex(record["members"]), np.uint8), count=n).astype(bool)


def quiet_interval(prev: dict, now: dict, n: int, kinetic: float, extent: float, min_deposit: float,
                   max_creeping: float = 1.0) -> bool:
    """Whether the interval between two arrest checks (arrest_record) was quiet: the deposit's
    mean kinetic energy per disk below ``kinetic`` (m g d), its centre height, spread and left
    and right extents each changed by less than ``extent`` (d), at most
    max(1, n/1000) disks joined or left it (the members themselves, not their count), at most
    max(1, ``max_creeping`` n) still move while they touch it (a creeping flank:
    ``n_creeping``), and it holds at least ``min_deposit`` of the n disks. A record without
    members (a checkpoint of a version before them) is never quiet."""
    if "members" not in prev or "members" not in now or not now["n_deposit"]:
        return False
    if now.get("n_creeping", 0) > max(1, int(max_creeping * n)):
        return False
    changed = int(np.count_nonzero(members_of(prev, n) ^ members_of(now, n)))
    return bool(now["kinetic_per_disk"] < kinetic
                and abs(now["height"] - prev["height"]) < extent
                and abs(now["spread"] - prev["spread"]) < extent
                and abs(now["spread_left"] - prev["spread_left"]) < extent
                and abs(now["spread_right"] - prev["spread_right"]) < extent
                and changed <= max(1, n // 1000)
                and now["n_deposit"] >= min_deposit * n)


def creeping(pos, radius, vel, omega, mask) -> dict:
    """The deposit's creeping flank: the disks of its pile (pile_mask) outside it, moving
    while they touch it. Returns {'n' (disks), 'max_speed' (sqrt(g d)), 'left', 'right'
    (the pile's extents, d, nan without deposit)}."""
    pile = pile_mask(pos, radius, mask)
    flank = pile & ~mask
    speed = np.hypot(vel[:, 0], vel[:, 1]) + np.abs(omega) * radius
    left, right = _extent(pos, radius, pile)
    return {"n": int(flank.sum()), "max_speed": float(speed[flank].max()) if flank.any() else 0.0,
            "left": left, "right": right}


def deposit_warnings(dep: Deposit, n: int, r0: float, where: str = "", creep: dict = None,
                     rolling: float = 0.0) -> list:
    """What a report (and the run's log) should warn about in a deposit, each with what to do:
    a creeping flank (``creep``, from creeping), a large share of loose disks (why, told by
    whether the run had a rolling resistance ``rolling``), a deposit narrower than the column."""
    pre = f"{where}: " if where else ""
    out = []
    if creep and creep["n"] > max(1, n // 1000) and dep.n_deposit:
        out.append(f"{pre}a flank still creeping: {creep['n']} disks touching the deposit still move (up to "
                   f"{creep['max_speed']:.2g} sqrt(g d)); its pile reaches -{creep['left'] / r0:.2f} / "
                   f"+{creep['right'] / r0:.2f} R0 against the deposit's -{dep.spread_left / r0:.2f} / "
                   f"+{dep.spread_right / r0:.2f} R0: H_f and R_f describe the part at rest (the flank is drawn "
                   f"hollow in 'granucol plot'); to follow it until it settles, raise run.arrest_checks "
                   f"and run.max_time")
    if dep.n_deposit == 0:
        return [f"{pre}no deposit: no disk is at rest; the column broke up into rolling disks "
                f"(look at it with 'granucol plot'); use more disks (column.n_particles) or a longer run.max_time"]
    if dep.n_loose > LOOSE_WARNING * n:
        out.append(f"{pre}{dep.n_loose} of {n} disks ({dep.n_loose / n:.0%}) are loose, outside the deposit "
                   f"(more than {LOOSE_WARNING:.0%}): H_f and R_f describe the rest; "
                   + ("without rolling resistance about 50-300 disks roll away whatever N, so use more disks "
                      if not rolling else
                      f"even with rolling resistance (mu_r = {rolling:g}) some disks roll away; use more disks ")
                   + f"(column.n_particles or column.half_width) to make them a smaller share (README, "
                     f"'Stages and criteria')")
    if dep.spread < r0:
        out.append(f"{pre}the deposit (R_f = {dep.spread / r0:.2f} R0) is narrower than the column (R0): it "
                   f"is what stayed at rest in one piece after the rest rolled away, not a spread; look at "
                   f"the last frame ('granucol plot', loose disks hollow) and use a wider column (more disks)")
    return out


def envelope(pos, radius, xs) -> np.ndarray:
    """The upper envelope of the disks at the sorted points ``xs`` [K] (d): the highest
    y + sqrt(r^2 - (x - x_i)^2) of the disks that cover x, 0 where none does. Returns h [K]."""
    h = np.zeros(xs.size)
    for xi, yi, ri in zip(pos[:, 0], pos[:, 1], radius):
        k0, k1 = np.searchsorted(xs, [xi - ri, xi + ri])
        if k0 < k1:
            dx = xs[k0:k1] - xi
            h[k0:k1] = np.maximum(h[k0:k1], yi + np.sqrt(np.maximum(ri * ri - dx * dx, 0.0)))
    return h


def deposit_profile(pos, radius, mask, step: float = PROFILE_STEP):
    """The deposit's surface h(x): at points x every ``step`` d from its left to its right
    edge, the upper envelope of the deposit disks (see envelope). Returns (x, h) in d."""
    x, r = pos[mask, 0], radius[mask]
    if x.size == 0:
        return np.zeros(0), np.zeros(0)
    lo, hi = float((x - r).min()), float((x + r).max())
    xs = np.arange(lo, hi + 0.5 * step, step)
    return xs, envelope(pos[mask], r, xs)


def surface_height(pos, radius, mask=None, window: float = SURFACE_WINDOW,
                   step: float = PROFILE_STEP) -> float:
    """The mean of the upper envelope of the disks (those of ``mask``, default all) over the
    central window |x| <= ``window`` (d), sampled every ``step`` d: the one estimator of H0
    and H_f (d). A gap in the window counts as height 0 there; nan without disks."""
    if mask is not None:
        pos, radius = pos[mask], radius[mask]
    if radius.size == 0:
        return math.nan
    k = int(round(window / step))
    xs = step * np.arange(-k, k + 1)
    return float(envelope(pos, radius, xs).mean())


def mass_edge(pos, radius, mass, mask, fraction: float = MASS_FRACTION) -> tuple:
    """The deposit's edges that hold the central ``fraction`` of its mass: (1 - fraction)/2
    of the mass lies beyond each, the disks counted at their outer edges (x - r on the left,
    x + r on the right). Returns (left, right) as distances from the axis x = 0 in d, signed
    like the classic extents (-min(x - r), max(x + r)); nan without deposit disks."""
    x, r, m = pos[mask, 0], radius[mask], mass[mask]
    if x.size == 0:
        return math.nan, math.nan
    tail = 0.5 * (1.0 - fraction)

    def quantile(edge, q):   # the smallest edge with at least q of the mass at or below it
        order = np.argsort(edge, kind="stable")
        cum = np.cumsum(m[order])
        k = int(np.searchsorted(cum, q * cum[-1] * (1.0 - 1e-12)))
        return float(edge[order][min(k, edge.size - 1)])
    return -quantile(x - r, tail), quantile(x + r, 1.0 - tail)


def threshold_free(pos0, radius, pos, mass, mask, window: float = SURFACE_WINDOW,
                   fraction: float = MASS_FRACTION) -> dict:
    """The measures of a collapse that lean less on thresholds (d): ``initial_height_surface``
    (of the column at t = 0, positions ``pos0``), ``final_height_surface`` (of the deposit
    ``mask``), and the mass edges ``spread_mass_left``, ``spread_mass_right`` and their mean
    ``spread_mass``."""
    left, right = mass_edge(pos, radius, mass, mask, fraction)
    return {"initial_height_surface": surface_height(pos0, radius, window=window),
            "final_height_surface": surface_height(pos, radius, mask, window=window),
            "spread_mass_left": left, "spread_mass_right": right,
            "spread_mass": 0.5 * (left + right)}


def _flank_run(h, lo: float, hi: float) -> np.ndarray:
    """Indices [K] of one flank, walked from the outer edge (index 0 of ``h``) inwards: the
    samples after the last one below ``lo`` that precedes the first one at or above ``hi``,
    up to (not including) that one; empty when h never reaches ``hi``."""
    reach = np.flatnonzero(h >= hi)
    if reach.size == 0:
        return np.zeros(0, int)
    k80 = int(reach[0])
    below = np.flatnonzero(h[:k80] < lo)
    k20 = int(below[-1]) + 1 if below.size else 0
    return np.arange(k20, k80)


def flank_angles(xs, h, band: tuple = FLANK_BAND, min_points: int = FLANK_MIN_POINTS) -> dict:
    """The angles of the two free flanks of a deposit profile h(x) (``xs``, ``h`` [K] in d,
    xs increasing, as deposit_profile gives): a least-squares line through each flank between
    band[0] and band[1] of the heap height H = max h (see the module docstring), its angle
    atan(slope) in degrees, positive when the flank rises towards the heap (left) or falls
    away from it (right). Returns {"left", "right", "mean" (deg; nan for a flank with fewer
    than ``min_points`` samples, mean then the other one), "height" (H, d), "n_left",
    "n_right"}."""
    xs, h = np.asarray(xs, float), np.asarray(h, float)
    if xs.shape != h.shape or xs.ndim != 1:
        raise ValueError(f"flank_angles: xs and h must be 1-D of one length, got {xs.shape} and {h.shape}")
    if not 0.0 <= band[0] < band[1] <= 1.0:
        raise ValueError(f"flank_angles: band must be 0 <= lo < hi <= 1, got {band}")
    top = float(h.max()) if h.size else math.nan
    out = {"left": math.nan, "right": math.nan, "mean": math.nan, "height": top,
           "n_left": 0, "n_right": 0}
    if not top > 0.0:
        return out
    lo, hi = band[0] * top, band[1] * top
    for side, sign, order in (("left", 1.0, slice(None)), ("right", -1.0, slice(None, None, -1))):
        x_side, h_side = xs[order], h[order]
        k = _flank_run(h_side, lo, hi)
        out[f"n_{side}"] = int(k.size)
        if k.size >= min_points:
            slope = np.polyfit(x_side[k], h_side[k], 1)[0]
            out[side] = float(np.degrees(np.arctan(sign * slope)))
    both = [out[s] for s in ("left", "right") if not math.isnan(out[s])]
    out["mean"] = float(np.mean(both)) if both else math.nan
    return out


def final_deposit(run) -> dict:
    """The deposit of a finished collapse (runfile.RunFile) as arrays: ``mask`` [N] (True for
    deposit disks, by the definition above), ``x`` and ``h`` (the profile h(x), in d) and
    the disks' ``pos`` and ``radius``, with R0 (``half_width``) to scale them."""
    state = run.state()
    mask = deposit_mask(state.pos, state.radius, state.vel, state.omega)
    xs, h = deposit_profile(above_floor(state.pos, floor_top(run.parameters)), state.radius, mask)
    return {"mask": mask, "x": xs, "h": h, "pos": state.pos, "radius": state.radius,
            "half_width": float(run.parameters["half_width"]),
            "glued_pos": state.glued_pos, "glued_radius": state.glued_radius}


def final_overlap(state) -> float:
    """The deepest overlap (d) of the contacts left at the end: their delta_max over their
    life where the law keeps one (walton_braun), and at least their overlap now (from the
    positions: the measure of a law that keeps none, hooke), disk-disk, glued and wall."""
    from granucol.core.simulation import wall_overlaps
    n = state.n
    contact_dmax = state.contact_history.get("delta_max", np.zeros(0))
    wall_dmax = state.wall_history.get("delta_max", np.zeros(0))
    deepest = [float(contact_dmax.max()) if contact_dmax.size else 0.0,
               float(wall_dmax.max()) if wall_dmax.size else 0.0,
               float(wall_overlaps(state.pos, state.radius, state.side_walls, state.half_width).max()) if n else 0.0]
    keys = np.asarray(state.contact_keys, np.int64)
    if keys.size:   # key = id_a * (N + G) + id_b, ids >= N the glued disks (kernels/history.py)
        pos = np.concatenate([state.pos, state.glued_pos])
        radius = np.concatenate([state.radius, state.glued_radius])
        a, b = keys // (n + state.n_glued), keys % (n + state.n_glued)
        gap = np.hypot(*(pos[b] - pos[a]).T) - radius[a] - radius[b]
        deepest.append(float(np.max(-gap, initial=0.0)))
    return max(deepest)


def column_height(pos, radius, half_width, bin_width=2.0) -> float:
    """Settled column height H0 (d): median over bins of the highest disk top."""
    top = pos[:, 1] + radius
    nbins = max(int(2.0 * half_width / bin_width), 1)
    b = np.clip(((pos[:, 0] + half_width) / (2.0 * half_width) * nbins).astype(int), 0, nbins - 1)
    tops = np.full(nbins, np.nan)
    for k in range(nbins):
        sel = b == k
        if sel.any():
            tops[k] = top[sel].max()
    return float(np.nanmedian(tops))


def stripes(pos, height, n_stripes) -> np.ndarray:
    """Tracer stripe index [N] (0 at the bottom) of horizontal bands of a settled column."""
    return np.clip((pos[:, 1] / height * n_stripes).astype(np.int32), 0, n_stripes - 1)


LOSS_SHORT = {"hysteresis": "hyst"}   # a loss role's name in the report's table, where shorter


def _loss_keys(e: dict) -> list:
    """The keys dissipated_<role> of a report's energy (or a run's energy series), in the
    order of the model's laws."""
    return [k for k in e if k.startswith("dissipated_") and k != "dissipated_direct"]


def _direct_line(e: dict) -> tuple:
    """The report's line of the booked losses, one term per loss role (the rolling term only
    where it is not zero)."""
    keys = [k for k in _loss_keys(e) if k != "dissipated_rolling" or e[k] != 0.0]
    names = [LOSS_SHORT.get(k[len("dissipated_"):], k[len("dissipated_"):]) for k in keys]
    parts = " + ".join(f"{e[k]:.4f}" for k in keys)
    return f"dissipated, direct ({' + '.join(names)})", f"{e['dissipated_direct']:.4f} ({parts})"


def physics_of(prm: dict) -> dict:
    """Every option that shapes the physics of a run, from its run-file parameters (files
    written before an option existed read as its default): the frictions (disk-disk and at
    floor and walls), the rolling resistances, the contact laws, the floor and the
    preparation (``random``: settled by prepare; ``file``: a packing file)."""
    return {"friction": float(prm["friction"]),
            "wall_friction": float(prm.get("wall_friction", prm["friction"])),
            "rolling_friction": float(prm.get("rolling_friction", 0.0)),
            "wall_rolling_friction": float(prm.get("wall_rolling_friction", 0.0)),
            "restitution": float(prm["restitution"]),
            "normal_law": str(prm.get("normal_law", "walton_braun")),
            "tangential_law": str(prm.get("tangential_law", "cundall_strack")),
            "floor": str(prm.get("floor_kind", "flat")),
            "preparation": str(prm.get("packing", "random"))}


def physics_line(prm: dict) -> str:
    """physics_of in one line: 'mu = 0.5 (walls 0.5), mu_r = 0.1 (walls 0.1), eps = 0.75,
    walton_braun / cundall_strack, flat floor, random packing'."""
    p = physics_of(prm)
    return (f"mu = {p['friction']:.3g} (walls {p['wall_friction']:.3g}), mu_r = {p['rolling_friction']:.3g} "
            f"(walls {p['wall_rolling_friction']:.3g}), eps = {p['restitution']:.3g}, "
            f"{p['normal_law']} / {p['tangential_law']}, {p['floor']} floor, {p['preparation']} packing")


def title_of(prm: dict) -> str:
    """A figure's title: a, N and every physics option (physics_of), short."""
    p = physics_of(prm)
    parts = [f"a = {prm['aspect_ratio']:.2f}", f"N = {prm['n_particles']}", f"μ = {p['friction']:.2g}"]
    if p["wall_friction"] != p["friction"]:
        parts.append(f"μ walls = {p['wall_friction']:.2g}")
    parts.append(f"μr = {p['rolling_friction']:.2g}")
    if p["wall_rolling_friction"] != p["rolling_friction"]:
        parts.append(f"μr walls = {p['wall_rolling_friction']:.2g}")
    parts.append(f"{p['floor']} floor")
    if (p["normal_law"], p["tangential_law"]) != ("walton_braun", "cundall_strack"):
        parts.append(f"{p['normal_law']} / {p['tangential_law']}")
    if p["preparation"] != "random":
        parts.append(f"{p['preparation']} packing")
    return ", ".join(parts)


def report(run) -> dict:
    """The analysis of a finished collapse run (a runfile.RunFile), as a plain dict."""
    if run.stage != "collapse":
        from granucol.errors import GranucolError
        raise GranucolError(f"{run.path}: a '{run.stage}' file, not a collapse run: run 'granucol collapse' on its config")
    attrs = run.attrs
    prm = run.parameters
    state = run.state()
    r0 = float(prm["half_width"])
    top = floor_top(prm)
    pos = above_floor(state.pos, top)
    mask = deposit_mask(pos, state.radius, state.vel, state.omega)
    dep = measure_deposit(pos, state.radius, state.vel, state.omega, state.mass, mask)
    free = threshold_free(above_floor(run.frame(0)["pos"], top), state.radius, pos, state.mass, mask)
    flank = flank_angles(*deposit_profile(pos, state.radius, mask))
    en = run.energies()
    e0 = float(attrs["initial_potential_energy"])
    start = {k: float(v[0]) for k, v in en.items() if k != "time"}
    final = {k: float(v[-1]) for k, v in en.items() if k != "time"}
    totals = sum(en[k] for k in en if k != "time")
    balance = np.abs(totals - totals[0]) / e0
    ep, ek, er = final["potential_energy"] / e0, final["kinetic_energy"] / e0, final["rotational_energy"] / e0
    losses = _loss_keys(final)
    diss_direct = 0.0
    for k in losses:    # left to right in the order of the laws
        diss_direct += final[k]
    diss_direct /= e0
    ek_series = en["kinetic_energy"] / e0
    peak = int(np.argmax(ek_series))
    creep = creeping(pos, state.radius, state.vel, state.omega, mask)
    warnings = deposit_warnings(dep, int(prm["n_particles"]), r0, creep=creep,
                                rolling=float(prm.get("rolling_friction", 0.0)))
    if not attrs["arrested"]:
        warnings.append(f"not arrested by t* = {state.time:.1f}: the deposit may still move; raise run.max_time "
                        f"and run again (--overwrite)")
    repose = {}
    if prm.get("packing") == "pour":   # a poured heap: its angle of repose and its hold
        from granucol.analysis.repose import repose_report
        angle, info, more = repose_report(run, pos, state.radius, mask, bool(attrs["arrested"]),
                                          attrs["arrest_time"])
        repose = {"repose_angle_deg": angle, "repose": info}
        warnings += more
    run_peak = attrs.get("max_overlap")   # None in files written before it was recorded
    return {
        "file": str(run.path),
        "aspect_ratio": float(prm["aspect_ratio"]),
        "n_particles": int(prm["n_particles"]),
        "friction": float(prm["friction"]),
        "restitution": float(prm["restitution"]),
        "initial_height": float(prm["initial_height"]) / r0,
        "final_height": dep.height / r0,
        "final_spread": dep.spread / r0,
        "runout": (dep.spread - r0) / r0,
        "final_spread_left": dep.spread_left / r0,
        "final_spread_right": dep.spread_right / r0,
        "aspect_ratio_surface": free["initial_height_surface"] / r0,
        "initial_height_surface": free["initial_height_surface"] / r0,
        "final_height_surface": free["final_height_surface"] / r0,
        "height_ratio_surface": free["final_height_surface"] / free["initial_height_surface"],
        "final_spread_mass99": free["spread_mass"] / r0,
        "runout_mass99": (free["spread_mass"] - r0) / r0,
        "surface_window_d": SURFACE_WINDOW,
        "deposit_flank_slope_deg": {"left": flank["left"], "right": flank["right"], "mean": flank["mean"]},
        # the same numbers under the name of reports written before the rename (tables, scripts)
        "flank_angle_deg": {"left": flank["left"], "right": flank["right"], "mean": flank["mean"]},
        "heap_height": flank["height"] / r0,
        **repose,
        "loose_particles": dep.n_loose,
        "creeping_particles": creep["n"],
        "arrested": bool(attrs["arrested"]),
        "arrest_time": float(attrs["arrest_time"]) if attrs["arrested"] else None,
        "end_time": float(state.time),
        "half_width": r0,
        "energy": {
            "potential": ep,
            "kinetic": ek,
            "rotational": er,
            "elastic": final["elastic_energy"] / e0,
            "dissipated": 1.0 - ep - ek,
            "dissipated_direct": diss_direct,
            **{k: final[k] / e0 for k in losses},     # dissipated_<role> of each loss role
            "balance_error": float(balance[-1]),
            "balance_error_max": float(balance.max()),
            "initial_elastic": start["elastic_energy"] / e0,
            "kinetic_peak": float(ek_series[peak]),
            "kinetic_peak_time": float(en["time"][peak]),
        },
        "lengths_in": "R0 (half-width of the column)",
        "times_in": "t* = t sqrt(g/d)",
        "energies_in": "E0 (potential energy at the start of the collapse)",
        "wall_seconds": float(attrs.get("wall_seconds", math.nan)),
        "max_overlap": None if run_peak is None else float(run_peak),
        "max_overlap_radius": None if run_peak is None else float(attrs["max_overlap_radius"]),
        "max_overlap_final": final_overlap(state),
        "overlaps_in": "d (max_overlap_radius: of the smaller radius, the measure a run stops at 0.2)",
        "timing": run.timing(),
        "physics": physics_of(prm),
        "packing": prm.get("packing", "random"),
        "packing_file": prm.get("packing_file"),
        "floor": prm.get("floor_kind", "flat"),
        "floor_top_d": top,
        "heights_from": "the floor's top y = floor_top_d (d; the glued floor: its row top)",
        "warnings": warnings,
    }


def format_report(rep: dict) -> str:
    """The report as a short table for people."""
    from granucol.analysis.repose import format_repose
    e = rep["energy"]
    arrest = f"{rep['arrest_time']:.1f}" if rep["arrested"] else f"not arrested (stopped at {rep['end_time']:.1f})"
    rows = [
        ("file", rep["file"]),
        ("disks N", f"{rep['n_particles']}"),
        ("aspect ratio a = H0/R0", f"{rep['aspect_ratio']:.3f}"),
        ("friction mu / restitution eps", f"{rep['friction']:.3g} / {rep['restitution']:.3g}"),
        *_physics_rows(rep),
        ("final height H_f/R0 (centre)", f"{rep['final_height']:.3f}"),
        (f"surface heights H0, H_f /R0 (|x| <= {rep['surface_window_d']:g} d)",
         f"{rep['initial_height_surface']:.3f}, {rep['final_height_surface']:.3f}  (H_f/H0 = {rep['height_ratio_surface']:.3f})"),
        ("final spread R_f/R0", f"{rep['final_spread']:.3f}  (left {rep['final_spread_left']:.3f}, right {rep['final_spread_right']:.3f})"),
        ("runout (R_f - R0)/R0", f"{rep['runout']:.3f}"),
        ("99 % mass edge R_99/R0 (runout)", f"{rep['final_spread_mass99']:.3f}  ({rep['runout_mass99']:.3f})"),
        ("deposit flank slope, left / right (mean), deg", _flanks(rep)),
        *format_repose(rep),
        ("loose disks (not in deposit)", f"{rep['loose_particles']}"),
        ("arrest time t*", arrest),
        ("E_p* / E_k* / E_rot* (final)", f"{e['potential']:.4f} / {e['kinetic']:.2e} / {e['rotational']:.2e}"),
        ("E_diss* = 1 - E_p* - E_k*", f"{e['dissipated']:.4f}"),
        _direct_line(e),
        ("energy balance error (final / max)", f"{e['balance_error']:.2e} / {e['balance_error_max']:.2e}"),
        ("peak E_k* at t*", f"{e['kinetic_peak']:.4f} at {e['kinetic_peak_time']:.1f}"),
        ("largest overlap, run / final (d)", _overlaps(rep)),
    ]
    if rep.get("timing"):
        from granucol.core.timing import summary_line
        rows.append(("wall time (granucol info --timing: every part)", summary_line(rep["timing"])))
    if rep.get("packing_file"):
        rows.insert(1, ("packing", rep["packing_file"]))
    if rep.get("floor", "flat") != "flat":
        rows.insert(2, ("floor (heights from its top)", f"{rep['floor']}, top at y = {rep['floor_top_d']:g} d"))
    w = max(len(k) for k, _ in rows)
    return "\n".join([f"{k:<{w}}  {v}" for k, v in rows] + [f"warning: {t}" for t in rep.get("warnings", [])])


def _physics_rows(rep: dict) -> list:
    """The table's rows of the physics options beyond mu and eps (reports from before
    ``physics`` have none)."""
    p = rep.get("physics")
    if not p:
        return []
    return [("rolling friction mu_r, disks / walls", f"{p['rolling_friction']:.3g} / {p['wall_rolling_friction']:.3g}"),
            ("wall friction, floor kind", f"{p['wall_friction']:.3g}, {p['floor']}"),
            ("contact laws (normal / tangential)", f"{p['normal_law']} / {p['tangential_law']}"),
            ("preparation", p["preparation"])]


def _flanks(rep: dict) -> str:
    f = rep.get("deposit_flank_slope_deg", rep.get("flank_angle_deg"))
    if f is None:
        return "not measured (older report)"
    lo, hi = FLANK_BAND
    return (f"{f['left']:.1f} / {f['right']:.1f} ({f['mean']:.1f}), fitted over {lo:.0%}-{hi:.0%} "
            f"of the heap height {rep['heap_height']:.3f} R0")


def _overlaps(rep: dict) -> str:
    run = "not recorded (older file)" if rep.get("max_overlap") is None else \
        f"{rep['max_overlap']:.3g} ({rep['max_overlap_radius']:.3g} of the smaller radius)"
    return f"{run} / {rep['max_overlap_final']:.3g}"


def run_summary(run) -> str:
    """What a run file (runfile.RunFile) holds, in a few lines: stage and how it ended, N and
    the column, frames and times (t*), physics, and the stored log."""
    prm, attrs = run.parameters, run.attrs
    f = run.f
    ft = run.frame_times()
    n_frames = len(ft)
    step_t = float(np.median(np.diff(ft))) if n_frames > 1 else 0.0
    creator = f["h5md/creator"].attrs
    h5md = ".".join(str(v) for v in f["h5md"].attrs["version"])
    from granucol.io.runfile import _plain
    made = (f"granucol {_plain(creator['version'])}, H5MD {h5md}, by {_plain(f['h5md/author'].attrs['name'])}; "
            f"final state sha256 {run.state_digest()[:16]}")
    if run.stage == "collapse":
        state = run.state()   # what analyze reads: the end from the final state itself
        ended = (f"arrested at t* = {attrs.get('arrest_time', math.nan):.1f}" if attrs.get("arrested")
                 else "not arrested (stopped at run.max_time)")
        end = (f"end t* = {state.time:.1f}, {state.step} steps of "
               f"dt = {prm['dt']:.3g} t*")
    else:
        ended = f"at rest at t* = {attrs.get('settle_time', float('nan')):.1f}"
        end = f"dt = {prm['dt']:.3g} t*"
    stripes = int(np.max(f["particles/all/stripe"][()])) + 1
    h0, r0 = prm.get("initial_height", math.nan), prm["half_width"]
    rows = [
        ("file", f"{run.path} ({made})"),
        ("stage", f"{run.stage}: {ended}; {end}; {attrs.get('wall_seconds', math.nan):.1f} s wall"),
        ("disks", f"N = {prm['n_particles']}, a = H0/R0 = {prm.get('aspect_ratio', math.nan):.3f} "
                  f"(H0 = {h0:.2f} d, R0 = {r0:.2f} d), {stripes} tracer stripes"),
        ("frames", f"{n_frames}, t* = {ft[0]:.1f} .. {ft[-1]:.1f} (every {step_t:.3g})"),
        ("physics", f"{physics_line(prm)}, kL* = {prm['kappa_loading']:.3g}, "
                    f"kU* = {prm['kappa_unloading']:.3g}, seed {prm['seed']}"),
        ("log", f"{len(run.log())} lines (granucol info --log)"),
    ]
    timing = run.timing()
    if timing:
        from granucol.core.timing import summary_line
        rows.append(("time", f"{summary_line(timing)} (granucol info --timing: every part)"))
    if prm.get("floor_kind", "flat") != "flat":
        rows.insert(3, ("floor", f"glued: {prm.get('n_glued')} fixed disks, d_g = {prm.get('glued_diameter'):g} d, "
                                 f"pitch {prm.get('glued_spacing'):g} d; heights from its top y = {floor_top(prm):g} d"))
    if prm.get("packing_file"):
        rows.insert(3, ("packing", f"{prm['packing_file']} ({prm.get('packing_kind')}, sha256 "
                                   f"{str(prm.get('packing_sha256'))[:12]}...); differs in: "
                                   f"{prm.get('packing_keys_differ') or 'nothing'}"))
    if run.stage == "collapse":
        dep = measure_deposit(above_floor(state.pos, floor_top(prm)), state.radius, state.vel,
                              state.omega, state.mass)
        peak = attrs.get("max_overlap")
        rows.insert(3, ("deposit", f"H_f/R0 = {dep.height / r0:.3f}, R_f/R0 = {dep.spread / r0:.3f}, "
                                   f"{dep.n_loose} loose disks; largest overlap "
                                   + ("not recorded" if peak is None else f"{peak:.3g} d") +
                                   f" in the run, {final_overlap(state):.3g} d at the end"))
    w = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{w}}  {v}" for k, v in rows)
