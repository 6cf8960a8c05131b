"""granucol plot: snapshots of a run (the paper's Figure 1)."""
from __future__ import annotations

import argparse
import sys

from granucol.cli.common import add_color, add_run_file, command_parser
from granucol.errors import GranucolError


PLOT_EXAMPLES = """examples:
  granucol plot configs/quick.h5                         four snapshots -> configs/quick_snapshots.png
  granucol plot configs/quick.h5 --times 0,10,40 -o fig1.pdf
  granucol plot configs/quick.h5 --color speed -o speed.svg
Times are in t* (nearest stored frame); x and y in units of R0.
"""


def _times(text: str):
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': give times in t* separated by commas, e.g. 0,10,40") from None
    if not values:
        raise argparse.ArgumentTypeError("give at least one time")
    return values


def _plot(args):
    from pathlib import Path

    from granucol.analysis.plotting import figure_snapshots, frames_at_times
    from granucol.io.runfile import RunFile
    with RunFile(args.run) as run:
        out = Path(args.output) if args.output else Path(run.path).with_name(Path(run.path).stem + "_snapshots.png")
        frames = None
        if args.times:
            frames = frames_at_times(run, args.times)
            ft = run.frame_times()
            for t, i in zip(args.times, frames):
                if abs(ft[i] - t) > 0.51 * (ft[-1] - ft[0]) / max(len(ft) - 1, 1):
                    print(f"granucol: t* = {t:g} is outside the stored frames; using t* = {ft[i]:.1f}",
                          file=sys.stderr)
        try:
            figure_snapshots(run, out, frames, color=args.color, dpi=args.dpi)
        except ValueError as exc:   # matplotlib: unknown output format
            raise GranucolError(f"{out}: {exc}") from None
        except OSError as exc:
            raise GranucolError(f"{out}: cannot write the figure ({exc.strerror or exc})") from None
    print(f"figure: {out}")
    return 0


# declared as every command's parser is (cli/__init__.py); the words are this command's
def register(sub):
    p = command_parser(sub, "plot", "snapshots of a run (the paper's Figure 1)",
                       "Draw the disks as circles at their true radii, with the "
                       "floor, at chosen times, one panel each. The format follows "
                       "the output suffix (.png, .pdf, .svg).",
                       PLOT_EXAMPLES)
    add_run_file(p)
    p.add_argument("-o", "--output", metavar="FILE",
                   help="figure file (default: <run stem>_snapshots.png beside the run)")
    p.add_argument("--times", type=_times, metavar="T,T,...",
                   help="times t* of the panels (default: four spread over the run)")
    add_color(p)
    p.add_argument("--dpi", type=int, default=150, help="resolution of raster output (default 150)")
    p.set_defaults(func=_plot)
