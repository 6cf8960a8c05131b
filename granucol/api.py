"""The Python API: what the command line does, for scripts and notebooks.

    import granucol
    cfg = granucol.load_config("configs/quick.toml")      # or a dict of tables
    granucol.collapse(cfg)                                # prepares the column first if needed
    with granucol.open_run(cfg.output_path) as run:
        pos = run.positions()                             # [F, N, 2], d
        rep = run.report()                                # as `granucol analyze --json`

Units as everywhere in granucol: lengths in d (mean disk diameter), times in t* = t sqrt(g/d),
masses in m (a disk of diameter d), energies in m g d; ``report()`` scales lengths by R0 and
energies by E0 as `granucol analyze` does. Errors are GranucolError (bad input: exit status 2
on the command line) and SimulationError (a run that failed, 1), with the same one-line
messages as the command line; ``lock.OutputBusy`` when another process writes the output.
"""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np

from granucol.core.config import Config, Run as _RunTable, build_config, load_config as _load_file
from granucol.errors import GranucolError

__all__ = ["load_config", "prepare", "collapse", "open_run", "Run"]


def load_config(source, base_dir=None) -> Config:
    """A validated Config from a TOML file (str or Path) or from a dict of tables
    ({"column": {"n_particles": 600}, ...}; keys as in the TOML file). A dict's relative
    ``run.output`` is taken relative to ``base_dir`` (default: the current folder); the
    dict is stored in the run file as TOML text, as a file would be."""
    if isinstance(source, (str, Path)):
        return _load_file(source)
    if not isinstance(source, dict):
        raise GranucolError(f"load_config: give a TOML file path or a dict of tables, not {type(source).__name__}")
    data = copy.deepcopy(source)
    run = data.setdefault("run", {})
    if base_dir is not None and isinstance(run, dict) and isinstance(run.get("output", ""), str):
        out = Path(run.get("output", _RunTable().output))
        if not out.is_absolute():
            run["output"] = str(Path(base_dir).resolve() / out)
    from granucol.study.sweep import to_toml
    return build_config(data, text=to_toml(data))


def prepare(config, *, overwrite: bool = False, resume: bool = False, quiet: bool = True,
            verbose: bool = False) -> Path:
    """Settle the column of ``config`` (a Config, a path or a dict) between walls, as
    `granucol prepare`; returns the prepared file's path. Quiet by default (the run file
    keeps the log either way)."""
    from granucol.pipeline.stages import prepare as _prepare
    return _prepare(_config(config), overwrite=overwrite, quiet=quiet, resume=resume, verbose=verbose)


def collapse(config, *, overwrite: bool = False, resume: bool = False, quiet: bool = True,
             verbose: bool = False) -> Path:
    """Remove the walls and run to arrest, as `granucol collapse` (prepares the column first
    when its file is missing); returns the run file's path."""
    from granucol.pipeline.stages import collapse as _collapse
    return _collapse(_config(config), overwrite=overwrite, quiet=quiet, resume=resume, verbose=verbose)


def open_run(path) -> "Run":
    """A finished run file (prepared column or collapse) for reading; use as a context
    manager or call ``close()``."""
    return Run(path)


def _config(config) -> Config:
    return config if isinstance(config, Config) else load_config(config)


class Run:
    """Read access to one run file, as numpy arrays.

    Attributes: ``path``, ``stage`` ("prepared" or "collapse"), ``parameters`` (every derived
    parameter, dict), ``n_particles``, ``times`` [F] (t* of the stored frames), ``radius``,
    ``mass`` [N], ``stripe`` [N] (tracer band, 0 at the bottom), ``floor_top`` (d: the height
    every reported height is measured from; 0 on the flat floor)."""

    def __init__(self, path):
        from granucol.io.runfile import RunFile
        self._file = RunFile(path)
        self.path = self._file.path
        self.stage = self._file.stage
        self.parameters = self._file.parameters
        part = self._file.f["particles/all"]
        self.radius = part["radius"][()]
        self.mass = part["mass"][()]
        self.stripe = part["stripe"][()]
        self.n_particles = int(self.radius.shape[0])
        self.times = self._file.frame_times()
        self.floor_top = self._file.floor_top

    # the context manager of the RunFile it wraps, written as RunFile's own
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self._file.close()

    def _series(self, name: str, frames) -> np.ndarray:
        data = self._file.f[f"particles/all/{name}/value"]
        return data[()] if frames is None else data[np.asarray(frames)]

    def positions(self, frames=None) -> np.ndarray:
        """Disk centres [F, N, 2] (d) of every stored frame, or of the frame indices given."""
        return self._series("position", frames)

    def velocities(self, frames=None) -> np.ndarray:
        """Velocities [F, N, 2] (d / t*)."""
        return self._series("velocity", frames)

    def angular_velocities(self, frames=None) -> np.ndarray:
        """Angular velocities [F, N] (1 / t*, counter-clockwise positive)."""
        return self._series("angular_velocity", frames)

    def glued(self) -> tuple:
        """The glued floor's fixed disks: (pos [G, 2], radius [G]) in d, never moved; empty
        arrays on the flat floor. They are not among the N disks of the other arrays."""
        return self._file.glued()

    def frame(self, index: int) -> dict:
        """One frame: {'time', 'pos' [N, 2], 'vel' [N, 2], 'omega' [N], 'radius', 'stripe', 'mass'}."""
        return self._file.frame(index)

    def frame_at(self, time: float) -> dict:
        """The stored frame nearest to t* = ``time``."""
        return self.frame(int(np.argmin(np.abs(self.times - time))))

    def energies(self) -> dict:
        """{'time': [F], 'potential_energy': [F], 'kinetic_energy', 'rotational_energy',
        'elastic_energy', then 'dissipated_<role>' of each loss channel of the model} in m g d:
        for the default model 'dissipated_hysteresis', 'dissipated_friction',
        'dissipated_rolling' (the last zeros without rolling resistance); with
        contact.normal = "hooke" 'dissipated_damping' in place of the first (kernels/model.py
        names the roles)."""
        return self._file.energies()

    def report(self) -> dict:
        """The analysis of a collapse run, the dict `granucol analyze --json` prints."""
        from granucol.analysis.deposit import report
        return report(self._file)

    def log(self) -> list:
        """The run's stored log lines."""
        return self._file.log()

    def figure(self, kind: str, path, **options) -> Path:
        """Write a figure to ``path`` (format from the suffix) and return the path:
        ``"snapshots"`` (Figure 1; options: ``times`` [t*] or ``frames``, ``color``) or
        ``"energies"`` (Figure 2)."""
        from granucol.analysis import plotting
        path = Path(path)
        if kind == "snapshots":
            times = options.pop("times", None)
            if times is not None:
                options["frames"] = plotting.frames_at_times(self._file, times)
            return Path(plotting.figure_snapshots(self._file, path, **options))
        if kind == "energies":
            if self.stage != "collapse":
                raise GranucolError(f"{self.path}: energies are drawn for a collapse run, not a '{self.stage}' file")
            return Path(plotting.figure_energies(self._file, path))
        raise GranucolError(f"figure kind {kind!r}: give 'snapshots' or 'energies'")
