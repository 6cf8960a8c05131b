"""The verification cases by name: what ``granucol verify --case`` accepts and what its --help
lists, with the numbers of docs/verification.md's table.

Plain data, no kernels imported, so that ``granucol --help`` stays instant; verify.CASES binds
each name to the function that runs it, and refuses to import when the two disagree.
Names are lower case with '-' between words; '_' is read as '-', so the spelling
``two_supports`` still selects ``two-supports``.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Case:
    name: str       # what --case takes
    number: str     # its row in docs/verification.md, and the prefix of its checks' names
    what: str       # one line for --help


# a table, one row per case: its rows are alike by design
CASES = (
    Case("elastic", "1", "elastic impact (eps = 1), disk-disk and disk-floor"),
    Case("restitution", "2", "restitution sweep: eps 0.1 ... 1 x impact speeds 0.05, 0.5, 5"),
    Case("repeated", "2b", "two disks bouncing off each other and the walls six times"),
    Case("unequal", "3", "unequal disks: size ratio 2 and 10 x density ratio 1 and 1000"),
    Case("oblique", "4", "oblique impacts on the floor, 5-85 deg, mu = 0.1"),
    Case("spin", "5", "a spinning disk dropped on the floor; two disks with spins"),
    Case("rolling", "6", "a disk launched sliding starts rolling"),
    Case("gas", "7", "frictionless elastic gas in a box: order of the energy error in dt"),
    Case("resting", "8", "a disk and a stack of 5 resting on the floor"),
    Case("hooke", "10", "head-on impacts with the hooke law against the damped oscillator"),
    Case("rolling-stop", "11", "rolling resistance: a disk launched rolling stops"),
    Case("rocking", "12", "rolling resistance: a disk rocked by a torque below and above the cap"),
    Case("two-supports", "13", "a disk resting on two fixed disks of the glued floor, gravity tilted"),
)
NAMES = tuple(c.name for c in CASES)
BY_NAME = {c.name: c for c in CASES}
# row 9 of docs/verification.md is no case of its own: every dissipative case checks it
BOOKKEEPING = ("9", "energy bookkeeping (no case of its own: every dissipative case checks it)")


def canonical(name: str) -> str:
    """The registered spelling of a case name ('_' read as '-')."""
    return name.strip().replace("_", "-")


def help_text() -> str:
    """The cases, one line each, numbered as in docs/verification.md (for --help)."""
    width = max(len(c.name) for c in CASES)
    lines = ["cases (--case NAME, repeatable; numbered as in docs/verification.md):"]
    for c in CASES:
        lines.append(f"  {c.number:>3s}  {c.name:{width}s}  {c.what}")
        if c.number == "8":
            lines.append(f"  {BOOKKEEPING[0]:>3s}  {'':{width}s}  {BOOKKEEPING[1]}")
    return "\n".join(lines)
