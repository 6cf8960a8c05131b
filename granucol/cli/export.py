"""granucol export: XDMF, VTK and LAMMPS-dump files of a run."""
from __future__ import annotations

from granucol.cli.common import add_run_file, command_parser
from granucol.errors import GranucolError


EXPORT_EXAMPLES = """examples:
  granucol export configs/quick.h5 --xdmf                 configs/quick.xdmf: open it in ParaView
  granucol export configs/quick.h5 --vtk vtk/             vtk/quick_00000.vtp ... and vtk/quick.pvd
  granucol export configs/quick.h5 --lammps-dump quick.dump   for OVITO, LIGGGHTS/LAMMPS tools
Units: lengths in d (mean disk diameter), time in t*, velocity in sqrt(g d); z = 0.
"""


def _export(args):
    from granucol.io import export, lammps_dump
    from granucol.io.runfile import RunFile
    if not (args.xdmf or args.vtk or args.lammps_dump):
        raise GranucolError("export: give at least one of --xdmf, --vtk DIR, --lammps-dump FILE")
    with RunFile(args.run) as run:
        written = []
        try:
            if args.xdmf:
                path = None if args.xdmf is True else args.xdmf
                written.append(("xdmf", export.write_xdmf(run, path, every=args.every)))
            if args.vtk:
                written.append(("vtk", export.write_vtk(run, args.vtk, every=args.every)))
            if args.lammps_dump:
                written.append(("lammps dump", lammps_dump.write_lammps_dump(run, args.lammps_dump,
                                                                             every=args.every)))
        except OSError as exc:
            raise GranucolError(f"export: cannot write ({exc})") from None
        n = len(export.frame_indices(run, args.every))
    for kind, path in written:
        print(f"{kind}: {path} ({n} frames)")
    return 0


# declared as every command's parser is (cli/__init__.py); the words are this command's
def register(sub):
    p = command_parser(sub, "export", "write files for ParaView, OVITO, LAMMPS tools",
                       "Export the trajectory of a run: an XDMF sidecar that lets "
                       "ParaView read the HDF5 file itself, XML VTK point files per "
                       "frame with a .pvd time series, or a LAMMPS text dump.",
                       EXPORT_EXAMPLES)
    add_run_file(p)
    p.add_argument("--xdmf", nargs="?", const=True, metavar="FILE",
                   help="write an XDMF sidecar (default: the run file with suffix .xdmf)")
    p.add_argument("--vtk", metavar="DIR", help="write <stem>_NNNNN.vtp per frame and <stem>.pvd into DIR")
    p.add_argument("--lammps-dump", metavar="FILE", help="write a LAMMPS text dump")
    p.add_argument("--every", type=int, default=1, metavar="K",
                   help="export every K-th stored frame (the last always)")
    p.set_defaults(func=_export)
