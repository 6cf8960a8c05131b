"""Run files: HDF5 following H5MD 1.1, plus granucol's own group for resuming.

Layout (lengths in d, times t* = t sqrt(g/d), masses in m, energies in m g d):
  h5md/                       version [1, 1]; author/ name; creator/ name, version
  particles/all/box           dimension 2, boundary [none, none]
  particles/all/position      step [F], time [F], value [F, N, 2]
  particles/all/velocity      step, time, value [F, N, 2]
  particles/all/angular_velocity  step, time, value [F, N]
  particles/all/radius, mass, stripe, id   [N] (time-independent; id is 0 .. N-1)
  particles/all/source_id     [N] (a collapse from a LAMMPS dump only): each disk's id in the
                              dump, whose disks the run numbers in cell order (pipeline/packing.py)
  observables/<energy>        step, time, value [F]: potential_energy, kinetic_energy,
                              rotational_energy, elastic_energy and dissipated_<role> for
                              each loss channel of the model (kernels/model.py: the default
                              model's dissipated_hysteresis, dissipated_friction,
                              dissipated_rolling; hooke's dissipated_damping in place of the
                              first). Files written before the loss roles hold the normal
                              law's loss as dissipated_hysteresis, whatever the law (read
                              under its role), and files written before rolling resistance
                              no dissipated_rolling (read as zeros)
  parameters/                 config (the TOML text) and every derived parameter as attributes
  granucol/                   format, stage, results as attributes; state/ the last state:
                              the State's arrays (pos, vel, ..., contact_keys [K]) and its
                              named blocks as groups, contact_history/<column> [K],
                              wall_history/<column> [N, 3], losses/<role> [N] (files written
                              before hold them as contact_dmax, contact_xi, contact_phi,
                              wall_dmax, wall_xi, wall_phi, diss_hyst, diss_fric, diss_roll:
                              read as the columns delta_max, xi, phi and the roles of the
                              normal, tangential and rolling law); with a glued floor also
                              state/glued_pos [G, 2], glued_radius [G]: its fixed disks, which
                              particles/all does not hold;
                              log: the stage's messages and progress lines (one string)
The H5MD metadata strings (author, creator, box boundary) are fixed-length, as H5MD 1.1
requires.
A run is written to '<name>.partial' and renamed when complete, so a file with the final
name is always a finished one. Only the holder of the output's lock (lock.py) touches these
files, and it creates them exclusively (never truncating an existing file). A checkpoint (checkpoint.py) is a copy of the partial file
with a granucol/checkpoint/ group added.

Format 2 files are written with HDF5 1.10 structures (checksummed metadata) and Fletcher-32
checksums on every dataset, and the config text's SHA-256 as an attribute, so that a
flipped bit or a truncation is reported instead of read (the log, a string dataset that
cannot carry a Fletcher-32 checksum, has its SHA-256 in the attribute granucol/log_sha256
instead). Format 1 files (granucol 0.1,
no checksums) are still read; older or newer formats are refused.
"""
from __future__ import annotations

import getpass
import hashlib
import json
import os
import shutil
from pathlib import Path

import h5py
import numpy as np

from granucol import __version__
from granucol.errors import GranucolError
from granucol.core.simulation import Energies, State
from granucol.kernels.model import model_of
from granucol.io.diskwrite import hdf5_write_guard

FORMAT = 2
READ_FORMATS = (1, 2)   # formats this version reads
LIBVER = ("v110", "v110")   # HDF5 1.10 file structures: checksummed metadata
BASE_ENERGIES = ("potential_energy", "kinetic_energy", "rotational_energy", "elastic_energy")
_BASE_FIELDS = ("potential", "kinetic", "rotational", "elastic")   # of Energies
LOSS_PREFIX = "dissipated_"        # the series of loss role r: dissipated_<r>
OPTIONAL_ENERGIES = ("dissipated_rolling",)   # added with rolling resistance
# files written before the loss roles: the normal law's loss under this name, whatever the law
LEGACY_NORMAL_LOSS = "dissipated_hysteresis"
# the State's history block and losses in files written before they were named blocks:
# dataset -> (block, column), or (block, i) for the loss of the i-th law (normal, tangential,
# rolling) of the file's model
LEGACY_STATE = {"contact_dmax": ("contact_history", "delta_max"),
                "contact_xi": ("contact_history", "xi"), "contact_phi": ("contact_history", "phi"),
                "wall_dmax": ("wall_history", "delta_max"), "wall_xi": ("wall_history", "xi"),
                "wall_phi": ("wall_history", "phi"), "diss_hyst": ("losses", 0),
                "diss_fric": ("losses", 1), "diss_roll": ("losses", 2)}
