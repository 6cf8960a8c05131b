"""Exports of a run file for other tools: an XDMF sidecar (ParaView reads the HDF5 through it),
XML VTK point files per frame with a .pvd time series (ParaView, VisIt), and the analysis
report, the deposit's profile and its disks as CSV. The LAMMPS text dump (OVITO,
LIGGGHTS/LAMMPS post-processing) is written by io/lammps_dump.py, beside its reader, with the
frame helpers of this module (frame_indices, prepare_out, with_floor).

Units throughout: lengths in d (mean disk diameter), time in t* = t sqrt(g/d), velocity in
sqrt(g d), angular velocity in sqrt(g/d). The runs are 2D (positions [frames, N, 2]); the 3D
points that these formats want get z = 0 (the disk centres lie in the plane z = 0).

A glued floor's fixed disks (RunFile.glued) are exported with the column's, after them, at
rest, marked: a point attribute / column ``fixed`` (1 for a glued disk, 0 otherwise; written
only when the run has a glued floor), stripe -1, and in the LAMMPS dump a type of their own
(one above the stripes' types); XDMF gets them as a grid of their own ("glued_floor").
"""
from __future__ import annotations

import base64
import csv
import io
import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from granucol.errors import GranucolError

UNITS = ("lengths in d (mean disk diameter), time in t* = t sqrt(g/d), velocity in sqrt(g d), "
         "angular velocity in sqrt(g/d)")


def frame_indices(run, every: int = 1) -> list[int]:
    """Indices of the frames exported with a stride of ``every`` (the last frame always)."""
    if every < 1:
        raise GranucolError(f"--every {every}: must be >= 1")
    n = len(run.frame_times())
    idx = list(range(0, n, every))
    if idx[-1] != n - 1:
        idx.append(n - 1)
    return idx


def prepare_out(path: Path, overwrite: bool):
    path = Path(path)
    if path.exists() and not overwrite:
        raise GranucolError(f"{path}: exists already; pass --overwrite to replace it")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise GranucolError(f"{path}: cannot write here ({exc.strerror})") from None
    return path


def with_floor(run, fr: dict) -> dict:
    """A frame (RunFile.frame) with the glued floor's disks appended at rest (stripe -1) and
    ``fixed`` [N + G] (0/1); the frame itself, with ``fixed`` None, on a flat floor."""
    gpos, grad = run.glued()
    if not grad.size:
        return dict(fr, fixed=None)
    g = grad.size
    out = dict(fr)
    out["pos"] = np.concatenate([fr["pos"], gpos])
    out["vel"] = np.concatenate([fr["vel"], np.zeros((g, 2))])
    out["omega"] = np.concatenate([fr["omega"], np.zeros(g)])
    out["radius"] = np.concatenate([fr["radius"], grad])
    out["stripe"] = np.concatenate([fr["stripe"], np.full(g, -1, fr["stripe"].dtype)])
    out["fixed"] = np.concatenate([np.zeros(len(fr["radius"]), np.int32), np.ones(g, np.int32)])
    return out


# -- XDMF ---------------------------------------------------------------------------------------
def _h5_item(h5ref: str, dims, number_type="Float", precision=8) -> str:
    d = " ".join(str(int(v)) for v in dims)
    return (f'<DataItem Dimensions="{d}" NumberType="{number_type}" Precision="{precision}" '
            f'Format="HDF">{h5ref}</DataItem>')


def _hyperslab(h5ref: str, full, start, count, dims, number_type="Float") -> str:
    """A HyperSlab DataItem: start/stride/count of the HDF5 dataset of shape ``full``."""
    rank = len(full)
    sel = " ".join(str(v) for v in start) + "  " + " ".join(["1"] * rank) + "  " + \
        " ".join(str(v) for v in count)
    d = " ".join(str(v) for v in dims)
    return (f'<DataItem ItemType="HyperSlab" Dimensions="{d}" Type="HyperSlab">'
            f'<DataItem Dimensions="3 {rank}" Format="XML">{sel}</DataItem>'
            f'{_h5_item(h5ref, full, number_type)}</DataItem>')


