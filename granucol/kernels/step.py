"""The step kernels of a contact model: pair forces, the per-disk gather with walls and the
Verlet kicks, and the compiled loop that runs steps between neighbour-list rebuilds.

Owns: how a contact's geometry is handed to the laws, the per-pair force record, the energy
books, the integrators' kicks, and the order of every sum (which keeps the results the same
for any thread count, slot order and rebuild schedule).

``kernels(model)`` builds the kernels of a ContactModel once per process, with the laws'
functions closed over (numba inlines them; nothing in the hot loop depends on which law it
is), and keeps them; numba caches their machine code on disk like any other kernel.

Conventions (2D, z out of the plane; internal units d, m, sqrt(d/g)). For a pair (i, j), i the
disk of smaller persistent id: n = (x_j - x_i)/|x_j - x_i|, t = (-n_y, n_x), overlap
delta = r_i + r_j - |x_j - x_i|. The contact point is the middle of the overlap, at lever arms
l_i = r_i - delta/2 and l_j = r_j - delta/2 (the same point seen from both disks, so angular
momentum is conserved exactly). Relative velocity of j against i: normal approach speed
v_n = -(v_j - v_i).n, tangential slip speed v_t = (v_j - v_i).t - (omega_i l_i + omega_j l_j).
Force on i: -F_n n + F_t t; on j the opposite; torques l_i F_t on i and l_j F_t on j. With a
rolling law, the couple M on i and -M on j from the relative rotation omega_i - omega_j
(omega_i against a wall) and R* = r_i r_j/(r_i + r_j) (r_i against a wall) adds to them.
Effective mass m* = m_i m_j/(m_i + m_j). A wall is a body at rest (j's velocity zero, m* = m_i)
with n pointing from the disk into the wall: the floor y = 0 and, while confining, x = -/+ R0.

The kernels take their arrays in named records (kernels/records.py: Disks, Lists, History,
Walls, Books), built by Simulation._records. Build: _laws (the laws' functions and the flags
the code is compiled with), _contact_kernels (one contact, the pair kernel), _book_kernels
(the stored energy), _integration_kernels (the gather fused with the kicks, the step loop).

Arrays (the records' fields; slot order, C-contiguous, all 1-D; N the number of slots: the
mobile disks and, on a glued floor, its disks within reach, core/simulation.py):
    pos_x, pos_y, vel_x, vel_y [N] (d, sqrt(g d)); force_x, force_y [N] (m g); ref_x, ref_y [N]
        (positions at the last rebuild): each vector as two separate arrays, x and y, not one
        [N, 2] block (0.90x the two kernels' time on an Intel Xeon, the same bits;
        CHANGELOG.md). The Simulation holds each x, y couple as the two rows of one
        C-contiguous [2, N] array (slots["pos"][0] is pos_x, ref_pos[1] is ref_y), the State
        as [N, 2];
    omega, torque [N]; radius, mass, inv_mass, inv_inertia [N] (inv_mass and inv_inertia 0
        for a glued disk: the kicks move it by exactly nothing);
    nbr_start [N+1], nbr_split [N], nbr_entry [M]: the full neighbour list (cells.py), entry
        k of disk i refers to pair p = nbr_entry[k] when i owns it (k >= nbr_split[i]) and
        holds -p - 1 when its partner does (cells.signed_entries);
    pair_i, pair_j [P], pair_start [N+1]: the pairs, grouped by owner: disk i owns pairs
        pair_start[i] ... pair_start[i+1] - 1, in the order of its entries k >= nbr_split[i];
        h_n, h_t, h_r [P]: per-pair history of the normal, the tangential and the rolling law
        (rows of the [H, P] block, model.py); w_n, w_t, w_r [3N]: wall history, index w N + i
        (each wall's history contiguous over the disks); h_r, w_r and the rolling book
        diss_r are empty arrays, never read, in a model without a rolling law: its kernels
        are built without the rolling code (ROLL below);
    (A law without history gets a row of zeros that stays zero, so the loops never branch on
    the model; the laws take and return scalars.)
    rec [RECORD P]: the per-pair record written by pair_forces and read by the gather, the
        values of pair p at rec[RECORD p + c], c = REC_FX, REC_FY (force on the owner), REC_TI,
        REC_TJ (torques on owner and partner), with sleep also REC_STIRRED (RECORD 5 then; see
        Sleep): one flat array with a compile-time stride,
        not a 2-D [P, 4] block (numba's pair loop ran 1.8x slower writing a [P, 6] block and
        1.7x with a tuple of arrays) nor four arrays (one pointer for the four: with four,
        and the rolling history, LLVM compiles the rolling kernel's pair loop with a pointer
        increment per array and per pair, which made it markedly slower than the two-law
        loop on open pairs alone; CHANGELOG.md);
    own [L N]: this step's losses of the pairs disk i owns, at own[L i + c] for c = 0 (the
        normal law's), 1 (the tangential law's) and, with a rolling law (L = 3), 2 (the rolling
        law's), summed by pair_forces in pair order (the order in which per-pair loss records
        would be summed: the same bits as summing them in the gather) and read by the gather;
    diss_n, diss_t, diss_r [N]: cumulative normal-, tangential- and rolling-law losses per
        disk (m g d), each pair's loss booked to the disk that owns it (smaller id), each wall
        contact's to its disk: only the sums mean anything; elastic [N]: stored spring energy
        (m g d), split half-and-half;
    prm: the packed parameters (model.GLOBAL, then the laws').
Every parallel loop writes only its own index (disk i, or the pairs disk i owns); a disk sums
its partners in id order, and open pairs add exact zeros. The gather is compiled twice
(make_gather): for the collapse's steps (no side walls, KICK_DRIFT: compile-time constants)
and in general. A law's stored energy of a zero history must be +0.0: pair_forces books an
open pair's opening loss from its springs without testing whether it just opened (the same
bits, no branch), and with a MARKED model passes by the pairs open at the last step too.

Sleep (run.sleep; kernels built with SLEEP, otherwise without a line of it). disks.sleep
[4N] holds per disk i the full steps in a row at which it was quiet (sleep[i]: slower than
sleep_speed, |v| + |omega| r, after the closing kick, and none of its contacts stirred: the
record's fifth value, REC_STIRRED, is 1 for a touching pair either of whose disks moved at
sleep_speed or faster at this step's pair forces) and, from the step it fell asleep, its
net force and torque then (gravity included; sleep[N + i], sleep[2N + i], sleep[3N + i]:
a resting disk's net force is not zero but the contact network's vibration, ~0.1-0.5 m g).
From sleep_steps on the disk is asleep: its velocities are set to zero (the kinetic energy it
had, below m sleep_speed^2 / 2, booked with the friction work) and the kicks and drift pass
it by, like a glued disk's. The gather still sums its forces, and it wakes (its count back to
0, starting again from rest) at the first step a contact is stirred or its force or torque
/ r differs from the one it fell asleep with by more than wake_force m g: a disk that lands
on it, a neighbour that moves away. So a disk sleeps only in a neighbourhood at rest, the way
physics engines put islands of touching bodies to sleep, and a flank whose disks stop and
start one at a time stays awake.
A pair of two disks asleep for more than one step is dormant: nothing in it changes (both at
rest where they are), so pair_forces(AWAKE_PAIRS) passes it by and its record, computed the
step after the later of the two fell asleep, at rest, holds; a full step (ALL_PAIRS: after a
rebuild, whose record starts at zero) computes it again to the same values, and a resumed
run rebuilds the dormant records alone (DORMANT_PAIRS, at dt_slip 0). A glued disk counts as
asleep for good (sleep infinite). Every decision is the disk's own, from its own sums and its
contacts' records of this step, so the results do not depend on the thread count.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from numba import njit, prange

from granucol.kernels.model import (DT, GRAVITY, H_CLOSE, H_OPEN, MU, MU_WALL, QUARTER_SKIN2,
                                    SLEEP_SPEED, SLEEP_STEPS, WAKE_FORCE2, ContactModel)

FLOOR, LEFT, RIGHT = 0, 1, 2
FORCES_ONLY, KICK, KICK_DRIFT = 0, 1, 2   # what the gather does after the forces
# The hot loops index with unsigned integers (U): numba indexes a signed one through Python's
# wrap-around test for a negative index, whose per-array shape operands crowd the registers
# (the pair loop spilled them to the stack); the same bits
U = np.uint64
KICKS = {"verlet": (0.5, 0.5), "euler": (1.0, 0.0)}   # (h_open, h_close) in units of dt
ALL_PAIRS, AWAKE_PAIRS, DORMANT_PAIRS = 0, 1, 2   # which pairs pair_forces computes (Sleep)
RECORD = 4          # values per pair in the record: fx, fy, torque i, torque j
REC_FX, REC_FY, REC_TI, REC_TJ = range(RECORD)
REC_STIRRED = RECORD   # with SLEEP a fifth: 1.0 when the pair touches and either disk moves

_BUILT: dict = {}


def kernels(model: ContactModel, index32: bool = False, sleep: bool = False) -> SimpleNamespace:
    """The compiled kernels of a model (built once per process and options).

    index32: neighbour and pair lists in 32-bit integers (for measurement; the kernels compile
    for whichever they get). sleep: built with the sleep code (Sleep above; without it the
    kernels hold none). The energy books and the displacement test are always on."""
    key = (model.normal, model.tangential, model.rolling, bool(sleep))
    if key not in _BUILT:
        _BUILT[key] = _build(model, bool(sleep))
    k = _BUILT[key]
    return SimpleNamespace(**vars(k), index=np.int32 if index32 else np.int64)


def _stable(tag: str, *fns):
    """Give compiled functions a fixed identity. A kernel that closes over other compiled
    functions is cached by numba under a hash of their pickles, which hold each function's
    uuid; a random uuid per process would make every process compile afresh (and grow the
    cache without end). The kernels also get a qualified name per model (jit in _build):
    with one name for all models, the machine code of two models loaded from the cache into
    one process can share symbol names, and the second model then runs the first's code."""
    for f in fns:
        f._set_uuid(f"{tag}.{f.py_func.__name__}")
    return fns if len(fns) > 1 else fns[0]


