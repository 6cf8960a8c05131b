"""Helpers shared by the command modules: the parser of a command and the options several
commands take, declared once so that their help reads the same everywhere."""
from __future__ import annotations

import argparse

RUN_FILE = "run file (prepared column or collapse)"


def command_parser(sub, name: str, help: str, description: str, examples: str = None):
    """The parser of one command: ``help`` for 'granucol --help', ``description`` and the
    examples (laid out as written) for its own --help."""
    return sub.add_parser(name, help=help, description=description, epilog=examples,
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def add_run_file(p, help: str = RUN_FILE):
    p.add_argument("run", help=help)


def add_color(p):
    p.add_argument("--color", choices=("stripe", "speed", "rotation"), default="stripe",
                   help="colour the disks by tracer stripe (default), speed |v| or angular velocity")


def add_verbosity(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("-q", "--quiet", action="store_true",
                   help="no progress or messages on stderr (the run file still keeps the log)")
    g.add_argument("-v", "--verbose", action="store_true",
                   help="also a line for every rest/arrest check")
