"""granucol movie: an animation of a run."""
from __future__ import annotations

from granucol.cli.common import add_color, add_run_file, command_parser


MOVIE_EXAMPLES = """examples:
  granucol movie configs/quick.h5 collapse.mp4       ffmpeg when found, else collapse.gif
  granucol movie configs/quick.h5 collapse.gif --every 2 --fps 10 --color speed
ffmpeg is looked for on PATH and in the optional imageio-ffmpeg package
(pip install 'granucol[movie]').
"""


def _movie(args):
    from granucol.analysis.movie import write_movie
    from granucol.io.runfile import RunFile
    with RunFile(args.run) as run:
        path, how = write_movie(run, args.output, color=args.color, fps=args.fps,
                                every=args.every, width_px=args.width)
    print(f"movie: {path} (written with {how})")
    return 0


# declared as every command's parser is (cli/__init__.py); the words are this command's
def register(sub):
    p = command_parser(sub, "movie", "animate a run (MP4 with ffmpeg, else GIF)",
                       "Animate the stored frames with the time in t*. Video "
                       "suffixes (.mp4) use ffmpeg when it is found and fall back "
                       "to an animated GIF through Pillow (saying so); .gif always "
                       "uses Pillow.",
                       MOVIE_EXAMPLES)
    add_run_file(p)
    p.add_argument("output", help="movie file, .mp4 or .gif")
    add_color(p)
    p.add_argument("--fps", type=float, default=15.0, help="frames per second (default 15)")
    p.add_argument("--every", type=int, default=1, metavar="K", help="use every K-th stored frame")
    p.add_argument("--width", type=int, default=800, metavar="PX", help="width in pixels (default 800)")
    p.set_defaults(func=_movie)
