"""Run files: HDF5 following H5MD 1.1, plus granucol's own group for resuming.

Layout (lengths in d, times t* = t sqrt(g/d), masses in m, energies in m g d):
  h5md/                       version [1, 1]; author/ name; creator/ name, version
  particles/all/box           dimension 2, boundary [none, none]
  particles/all/position      step [F], time [F], value [F, N, 2]
  particles/all/velocity      step, time, value [F, N, 2]
  particles/all/angular_velocity  step, time, value [F, N]
  particles/all/radius, mass, stripe, id   [N] (time-independent)
  observables/<energy>        step, time, value [F]: potential_energy, kinetic_energy,
                              rotational_energy, elastic_energy, dissipated_hysteresis,
                              dissipated_friction
  parameters/                 config (the TOML text) and every derived parameter as attributes
  granucol/                   format, stage, results as attributes; state/ the last state;
                              log: the stage's messages and progress lines (one string)
The H5MD metadata strings (author, creator, box boundary) are fixed-length, as H5MD 1.1
requires.
A run is written to '<name>.partial' and renamed when complete, so a file with the final
name is always a finished one.
"""
from __future__ import annotations

import getpass
import os
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .errors import GranucolError
from .simulation import Energies, State

FORMAT = 1
ENERGY_NAMES = ("potential_energy", "kinetic_energy", "rotational_energy", "elastic_energy",
                "dissipated_hysteresis", "dissipated_friction")
_ENERGY_FIELDS = ("potential", "kinetic", "rotational", "elastic", "dissipated_hysteresis",
                  "dissipated_friction")


def partial_path(path: Path) -> Path:
    return path.with_name(path.name + ".partial")


def _series(group, name, shape, dtype=float, unit=None):
    g = group.create_group(name)
    g.create_dataset("step", (0,), maxshape=(None,), dtype=np.int64, chunks=(256,))
    g.create_dataset("time", (0,), maxshape=(None,), dtype=float, chunks=(256,))
    g["time"].attrs["unit"] = "t*"
    v = g.create_dataset("value", (0,) + shape, maxshape=(None,) + shape, dtype=dtype,
                         chunks=(1,) + shape if shape else (256,))
    if unit:
        v.attrs["unit"] = unit
    return g


def _append(group, step, time, value):
    n = group["step"].shape[0]
    for key in ("step", "time", "value"):
        group[key].resize(n + 1, axis=0)
    group["step"][n] = step
    group["time"][n] = time
    group["value"][n] = value


class RunWriter:
    """Writes one run file (a prepared column or a collapse) as it goes."""

    def __init__(self, path: Path, stage: str, config_text: str, parameters: dict,
                 state: State):
        self.path = Path(path)
        self.tmp = partial_path(self.path)
        self.tmp.parent.mkdir(parents=True, exist_ok=True)
        self.f = h5py.File(self.tmp, "w")
        f = self.f
        h = f.create_group("h5md")
        h.attrs["version"] = np.array([1, 1], dtype=np.int32)
        _fixed_string_attr(h.create_group("author"), "name", _author())
        c = h.create_group("creator")
        _fixed_string_attr(c, "name", "granucol")
        _fixed_string_attr(c, "version", __version__)
        part = f.create_group("particles/all")
        box = part.create_group("box")
        box.attrs["dimension"] = np.int32(2)
        box.attrs["boundary"] = np.array([b"none", b"none"])
        n = state.n
        self.position = _series(part, "position", (n, 2), unit="d")
        self.velocity = _series(part, "velocity", (n, 2), unit="d / t*")
        self.angular_velocity = _series(part, "angular_velocity", (n,), unit="1 / t*")
        part.create_dataset("radius", data=state.radius).attrs["unit"] = "d"
        part.create_dataset("mass", data=state.mass).attrs["unit"] = "m (mass of a disk of diameter d)"
        part.create_dataset("id", data=np.arange(n, dtype=np.int64))
        part.create_dataset("stripe", data=state.stripe.astype(np.int32))
        obs = f.create_group("observables")
        self.energy = {name: _series(obs, name, (), unit="m g d") for name in ENERGY_NAMES}
        prm = f.create_group("parameters")
        prm.create_dataset("config", data=config_text)
        for k, v in parameters.items():
            prm.attrs[k] = v
        g = f.create_group("granucol")
        g.attrs["format"] = FORMAT
        g.attrs["stage"] = stage
        g.attrs["complete"] = False

    def append_frame(self, state: State, energies: Energies):
        """One trajectory frame and one row of every energy."""
        step, time = state.step, state.time
        _append(self.position, step, time, state.pos)
        _append(self.velocity, step, time, state.vel)
        _append(self.angular_velocity, step, time, state.omega)
        for name, fieldname in zip(ENERGY_NAMES, _ENERGY_FIELDS):
            _append(self.energy[name], step, time, getattr(energies, fieldname))

    def flush(self):
        self.f.flush()

    def write_log(self, lines):
        """Store the stage's log (a list of text lines) as the string dataset granucol/log."""
        g = self.f["granucol"]
        if "log" in g:
            del g["log"]
        g.create_dataset("log", data="\n".join(lines))

    def finish(self, state: State, results: dict):
        """Write the final state and results, close, and move the file into place."""
        g = self.f["granucol"]
        write_state(g, state)
        for k, v in results.items():
            g.attrs[k] = v
        g.attrs["complete"] = True
        self.f.close()
        os.replace(self.tmp, self.path)

    def abandon(self, log_lines=None):
        """Close without moving into place (the .partial file stays for inspection, with the
        log when given)."""
        try:
            if log_lines is not None:
                self.write_log(log_lines)
            self.f.close()
        except Exception:  # noqa: BLE001 - closing after a failure
            pass


