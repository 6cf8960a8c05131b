"""The pour: a heap built by disks poured from a narrow source (``column.packing = "pour"``).

``granucol prepare`` of such a config pours ``column.n_particles`` disks in batches of
``pour.batch``, one batch every ``pour.interval`` t*. A batch is placed at rest at random in
cells (stages.place_disks) across the source |x| <= ``pour.source_width`` / 2, its bottom
``pour.drop_height`` above the highest disk under the source at that moment (a glued floor's
disks and the floor's top count; disks faster than FALLING_SPEED are still falling and do not),
so that the fall height stays the same as the heap grows: a funnel raised with the heap's
top. When the previous batch has not landed yet the batch goes BATCH_GAP above it instead, and
the pour counts it (the stream backed up: pour.interval is too short for the fall). There are
no side walls. The heap, after its last batch has fallen for one more interval, is the
prepared file; the collapse stage then holds it until it arrests (run.arrest_*), the hold the
repose measure's stationarity check reads (analysis/repose.py).

Each batch starts a new Simulation of the disks so far plus the batch, the contact history
carried over: a history key id_i * (N + G) + id_j (kernels/history.py) is re-encoded for the
larger N, the glued disks' ids moving up by the batch. Same config and seed give the same
heap, whatever the thread count (the kernels' property). A pour is not checkpointed inside:
a pour stopped part-way is poured again from the start, to the same heap (400 disks pour in
5-20 s on one core); the collapse stage that holds the heap checkpoints as usual.

Lengths in d, times in t*.
"""
from __future__ import annotations

import math

import numpy as np

from granucol.core.model import mean_disk_area
from granucol.core.simulation import State

PACKING_GUESS = 0.8      # area fraction of a heap, for the size of the glued row
FLATTEST_DEG = 10.0      # the row covers a heap of the poured disks at this angle ...
ROW_MARGIN = 20.0        # ... plus this many d on each side, for the disks rolling off
FALLING_SPEED = 1.0      # sqrt(g d): a disk faster than this (the fall from 0.5 d) is not the heap's
BATCH_GAP = 0.5          # d: a batch is placed at least this far above every disk under the source


def row_half_length(n: int, size_spread: float) -> float:
    """Half-length (d) of the glued row under a poured heap of n disks: the half-base of a
    triangular heap of their area (at PACKING_GUESS) with flanks at FLATTEST_DEG, plus
    ROW_MARGIN."""
    area = n * mean_disk_area(size_spread) / PACKING_GUESS
    return math.sqrt(area / math.tan(math.radians(FLATTEST_DEG))) + ROW_MARGIN


def source_base(state: State, half_width: float, slow: float = None) -> float:
    """The highest point (d, from y = 0) of the disks that reach into the source's column
    |x| <= half_width (mobile or glued), or the floor's top when none does; with ``slow``,
    of the mobile disks slower than that (sqrt(g d)) only: the heap, not the disks still
    falling onto it."""
    top = state.floor_top
    speed = np.hypot(state.vel[:, 0], state.vel[:, 1])
    for pos, r, keep in ((state.pos, state.radius, speed < slow if slow else np.ones(state.n, bool)),
                         (state.glued_pos, state.glued_radius, np.ones(state.n_glued, bool))):
        if r.size:
            under = (np.abs(pos[:, 0]) <= half_width + r) & keep
            if under.any():
                top = max(top, float((pos[under, 1] + r[under]).max()))
    return top


