"""The two stages of a study: prepare (settle a column between walls) and collapse.

Each stage builds a Simulation, steps it between events (frames, rest/arrest checks,
progress) and writes one run file. A progress.Reporter shows progress and keeps the stage's
log, stored in the run file (granucol/log), in every checkpoint and in a failed run's
.partial file; a resumed stage continues the log of its checkpoint. Stop criteria:

* prepared (at rest): at a check every ``prepare.check_interval``, the mean kinetic energy
  (translational + rotational) per disk is below ``prepare.rest_kinetic_energy`` and the
  column height changed by less than ``prepare.rest_height_change`` since the last check.
* arrested: checks every ``run.arrest_window``; an interval between two checks is quiet
  (analysis.quiet_interval) when the deposit (the largest connected cluster of resting
  disks, see analysis.py) has a mean kinetic energy per disk below
  ``run.arrest_kinetic_energy``, its centre height, spread and left and right extents each
  changed by less than ``run.arrest_extent_change``, at most max(1, N/1000) disks joined or
  left it (its members, not their count: a flank whose disks stop and start swaps members
  at a steady count; a member stays one while slower than analysis.HOLD_SPEED, twice the
  speed at which a disk joins, so that disks rocking at the threshold do not count), at most
  max(1, ``run.arrest_max_creeping`` N) disks still move while they touch it (a creeping
  flank), and it holds at least ``run.arrest_min_deposit`` (default half) of the
  disks (else a few disks resting for a moment early in the collapse would pass). The run
  is arrested after ``run.arrest_checks`` (3) consecutive quiet intervals, at the check that
  began them (one quiet interval can be a creeping flank pausing). Loose disks do not hold
  the run open; those still moving while they touch the deposit (a creeping flank: the pile,
  analysis.pile_mask, beyond the deposit) are logged at each check and reported at the end.
  Otherwise the run ends at ``run.max_time``.

Structure: a stage (``_Prepare``, ``_Collapse``) declares its output, its starting state,
its checks and step limit, and what it writes at the end; one driver, ``run_stage``, owns
everything they share: the checks before any work, the session (signals, the run writer,
checkpoints, the blow-up ``Guard``), resume, and the finished file moved into place and read
back. ``prepare`` and ``collapse`` take the output's lock (lock.py) and call the driver.

Runs that survive (see checkpoint.py): a stage writes a checkpoint every
``run.checkpoint_interval`` t* and/or ``run.checkpoint_wall_seconds`` of wall clock, and on
SIGINT/SIGTERM (then exits, saying how to resume); ``resume=True`` continues from the last
checkpoint and ends bit-identical to an uninterrupted run: every decision a stage takes is
either a function of the step or kept in its checkpoint.ResumeState, which checkpoints save;
whether a checkpoint may be continued is config.config_differences(..., "resume").
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import shutil
import signal
import tempfile
import time as _time
from pathlib import Path

import numpy as np

from granucol.analysis import deposit as analysis
from granucol.io import checkpoint, diskwrite
from granucol.io.checkpoint import Checkpointer, ResumeState, checkpoint_path
from granucol.core.config import Config, config_differences, config_warnings
from granucol.errors import BlowUp, GranucolError, Interrupted, SimulationError
from granucol.io.lock import OutputLock
from granucol.core.floor import floor_record, row_for
from granucol.core.model import MAX_OVERLAP, column_geometry, model_parameters, si_scales
from granucol.core.progress import Reporter
from granucol.core.timing import Timer, breakdown, format_breakdown
from granucol.io.runfile import BASE_ENERGIES, RunFile, RunWriter, damage, kind_of, set_aside
from granucol.core.simulation import LOSS_SLOTS, Simulation, State, estimated_bytes, estimated_pairs
from granucol.kernels.model import model_of

ENERGY_MARGIN = 0.05   # fraction of the energy above the floor that kinetic energy may exceed


def place_disks(n: int, half_width: float, size_spread: float, pitch: float, rng):
    """Random non-overlapping placement between x = -R0 and R0 above the floor.

    Diameters uniform in [1-s, 1+s]. The region is cut into a grid of cells at least
    pitch * d_max on a side, bottom rows first; each disk sits at a uniformly random position
    wholly inside its own cell (the cells of the top row are a random subset).
    Returns pos [N, 2], radius [N] (units of d).
    """
    diam = 1.0 + size_spread * (2.0 * rng.random(n) - 1.0)
    dmax = 1.0 + size_spread
    ncols = max(int(2.0 * half_width / (pitch * dmax)), 1)
    px = 2.0 * half_width / ncols
    py = pitch * dmax
    full = (n // ncols) * ncols
    cells = np.concatenate([np.arange(full),
                            full + np.sort(rng.choice(ncols, n - full, replace=False))])
    cx, cy = cells % ncols, cells // ncols
    x = -half_width + (cx + 0.5) * px + (rng.random(n) - 0.5) * (px - diam)
    y = (cy + 0.5) * py + (rng.random(n) - 0.5) * (py - diam)
    return np.column_stack([x, y]), 0.5 * diam


def _foreign(out: Path) -> GranucolError:
    return GranucolError(f"{out}: a file granucol did not write is in the way (not a granucol run "
                         f"file); move it away or set run.output to another path (--overwrite "
                         f"replaces only granucol's own files)")


def _preflight(cfg: Config, out: Path, overwrite: bool, resume: bool, what: str, command: str):
    """Checks made before any work: existing files (a foreign file is never replaced), an
    unfinished run, a writable place."""
    ck = checkpoint_path(out)
    if out.is_file():
        if kind_of(out) == "foreign":
            raise _foreign(out)
        why = None if overwrite or resume else damage(out)
        if why:
            raise GranucolError(f"{out}: a damaged run file is in the way ({why}); "
                                f"'granucol {command} {cfg.source or '<config>'} --resume' moves it "
                                f"aside and continues, --overwrite replaces it")
        if not overwrite and not resume:
            raise GranucolError(f"{out}: {what} exists already; pass --overwrite to replace it")
    if ck.exists() and not overwrite and not resume:
        raise GranucolError(f"{ck}: an unfinished run's checkpoint exists; continue it with "
                            f"'granucol {command} {cfg.source} --resume' or pass --overwrite to start again")
    try:
        if out.is_dir():
            raise IsADirectoryError(21, "Is a directory")
        out.parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".probe", dir=out.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise _unwritable(cfg, out, exc) from None
    if overwrite and not resume:
        Checkpointer(ck, "").discard()


def _unwritable(cfg: Config, out: Path, exc: OSError) -> GranucolError:
    """The refusal of an output that cannot be written, naming the config and its key."""
    where = f"{cfg.source}: run.output = {cfg.run.output!r}" if cfg.source else f"run.output = {cfg.run.output!r}"
    why = exc.strerror or str(exc)
    blocker = next((p for p in out.parents if p.exists() and not p.is_dir()), None)
    if blocker is not None:
        why = f"{blocker} is a file, not a folder"
    return GranucolError(f"{where}: cannot write {out} ({why}); change run.output or the "
                         f"folder's permissions")


def _available_memory() -> float:
    """Bytes of memory this machine can give a new allocation (MemAvailable; else all of it)."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return math.inf