def _build(model: ContactModel, sleep: bool):
    """The kernels of a model, from its laws: the contact kernels, the books (stored
    energy) and the integration (the gather fused with the kicks, the step loop)."""
    laws = _laws(model, sleep)
    contact = _contact_kernels(laws)
    books = _book_kernels(laws, contact)
    steps = _integration_kernels(laws, contact)
    return SimpleNamespace(model=model, record=laws.RECORD, losses=laws.L,
                           pair_forces=contact.pair_forces, elastic_energy=books.elastic_energy,
                           **vars(steps))


def _laws(model: ContactModel, sleep: bool) -> SimpleNamespace:
    """The laws' kernel functions of a model (with fixed identities, _stable), the flags its
    kernels are compiled with (ROLL, MARKED, L, SLEEP) and the `jit` that names them per
    model."""
    nlaw, tlaw, rlaw = model.laws
    PN, PT, PR = model.offsets()
    # ROLL is a constant of the compiled code: without a rolling law every `if ROLL:` branch
    # is dropped and the kernels run the arithmetic of the two-law model, bit for bit
    roll = bool(rlaw.ACTIVE)
    # MARKED: the normal law's history is not zero after any step in contact (walton_braun's
    # delta_max), so an open pair whose normal history is zero was open at the last step too:
    # its history and record hold zeros already and its losses are zero, and pair_forces
    # passes it by without a store (the same bits; see pair_forces)
    marked = bool(getattr(nlaw, "MARKS_CONTACT", False) and getattr(tlaw, "UNLOADED_ZERO", False)
                  and (not roll or getattr(rlaw, "UNLOADED_ZERO", False)))
    name = (f"{model.normal}.{model.tangential}" + (f".{model.rolling}" if roll else "")
            + (".sleep" if sleep else ""))
    tag = f"granucol.kernels.step.{name}"

    def jit(**options):
        """njit, with a name and an identity of this model's own (see _stable)."""
        def wrap(fn):
            fn.__qualname__ = f"{fn.__qualname__}__{name.replace('.', '__')}"
            return _stable(tag, njit(**options)(fn))
        return wrap
    out = SimpleNamespace(ROLL=roll, MARKED=marked, L=2 + roll, SLEEP=sleep,
                          RECORD=RECORD + sleep, jit=jit)
    # L: loss channels per disk in own (normal, tangential[, rolling])
    out.normal_load, out.normal_force, out.normal_stored = _stable(tag + ".normal",
                                                                   *nlaw.make(PN))
    out.tangential_load, out.tangential_force, out.tangential_stored = _stable(
        tag + ".tangential", *tlaw.make(PT))
    out.rolling_load, out.rolling_torque, out.rolling_stored = _stable(tag + ".rolling",
                                                                       *rlaw.make(PR))
    return out


