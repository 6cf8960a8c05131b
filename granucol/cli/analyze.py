"""granucol analyze: the report of a collapse run, its CSV, profile and figures."""
from __future__ import annotations

import json

from granucol.cli.common import add_run_file, command_parser


ANALYZE_EXAMPLES = """examples:
  granucol analyze configs/quick.h5
  granucol analyze configs/quick.h5 --json > quick.json
  granucol analyze configs/quick.h5 --csv quick.csv --plot figures/
  granucol analyze configs/quick.h5 --profile profile.csv --deposit disks.csv
The report lists the largest overlap (of the run and of the final contacts) and warns, saying
what to do, when many disks are loose or the deposit is narrower than the column.
"""



def _analyze(args):
    from granucol.analysis.deposit import format_report, report
    from granucol.io.runfile import RunFile
    with RunFile(args.run) as run:
        rep = report(run)
        if args.plot:
            from granucol.analysis.plotting import write_figures
            rep["figures"] = [str(p) for p in write_figures(run, args.plot)]
        if args.profile or args.deposit:
            from granucol.analysis.deposit import final_deposit
            from granucol.io.export import write_deposit_csv, write_profile_csv
            dep = final_deposit(run)
            if args.profile:
                rep["profile"] = str(write_profile_csv(dep, args.profile))
            if args.deposit:
                rep["deposit"] = str(write_deposit_csv(dep, args.deposit))
            if "-" in (args.profile, args.deposit):
                return 0
    if args.csv:
        from granucol.io.export import write_report_csv
        write_report_csv(rep, args.csv)
        if args.csv == "-":
            return 0
    if args.json:
        print(json.dumps(rep, indent=2))
    else:
        print(format_report(rep))
        for p in rep.get("figures", []):
            print(f"figure: {p}")
    return 0



# declared as every command's parser is (cli/__init__.py); the words are this command's
def register(sub):
    p = command_parser(sub, "analyze", "height, spread and energy budget of a run",
                       "Report the final deposit, energies and largest overlaps of "
                       "a collapse run (its .h5 file, not its config).",
                       ANALYZE_EXAMPLES)
    add_run_file(p, "run file written by 'granucol collapse' (its run.output, not the config)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--csv", metavar="FILE",
                   help="also write the report as CSV (a header row and one row; '-' for stdout "
                        "instead of the table)")
    p.add_argument("--plot", metavar="DIR", help="write Figures 1 and 2 as PNG into DIR")
    p.add_argument("--profile", metavar="FILE",
                   help="also write the deposit's surface h(x) as CSV (x, h in d and in R0, every "
                        "0.25 d; '-' for stdout instead of the table)")
    p.add_argument("--deposit", metavar="FILE",
                   help="also write every disk of the final state and whether it is in the deposit "
                        "(id, x, y, radius, in_deposit) as CSV ('-' for stdout)")
    p.set_defaults(func=_analyze)
