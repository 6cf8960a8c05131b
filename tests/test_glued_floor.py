"""The glued floor ([floor] kind = "glued"): a row of fixed disks the column is prepared on and
collapses over. The row never moves, no disk sinks into it deeper than a pocket, heights are
measured from its top, run files and checkpoints keep it (a resumed run is bit-identical),
files without it open as flat-floor runs, bad keys are one-line errors, and the flat floor
is the code before it bit for bit."""
import hashlib
import json
import math

import h5py
import numpy as np
import pytest

from conftest import TINY_TOML, contact_rows, jammed_box, params
from granucol.analysis import deposit as analysis
from granucol.cli import main
from granucol.core.config import build_config, config_from_text
from granucol.core.floor import glued_row, pocket_depth, row_for, row_half_length
from granucol.core.model import model_parameters
from granucol.core.simulation import Simulation, State
from granucol.errors import GranucolError
from granucol.io.runfile import RunFile
from runhelp import assert_same_run, run_cli

GLUED_TOML = TINY_TOML + '\n[floor]\nkind = "glued"\n'


@pytest.fixture(scope="module")
def glued_run(tmp_path_factory):
    """A 120-disk column prepared and collapsed on the default glued floor (tiny.toml)."""
    d = tmp_path_factory.mktemp("glued")
    (d / "tiny.toml").write_text(GLUED_TOML)
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 0
    return d


def test_row_geometry():
    pos, r = glued_row(1.0, 1.2, 10.0)
    assert np.array_equal(pos[:, 0], 1.2 * np.arange(-9, 10))      # one at x = 0, symmetric
    assert (pos[:, 1] == 0.5).all() and (r == 0.5).all()         # resting on y = 0
    assert row_half_length(18.0, 15.0) == 18.0 * 46 + 20.0
    cfg = build_config({"floor": {"kind": "glued"}, "column": {"n_particles": 100}})
    pos, r = row_for(cfg, 5.0, 2.0)
    assert np.array_equal(np.diff(pos[:, 0]), np.ones(r.size - 1)) and pos[:, 0].max() >= 55.0
    assert row_for(build_config({"column": {"n_particles": 100}}), 5.0, 2.0)[1].size == 0
    # a disk in a touching pocket: 0.134 d (r = R = 0.5), 0.142 d for the smallest (r = 0.45)
    assert pocket_depth(0.5, 1.0, 0.5) == pytest.approx(1 - math.sqrt(0.75), abs=1e-12)
    assert pocket_depth(0.5, 1.0, 0.45) == pytest.approx(0.142, abs=5e-4)


def test_glued_disks_never_move_through_steps_and_reorderings(glued_run):
    with RunFile(glued_run / "tiny_prepared.h5") as pf:
        state, cfg = pf.state(), config_from_text(pf.config_text)
    row0 = state.glued_pos.copy()
    sim = Simulation(state, model_parameters(cfg))
    sim.set_side_walls(False)
    rebuilds = sim.rebuilds
    sim.run(3000)
    assert sim.rebuilds > rebuilds                       # the slots were re-sorted meanwhile
    assert np.array_equal(sim.glued_positions(), row0)   # bit for bit
    glued = sim.ids >= state.n
    assert not sim.inv_mass[glued].any() and not sim.inv_inertia[glued].any()
    assert not sim.slots["vel"][:, glued].any() and not sim.slots["omega"][glued].any()
    assert (sim.inv_mass[~glued] > 0).all()
    # the collapse file holds the prepared file's row, unchanged
    with RunFile(glued_run / "tiny.h5") as run:
        assert np.array_equal(run.glued()[0], row0)


def test_the_column_rests_on_the_row_and_never_sinks_into_it(glued_run):
    with RunFile(glued_run / "tiny.h5") as run:
        gpos, grad = run.glued()
        radius = run.frame(0)["radius"]
        low = min(float(np.min(run.frame(i)["pos"][:, 1] - radius)) for i in range(len(run.frame_times())))
        prm = run.parameters
    top = float(grad[0] * 2)
    assert prm["floor_kind"] == "glued" and prm["floor_top"] == top == 1.0
    assert prm["n_glued"] == grad.size and gpos[:, 0].max() >= row_half_length(prm["half_width"], 2.0)
    deepest = pocket_depth(0.5, 1.0, float(radius.min()))
    assert top - deepest - 0.02 < low < top            # in the pockets, never through the row