def write_xdmf(run, path=None, every: int = 1, overwrite: bool = True) -> Path:
    """XDMF 2 sidecar describing the run file as a temporal collection of point sets.

    Each frame: Polyvertex topology (connectivity = particles/all/id), XY geometry (z = 0)
    from a hyperslab of particles/all/position/value [F, N, 2], and node attributes radius,
    stripe, id, omega, vx, vy and velocity (a vector JOIN(vx, vy, 0)). The HDF5 file is
    referenced by its path relative to the sidecar, so keep the two together. ParaView: open
    it with the 'XDMF Reader' (the Xdmf3 readers of ParaView 5.11 crash on the hyperslabs).
    Returns the path written (default: the run file with suffix .xdmf).
    """
    path = Path(path) if path else Path(run.path).with_suffix(".xdmf")
    path = prepare_out(path, overwrite)
    h5 = os.path.relpath(Path(run.path).resolve(), path.resolve().parent)
    h5 = h5.replace(os.sep, "/")
    part = run.f["particles/all"]
    nf, n = part["position/value"].shape[:2]
    times = run.frame_times()
    zeros = " ".join(["0"] * n)
    pos_ref, vel_ref = f"{h5}:/particles/all/position/value", f"{h5}:/particles/all/velocity/value"
    om_ref = f"{h5}:/particles/all/angular_velocity/value"
    out = io.StringIO()
    w = out.write
    w('<?xml version="1.0" ?>\n<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n')
    w('<Xdmf Version="2.0" xmlns:xi="http://www.w3.org/2001/XInclude">\n <Domain>\n')
    w(f'  <Information Name="units" Value={quoteattr(UNITS)}/>\n')
    w(f'  <Information Name="source" Value={quoteattr(f"granucol {run.stage} run {Path(run.path).name}")}/>\n')
    w('  <Grid Name="disks" GridType="Collection" CollectionType="Temporal">\n')
    for i in frame_indices(run, every):
        w(f'   <Grid Name="frame_{i}" GridType="Uniform">\n')
        w(f'    <Time Value="{float(times[i])!r}"/>\n')
        w(f'    <Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1">'
          f'{_h5_item(f"{h5}:/particles/all/id", [n], "Int")}</Topology>\n')
        w(f'    <Geometry GeometryType="XY">'
          f'{_hyperslab(pos_ref, [nf, n, 2], [i, 0, 0], [1, n, 2], [n, 2])}</Geometry>\n')
        for name, ref, ntype, prec in (("radius", "radius", "Float", 8), ("stripe", "stripe", "Int", 4),
                                       ("id", "id", "Int", 8)):
            w(f'    <Attribute Name="{name}" AttributeType="Scalar" Center="Node">'
              f'{_h5_item(f"{h5}:/particles/all/{ref}", [n], ntype, prec)}</Attribute>\n')
        w(f'    <Attribute Name="omega" AttributeType="Scalar" Center="Node">'
          f'{_hyperslab(om_ref, [nf, n], [i, 0], [1, n], [n])}</Attribute>\n')
        comps = [_hyperslab(vel_ref, [nf, n, 2], [i, 0, k], [1, n, 1], [n]) for k in (0, 1)]
        for name, item in zip(("vx", "vy"), comps):
            w(f'    <Attribute Name="{name}" AttributeType="Scalar" Center="Node">{item}</Attribute>\n')
        w(f'    <Attribute Name="velocity" AttributeType="Vector" Center="Node">'
          f'<DataItem ItemType="Function" Function="JOIN($0, $1, $2)" Dimensions="{n} 3">'
          f'{comps[0]}{comps[1]}<DataItem Dimensions="{n}" NumberType="Float" Precision="8" '
          f'Format="XML">{zeros}</DataItem></DataItem></Attribute>\n')
        w('   </Grid>\n')
    w('  </Grid>\n')
    gpos, grad = run.glued()
    if grad.size:   # the glued floor: fixed disks, one grid for all times
        g, st = grad.size, f"{h5}:/granucol/state"
        w('  <Grid Name="glued_floor" GridType="Uniform">\n')
        w(f'   <Topology TopologyType="Polyvertex" NumberOfElements="{g}" NodesPerElement="1">'
          f'<DataItem Dimensions="{g}" NumberType="Int" Format="XML">{" ".join(map(str, range(g)))}'
          f'</DataItem></Topology>\n')
        w(f'   <Geometry GeometryType="XY">{_h5_item(st + "/glued_pos", [g, 2])}</Geometry>\n')
        w(f'   <Attribute Name="radius" AttributeType="Scalar" Center="Node">'
          f'{_h5_item(st + "/glued_radius", [g])}</Attribute>\n')
        w('  </Grid>\n')
    w(' </Domain>\n</Xdmf>\n')
    path.write_text(out.getvalue())
    return path


# -- VTK ----------------------------------------------------------------------------------------
_VTK_TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.int32): "Int32",
              np.dtype(np.int64): "Int64"}


def _vtk_array(name: str, data: np.ndarray, components: int = 1) -> str:
    """A base64 'binary' DataArray (UInt32 byte count, then the little-endian values)."""
    data = np.ascontiguousarray(data)
    raw = data.astype(data.dtype.newbyteorder("<"), copy=False).tobytes()
    blob = base64.b64encode(np.uint32(len(raw)).astype("<u4").tobytes() + raw).decode("ascii")
    return (f'<DataArray type="{_VTK_TYPES[data.dtype]}" Name="{name}" '
            f'NumberOfComponents="{components}" format="binary">{blob}</DataArray>')


def _pad_z(xy: np.ndarray) -> np.ndarray:
    return np.column_stack([xy, np.zeros(len(xy))])