def _contact_kernels(laws: SimpleNamespace) -> SimpleNamespace:
    """One contact's forces (contact), a wall's geometry, and the pair kernel."""
    ROLL, MARKED, L, SLEEP, jit = laws.ROLL, laws.MARKED, laws.L, laws.SLEEP, laws.jit
    REC = laws.RECORD
    normal_load, normal_force = laws.normal_load, laws.normal_force
    tangential_load, tangential_force = laws.tangential_load, laws.tangential_force
    tangential_stored = laws.tangential_stored
    rolling_load, rolling_torque, rolling_stored = (laws.rolling_load, laws.rolling_torque,
                                                    laws.rolling_stored)

    @jit(inline="always")
    def contact(delta, n, dv, spin, inv_m_sum, mu, cn, ct, h, dt_slip):
        """One contact: (fx, fy on the first body, F_t, |F_n|, normal loss, tangential loss,
        new normal and tangential history). n = (n_x, n_y); dv = (dv_x, dv_y), the velocity
        of the second body relative to the first; spin = omega_i l_i + omega_j l_j;
        inv_m_sum = 1/m_eff; cn, ct: the normal and tangential laws' loaded parameters;
        h = (normal, tangential) history values."""
        nx, ny = n
        dvx, dvy = dv
        v_n = -(dvx * nx + dvy * ny)
        v_t = dvx * (-ny) + dvy * nx - spin
        fn, ln, hn = normal_force(delta, v_n, inv_m_sum, dt_slip, cn, h[0])
        ft, lt, ht = tangential_force(v_t * dt_slip, v_t, abs(fn), mu, inv_m_sum, dt_slip, ct,
                                      h[1])
        return -fn * nx - ft * ny, -fn * ny + ft * nx, ft, abs(fn), ln, lt, hn, ht

    @jit(cache=True, parallel=True)
    def pair_forces(disks, lists, hist, books, prm, dt_slip, pairs):
        """The record of every pair (books.rec: force on its owner, torques on owner and
        partner) and the losses of this step summed per owner (books.own: normal, tangential
        and rolling losses of the pairs disk i owns, in pair order); updates the pair history
        (hist.h_n, h_t, h_r). Disk i owns the pairs pair_start[i] .. pair_start[i+1] - 1, in
        the order of its partners (cells.py), so that its loss sums are the ones its entries
        would give the gather, bit for bit. pairs (with SLEEP; ignored without): ALL_PAIRS,
        AWAKE_PAIRS (the dormant ones passed by: their records hold) or DORMANT_PAIRS (only
        those: their records rebuilt, at dt_slip 0)."""
        pos_x = disks.pos_x
        pos_y = disks.pos_y
        vel_x = disks.vel_x
        vel_y = disks.vel_y
        omega = disks.omega
        radius = disks.radius
        inv_mass = disks.inv_mass
        pair_start = lists.pair_start
        pair_j = lists.pair_j
        h_n = hist.h_n
        h_t = hist.h_t
        h_r = hist.h_r
        rec = books.rec
        own = books.own
        sleep = disks.sleep
        mu = prm[MU]
        cn = normal_load(prm)
        ct = tangential_load(prm)
        cr = rolling_load(prm)
        dozed = prm[SLEEP_STEPS]    # a disk asleep for more than one step: sleep[i] > dozed
        quiet_speed = prm[SLEEP_SPEED]
        for i in prange(pair_start.size - 1):
            dormant_i = SLEEP and sleep[i] > dozed
            if SLEEP and pairs == DORMANT_PAIRS and not dormant_i:
                continue
            xi = pos_x[i]
            yi = pos_y[i]
            vxi = vel_x[i]
            vyi = vel_y[i]
            omi = omega[i]
            ri = radius[i]
            moving_i = SLEEP and np.sqrt(vxi * vxi + vyi * vyi) + abs(omi) * ri >= quiet_speed
            imi = inv_mass[i]
            en = 0.0
            et = 0.0
            er = 0.0
            for p in range(U(pair_start[i]), U(pair_start[i + 1])):
                q = U(REC) * p
                j = U(pair_j[p])
                if SLEEP and pairs != ALL_PAIRS:
                    if (dormant_i and sleep[j] > dozed) != (pairs == DORMANT_PAIRS):
                        continue
                dx = pos_x[j] - xi
                dy = pos_y[j] - yi
                rj = radius[j]
                rsum = ri + rj
                d2 = dx * dx + dy * dy
                if d2 >= rsum * rsum:
                    # open: a contact that just opened loses its springs' energy. One open at
                    # the last step too has zero springs and a zero record: with a MARKED
                    # normal law it is passed by (most candidate pairs: nothing to store);
                    # otherwise its zeros are stored again and stored(0) = +0.0 booked
                    if MARKED and h_n[p] == 0.0:
                        continue
                    et += tangential_stored(ct, h_t[p])
                    h_n[p] = 0.0
                    h_t[p] = 0.0
                    if ROLL:
                        # the rolling spring's energy needs R* (a division), and its history
                        # a store, only for a contact that just opened (phi != 0)
                        phi = h_r[p]
                        if phi != 0.0:
                            er += rolling_stored(ri * rj / rsum, cr, phi)
                            h_r[p] = 0.0
                    rec[q + U(REC_FX)] = 0.0
                    rec[q + U(REC_FY)] = 0.0
                    rec[q + U(REC_TI)] = 0.0
                    rec[q + U(REC_TJ)] = 0.0
                    if SLEEP:
                        rec[q + U(REC_STIRRED)] = 0.0
                    continue
                dist = np.sqrt(d2)
                inv = 1.0 / dist
                nx = dx * inv
                ny = dy * inv
                delta = rsum - dist
                li = ri - 0.5 * delta
                lj = rj - 0.5 * delta
                fx, fy, ft, fn, ln, lt, hn, ht = contact(delta, (nx, ny),
                                                         (vel_x[j] - vxi, vel_y[j] - vyi),
                                                         omi * li + omega[j] * lj,
                                                         imi + inv_mass[j], mu, cn, ct,
                                                         (h_n[p], h_t[p]), dt_slip)
                h_n[p] = hn
                h_t[p] = ht
                rec[q + U(REC_FX)] = fx
                rec[q + U(REC_FY)] = fy
                if SLEEP:
                    stirred = moving_i or (np.sqrt(vel_x[j] * vel_x[j] + vel_y[j] * vel_y[j])
                                           + abs(omega[j]) * rj >= quiet_speed)
                    rec[q + U(REC_STIRRED)] = 1.0 if stirred else 0.0
                en += ln
                et += lt
                if ROLL:
                    m_roll, lr, hr = rolling_torque((omi - omega[j]) * dt_slip, fn,
                                                    ri * rj / rsum, False, cr, h_r[p])
                    h_r[p] = hr
                    rec[q + U(REC_TI)] = li * ft + m_roll
                    rec[q + U(REC_TJ)] = lj * ft - m_roll
                    er += lr
                else:
                    rec[q + U(REC_TI)] = li * ft
                    rec[q + U(REC_TJ)] = lj * ft
            o = U(L) * U(i)
            own[o] = en
            own[o + U(1)] = et
            if ROLL:
                own[o + U(2)] = er

    @jit(inline="always")
    def wall_geometry(w, x, y, r, half_width):
        """(n_x, n_y, overlap) of a disk against wall w; n from the disk into the wall."""
        if w == FLOOR:
            return 0.0, -1.0, r - y
        if w == LEFT:
            return -1.0, 0.0, r - (x + half_width)
        return 1.0, 0.0, r - (half_width - x)

    return SimpleNamespace(contact=contact, pair_forces=pair_forces, wall_geometry=wall_geometry)


