"""Packings read from files: the start of a collapse with ``column.packing = "file"``.

A packing file is either a granucol prepared run file (``granucol prepare``: the settled
state is taken whole, contact history included, so a collapse from it at the config it was
prepared with is the same run as the default one) or a LAMMPS text dump (``ITEM: ATOMS``
with at least the columns id, radius, x, y; vx, vy and omegaz or omega are used when
present, and stripe; other columns, such as mass or type, are ignored): its last frame
(the settled column of an exported prepared file), lengths in d when the mean diameter is
between 0.5 and 2 (the dumps ``granucol export --lammps-dump`` writes) and otherwise taken as
SI metres and divided by the mean diameter (the file itself is parsed by io/lammps_dump.py). A dump's column is centred on x = 0, R0 is half
its width and H0 its height (analysis.column_height); its contacts start with no history.
Its disks are numbered in cell order (row by row of linked cells from the floor, as a
prepared column's placement numbers its disks): a pair belongs to its disk of smaller id, so
ids that follow space keep the step's reads local, where a dump's own ids (random across a
LAMMPS column) cost up to 1.26x at 1e6 disks (docs/performance.md, "What each option costs"). The dump's
ids are kept: Packing.source_ids, the run file's particles/all/source_id, and the disks'
names in the messages below.

With ``[floor] kind = "glued"`` a prepared run file must have been prepared on the same floor
(its row is taken with it); a dump's rows marked ``fixed`` = 1 (the glued disks that
``granucol export --lammps-dump`` writes) are dropped and the config's row is laid under the
column, which must rest on it (no disk deeper in it than the overlap tolerance). A packing
prepared on a glued floor is refused by a flat-floor config, and the other way round.

Every problem is a GranucolError of one line naming the file and what to do; nothing is
written before a packing has been read and checked.
"""
from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from granucol.errors import GranucolError
from granucol.io.lammps_dump import read_dump_columns

OVERLAP_TOLERANCE = 0.1   # of the smaller radius: settled contacts are far shallower (< 0.02)
# collapse keys: what a collapse from a packing may change (recorded when it differs);
# the others made the packing and are not used by a collapse from a file
PACKING_KEYS = ("column.", "prepare.", "pour.", "material.size_spread", "run.seed")


def file_sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass
class Packing:
    """A column to collapse: its state (simulation.State, walls on), the prepare-stage
    parameters the collapse records (half_width, initial_height, aspect_ratio,
    settle_time), and where it came from."""
    state: object
    parameters: dict
    path: Path
    kind: str                # "prepared run file" or "LAMMPS dump"
    sha256: str
    made_with: dict = None   # physics_tables() of the prepared file's config (run files only)
    differ: list = field(default_factory=list)   # collapse keys that differ from made_with
    now: dict = None         # physics_tables() of the collapse's config
    source_ids: np.ndarray = None   # [N] each disk's id in a dump (None: a prepared run file)

    def record(self) -> dict:
        """What the run file keeps (parameters attributes)."""
        return {"packing": "file", "packing_file": str(self.path), "packing_kind": self.kind,
                "packing_sha256": self.sha256,
                "packing_keys_differ": ", ".join(self.differ) if self.made_with is not None
                else "unknown (a dump: no prepare stage recorded)"}

    def disk_name(self, k) -> str:
        """Disk k as the user knows it: its id in a dump ("id 17"), its index in a run file."""
        return f"id {int(self.source_ids[k])}" if self.source_ids is not None else str(int(k))

    def describe(self) -> str:
        """One log line."""
        if self.made_with is None:
            how = "a dump, so what it was made with is unknown"
        elif self.differ:
            how = "collapse keys that differ from its prepare stage: " + ", ".join(
                f"{k} = {_show(self.now[k])} (prepared with {_show(self.made_with.get(k))})" for k in self.differ)
        else:
            how = "prepared with the same collapse keys"
        return (f"packing from {self.path} ({self.kind}, sha256 {self.sha256[:12]}...): "
                f"{self.state.n} disks, R0 = {self.parameters['half_width']:.2f} d, "
                f"a = {self.parameters['aspect_ratio']:.3f}; {how}")


def _show(v):
    return "default" if v is None else repr(v)


def _config_path(cfg, value: str) -> Path:
    """A path a config gives, relative to the config file (normalised: a sweep's member folder
    may not exist yet)."""
    p = Path(value)
    return p if p.is_absolute() else Path(os.path.normpath(cfg.base_dir / p))


