"""The model.

Modules:
    config      configs: the TOML schema, defaults and validation
    model       derived model parameters and the units inside the simulation
    floor       the glued floor: its row of fixed disks
    simulation  the State of the disks and the Simulation that steps it
    progress    messages and progress of a stage, and the log kept of them

May import: granucol.errors, granucol.kernels. Imported by every layer above.
"""