def write_vtk(run, directory, every: int = 1, overwrite: bool = True) -> Path:
    """One XML PolyData file (.vtp) per exported frame and a ParaView collection (.pvd) that
    lists them with their times t*. Points (x, y, 0) in d, one vertex cell per disk; point
    data radius, velocity (vx, vy, 0), speed, omega, stripe, id. Returns the .pvd path."""
    directory = Path(directory)
    stem = Path(run.path).stem
    pvd = prepare_out(directory / f"{stem}.pvd", overwrite)
    entries = []
    for i in frame_indices(run, every):
        fr = with_floor(run, run.frame(i))
        n = len(fr["radius"])
        vel = fr["vel"]
        name = f"{stem}_{i:05d}.vtp"
        point_data = "".join([
            _vtk_array("radius", fr["radius"].astype(np.float64)),
            _vtk_array("velocity", _pad_z(vel), 3),
            _vtk_array("speed", np.hypot(vel[:, 0], vel[:, 1])),
            _vtk_array("omega", fr["omega"].astype(np.float64)),
            _vtk_array("stripe", fr["stripe"].astype(np.int32)),
            _vtk_array("id", np.arange(n, dtype=np.int64)),
        ] + ([] if fr["fixed"] is None else [_vtk_array("fixed", fr["fixed"])]))
        text = (
            '<?xml version="1.0"?>\n'
            '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32">\n'
            f'<!-- granucol {run.stage} frame {i}; {UNITS} -->\n'
            '<PolyData>\n'
            f'<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" '
            f'format="ascii">{fr["time"]!r}</DataArray></FieldData>\n'
            f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
            f'NumberOfStrips="0" NumberOfPolys="0">\n'
            f'<PointData Scalars="radius" Vectors="velocity">{point_data}</PointData>\n'
            f'<Points>{_vtk_array("Points", _pad_z(fr["pos"]).astype(np.float64), 3)}</Points>\n'
            f'<Verts>{_vtk_array("connectivity", np.arange(n, dtype=np.int64))}'
            f'{_vtk_array("offsets", np.arange(1, n + 1, dtype=np.int64))}</Verts>\n'
            '</Piece>\n</PolyData>\n</VTKFile>\n')
        (directory / name).write_text(text)
        entries.append(f'  <DataSet timestep="{fr["time"]!r}" part="0" file="{name}"/>\n')
    pvd.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0" '
                   'byte_order="LittleEndian">\n <Collection>\n' + "".join(entries) +
                   ' </Collection>\n</VTKFile>\n')
    return pvd


# -- CSV of the analysis report -----------------------------------------------------------------
def flatten_report(rep: dict) -> dict:
    """The report with nested tables flattened ('energy' -> 'energy_potential', ...)."""
    flat = {}
    for k, v in rep.items():
        if isinstance(v, dict):
            for k2, v2 in v.items():
                flat[f"{k}_{k2}"] = v2
        elif isinstance(v, list):   # warnings, figures: one cell
            flat[k] = "; ".join(map(str, v))
        else:
            flat[k] = v
    return flat


def write_report_csv(rep: dict, path) -> Path:
    """The report as a CSV file (a header row and one row; '-' for stdout)."""
    row = {k: ("" if v is None else v) for k, v in flatten_report(rep).items()}
    return write_table(path, list(row), [list(row.values())])


def write_table(path, header, rows) -> Path:
    """A CSV file of a header and rows ('-' for stdout)."""
    import sys
    if str(path) == "-":
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
        return Path("-")
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(rows)
    except OSError as exc:
        raise GranucolError(f"{path}: cannot write the CSV file ({exc.strerror})") from None
    return path


# -- the deposit: profile h(x) and mask ---------------------------------------------------------
def write_profile_csv(dep: dict, path) -> Path:
    """The deposit's surface h(x) (analysis.final_deposit) as CSV: x and h in d and in R0."""
    r0 = dep["half_width"]
    rows = [(repr(float(x)), repr(float(h)), repr(float(x / r0)), repr(float(h / r0)))
            for x, h in zip(dep["x"], dep["h"])]
    return write_table(path, ["x_d", "h_d", "x_R0", "h_R0"], rows)


def write_deposit_csv(dep: dict, path) -> Path:
    """Every disk of the final state with whether it belongs to the deposit, as CSV; with a
    glued floor its disks follow (never in the deposit) and a column ``fixed`` marks them."""
    rows = [(i, repr(float(p[0])), repr(float(p[1])), repr(float(r)), int(m))
            for i, (p, r, m) in enumerate(zip(dep["pos"], dep["radius"], dep["mask"]))]
    header = ["id", "x_d", "y_d", "radius_d", "in_deposit"]
    gpos, grad = dep.get("glued_pos"), dep.get("glued_radius")
    if grad is not None and grad.size:
        n = len(rows)
        rows = [row + (0,) for row in rows] + [
            (n + k, repr(float(p[0])), repr(float(p[1])), repr(float(r)), 0, 1)
            for k, (p, r) in enumerate(zip(gpos, grad))]
        header.append("fixed")
    return write_table(path, header, rows)
