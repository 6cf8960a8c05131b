"""granucol compare: are two run files the same run?"""
from __future__ import annotations

from granucol.cli.common import command_parser
from granucol.errors import GranucolError

COMPARE_EXAMPLES = """examples:
  granucol compare run.h5 resumed/run.h5          a resumed run against an uninterrupted one
  granucol compare a.h5 b.h5 --all                the log and wall-clock times compared too
Exit status: 0 identical, 1 they differ (each difference one line on stdout), 2 bad input.
"""


def _compare(args):
    from granucol.io.compare import compare_runs
    from granucol.io.runfile import kind_of
    for path in (args.a, args.b):
        kind = kind_of(path)
        if kind != "granucol":
            raise GranucolError(f"{path}: " + ("no such file" if kind == "missing" else
                                               "not a readable HDF5 file" if kind == "damaged" else
                                               "not a granucol run file"))
    try:
        result = compare_runs(args.a, args.b, ignore=() if args.all else None)
    except OSError as exc:
        raise GranucolError(f"cannot read: {exc}") from None
    left_out = "" if args.all else "; the log and wall-clock times not compared (--all compares them)"
    if result.identical:
        print(f"identical: {result.datasets} datasets and {result.attributes} attributes{left_out}")
        return 0
    print(f"differ in {len(result.differences)} of {result.datasets} datasets and "
          f"{result.attributes} attributes{left_out}:")
    for line in result.differences[:args.limit]:
        print(f"  {line}")
    if len(result.differences) > args.limit:
        print(f"  ... and {len(result.differences) - args.limit} more (--limit)")
    return 1


def register(sub):
    p = command_parser(sub, "compare", "are two run files the same run?",
                       "Compare two run files dataset by dataset (byte for byte) and attribute by "
                       "attribute; say where they first differ.", COMPARE_EXAMPLES)
    p.add_argument("a", help="run file")
    p.add_argument("b", help="run file")
    p.add_argument("--all", action="store_true", help="also compare the log and the wall-clock times")
    p.add_argument("--limit", type=int, default=20, help="differences to list (default 20)")
    p.set_defaults(func=_compare)