def _where(cfg, key: str, value) -> str:
    """The start of a refusal naming the config and the key that gave the file."""
    return f"{cfg.source}: {key} = {value!r}" if cfg.source else f"{key} = {value!r}"


def packing_path(cfg) -> Path:
    return _config_path(cfg, cfg.column.packing_file)


# what a cut column (prepare.cut_from) may set otherwise than the column it is cut from: its
# size, its tracer bands, how it settles again, and the seed (which a cut does not use)
CUT_FREE = ("column.aspect_ratio", "column.n_particles", "column.stripes", "prepare.", "run.seed")


def cut_path(cfg) -> Path:
    return _config_path(cfg, cfg.prepare.cut_from)


def cut_column(cfg, n: int, half_width: float):
    """The start of a preparation with prepare.cut_from: the ``n`` lowest disks (by centre
    height) of the prepared column in that file, in its id order, with their velocities,
    spins, losses and wall history, and the contact history of the pairs both keep; walls on,
    step 0, the lists to be built where the disks are. A disk's settling in the taller column
    depends on its own height (its fall from the placement grid), so the lower part of a
    settled column is, to first order, a shorter one settled; what differs is the weight the
    removed part put on it, which the settling that follows relaxes. Returns (State, the
    file's path, its sha256). Refused (GranucolError, one line): a missing or unfinished file,
    other physics than this config's (config_differences beyond CUT_FREE), a column narrower
    or shorter than needed."""
    from granucol.core.config import config_differences
    from granucol.core.simulation import State
    from granucol.io.runfile import RunFile, kind_of
    path, where = cut_path(cfg), _where(cfg, "prepare.cut_from", cfg.prepare.cut_from)
    if not path.is_file():
        raise GranucolError(f"{where}: {path} not found; prepare that column first ('granucol prepare "
                            f"<its config>')")
    if kind_of(path) != "granucol":
        raise GranucolError(f"{where}: {path} is not a granucol run file (or a damaged one); give a "
                            f"prepared column ('granucol prepare' writes <stem>_prepared.h5)")
    with RunFile(path) as pf:
        if pf.stage != "prepared":
            raise GranucolError(f"{where}: {path} is a '{pf.stage}' run file, not a prepared column "
                                f"('granucol prepare' writes <stem>_prepared.h5)")
        made, src, prm = pf.config(), pf.state(), pf.parameters
    differ = config_differences(made, cfg, "physics", ignore=CUT_FREE)
    if differ:
        shown = ", ".join(differ[:4]) + (", ..." if len(differ) > 4 else "")
        raise GranucolError(f"{where}: {path} was prepared with other settings ({shown}); a cut keeps "
                            f"its contacts, so the column must have been settled with this config's physics")
    if abs(float(prm["half_width"]) - half_width) > 1e-9 * max(half_width, 1.0):
        raise GranucolError(f"{where}: {path} is {2 * float(prm['half_width']):.4g} d wide, this column "
                            f"{2 * half_width:.4g} d")
    if src.n < n:
        raise GranucolError(f"{where}: {path} holds {src.n} disks, fewer than the {n} this column needs; "
                            f"cut from a taller column")
    keep = np.sort(np.argsort(src.pos[:, 1], kind="stable")[:n])   # source ids, in their order
    new_id = np.full(src.n, -1, np.int64)
    new_id[keep] = np.arange(n)
    a, b = np.divmod(np.asarray(src.contact_keys, np.int64), src.n)
    both = (new_id[a] >= 0) & (new_id[b] >= 0)
    keys = new_id[a[both]] * n + new_id[b[both]]      # id order is kept: a < b stays so
    by_key = np.argsort(keys, kind="stable")
    state = State(**{name: np.ascontiguousarray(getattr(src, name)[keep]) for name in
                     ("pos", "vel", "omega", "radius", "mass", "stripe", "force", "torque", "elastic")},
                  contact_keys=keys[by_key],
                  contact_history={c: v[both][by_key] for c, v in src.contact_history.items()},
                  wall_history={c: np.ascontiguousarray(v[keep]) for c, v in src.wall_history.items()},
                  losses={c: np.ascontiguousarray(v[keep]) for c, v in src.losses.items()},
                  side_walls=True, half_width=half_width)
    return state, path, file_sha256(path)


