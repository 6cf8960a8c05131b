"""LAMMPS text dumps, read and written: ``granucol export --lammps-dump`` writes them (for
OVITO and LIGGGHTS/LAMMPS post-processing), a collapse from ``column.packing = "file"``
(pipeline/packing.py) and ``granucol bench --scene`` (checks/bench.py) read them.

A dump is a sequence of snapshots, each ``ITEM: TIMESTEP``, ``ITEM: NUMBER OF ATOMS``,
``ITEM: BOX BOUNDS`` and ``ITEM: ATOMS`` with the names of its columns, then one row per atom.
The reader takes the first (or the last) snapshot as {column name: values}, sorted by id; what
the columns mean to a packing or a bench scene is said where they are used. The writer's
columns and box are in write_lammps_dump.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from granucol.io.export import frame_indices, prepare_out, with_floor

DUMP_NEEDS = ("id", "radius", "x", "y")


# -- reading ------------------------------------------------------------------------------------
def read_dump_columns(path, last: bool = False) -> dict:
    """{column name: values [N]} of the first (``last``: the last) frame of a LAMMPS text
    dump, sorted by id; ValueError (one line naming the file) when it is not one or lacks
    DUMP_NEEDS."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a LAMMPS text dump (binary data)") from None
    try:
        counts = [k for k, line in enumerate(lines) if line.strip() == "ITEM: NUMBER OF ATOMS"]
        head = counts[-1 if last else 0]
        n = int(lines[head + 1])
        at = next(k for k in range(head, len(lines)) if lines[k].startswith("ITEM: ATOMS"))
    except (StopIteration, ValueError, IndexError):
        raise ValueError(f"{path}: not a LAMMPS text dump (no 'ITEM: NUMBER OF ATOMS' / 'ITEM: ATOMS')") from None
    cols = lines[at].split()[2:]
    missing = [c for c in DUMP_NEEDS if c not in cols]
    if missing:
        raise ValueError(f"{path}: the ATOMS line needs columns {' '.join(DUMP_NEEDS)}; "
                         f"{', '.join(missing)} missing (it has {' '.join(cols)})")
    rows = lines[at + 1: at + 1 + n]
    if len(rows) < n or n < 1:
        raise ValueError(f"{path}: the dump says {n} atoms but holds {len(rows)} lines after ITEM: ATOMS")
    try:
        data = np.loadtxt(rows, ndmin=2)
    except ValueError as exc:
        raise ValueError(f"{path}: unreadable ATOMS rows ({str(exc).splitlines()[0][:120]})") from None
    if data.shape[1] != len(cols):
        raise ValueError(f"{path}: ATOMS rows have {data.shape[1]} values, the header names {len(cols)} columns")
    data = data[np.argsort(data[:, cols.index("id")], kind="stable")]
    return {c: data[:, k] for k, c in enumerate(cols)}


def read_lammps_dump(path) -> tuple[np.ndarray, np.ndarray]:
    """Positions [N, 2] and radii [N] from the first frame of a LAMMPS text dump with columns
    id radius (mass) x y (SI), in units of the mean diameter; sorted by id (granucol bench)."""
    c = read_dump_columns(path)
    radius = c["radius"]
    d = 2.0 * radius.mean()
    pos = np.column_stack([c["x"], c["y"]]) / d
    return pos, radius / d


# -- writing ------------------------------------------------------------------------------------
DUMP_COLUMNS = ("id", "type", "radius", "x", "y", "z", "vx", "vy", "vz", "omegaz", "stripe")


def write_lammps_dump(run, path, every: int = 1, overwrite: bool = True) -> Path:
    """A LAMMPS text dump, one snapshot per exported frame.

    TIMESTEP is the integer step (t* = step * dt, dt in the run's parameters); the box is
    fixed over all snapshots (x from the leftmost to the rightmost disk edge, y from the
    floor to the highest top, z in [-0.5, 0.5]), boundaries 'ff ff pp'. Columns: id
    (index + 1), type (stripe + 1, so OVITO colours stripes by type), radius, x, y, z = 0,
    vx, vy, vz = 0, omegaz (the 2D angular velocity), stripe. With a glued floor its disks
    follow the column's (ids N+1 ..), type max(stripe) + 2, stripe -1, and a last column
    ``fixed`` (1 for them, 0 for the column) marks them.
    """
    path = prepare_out(path, overwrite)
    part = run.f["particles/all"]
    steps = part["position/step"][()]
    idx = frame_indices(run, every)
    radius = part["radius"][()]
    stripe = part["stripe"][()].astype(np.int64)
    gpos, grad = run.glued()
    columns, fixed = DUMP_COLUMNS, None
    if grad.size:
        columns = DUMP_COLUMNS + ("fixed",)
        fixed = np.concatenate([np.zeros(len(radius), np.int64), np.ones(grad.size, np.int64)])
        types = np.concatenate([stripe + 1, np.full(grad.size, int(stripe.max()) + 2)])
        stripe = np.concatenate([stripe, np.full(grad.size, -1)])
        radius = np.concatenate([radius, grad])
    else:
        types = stripe + 1
    n = len(radius)
    pos_all = part["position/value"][idx]
    if grad.size:
        pos_all = np.concatenate([pos_all, np.broadcast_to(gpos, (len(idx),) + gpos.shape)], axis=1)
    pad = 1e-6   # d: the columns are rounded to 10 digits; keep every disk inside the box
    xlo = float(np.min(pos_all[:, :, 0] - radius)) - pad
    xhi = float(np.max(pos_all[:, :, 0] + radius)) + pad
    yhi = float(np.max(pos_all[:, :, 1] + radius)) + pad
    ids = np.arange(1, n + 1)
    fmt = ["%d", "%d", "%.10g", "%.10g", "%.10g", "%d", "%.10g", "%.10g", "%d", "%.10g", "%d"]
    if fixed is not None:
        fmt.append("%d")
    with open(path, "w") as f:
        for i in idx:
            fr = with_floor(run, run.frame(i))
            f.write(f"ITEM: TIMESTEP\n{int(steps[i])}\nITEM: NUMBER OF ATOMS\n{n}\n"
                    f"ITEM: BOX BOUNDS ff ff pp\n{xlo!r} {xhi!r}\n0 {yhi!r}\n-0.5 0.5\n"
                    f"ITEM: ATOMS {' '.join(columns)}\n")
            data = [ids, types, radius, fr["pos"][:, 0], fr["pos"][:, 1],
                    np.zeros(n), fr["vel"][:, 0], fr["vel"][:, 1], np.zeros(n),
                    fr["omega"], stripe] + ([] if fixed is None else [fixed])
            np.savetxt(f, np.column_stack(data).astype(object), fmt=fmt)
    return path
