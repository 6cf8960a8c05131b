"""Throughput benchmark of the collapse kernels (granucol bench).

Scene: a settled column with a ~ 3 and the walls removed, the paper's material with the
benchmark's stiffness kL* = 7e5 and dt = t_c/50. Columns of up to 5000 disks are prepared
once by ``prepare`` (a few minutes for 5000) and cached under ~/.cache/granucol/bench; larger
scenes are k copies of the 5000-disk column side by side (a ~ 3/k, the same packing and
contacts per disk). Or any settled state read from a LAMMPS text dump (``ITEM: ATOMS id
radius mass x y``, SI units; lengths scaled by the mean diameter; io/lammps_dump.py), tiled the
same way.
Every scene's disks are numbered in cell order, row by row from the floor (in_cell_order), as
prepare numbers its columns and as the probe sorts its scene.
``floor="glued"``: the column prepared on the default glued floor (core/floor.py; up to
BASE_MAX disks, cached beside the flat ones), its fixed disks in the scene; rates count the
column's disks only, so that the two floors compare per moving disk.

Timing excludes JIT compilation (a warm-up run first); each rate is the median of `repeats`
runs of `steps` steps, run as a collapse runs them: in batches of BATCH steps with the stop
checks (energies, deepest overlap) between batches, energy books on. Kernel shares come from timing each kernel alone on the final state,
weighted by how often the step loop calls it (cells and history once per rebuild). The
floor contact and the velocity Verlet kicks and drift run inside the per-disk gather
(kernels/step.py), so "gather_walls_integration" is one kernel (timed here without the kicks);
the test of the largest displacement is a reduction inside it.
"""
from __future__ import annotations

import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granucol.core.model import ModelParameters
from granucol.kernels.walton_braun import contact_time as collision_time
from granucol.core.simulation import Simulation, State
from granucol.io.lammps_dump import read_lammps_dump
from granucol.kernels.cells import spatial_order

STIFFNESS = 7.0e5
DT_FRACTION = 1 / 50
BASE_ASPECT = 3.0
BASE_MAX = 5000     # larger scenes are copies of the 5000-disk column side by side
BATCH = 1000        # steps between the stop checks (energies, deepest overlap) of a collapse


def tile(pos, radius, k: int):
    """k copies of a column standing on y = 0, side by side (touching, no overlaps), placed
    symmetrically about the original (so centred on x = 0 when it is): a wider settled column
    with a/k."""
    if k == 1:
        return pos.copy(), radius.copy()
    left, right = (pos[:, 0] - radius).min(), (pos[:, 0] + radius).max()
    width = right - left + 1e-6
    out = [pos + [(a - (k - 1) / 2) * width, 0.0] for a in range(k)]
    return np.concatenate(out), np.tile(radius, k)


def base_column(n: int, quiet=False, floor: str = "flat") -> State:
    """A settled column of n disks, a ~ 3, on the flat or the glued floor, prepared once and
    cached (the prepared State, walls still on)."""
    from granucol.core.config import config_from_text
    from granucol.io.runfile import RunFile
    from granucol.pipeline.stages import prepare
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "granucol" / "bench"
    cache.mkdir(parents=True, exist_ok=True)
    tag = "" if floor == "flat" else f"_{floor}"
    out = cache / f"column_N{n}{tag}.h5"
    prepared = cache / f"column_N{n}{tag}_prepared.h5"
    if not prepared.exists():
        text = (f"[column]\naspect_ratio = {BASE_ASPECT}\nn_particles = {n}\n"
                f"[contact]\nstiffness = {STIFFNESS}\n"
                f"[run]\nseed = 1\noutput = \"{out}\"\n")
        if floor != "flat":
            text += f"[floor]\nkind = \"{floor}\"\n"
        cfg = config_from_text(text, str(cache / f"column_N{n}{tag}.toml"))
        # resume: a bench killed while preparing its column continues it next time
        prepare(cfg, quiet=quiet, resume=True)
    with RunFile(prepared) as run:
        return run.state()


