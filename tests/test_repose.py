"""The poured heap and its angle of repose (pipeline/pour.py, analysis/repose.py): the angle on
synthetic heaps of known slope, the flank disks, the pour's bookkeeping (history keys, batches,
the source's base), the [pour] config's errors, and a tiny heap poured and held."""
import json
import math

import numpy as np
import pytest

import granucol
from granucol.analysis.repose import flank_disks, repose_angle
from granucol.core.simulation import State
from granucol.errors import GranucolError
from granucol.io.runfile import RunFile
from granucol.pipeline.pour import batches, grow, source_base


def lattice_heap(theta, height=20.0, r=0.5):
    """Equal disks on a hexagonal lattice on the floor, every site whose disk lies under the
    line y = height - |x| tan(theta): a heap with flanks at theta (deg). pos [N, 2], radius [N]."""
    t = math.tan(math.radians(theta))
    pts = []
    for row in range(int(height) + 1):
        y = r + row * math.sqrt(3.0) * r
        for k in range(-200, 201):
            x = 2 * r * k + (r if row % 2 else 0.0)
            if y + r <= height - abs(x) * t + 1e-9:
                pts.append((x, y))
    pos = np.array(pts)
    return pos, np.full(len(pts), r)


@pytest.mark.parametrize("theta", [15.0, 22.0, 30.0, 35.0])
def test_angle_of_a_lattice_heap_is_its_slope(theta):
    """The fit through the disks' envelope recovers the lattice heap's slope within 0.5 deg
    (the steps of the lattice surface are 1 d), and the band is 20-80 % of its height."""
    pos, r = lattice_heap(theta)
    a = repose_angle(pos, r, np.ones(r.size, bool))
    assert a["left"] == pytest.approx(theta, abs=0.5)
    assert a["right"] == pytest.approx(theta, abs=0.5)
    assert a["band_d"] == pytest.approx([0.2 * a["height"], 0.8 * a["height"]])
    assert a["n_left"] > 3 and a["n_right"] > 3


def test_lopsided_heap_and_no_heap():
    """Two flanks of different slope are told apart; no deposit disk: no angle (nan)."""
    pos, r = lattice_heap(20.0)
    steep = pos[:, 0] > 0
    pos2, r2 = lattice_heap(32.0)
    keep = np.concatenate([~steep, pos2[:, 0] > 0])
    both, radius = np.concatenate([pos, pos2]), np.concatenate([r, r2])
    a = repose_angle(both, radius, keep)
    assert a["left"] == pytest.approx(20.0, abs=0.7) and a["right"] == pytest.approx(32.0, abs=0.7)
    none = repose_angle(pos, r, np.zeros(r.size, bool))
    assert math.isnan(none["mean"])


def test_flank_disks_are_the_surface_layer_in_the_band():
    pos, r = lattice_heap(25.0)
    mask = np.ones(r.size, bool)
    a = repose_angle(pos, r, mask)
    f = flank_disks(pos, r, mask, a["band_d"])
    tops = pos[f, 1] + r[f]
    assert f.sum() > 20
    assert tops.min() >= a["band_d"][0] and tops.max() <= a["band_d"][1]
    surface = 20.0 - np.abs(pos[f, 0]) * math.tan(math.radians(25.0))
    assert np.all(surface - tops <= 2.0)          # none deep inside the heap
    assert not f[np.argmin(pos[:, 1] + np.abs(pos[:, 0]))]   # the bottom centre disk is not one


def test_grow_reencodes_history_keys():
    """Keys id_i * (N + G) + id_j: adding B disks keeps mobile ids and moves glued ids up by B."""
    n, g, b = 3, 2, 2
    st = State.at_rest(np.array([[0.0, 0.5], [1.0, 0.5], [2.0, 0.5]]), np.full(n, 0.5), side_walls=False)
    st.glued_pos, st.glued_radius = np.zeros((g, 2)), np.full(g, 0.5)
    pairs = [(0, 1), (1, 3), (2, 4)]
    st.contact_keys = np.array([i * (n + g) + j for i, j in pairs], np.int64)
    st.contact_history = {"delta_max": np.array([0.01, 0.02, 0.03]), "xi": np.array([0.1, 0.2, 0.3]),
                          "phi": np.zeros(3)}
    new = grow(st, np.array([[5.0, 3.0], [6.0, 3.0]]), np.full(b, 0.5), stripe=4)
    m = n + b + g
    assert new.contact_keys.tolist() == [0 * m + 1, 1 * m + 5, 2 * m + 6]
    assert new.contact_history["xi"].tolist() == [0.1, 0.2, 0.3]
    assert new.n == 5 and new.stripe.tolist() == [0, 0, 0, 4, 4]
    assert np.all(new.vel[3:] == 0) and not new.forces_valid and new.ref_pos is None
    assert np.all(np.diff(new.contact_keys) > 0)


