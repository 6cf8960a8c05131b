"""Command line: granucol prepare | collapse | analyze | verify.

Results go to stdout, progress and messages to stderr. Exit status: 0 ok, 1 the run failed,
2 bad input (config, file, arguments). Heavy imports happen inside the handlers so that
--help is instant.
"""
from __future__ import annotations

import argparse
import json
import sys

from . import __version__
from .errors import GranucolError, SimulationError

EXAMPLES = """examples:
  granucol prepare configs/quick.toml      settle the column (writes quick_prepared.h5)
  granucol collapse configs/quick.toml     remove the walls, run to arrest (writes quick.h5)
  granucol analyze configs/quick.h5        height, spread and energies
  granucol analyze configs/quick.h5 --json --plot figures/
  granucol verify --plot docs/figures      verification cases against analytic results
"""


def _prepare(args):
    from .config import load_config
    from .stages import prepare
    cfg = load_config(args.config)
    prepare(cfg, overwrite=args.overwrite, quiet=args.quiet, resume=args.resume)
    return 0


def _collapse(args):
    from .config import load_config
    from .stages import collapse
    cfg = load_config(args.config)
    collapse(cfg, overwrite=args.overwrite, quiet=args.quiet, resume=args.resume)
    return 0


def _analyze(args):
    from .analysis import format_report, report
    from .runfile import RunFile
    with RunFile(args.run) as run:
        rep = report(run)
        if args.plot:
            from .plotting import write_figures
            rep["figures"] = [str(p) for p in write_figures(run, args.plot)]
    if args.json:
        print(json.dumps(rep, indent=2))
    else:
        print(format_report(rep))
        for p in rep.get("figures", []):
            print(f"figure: {p}")
    return 0


def _verify(args):
    from . import verify
    try:
        checks, data = verify.run_all(args.case or None)
    except ValueError as exc:
        raise GranucolError(str(exc)) from None
    passed = all(c.passed for c in checks)
    figures = []
    if args.plot:
        from .plotting import write_verification_figures
        figures = [str(p) for p in write_verification_figures(data, args.plot)]
    if args.json:
        print(json.dumps({"cases": [c.as_dict() for c in checks], "passed": passed,
                          "figures": figures}, indent=2))
    else:
        print(verify.format_table(checks))
        for p in figures:
            print(f"figure: {p}")
    return 0 if passed else 1


def _int_list(text: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}")
    if not values or min(values) < 1:
        raise argparse.ArgumentTypeError(f"expected positive integers, got {text!r}")
    return values


def _bench(args):
    import os
    from . import bench
    if args.scene and not os.path.exists(args.scene):
        raise GranucolError(f"{args.scene}: scene file not found")
    sizes = args.n or ([1000, 5000, 20000] + ([100000] if args.large else []))
    threads = args.threads or [1, 2]
    try:
        doc = bench.run_bench(sizes, threads, args.steps, args.repeats, args.scene,
                              with_compile=not args.no_compile, quiet=args.quiet or args.json)
    except ValueError as exc:
        raise GranucolError(str(exc)) from None
    print(json.dumps(doc, indent=2) if args.json else bench.format_bench(doc))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="granucol", description="DEM simulation of the collapse of a 2D granular column.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"granucol {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("prepare", help="settle a column between walls",
                       description="Place disks at random between two walls and let them settle "
                                   "under gravity until at rest. Writes <output stem>_prepared.h5.")
    p.add_argument("config", help="TOML config file")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--overwrite", action="store_true",
                   help="replace an existing prepared file (and drop an unfinished run's checkpoint)")
    g.add_argument("--resume", action="store_true",
                   help="continue from the last checkpoint (<output>.checkpoint); start when there is none")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_prepare)

    p = sub.add_parser("collapse", help="remove the walls and run until the deposit is at rest",
                       description="Start from the prepared column (preparing it first when it "
                                   "is missing), remove the walls, run to arrest or run.max_time.")
    p.add_argument("config", help="TOML config file")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--overwrite", action="store_true",
                   help="replace an existing run file (and drop an unfinished run's checkpoint)")
    g.add_argument("--resume", action="store_true",
                   help="continue from the last checkpoint (<output>.checkpoint); start when there is none")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_collapse)

    p = sub.add_parser("analyze", help="height, spread and energy budget of a run",
                       description="Report the final deposit and energies of a collapse run.")
    p.add_argument("run", help="run file written by 'granucol collapse'")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--plot", metavar="DIR", help="write Figures 1 and 2 as PNG into DIR")
    p.set_defaults(func=_analyze)

    p = sub.add_parser("verify", help="run the verification cases against analytic results",
                       description="Impacts, rolling, an elastic gas and resting stacks through "
                                   "the same kernels and driver as a collapse, each compared "
                                   "with its analytic result. Exit 0 when all pass, 1 otherwise.")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--plot", metavar="DIR", help="write the figures of cases 2, 4 and 7 into DIR")
    p.add_argument("--case", action="append", metavar="NAME",
                   help="run only this case (repeatable): elastic, restitution, repeated, unequal, "
                        "oblique, spin, rolling, gas, resting")
    p.set_defaults(func=_verify)

    p = sub.add_parser("bench", help="throughput of the collapse kernels",
                       description="Particle-steps per second of the collapse kernels on a "
                                   "settled column (a ~ 3, kL* = 7e5, dt = t_c/50, walls "
                                   "removed), after a warm-up that excludes compilation; kernel "
                                   "shares, rebuilds, memory and start-up time.",
                       epilog="example: granucol bench --n 5000 --threads 1,2 --json",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=_int_list, metavar="N[,N...]",
                   help="column sizes (default 1000,5000,20000)")
    p.add_argument("--large", action="store_true", help="also N = 100000")
    p.add_argument("--threads", type=_int_list, metavar="T[,T...]", help="thread counts (default 1,2)")
    p.add_argument("--steps", type=int, default=2000, help="steps per timed run (default 2000)")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per point; the median is reported")
    p.add_argument("--scene", metavar="DUMP",
                   help="settled state from a LAMMPS text dump (id radius mass x y, SI), tiled to N")
    p.add_argument("--no-compile", action="store_true", help="skip the start-up/compile timing")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_bench)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (GranucolError, SimulationError) as exc:
        print(f"granucol: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except OSError as exc:   # e.g. a full disk while numba writes its cache
        where = f" ({exc.filename})" if exc.filename else ""
        print(f"granucol: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("granucol: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