FRAME_SERIES = 5   # doubles per disk in a frame: position (2), velocity (2), angular velocity


def _check_resources(cfg: Config, n: int, out: Path, prefix: str, interval: float, max_time: float):
    """Refuse, before anything is allocated, a run whose neighbour lists cannot fit in the
    memory this machine has, or whose run file could outgrow the free disk space by its
    max_time (frames every ``interval`` t*), naming the keys that drive each."""
    where = f"{cfg.source}: " if cfg.source else ""
    need = estimated_bytes(n, cfg.material.size_spread, cfg.run.neighbor_skin)
    have = _available_memory()
    if need > have:
        raise GranucolError(
            f"{where}run.neighbor_skin = {cfg.run.neighbor_skin!r}: {n} disks would need about "
            f"{need / 1e9:.3g} GB for their neighbour lists (about "
            f"{estimated_pairs(n, cfg.material.size_spread, cfg.run.neighbor_skin):.3g} pairs), more "
            f"than the {have / 1e9:.3g} GB available; use a skin of a fraction of a disk (default {Config().run.neighbor_skin:g}) "
            f"or fewer disks")
    frames = math.floor(max_time / interval) + 2
    size = frames * (FRAME_SERIES * 8.0 * n + (len(BASE_ENERGIES) + len(LOSS_SLOTS)) * 24.0)
    try:
        free = float(shutil.disk_usage(out.parent if out.parent.exists() else Path.cwd()).free)
    except OSError:
        return
    if size > free:
        raise GranucolError(
            f"{where}{prefix}.output_interval = {interval!r}: by {prefix}.max_time = {max_time:g} t* the "
            f"run file could hold {frames} frames of {n} disks, about {size / 1e9:.3g} GB, more than "
            f"the {free / 1e9:.3g} GB free at {out.parent}; raise {prefix}.output_interval or lower "
            f"{prefix}.max_time (runs stop at arrest, often before it)")


class _Signals:
    """While active, SIGINT and SIGTERM only set ``signum``; the Stepper then finishes the
    steps under way, writes a checkpoint and stops."""

    def __enter__(self):
        self.signum, self._old = None, {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handle)
            except ValueError:   # not the main thread: leave signals alone
                pass
        return self

    def _handle(self, signum, frame):
        self.signum = signum

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)


class Guard:
    """Stops a run whose numbers went bad, with what went wrong and what to change.

    Checked after every batch of steps (at most 0.25 t*): (1) every position, velocity,
    angular velocity, force and torque finite; (2) no live contact deeper (over its life)
    than MAX_OVERLAP = 0.2 of the smaller radius (of the disk's radius against floor/walls);
    (3) kinetic energy (translational + rotational) at most what gravity can supply: the
    mechanical energy at the start of the stage (potential + kinetic + elastic) minus the
    potential energy now, plus ENERGY_MARGIN = 5 % of the start energy above the floor.
    """

    def __init__(self, sim: Simulation, cfg: Config, e_ref: float = None):
        self.sim, self.cfg = sim, cfg
        s = sim.state
        e = sim.energies()
        self.e_ref = (e.potential + e.kinetic + e.rotational + e.elastic) if e_ref is None else e_ref
        self.e_floor = float(np.sum(s.mass * sim.params.gravity * s.radius))
        self.peak = (0.0, 0.0)   # largest overlap seen: (of the smaller radius, in d)

    def check(self):
        s, cfg = self.sim.state, self.cfg
        advice = (f"lower run.dt_fraction (now {cfg.run.dt_fraction:g}) or raise contact.stiffness "
                  f"(now {cfg.contact.stiffness:g})")
        for name in ("pos", "vel", "omega", "force", "torque"):
            if not np.isfinite(getattr(s, name)).all():
                raise BlowUp(f"the run blew up at t* = {s.time:.3f} (non-finite {name}): {advice}")
        frac, i, j = self.sim.max_overlap()
        if frac > self.peak[0]:
            r = s.radius[i] if j < 0 else min(s.radius[i], self.sim.radius_of(j))
            self.peak = (float(frac), float(frac * r))
        if not frac <= MAX_OVERLAP:
            other = (f"disk {j}" if 0 <= j < s.n else f"glued floor disk {j - s.n}" if j >= 0
                     else "the floor or a wall")
            raise BlowUp(f"at t* = {s.time:.3f} disk {i} and {other} overlap by {frac:.2f} of the "
                         f"radius, more than {MAX_OVERLAP:g}: the contacts are too soft for the load or "
                         f"the steps too long: {advice}")
        e = self.sim.energies()
        kinetic = e.kinetic + e.rotational
        supply = self.e_ref - e.potential + ENERGY_MARGIN * (self.e_ref - self.e_floor)
        if not kinetic <= supply:
            raise BlowUp(f"at t* = {s.time:.3f} the kinetic energy {kinetic:.4g} m g d exceeds what "
                         f"gravity can supply ({supply:.4g} m g d): the integration is unstable: {advice}")