def _fixed_string_attr(obj, name: str, text: str):
    """A scalar fixed-length UTF-8 string attribute (h5py's default for str is variable-length)."""
    data = text.encode("utf-8") or b" "
    obj.attrs.create(name, data, dtype=h5py.string_dtype("utf-8", len(data)))


def _author() -> str:
    try:
        return getpass.getuser()
    except Exception:  # noqa: BLE001 - no user name on some systems
        return "unknown"


def write_state(group, state: State):
    if "state" in group:
        del group["state"]
    s = group.create_group("state")
    for name in State.ARRAYS:
        s.create_dataset(name, data=getattr(state, name))
    s.attrs["side_walls"] = bool(state.side_walls)
    s.attrs["half_width"] = float(state.half_width)
    s.attrs["step"] = int(state.step)
    s.attrs["time"] = float(state.time)
    s.attrs["forces_valid"] = bool(state.forces_valid)


def read_state(group) -> State:
    s = group["state"]
    kw = {name: s[name][()] for name in State.ARRAYS}
    return State(**kw, side_walls=bool(s.attrs["side_walls"]),
                 half_width=float(s.attrs["half_width"]), step=int(s.attrs["step"]),
                 time=float(s.attrs["time"]), forces_valid=bool(s.attrs["forces_valid"]))


class RunFile:
    """Read access to a finished run file; raises GranucolError for anything else."""

    def __init__(self, path):
        self.path = Path(path)
        if not self.path.exists():
            hint = ""
            if partial_path(self.path).exists():
                hint = f" (an unfinished '{partial_path(self.path).name}' is beside it)"
            raise GranucolError(f"{self.path}: no such run file{hint}")
        try:
            self.f = h5py.File(self.path, "r")
        except OSError as exc:
            raise GranucolError(f"{self.path}: not a readable HDF5 file ({exc})") from None
        try:
            self._check()
        except GranucolError:
            self.f.close()
            raise

    def _check(self):
        f = self.f
        try:
            creator = _plain(f["h5md/creator"].attrs["name"])
            fmt = int(f["granucol"].attrs["format"])
        except (KeyError, OSError, ValueError):
            raise GranucolError(f"{self.path}: not a granucol run file (no h5md/creator or granucol/ group)") from None
        if creator != "granucol":
            raise GranucolError(f"{self.path}: written by '{creator}', not granucol")
        if fmt > FORMAT:
            raise GranucolError(f"{self.path}: file format {fmt} is newer than this granucol ({FORMAT}); upgrade granucol")
        if not bool(f["granucol"].attrs.get("complete", False)):
            raise GranucolError(f"{self.path}: the run did not finish (no final state)")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.f.close()

    @property
    def stage(self) -> str:
        return str(self.f["granucol"].attrs["stage"])

    @property
    def attrs(self) -> dict:
        return {k: _plain(v) for k, v in self.f["granucol"].attrs.items()}

    @property
    def parameters(self) -> dict:
        return {k: _plain(v) for k, v in self.f["parameters"].attrs.items()}

    @property
    def config_text(self) -> str:
        v = self.f["parameters/config"][()]
        return v.decode() if isinstance(v, bytes) else str(v)

    def state(self) -> State:
        try:
            return read_state(self.f["granucol"])
        except (KeyError, OSError) as exc:
            raise GranucolError(f"{self.path}: damaged final state ({exc})") from None

    def log(self) -> list:
        """The stage's stored log lines ([] for files written before logs were kept)."""
        g = self.f["granucol"]
        if "log" not in g:
            return []
        text = _plain(g["log"][()])
        return text.split("\n") if text else []

    def energies(self) -> dict:
        """{'time': [F], name: [F] ...} of every energy series (m g d)."""
        obs = self.f["observables"]
        out = {"time": obs[ENERGY_NAMES[0]]["time"][()]}
        for name in ENERGY_NAMES:
            out[name] = obs[name]["value"][()]
        return out

    def frame_times(self) -> np.ndarray:
        return self.f["particles/all/position/time"][()]

    def frame(self, index: int) -> dict:
        p = self.f["particles/all"]
        return {"time": float(p["position/time"][index]), "pos": p["position/value"][index],
                "vel": p["velocity/value"][index], "omega": p["angular_velocity/value"][index],
                "radius": p["radius"][()], "stripe": p["stripe"][()], "mass": p["mass"][()]}


def _plain(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v