def bench_parameters() -> ModelParameters:
    kl = STIFFNESS
    ku = kl / 0.75 ** 2
    tc = collision_time(0.9 ** 2, kl, ku)   # smallest disk on a wall
    return ModelParameters(kappa_loading=kl, kappa_unloading=ku, kappa_tangential=2 / 7 * kl,
                           friction=0.57, wall_friction=0.57, restitution=0.75,
                           collision_time=tc, dt=DT_FRACTION * tc, neighbor_skin=0.3)


def scene(n: int, source=None) -> tuple[np.ndarray, np.ndarray]:
    """(pos, radius) of about n disks: a settled column of n (up to BASE_MAX) disks, or k
    copies of the BASE_MAX column side by side (of `source`, if given, with k = n / its N);
    numbered in cell order (in_cell_order)."""
    if source is not None:
        pos, radius = read_lammps_dump(source)
        k = max(int(round(n / pos.shape[0])), 1) if n else 1
        return in_cell_order(*tile(pos, radius, k))
    if n <= BASE_MAX:
        st = base_column(n)
        return in_cell_order(st.pos, st.radius)
    st = base_column(BASE_MAX)
    return in_cell_order(*tile(st.pos, st.radius, max(int(round(n / BASE_MAX)), 1)))


def in_cell_order(pos, radius) -> tuple[np.ndarray, np.ndarray]:
    """The disks renumbered row by row of linked cells, from the floor up (as prepare's
    placement numbers a column, and as the probe sorts its scene once). A pair belongs to its
    disk of smaller id and every disk sums its partners in id order, so ids that follow space
    keep the step's reads local; a LAMMPS dump's ids, random across the column, cost 1.02-1.06x
    at N = 5000 and 1.10-1.26x at 1e6 (docs/performance.md, "What each option costs")."""
    order = spatial_order(pos, radius, bench_parameters().neighbor_skin)
    return pos[order].copy(), radius[order].copy()


def scene_state(n: int, source=None, floor: str = "flat") -> State:
    """The scene (see scene) as a State at rest with the walls off; floor "glued": the column
    of n <= BASE_MAX disks prepared on the glued floor, with its row."""
    if floor == "flat":
        return State.at_rest(*scene(n, source), side_walls=False)
    from granucol.errors import GranucolError
    if source is not None or n > BASE_MAX:
        raise GranucolError(f"--floor {floor}: a column of at most {BASE_MAX} disks prepared on it "
                            f"(no --scene, no tiling)")
    st = base_column(n, floor=floor)
    out = State.at_rest(st.pos, st.radius, side_walls=False)
    out.glued_pos, out.glued_radius, out.floor_top = st.glued_pos, st.glued_radius, st.floor_top
    return out


def _state_bytes(sim: Simulation) -> int:
    s = sim.state
    arrays = [getattr(s, name) for name in State.ARRAYS] + list(sim.slots.values())
    arrays += [a for block in State.BLOCKS for a in getattr(s, block).values()]
    arrays += list(sim._lists) + [sim._hist, sim._rec, sim._own, sim.whist]
    arrays += [sim.inv_mass, sim.inv_inertia, sim.ids, sim.ref_pos]
    return int(sum(a.nbytes for a in arrays))