def grow(state: State, pos: np.ndarray, radius: np.ndarray, stripe: int) -> State:
    """The state with disks (pos [B, 2], radius [B]) added at rest after its N disks, their
    stripe ``stripe``; the contact history kept, its keys re-encoded for N + B mobile disks
    (glued ids N.. move to N + B..; the keys' order is kept). The forces are to be computed
    anew (forces_valid False), the lists built where the disks are (ref_pos None)."""
    n, b, g = state.n, radius.size, state.n_glued
    add = State.at_rest(pos, radius, half_width=state.half_width, side_walls=state.side_walls)
    kw = {"contact_history": {c: a.copy() for c, a in state.contact_history.items()},
          "wall_history": {c: np.concatenate([a, np.zeros((b, 3))])
                           for c, a in state.wall_history.items()},
          "losses": {r: np.concatenate([a, np.zeros(b)]) for r, a in state.losses.items()}}
    for name in State.ARRAYS:
        old = getattr(state, name)
        if name == "contact_keys":
            continue
        new = getattr(add, name)
        if name == "stripe":
            new = np.full(b, stripe, dtype=old.dtype)
        kw[name] = np.concatenate([old, new.astype(old.dtype)])
    keys = np.asarray(state.contact_keys, np.int64)
    i, j = np.divmod(keys, max(n + g, 1))
    kw["contact_keys"] = i * (n + b + g) + np.where(j >= n, j + b, j)
    return State(**kw, side_walls=state.side_walls, half_width=state.half_width, step=state.step,
                 time=state.time, forces_valid=False, glued_pos=state.glued_pos.copy(),
                 glued_radius=state.glued_radius.copy(), floor_top=state.floor_top, ref_pos=None)


def record(cfg) -> dict:
    """What the prepared and the collapse run files of a pour keep (parameters attributes)."""
    pr = cfg.pour
    return {"packing": "pour", "pour_source_width": pr.source_width, "pour_drop_height": pr.drop_height,
            "pour_batch": pr.batch, "pour_interval": pr.interval}


def batches(n: int, batch: int) -> list:
    """The sizes of the batches of a pour of n disks: ``batch`` each, the last the rest."""
    return [batch] * (n // batch) + ([n % batch] if n % batch else [])


def pour(cfg, params, rng, on_batch=None):
    """Pour cfg.column.n_particles disks (see the module docstring). Each batch's steps run in
    chunks of at most 0.25 t*, each followed by stages.Guard's checks (a blow-up stops the
    pour as it stops a stage); ``on_batch(k, n_batches, sim)`` is called after each batch's
    interval (progress). Returns (the heap's State one pour.interval after the last batch was
    placed, its Simulation, the largest overlap seen as (of the smaller radius, in d), the
    number of batches placed higher than pour.drop_height above the heap because the one
    before had not landed: the stream backed up, pour.interval too short)."""
    from granucol.core.simulation import Simulation
    from granucol.pipeline.stages import Guard, place_disks
    pr, spread = cfg.pour, cfg.material.size_spread
    half = 0.5 * pr.source_width
    sizes = batches(int(cfg.column.n_particles), pr.batch)
    steps = max(int(round(pr.interval / params.dt)), 1)
    chunk = max(int(0.25 / params.dt), 1)
    state = State.at_rest(np.zeros((0, 2)), np.zeros(0), half_width=half, side_walls=False)
    if cfg.floor.kind == "glued":
        from granucol.core.floor import glued_row
        state.glued_pos, state.glued_radius = glued_row(
            cfg.floor.diameter, cfg.floor.spacing, row_half_length(int(cfg.column.n_particles), spread))
        state.floor_top = cfg.floor.top
    peak, sim, backed_up = (0.0, 0.0), None, 0
    for k, b in enumerate(sizes):
        pos, radius = place_disks(b, half, spread, cfg.prepare.placement_pitch, rng)
        heap = source_base(state, half, FALLING_SPEED) + pr.drop_height
        clear = source_base(state, half) + BATCH_GAP   # above every disk still falling
        backed_up += clear > heap
        pos[:, 1] += max(heap, clear)
        state = grow(state, pos, radius, k * cfg.column.stripes // len(sizes))
        sim = Simulation(state, params)
        guard = Guard(sim, cfg)
        for done in range(0, steps, chunk):
            sim.run(min(chunk, steps - done))
            guard.check()
        peak = max(peak, guard.peak)
        state = sim.snapshot()
        if on_batch is not None:
            on_batch(k, len(sizes), sim)
    return state, sim, peak, backed_up