class Stepper:
    """Runs a Simulation to a step limit, calling event handlers at fixed step intervals,
    checking it with a Guard, writing checkpoints and telling a progress.Reporter after
    every batch of steps."""

    def __init__(self, sim: Simulation, reporter: Reporter, guard: Guard = None,
                 session: "_Session" = None):
        self.sim, self.reporter = sim, reporter
        self.guard, self.session = guard, session
        self.events = []   # [interval_steps, handler, timing section]
        self.started = _time.perf_counter()

    def every(self, interval_time: float, handler, section: str = "checks"):
        steps = max(int(round(interval_time / self.sim.params.dt)), 1)
        self.events.append((steps, handler, section))

    def run(self, max_steps: int) -> bool:
        """Step until a handler returns True (-> True) or max_steps (-> False)."""
        sim = self.sim
        st = sim.state
        progress_steps = max(int(round(0.25 / sim.params.dt)), 1)
        ses = self.session
        ck_steps = ses.checkpoint_steps if ses else 0
        while st.step < max_steps:
            intervals = [iv for iv, _, _ in self.events] + [progress_steps] + ([ck_steps] if ck_steps else [])
            nxt = min(min((st.step // iv + 1) * iv for iv in intervals), max_steps)
            sim.run(nxt - st.step)
            timer = sim.timer
            if self.guard:
                with timer.section("guard"):
                    self.guard.check()
            for iv, handler, section in self.events:
                if st.step % iv == 0:
                    with timer.section(section):
                        stop = handler()
                    if stop:
                        return True
            if ses:
                with timer.section("checkpoints"):
                    ses.after_batch(ck_steps and st.step % ck_steps == 0)
            with timer.section("progress"):
                self.reporter.progress(st.time, max_steps * sim.params.dt, st.step,
                                       lambda: sim.energies().kinetic)
        return False

    @property
    def wall_seconds(self) -> float:
        return _time.perf_counter() - self.started


class _Session:
    """What prepare and collapse share: the run file being written, its checkpoints, signal
    handling, and failures turned into messages that say what is kept and how to go on."""

    def __init__(self, cfg: Config, out: Path, stage: str, command: str, params,
                 reporter: Reporter):
        self.cfg, self.out, self.command = cfg, out, command
        self.reporter = reporter
        self.ckpt = Checkpointer(checkpoint_path(out), stage)
        iv = cfg.run.checkpoint_interval
        self.checkpoint_steps = max(int(round(iv / params.dt)), 1) if iv > 0 else 0
        self.wall = cfg.run.checkpoint_wall_seconds
        self.last_wall = _time.monotonic()
        self.signals = None
        self.save = None     # callable writing a checkpoint, set by the stage

    @property
    def resume_hint(self) -> str:
        return f"'granucol {self.command} {self.cfg.source or '<config>'} --resume'"

    def kept(self) -> str:
        if self.ckpt.path.exists():
            return f"the last good checkpoint {self.ckpt.path} is kept ({self.resume_hint} continues from it)"
        return "no checkpoint had been written"

    def after_batch(self, due: bool):
        now = _time.monotonic()
        if self.wall > 0 and now - self.last_wall >= self.wall:
            due = True
        signum = self.signals.signum if self.signals else None
        if signum:   # logged before the checkpoint, so that the resumed run's log tells
            self.reporter.detail(f"{signal.Signals(signum).name} received: writing a checkpoint and stopping")
        if due or signum:
            self.save()
            self.last_wall = _time.monotonic()
        if signum:
            name = signal.Signals(signum).name
            raise Interrupted(f"stopped by {name} at t* = {self.save_time:.3f}: checkpoint written to "
                              f"{self.ckpt.path}; continue with {self.resume_hint}", signum)

    @property
    def save_time(self) -> float:
        return self.ckpt.last_time if self.ckpt.last_time is not None else math.nan

    def failed(self, exc: BaseException) -> BaseException:
        """The exception to raise for a failure while running."""
        if isinstance(exc, Interrupted):
            return exc
        if isinstance(exc, BlowUp) and "run.dt_fraction" not in str(exc):
            exc = BlowUp(f"{exc}: lower run.dt_fraction (now {self.cfg.run.dt_fraction:g}) or raise "
                         f"contact.stiffness (now {self.cfg.contact.stiffness:g})")
        if isinstance(exc, SimulationError):
            return type(exc)(f"{exc}; {self.kept()}")
        if isinstance(exc, (OSError, RuntimeError)):
            diskwrite.note_failed_write()
            return SimulationError(f"{self.out}: writing the run failed ({diskwrite.write_failure(exc, self.out)}); "
                                   f"{self.kept()}")
        return exc


@contextlib.contextmanager
def _output_lock(out: Path, rep: Reporter, command: str, cfg: Config):
    """The lock of a stage's output (see lock.py): held from before any file of it is looked
    at until the stage has ended; a stale lock's take-over is a warning line of the log. A
    lock file that cannot be made (a read-only or missing folder) is the output's refusal."""
    lock = OutputLock.for_output(out, on_stale=rep.warning, advice=(
        f"wait for it to finish, or stop it (kill PID: it writes a checkpoint) and continue "
        f"with 'granucol {command} {cfg.source or '<config>'} --resume'"))
    try:
        lock.__enter__()
    except OSError as exc:
        raise _unwritable(cfg, out, exc) from None
    try:
        yield lock
    finally:
        lock.__exit__(None, None, None)


def _check_finished(out: Path, ses):
    """Open the file just moved into place and read all of it (checksums, layout) before the
    stage reports success; a file that fails is moved aside to '<out>.damaged' (the final
    name only ever holds a whole run) and the stage fails (exit 1), keeping its checkpoint."""
    try:
        RunFile(out).close()
    except GranucolError as exc:
        damaged = out.with_name(out.name + ".damaged")
        os.replace(out, damaged)
        raise SimulationError(f"the finished run file does not pass its checks ({exc}); moved to "
                              f"{damaged}") from None


def _clear_contact_losses(state: State, model):
    """Zero the losses of the normal and the tangential law (a collapse books its own from
    the release on; the rolling law's channel is left as it is)."""
    for role in model.loss_roles[:2]:
        state.losses[role][:] = 0.0


def _warn(cfg: Config, rep: Reporter):
    for text in config_warnings(cfg):
        rep.warning(text)


def _finish_early(out: Path, rep: Reporter) -> bool:
    """--resume when the run file is there already: a whole file (every checksum read) means
    nothing to do, and its checkpoint goes (True); a damaged one is moved aside, never
    deleted, and the stage goes on from its checkpoint, or from the start (False). A file
    granucol did not write is refused."""
    if kind_of(out) == "foreign":
        raise _foreign(out)
    why = damage(out)
    if why is None:
        Checkpointer(checkpoint_path(out), "").discard()
        rep.message(f"{out} is complete already; nothing to resume")
        return True
    moved = set_aside(out)
    going_on = ("continuing from its checkpoint" if checkpoint_path(out).exists()
                else "no checkpoint: running it again")
    rep.warning(f"{out} does not pass its checks ({why}); moved it to {moved}; {going_on}")
    return False


def _derived_parameters(cfg: Config, params, n: int, r0: float) -> dict:
    d = {k: v for k, v in params.as_dict().items()}
    d.update({"n_particles": n, "half_width": r0, "aspect_ratio_target": cfg.column.aspect_ratio,
              "seed": cfg.run.seed, "dt_fraction": cfg.run.dt_fraction,
              "size_spread": cfg.material.size_spread})
    d.update({f"si_{k}": v for k, v in si_scales(cfg).items()})
    return d


def _read_packing(cfg: Config, out: Path, resume: bool):
    """The packing of a config with column.packing = 'file' (read and checked before anything
    is written), or None: the default packing, or a resume from a checkpoint (which holds
    the state)."""
    if cfg.column.packing != "file" or (resume and checkpoint_path(out).exists()):
        return None
    from granucol.pipeline.packing import load_packing
    return load_packing(cfg)


def _refusal(cfg: Config, path: Path, diff: list) -> str:
    """Why a prepared file made with other settings is not collapsed, and the ways on, the
    one that keeps the file first: a prepared file may be the packing other runs share, so
    overwriting it is named last, as what it is."""
    from granucol.pipeline.packing import PACKING_KEYS
    src = cfg.source or "<config>"
    rel = os.path.relpath(path, Path(cfg.source).parent) if cfg.source else str(path)
    collapse_only = not any(k.startswith(PACKING_KEYS + ("floor.",)) for k in diff)
    keep = (f"to collapse this packing with the new settings, name it in {src}: column.packing = \"file\" "
            f"and column.packing_file = {json.dumps(rel)} (README, 'One packing, several collapses'); "
            if collapse_only else "")
    return (f"{path}: prepared with a different config ({', '.join(diff)} differ); {keep}"
            f"to prepare a column of its own, give {src} another run.output; 'granucol prepare "
            f"--overwrite {src}' replaces this file for every run that uses it")


def _load_prepared(cfg: Config, rep: Reporter, resume: bool = False, overwrite: bool = False) -> tuple[State, dict]:
    path = cfg.prepared_path
    if not path.exists():
        rep.message(f"no prepared column at {path}: preparing it first")
        prepare(cfg, overwrite=overwrite, quiet=rep.quiet, resume=resume, verbose=rep.verbose,
                _command="collapse")
    elif checkpoint_path(path).exists() or (resume and damage(path)):
        # a prepare stopped between moving its finished file into place and removing its
        # checkpoint, or a prepared file damaged since: the prepare stage, under its output's
        # lock, finds the file whole and removes the checkpoint, or moves the file aside and
        # continues or prepares again (_finish_early)
        prepare(cfg, quiet=rep.quiet, resume=True, verbose=rep.verbose, _command="collapse")
    try:
        pf = RunFile(path)
    except GranucolError as exc:
        raise GranucolError(f"{exc}; 'granucol collapse {cfg.source or '<config>'} --resume' moves it "
                            f"aside and prepares the column again") from None
    with pf:
        if pf.stage != "prepared":
            raise GranucolError(f"{path}: a '{pf.stage}' file where a prepared column was expected")
        # the two tests checkpoint.load makes of a checkpoint, with this file's remedy
        diff = config_differences(pf.config(), cfg, "physics")
        if diff:
            raise GranucolError(_refusal(cfg, path, diff))
        return pf.state(), pf.parameters


# -- the stages ------------------------------------------------------------------------------
class _Stage:
    """What a stage declares to the driver (run_stage): its output and run-file stage, its
    starting state, the checks it steps between (each returns True to stop), its step limit,
    and what it writes and says at the end. One instance per run."""

    name = ""          # checkpoint stage and reporter label: "prepare" | "collapse"
    file_stage = ""    # the run file's stage attribute: "prepared" | "collapse"
    what = ""          # the output, in words, for preflight messages
    config_table = ""  # the table of its output_interval and max_time keys

    def __init__(self, cfg: Config, rep: Reporter, command: str):
        self.cfg, self.rep, self.command = cfg, rep, command

    def output(self) -> Path:
        raise NotImplementedError

    def before_preflight(self, out: Path, resume: bool):
        """Input checks that must pass before anything is written (default: none)."""

    def fresh(self, params, resume: bool, overwrite: bool) -> tuple[State, ResumeState]:
        """The starting state and bookkeeping of a run that does not resume."""
        raise NotImplementedError

    def resumed(self, resumed: checkpoint.Resumed):
        """Take what the stage needs from a checkpoint besides the state (default: nothing)."""

    def arm(self, sim: Simulation, memo: ResumeState):
        """Last changes to a fresh run's Simulation before its first step (default: none)."""

    def derived(self, params, n: int) -> dict:
        raise NotImplementedError

    def source_ids(self):
        """The ids [N] the disks had in the file the run started from, when they are not the
        run's own numbering (a LAMMPS dump), for the run file's particles/all/source_id;
        None (default): the run's numbering is its source's."""
        return None

    def opening(self, params, n: int) -> str:
        """The line that starts a fresh run."""
        raise NotImplementedError

    def rng_state(self) -> dict:
        return {}

    def output_interval(self) -> float:
        raise NotImplementedError

    def checks(self, run: "_Run") -> list:
        """[(interval t*, handler)], run in this order after the frame handler."""
        raise NotImplementedError

    def max_time(self) -> float:
        raise NotImplementedError

    def end(self, run: "_Run", done: bool) -> tuple[dict, list]:
        """After the last step: (results for the run file, lines to say); may raise."""
        raise NotImplementedError


class _Prepare(_Stage):
    """Settle a column between walls (see the module docstring for the rest criterion)."""

    name, file_stage, what = "prepare", "prepared", "the prepared column"
    config_table = "prepare"

    def output(self) -> Path:
        return self.cfg.prepared_path

    def _setup(self):
        """What a fresh and a resumed preparation share: the warnings, the geometry, the RNG."""
        if self.command == "prepare":   # a collapse has warned already
            _warn(self.cfg, self.rep)
        self.n, self.r0 = column_geometry(self.cfg)
        self.rng = np.random.default_rng(self.cfg.run.seed)
        self.cut_path = self.cut_sha256 = None   # prepare.cut_from: the file cut from

    def fresh(self, params, resume, overwrite):
        cfg = self.cfg
        self._setup()
        if cfg.prepare.cut_from is not None:   # the lower part of a taller settled column
            from granucol.pipeline.packing import cut_column
            state, self.cut_path, self.cut_sha256 = cut_column(cfg, self.n, self.r0)
            self.glued_radius = state.glued_radius
            return state, ResumeState()
        pos, radius = place_disks(self.n, self.r0, cfg.material.size_spread, cfg.prepare.placement_pitch, self.rng)
        state = State.at_rest(pos, radius, half_width=self.r0, side_walls=True)
        if cfg.floor.kind == "glued":   # the same placement, lifted onto the row
            state.pos[:, 1] += cfg.floor.top
            state.glued_pos, state.glued_radius = row_for(cfg, self.r0, cfg.column.aspect_ratio)
            state.floor_top = cfg.floor.top
        self.glued_radius = state.glued_radius
        return state, ResumeState()

    def resumed(self, resumed):
        self._setup()
        self.rng.bit_generator.state = resumed.rng_state

    def derived(self, params, n):
        d = _derived_parameters(self.cfg, params, n, self.r0)
        d.update(floor_record(self.cfg, self.glued_radius))
        if self.cut_path is not None:
            d.update(cut_from=str(self.cut_path), cut_from_sha256=self.cut_sha256)
        return d

    def opening(self, params, n):
        cfg = self.cfg
        if self.cut_path is not None:
            return (f"{n} disks between walls at x = +/-{self.r0:.2f} d: the lowest of the column in "
                    f"{self.cut_path}; dt = {params.dt:.3g} t* (t_c/{1 / cfg.run.dt_fraction:.0f}); "
                    f"settling again (at most t* = {cfg.prepare.max_time:g})")
        on = "" if cfg.floor.kind != "glued" else (
            f" on a glued floor of {self.glued_radius.size} fixed disks (d_g = {cfg.floor.diameter:g} d, "
            f"pitch {cfg.floor.spacing:g} d, to x = +/-{float(np.max(np.abs(self._row_x()))):.1f} d)")
        return (f"{n} disks between walls at x = +/-{self.r0:.2f} d{on}; dt = {params.dt:.3g} t* "
                f"(t_c/{1 / cfg.run.dt_fraction:.0f}); settling (at most t* = {cfg.prepare.max_time:g})")

    def _row_x(self):
        return row_for(self.cfg, self.r0, self.cfg.column.aspect_ratio)[0][:, 0]

    def rng_state(self):
        return self.rng.bit_generator.state

    def output_interval(self):
        return self.cfg.prepare.output_interval

    def max_time(self):
        return self.cfg.prepare.max_time

    def checks(self, run):
        cfg, state, memo, n, r0 = self.cfg, run.sim.state, run.memo, self.n, self.r0

        def at_rest():
            e = run.sim.energies()
            h = analysis.column_height(analysis.above_floor(state.pos, state.floor_top), state.radius, r0)
            ke = (e.kinetic + e.rotational) / n
            settled = ke < cfg.prepare.rest_kinetic_energy and abs(h - memo.height) < cfg.prepare.rest_height_change
            self.rep.detail(f"check t* = {state.time:.2f}: E_kin/N = {ke:.3g} m g d, height {h:.3f} d "
                            f"(change {abs(h - memo.height):.3g} d){' -> at rest' if settled else ''}")
            memo.height = h
            return settled
        return [(cfg.prepare.check_interval, at_rest)]

    def end(self, run, done):
        cfg, state, r0 = self.cfg, run.sim.state, self.r0
        if not done:
            raise SimulationError(
                f"the column did not come to rest within prepare.max_time = {cfg.prepare.max_time:g} t*; "
                f"raise prepare.max_time or prepare.rest_kinetic_energy")
        pos = analysis.above_floor(state.pos, state.floor_top)   # heights from the floor's top
        h0 = analysis.column_height(pos, state.radius, r0)
        state.stripe = analysis.stripes(pos, h0, cfg.column.stripes)
        run.writer.f["particles/all/stripe"][...] = state.stripe
        wall = run.wall_seconds()
        results = {"initial_height": h0, "aspect_ratio": h0 / r0, "settle_time": state.time,
                   "wall_seconds": wall}
        for k, v in results.items():
            run.writer.f["parameters"].attrs[k] = v
        return results, [f"settled at t* = {state.time:.1f}: H0 = {h0:.2f} d, R0 = {r0:.2f} d, "
                         f"a = {h0 / r0:.3f}; {wall:.1f} s; writing {run.out}"]


class _Collapse(_Stage):
    """Remove the walls of the prepared column (or of a packing file) and run to arrest."""

    name, file_stage, what = "collapse", "collapse", "the run file"
    config_table = "run"

    def output(self) -> Path:
        return self.cfg.output_path

    def before_preflight(self, out, resume):
        self.packing = _read_packing(self.cfg, out, resume)

    def fresh(self, params, resume, overwrite):
        _warn(self.cfg, self.rep)
        if self.packing is None:
            state, self.prep = _load_prepared(self.cfg, self.rep, resume, overwrite)
        else:
            state, self.prep = self.packing.state, self.packing.parameters
            self.rep.message(self.packing.describe())
        state.step, state.time = 0, 0.0
        state.ref_pos = None   # the collapse builds its lists where the disks are
        model = model_of(params)
        state.adopt(model.history_columns, model.loss_roles)
        _clear_contact_losses(state, model)
        state.sleep[:] = 0.0      # every disk awake when the walls go
        self.glued_radius = state.glued_radius
        return state, ResumeState(dep=None, time=0.0)

    def resumed(self, resumed):
        _warn(self.cfg, self.rep)
        self.prep = resumed.parameters

    def arm(self, sim, memo):
        sim.set_side_walls(False)
        _clear_contact_losses(sim.state, sim.model)   # the wall springs' stored energy is not a loss of the collapse
        memo.e_start_potential = sim.energies().potential

    def derived(self, params, n):
        d = _derived_parameters(self.cfg, params, n, float(self.prep["half_width"]))
        d.update({k: self.prep[k] for k in ("initial_height", "aspect_ratio", "settle_time")})
        d.update(floor_record(self.cfg, self.glued_radius))
        if self.packing is not None:
            d.update(self.packing.record())
        if self.cfg.column.packing == "pour":
            from granucol.pipeline.pour import record
            d.update(record(self.cfg))
            if "pour_backed_up" in self.prep:
                d["pour_backed_up"] = self.prep["pour_backed_up"]
        return d

    def source_ids(self):
        return None if self.packing is None else self.packing.source_ids

    def opening(self, params, n):
        on = "" if self.cfg.floor.kind != "glued" else f" on the glued floor ({self.glued_radius.size} fixed disks)"
        return (f"{n} disks{on}, a = {self.prep['aspect_ratio']:.3f}, walls removed; "
                f"running to arrest (at most t* = {self.cfg.run.max_time:g})")

    def output_interval(self):
        return self.cfg.run.output_interval

    def max_time(self):
        return self.cfg.run.max_time

    def checks(self, run):
        cfg, state, memo, n = self.cfg, run.sim.state, run.memo, run.sim.state.n

        def arrested():
            prev, prev_time = memo.dep, memo.time
            rec = analysis.arrest_record(analysis.above_floor(state.pos, state.floor_top), state.radius,
                                         state.vel, state.omega, state.mass, prev)
            memo.dep, memo.time = rec, state.time
            if prev is None:
                return False
            quiet_now = analysis.quiet_interval(prev, rec, n, cfg.run.arrest_kinetic_energy,
                                                cfg.run.arrest_extent_change, cfg.run.arrest_min_deposit,
                                                cfg.run.arrest_max_creeping)
            memo.quiet_checks = memo.quiet_checks + 1 if quiet_now else 0
            if memo.quiet_checks == 1:
                memo.quiet_start = prev_time
            done = memo.quiet_checks >= cfg.run.arrest_checks
            if done:
                memo.arrest_time = memo.quiet_start
            self.rep.detail(f"check t* = {state.time:.2f}: " + (
                f"deposit {rec['n_deposit']} disks (pile {rec['n_pile']}), E_kin/N = "
                f"{rec['kinetic_per_disk']:.3g} m g d, H_f = {rec['height']:.3f} d, R_f = {rec['spread']:.3f} d"
                if rec["n_deposit"] else "no disk at rest yet")
                + (f", quiet {memo.quiet_checks}/{cfg.run.arrest_checks}" if quiet_now else "")
                + (" -> arrested" if done else ""))
            return done
        return [(cfg.run.arrest_window, arrested)]

    def end(self, run, done):
        sim, state, memo = run.sim, run.sim.state, run.memo
        wall = run.wall_seconds()
        peak, peak_d = run.guard.peak
        results = {"arrested": done, "arrest_time": memo.arrest_time, "end_time": state.time,
                   "initial_potential_energy": memo.e_start_potential,
                   "wall_seconds": wall, "rebuilds": sim.rebuilds, "steps": state.step,
                   "max_overlap_radius": peak, "max_overlap": peak_d}
        pos = analysis.above_floor(state.pos, state.floor_top)
        mask = analysis.deposit_mask(pos, state.radius, state.vel, state.omega)
        dep = analysis.measure_deposit(pos, state.radius, state.vel, state.omega, state.mass, mask)
        creep = analysis.creeping(pos, state.radius, state.vel, state.omega, mask)
        say = [f"warning: {text}" for text in   # about the result: --quiet keeps it to the log
               analysis.deposit_warnings(dep, state.n, float(self.prep["half_width"]), str(run.out), creep,
                                         self.cfg.contact.rolling_friction)]
        status = (f"arrested at t* = {memo.arrest_time:.1f}" if done
                  else f"not arrested by t* = {state.time:.1f} (run.max_time)")
        if sim.params.sleeps:   # run.sleep: how many rest frozen at the end
            results["asleep_final"] = int(np.sum(state.sleep[:, 0] >= sim.params.sleep_steps))
            status += f" ({results['asleep_final']} of {state.n} disks asleep)"
        say.append(f"{status}; {wall:.1f} s; largest overlap {peak_d:.3g} d ({peak:.3g} of the "
                   f"smaller radius); writing {run.out}")
        return results, say


# -- the driver --------------------------------------------------------------------------------
class _Run:
    """A stage while it runs: the Simulation, its bookkeeping, the writer, the guard."""

    def __init__(self, out: Path, sim: Simulation, memo: ResumeState):
        self.out, self.sim, self.memo = out, sim, memo
        self.writer = self.guard = self.stepper = None

    def frame(self):
        self.writer.append_frame(self.sim.state, self.sim.energies())   # written in blocks

    def wall_seconds(self) -> float:
        """Wall seconds of this stage over every process that ran it (resumed runs)."""
        return self.memo.wall_seconds + self.stepper.wall_seconds


def run_stage(stage: _Stage, overwrite: bool, resume: bool) -> Path:
    """The one driver of both stages: checks before any work, the session (signals, the run
    writer, checkpoints, the blow-up guard, resume), the steps between the stage's events,
    the finished file moved into place and read back. Returns the output path. The caller
    holds the output's lock."""
    cfg, rep, command = stage.cfg, stage.rep, stage.command
    out = stage.output()
    if resume and out.exists() and _finish_early(out, rep):
        return out
    stage.before_preflight(out, resume)
    _preflight(cfg, out, overwrite, resume, stage.what, command)
    params = model_parameters(cfg, collapse=stage.name == "collapse")   # run.sleep: collapse only
    ses = _Session(cfg, out, stage.name, command, params, rep)
    resumed = checkpoint.load(ses.ckpt.path, stage.name, cfg) if resume and ses.ckpt.path.exists() else None
    if resumed:
        state, memo = resumed.state, resumed.memo
        _check_resources(cfg, state.n, out, stage.config_table, stage.output_interval(), stage.max_time())
        stage.resumed(resumed)
        rep.lines[:0] = resumed.log   # the checkpoint's log comes first
        rep.message(f"resuming from {resumed.path} at t* = {state.time:.2f}")
        _compile_notice(rep, params)
        sim = Simulation(state, params)   # its lists built where the run's last ones were
        if sim.lists_from_last_rebuild:
            sim.rebuilds = int(memo.rebuilds)
        else:   # a checkpoint of an older version: the lists are built anew here
            sim.rebuilds += int(memo.rebuilds)
    else:
        if resume:
            rep.message(f"no checkpoint at {ses.ckpt.path}: starting from the beginning")
        state, memo = stage.fresh(params, resume, overwrite)
        _check_resources(cfg, state.n, out, stage.config_table, stage.output_interval(), stage.max_time())
        _compile_notice(rep, params)
        sim = Simulation(state, params)
        stage.arm(sim, memo)
        rep.message(stage.opening(params, state.n))
    run = _Run(out, sim, memo)
    try:
        with _Signals() as sigs:
            ses.signals = sigs
            if resumed:
                run.writer = RunWriter.reopen(resumed.path, out, cfg.text, sim.model.loss_roles)
            else:
                run.writer = RunWriter(out, stage.file_stage, cfg.text, stage.derived(params, state.n), state,
                                       source_ids=stage.source_ids())
                run.writer.append_frame(state, sim.energies())
            run.guard = Guard(sim, cfg, memo.e_ref)
            memo.e_ref = run.guard.e_ref
            run.guard.peak = tuple(memo.max_overlap)
            sim.timer = Timer()   # the stage's breakdown covers the Stepper's wall time
            sim.timer.merge(memo.timing or {})
            run.stepper = stepper = Stepper(sim, rep, run.guard, ses)

            def save():
                memo.rebuilds, memo.max_overlap = sim.rebuilds, run.guard.peak
                memo.timing = sim.timer.as_record()
                ses.ckpt.write(run.writer, sim.snapshot(),
                               dataclasses.replace(memo, wall_seconds=run.wall_seconds()),
                               stage.rng_state(), rep.lines)
            ses.save = save
            stepper.every(stage.output_interval(), run.frame, "frames")
            for interval, handler in stage.checks(run):
                stepper.every(interval, handler)
            done = stepper.run(int(math.ceil(stage.max_time() / params.dt)))
            with sim.timer.section("final"):
                if state.step % max(int(round(stage.output_interval() / params.dt)), 1):
                    run.frame()   # the last state is always a frame
                results, say = stage.end(run, done)
            timing = breakdown(sim.timer.as_record(), run.wall_seconds(), state.step, state.n, sim.rebuilds)
            results["timing"] = json.dumps(timing)
            rep.close()
            for line in format_breakdown(timing) + say:   # the stage's last word last
                rep.message(line)
            run.writer.write_log(rep.lines)
            run.writer.finish(sim.snapshot(), results)
            _check_finished(out, ses)
    except BaseException as exc:
        raise _stopped(exc, ses, rep, run.writer) from None
    ses.ckpt.discard()
    return out


def _compile_notice(rep: Reporter, params):
    """Before the first Simulation of a contact model on a cold numba cache: say that its
    kernels compile now, about how long, and only once (core.compiling); the first progress
    line would otherwise come a minute later, unexplained. After every check that can refuse
    the run, so that a refusal is the only line it prints."""
    from granucol.core.compiling import notice
    from granucol.kernels.model import model_of
    say = notice(model_of(params))
    if say:
        rep.message(say)


def _stopped(exc: BaseException, ses: _Session, rep: Reporter, writer) -> BaseException:
    """After a failure: log it, leave the .partial file (with the log) for inspection, and
    return the exception to raise."""
    failure = ses.failed(exc)
    rep.close()
    rep.detail(f"stopped: {type(failure).__name__}: {failure}")
    if writer is not None:
        writer.abandon(rep.lines)
    return failure


def _pour_heap(cfg: Config, rep: Reporter, overwrite: bool, resume: bool, command: str) -> Path:
    """The prepare stage of column.packing = 'pour' (pipeline/pour.py): pour the heap and
    write it as the prepared file, one frame, its contact history whole. Not checkpointed: a
    pour stopped part-way is poured again (``resume`` then starts it anew)."""
    from granucol.pipeline.pour import batches, pour, record
    out = cfg.prepared_path
    if resume and out.exists() and _finish_early(out, rep):
        return out
    _preflight(cfg, out, overwrite, resume, "the poured heap", command)
    if command == "prepare":   # a collapse has warned already
        _warn(cfg, rep)
    params = model_parameters(cfg)
    n, pr, half = int(cfg.column.n_particles), cfg.pour, 0.5 * cfg.pour.source_width
    _check_resources(cfg, n, out, "prepare", pr.interval, pr.interval * len(batches(n, pr.batch)))
    _compile_notice(rep, params)
    rep.message(f"pouring {n} disks in batches of {pr.batch} every {pr.interval:g} t* from a source "
                f"{pr.source_width:g} d wide, {pr.drop_height:g} d above the heap; dt = {params.dt:.3g} t*")
    clock = Timer().clock
    t0 = clock()

    def progress(k, total, sim):
        rep.detail(f"batch {k + 1}/{total} at t* = {sim.state.time:.1f}: {sim.state.n} disks")
    state, sim, peak, backed_up = pour(cfg, params, np.random.default_rng(cfg.run.seed), progress)
    if backed_up:
        rep.warning(f"{backed_up} of {len(batches(n, pr.batch))} batches fell from higher than pour.drop_height = "
                    f"{pr.drop_height:g} d: the batch before had not landed; raise pour.interval (now "
                    f"{pr.interval:g} t*) for a steady fall height")
    pos = analysis.above_floor(state.pos, state.floor_top)
    h0 = float(analysis.deposit_profile(pos, state.radius, np.ones(n, bool))[1].max())
    wall = clock() - t0
    derived = _derived_parameters(cfg, params, n, half)
    derived.update(floor_record(cfg, state.glued_radius))
    derived.update(record(cfg))
    results = {"initial_height": h0, "aspect_ratio": h0 / half, "settle_time": state.time,
               "wall_seconds": wall, "max_overlap_radius": peak[0], "max_overlap": peak[1],
               "pour_backed_up": backed_up}
    derived.update({k: results[k] for k in ("initial_height", "aspect_ratio", "settle_time", "pour_backed_up")})
    rep.close()
    rep.message(f"poured at t* = {state.time:.1f}: heap {h0:.2f} d high; {wall:.1f} s; writing {out}")
    writer = RunWriter(out, "prepared", cfg.text, derived, state)
    try:
        writer.append_frame(state, sim.energies())
        writer.write_log(rep.lines)
        writer.finish(state, results)
    except BaseException:
        writer.abandon(rep.lines)
        raise
    _check_finished(out, None)
    return out


def prepare(cfg: Config, overwrite: bool = False, quiet: bool = False, resume: bool = False,
            verbose: bool = False, _command: str = "prepare") -> Path:
    """Settle a column between walls; write <output stem>_prepared.h5 and return its path.
    With resume, continue from the last checkpoint (or start when there is none). Refuses
    (lock.OutputBusy) when another live process is writing the same output."""
    if cfg.column.packing == "pour":
        rep = Reporter("prepare", quiet, verbose, cfg.run.progress_interval)
        with _output_lock(cfg.prepared_path, rep, _command, cfg):
            return _pour_heap(cfg, rep, overwrite, resume, _command)
    if cfg.column.packing == "file":
        raise GranucolError(f"{cfg.source or 'config'}: column.packing = 'file': the column is "
                            f"{cfg.column.packing_file!r}, there is nothing to prepare; run 'granucol collapse "
                            f"{cfg.source or '<config>'}'")
    rep = Reporter("prepare", quiet, verbose, cfg.run.progress_interval)
    with _output_lock(cfg.prepared_path, rep, _command, cfg):
        return run_stage(_Prepare(cfg, rep, _command), overwrite, resume)


def collapse(cfg: Config, overwrite: bool = False, quiet: bool = False, resume: bool = False,
             verbose: bool = False) -> Path:
    """Remove the walls of the prepared column and run until the deposit is at rest.
    With resume, continue from the last checkpoint (of the collapse, else of the preparation).
    Refuses (lock.OutputBusy) when another live process is writing the same output."""
    rep = Reporter("collapse", quiet, verbose, cfg.run.progress_interval)
    with _output_lock(cfg.output_path, rep, "collapse", cfg):
        return run_stage(_Collapse(cfg, rep, "collapse"), overwrite, resume)
