"""Exceptions that the command line turns into one-line messages."""


class GranucolError(Exception):
    """A problem with the user's input (config, file, command); exit status 2."""

    exit_status = 2


class SimulationError(Exception):
    """A run that failed while running (blow-up, I/O trouble); exit status 1."""

    exit_status = 1


class BlowUp(SimulationError):
    """The numbers went bad (non-finite, overlaps too deep, energy from nowhere); exit 1."""


class Interrupted(SimulationError):
    """SIGINT or SIGTERM: a checkpoint was written; exit status 128 + signal number."""

    def __init__(self, message: str, signum: int):
        super().__init__(message)
        self.exit_status = 128 + int(signum)
