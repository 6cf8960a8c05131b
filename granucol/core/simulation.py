"""The simulation state and the driver that steps it.

``State`` is the complete dynamical state (what a checkpoint holds). ``Simulation`` owns the
work arrays (neighbour list, per-pair history) and advances a State with the kernels; it never
decides when to stop or write: the stages in ``stages.py`` do that.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from granucol.kernels import cells as neighbors
from granucol.errors import BlowUp
from granucol.kernels import history
from granucol.kernels.records import Books, Disks, History, Lists, Walls
from granucol.kernels.model import model_of
from granucol.kernels.step import (ALL_PAIRS, DORMANT_PAIRS, FORCES_ONLY, KICK, KICKS, REC_FX,
                                   REC_FY, kernels)
from granucol.core.model import ModelParameters
from granucol.core.timing import Timer

MAX_DISTANCE = 1e6   # d: a disk farther than this from the origin means the run blew up
# Memory of a run, for the estimate made before it allocates (estimated_bytes): granucol bench
# measures 651 bytes per disk at 2.6 neighbour pairs per disk (its bytes_per_particle).
BYTES_PER_DISK = 750    # the State, the slot arrays, the books, the neighbour scan's scratch (27 x 8 bytes)
BYTES_PER_PAIR = 200    # neighbour lists, the pair record and history, the history table at a rebuild
DENSEST_PACKING = 0.9069   # area fraction of hexagonally packed equal disks


def wall_overlaps(pos, radius, side_walls: bool, half_width: float) -> np.ndarray:
    """[N, 3] the overlaps now (d) of each disk with the floor y = 0 and, when they stand,
    the walls x = -half_width and x = +half_width (0 where apart): what a law without a
    delta_max history (hooke) reports as its wall overlaps."""
    out = np.zeros((pos.shape[0], 3))
    out[:, 0] = np.maximum(radius - pos[:, 1], 0.0)
    if side_walls:
        out[:, 1] = np.maximum(radius - (pos[:, 0] + half_width), 0.0)
        out[:, 2] = np.maximum(radius - (half_width - pos[:, 0]), 0.0)
    return out


def estimated_pairs(n: int, size_spread: float, skin: float) -> float:
    """Upper estimate of the neighbour pairs of N disks: the partners within d_max + skin of
    each at the densest packing, at most N - 1 of them."""
    reach = 1.0 + size_spread + skin
    return 0.5 * n * min(max(n - 1, 0), 4.0 * DENSEST_PACKING * reach ** 2)


def estimated_bytes(n: int, size_spread: float, skin: float) -> float:
    """Upper estimate of the memory (bytes) a Simulation of N disks needs."""
    return BYTES_PER_DISK * n + BYTES_PER_PAIR * estimated_pairs(n, size_spread, skin)


@dataclass
class State:
    """Complete state of N disks, internal units (d, m, sqrt(d/g)).

    pos, vel, force: [N, 2]; omega, torque: [N]; radius, mass: [N]; stripe: [N] int tracer
    band; elastic: [N] stored spring energy (m g d); contact_keys: [K] the disk-disk contacts
    with history (see kernels/history.py; a key counts the glued disks after the N mobile
    ones: ids N .. N+G-1).
    The history block and the books, by the names the laws declare (kernels/model.py):
    contact_history {column: [K]} the disk-disk rows of each history column (HISTORY: e.g.
    delta_max (d), xi (d), phi (rad)), wall_history {column: [N, 3]} the same against (floor,
    left, right); losses {role: [N]} the cumulative loss of each channel (LOSS: e.g.
    hysteresis, friction, rolling; m g d). A Simulation makes them hold exactly its model's
    columns and roles (a missing one as zeros); ``State.at_rest`` leaves them empty.
    glued_pos [G, 2], glued_radius [G]: the fixed disks of a glued floor (core/floor.py; G = 0
    on the flat floor), never moved, outside every per-disk array above; floor_top: the
    height (d) potential energy is measured from (the row top; 0 on the flat floor).
    ref_pos [N, 2]: where the disks stood at the last neighbour rebuild (None: unknown, or a
    new start: the lists are built where the disks are); a Simulation built from a state
    that has it builds its lists there, so that a resumed run rebuilds when the
    uninterrupted one does (the same rebuild count).
    sleep [N, 4]: per disk, the quiet steps in a row (a whole number; asleep from
    params.sleep_steps on: run.sleep, kernels/step.py "Sleep") and the force (m g) and torque
    (m g d) it had when it fell asleep; zeros without sleep, and in files written before it
    existed.
    """
    pos: np.ndarray
    vel: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    stripe: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    elastic: np.ndarray
    contact_keys: np.ndarray
    contact_history: dict = field(default_factory=dict)
    wall_history: dict = field(default_factory=dict)
    losses: dict = field(default_factory=dict)
    side_walls: bool = True
    half_width: float = 0.0
    step: int = 0
    time: float = 0.0
    forces_valid: bool = False   # force/torque hold the forces at pos (needed to resume exactly)
    glued_pos: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    glued_radius: np.ndarray = field(default_factory=lambda: np.zeros(0))
    floor_top: float = 0.0
    ref_pos: np.ndarray = None
    sleep: np.ndarray = None

    ARRAYS = ("pos", "vel", "omega", "radius", "mass", "stripe", "force", "torque", "elastic",
              "contact_keys")
    BLOCKS = ("contact_history", "wall_history", "losses")   # {name: array} each

    def __post_init__(self):
        if self.sleep is None:
            self.sleep = np.zeros((self.pos.shape[0], 4))

    def adopt(self, columns: tuple, roles: tuple):
        """Make the history block hold exactly the history columns ``columns`` and the losses
        exactly the loss roles ``roles`` (a model's): those it lacks as zeros, others dropped."""
        n, k = self.n, np.asarray(self.contact_keys).size
        for block, names, shape in ((self.contact_history, columns, (k,)),
                                    (self.wall_history, columns, (n, 3)),
                                    (self.losses, roles, (n,))):
            kept = {name: block.get(name, np.zeros(shape)) for name in names}
            block.clear()
            block.update(kept)

    @property
    def n(self) -> int:
        """Mobile disks (the glued floor's are not counted)."""
        return self.pos.shape[0]

    @property
    def n_glued(self) -> int:
        return self.glued_radius.shape[0]

    @property
    def inertia(self) -> np.ndarray:
        """Moment of inertia of a uniform disk, I = m r^2 / 2."""
        return 0.5 * self.mass * self.radius ** 2

    @classmethod
    def at_rest(cls, pos, radius, stripe=None, half_width=0.0, side_walls=True) -> "State":
        """Disks at rest with no contact history; mass = (2r)^2 (a disk of diameter 1 weighs 1)."""
        n = pos.shape[0]
        z = lambda *shape: np.zeros(shape)  # noqa: E731
        return cls(pos=np.ascontiguousarray(pos, float), vel=z(n, 2), omega=z(n),
                   radius=np.ascontiguousarray(radius, float), mass=(2.0 * radius) ** 2,
                   stripe=np.zeros(n, np.int32) if stripe is None else stripe,
                   force=z(n, 2), torque=z(n), elastic=z(n),
                   contact_keys=np.zeros(0, np.int64),
                   side_walls=side_walls, half_width=half_width)

    def copy(self) -> "State":
        kw = {k: getattr(self, k).copy() for k in self.ARRAYS}
        kw.update({b: {name: a.copy() for name, a in getattr(self, b).items()} for b in self.BLOCKS})
        return State(**kw, side_walls=self.side_walls, half_width=self.half_width,
                     step=self.step, time=self.time, forces_valid=self.forces_valid,
                     glued_pos=self.glued_pos.copy(), glued_radius=self.glued_radius.copy(),
                     floor_top=self.floor_top,
                     ref_pos=None if self.ref_pos is None else self.ref_pos.copy(),
                     sleep=self.sleep.copy())


@dataclass
class Energies:
    """Sums over all disks, in m g d; ``dissipated`` {role: loss} has one entry per loss
    channel of the model (State.losses), also read as the attribute dissipated_<role>
    (dissipated_hysteresis, dissipated_friction, ...; AttributeError for a role the model
    lacks)."""
    potential: float
    kinetic: float
    rotational: float
    elastic: float
    dissipated: dict

    def __getattr__(self, name):
        role = name[len("dissipated_"):] if name.startswith("dissipated_") else None
        if role is not None and role in self.__dict__.get("dissipated", {}):
            return self.dissipated[role]
        raise AttributeError(f"{type(self).__name__} has no {name!r}")

    @property
    def total(self) -> float:
        total = self.potential + self.kinetic + self.rotational + self.elastic
        for loss in self.dissipated.values():   # left to right, as the channels are listed
            total += loss
        return total


# the per-disk slot arrays; diss_n, diss_t, diss_r are the books of the normal, tangential and
# rolling law (kernels/records.Books), the State's losses of the model's loss_roles
LOSS_SLOTS = ("diss_n", "diss_t", "diss_r")
SLOT_ARRAYS = ("pos", "vel", "omega", "force", "torque", "radius", "mass", "diss_n",
               "diss_t", "elastic", "diss_r", "sleep")
VECTORS = {"pos": 2, "vel": 2, "force": 2, "sleep": 4}   # [N, w] in a State, [w, N] in the slots


def _axis(name: str) -> int:
    """The disk axis of a slot array: 1 for the [w, N] blocks (VECTORS), 0 for the others."""
    return 1 if name in VECTORS else 0


def _to_slots(name: str, a: np.ndarray) -> np.ndarray:
    """A State-layout per-disk array ([N, 2] or [N]) in slot layout ([2, N] or [N]),
    C-contiguous."""
    return np.ascontiguousarray(a.T if name in VECTORS else a)


def _to_state(name: str, a: np.ndarray) -> np.ndarray:
    """A slot array in State layout ([N, 2] or [N]; a view)."""
    return a.T if name in VECTORS else a


class Simulation:
    """Advances a State with the kernels of its contact model. ``run(n)`` does n steps of size
    params.dt.

    The kernels work on copies of the per-disk arrays kept in *slot* order and layout: the
    State's [N, w] arrays (VECTORS: pos, vel, force, sleep) are [w, N] blocks in the slots, whose rows
    the kernels take as their 1-D x and y arrays (kernels/step.py). At every
    REORDER_EVERY-th neighbour rebuild the disks are re-sorted by linked cell (between two
    sorts no disk moves far: a few skins), so that neighbours are near in
    memory; ``ids[k]`` is the persistent id (index in the State) of slot k. Neighbour lists
    sum partners in id order and give each pair to its disk of smaller id, so the slot order
    never changes a result. Every public method reads the State into the slots first and
    writes the slots back when it changed them, so the State is always current and in id
    order between calls.

    The fixed disks of a glued floor (state.glued_pos) are slots too, with persistent ids
    N .. N+G-1 after the mobile disks and inverse mass and inertia 0, so the kernels move them
    by exactly nothing and a contact with one has m* = m_i; two of them are never neighbours.
    Only those within reach of a column disk are slots (``active``, chosen at every rebuild:
    closer than r + R + skin to one in x and in y), so the rest of the row costs nothing: a
    glued disk out of reach at a rebuild cannot touch a column disk before the next one (no
    disk moves skin/2 in between), and disks without partners add nothing to any sum, so the
    results do not depend on it (lazy_floor=False keeps the whole row, for tests). Their wall
    contacts (the row runs under the confining walls) act on them alone: the kernels compute
    them, but their losses and stored energy, their forces and their wall history are not
    kept; the glued disks' half of the stored energy of their contacts with column disks is
    kept (glued_elastic) and counted.

    The contact model (params.normal_law, params.tangential_law) picks
    the kernels (kernels/step.py), compiled once per process; kernel_options are for
    measurements only (see kernels.step.kernels)."""

    REORDER_EVERY = 8   # rebuilds between two sorts of the slots by cell (locality)

    def __init__(self, state: State, params: ModelParameters, kernel_options=None,
                 lazy_floor: bool = True, reorder_every: int = REORDER_EVERY):
        self.state = state
        self.params = params
        self.model = model_of(params)
        self.kernels = kernels(self.model, sleep=params.sleeps, **(kernel_options or {}))
        self.n_glued = state.n_glued
        self.n_all = state.n + self.n_glued      # persistent ids: mobile disks, then the glued floor
        self.ids = np.arange(state.n, dtype=np.int64)
        if self.n_glued:
            g = self.n_glued
            self.lazy_floor = lazy_floor
            # the glued disks' slot arrays (slot layout: [w, G] for VECTORS), by glued index
            self._glued = {name: np.zeros((VECTORS[name], g) if name in VECTORS else g)
                           for name in SLOT_ARRAYS}
            self._glued["pos"] = _to_slots("pos", np.array(state.glued_pos, float))
            self._glued["radius"] = np.array(state.glued_radius, float)
            self._glued["mass"] = (2.0 * self._glued["radius"]) ** 2
            self._glued["sleep"][0] = np.inf    # fixed: asleep for good (kernels/step.py Sleep)
            self._glued_by_x = np.argsort(self._glued["pos"][0], kind="stable")
        self.lists_from_last_rebuild = self._lists_hold(state)
        built_at = state.ref_pos if self.lists_from_last_rebuild else state.pos   # [N, 2]
        if self.n_glued:
            self.active = self._reach(built_at, state.radius)
            self.ids = np.concatenate([self.ids, state.n + self.active])
        self.rebuilds = 0
        self.reorder_every = max(int(reorder_every), 1)
        self._unsorted = True   # the slots are not sorted by cell (sorted at the next rebuild)
        self.timer = Timer()          # wall seconds per part of the work (core/timing.py)
        self._history_seconds = 0.0   # the history's share of the rebuild under way
        h_open, h_close = KICKS[params.integrator]
        self.prm = self.model.pack(params, h_open, h_close)
        self._lists = None
        self.loss_roles = self.model.loss_roles   # the State's losses of diss_n, diss_t, diss_r
        state.adopt(self.model.history_columns, self.loss_roles)
        self._pull()
        self._rebuild(state.contact_keys, self.model.history_from_state(
            state.contact_history, state.contact_keys.size), built_at)
        self._push()
        if not state.forces_valid:
            self.compute_forces(advance_history=False)
        elif params.sleeps or self.n_glued:
            self._pull()
            if params.sleeps:   # the dormant pairs' records, which the steps do not recompute
                self._forces(0.0, FORCES_ONLY, DORMANT_PAIRS, gather=False)
            if self.n_glued:    # the glued disks' share of the stored energy is not in the State
                self._elastic()
            self._push()

    def _lists_hold(self, state: State) -> bool:
        """Whether lists built at state.ref_pos hold for the disks where they are now: every
        disk within half a skin of it, as the kernels keep them between rebuilds (a state
        whose disks were moved since, or without ref_pos: build where they are)."""
        if state.ref_pos is None or state.ref_pos.shape != state.pos.shape or not state.n:
            return False
        d2 = np.sum((state.pos - state.ref_pos) ** 2, axis=1)
        return bool(np.max(d2) <= 0.25 * self.params.neighbor_skin ** 2)

    @property
    def fixed_from(self) -> int:
        """Persistent ids from this one on are glued (fixed) disks."""
        return self.state.n

    @property
    def glued_elastic(self) -> float:
        """The glued disks' half of the stored energy of their contacts (m g d)."""
        return float(np.sum(self._glued["elastic"])) if self.n_glued else 0.0

    def glued_positions(self) -> np.ndarray:
        """[G, 2] the fixed disks' centres as the kernels hold them now (those in the slots)
        or as the State has them (the others)."""
        if not self.n_glued:
            return np.zeros((0, 2))
        out = self._glued["pos"].T.copy()
        glued = self.ids >= self.state.n
        out[self.ids[glued] - self.state.n] = self.slots["pos"][:, glued].T
        return out

    def _reach(self, pos, radius) -> np.ndarray:
        """Sorted indices of the glued disks within reach of the mobile disks (pos [N, 2],
        radius [N]): closer than r_i + R_k + skin in x and in y to one of them (all of them
        with lazy_floor off)."""
        g = self.n_glued
        if not self.lazy_floor:
            return np.arange(g, dtype=np.int64)
        gp, gr = self._glued["pos"].T, self._glued["radius"]      # [G, 2], [G]
        c = radius + float(gr.max()) + self.params.neighbor_skin
        near = (pos[:, 1] - c < gp[:, 1].max()) & (pos[:, 1] + c > gp[:, 1].min())
        by_x = self._glued_by_x
        gx = gp[by_x, 0]
        lo = np.searchsorted(gx, pos[near, 0] - c[near], "left")
        hi = np.searchsorted(gx, pos[near, 0] + c[near], "right")
        cover = np.bincount(lo, minlength=g + 1) - np.bincount(hi, minlength=g + 1)
        return np.sort(by_x[np.cumsum(cover[:g]) > 0]).astype(np.int64)

    def _local(self) -> np.ndarray:
        """Per slot, its index in [mobile disks (id order), then the active glued disks]."""
        n = self.state.n
        return np.where(self.ids < n, self.ids, n + np.searchsorted(self.active, self.ids - n))

    def _refresh_glued(self):
        """At a rebuild: the glued disks within reach of the mobile disks now become the
        slots' (the mobile slots and their wall history kept, the glued ones from their
        constants; _rebuild sorts the slots afterwards)."""
        n, d = self.state.n, self.slots
        mobile = self.ids < n
        new = self._reach(d["pos"][:, mobile].T, d["radius"][mobile])
        if np.array_equal(new, self.active):
            return
        take = np.flatnonzero(mobile)[np.argsort(self.ids[mobile], kind="stable")]   # id order
        self.slots = {name: np.ascontiguousarray(np.concatenate(
            [np.take(d[name], take, axis=_axis(name)),
             np.take(self._glued[name], new, axis=_axis(name))], axis=_axis(name)))
            for name in SLOT_ARRAYS}
        h = self.model.width
        wh = self.whist.reshape(h, 3, -1)[:, :, take]
        self.whist = np.ascontiguousarray(np.concatenate(
            [wh, np.zeros((h, 3, new.size))], axis=2).reshape(h, -1))
        self.active = new
        self.ids = np.concatenate([np.arange(n, dtype=np.int64), n + new])
        self._unsorted = True
        self._inverse_masses()

    def _inverse_masses(self):
        """inv_mass, inv_inertia of the slots: 0 for the glued disks."""
        mass, radius = self.slots["mass"], self.slots["radius"]
        mobile = self.ids < self.state.n
        self.inv_mass = np.where(mobile, 1.0 / mass, 0.0)
        self.inv_inertia = np.where(mobile, 1.0 / (0.5 * mass * radius ** 2), 0.0)

    def radius_of(self, disk_id: int) -> float:
        """Radius (d) of a persistent id, mobile or glued."""
        n = self.state.n
        return float(self.state.radius[disk_id] if disk_id < n else self.state.glued_radius[disk_id - n])

    # -- slots -------------------------------------------------------------------------
    def _per_disk(self) -> dict:
        """{slot array name: the State's array of it, by id}: the State's fields, and for
        LOSS_SLOTS its losses of the model's loss roles (normal, tangential, rolling)."""
        s = self.state
        out = {name: getattr(s, name) for name in SLOT_ARRAYS if name not in LOSS_SLOTS}
        out.update(zip(LOSS_SLOTS, (s.losses[role] for role in self.loss_roles)))
        return out

    def _pull(self):
        """Copy the State's per-disk arrays into slot order (the [N, 2] ones as [2, N] blocks,
        whose rows the kernels take as x and y arrays)."""
        s, order = self.state, self.ids
        self._reach_cache = None
        if self.n_glued:
            self._pull_glued()
            return
        arrays = self._per_disk()
        self.slots = {name: _to_slots(name, arrays[name][order]) for name in SLOT_ARRAYS}
        self.whist = np.ascontiguousarray(    # [H, 3N], column w N + i (kernels/model.py)
            self.model.history_from_state(
                {c: a[order].T for c, a in s.wall_history.items()}, 3 * order.size).T)
        mass, radius = self.slots["mass"], self.slots["radius"]
        self.inv_mass = 1.0 / mass
        self.inv_inertia = 1.0 / (0.5 * mass * radius ** 2)

    def _pull_glued(self):
        """_pull with the glued floor: its active disks appended (ids N ..), inverse mass and
        inertia 0, no wall history."""
        s, act = self.state, self.active
        loc = self._local()
        arrays = self._per_disk()
        self.slots = {name: _to_slots(name, np.concatenate(
            [arrays[name], _to_state(name, self._glued[name])[act]])[loc])
            for name in SLOT_ARRAYS}
        zeros = np.zeros((act.size, 3))
        self.whist = np.ascontiguousarray(self.model.history_from_state(
            {c: np.concatenate([a, zeros])[loc].T for c, a in s.wall_history.items()},
            3 * loc.size).T)
        self._inverse_masses()

    def _push(self):
        """Write the slots back into the State (id order)."""
        s, order = self.state, self.ids
        if self.n_glued:
            self._push_glued()
            return
        for name, a in self._per_disk().items():
            a[order] = _to_state(name, self.slots[name])
        for c, col in self.model.history_to_state(self.whist.T).items():
            s.wall_history[c][order] = col.reshape(3, -1).T

    def _push_glued(self):
        """_push with the glued floor: the mobile disks to the State; of the glued disks only
        their share of the stored energy is kept."""
        s, n = self.state, self.state.n
        loc = self._local()
        for name, a in self._per_disk().items():
            slot = _to_state(name, self.slots[name])
            full = np.empty_like(slot)
            full[loc] = slot
            a[:] = full[:n]
            if name == "elastic":
                self._glued["elastic"] = np.zeros(self.n_glued)
                self._glued["elastic"][self.active] = full[n:]
        for c, hist in self.model.history_to_state(self.whist.T).items():
            full = np.empty((self.ids.size, 3))
            full[loc] = hist.reshape(3, -1).T
            s.wall_history[c][:] = full[:n]

    def _reorder(self):
        """Sort the slots by linked cell (locality); results do not depend on it."""
        d = self.slots
        self._permute(neighbors.spatial_order(np.ascontiguousarray(d["pos"].T), d["radius"],
                                              self.params.neighbor_skin))

    def _permute(self, perm):
        """Put the slots in the order perm [N] (slot k takes old slot perm[k])."""
        d = self.slots
        for name in SLOT_ARRAYS:
            d[name] = np.ascontiguousarray(np.take(d[name], perm, axis=_axis(name)))
        n, h = self.ids.size, self.model.width
        self.whist = np.ascontiguousarray(self.whist.reshape(h, 3, n)[:, :, perm].reshape(h, 3 * n))
        self.inv_mass = np.ascontiguousarray(self.inv_mass[perm])
        self.inv_inertia = np.ascontiguousarray(self.inv_inertia[perm])
        self.ids = np.ascontiguousarray(self.ids[perm])

    # -- neighbour list and history -------------------------------------------------------
    def _previous_pairs(self):
        """The pair list's history as history.carry takes it: (pairs owned per slot, partner
        ids, hist [H, P], slot of each persistent id)."""
        pair_j, pair_start = self._lists.pair_j, self._lists.pair_start
        slot_of = np.full(self.n_all, -1, np.int64)
        slot_of[self.ids] = np.arange(self.ids.size)
        return (np.asarray(pair_start, np.int64), self.ids[pair_j], self._hist, slot_of)

    def _rebuild(self, keys=None, rows=None, built_at=None, previous=None):
        """New slot order and neighbour lists, the contact history carried over: from the
        previous lists (``previous``, _previous_pairs) or from rows (keys by id, rows [K, H]:
        a State's). The lists are built for the positions ``built_at`` ([N, 2] by id: a
        resumed run's positions at its last rebuild; None: where the disks are)."""
        n = self.n_all
        if self.rebuilds % self.reorder_every == 0 or self._unsorted:
            self._reorder()
            self._unsorted = False
        d = self.slots
        at = d["pos"] if built_at is None else \
            np.concatenate([built_at, self._glued["pos"].T if self.n_glued else np.zeros((0, 2))])[self.ids].T
        nbr_start, _, nbr_pair, nbr_split, pair_i, pair_j = neighbors.neighbor_lists(
            np.ascontiguousarray(at.T), d["radius"], self.params.neighbor_skin, self.ids,
            self.fixed_from)
        t0 = self.timer.clock()
        n_pairs = pair_i.size
        pair_start = np.zeros(nbr_split.size + 1, np.int64)   # slot i owns pair_start[i]...
        np.cumsum(nbr_start[1:] - nbr_split, out=pair_start[1:])
        self._hist = np.empty((self.model.width, n_pairs))          # [H, P]
        if previous is not None:
            history.carry(*previous, self.ids, pair_start, pair_j, self._hist)
        else:
            tk, tr, shift = history.build_table(keys, rows)
            history.fetch(tk, tr, shift, pair_i, pair_j, self.ids, n, self._hist)
        self._history_seconds += self.timer.clock() - t0
        # the pair record [P, RECORD] and the per-owner losses [N, L], which kernels.step
        # takes flat (rec[RECORD p + c], own[L i + c])
        self._rec = np.zeros((n_pairs, self.kernels.record))
        self._own = np.zeros((nbr_split.size, self.kernels.losses))
        nbr_entry = neighbors.signed_entries(nbr_start, nbr_split, nbr_pair)   # owner in the sign
        self._lists = Lists(*(np.ascontiguousarray(a, self.kernels.index)
                              for a in (nbr_start, nbr_split, nbr_entry, pair_i, pair_j,
                                        pair_start)))
        self.ref_pos = np.array(at, order="C")   # [2, N], as the slots
        self._reach_cache = None                 # _floor_reach of the new lists
        self.rebuilds += 1

    def _rebuild_now(self):
        t0 = self.timer.clock()
        self._history_seconds = 0.0
        self._rebuild_checked()
        self.timer.add("history", self._history_seconds)
        self.timer.add("rebuild", self.timer.clock() - t0 - self._history_seconds)

    def _rebuild_checked(self):
        pos = self.slots["pos"]
        if not np.isfinite(pos).all():
            raise BlowUp(f"the run blew up at t* ~ {self.state.time:.3f} (non-finite positions)")
        if np.abs(pos).max() > MAX_DISTANCE:
            raise BlowUp(f"the run blew up at t* ~ {self.state.time:.3f} (disks flew beyond "
                         f"{MAX_DISTANCE:g} d)")
        t0 = self.timer.clock()
        previous = self._previous_pairs()    # by persistent ids, before the slots change
        self._history_seconds += self.timer.clock() - t0
        if self.n_glued:
            self._refresh_glued()
        self._rebuild(previous=previous)

    def rebuild(self):
        """Rebuild the neighbour list now, carrying the contact history over.
        Raises BlowUp when positions are not finite or farther than MAX_DISTANCE from the
        origin (the cell grid cannot hold them; no physical run gets there)."""
        self._pull()
        self._rebuild_now()
        self._push()

    def _live_rows(self):
        """The live contacts as (keys [K], rows [K, H]), sorted by key (for files)."""
        pi, pj = self._lists.pair_i, self._lists.pair_j
        keys, rows = history.active_rows(pi, pj, self.ids, self.n_all, self._hist)
        order = np.argsort(keys, kind="stable")
        return keys[order], rows[order]

    def contact_history(self) -> tuple[np.ndarray, dict]:
        """Live disk-disk contacts: (keys [K], {history column: values [K]} of every column of
        the model), sorted by key (keys from ids, so the rows do not depend on the slot
        order)."""
        keys, rows = self._live_rows()
        return keys, self.model.history_to_state(rows)

    @property
    def n_pairs(self) -> int:
        return self._lists.pair_i.size

    def _records(self):
        """The kernels' records (kernels/records.py) over the slot arrays: (disks, lists,
        history, walls, books)."""
        s, d = self.state, self.slots
        disks = Disks(pos_x=d["pos"][0], pos_y=d["pos"][1], vel_x=d["vel"][0],
                      vel_y=d["vel"][1], omega=d["omega"], force_x=d["force"][0],
                      force_y=d["force"][1], torque=d["torque"], radius=d["radius"],
                      mass=d["mass"], inv_mass=self.inv_mass, inv_inertia=self.inv_inertia,
                      ref_x=self.ref_pos[0], ref_y=self.ref_pos[1], sleep=d["sleep"].reshape(-1))
        h_r, w_r = self._rolling_rows()
        hist = History(h_n=self._hist[0], h_t=self._hist[1], h_r=h_r, w_n=self.whist[0],
                       w_t=self.whist[1], w_r=w_r)
        walls = Walls(side_walls=bool(s.side_walls), half_width=float(s.half_width),
                      floor_reach=self._floor_reach())
        books = Books(rec=self._rec.reshape(-1), own=self._own.reshape(-1),
                      diss_n=d["diss_n"], diss_t=d["diss_t"], diss_r=d["diss_r"])
        return disks, self._lists, hist, walls, books

    def _floor_reach(self) -> int:
        """1 + the last slot whose floor contact is closed or can close before the next
        rebuild: a disk whose floor history is not zero, or that stood at the last rebuild
        within half a skin of the floor (between rebuilds no disk moves farther than that
        from where it stood; advance rebuilds first). The slots are sorted by rows of cells
        from the floor up, so these are the first slots of the bottom row or two; the
        collapse's gather skips the floor for the others (the same bits: for them it would
        add nothing). Computed once per rebuild and per copy into the slots (_pull): a
        value computed since the last rebuild stays a bound until the next one, and any
        bound gives the same bits."""
        if self._reach_cache is None:
            n = self.ids.size
            near = self.ref_pos[1] - self.slots["radius"] <= 0.5 * self.params.neighbor_skin + 1e-9
            near |= (self.whist[:, :n] != 0.0).any(axis=0)
            last = np.flatnonzero(near)
            self._reach_cache = int(last[-1]) + 1 if last.size else 0
        return self._reach_cache

    _NONE = np.zeros(0)

    def _rolling_rows(self):
        """(pair history, wall history) of the rolling law; empty arrays, never read, for a
        model without one."""
        if not self.model.rolls:
            return self._NONE, self._NONE
        return self._hist[2], self.whist[2]

    def _elastic(self):
        s, d = self.state, self.slots
        disks, lists, hist, walls, _ = self._records()
        self.kernels.elastic_energy(disks, lists, hist, walls, self.prm, d["elastic"])
        if self.n_glued and s.side_walls:   # a glued disk's wall overlaps store nothing
            alone = np.empty(self.ids.size)
            self.kernels.elastic_energy(disks, lists, hist, walls._replace(side_walls=False),
                                        self.prm, alone)
            glued = self.ids >= s.n
            d["elastic"][glued] = alone[glued]

    # -- stepping ----------------------------------------------------------------------
    def compute_forces(self, advance_history=True):
        """Forces at the current positions; with advance_history=False the tangential
        springs are not stretched (for a first evaluation)."""
        self._pull()
        self._forces(self.params.dt if advance_history else 0.0, FORCES_ONLY)
        self._elastic()
        self._push()
        self.state.forces_valid = True

    def _forces(self, dt_slip, mode, pairs=ALL_PAIRS, gather=True):
        """The kernels' forces (kernels/step.py compute_forces; gather=False: the pair records
        alone)."""
        records = self._records()
        if gather:
            self.kernels.compute_forces(*records, self.prm, dt_slip, mode, pairs)
        else:
            disks, lists, hist, _, books = records
            self.kernels.pair_forces(disks, lists, hist, books, self.prm, dt_slip, pairs)

    def run(self, n_steps: int):
        """Advance n_steps steps (the wall time of each part added to self.timer)."""
        s, timer, clock = self.state, self.timer, self.timer.clock
        with timer.section("slots"):
            self._pull()
        done = 0
        while done < n_steps:
            t0 = clock()
            k, needs_rebuild = self.kernels.advance(n_steps - done, *self._records(), self.prm)
            done += k
            timer.add("steps", clock() - t0)
            if needs_rebuild:
                self._rebuild_now()                     # times itself: rebuild, history
                t0 = clock()
                self._forces(self.params.dt, KICK)      # completes the drifted step
                timer.add("steps", clock() - t0)
                done += 1
        if n_steps:
            with timer.section("energy"):
                self._elastic()
        with timer.section("slots"):
            self._push()
        s.step += n_steps
        s.time = s.step * self.params.dt

    def set_side_walls(self, on: bool):
        """Put the confining walls in place or remove them (clearing their history)."""
        s = self.state
        s.side_walls = on
        if not on:
            for a in s.wall_history.values():
                a[:, 1:] = 0.0
        self.compute_forces(advance_history=False)

    # -- observables -------------------------------------------------------------------
    def energies(self) -> Energies:
        """Of the mobile disks; the potential energy from the floor's top (state.floor_top), the
        stored energy with the glued disks' share of their contacts."""
        s = self.state
        g = self.params.gravity
        if self.n_glued or s.floor_top:
            return Energies(
                potential=float(np.sum(s.mass * g * (s.pos[:, 1] - s.floor_top))),
                kinetic=float(0.5 * np.sum(s.mass * np.sum(s.vel ** 2, axis=1))),
                rotational=float(0.5 * np.sum(s.inertia * s.omega ** 2)),
                elastic=float(np.sum(s.elastic)) + self.glued_elastic,
                dissipated=self._losses())
        return Energies(
            potential=float(np.sum(s.mass * g * s.pos[:, 1])),
            kinetic=float(0.5 * np.sum(s.mass * np.sum(s.vel ** 2, axis=1))),
            rotational=float(0.5 * np.sum(s.inertia * s.omega ** 2)),
            elastic=float(np.sum(s.elastic)),
            dissipated=self._losses())

    def _losses(self) -> dict:
        """{loss role: the sum of its channel over the mobile disks (m g d)}."""
        return {role: float(np.sum(a)) for role, a in self.state.losses.items()}

    def max_overlap(self) -> tuple[float, int, int]:
        """Deepest overlap of any live contact during its life (delta_max), as a fraction of
        the smaller radius, with the disks involved (j = -1: floor or wall; j >= N: a glued
        disk, radius_of(j))."""
        s = self.state
        pi, pj = self._lists.pair_i, self._lists.pair_j
        radius = self.slots["radius"]
        best, bi, bj = 0.0, -1, -1
        if pi.size:
            if "delta_max" in self.model.history_names:
                pdm = self._hist[self.model.history_names.index("delta_max")]
            else:       # a law without that history: the overlaps now
                pos = self.slots["pos"].T       # [N, 2]
                pdm = np.maximum(radius[pi] + radius[pj]
                                 - np.hypot(*(pos[pj] - pos[pi]).T), 0.0)
            frac = pdm / np.minimum(radius[pi], radius[pj])
            k = int(np.argmax(frac))
            best, bi, bj = float(frac[k]), int(self.ids[pi[k]]), int(self.ids[pj[k]])
        walls = s.wall_history["delta_max"] if "delta_max" in s.wall_history else \
            wall_overlaps(s.pos, s.radius, s.side_walls, s.half_width)   # a law without it: now
        wall = walls.max(axis=1) / s.radius
        k = int(np.argmax(wall))
        if wall[k] > best:
            best, bi, bj = float(wall[k]), k, -1
        return best, bi, bj

    def contact_forces(self):
        """Disk-disk contacts of the last force evaluation: (id_i [C], id_j [C], F_n [C], F_t [C]),
        persistent ids (id_i < id_j; ids >= N are glued disks), F_n >= 0 the normal force and
        F_t the tangential force on i along t = n rotated by +90 deg, n from i to j (m g)."""
        pi, pj = self._lists.pair_i, self._lists.pair_j
        fx, fy = self._rec[:, REC_FX], self._rec[:, REC_FY]
        pos = self.slots["pos"].T       # [N, 2]
        d = pos[pj] - pos[pi]
        dist = np.hypot(d[:, 0], d[:, 1])
        closed = dist < self.slots["radius"][pi] + self.slots["radius"][pj]
        nx, ny = d[closed, 0] / dist[closed], d[closed, 1] / dist[closed]
        f_n = -(fx[closed] * nx + fy[closed] * ny)
        f_t = -fx[closed] * ny + fy[closed] * nx
        return self.ids[pi[closed]], self.ids[pj[closed]], f_n, f_t

    def snapshot(self) -> State:
        """A copy of the state with the contact rows filled in (for files)."""
        keys, cols = self.contact_history()
        st = self.state.copy()
        st.contact_keys = keys
        mobile = self.ids < st.n
        st.ref_pos = np.empty((st.n, 2))
        st.ref_pos[self.ids[mobile]] = self.ref_pos[:, mobile].T
        st.contact_history = cols
        return st