def load_packing(cfg) -> Packing:
    """Read and check the packing of a config with column.packing = 'file'."""
    path, where = packing_path(cfg), _where(cfg, "column.packing_file", cfg.column.packing_file)
    if not path.exists():
        raise GranucolError(f"{where}: {path} not found (make one with 'granucol prepare <config>' "
                            f"or 'granucol export run.h5 --lammps-dump FILE')")
    if path.is_dir():
        raise GranucolError(f"{where}: {path} is a directory, not a packing file")
    with open(path, "rb") as fh:
        head = fh.read(8)
    if head.startswith(b"\x89HDF"):
        pk = _from_run_file(cfg, path)
    else:
        try:
            pk = _from_dump(cfg, path)
        except ValueError as exc:
            hint = "; give a prepared .h5 run file or a LAMMPS text dump" if "not a LAMMPS" in str(exc) else ""
            raise GranucolError(f"{where}: {exc}{hint}") from None
    _check(cfg, pk, where)
    return pk


def _from_run_file(cfg, path: Path) -> Packing:
    from granucol.core.config import config_differences
    from granucol.io.runfile import RunFile
    with RunFile(path) as pf:
        if pf.stage != "prepared":
            raise GranucolError(f"{path}: a '{pf.stage}' run file; a packing is a prepared column "
                                f"('granucol prepare' writes <stem>_prepared.h5)")
        made = pf.config()
        state, prm = pf.state(), pf.parameters
    if made.floor.kind != cfg.floor.kind or (cfg.floor.kind == "glued" and (
            made.floor.diameter, made.floor.spacing) != (cfg.floor.diameter, cfg.floor.spacing)):
        raise GranucolError(f"{path}: prepared on {_floor_words(made.floor)}, but this config's [floor] is "
                            f"{_floor_words(cfg.floor)}; a packing keeps the floor it settled on: set [floor] "
                            f"as it was, or prepare the column on this floor")
    made_with, now = made.physics_tables(), cfg.physics_tables()
    differ = config_differences(made, cfg, "physics", ignore=PACKING_KEYS)
    parameters = {k: prm[k] for k in ("half_width", "initial_height", "aspect_ratio", "settle_time")}
    return Packing(state, parameters, path, "prepared run file", file_sha256(path), made_with, differ, now)


def _from_dump(cfg, path: Path) -> Packing:
    from granucol.analysis import deposit as analysis
    from granucol.core.simulation import State
    c = read_dump_columns(path, last=True)
    if "fixed" in c:   # a glued floor's disks (granucol export): the config lays its own row
        keep = c["fixed"] == 0
        if not keep.all() and cfg.floor.kind != "glued":
            raise ValueError(f"{int((~keep).sum())} rows are marked fixed: the column settled on a glued "
                             f"floor, but this config's [floor] is the flat floor; set [floor] kind = "
                             f"\"glued\" as it was prepared, or prepare the column on the flat floor")
        c = {k: v[keep] for k, v in c.items()}
        if not keep.any():
            raise ValueError("every row is marked fixed (a glued floor); no column to collapse")
    radius = c["radius"].astype(float)
    if not (np.isfinite(radius).all() and (radius > 0).all()):
        raise ValueError("radius column: every radius must be finite and > 0")
    d = 2.0 * radius.mean()
    scale = 1.0 if 0.5 <= d <= 2.0 else 1.0 / d   # in d already (granucol's dumps), else SI
    radius = radius * scale
    pos = np.column_stack([c["x"], c["y"]]).astype(float) * scale
    if not np.isfinite(pos).all():
        raise ValueError("x, y: not every position is finite")
    pos[:, 0] -= 0.5 * ((pos[:, 0] + radius).max() + (pos[:, 0] - radius).min())
    from granucol.kernels.cells import spatial_order
    order = spatial_order(pos, radius, cfg.run.neighbor_skin)
    pos, radius = pos[order], radius[order]
    c = {k: v[order] for k, v in c.items()}
    r0 = float(((pos[:, 0] + radius).max() - (pos[:, 0] - radius).min()) / 2.0)
    above = analysis.above_floor(pos, cfg.floor.top)
    h0 = analysis.column_height(above, radius, r0)
    if "stripe" in c:
        stripe = c["stripe"].astype(np.int32)
    else:
        stripe = analysis.stripes(above, h0, cfg.column.stripes)
    state = State.at_rest(pos, radius, stripe=stripe, half_width=r0, side_walls=True)
    if cfg.floor.kind == "glued":
        from granucol.core.floor import row_for
        state.glued_pos, state.glued_radius = row_for(cfg, r0, h0 / r0)
        state.floor_top = cfg.floor.top
    for name, key in (("vx", 0), ("vy", 1)):
        if name in c:
            state.vel[:, key] = c[name] * scale
    om = c.get("omegaz", c.get("omega"))
    if om is not None:
        state.omega[:] = om
    if not (np.isfinite(state.vel).all() and np.isfinite(state.omega).all()):
        raise ValueError("velocities: not every value is finite")
    parameters = {"half_width": r0, "initial_height": h0, "aspect_ratio": h0 / r0, "settle_time": math.nan}
    return Packing(state, parameters, path, "LAMMPS dump", file_sha256(path),
                   source_ids=c["id"].astype(np.int64))


