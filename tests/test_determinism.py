"""Same config and seed: bit-identical results whatever the thread count or the skin."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

# Runs a list of scenes, one after the other, in one process; prints one JSON row per scene.
SCRIPT = r"""
import hashlib, json, sys
import numpy as np
sys.path.insert(0, {tests!r})
from conftest import contact_rows, jammed_box, params
from granucol.core.simulation import Simulation, State
import numba
if not {marked}:   # the pair kernel stores the zeros of every open pair again
    from granucol.kernels import walton_braun
    del walton_braun.MARKS_CONTACT
reach_of = Simulation._floor_reach
rows = []
for skin, walls, full_floor in {scenes!r}:
    pos, vel, omega, radius = jammed_box(n=300, seed=5, half_width=10.0)
    st = State.at_rest(pos, radius, half_width=10.0, side_walls=walls)
    st.vel[:] = vel; st.omega[:] = omega
    # full_floor: the gather takes the floor into account for every disk
    Simulation._floor_reach = (lambda self: self.ids.size) if full_floor else reach_of
    sim = Simulation(st, params(kl=2e4, skin=skin))
    sim.run(1500)
    reach = sim._floor_reach()
    h = hashlib.sha256()
    for a in (st.pos, st.vel, st.omega, st.force, st.torque, st.losses["friction"],
              st.losses["hysteresis"], st.elastic, st.wall_history["xi"], st.wall_history["delta_max"],
              *contact_rows(sim)):
        h.update(np.ascontiguousarray(a).tobytes())
    rows.append({{"hash": h.hexdigest(), "threads": numba.get_num_threads(), "rebuilds": sim.rebuilds,
                 "reach": reach, "n": st.n}})
print(json.dumps(rows))
"""

# (threads, marked): the scenes (skin, side walls, full floor) run by one process with
# NUMBA_NUM_THREADS = threads
PLAN = {
    (1, True): [(0.3, True, False), (0.3, False, False), (0.3, False, True)],
    (2, True): [(0.3, True, False), (0.1, True, False), (0.6, True, False),
                (0.1, False, False), (0.6, False, False)],
    (1, False): [(0.3, True, False), (0.3, False, False)],
}


@pytest.fixture(scope="module")
def runs():
    """{(threads, skin, walls, full_floor, marked): result}, three processes in all."""
    out = {}
    for (threads, marked), scenes in PLAN.items():
        env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
        code = SCRIPT.format(tests=str(Path(__file__).parent), marked=marked, scenes=scenes)
        res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                             check=True, timeout=600)
        rows = json.loads(res.stdout.strip().splitlines()[-1])
        assert len(rows) == len(scenes)
        for scene, row in zip(scenes, rows):
            assert row["threads"] == threads
            out[(threads, *scene, marked)] = row
    return out


def _run(runs, threads, skin, walls=True, full_floor=False, marked=True):
    return runs[(threads, skin, walls, full_floor, marked)]


def test_bit_identical_with_one_and_two_threads(runs):
    one, two = _run(runs, 1, 0.3), _run(runs, 2, 0.3)
    assert one["threads"] == 1 and two["threads"] == 2
    assert one["hash"] == two["hash"]


def test_bit_identical_whatever_the_rebuild_schedule(runs):
    # partners are summed in id order, pairs belong to the smaller id and absent contacts add
    # exact zeros, so the skin (hence when lists are rebuilt and the disks re-sorted in
    # memory) does not change a single bit
    a, b = _run(runs, 2, 0.1), _run(runs, 2, 0.6)
    assert a["rebuilds"] != b["rebuilds"]
    assert a["hash"] == b["hash"]


def test_the_floor_skipped_beyond_its_reach_changes_no_bit(runs):
    # without side walls (a collapse's steps) the gather looks at the floor only for the first
    # slots, the disks within half a skin of it at the last rebuild or with floor history
    # (Simulation._floor_reach); the rest would add nothing, whatever the skin or threads
    full = _run(runs, 1, 0.3, walls=False, full_floor=True)
    assert full["reach"] == full["n"]
    for threads, skin in ((1, 0.3), (2, 0.1), (2, 0.6)):
        run = _run(runs, threads, skin, walls=False)
        assert 0 < run["reach"] < run["n"] // 2
        assert run["hash"] == full["hash"], (threads, skin)


def test_passing_by_the_pairs_open_at_the_last_step_changes_no_bit(runs):
    # with walton_braun (delta_max > 0 after every step with an overlap) the pair kernel
    # passes by an open pair whose delta_max is zero: its history and record are zeros already
    for walls in (True, False):
        marked = _run(runs, 1, 0.3, walls=walls)
        unmarked = _run(runs, 1, 0.3, walls=walls, marked=False)
        assert marked["hash"] == unmarked["hash"], walls
