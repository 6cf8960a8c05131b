"""granucol prepare | collapse: the two stages (pipeline/stages.py)."""
from __future__ import annotations

from granucol.cli.common import add_verbosity, command_parser


PREPARE_EXAMPLES = """examples:
  granucol prepare configs/quick.toml              writes configs/quick_prepared.h5
  granucol prepare configs/quick.toml --overwrite --verbose
  granucol prepare configs/quick.toml --resume     go on from quick_prepared.h5.checkpoint
While it runs it holds quick_prepared.h5.lock: a second prepare of the same output is refused
(exit 75, naming the first process); a lock left by a killed process is taken over.
"""

COLLAPSE_EXAMPLES = """examples:
  granucol collapse configs/quick.toml             prepares first if needed; writes configs/quick.h5
  granucol collapse configs/quick.toml --quiet 2> /dev/null
  granucol collapse configs/quick.toml --resume    after a kill, Ctrl-C or SIGTERM
  granucol collapse mu03.toml      with [column] packing = "file", packing_file = "mu057_prepared.h5"
On a terminal a progress bar shows t*, steps/s, kinetic energy and an upper bound of the time
left (runs stop at arrest, often before run.max_time); otherwise a line every
run.progress_interval seconds. The log is also stored in the run file (granucol info --log).
While it runs it holds quick.h5.lock: a second collapse (or --resume, --overwrite) of the same
output is refused (exit 75, naming the first process); a lock left by a killed process is
taken over, with a warning line.
"""


def _prepare(args):
    from granucol.core.config import load_config
    from granucol.pipeline.stages import prepare
    cfg = load_config(args.config)
    prepare(cfg, overwrite=args.overwrite, quiet=args.quiet, resume=args.resume, verbose=args.verbose)
    return 0


def _collapse(args):
    from granucol.core.config import load_config
    from granucol.pipeline.stages import collapse
    cfg = load_config(args.config)
    collapse(cfg, overwrite=args.overwrite, quiet=args.quiet, resume=args.resume, verbose=args.verbose)
    return 0


def _add_stage_parser(sub, name, func, help, description, epilog, replaces):
    """The parser of a stage command (prepare, collapse): config, --overwrite | --resume, verbosity."""
    p = command_parser(sub, name, help, description, epilog)
    p.add_argument("config", help="TOML config file")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--overwrite", action="store_true",
                   help=f"replace {replaces} (and drop an unfinished run's checkpoint)")
    g.add_argument("--resume", action="store_true",
                   help="continue from the last checkpoint (<output>.checkpoint); start when there is none")
    add_verbosity(p)
    p.set_defaults(func=func)



def register(sub):
    _add_stage_parser(sub, "prepare", _prepare, "settle a column between walls",
                      "Place disks at random between two walls and let them settle under gravity "
                      "until at rest. Writes <output stem>_prepared.h5.", PREPARE_EXAMPLES,
                      "an existing prepared file")
    _add_stage_parser(sub, "collapse", _collapse, "remove the walls and run until the deposit is at rest",
                      "Start from the prepared column (preparing it first when it is missing) or, "
                      "with column.packing = \"file\", from column.packing_file (a prepared run file "
                      "or a LAMMPS dump, collapsed with this config's physics; what differs is "
                      "recorded), remove the walls, run to arrest or run.max_time.", COLLAPSE_EXAMPLES,
                      "an existing run file")