def kernel_shares(sim: Simulation, repeats=20) -> dict:
    """Seconds per step of each kernel, timed alone on the current state, and their shares."""
    from granucol.kernels import cells, history
    from granucol.kernels.step import ALL_PAIRS, FORCES_ONLY
    p, d, k = sim.params, sim.slots, sim.kernels
    disks, lists, hist, walls, books = sim._records()
    # the kernels run on copies of everything they write (the run's state stays as it was)
    disks, hist, books = (type(r)(*(a.copy() for a in r)) for r in (disks, hist, books))
    pi, pj, pair_start = lists.pair_i, lists.pair_j, lists.pair_start

    pos = np.ascontiguousarray(d["pos"].T)      # [N, 2] (the slots hold [2, N])

    def cells_():
        cells.spatial_order(pos, d["radius"], p.neighbor_skin)
        cells.neighbor_lists(pos, d["radius"], p.neighbor_skin, sim.ids, sim.fixed_from)

    def hist_():   # what a rebuild does: the previous pairs' history carried to a list
        out = np.empty((sim.model.width, pi.size))
        history.carry(*sim._previous_pairs(), sim.ids, np.asarray(pair_start, np.int64), pj, out)

    def contacts_():
        k.pair_forces(disks, lists, hist, books, sim.prm, 0.0, ALL_PAIRS)

    def walls_gather():
        k.gather(disks, lists, hist, walls, books, sim.prm, 0.0, FORCES_ONLY)

    timings = {}
    for name, fn in (("cells", cells_), ("history", hist_), ("contacts", contacts_),
                     ("gather_walls_integration", walls_gather)):
        fn()
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        timings[name] = (time.perf_counter() - t0) / repeats
    return timings


def timed_rates(sim: Simulation, steps: int, repeats: int, clocks=(time.perf_counter,)) -> list:
    """Particle-steps per second of `repeats` runs of `steps` steps run as a collapse runs them
    (run_as_collapse), by each of ``clocks``: one list of `repeats` rates per clock."""
    rates = [[] for _ in clocks]
    for _ in range(repeats):
        t0 = [c() for c in clocks]
        run_as_collapse(sim, steps)
        for r, c, t in zip(rates, clocks, t0):
            r.append(steps * sim.state.n / (c() - t))
    return rates


def run_as_collapse(sim: Simulation, steps: int):
    """Advance sim by `steps` steps as a collapse does: in batches of BATCH steps with the stop
    checks (energies, deepest overlap) after each."""
    done = 0
    while done < steps:
        b = min(BATCH, steps - done)
        sim.run(b)
        sim.energies()
        sim.max_overlap()
        done += b


def measure(n: int, threads: int, steps: int, repeats: int, source=None, quiet=True,
            clock=time.perf_counter, floor: str = "flat", shares=True) -> dict:
    """Throughput of `steps` collapse steps on the scene of about n disks with `threads`
    (column disks: a glued floor's are not counted). clock: wall time by default;
    time.process_time gives the CPU-time rate, which a loaded machine disturbs less
    (meaningful as a speed for one thread only). shares=False skips timing each kernel alone
    (kernel_share and kernel_seconds_per_call are then empty)."""
    import numba
    numba.set_num_threads(threads)
    st = scene_state(n, source, floor)
    sim = Simulation(st, bench_parameters())
    sim.run(min(steps, 200))                   # warm-up (compiled already)
    rebuilds0, steps0 = sim.rebuilds, st.step
    (rates,) = timed_rates(sim, steps, repeats, (clock,))
    rebuild_rate = (sim.rebuilds - rebuilds0) / (st.step - steps0)
    per_call = kernel_shares(sim) if shares else {}
    per_step = {k: v * (rebuild_rate if k in ("cells", "history") else 1.0)
                for k, v in per_call.items()}
    total = sum(per_step.values()) or 1.0
    result = {"n_particles": int(st.n), "floor": floor, "n_glued": int(st.n_glued),
              "threads": threads, "steps": steps, "repeats": repeats,
              "particle_steps_per_second": float(np.median(rates)),
              "particle_steps_per_second_all": [float(r) for r in rates],
              "rebuilds_per_1000_steps": 1000.0 * rebuild_rate,
              "kernel_share": {k: v / total for k, v in per_step.items()},
              "kernel_seconds_per_call": per_call,
              "contacts_per_particle": float(2 * sim.contact_history()[0].size / st.n),
              "bytes_per_particle": _state_bytes(sim) / st.n}
    if not quiet:
        print(f"[bench] N = {st.n:6d}{'' if floor == 'flat' else f' on the {floor} floor ({st.n_glued} fixed)'}, "
              f"{threads} thread(s): "
              f"{result['particle_steps_per_second']:.3g} particle-steps/s "
              f"(median of {repeats} x {steps} steps)", file=sys.stderr, flush=True)
    return result