def _book_kernels(laws: SimpleNamespace, contact: SimpleNamespace) -> SimpleNamespace:
    """The stored spring energy per disk (the losses are booked by the contact kernels and
    the gather as they happen)."""
    ROLL, jit = laws.ROLL, laws.jit
    normal_load, normal_stored = laws.normal_load, laws.normal_stored
    tangential_load, tangential_stored = laws.tangential_load, laws.tangential_stored
    rolling_load, rolling_stored = laws.rolling_load, laws.rolling_stored
    wall_geometry = contact.wall_geometry

    @jit(cache=True, parallel=True)
    def elastic_energy(disks, lists, hist, walls, prm, elastic):
        """elastic[i]: half the stored energy of each of disk i's pairs (partner order) plus
        that of its wall contacts (walls.side_walls: the side walls' too), from the current
        positions and history.
        (Its pair geometry repeats pair_forces' lines on purpose: both are hot prange loops,
        and this one runs once per call, after the steps.)"""
        pos_x = disks.pos_x
        pos_y = disks.pos_y
        radius = disks.radius
        nbr_start = lists.nbr_start
        nbr_entry = lists.nbr_entry
        pair_i = lists.pair_i
        pair_j = lists.pair_j
        h_n = hist.h_n
        h_t = hist.h_t
        h_r = hist.h_r
        w_n = hist.w_n
        w_t = hist.w_t
        w_r = hist.w_r
        half_width = walls.half_width
        cn = normal_load(prm)
        ct = tangential_load(prm)
        cr = rolling_load(prm)
        e_pair = np.zeros(pair_i.size)
        for p in prange(pair_i.size):
            i = pair_i[p]
            j = pair_j[p]
            dx = pos_x[j] - pos_x[i]
            dy = pos_y[j] - pos_y[i]
            rsum = radius[i] + radius[j]
            d2 = dx * dx + dy * dy
            if d2 < rsum * rsum:
                delta = rsum - np.sqrt(d2)
                e_pair[p] = normal_stored(delta, cn, h_n[p]) + tangential_stored(ct, h_t[p])
                if ROLL:
                    e_pair[p] += rolling_stored(radius[i] * radius[j] / rsum, cr, h_r[p])
        n_walls = 3 if walls.side_walls else 1
        for i in prange(pos_x.size):
            e = 0.0
            for k in range(nbr_start[i], nbr_start[i + 1]):
                p = nbr_entry[k]
                e += e_pair[p if p >= 0 else -p - 1]
            e *= 0.5
            for w in range(n_walls):
                wnx, wny, delta = wall_geometry(w, pos_x[i], pos_y[i], radius[i], half_width)
                if delta > 0.0:
                    row = w * pos_x.size + i
                    e += normal_stored(delta, cn, w_n[row]) + tangential_stored(ct, w_t[row])
                    if ROLL:
                        e += rolling_stored(radius[i], cr, w_r[row])
            elastic[i] = e

    return SimpleNamespace(elastic_energy=elastic_energy)