def test_batches_and_source_base():
    assert batches(20, 8) == [8, 8, 4] and batches(16, 8) == [8, 8] and batches(3, 8) == [3]
    st = State.at_rest(np.array([[0.0, 0.5], [0.5, 6.0], [9.0, 3.0]]), np.full(3, 0.5), side_walls=False)
    st.vel[1] = (0.0, -2.0)                      # falling
    assert source_base(st, 2.0) == pytest.approx(6.5)
    assert source_base(st, 2.0, slow=1.0) == pytest.approx(1.0)   # the heap under the source only
    empty = State.at_rest(np.zeros((0, 2)), np.zeros(0), side_walls=False)
    assert source_base(empty, 2.0, slow=1.0) == 0.0


POUR = """
[material]
friction = 0.5
[contact]
rolling_friction = 0.1
[column]
packing = "pour"
n_particles = {n}
[pour]
batch = 8
interval = 4.0
source_width = 3.0
[floor]
kind = "glued"
[run]
output = "heap.h5"
max_time = {max_time}
arrest_window = 5.0
arrest_checks = {checks}
"""


@pytest.mark.parametrize("change,says", [
    ({"column": {"n_particles": 50}, "pour": {"batch": 4}}, "a pour key; set column.packing"),
    ({"column": {"packing": "pour"}}, "give column.n_particles"),
    ({"column": {"packing": "pour", "n_particles": 4}, "pour": {"batch": 8}}, "more than column.n_particles"),
    ({"column": {"packing": "pour", "half_width": 5.0, "n_particles": 40}}, "not used by a pour"),
    ({"column": {"packing": "pour", "n_particles": 40}, "pour": {"source_width": 0.5}}, "pour.source_width = 0.5: must be in [1, 100]"),
    ({"column": {"packing": "pour", "n_particles": 40}, "pour": {"batch": 2.0}}, "pour.batch = 2.0: must be an integer"),
    ({"column": {"packing": "pour", "n_particles": 40}, "pour": {"intervall": 2.0}}, "did you mean 'interval'"),
])
def test_pour_config_errors(change, says):
    with pytest.raises(GranucolError) as exc:
        granucol.load_config(change)
    assert says in str(exc.value)


@pytest.fixture(scope="module")
def heap(tmp_path_factory):
    """A heap of 48 disks poured (6 batches) onto the glued floor and held 100 t*."""
    d = tmp_path_factory.mktemp("heap")
    cfg = d / "heap.toml"
    cfg.write_text(POUR.format(n=48, max_time=200.0, checks=20))
    granucol.collapse(granucol.load_config(cfg), quiet=True)
    with granucol.open_run(d / "heap.h5") as run:
        rep = run.report()
    return d, rep


def test_tiny_heap_forms_and_holds(heap):
    d, rep = heap
    with granucol.open_run(d / "heap_prepared.h5") as pf:
        assert pf.stage == "prepared" and pf.n_particles == 48
        assert pf.parameters["packing"] == "pour" and pf.parameters["pour_batch"] == 8
    assert rep["arrested"] and rep["packing"] == "pour" and rep["physics"]["preparation"] == "pour"
    assert rep["loose_particles"] <= 6
    a, r = rep["repose_angle_deg"], rep["repose"]
    assert 5.0 < a["mean"] < 45.0
    assert r["heap_height_d"] > 3.0 and r["source_width_d"] == pytest.approx(3.0)
    assert isinstance(r["backed_up_batches"], int) and 0 <= r["backed_up_batches"] <= 6
    assert r["hold_time"] >= 100.0 - 1e-6
    assert abs(r["drift_deg"]) < 1.0 and r["flank_creep_max"] < 0.1
    assert not any("held" in w for w in rep["warnings"])
    # the collapse flank measure under its name and its old one, the same numbers
    assert rep["deposit_flank_slope_deg"] == rep["flank_angle_deg"]