def compare_variants(n: int, threads: int, steps: int, rounds: int, variants, source=None,
                     quiet=True, clock=time.perf_counter) -> dict:
    """The collapse rate of contact-model variants side by side: ``variants`` is a list of
    (floor, mu_r); each gets its own Simulation of the same scene, and every round times each
    variant once in turn (the same batches and stop checks as measure), so that a change of
    load hits all of them alike. Returns per variant the median rate (column disks) and the
    median over rounds of its rate relative to the first variant's in the same round. clock:
    as in measure (time.process_time: CPU time, for one thread on a loaded machine)."""
    import dataclasses
    import numba
    numba.set_num_threads(threads)
    sims = []
    for floor, mu_r in variants:
        st = scene_state(n, source, floor)
        p = dataclasses.replace(bench_parameters(), rolling_friction=mu_r, wall_rolling_friction=mu_r)
        sim = Simulation(st, p)
        sim.run(min(steps, 200))               # warm-up (and the compilation of a new model)
        sims.append(sim)
    start = [(sim.rebuilds, sim.state.step) for sim in sims]     # the timed steps' rebuilds
    rates = np.zeros((rounds, len(sims)))
    for r in range(rounds):
        for k, sim in enumerate(sims):
            t0 = clock()
            run_as_collapse(sim, steps)
            rates[r, k] = steps * sim.state.n / (clock() - t0)
    out = []
    for k, ((floor, mu_r), sim) in enumerate(zip(variants, sims)):
        row = {"floor": floor, "rolling_friction": mu_r, "n_particles": int(sim.state.n),
               "n_glued": int(sim.state.n_glued), "threads": threads, "steps": steps,
               "rounds": rounds, "particle_steps_per_second": float(np.median(rates[:, k])),
               "relative_to_first": float(np.median(rates[:, k] / rates[:, 0])),
               "relative_all": [float(x) for x in rates[:, k] / rates[:, 0]],
               # the flow each variant ran: contacts with history and candidate pairs, per disk
               "contacts_per_disk": float(sim.contact_history()[0].size / sim.state.n),
               "pairs_per_disk": float(sim.n_pairs / sim.state.n),
               "rebuilds_per_1000_steps": float(1000 * (sim.rebuilds - start[k][0])
                                                / max(sim.state.step - start[k][1], 1))}
        out.append(row)
        if not quiet:
            print(f"[bench] N = {row['n_particles']}, {threads} thread(s), floor {floor}, mu_r "
                  f"{mu_r:g}: {row['particle_steps_per_second']:.3g} particle-steps/s, "
                  f"{row['relative_to_first']:.3f} x the first", file=sys.stderr, flush=True)
    return {"variants": out, "machine": machine()}


REPLAY_PHASES = (0, 20000, 60000)   # steps after the warm-up: the collapse starting, running, at rest