def _integration_kernels(laws: SimpleNamespace, contact_kernels: SimpleNamespace):
    """The gather (pair sums, walls, losses booked, fused with the kicks), the opening kick
    and drift, and the step loop."""
    ROLL, L, SLEEP, jit = laws.ROLL, laws.L, laws.SLEEP, laws.jit
    REC = laws.RECORD
    normal_load = laws.normal_load
    tangential_load, tangential_stored = laws.tangential_load, laws.tangential_stored
    rolling_load, rolling_torque, rolling_stored = (laws.rolling_load, laws.rolling_torque,
                                                    laws.rolling_stored)
    contact, wall_geometry = contact_kernels.contact, contact_kernels.wall_geometry
    pair_forces = contact_kernels.pair_forces

    def make_gather(HOT):
        """The gather; HOT: its specialisation for the steps of a collapse (no side walls, mode
        KICK_DRIFT, both compile-time constants: 6 % of the kernel as measured)."""
        def gather(disks, lists, hist, walls, books, prm, dt_slip, mode):
            """Force and torque on every disk (gravity, its pairs in partner order, the floor
            and, if walls.side_walls, the walls; wall history hist.w_n, w_t, w_r [3N], index
            w N + i), the losses booked, then by mode: FORCES_ONLY; KICK (the closing kick
            v += F/m h_close); KICK_DRIFT (that, then the opening kick of the next step and its
            drift x += v dt). Returns the largest squared displacement since the last rebuild
            (KICK_DRIFT; 0 otherwise). walls.floor_reach: the HOT gather takes the floor into
            account for the slots i < floor_reach only (Simulation._floor_reach: beyond it no
            floor contact is closed or can close before the next rebuild, so skipping them
            changes no bit); the general gather ignores it."""
            # the fields read one per statement, as in pair_forces (records.py says why: a
            # helper returning them as a tuple would be the tuple assignment numba miscompiles)
            pos_x = disks.pos_x
            pos_y = disks.pos_y
            vel_x = disks.vel_x
            vel_y = disks.vel_y
            omega = disks.omega
            radius = disks.radius
            mass = disks.mass
            inv_mass = disks.inv_mass
            inv_inertia = disks.inv_inertia
            force_x = disks.force_x
            force_y = disks.force_y
            torque = disks.torque
            ref_x = disks.ref_x
            ref_y = disks.ref_y
            nbr_start = lists.nbr_start
            nbr_entry = lists.nbr_entry
            w_n = hist.w_n
            w_t = hist.w_t
            w_r = hist.w_r
            side_walls = walls.side_walls
            half_width = walls.half_width
            floor_reach = walls.floor_reach
            rec = books.rec
            own = books.own
            diss_n = books.diss_n
            diss_t = books.diss_t
            diss_r = books.diss_r
            sleep = disks.sleep
            quiet_speed = prm[SLEEP_SPEED]
            quiet_steps = prm[SLEEP_STEPS]
            wake2 = prm[WAKE_FORCE2]
            g = prm[GRAVITY]
            dt = prm[DT]
            mu_w = prm[MU_WALL]
            h_open = prm[H_OPEN]
            h_close = prm[H_CLOSE]
            cn = normal_load(prm)
            ct = tangential_load(prm)
            cr = rolling_load(prm)
            n_walls = 1 if HOT else (3 if side_walls else 1)
            if HOT:
                mode = KICK_DRIFT
            n = pos_x.size
            dmax2 = 0.0
            for i in prange(n):
                n_walls_i = (1 if i < floor_reach else 0) if HOT else n_walls
                fx = 0.0
                fy = -mass[i] * g
                tq = 0.0
                o = U(L) * U(i)
                en = own[o]
                et = own[o + U(1)]
                er = own[o + U(2)] if ROLL else 0.0
                stirred = 0.0
                for k in range(U(nbr_start[i]), U(nbr_start[i + 1])):
                    e = nbr_entry[k]
                    if e >= 0:           # i owns the pair (smaller id)
                        q = U(REC) * U(e)
                        fx += rec[q + U(REC_FX)]
                        fy += rec[q + U(REC_FY)]
                        tq += rec[q + U(REC_TI)]
                    else:
                        q = U(REC) * U(-e - 1)
                        fx -= rec[q + U(REC_FX)]
                        fy -= rec[q + U(REC_FY)]
                        tq += rec[q + U(REC_TJ)]
                    if SLEEP:
                        stirred += rec[q + U(REC_STIRRED)]
                r = radius[i]
                x = pos_x[i]
                y = pos_y[i]
                for w in range(n_walls_i):
                    wnx, wny, delta = wall_geometry(w, x, y, r, half_width)
                    row = U(w * n + i)
                    if delta <= 0.0:
                        if w_n[row] != 0.0 or w_t[row] != 0.0 or (ROLL and w_r[row] != 0.0):
                            et += tangential_stored(ct, w_t[row])    # it just opened
                            w_n[row] = 0.0
                            w_t[row] = 0.0
                            if ROLL:
                                er += rolling_stored(r, cr, w_r[row])
                                w_r[row] = 0.0
                        continue
                    li = r - 0.5 * delta
                    wfx, wfy, ft, fn, ln, lt, hn, ht = contact(delta, (wnx, wny),
                                                               (-vel_x[i], -vel_y[i]),
                                                               omega[i] * li, inv_mass[i],
                                                               mu_w, cn, ct,
                                                               (w_n[row], w_t[row]), dt_slip)
                    w_n[row] = hn
                    w_t[row] = ht
                    fx += wfx
                    fy += wfy
                    tq += li * ft
                    en += ln
                    et += lt
                    if ROLL:
                        m_roll, lr, hr = rolling_torque(omega[i] * dt_slip, fn, r, True, cr,
                                                        w_r[row])
                        w_r[row] = hr
                        tq += m_roll
                        er += lr
                force_x[i] = fx
                force_y[i] = fy
                torque[i] = tq
                diss_n[i] += en
                diss_t[i] += et
                if ROLL:
                    diss_r[i] += er
                if mode != FORCES_ONLY:
                    ax = fx * inv_mass[i]
                    ay = fy * inv_mass[i]
                    al = tq * inv_inertia[i]
                    vx = vel_x[i] + ax * h_close
                    vy = vel_y[i] + ay * h_close
                    om = omega[i] + al * h_close
                    if SLEEP and inv_mass[i] != 0.0:
                        # Sleep: quiet steps counted at full steps; a sleeper stays put until
                        # a contact is stirred or its force or torque / r moves from what it
                        # was when it fell asleep by more than the wake force, then starts
                        # again from rest (no closing kick: it was at rest)
                        quiet = sleep[i]
                        if quiet >= quiet_steps:          # asleep
                            weight2 = wake2 * (mass[i] * g) ** 2
                            dfx = fx - sleep[U(n) + U(i)]
                            dfy = fy - sleep[U(2 * n) + U(i)]
                            dtq = tq - sleep[U(3 * n) + U(i)]
                            if (stirred == 0.0 and dfx * dfx + dfy * dfy <= weight2
                                    and dtq * dtq <= weight2 * r * r):
                                sleep[i] = quiet + 1.0
                                continue
                            sleep[i] = 0.0
                            vx = 0.0
                            vy = 0.0
                            om = 0.0
                        else:
                            slow = np.sqrt(vx * vx + vy * vy) + abs(om) * r < quiet_speed
                            quiet = quiet + 1.0 if slow and stirred == 0.0 else 0.0
                            sleep[i] = quiet
                            if quiet >= quiet_steps:      # falls asleep: at rest, where it is
                                sleep[U(n) + U(i)] = fx
                                sleep[U(2 * n) + U(i)] = fy
                                sleep[U(3 * n) + U(i)] = tq
                                # its kinetic energy (< m quiet_speed^2 / 2) booked with the
                                # friction work: resting disks stop by friction
                                diss_t[i] += 0.5 * mass[i] * (vx * vx + vy * vy + 0.5 * r * r * om * om)
                                vel_x[i] = 0.0
                                vel_y[i] = 0.0
                                omega[i] = 0.0
                                continue
                    if mode == KICK_DRIFT:
                        vx += ax * h_open
                        vy += ay * h_open
                        om += al * h_open
                        x += vx * dt
                        y += vy * dt
                        pos_x[i] = x
                        pos_y[i] = y
                        ddx = x - ref_x[i]
                        ddy = y - ref_y[i]
                        dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
                    vel_x[i] = vx
                    vel_y[i] = vy
                    omega[i] = om
            return dmax2
        gather.__name__ = gather.__qualname__ = "gather_hot" if HOT else "gather"
        return jit(cache=True, parallel=True)(gather)

    gather = make_gather(False)
    gather_hot = make_gather(True)

    @jit(cache=True, parallel=True)
    def kick_drift(disks, prm):
        """The opening kick v += F/m h_open and the drift; returns the largest squared
        displacement since the last rebuild."""
        pos_x = disks.pos_x
        pos_y = disks.pos_y
        vel_x = disks.vel_x
        vel_y = disks.vel_y
        omega = disks.omega
        force_x = disks.force_x
        force_y = disks.force_y
        torque = disks.torque
        inv_mass = disks.inv_mass
        inv_inertia = disks.inv_inertia
        ref_x = disks.ref_x
        ref_y = disks.ref_y
        sleep = disks.sleep
        quiet_steps = prm[SLEEP_STEPS]
        dt = prm[DT]
        h = prm[H_OPEN]
        dmax2 = 0.0
        for i in prange(pos_x.size):
            if SLEEP and sleep[i] >= quiet_steps:     # asleep: stays put
                continue
            vx = vel_x[i] + force_x[i] * inv_mass[i] * h
            vy = vel_y[i] + force_y[i] * inv_mass[i] * h
            omega[i] += torque[i] * inv_inertia[i] * h
            x = pos_x[i] + vx * dt
            y = pos_y[i] + vy * dt
            vel_x[i] = vx
            vel_y[i] = vy
            pos_x[i] = x
            pos_y[i] = y
            ddx = x - ref_x[i]
            ddy = y - ref_y[i]
            dmax2 = max(dmax2, ddx * ddx + ddy * ddy)
        return dmax2

    @jit(cache=True)
    def compute_forces(disks, lists, hist, walls, books, prm, dt_slip, mode, pairs):
        """Pair forces (pairs: see pair_forces), then the gather (see gather; mode FORCES_ONLY
        or KICK; records: kernels/records.py)."""
        pair_forces(disks, lists, hist, books, prm, dt_slip, pairs)
        if mode == KICK_DRIFT and not walls.side_walls:     # the steps of a collapse
            return gather_hot(disks, lists, hist, walls, books, prm, dt_slip, mode)
        return gather(disks, lists, hist, walls, books, prm, dt_slip, mode)

    @jit(cache=True)
    def advance(n_steps, disks, lists, hist, walls, books, prm):
        """Run up to n_steps steps (records as in compute_forces). Returns (completed steps,
        rebuild_needed); when rebuild_needed, one more step has been drifted and awaits its
        forces and closing kick (compute_forces with mode KICK).

        Two parallel regions per step: the pair forces, and the gather fused with the closing
        kick of this step and the opening kick and drift of the next (the last step of the
        call stops after its closing kick, so velocities are at full steps on return)."""
        q = prm[QUARTER_SKIN2]
        dt = prm[DT]
        if n_steps == 0:
            return 0, False
        d2 = kick_drift(disks, prm)
        if d2 > q:
            return 0, True
        for s in range(n_steps):
            last = s == n_steps - 1
            d2 = compute_forces(disks, lists, hist, walls, books, prm, dt,
                                KICK if last else KICK_DRIFT, AWAKE_PAIRS)
            if not last and d2 > q:
                return s + 1, True
        return n_steps, False

    return SimpleNamespace(gather=gather, gather_hot=gather_hot, kick_drift=kick_drift,
                           compute_forces=compute_forces, advance=advance)
