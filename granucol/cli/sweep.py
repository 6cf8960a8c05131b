"""granucol sweep: many columns from one sweep file (study/sweep.py)."""
from __future__ import annotations

import sys

from granucol import __version__
from granucol.cli.common import command_parser


SWEEP_EXAMPLES = """examples:
  granucol sweep configs/zenit2005/sweep.toml            local processes, one per core
  granucol sweep configs/zenit2005/sweep.toml --quick    small N, a few minutes, same outputs
  granucol sweep configs/zenit2005/sweep.toml --scheduler tcp://host:8786   a Dask cluster
  granucol sweep configs/zenit2005/sweep.toml --list     the members and which are finished
  granucol sweep configs/zenit2005/sweep.toml --quick --output /tmp/q   elsewhere
  granucol sweep configs/zenit2005/sweep.toml --results-only   table and figures of what finished
  granucol sweep configs/zenit2005/sweep.toml --results-only --reanalyze   the same, measured anew
Run the same command again after a kill: finished members are skipped, the others resume.
With [sweep] packing = "prepared.h5" every member collapses that one packing (axes over
collapse keys only: friction, restitution, stiffness, ...).
"""


def _sweep(args):
    from granucol.study import sweep
    sw = sweep.load_sweep(args.sweep, quick=args.quick, output=args.output)
    if args.list:
        for m in sw.members:
            trouble = m.trouble()
            state = ("finished" if trouble is None else "failed" if m.failed_path.exists()
                     else "to run" if trouble in sweep.TO_RUN
                     else trouble if trouble == sweep.STALE
                     else f"damaged, runs again: {trouble}")
            print(f"{m.name}\t{state}\t{m.toml}")
        return 0
    status = 0
    if not args.results_only:
        res = sweep.run_sweep(sw, workers=args.workers, scheduler=args.scheduler,
                              threads=args.threads_per_member)
        status = 1 if res["failed"] else 0
    if args.reanalyze:
        n = sweep.reanalyze(sw)
        print(f"reanalyzed {n} finished members with granucol {__version__}", file=sys.stderr)
    doc = sweep.write_results(sw, figures=not args.no_figures)
    print(sweep.format_summary(doc))
    print(f"table: {sw.output / 'results.csv'} and {sw.output / 'results.json'}")
    for p in doc["figures"]:
        print(f"figure: {p}")
    return status


def register(sub):
    p = command_parser(sub, "sweep", "run many columns (axes over a, N, friction, seed, ...)",
                       "Run every member of a sweep file (a base config and axes to "
                       "vary), locally or on a Dask cluster, resumably; then write "
                       "results.csv/.json, the fits of a_crit and the exponent, and "
                       "Figures 3 and 4. Exit 1 when a member failed.",
                       SWEEP_EXAMPLES)
    p.add_argument("sweep", help="sweep file (TOML)")
    p.add_argument("--quick", action="store_true", help="the sweep file's [quick] variant (small N)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address (tcp://host:8786)")
    p.add_argument("--workers", type=int, metavar="N", help="local member processes (default: the cores)")
    p.add_argument("--output", metavar="DIR", help="members and results here instead of the sweep file's output")
    p.add_argument("--threads-per-member", type=int, metavar="T",
                   help="NUMBA_NUM_THREADS of each member (default: sweep.threads_per_member, 1)")
    p.add_argument("--list", action="store_true", help="list the members and their state; run nothing")
    p.add_argument("--results-only", action="store_true", help="run nothing; table and figures of what finished")
    p.add_argument("--reanalyze", action="store_true",
                   help="measure every finished member's run file again with this version's analysis "
                        "(rewrites its <name>.json report) before the table")
    p.add_argument("--no-figures", action="store_true", help="table and fits only")
    p.set_defaults(func=_sweep)