def replay_variants(n: int, threads: int, steps: int, rounds: int, variants, source=None,
                    phases=REPLAY_PHASES, quiet=True, clock=None) -> dict:
    """The collapse rate of contact-model variants side by side, robust against a shared
    machine: every variant (``variants`` as in compare_variants) runs to each of ``phases``
    (steps after the 200-step warm-up) once and keeps a snapshot there; every round then
    replays, for each variant and phase in turn, ``steps`` steps from that snapshot (a new
    Simulation from it, not timed; then the steps and the stop checks, timed), so that the work
    of a replay is the same in every round. A variant's time at a phase is its least over the
    rounds (a slow spell of the machine only ever adds time), its rate the particle-steps of
    all phases over the sum of those least times, and ``relative_to_first`` the first
    variant's summed time over its own. clock: CPU time (time.process_time) for one thread,
    wall time otherwise, unless given."""
    import dataclasses
    import numba
    numba.set_num_threads(threads)
    if clock is None:
        clock = time.process_time if threads == 1 else time.perf_counter
    snaps = []
    for floor, mu_r in variants:
        p = dataclasses.replace(bench_parameters(), rolling_friction=mu_r, wall_rolling_friction=mu_r)
        sim = Simulation(scene_state(n, source, floor), p)
        sim.run(200)
        done, mine = 0, []
        for ph in sorted(phases):
            sim.run(ph - done)
            done = ph
            mine.append(sim.snapshot())
        snaps.append((p, mine))
    least = np.full((len(variants), len(phases)), np.inf)
    for _ in range(rounds):
        for k, (p, mine) in enumerate(snaps):
            for f, snap in enumerate(mine):
                sim = Simulation(snap.copy(), p)
                t0 = clock()
                run_as_collapse(sim, steps)
                least[k, f] = min(least[k, f], clock() - t0)
    total = least.sum(axis=1)
    out = []
    for k, ((floor, mu_r), (p, mine)) in enumerate(zip(variants, snaps)):
        n_disks = int(mine[0].n)
        row = {"floor": floor, "rolling_friction": mu_r, "n_particles": n_disks,
               "n_glued": int(mine[0].n_glued), "threads": threads, "steps": steps,
               "rounds": rounds, "phases": [int(x) for x in sorted(phases)],
               "particle_steps_per_second": float(steps * n_disks * len(phases) / total[k]),
               "relative_to_first": float(total[0] / total[k]),
               "relative_per_phase": [float(x) for x in least[0] / least[k]]}
        out.append(row)
        if not quiet:
            print(f"[bench] N = {n_disks}, {threads} thread(s), floor {floor}, mu_r {mu_r:g}: "
                  f"{row['particle_steps_per_second']:.3g} particle-steps/s (replayed), "
                  f"{row['relative_to_first']:.3f} x the first", file=sys.stderr, flush=True)
    return {"variants": out, "method": "replay", "machine": machine()}


def format_variants(doc) -> str:
    replay = doc.get("method") == "replay"
    head = (f"{'N':>7s} {'thr':>3s} {'floor':6s} {'mu_r':>5s} {'particle-steps/s':>17s} "
            f"{'ratio':>6s}")
    lines = [head + ("  per phase  (replayed from snapshots: the least time of each phase over "
                     "the rounds; ratio against the first variant)" if replay else
                     f" {'contacts':>8s} {'rebuilds':>8s}  (ratio: median over rounds, each "
                     f"against the first variant; per disk; per 1000 steps)")]
    for r in doc["variants"]:
        row = (f"{r['n_particles']:7d} {r['threads']:3d} {r['floor']:6s} "
               f"{r['rolling_friction']:5g} {r['particle_steps_per_second']:17.3g} "
               f"{r['relative_to_first']:6.3f}")
        if replay:
            row += "  " + " ".join(f"{x:.3f}" for x in r["relative_per_phase"])
        else:
            row += f" {r['contacts_per_disk']:8.2f} {r['rebuilds_per_1000_steps']:8.2f}"
        lines.append(row)
    m = doc["machine"]
    tail = f"machine: {m['cpu']}, {m['cores']} cores, load {m['load_average'][0]:.1f}"
    if replay:
        tail = f"phases (steps after the warm-up): {doc['variants'][0]['phases']}; " + tail
    lines.append(tail)
    return "\n".join(lines)


COMPILE_SNIPPET = """
import time; t0 = time.perf_counter()
import numpy as np
from granucol.core.simulation import Simulation, State
from granucol.checks.bench import bench_parameters, tile
pos = np.array([[0.0, 0.5], [1.0, 0.5], [0.5, 1.4]]); r = np.full(3, 0.5)
sim = Simulation(State.at_rest(pos, r, side_walls=False), bench_parameters()); sim.run(10)
print(time.perf_counter() - t0)
"""


