"""Checkpoints: everything a stage needs to continue exactly where it stopped.

A checkpoint '<run file>.checkpoint' is a copy of the stage's '.partial' run file (the
trajectory and energy frames written so far) with a group ``granucol/checkpoint/`` added:
``state/`` (the whole State: positions, velocities, angular velocities, forces and torques,
floor/wall and disk-disk contact history with pair keys, tangential springs and maximum
overlaps, cumulative losses, step, time) and the attributes ``stage`` (prepare/collapse),
``memo`` (JSON of the stage's decision bookkeeping: the previous rest-check height, the
previous arrest check, reference energies, ...), ``rng`` (JSON of the numpy bit generator
state), ``n_frames``, ``step``, ``time`` and, written last, ``complete``. The stage's log so
far (progress.Reporter lines) is stored as ``granucol/log`` of the copy, where a finished
run file keeps it; a resumed stage continues it.

Writing: the partial file is closed (its bytes are then a consistent HDF5 file), copied to
'<checkpoint>.tmp', the checkpoint group is added, the file is fsync'ed and renamed over the
previous checkpoint. At every moment the previous or the new checkpoint is complete on disk.

Testing hook: GRANUCOL_TEST_CRASH_CHECKPOINT="K:phase" makes the process SIGKILL itself
during the K-th checkpoint write (1-based) of a stage, at phase ``copy`` (frames copied, no state yet),
``state`` (state written, file still open) or ``rename`` (complete, before the rename).
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
from dataclasses import dataclass
from pathlib import Path

import h5py

from granucol.core.config import Config, config_differences
from granucol.errors import GranucolError, SimulationError
from granucol.io.diskwrite import hdf5_write_guard, write_failure
from granucol.io.runfile import LIBVER, RunFile, RunWriter, copy_new, fsync_path, write_log, write_state
from granucol.core.simulation import State

CRASH_ENV = "GRANUCOL_TEST_CRASH_CHECKPOINT"


def checkpoint_path(run_path: Path) -> Path:
    run_path = Path(run_path)
    return run_path.with_name(run_path.name + ".checkpoint")


def _tmp(path: Path) -> Path:
    return path.with_name(path.name + ".tmp")


class Checkpointer:
    """Writes the checkpoints of one stage to ``path``."""

    def __init__(self, path: Path, stage: str):
        self.path, self.stage = Path(path), stage
        self.count = 0          # checkpoints written by this process
        self.last_time = None   # t* of the newest complete checkpoint (this process)
        crash = os.environ.get(CRASH_ENV, "")
        self._crash = None
        if crash:
            k, _, phase = crash.partition(":")
            self._crash = (int(k), phase or "state")

    def _hook(self, phase: str):
        if self._crash and self._crash == (self.count + 1, phase):
            os.kill(os.getpid(), signal.SIGKILL)

    def write(self, writer: RunWriter, state: State, memo: "ResumeState", rng_state: dict,
              log_lines=None):
        """Write a checkpoint of ``state`` (a Simulation.snapshot), the stage's memo and its
        log lines. Raises SimulationError when the file cannot be written (the previous one
        is kept)."""
        tmp = _tmp(self.path)
        writer.suspend()
        try:
            with hdf5_write_guard():
                self._write(tmp, writer, state, memo, rng_state, log_lines)
        except (OSError, RuntimeError) as exc:   # h5py raises either for a failed write
            tmp.unlink(missing_ok=True)
            raise SimulationError(f"{self.path}: cannot write the checkpoint ({write_failure(exc, self.path)})") from None
        finally:
            writer.resume()
        self.count += 1
        self.last_time = state.time

    def _write(self, tmp: Path, writer: RunWriter, state: State, memo, rng_state, log_lines):
        tmp.unlink(missing_ok=True)   # a dead attempt's: the output's lock is ours
        copy_new(writer.tmp, tmp)
        self._hook("copy")
        with h5py.File(tmp, "r+", libver=LIBVER) as f:
            if log_lines is not None:
                write_log(f["granucol"], log_lines)
            g = f["granucol"].create_group("checkpoint")
            write_state(g, state)
            g.attrs["stage"] = self.stage
            g.attrs["memo"] = memo.to_json()
            g.attrs["rng"] = json.dumps(rng_state)
            g.attrs["n_frames"] = writer_frames(f)
            g.attrs["step"] = int(state.step)
            g.attrs["time"] = float(state.time)
            f.flush()
            self._hook("state")
            g.attrs["complete"] = True
        fsync_path(tmp)
        self._hook("rename")
        os.replace(tmp, self.path)
        fsync_path(self.path.parent)

    def discard(self):
        """Remove the checkpoint and any unfinished temporary (the run is complete)."""
        self.path.unlink(missing_ok=True)
        _tmp(self.path).unlink(missing_ok=True)


def writer_frames(f) -> int:
    return int(f["particles/all/position/step"].shape[0])


@dataclass
class ResumeState:
    """The stage's decision bookkeeping that a checkpoint keeps (JSON attribute ``memo``):
    with the State and the RNG, everything a resumed stage needs to take every decision the
    uninterrupted run would have taken."""
    wall_seconds: float = 0.0          # wall clock of earlier processes (s)
    rebuilds: int = 0                  # neighbour-list rebuilds so far
    e_ref: float = None                # the Guard's reference energy (m g d), set at the start
    max_overlap: tuple = (0.0, 0.0)    # the run's peak overlap so far (of the smaller radius, d)
    height: float = math.inf           # prepare: the column height at the previous rest check (d)
    dep: dict = None                   # collapse: the deposit at the previous arrest check
    time: float = 0.0                  # collapse: t* of that check
    arrest_time: float = math.nan      # collapse: t* of arrest (nan until arrested)
    quiet_checks: int = 0              # collapse: consecutive quiet arrest-check intervals so far
    quiet_start: float = math.nan      # collapse: t* of the check that began them
    e_start_potential: float = math.nan   # collapse: potential energy at t* = 0 (m g d)
    timing: dict = None                # wall seconds per section so far (core/timing.Timer.as_record)

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self))

    @classmethod
    def from_json(cls, text: str, where) -> "ResumeState":
        data = json.loads(text)
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise GranucolError(f"{where}: damaged checkpoint (unknown bookkeeping {', '.join(unknown)})")
        if "max_overlap" in data:
            data["max_overlap"] = tuple(data["max_overlap"])
        return cls(**data)


@dataclass
class Resumed:
    """What a stage continues from."""
    path: Path
    state: State
    memo: ResumeState
    rng_state: dict
    parameters: dict
    n_frames: int
    log: list     # the stage's log lines up to the checkpoint


def load(path: Path, stage: str, cfg: Config) -> Resumed:
    """Read and check the checkpoint at ``path`` for ``stage`` of ``cfg``; GranucolError when
    it is damaged, foreign, of another stage or made with a different config."""
    _tmp(path).unlink(missing_ok=True)   # an interrupted write; the previous one is complete
    try:
        ck = RunFile(path, checkpoint=True)
    except GranucolError as exc:
        raise GranucolError(f"{exc}; start again with --overwrite (drops it)") from None
    with ck:
        attrs = ck.checkpoint_attrs
        if attrs.get("stage") != stage:
            raise GranucolError(f"{path}: a checkpoint of stage '{attrs.get('stage')}', expected '{stage}'")
        # refused as stages._load_prepared refuses a prepared file: the same two tests, on
        # another file, with another remedy in the message
        diff = config_differences(ck.config(), cfg, "resume")
        if diff:
            raise GranucolError(
                f"{path}: the checkpoint was made with a different config ({', '.join(diff)} differ); "
                f"restore them, or start again with --overwrite")
        try:
            memo, rng_state = ResumeState.from_json(attrs["memo"], path), json.loads(attrs["rng"])
        except (KeyError, ValueError, TypeError) as exc:
            raise GranucolError(f"{path}: damaged checkpoint ({exc})") from None
        state = ck.state()
        if int(attrs["n_frames"]) != writer_frames(ck.f) or state.step != int(attrs["step"]):
            raise GranucolError(f"{path}: damaged checkpoint (frame count or step does not match)")
        return Resumed(path=Path(path), state=state, memo=memo, rng_state=rng_state,
                       parameters=ck.parameters, n_frames=int(attrs["n_frames"]), log=ck.log())
