"""Exceptions that the command line turns into one-line messages."""


class GranucolError(Exception):
    """A problem with the user's input (config, file, command); exit status 2."""

    exit_status = 2


class SimulationError(Exception):
    """A run that failed while running (blow-up, I/O trouble); exit status 1."""

    exit_status = 1
