"""The kernels take named records (kernels/records.py), not long positional lists."""
import ast
from pathlib import Path

import numpy as np

from granucol.kernels.model import DT, H_OPEN, ContactModel
from granucol.kernels.records import Disks
from granucol.kernels.step import kernels

KERNELS = Path(__file__).resolve().parent.parent / "granucol" / "kernels"
MAX_ARGUMENTS = 10


def test_no_kernel_function_takes_more_than_ten_arguments():
    long = []
    for path in sorted(KERNELS.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.Lambda)):
                a = node.args
                count = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
                if count > MAX_ARGUMENTS:
                    long.append(f"{path.name}:{node.lineno} {getattr(node, 'name', 'lambda')} ({count})")
    assert not long, long


def test_a_parallel_kernel_writes_through_its_record():
    """kick_drift moves the disks of the record it is given: its stores reach the arrays
    (numba's parfors can write into copies of record fields, records.py)."""
    k = kernels(ContactModel())
    n = 7
    block = np.zeros((2, n))           # x and y as the rows of one block, as the Simulation has them
    ones = [np.ones(n) for _ in range(13)]
    disks = Disks(block[0], block[1], *ones)
    prm = np.zeros(len(ContactModel().parameter_names))
    prm[DT] = 0.5
    prm[H_OPEN] = 1.0   # the opening kick's h (t*)
    d2 = k.kick_drift(disks, prm)
    assert np.array_equal(disks.vel_x, np.full(n, 2.0))       # v += F/m h
    assert np.array_equal(disks.omega, np.full(n, 2.0))
    assert np.array_equal(block[0], np.full(n, 1.0))          # x += v dt
    assert d2 == 0.0      # moved from 0 to 1 in x and y, ref at 1: back at the reference
