"""Command line: granucol prepare | collapse | analyze | verify | bench | sweep | info |
compare | plot | movie | export.

Results go to stdout, progress and messages to stderr. Exit status: 0 ok, 1 the run failed,
2 bad input (config, file, arguments), 75 another process is writing the same output (see
io/lock.py). One module per command (stages: prepare and collapse; analyze; checks: verify
and bench; sweep; info; compare; plot; movie; export), each with its handlers and a ``register(sub)``
that declares its parsers; heavy imports happen inside the handlers so that --help is instant.
common declares what several commands share (a command's parser, the run-file argument, the
--color and verbosity options); __main__ runs ``python -m granucol.cli``.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

from granucol import __version__
from granucol.errors import GranucolError, Interrupted, SimulationError

EXAMPLES = """examples:
  granucol prepare configs/quick.toml      settle the column (writes quick_prepared.h5)
  granucol collapse configs/quick.toml     remove the walls, run to arrest (writes quick.h5)
  granucol collapse configs/quick.toml --resume   go on from the last checkpoint
  granucol analyze configs/quick.h5        height, spread and energies
  granucol analyze configs/quick.h5 --json --plot figures/
  granucol verify --plot docs/figures      verification cases against analytic results
  granucol bench --n 5000 --threads 1,2    throughput of the collapse kernels
  granucol info configs/quick.h5           what a run file holds
  granucol compare a.h5 b.h5               the same run? (where they first differ)
  granucol plot configs/quick.h5 --times 0,10,40 -o fig1.pdf
  granucol movie configs/quick.h5 collapse.mp4    (a GIF when ffmpeg is missing)
  granucol export configs/quick.h5 --xdmf --vtk vtk/ --lammps-dump quick.dump
  granucol sweep configs/zenit2005/sweep.toml --quick   many columns, table, Figures 3 and 4
"""


COMMANDS = ("stages", "analyze", "checks", "sweep", "info", "compare", "plot", "movie", "export")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="granucol", description="DEM simulation of the collapse of a 2D granular column.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"granucol {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:   # each command module declares its parsers the same way: register(sub)
        importlib.import_module(f"granucol.cli.{name}").register(sub)
    return parser


def _exit_after_failed_write(status: int):
    """End the process at once, without the HDF5 library's shutdown, when one of its writes
    failed (io/diskwrite.py: the shutdown can crash on such a file). The stage has already
    released its lock and reported; nothing else is pending."""
    from granucol.io import diskwrite
    if diskwrite.FAILED_WRITE:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (GranucolError, SimulationError) as exc:
        # a requested stop (SIGINT, SIGTERM) is not an error: the checkpoint is written
        print(f"granucol: {exc}" if isinstance(exc, Interrupted) else f"granucol: error: {exc}", file=sys.stderr)
        _exit_after_failed_write(exc.exit_status)
        return exc.exit_status
    except BrokenPipeError:   # output piped into a reader that stopped early (| head)
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:   # e.g. a full disk while numba writes its cache
        where = f" ({exc.filename})" if exc.filename else ""
        print(f"granucol: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("granucol: interrupted", file=sys.stderr)
        return 130
