"""The stages of a study.

Modules:
    packing  a column read from a packing file (a prepared run file or a LAMMPS dump), checked
             before a collapse starts from it
    stages   the one driver that runs prepare (random placement, settling) and collapse:
             session, guard, signals, resume

May import: everything below it: errors, kernels, core, io, analysis.
"""
