"""The two stages of a study: prepare (settle a column between walls) and collapse.

Each stage builds a Simulation, steps it between events (frames, rest/arrest checks,
progress lines) and writes one run file. Stop criteria:

* prepared (at rest): at a check every ``prepare.check_interval``, the mean kinetic energy
  (translational + rotational) per disk is below ``prepare.rest_kinetic_energy`` and the
  column height changed by less than ``prepare.rest_height_change`` since the last check.
* arrested: at a check every ``run.arrest_window``, the deposit (the largest connected
  cluster of resting disks, see analysis.py) has a mean kinetic energy per disk below
  ``run.arrest_kinetic_energy``, its centre height and spread each changed by less than
  ``run.arrest_extent_change`` since the previous check, and it gained or lost at most
  max(1, N/1000) disks; the arrest time is that previous check. Loose disks still rolling
  do not hold the run open. Otherwise the run ends at ``run.max_time``.
"""
from __future__ import annotations

import math
import sys
import time as _time
from pathlib import Path

import numpy as np

from . import analysis
from .config import Config, config_from_text
from .errors import GranucolError, SimulationError
from .model import column_geometry, model_parameters, si_scales
from .progress import Reporter
from .runfile import RunFile, RunWriter, partial_path
from .simulation import Simulation, State


def log(msg: str):
    print(msg, file=sys.stderr, flush=True)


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


def _refuse_overwrite(path: Path, overwrite: bool, what: str):
    if path.exists() and not overwrite:
        raise GranucolError(f"{path}: {what} exists already; pass --overwrite to replace it")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        probe = partial_path(path)
        with open(probe, "ab"):
            pass
    except OSError as exc:
        raise GranucolError(f"{path}: cannot write here ({exc.strerror})") from None