def _floor_words(fl) -> str:
    if fl.kind != "glued":
        return "the flat floor"
    return f"a glued floor (d_g = {fl.diameter:g} d, pitch {fl.spacing:g} d)"


def _check_row(pk: Packing, where: str):
    """A column on a glued floor must rest on its row: no disk deeper in a glued disk than
    OVERLAP_TOLERANCE of the smaller radius."""
    from granucol.kernels.cells import neighbor_list
    st = pk.state
    n = st.n
    pos = np.ascontiguousarray(np.concatenate([st.pos, st.glued_pos]))
    r = np.concatenate([st.radius, st.glued_radius])
    _, _, _, pi, pj = neighbor_list(pos, r, 0.0)
    mixed = (pi < n) & (pj >= n)          # i < j: the mobile disk is i
    pi, pj = pi[mixed], pj[mixed]
    worst, who = 0.0, (-1, -1)
    if pi.size:
        frac = (r[pi] + r[pj] - np.hypot(*(pos[pi] - pos[pj]).T)) / np.minimum(r[pi], r[pj])
        k = int(np.argmax(frac))
        worst, who = float(frac[k]), (pk.disk_name(pi[k]), int(pj[k]) - n)
    if worst > OVERLAP_TOLERANCE:
        raise GranucolError(f"{where}: disk {who[0]} overlaps glued floor disk {who[1]} by {worst:.3g} of the "
                            f"smaller radius, more than {OVERLAP_TOLERANCE:g}: the column does not rest on this "
                            f"[floor]'s row (a packing for a glued floor must be settled on it: prepare it so)")


def _check(cfg, pk: Packing, where: str):
    """Refuse packings a collapse cannot start from: too few disks, disks below the floor or
    overlapping, disks smaller than the time step was chosen for."""
    from granucol.kernels.cells import neighbor_list
    st = pk.state
    pos, r = st.pos, st.radius
    if st.n < 2:
        raise GranucolError(f"{where}: {st.n} disk(s); a column needs at least 2")
    if st.n_glued:
        _check_row(pk, where)
    low = pos[:, 1] - r
    k = int(np.argmin(low))
    if low[k] < -OVERLAP_TOLERANCE * r[k]:
        raise GranucolError(f"{where}: disk {pk.disk_name(k)} reaches {-low[k]:.3g} d below the floor y = 0 (more than "
                            f"{OVERLAP_TOLERANCE:g} of its radius); the floor is y = 0 and disks must stand on it")
    _, _, _, pi, pj = neighbor_list(np.ascontiguousarray(pos), np.ascontiguousarray(r), 0.0)
    if pi.size:
        depth = r[pi] + r[pj] - np.hypot(*(pos[pi] - pos[pj]).T)
        frac = depth / np.minimum(r[pi], r[pj])
        k = int(np.argmax(frac))
        if frac[k] > OVERLAP_TOLERANCE:
            raise GranucolError(f"{where}: disks {pk.disk_name(pi[k])} and {pk.disk_name(pj[k])} overlap by {frac[k]:.3g} of the "
                                f"smaller radius, more than {OVERLAP_TOLERANCE:g} (a settled column's contacts are "
                                f"far shallower); give a settled packing")
    dmin = 2.0 * float(r.min())
    smallest = 1.0 - cfg.material.size_spread
    if dmin < smallest * (1 - 1e-9):
        raise GranucolError(f"{where}: its smallest disk is {dmin:.4g} d across, below the {smallest:.4g} d "
                            f"that material.size_spread = {cfg.material.size_spread:g} sets the time step for; "
                            f"set material.size_spread >= {1 - dmin + 1e-6:.4g}")