DEFAULT_ROLES = ("hysteresis", "friction", "rolling")   # of the default model


def energy_names(roles) -> tuple:
    """The energy series of a run whose model has the loss roles ``roles``."""
    return BASE_ENERGIES + tuple(LOSS_PREFIX + r for r in roles)


def loss_roles_of(parameters: dict) -> tuple:
    """The loss roles (normal, tangential, rolling law's) of the model of a run file's
    parameters; the default model's where a law is not registered in this process."""
    from types import SimpleNamespace
    try:
        return model_of(SimpleNamespace(**parameters)).loss_roles
    except ValueError:
        return DEFAULT_ROLES


def partial_path(path: Path) -> Path:
    return path.with_name(path.name + ".partial")


def config_digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _data(group, name, data):
    """A time-independent dataset with a Fletcher-32 checksum."""
    return group.create_dataset(name, data=data, fletcher32=True)


def _series(group, name, shape, dtype=float, unit=None):
    g = group.create_group(name)
    g.create_dataset("step", (0,), maxshape=(None,), dtype=np.int64, chunks=(256,), fletcher32=True)
    g.create_dataset("time", (0,), maxshape=(None,), dtype=float, chunks=(256,), fletcher32=True)
    g["time"].attrs["unit"] = "t*"
    v = g.create_dataset("value", (0,) + shape, maxshape=(None,) + shape, dtype=dtype,
                         chunks=(1,) + shape if shape else (256,), fletcher32=True)
    if unit:
        v.attrs["unit"] = unit
    return g


FRAME_BLOCK = 64   # frames the series grow by at once (trimmed to the frames written on close)
# A writer holds up to HELD_FRAMES frames (HELD_BYTES of them at most) in memory and writes
# them out together: each write of a dataset costs h5py about 0.15 ms whatever its size, and a
# frame touches 3 datasets (step, time, value) per energy and per disk array (about 5 ms a
# frame at N = 9621, one at a time). The held frames go to the file at a flush, a checkpoint and the end, so a
# checkpoint and a finished file hold every frame; only a killed run's .partial file lacks
# the frames since the last write.
HELD_FRAMES = 16
HELD_BYTES = 32e6


def _append(datasets, n, steps, times, values):
    """Frames n .. n + k - 1 of a series at once: its (step, time, value) datasets, opened
    once (RunWriter._bind: a lookup by name costs more than the write), grown FRAME_BLOCK
    frames at a time; steps, times: [k]; values: [k, ...]."""
    end = n + len(steps)
    for ds, v in zip(datasets, (steps, times, values)):
        if ds.shape[0] < end:
            ds.resize(end + FRAME_BLOCK, axis=0)
        ds[n:end] = v


def _trim(datasets, n):
    for ds in datasets:
        if ds.shape[0] != n:
            ds.resize(n, axis=0)


def _guarded(method):
    """A RunWriter method whose HDF5 writes may fail (a full disk): under hdf5_write_guard."""
    def guarded(self, *args, **kw):
        try:
            with hdf5_write_guard():
                return method(self, *args, **kw)
        except (OSError, RuntimeError):
            self.failed = True   # the file is not to be touched again (abandon)
            raise
    guarded.__doc__, guarded.__name__ = method.__doc__, method.__name__
    return guarded