def test_heights_and_energies_from_the_row_top(glued_run, capsys):
    assert main(["analyze", str(glued_run / "tiny.h5"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["floor"] == "glued" and rep["floor_top_d"] == 1.0
    with RunFile(glued_run / "tiny.h5") as run:
        r0 = run.parameters["half_width"]
        f0, st = run.frame(0), run.state()
        e0 = run.attrs["initial_potential_energy"]
    h0_raw = analysis.column_height(f0["pos"], f0["radius"], r0)
    assert rep["initial_height"] * r0 == pytest.approx(h0_raw - 1.0, abs=1e-9)
    dep = analysis.measure_deposit(st.pos, st.radius, st.vel, st.omega, st.mass)
    assert rep["final_height"] * r0 == pytest.approx(dep.height - 1.0, abs=1e-12)
    assert rep["final_spread"] * r0 == pytest.approx(dep.spread, abs=1e-12)   # spreads unchanged
    assert e0 == pytest.approx(float(np.sum(f0["mass"] * (f0["pos"][:, 1] - 1.0))), rel=1e-12)
    assert rep["n_particles"] == 120 and rep["loose_particles"] < 120
    e = rep["energy"]      # the balance closes with the glued disks' share of the springs in it
    assert e["balance_error_max"] < 1e-3
    gap = e["dissipated"] - e["dissipated_direct"] - e["rotational"] - e["elastic"] + e["initial_elastic"]
    assert abs(gap) < 2 * e["balance_error_max"] + 1e-9


def test_exports_mark_the_glued_disks(glued_run, tmp_path):
    run_file = glued_run / "tiny.h5"
    assert main(["export", str(run_file), "--lammps-dump", str(tmp_path / "t.dump")]) == 0
    from granucol.io.lammps_dump import read_dump_columns
    c = read_dump_columns(tmp_path / "t.dump", last=True)
    with RunFile(run_file) as run:
        g = run.glued()[1].size
    assert (c["fixed"] == 1).sum() == g and (c["fixed"] == 0).sum() == 120
    assert set(c["type"][c["fixed"] == 1]) == {c["type"][c["fixed"] == 0].max() + 1}
    assert main(["analyze", str(run_file), "--deposit", str(tmp_path / "d.csv")]) == 0
    rows = (tmp_path / "d.csv").read_text().splitlines()
    assert rows[0].endswith(",fixed") and len(rows) == 1 + 120 + g
    assert main(["plot", str(run_file), "-o", str(tmp_path / "s.png")]) == 0


def test_resume_is_bit_identical_and_checkpoints_keep_the_row(glued_run, tmp_path):
    """Against glued_run, the same run without checkpoints (checkpoints do not change a run;
    the config texts differ in the checkpoint key only)."""
    text = GLUED_TOML.replace("arrest_window = 1.0\n", "arrest_window = 1.0\ncheckpoint_interval = 2.0\n")
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "tiny.toml").write_text(text)
    assert main(["prepare", str(cut / "tiny.toml"), "--quiet"]) == 0
    # SIGKILL while the collapse writes its 3rd checkpoint: it goes on from the 2nd
    rc, _, _ = run_cli(["collapse", "tiny.toml", "--quiet"], cut,
                       env={"GRANUCOL_TEST_CRASH_CHECKPOINT": "3:copy"})
    assert rc != 0 and (cut / "tiny.h5.checkpoint").exists()
    with RunFile(cut / "tiny.h5.checkpoint", checkpoint=True) as ck:
        assert ck.state().n_glued == ck.glued()[1].size > 0
    assert main(["collapse", str(cut / "tiny.toml"), "--resume", "--quiet"]) == 0
    for name in ("tiny_prepared.h5", "tiny.h5"):
        assert_same_run(glued_run / name, cut / name, ignore=("parameters/config", "@config_sha256"))


def test_files_without_a_floor_record_open_as_flat(tiny_run, tmp_path, capsys):
    old = tmp_path / "old.h5"
    old.write_bytes((tiny_run / "tiny.h5").read_bytes())
    with h5py.File(old, "r+") as f:      # as written before the glued floor: no floor record
        for k in ("floor_kind", "floor_top"):
            if k in f["parameters"].attrs:
                del f["parameters"].attrs[k]
        assert "glued_pos" not in f["granucol/state"]
    assert main(["analyze", str(old), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["floor"] == "flat" and rep["floor_top_d"] == 0.0 and rep["n_particles"] == 120
    with RunFile(old) as run:
        assert run.glued()[1].size == 0 and run.state().n_glued == 0


@pytest.mark.parametrize("floor,says", [
    ({"kind": "rough"}, "floor.kind = 'rough': must be one of 'flat', 'glued'"),
    ({"kind": "glued", "glued_spacing": 0.9}, "floor.glued_spacing = 0.9: below floor.glued_diameter"),
    ({"kind": "glued", "glued_spacing": 1.95}, "lets the smallest column disk (0.9 d"),
    ({"kind": "glued", "glued_diameter": 0.2, "glued_spacing": 1.0}, "would sink to the flat floor"),
    ({"kind": "glued", "glued_diameter": 50.0}, "floor.glued_diameter = 50.0: must be in [0.1, 10]"),
    ({"glued_diameter": 1.0}, "a glued-floor key; set floor.kind"),
    ({"kind": "glued", "glued_spacing": "1"}, "floor.glued_spacing = '1': must be a number"),
])
def test_bad_floor_keys_are_one_line_errors(floor, says):
    with pytest.raises(GranucolError) as exc:
        build_config({"floor": floor, "column": {"n_particles": 100}}, source="c.toml")
    msg = str(exc.value)
    assert says in msg and "\n" not in msg and msg.startswith("c.toml: ")


def test_packing_files_keep_their_floor(glued_run, tiny_run, tmp_path, capsys):
    # a flat config refuses a column prepared on a glued floor, and the other way round
    for cfg_text, packing in ((TINY_TOML, glued_run / "tiny_prepared.h5"),
                              (GLUED_TOML, tiny_run / "tiny_prepared.h5")):
        text = cfg_text.replace("stripes = 3\n", f'stripes = 3\npacking = "file"\npacking_file = "{packing}"\n')
        text = text.replace('output = "tiny.h5"', f'output = "{tmp_path / "p.h5"}"')
        (tmp_path / "p.toml").write_text(text)
        assert main(["collapse", str(tmp_path / "p.toml"), "--quiet"]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "floor" in err, err
    # a dump exported from the glued packing: its fixed rows dropped, the config's row laid under
    # it (accepted on the glued floor, refused on the flat one)
    assert main(["export", str(glued_run / "tiny_prepared.h5"), "--lammps-dump", str(tmp_path / "g.dump")]) == 0
    for cfg_text, rc, name in ((GLUED_TOML, 0, "d.h5"), (TINY_TOML, 2, "e.h5")):
        text = cfg_text.replace("stripes = 3\n", f'stripes = 3\npacking = "file"\npacking_file = "g.dump"\n')
        (tmp_path / "d.toml").write_text(text.replace('output = "tiny.h5"', f'output = "{name}"'))
        assert main(["collapse", str(tmp_path / "d.toml"), "--quiet"]) == rc
        err = capsys.readouterr().err.strip()
        assert (rc == 0) == (err == "") and (rc == 0 or ("marked fixed" in err and len(err.splitlines()) == 1)), err
    with RunFile(tmp_path / "d.h5") as run:
        assert run.glued()[1].size > 0 and run.parameters["floor_kind"] == "glued"
    # the glued config takes the glued packing with its row: the default run bit for bit
    text = GLUED_TOML.replace("stripes = 3\n", f'stripes = 3\npacking = "file"\npacking_file = '
                                               f'"{glued_run / "tiny_prepared.h5"}"\n')
    (tmp_path / "q.toml").write_text(text.replace('output = "tiny.h5"', 'output = "q.h5"'))
    assert main(["collapse", str(tmp_path / "q.toml"), "--quiet"]) == 0
    with RunFile(tmp_path / "q.h5") as a, RunFile(glued_run / "tiny.h5") as b:
        assert np.array_equal(a.state().pos, b.state().pos)
        assert np.array_equal(a.glued()[0], b.glued()[0])


# The flat floor is the code before the glued floor bit for bit: this hash was made by the
# commit before it (dd2f1c8) from the same scene (a jammed box with walls, then without).
FLAT_HASH = "0d0daf92aa2a7a68b4ff0856c48ef475c75a221a85a62e19b39513e8ea50e39d"


def test_flat_floor_is_bit_identical_to_the_code_before():
    pos, vel, omega, radius = jammed_box(n=300, seed=5, half_width=10.0)
    st = State.at_rest(pos, radius, half_width=10.0, side_walls=True)
    st.vel[:] = vel
    st.omega[:] = omega
    sim = Simulation(st, params(kl=2e4, skin=0.3))
    sim.run(1500)
    sim.set_side_walls(False)
    sim.run(1500)
    e = sim.energies()
    h = hashlib.sha256()
    for a in (st.pos, st.vel, st.omega, st.force, st.torque, st.losses["friction"],
              st.losses["hysteresis"], st.elastic, st.wall_history["xi"], st.wall_history["delta_max"],
              *contact_rows(sim),
              np.array([e.potential, e.kinetic, e.rotational, e.elastic])):
        h.update(np.ascontiguousarray(a).tobytes())
    assert h.hexdigest() == FLAT_HASH


def test_stored_energy_of_contacts_with_glued_disks_is_counted_whole():
    """A disk on two fixed disks (verify case 11's scene): the springs' stored energy is the
    whole of both contacts' (the glued disks' half included), and no fixed disk has mass."""
    from granucol.checks.verify import scene_parameters, two_supports
    from granucol.kernels.walton_braun import walton_braun
    kl = 1.0e5
    st = two_supports(math.radians(30.0), math.radians(10.0), kl)
    p = scene_parameters(eps=0.75, mu=0.5, kl=kl, m_eff=1.0, dt_fraction=1 / 50, gravity=1.0)
    sim = Simulation(st, p)
    sim.run(10)
    want = 0.0
    for gp, gr in zip(st.glued_pos, st.glued_radius):
        delta = st.radius[0] + gr - float(np.hypot(*(st.pos[0] - gp)))
        want += walton_braun(delta, delta, p.kappa_loading, p.kappa_unloading)[3]
    assert sim.energies().elastic == pytest.approx(want, rel=1e-6)
    assert sim.energies().potential == pytest.approx(st.pos[0, 1], rel=1e-15)   # the disk's alone


def test_only_the_reachable_part_of_the_row_is_simulated_and_the_results_do_not_care(glued_run):
    """Glued disks out of the column's reach are left out of the slots (chosen at every
    rebuild); the run is bit for bit the one with the whole row in them."""
    with RunFile(glued_run / "tiny_prepared.h5") as pf:
        cfg = config_from_text(pf.config_text)
        states = [pf.state(), pf.state()]
    sims = [Simulation(st, model_parameters(cfg), lazy_floor=lazy) for st, lazy in zip(states, (True, False))]
    assert sims[0].ids.size < sims[1].ids.size == states[1].n + states[1].n_glued
    sizes = set()
    for sim in sims:
        sim.set_side_walls(False)
        for _ in range(8):
            sim.run(2000)
            sizes.add(sim.ids.size) if sim.lazy_floor else None
    assert len(sizes) > 1                    # the active part grew as the column spread
    a, b = states
    for name in State.ARRAYS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for block in State.BLOCKS:
        x, y = getattr(a, block), getattr(b, block)
        assert list(x) == list(y) and all(np.array_equal(x[k], y[k]) for k in x), block
    for x, y in zip(contact_rows(sims[0]), contact_rows(sims[1])):
        assert np.array_equal(x, y)
    assert sims[0].energies() == sims[1].energies()
    assert np.array_equal(sims[0].glued_positions(), sims[1].glued_positions())