def test_heap_report_in_table_json_and_csv(heap, tmp_path):
    from granucol.cli import main
    d, rep = heap
    assert main(["analyze", str(d / "heap.h5"), "--csv", str(tmp_path / "h.csv")]) == 0
    head, row = (tmp_path / "h.csv").read_text().splitlines()[:2]
    cols = dict(zip(head.split(","), row.split(",")))
    assert float(cols["repose_angle_deg_mean"]) == pytest.approx(rep["repose_angle_deg"]["mean"])
    assert cols["flank_angle_deg_mean"] == cols["deposit_flank_slope_deg_mean"]
    assert "repose_hold_time" in cols and "repose_flank_creep_max" in cols
    from granucol.analysis.deposit import format_report
    text = format_report(json.loads(json.dumps(rep)))
    assert "angle of repose, left / right (mean), deg" in text and "deposit flank slope" in text
    assert "held after it stopped" in text


def test_short_hold_warns(tmp_path):
    """A heap held less than 100 t* after it stopped says its stationarity is not checked."""
    cfg = tmp_path / "heap.toml"
    cfg.write_text(POUR.format(n=16, max_time=60.0, checks=3))
    granucol.collapse(granucol.load_config(cfg), quiet=True)
    with granucol.open_run(tmp_path / "heap.h5") as run:
        rep = run.report()
    assert rep["arrested"]
    assert any("less than 100: its stationarity is not checked" in w for w in rep["warnings"])


def test_pour_is_the_same_whatever_the_thread_count(tmp_path):
    """The poured heap of one config and seed, prepared with one and with two numba threads:
    the same final state (its digest covers positions, velocities and the contact history)."""
    import os
    import subprocess
    import sys
    digests = []
    for threads in (1, 2):
        d = tmp_path / f"t{threads}"
        d.mkdir()
        (d / "heap.toml").write_text(POUR.format(n=40, max_time=60.0, checks=3))
        res = subprocess.run([sys.executable, "-m", "granucol.cli", "prepare", "heap.toml", "-q"], cwd=d,
                             env=dict(os.environ, NUMBA_NUM_THREADS=str(threads)), capture_output=True,
                             text=True, timeout=600)
        assert res.returncode == 0, res.stderr
        with RunFile(d / "heap_prepared.h5") as rf:
            digests.append(rf.state_digest())
    assert digests[0] == digests[1]