class RunWriter:
    """Writes one run file (a prepared column or a collapse) as it goes, under the name
    '<name>.partial' until ``finish``. Every method that writes runs under
    diskwrite.hdf5_write_guard: a failed write raises OSError or RuntimeError and nothing
    else reaches stderr."""

    @_guarded
    def __init__(self, path: Path, stage: str, config_text: str, parameters: dict,
                 state: State, source_ids=None):
        self.path = Path(path)
        self.roles = tuple(state.losses)   # a Simulation's state: its model's loss roles
        self.tmp = partial_path(self.path)
        self.tmp.parent.mkdir(parents=True, exist_ok=True)
        self.tmp.unlink(missing_ok=True)   # a dead run's: the output's lock is ours (lock.py)
        self.f = h5py.File(self.tmp, "x", libver=LIBVER)   # never truncates a file in use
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
        _series(part, "position", (n, 2), unit="d")
        _series(part, "velocity", (n, 2), unit="d / t*")
        _series(part, "angular_velocity", (n,), unit="1 / t*")
        _data(part, "radius", state.radius).attrs["unit"] = "d"
        _data(part, "mass", state.mass).attrs["unit"] = "m (mass of a disk of diameter d)"
        _data(part, "id", np.arange(n, dtype=np.int64))
        _data(part, "stripe", state.stripe.astype(np.int32))
        if source_ids is not None:
            _data(part, "source_id", np.asarray(source_ids, dtype=np.int64)).attrs["description"] = \
                "each disk's id in the packing file the run started from"
        obs = f.create_group("observables")
        for name in energy_names(self.roles):
            _series(obs, name, (), unit="m g d")
        prm = f.create_group("parameters")
        prm.create_dataset("config", data=config_text)
        for k, v in parameters.items():
            prm.attrs[k] = v
        g = f.create_group("granucol")
        g.attrs["format"] = FORMAT
        g.attrs["stage"] = stage
        g.attrs["complete"] = False
        g.attrs["config_sha256"] = config_digest(config_text)
        self._bind()

    @classmethod
    def reopen(cls, source: Path, path: Path, config_text: str, roles: tuple) -> "RunWriter":
        """Continue a run from a checkpoint file ``source``: copy it to '<path>.partial' and
        open that for appending (the checkpoint group is dropped from the copy, and the
        config text is the one the run goes on with); ``roles``: the loss roles of the
        run's model (Simulation.model.loss_roles)."""
        self = cls.__new__(cls)
        self.path = Path(path)
        self.roles = tuple(roles)
        self.tmp = partial_path(self.path)
        self.tmp.unlink(missing_ok=True)
        copy_new(source, self.tmp)
        with hdf5_write_guard():
            self.f = h5py.File(self.tmp, "r+", libver=LIBVER)
            if "checkpoint" in self.f["granucol"]:
                del self.f["granucol/checkpoint"]
            del self.f["parameters/config"]
            self.f["parameters"].create_dataset("config", data=config_text)
            self.f["granucol"].attrs["config_sha256"] = config_digest(config_text)
            self._bind()
        return self

    def _bind(self):
        part = self.f["particles/all"]
        self.position = part["position"]
        self.velocity = part["velocity"]
        self.angular_velocity = part["angular_velocity"]
        obs = self.f["observables"]
        names = energy_names(self.roles)
        legacy = _legacy_normal_loss(obs, self.roles)
        if legacy:      # a checkpoint written before the loss roles: its series renamed
            obs.move(LEGACY_NORMAL_LOSS, legacy)
        for name in names:      # a checkpoint written before the series existed: zeros
            if name not in obs:
                g = _series(obs, name, (), unit="m g d")
                for key in ("step", "time"):
                    g[key].resize(obs["potential_energy/step"].shape[0], axis=0)
                    g[key][:] = obs[f"potential_energy/{key}"][()]
                g["value"].resize(g["step"].shape[0], axis=0)
        self.energy = {name: obs[name] for name in names}
        self._frame_series = [tuple(g[k] for k in ("step", "time", "value")) for g in
                              [self.position, self.velocity, self.angular_velocity]
                              + [self.energy[name] for name in names]]
        self._frames = int(self.position["step"].shape[0])   # frames in the file
        self._held = []   # frames not written yet: (step, time, [value of each series])
        frame_bytes = sum(8.0 * max(1, int(np.prod(value.shape[1:]))) for _, _, value in self._frame_series)
        self._hold = int(max(1, min(HELD_FRAMES, HELD_BYTES // frame_bytes)))

    @property
    def n_frames(self) -> int:
        return self._frames + len(self._held)

    def _write_held(self):
        """Write the frames held in memory to the file (one write per dataset)."""
        if not self._held:
            return
        steps = np.array([h[0] for h in self._held], dtype=np.int64)
        times = np.array([h[1] for h in self._held], dtype=float)
        for i, datasets in enumerate(self._frame_series):
            _append(datasets, self._frames, steps, times, np.array([h[2][i] for h in self._held]))
        self._frames += len(self._held)
        self._held = []

    def _close(self):
        """Write the held frames, trim the series to the frames written (so that the file on
        disk holds just those), then close."""
        self._write_held()
        for datasets in self._frame_series:
            _trim(datasets, self._frames)
        self.f.close()

    @_guarded
    def append_frame(self, state: State, energies: Energies):
        """One trajectory frame and one row of every energy: held in memory (copies), and
        written with the frames held before it once there are ``_hold`` of them (flush)."""
        values = ([state.pos.copy(), state.vel.copy(), state.omega.copy()]
                  + [getattr(energies, f) for f in _BASE_FIELDS]
                  + [energies.dissipated[r] for r in self.roles])
        self._held.append((int(state.step), float(state.time), values))
        if len(self._held) >= self._hold:
            self.flush()

    @_guarded
    def flush(self):
        """Write the held frames and flush the file."""
        self._write_held()
        self.f.flush()

    @_guarded
    def write_log(self, lines):
        """Store the stage's log (a list of text lines) as granucol/log (see write_log)."""
        write_log(self.f["granucol"], lines)

    @_guarded
    def suspend(self):
        """Close the partial file (a complete, consistent HDF5 file on disk, for copying)."""
        self._close()

    @_guarded
    def resume(self):
        """Open the partial file again after ``suspend``."""
        self.f = h5py.File(self.tmp, "r+", libver=LIBVER)
        self._bind()

    @_guarded
    def finish(self, state: State, results: dict):
        """Write the final state and results, close, flush the bytes to the disk (fsync) and
        move the file into place (then fsync its folder, so that the rename lasts too)."""
        g = self.f["granucol"]
        write_state(g, state)
        for k, v in results.items():
            g.attrs[k] = v
        g.attrs["complete"] = True
        self._close()
        fsync_path(self.tmp)
        os.replace(self.tmp, self.path)
        fsync_path(self.path.parent)

    failed = False   # a write failed: HDF5 can crash on any further access but the close

    def abandon(self, log_lines=None):
        """Close without moving into place (the .partial file stays for inspection, with the
        log when given and the file can still take it)."""
        try:
            if log_lines is not None and not self.failed:
                self.write_log(log_lines)
        except Exception:  # noqa: BLE001 - a full disk, ...: the log is not essential
            pass
        try:
            self.f.close() if self.failed else self._close()
        except Exception:  # noqa: BLE001 - closing after a failure
            pass


def fsync_path(path: Path):
    """Flush a file's (or a folder's) bytes to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    except OSError:   # some file systems cannot fsync a folder; the file's own fsync stands
        if not Path(path).is_dir():
            raise
    finally:
        os.close(fd)


HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def damage(path, checkpoint: bool = False):
    """None when ``path`` is a whole granucol run file (with ``checkpoint``: a whole
    checkpoint): it opens and every checksum and shape passes (RunFile); else the reason, one
    line. The one test of "done" that resume, the sweep and --list share."""
    try:
        RunFile(path, checkpoint=checkpoint).close()
    except GranucolError as exc:
        text = str(exc)
        return text[len(f"{path}: "):] if text.startswith(f"{path}: ") else text
    return None


def kind_of(path) -> str:
    """What a file at a run's output is: 'granucol' (a file granucol wrote: it opens as
    HDF5 with granucol's creator, whole or not), 'damaged' (an HDF5 signature, or empty, but
    it does not open: a truncated or corrupted file), 'foreign' (anything else: another
    program's HDF5 file, a text file, a folder, ...) or 'missing'."""
    path = Path(path)
    if not path.exists():
        return "missing"
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(HDF5_SIGNATURE))
    except OSError:
        return "foreign"
    if not head:
        return "damaged"
    if head != HDF5_SIGNATURE:
        return "foreign"
    try:
        f = h5py.File(path, "r")
    except Exception:  # noqa: BLE001 - h5py raises OSError, sometimes others
        return "damaged"
    try:
        try:
            creator = _plain(f["h5md/creator"].attrs["name"])
        except Exception:  # noqa: BLE001 - KeyError: not ours; OSError: a damaged header
            return "granucol" if "granucol" in f and "format" in f["granucol"].attrs else "foreign"
        return "granucol" if creator == "granucol" else "foreign"
    finally:
        f.close()


def set_aside(path) -> Path:
    """Move a damaged file out of the way to '<name>.damaged' (or '<name>.damaged.2', ...;
    never over an earlier one) and return where it went: damaged files are kept, never
    deleted."""
    path = Path(path)
    target = path.with_name(path.name + ".damaged")
    k = 1
    while target.exists():
        k += 1
        target = path.with_name(f"{path.name}.damaged.{k}")
    os.replace(path, target)
    return target


def copy_new(source: Path, target: Path):
    """Copy ``source`` to a new file ``target``; FileExistsError if ``target`` exists (so a
    copy never truncates a file another process has open)."""
    with open(source, "rb") as src, open(target, "xb") as dst:
        shutil.copyfileobj(src, dst, 1 << 20)


def write_log(group, lines):
    """The log (a list of text lines) as the string dataset ``log`` of ``group``, with its
    SHA-256 as the attribute ``log_sha256`` (a string dataset cannot carry a Fletcher-32
    checksum; the attribute sits in checksummed metadata)."""
    text = "\n".join(lines)
    if "log" in group:
        del group["log"]
    group.create_dataset("log", data=text)
    group.attrs["log_sha256"] = config_digest(text)


def _fixed_string_attr(obj, name: str, text: str):
    """A scalar fixed-length UTF-8 string attribute (h5py's default for str is variable-length)."""
    data = text.encode("utf-8") or b" "
    obj.attrs.create(name, data, dtype=h5py.string_dtype("utf-8", len(data)))


def _author() -> str:
    try:
        return getpass.getuser()
    except Exception:  # noqa: BLE001 - no user name on some systems
        return "unknown"


def _legacy_normal_loss(obs, roles):
    """The name under which the normal law's loss series of a file written before the loss
    roles (LEGACY_NORMAL_LOSS) is read: dissipated_<the normal law's role> (obs: a group or a
    dict of series, roles the model's loss roles); None for a file of the current layout or
    a normal law whose role is hysteresis."""
    name = LOSS_PREFIX + roles[0]
    if name in obs or LEGACY_NORMAL_LOSS not in obs or LEGACY_NORMAL_LOSS in energy_names(roles):
        return None
    return name


def write_state(group, state: State):
    """The State as the group ``state`` of ``group`` (replacing one there): its arrays as
    datasets, its named blocks (State.BLOCKS) as groups of one dataset per name."""
    if "state" in group:
        del group["state"]
    s = group.create_group("state")
    for name in State.ARRAYS:
        _data(s, name, getattr(state, name))
    if state.sleep.any():   # run.sleep's counts (a run without it: none, read as zeros)
        _data(s, "sleep", state.sleep)
    for block in State.BLOCKS:
        g = s.create_group(block)
        for name, values in getattr(state, block).items():
            _data(g, name, values)
    s.attrs["side_walls"] = bool(state.side_walls)
    s.attrs["half_width"] = float(state.half_width)
    s.attrs["step"] = int(state.step)
    s.attrs["time"] = float(state.time)
    s.attrs["forces_valid"] = bool(state.forces_valid)
    if state.ref_pos is not None:
        _data(s, "ref_pos", state.ref_pos).attrs["unit"] = "d"
    if state.n_glued:   # the glued floor (files without it: a flat floor)
        _data(s, "glued_pos", state.glued_pos).attrs["unit"] = "d"
        _data(s, "glued_radius", state.glued_radius).attrs["unit"] = "d"
        s.attrs["floor_top"] = float(state.floor_top)


def read_state(group, roles=DEFAULT_ROLES) -> State:
    """The State of the group ``state`` of ``group``; ``roles``: the loss roles of the file's
    model, under which a file written before the named blocks has its losses read
    (LEGACY_STATE)."""
    s = group["state"]
    kw = {name: s[name][()] for name in State.ARRAYS}
    for block in State.BLOCKS:
        kw[block] = {name: ds[()] for name, ds in s[block].items()} if block in s else {}
    for name, (block, column) in LEGACY_STATE.items():
        if name in s:
            kw[block][roles[column] if block == "losses" else column] = s[name][()]
    if "ref_pos" in s:
        kw["ref_pos"] = s["ref_pos"][()]
    if "sleep" in s:
        kw["sleep"] = s["sleep"][()]
    if "glued_pos" in s:
        kw.update(glued_pos=s["glued_pos"][()], glued_radius=s["glued_radius"][()],
                  floor_top=float(s.attrs["floor_top"]))
    return State(**kw, side_walls=bool(s.attrs["side_walls"]),
                 half_width=float(s.attrs["half_width"]), step=int(s.attrs["step"]),
                 time=float(s.attrs["time"]), forces_valid=bool(s.attrs["forces_valid"]))


class RunFile:
    """Read access to a finished run file, or with ``checkpoint=True`` to a checkpoint;
    raises GranucolError for anything else: missing, not HDF5, foreign, a format this
    version does not read, unfinished, or damaged (truncated, a checksum that does not
    match, datasets missing or of the wrong shape)."""

    def __init__(self, path, checkpoint: bool = False):
        self.path = Path(path)
        self.checkpoint = checkpoint
        if not self.path.exists():
            hint = ""
            if partial_path(self.path).exists():
                hint = f" (an unfinished '{partial_path(self.path).name}' is beside it)"
            raise GranucolError(f"{self.path}: no such run file{hint}")
        try:
            self.f = h5py.File(self.path, "r")
        except Exception as exc:  # noqa: BLE001 - h5py raises OSError, sometimes others
            raise GranucolError(_not_hdf5(self.path, exc)) from None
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
        except KeyError:
            raise GranucolError(f"{self.path}: not a granucol run file (no h5md/creator or granucol/ group)") from None
        except Exception as exc:  # noqa: BLE001 - a checksum that does not match, ...
            raise GranucolError(f"{self.path}: damaged file ({_short(exc)})") from None
        if creator != "granucol":
            raise GranucolError(f"{self.path}: written by '{creator}', not granucol")
        if fmt > FORMAT:
            raise GranucolError(f"{self.path}: file format {fmt} is newer than this granucol ({FORMAT}); upgrade granucol")
        if fmt not in READ_FORMATS or (self.checkpoint and fmt != FORMAT):
            raise GranucolError(f"{self.path}: file format {fmt} is older than this granucol reads "
                                f"({FORMAT}); run it again with this version")
        self.format = fmt
        if self.checkpoint:
            g = f["granucol"].get("checkpoint")
            if g is None or not bool(g.attrs.get("complete", False)):
                raise GranucolError(f"{self.path}: not a complete checkpoint")
        elif not bool(f["granucol"].attrs.get("complete", False)):
            raise GranucolError(f"{self.path}: the run did not finish (no final state)")
        try:
            self._verify()
        except GranucolError:
            raise
        except Exception as exc:  # noqa: BLE001 - whatever HDF5 says about a damaged file
            raise GranucolError(f"{self.path}: damaged file ({_short(exc)})") from None

    def _verify(self):
        """Read every dataset and attribute once (checksums) and check the layout."""
        f = self.f
        bad = []

        def visit(name, obj):
            for k in obj.attrs:
                obj.attrs[k]
            if isinstance(obj, h5py.Dataset):
                obj[()]
        f.visititems(visit)
        part = f["particles/all"]
        n = part["radius"].shape[0]
        frames = part["position/step"].shape[0]
        want = {"particles/all/mass": (n,), "particles/all/stripe": (n,), "particles/all/id": (n,),
                "particles/all/position/value": (frames, n, 2),
                "particles/all/velocity/value": (frames, n, 2),
                "particles/all/angular_velocity/value": (frames, n)}
        for series in ["particles/all/" + k for k in ("position", "velocity", "angular_velocity")] + \
                      ["observables/" + k for k in self._energy_names()]:
            want[series + "/step"] = want[series + "/time"] = (frames,)
        for k in self._energy_names():
            want[f"observables/{k}/value"] = (frames,)
        g = self._state_group()
        k = g["state/contact_keys"].shape if "state/contact_keys" in g else None
        stored = []     # the state's datasets (those of its blocks as block/name)
        if "state" in g:
            g["state"].visititems(lambda name, obj: stored.append(name)
                                  if isinstance(obj, h5py.Dataset) else None)
        for name in set(State.ARRAYS) | set(stored):
            if not name.startswith("glued_"):
                want[f"{g.name}/state/{name}"] = _state_shape(name, n, k)
        if f"{g.name}/state/glued_pos" in f:
            n_glued = f[f"{g.name}/state/glued_radius"].shape[0]
            want[f"{g.name}/state/glued_pos"] = (n_glued, 2)
        for key, shape in want.items():
            if key not in f:
                bad.append(f"{key} missing")
            elif shape is not None and f[key].shape != shape:
                bad.append(f"{key} has shape {f[key].shape}, expected {shape}")
        if frames == 0:
            bad.append("no frames")
        if self.format >= 2 and f["granucol"].attrs.get("config_sha256") != config_digest(self.config_text):
            bad.append("the config text does not match its checksum")
        if self.format >= 2 and "log" in f["granucol"] and \
                _plain(f["granucol"].attrs.get("log_sha256")) != hashlib.sha256(self._log_bytes()).hexdigest():
            bad.append("the log does not match its checksum")
        if not bad:
            st = self.state()
            if st.n != n:
                bad.append(f"the state has {st.n} disks, the file {n}")
        if bad:
            raise GranucolError(f"{self.path}: damaged file ({'; '.join(bad[:3])})")

    def _state_group(self):
        return self.f["granucol/checkpoint"] if self.checkpoint else self.f["granucol"]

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

    def config(self):
        """The Config the run was made with (its stored config text, read as a config file
        at this path)."""
        from granucol.core.config import config_from_text
        return config_from_text(self.config_text, source=str(self.path))

    def glued(self) -> tuple[np.ndarray, np.ndarray]:
        """The glued floor's fixed disks (pos [G, 2], radius [G], d); empty for a flat floor
        and for files written before the glued floor existed."""
        s = self._state_group()["state"]
        if "glued_pos" not in s:
            return np.zeros((0, 2)), np.zeros(0)
        return s["glued_pos"][()], s["glued_radius"][()]

    @property
    def floor_top(self) -> float:
        """y_top (d): the height every reported height is measured from (0: flat floor)."""
        return float(self.parameters.get("floor_top", 0.0))

    @property
    def loss_roles(self) -> tuple:
        """The loss roles of the run's model (loss_roles_of its parameters)."""
        return loss_roles_of(self.parameters)

    def state(self) -> State:
        """The final state (of a checkpoint: the state at the checkpoint)."""
        try:
            return read_state(self._state_group(), self.loss_roles)
        except Exception as exc:  # noqa: BLE001 - KeyError, OSError, ValueError from h5py
            raise GranucolError(f"{self.path}: damaged state ({_short(exc)})") from None

    @property
    def checkpoint_attrs(self) -> dict:
        return {k: _plain(v) for k, v in self.f["granucol/checkpoint"].attrs.items()}

    def _log_bytes(self) -> bytes:
        v = self.f["granucol/log"][()]
        return v if isinstance(v, bytes) else str(v).encode()

    def log(self) -> list:
        """The stage's stored log lines ([] for files written before logs were kept; of a
        checkpoint: the log up to the checkpoint)."""
        if "log" not in self.f["granucol"]:
            return []
        try:
            text = self._log_bytes().decode()
        except Exception as exc:  # noqa: BLE001 - UnicodeDecodeError, OSError from h5py
            raise GranucolError(f"{self.path}: damaged log ({_short(exc)})") from None
        return text.split("\n") if text else []

    def state_digest(self) -> str:
        """SHA-256 of the final state (of a checkpoint: its state), every array of it by name
        (a block's as block/name) in file order: two runs that end bit for bit alike have the
        same digest (files written before the named blocks name their arrays otherwise:
        LEGACY_STATE)."""
        h = hashlib.sha256()
        s = self._state_group()["state"]
        names = []
        s.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
        for name in sorted(names):
            h.update(name.encode())
            h.update(np.ascontiguousarray(s[name][()]).tobytes())
        return h.hexdigest()

    def timing(self):
        """The stage's time breakdown (core/timing.breakdown: seconds per section, rate), or
        None for files written before it was recorded."""
        text = self.f["granucol"].attrs.get("timing")
        if text is None:
            return None
        try:
            return json.loads(_plain(text))
        except ValueError:
            raise GranucolError(f"{self.path}: damaged file (the time breakdown does not read)") from None

    def energies(self) -> dict:
        """{'time': [F], name: [F] ...} of every energy series (m g d): BASE_ENERGIES, then
        dissipated_<role> of each loss role of the run's model in the order of its laws (of a
        file written before the loss roles: its LEGACY_NORMAL_LOSS under the normal law's
        role; OPTIONAL_ENERGIES that it lacks as zeros), then any other loss series it holds."""
        obs = self.f["observables"]
        out = {"time": obs[BASE_ENERGIES[0]]["time"][()]}
        for name in BASE_ENERGIES:
            out[name] = obs[name]["value"][()]
        stored = {name: obs[name]["value"][()] for name in self._energy_names()[len(BASE_ENERGIES):]}
        roles = self.loss_roles
        legacy = _legacy_normal_loss(stored, roles)
        if legacy:
            stored[legacy] = stored.pop(LEGACY_NORMAL_LOSS)
        for name in energy_names(roles)[len(BASE_ENERGIES):]:
            if name in stored:
                out[name] = stored.pop(name)
            elif name in OPTIONAL_ENERGIES:
                out[name] = np.zeros(out["time"].size)
        out.update(stored)
        return out

    def _energy_names(self) -> tuple:
        """The energy series this file holds: BASE_ENERGIES, which it must, and its loss
        series (dissipated_*, in file order)."""
        obs = self.f["observables"]
        return BASE_ENERGIES + tuple(k for k in obs if k.startswith(LOSS_PREFIX))

    def frame_times(self) -> np.ndarray:
        return self.f["particles/all/position/time"][()]

    def frame(self, index: int) -> dict:
        p = self.f["particles/all"]
        return {"time": float(p["position/time"][index]), "pos": p["position/value"][index],
                "vel": p["velocity/value"][index], "omega": p["angular_velocity/value"][index],
                "radius": p["radius"][()], "stripe": p["stripe"][()], "mass": p["mass"][()]}


def _state_shape(name: str, n: int, k) -> tuple:
    """The shape a dataset of a stored State must have (name as in the state group; k the
    shape of contact_keys): [N, 2] vectors, [K] disk-disk rows (contact_*), [N, 3] wall
    history (wall_*), [N, 4] sleep, else [N]."""
    if name in ("pos", "vel", "force", "ref_pos"):
        return (n, 2)
    if name == "sleep":
        return (n, 4)
    if name.startswith("contact_"):
        return k
    if name.startswith("wall_"):
        return (n, 3)
    return (n,)


def _not_hdf5(path: Path, exc) -> str:
    """The message for a file h5py cannot open: a config given instead of its run file is
    named as such, with the commands to use; anything else is not a readable HDF5 file."""
    try:
        from granucol.core.config import tomllib
        head = path.read_bytes()[:1 << 20]
        data = tomllib.loads(head.decode("utf-8")) if path.suffix == ".toml" or b"[" in head[:4096] else None
    except Exception:  # noqa: BLE001 - not text, not TOML: not a config
        data = None
    if data is not None and (path.suffix == ".toml" or data):
        from granucol.core.config import Config, TABLES
        if "sweep" in data and "axes" in data:
            return (f"{path}: a sweep file, not a run file; run it with 'granucol sweep {path}' "
                    f"(its results.json and members/*.h5 are what to analyze)")
        if path.suffix == ".toml" or set(data) <= set(TABLES):
            out = (data.get("run") or {}).get("output", Config().run.output)
            run = path.parent / out if isinstance(out, str) else path.with_suffix(".h5")
            if run.exists():
                return f"{path}: a config file, not a run file; its run file is {run}: give that"
            return (f"{path}: a config file, not a run file; run 'granucol collapse {path}', "
                    f"then give its run file {run}")
    return f"{path}: not a readable HDF5 file ({_short(exc)})"


def _short(exc) -> str:
    """The first line of an exception's message (HDF5 messages can be long)."""
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:200]


def _plain(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v