class Stepper:
    """Runs a Simulation to a step limit, calling event handlers at fixed step intervals
    and telling a progress.Reporter after every chunk of steps."""

    def __init__(self, sim: Simulation, reporter: Reporter):
        self.sim, self.reporter = sim, reporter
        self.events = []   # [interval_steps, handler]
        self.started = _time.perf_counter()

    def every(self, interval_time: float, handler):
        steps = max(int(round(interval_time / self.sim.params.dt)), 1)
        self.events.append((steps, handler))

    def run(self, max_steps: int) -> bool:
        """Step until a handler returns True (-> True) or max_steps (-> False)."""
        sim = self.sim
        st = sim.state
        progress_steps = max(int(round(0.25 / sim.params.dt)), 1)
        while st.step < max_steps:
            intervals = [iv for iv, _ in self.events] + [progress_steps]
            nxt = min(min((st.step // iv + 1) * iv for iv in intervals), max_steps)
            sim.run(nxt - st.step)
            for iv, handler in self.events:
                if st.step % iv == 0 and handler():
                    return True
            self.reporter.progress(st.time, max_steps * sim.params.dt, st.step,
                                   lambda: sim.energies().kinetic)
        return False

    @property
    def wall_seconds(self) -> float:
        return _time.perf_counter() - self.started


def _check_finite(sim: Simulation, e):
    if not all(math.isfinite(v) for v in (e.potential, e.kinetic, e.rotational)):
        raise SimulationError(
            f"the run blew up at t* = {sim.state.time:.3f} (non-finite energy): lower "
            f"run.dt_fraction or contact.stiffness")


def _derived_parameters(cfg: Config, params, n: int, r0: float) -> dict:
    d = {k: v for k, v in params.as_dict().items()}
    d.update({"n_particles": n, "half_width": r0, "aspect_ratio_target": cfg.column.aspect_ratio,
              "seed": cfg.run.seed, "dt_fraction": cfg.run.dt_fraction,
              "size_spread": cfg.material.size_spread})
    d.update({f"si_{k}": v for k, v in si_scales(cfg).items()})
    return d


def prepare(cfg: Config, overwrite: bool = False, quiet: bool = False,
            verbose: bool = False) -> Path:
    """Settle a column between walls; write <output stem>_prepared.h5 and return its path."""
    out = cfg.prepared_path
    _refuse_overwrite(out, overwrite, "the prepared column")
    params = model_parameters(cfg)
    n, r0 = column_geometry(cfg)
    rng = np.random.default_rng(cfg.run.seed)
    pos, radius = place_disks(n, r0, cfg.material.size_spread, cfg.prepare.placement_pitch, rng)
    state = State.at_rest(pos, radius, half_width=r0, side_walls=True)
    sim = Simulation(state, params)
    derived = _derived_parameters(cfg, params, n, r0)
    rep = Reporter("prepare", quiet, verbose, cfg.run.progress_interval)
    rep.message(f"{n} disks between walls at x = +/-{r0:.2f} d; dt = {params.dt:.3g} t* "
                f"(t_c/{1 / cfg.run.dt_fraction:.0f}); settling (at most t* = {cfg.prepare.max_time:g})")
    writer = RunWriter(out, "prepared", cfg.text, derived, state)
    try:
        writer.append_frame(state, sim.energies())
        stepper = Stepper(sim, rep)
        last = {"height": math.inf}

        def frame():
            writer.append_frame(state, sim.energies())
            writer.flush()

        def at_rest():
            e = sim.energies()
            _check_finite(sim, e)
            h = analysis.column_height(state.pos, state.radius, r0)
            ke = (e.kinetic + e.rotational) / n
            settled = ke < cfg.prepare.rest_kinetic_energy and abs(h - last["height"]) < cfg.prepare.rest_height_change
            rep.detail(f"check t* = {state.time:.2f}: E_kin/N = {ke:.3g} m g d, height {h:.3f} d "
                       f"(change {abs(h - last['height']):.3g} d){' -> at rest' if settled else ''}")
            last["height"] = h
            return settled

        stepper.every(cfg.prepare.output_interval, frame)
        stepper.every(cfg.prepare.check_interval, at_rest)
        settled = stepper.run(int(math.ceil(cfg.prepare.max_time / params.dt)))
        if not settled:
            raise SimulationError(
                f"the column did not come to rest within prepare.max_time = {cfg.prepare.max_time:g} t*; "
                f"raise prepare.max_time or prepare.rest_kinetic_energy")
        h0 = analysis.column_height(state.pos, state.radius, r0)
        state.stripe = analysis.stripes(state.pos, h0, cfg.column.stripes)
        writer.f["particles/all/stripe"][...] = state.stripe
        writer.append_frame(state, sim.energies()) if state.step % max(int(round(cfg.prepare.output_interval / params.dt)), 1) else None
        results = {"initial_height": h0, "aspect_ratio": h0 / r0, "settle_time": state.time,
                   "wall_seconds": stepper.wall_seconds}
        for k, v in results.items():
            writer.f["parameters"].attrs[k] = v
        rep.close()
        rep.message(f"settled at t* = {state.time:.1f}: H0 = {h0:.2f} d, R0 = {r0:.2f} d, "
                    f"a = {h0 / r0:.3f}; {stepper.wall_seconds:.1f} s; writing {out}")
        writer.write_log(rep.lines)
        writer.finish(sim.snapshot(), results)
    except BaseException as exc:
        rep.close()
        rep.detail(f"stopped: {type(exc).__name__}: {exc}")
        writer.abandon(rep.lines)
        raise
    return out


def _load_prepared(cfg: Config, rep: Reporter) -> tuple[State, dict]:
    path = cfg.prepared_path
    if not path.exists():
        rep.message(f"no prepared column at {path}: preparing it first")
        prepare(cfg, quiet=rep.quiet, verbose=rep.verbose)
    with RunFile(path) as pf:
        if pf.stage != "prepared":
            raise GranucolError(f"{path}: a '{pf.stage}' file where a prepared column was expected")
        made_with = config_from_text(pf.config_text, source=str(path)).physics_tables()
        now = cfg.physics_tables()
        diff = [k for k, v in now.items() if made_with.get(k) != v]
        if diff:
            raise GranucolError(
                f"{path}: prepared with a different config ({', '.join(diff)} differ); "
                f"run 'granucol prepare --overwrite {cfg.source}'")
        return pf.state(), pf.parameters


def collapse(cfg: Config, overwrite: bool = False, quiet: bool = False,
             verbose: bool = False) -> Path:
    """Remove the walls of the prepared column and run until the deposit is at rest."""
    out = cfg.output_path
    _refuse_overwrite(out, overwrite, "the run file")
    rep = Reporter("collapse", quiet, verbose, cfg.run.progress_interval)
    state, prep = _load_prepared(cfg, rep)
    params = model_parameters(cfg)
    n, r0 = state.n, float(prep["half_width"])
    state.step, state.time = 0, 0.0
    state.diss_hyst[:] = 0.0
    state.diss_fric[:] = 0.0
    sim = Simulation(state, params)
    sim.set_side_walls(False)
    state.diss_hyst[:] = 0.0
    state.diss_fric[:] = 0.0
    e_start = sim.energies()
    derived = _derived_parameters(cfg, params, n, r0)
    derived.update({k: prep[k] for k in ("initial_height", "aspect_ratio", "settle_time")})
    rep.message(f"{n} disks, a = {prep['aspect_ratio']:.3f}, walls removed; "
                f"running to arrest (at most t* = {cfg.run.max_time:g})")
    writer = RunWriter(out, "collapse", cfg.text, derived, state)
    try:
        writer.append_frame(state, e_start)
        stepper = Stepper(sim, rep)
        last = {"dep": None, "time": 0.0}
        arrest = {"time": math.nan}

        def frame():
            e = sim.energies()
            _check_finite(sim, e)
            writer.append_frame(state, e)
            writer.flush()

        def arrested():
            dep = analysis.measure_deposit(state.pos, state.radius, state.vel, state.omega, state.mass)
            prev, prev_time = last["dep"], last["time"]
            last["dep"], last["time"] = dep, state.time
            if prev is None:
                return False
            tol = cfg.run.arrest_extent_change
            quiet_now = (dep.kinetic_per_disk < cfg.run.arrest_kinetic_energy
                         and abs(dep.height - prev.height) < tol and abs(dep.spread - prev.spread) < tol
                         and abs(dep.n_deposit - prev.n_deposit) <= max(1, n // 1000))
            if quiet_now:
                arrest["time"] = prev_time
            rep.detail(f"check t* = {state.time:.2f}: " + (
                f"deposit {dep.n_deposit} disks, E_kin/N = {dep.kinetic_per_disk:.3g} m g d, "
                f"H_f = {dep.height:.3f} d, R_f = {dep.spread:.3f} d" if dep.n_deposit
                else "no disk at rest yet") + (" -> arrested" if quiet_now else ""))
            return quiet_now

        out_steps = max(int(round(cfg.run.output_interval / params.dt)), 1)
        stepper.every(cfg.run.output_interval, frame)
        stepper.every(cfg.run.arrest_window, arrested)
        done = stepper.run(int(math.ceil(cfg.run.max_time / params.dt)))
        if state.step % out_steps:
            frame()
        results = {"arrested": done, "arrest_time": arrest["time"], "end_time": state.time,
                   "initial_potential_energy": e_start.potential,
                   "wall_seconds": stepper.wall_seconds, "rebuilds": sim.rebuilds,
                   "steps": state.step}
        rep.close()
        status = f"arrested at t* = {arrest['time']:.1f}" if done else f"not arrested by t* = {state.time:.1f} (run.max_time)"
        rep.message(f"{status}; {stepper.wall_seconds:.1f} s; writing {out}")
        writer.write_log(rep.lines)
        writer.finish(sim.snapshot(), results)
    except BaseException as exc:
        rep.close()
        rep.detail(f"stopped: {type(exc).__name__}: {exc}")
        writer.abandon(rep.lines)
        raise
    return out