def compile_seconds() -> dict:
    """Seconds for a new process to import granucol and take its first steps, with an empty
    numba cache (cold: includes compiling every kernel) and with the cache just filled."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold", "cached"):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", COMPILE_SNIPPET], env=env, check=True,
                           capture_output=True)
            out[label] = time.perf_counter() - t0
    return out


def machine() -> dict:
    import numba
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "numba": numba.__version__, "numpy": np.__version__,
            "threading_layer": numba.threading_layer(),
            "load_average": list(os.getloadavg())}


def run_bench(sizes, threads, steps, repeats, source=None, with_compile=True, quiet=False,
              floors=("flat",)) -> dict:
    """Every size x thread count x floor (side by side: the floors of one size and count in turn)."""
    results = []
    for n in sizes:
        for t in threads:
            for fl in floors:
                results.append(measure(n, t, steps, repeats, source, quiet, floor=fl))
    doc = {"results": results,
           "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
           "machine": machine()}
    if with_compile:
        doc["compile_seconds"] = compile_seconds()
    return doc


def format_bench(doc) -> str:
    glued = any(r.get("floor", "flat") != "flat" for r in doc["results"])
    lines = [f"{'N':>7s} {'thr':>3s} " + ("floor  " if glued else "") + f"{'particle-steps/s':>17s} {'rebuilds/1000':>13s} "
             f"{'B/particle':>10s}  kernel shares"]
    for r in doc["results"]:
        shares = ", ".join(f"{k} {v:.0%}" for k, v in r["kernel_share"].items())
        fl = f"{r.get('floor', 'flat'):6s} " if glued else ""
        lines.append(f"{r['n_particles']:7d} {r['threads']:3d} {fl}{r['particle_steps_per_second']:17.3g} "
                     f"{r['rebuilds_per_1000_steps']:13.1f} {r['bytes_per_particle']:10.0f}  {shares}")
    m = doc["machine"]
    lines.append(f"machine: {m['cpu']}, {m['cores']} cores, numba {m['numba']} "
                 f"({m['threading_layer']} threads), load {m['load_average'][0]:.1f}")
    if "compile_seconds" in doc:
        c = doc["compile_seconds"]
        lines.append(f"start-up to first step: {c['cold']:.1f} s cold (compiling), "
                     f"{c['cached']:.1f} s with the numba cache")
    return "\n".join(lines)


def collapse_ratio(cfg, threads: int = 1, steps: int = 2000, repeats: int = 3, quiet=True,
                   keep: str = None) -> dict:
    """A real collapse's rate against its kernels' (``granucol bench --collapse``): the run of
    config ``cfg`` (its prepared column, prepared first if missing, as ``collapse`` would)
    collapsed to arrest into a scratch folder (or ``keep``), and the bench rate of the same
    column, law and step: the prepared column with its walls removed, `steps` steps run as a
    collapse runs them (run_as_collapse) `repeats` times before the collapse and as often after
    it, the median of all. Rates in particle-steps per second (mobile disks); ``ratio`` is the
    collapse's whole-stage rate over the bench rate, ``ratio_in_steps`` its rate within the
    stepping loop (what a spread deposit costs the kernels themselves). With one thread the
    same two rates are also measured in CPU seconds (``ratio_cpu``: the collapse call's process
    time against the bench's), which a shared machine disturbs less."""
    import dataclasses
    import numba
    from granucol.core.model import model_parameters
    from granucol.io.runfile import RunFile
    from granucol.pipeline.stages import collapse, prepare
    numba.set_num_threads(threads)
    if not cfg.prepared_path.exists():
        prepare(cfg, quiet=quiet, resume=True)
    params = model_parameters(cfg)
    with RunFile(cfg.prepared_path) as pf:
        column = pf.state()

    def bench_rates() -> list:
        sim = Simulation(column.copy(), params)
        sim.set_side_walls(False)
        sim.run(200)                                 # warm-up (compiled already)
        return timed_rates(sim, steps, repeats, (time.perf_counter, time.process_time))

    before, before_cpu = bench_rates()
    with tempfile.TemporaryDirectory(prefix="granucol-bench-") as scratch:
        out = Path(keep) if keep else Path(scratch) / "collapse.h5"
        out.parent.mkdir(parents=True, exist_ok=True)
        linked = out.with_name(out.stem + "_prepared" + out.suffix)
        if linked.resolve() != cfg.prepared_path.resolve():
            if linked.exists() or linked.is_symlink():
                linked.unlink()
            linked.symlink_to(cfg.prepared_path.resolve())
        run_cfg = dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, output=str(out.resolve())))
        c0 = time.process_time()
        collapse(run_cfg, overwrite=True, quiet=quiet)
        collapse_cpu = time.process_time() - c0
        with RunFile(out) as run:
            timing, attrs = run.timing(), run.attrs
            arrested, end_time = bool(attrs["arrested"]), float(attrs["end_time"])
    after, after_cpu = bench_rates()
    bench_rate = float(np.median(before + after))
    bench_cpu = float(np.median(before_cpu + after_cpu))
    collapse_rate_cpu = timing["steps_done"] * column.n / collapse_cpu
    return {"config": str(cfg.source), "n_particles": int(column.n), "threads": threads,
            "dt": params.dt, "law": f"{params.normal_law} / {params.tangential_law}",
            "steps": steps, "repeats": repeats, "arrested": arrested, "end_time": end_time,
            "bench_particle_steps_per_second": bench_rate,
            "bench_particle_steps_per_second_all": [float(r) for r in before + after],
            "collapse_particle_steps_per_second": timing["particle_steps_per_second"],
            "collapse_particle_steps_per_second_in_steps": timing["particle_steps_per_second_in_steps"],
            "ratio": timing["particle_steps_per_second"] / bench_rate,
            "ratio_in_steps": timing["particle_steps_per_second_in_steps"] / bench_rate,
            "ratio_cpu": collapse_rate_cpu / bench_cpu if threads == 1 else None,
            "bench_particle_steps_per_cpu_second": bench_cpu if threads == 1 else None,
            "collapse_particle_steps_per_cpu_second": collapse_rate_cpu if threads == 1 else None,
            "timing": timing}


