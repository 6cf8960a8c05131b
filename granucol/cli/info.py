"""granucol info: what a run file holds."""
from __future__ import annotations

from granucol.cli.common import add_run_file, command_parser


INFO_EXAMPLES = """examples:
  granucol info configs/quick.h5
  granucol info configs/quick_prepared.h5 --parameters
  granucol info configs/quick.h5 --log
  granucol info configs/quick.h5 --timing          where the run's wall time went
"""


def _info(args):
    from granucol.analysis.deposit import run_summary
    from granucol.io.runfile import RunFile
    with RunFile(args.run) as run:
        print(run_summary(run))
        if args.parameters:
            print("parameters:")
            for k, v in sorted(run.parameters.items()):
                print(f"  {k} = {v}")
        if args.timing:
            from granucol.core.timing import format_breakdown
            timing = run.timing()
            print("\n".join(format_breakdown(timing)) if timing else "time: not recorded (an older file)")
        if args.log:
            lines = run.log()
            print("log:" if lines else "log: (none stored)")
            for line in lines:
                print(f"  {line}")
    return 0


# declared as every command's parser is (cli/__init__.py); the words are this command's
def register(sub):
    p = command_parser(sub, "info", "what a run file holds",
                       "Stage, N, aspect ratio, frames and times, physics and how "
                       "the run ended, in a few lines.",
                       INFO_EXAMPLES)
    add_run_file(p)
    p.add_argument("--parameters", action="store_true", help="also every stored parameter")
    p.add_argument("--log", action="store_true", help="also the stored log of the run")
    p.add_argument("--timing", action="store_true",
                   help="also where the run's wall time went, part by part (core/timing.py)")
    p.set_defaults(func=_info)