def _study():
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parent.parent / "studies" / "repose_study.py"
    spec = importlib.util.spec_from_file_location("repose_study", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_study_interval_and_priority():
    """The study's interval is mean +/- t(0.975, n - 1) s / sqrt(n) from analysis.stats (no t
    table of its own); its next member is the first setting's until that interval is below
    1 deg, then every setting's to MIN_SEEDS; heaps of a committed table count as finished."""
    from granucol.analysis.stats import t_two_sided
    st = _study()
    assert not hasattr(st, "T95")
    iv = st.interval([1.0, 2.0, 3.0, float("nan")])
    assert (iv["n"], iv["mean"], iv["sd"], iv["dof"]) == (3, 2.0, 1.0, 2)
    assert iv["half"] == pytest.approx(t_two_sided(2) / math.sqrt(3.0))
    assert iv["half"] == pytest.approx(4.303 / math.sqrt(3.0), abs=1e-3)
    assert st.interval([5.0])["half"] is None and st.interval([5.0])["dof"] is None

    class M:   # a member: its setting, seed and angle, finished or not
        def __init__(self, mu, seed, angle=None):
            self.values, self.angle = {"material.friction": mu, "run.seed": seed}, angle

        def finished(self):
            return self.angle is not None
    st._angle = lambda m: m.angle
    first = [M(0.5, k, 15.0 + 10.0 * (k % 2)) for k in range(1, 9)] + [M(0.5, 9)]
    other = [M(0.3, k) for k in range(1, 4)]
    assert st.next_member(first + other) is first[8]          # 8 seeds, interval 4.4 deg
    tight = [M(0.5, k, 20.0 + 0.01 * (k % 2)) for k in range(1, 9)] + [M(0.5, 9)]
    assert st.next_member(tight + other) is other[0]          # the first setting is below 1 deg
    assert st.next_member([M(0.5, 1, 20.0)]) is None
    for k, m in enumerate(tight):
        m.name = f"tight{k}"
    gone = [M(0.5, k) for k in range(1, 10)]              # run files gone, rows committed
    for m, t in zip(gone, tight):
        m.name = t.name
    done = {t.name: t.angle for t in tight[:8]}
    assert st.next_member(gone + other, done) is other[0]    # as if they had been run here
    assert st.next_member(gone + other) is gone[0]
    # below 1 deg from 8 heaps, but fewer than MIN_AT_TARGET: more seeds once the others have 8
    full = [M(0.3, k, 20.0 + 5.0 * (k % 2)) for k in range(1, 9)]
    assert st.next_member(tight + full) is tight[8]


def test_study_table_from_the_committed_rows(tmp_path):
    """studies/repose_study.py summarises and draws the committed per-heap table."""
    from pathlib import Path
    st = _study()
    rows = Path(__file__).resolve().parent.parent / "docs" / "repose" / "repose.csv"
    st.main(["table", "--out", str(tmp_path), "--rows", str(rows), "--runs", str(tmp_path / "no_runs")])
    assert (tmp_path / "repose.csv").read_text() == rows.read_text()   # the rows kept as they are
    summary = list(__import__("csv").DictReader(open(tmp_path / "repose_summary.csv")))
    size = [r for r in summary if r["study"] == "size"]
    assert len(size) == 4 and all(int(r["heaps"]) >= 8 and int(r["dof"]) == int(r["heaps"]) - 1 for r in size)
    assert (tmp_path / "repose.png").stat().st_size > 10_000


def test_study_table_adds_new_heaps_to_the_committed_rows(tmp_path):
    """``table --rows`` keeps the committed rows and adds the member reports' heaps it lacks."""
    import csv
    import json
    from pathlib import Path
    st = _study()
    rows = Path(__file__).resolve().parent.parent / "docs" / "repose" / "repose.csv"
    committed = list(csv.DictReader(open(rows)))
    members = tmp_path / "runs" / "repose_grid" / "members"
    members.mkdir(parents=True)
    rep = {"repose_angle_deg": {"left": 30.0, "right": 32.0, "mean": 31.0}, "n_particles": 400,
           "friction": 0.5, "physics": {"rolling_friction": 0.1}, "loose_particles": 2, "arrested": True,
           "arrest_time": 30.0, "wall_seconds": 3.0,
           "repose": {"backed_up_batches": 1, "band_lo_d": 2.5, "band_hi_d": 10.0, "heap_height_d": 12.5,
                      "hold_time": 20.0, "drift_deg": 0.0, "flank_disks": 70, "flank_creep_max": 0.01,
                      "flank_creep_median": 0.0}}
    old = next(r for r in committed if r["name"] == "mu0.5_mur0.1_seed1")
    for name, seed in (("mu0.5_mur0.1_seed999", 999), ("mu0.5_mur0.1_seed1", 1)):   # new; and one committed
        (members / f"{name}.json").write_text(json.dumps(rep))
        (members / f"{name}.toml").write_text(f"[run]\nseed = {seed}\n")
    st.main(["table", "--out", str(tmp_path / "out"), "--rows", str(rows), "--runs", str(tmp_path / "runs")])
    new = list(csv.DictReader(open(tmp_path / "out" / "repose.csv")))
    assert len(new) == len(committed) + 1
    assert next(r for r in new if r["name"] == "mu0.5_mur0.1_seed1") == old
    assert next(r for r in new if r["name"] == "mu0.5_mur0.1_seed999")["angle_mean_deg"] == "31"
    summary = list(csv.DictReader(open(tmp_path / "out" / "repose_summary.csv")))
    setting = next(r for r in summary if r["study"] == "grid" and r["setting"] == "friction = 0.5, rolling_friction = 0.1")
    n_old = sum(r["study"] == "grid" and r["name"].startswith("mu0.5_mur0.1_") for r in committed)
    assert int(setting["heaps"]) == n_old + 1 and int(setting["dof"]) == n_old