def format_collapse_ratio(doc) -> str:
    from granucol.core.timing import format_breakdown
    lines = [f"{doc['config']}: N = {doc['n_particles']}, {doc['threads']} thread(s), dt = {doc['dt']:.4g}; "
             f"{'arrested' if doc['arrested'] else 'not arrested'} at t* = {doc['end_time']:.1f}",
             f"  bench rate (the prepared column, walls removed; median of "
             f"{len(doc['bench_particle_steps_per_second_all'])} x {doc['steps']} steps): "
             f"{doc['bench_particle_steps_per_second']:.3g} particle-steps/s",
             f"  collapse: {doc['collapse_particle_steps_per_second']:.3g} particle-steps/s over the stage "
             f"= {doc['ratio']:.2f} x the bench rate; within the steps "
             f"{doc['collapse_particle_steps_per_second_in_steps']:.3g} = {doc['ratio_in_steps']:.2f} x"]
    if doc.get("ratio_cpu") is not None:
        lines.append(f"  in CPU time: the collapse {doc['collapse_particle_steps_per_cpu_second']:.3g}, the bench "
                     f"{doc['bench_particle_steps_per_cpu_second']:.3g} particle-steps per CPU second: "
                     f"{doc['ratio_cpu']:.2f} x")
    return "\n".join(lines + ["  " + line for line in format_breakdown(doc["timing"])])
