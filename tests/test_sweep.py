"""Sweeps: members from a base config, validation, the table against the member files,
failure isolation, a kill in the middle and the same command again, a Dask cluster, the fit."""
import contextlib
import csv
import io
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from granucol.analysis import fit
from granucol.study import sweep
from granucol.analysis.deposit import report
from granucol.cli import main
from granucol.errors import GranucolError
from granucol.io.runfile import RunFile

CONFIGS = Path(__file__).parent.parent / "configs" / "zenit2005"

# the sweep tests' base config; like conftest.TINY_TOML but with 60 disks and a 12 t* collapse
# (members are many and short), so the two are kept apart on purpose
BASE = """
[material]
restitution = 0.75
friction = 0.5

[contact]
stiffness = 1.0e5

[column]
aspect_ratio = 2.0
n_particles = 60
stripes = 3

[prepare]
max_time = 60.0
rest_kinetic_energy = 1e-5

[run]
seed = 7
output = "x.h5"
dt_fraction = 0.05
max_time = 12.0
arrest_window = 1.0
"""


def write_sweep(d: Path, axes: str, extra: str = "") -> Path:
    (d / "base.toml").write_text(BASE)
    p = d / "sw.toml"
    p.write_text(f'[sweep]\nname = "t"\nbase = "base.toml"\noutput = "out"\n{extra}\n[axes]\n{axes}\n')
    return p


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A 4-member sweep run once through the command line: two members settle, two are given
    prepare.max_time = 0.5 and fail."""
    d = tmp_path_factory.mktemp("sweep")
    p = write_sweep(d, '"prepare.max_time" = [0.5, 60.0]\n"column.aspect_ratio" = [0.6, 2.0]\n')
    status = main(["sweep", str(p), "--workers", "2"])
    return d, p, status


def test_members_named_and_written(swept):
    d, p, status = swept
    members = d / "out" / "members"
    names = sorted(x.stem for x in members.glob("*.toml"))
    assert names == ["max_time0.5_a0.6", "max_time0.5_a2", "max_time60_a0.6", "max_time60_a2"]
    text = (members / "max_time60_a2.toml").read_text()
    from granucol.core.config import load_config
    cfg = load_config(members / "max_time60_a2.toml")
    assert cfg.column.aspect_ratio == 2.0 and cfg.prepare.max_time == 60.0
    assert cfg.run.output == "max_time60_a2.h5" and cfg.column.n_particles == 60
    assert "varied: prepare.max_time = 60, column.aspect_ratio = 2" in text


def test_failed_members_reported_others_finish(swept):
    d, p, status = swept
    assert status == 1   # a member failed
    members = d / "out" / "members"
    for name in ("max_time0.5_a0.6", "max_time0.5_a2"):
        why = (members / f"{name}.failed").read_text()
        assert "did not come to rest within prepare.max_time" in why
        assert not (members / f"{name}.h5").exists()
    doc = json.loads((d / "out" / "results.json").read_text())
    assert doc["finished"] == 2 and doc["members"] == 4
    assert {u["name"] for u in doc["unfinished"]} == {"max_time0.5_a0.6", "max_time0.5_a2"}
    assert all("prepare.max_time" in u["why"] for u in doc["unfinished"])


def test_table_matches_member_files(swept):
    d, p, status = swept
    with open(d / "out" / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2
    for col in ("friction", "restitution", "n_particles", "aspect_ratio", "final_height",
                "final_spread", "runout", "arrest_time", "seed", "column.aspect_ratio",
                "prepare.max_time", "energy_potential", "energy_kinetic", "wall_seconds", "prepare_wall_seconds", "flat_top"):
        assert col in rows[0], col
    for row in rows:
        with RunFile(d / "out" / "members" / f"{row['name']}.h5") as run:
            rep = report(run)
            seed = int(run.parameters["seed"])
        assert int(row["n_particles"]) == rep["n_particles"] == 60
        assert int(row["seed"]) == seed == 7
        assert float(row["column.aspect_ratio"]) in (0.6, 2.0)
        for k in ("aspect_ratio", "final_height", "final_spread", "runout", "friction", "restitution"):
            assert float(row[k]) == pytest.approx(rep[k], rel=1e-12, nan_ok=True), k
        assert float(row["energy_potential"]) == pytest.approx(rep["energy"]["potential"], rel=1e-12)
        assert (row["arrest_time"] == "") == (rep["arrest_time"] is None)
        if rep["arrested"]:   # an arrested deposit holds at least half of the disks
            assert rep["loose_particles"] <= rep["n_particles"] / 2
        h0, hf = rep["initial_height"] * rep["half_width"], rep["final_height"] * rep["half_width"]
        assert row["flat_top"] == str(h0 - hf < sweep.FLAT_TOP_TOLERANCE)
    assert (d / "out" / "fig3_height.png").stat().st_size > 1000
    assert (d / "out" / "fig4_spread.pdf").exists()


def test_rerun_skips_finished_retries_failed(swept, capsys):
    d, p, status = swept
    members = d / "out" / "members"
    done = {n: (members / f"{n}.h5").stat().st_mtime_ns for n in ("max_time60_a0.6", "max_time60_a2")}
    failed_before = (members / "max_time0.5_a2.failed").stat().st_mtime_ns
    assert main(["sweep", str(p), "--workers", "2"]) == 1
    err = capsys.readouterr().err
    assert "2 finished already, running 2" in err
    assert {n: (members / f"{n}.h5").stat().st_mtime_ns for n in done} == done
    assert (members / "max_time0.5_a2.failed").stat().st_mtime_ns > failed_before


def test_invalid_member_stops_before_anything(tmp_path):
    p = write_sweep(tmp_path, '"material.friction" = [0.3, -1.0]\n"column.aspect_ratio" = [1.0]\n')
    with pytest.raises(GranucolError) as e:
        sweep.load_sweep(p)
    assert str(e.value) == f"{p}: axes material.friction = -1.0: must be >= 0"   # once, the sweep file's
    assert main(["sweep", str(p)]) == 2
    assert not (tmp_path / "out").exists()
    p = write_sweep(tmp_path, '"material.fricton" = [0.3, 0.5]\n"column.aspect_ratio" = [1.0, 2.0]\n')
    with pytest.raises(GranucolError) as e:
        sweep.load_sweep(p)
    assert str(e.value) == (f"{p}, line 7: axes \"material.fricton\": unknown config key "
                            f"(did you mean 'material.friction'?)")
    p = write_sweep(tmp_path, '"friction" = [0.3]\n')
    with pytest.raises(GranucolError, match="not a config key"):
        sweep.load_sweep(p)


def test_bad_keys_told_against_where_they_were_written(tmp_path, capsys):
    p = write_sweep(tmp_path, '"material.friction" = [0.3]\n', extra='[set]\n"column.n_particles" = 60.0\n')
    assert main(["sweep", str(p)]) == 2
    err = capsys.readouterr().err
    assert err == f"granucol: error: {p}: set column.n_particles = 60.0: must be an integer (write 60, not 60.0)\n"
    p = write_sweep(tmp_path, '"material.friction" = [0.3, 0.5]\n')
    (tmp_path / "base.toml").write_text(BASE.replace("[column]", "[columns]"))
    assert main(["sweep", str(p)]) == 2
    err = capsys.readouterr().err
    assert err == f"granucol: error: {tmp_path / 'base.toml'}: unknown table [columns] (did you mean 'column'?)\n"
    assert not (tmp_path / "out").exists()


def test_few_aspect_ratios_give_a_caveat():
    rows = [{"name": f"a{a}", "friction": 0.3, "arrested": True, "aspect_ratio": a, "final_height": h,
             "flat_top": a < 0.5, "runout": 2 * a} for a, h in [(0.3, 0.3), (0.7, 0.6), (1.5, 0.8), (4.0, 1.0)]]
    fits = sweep.analyse(rows)
    f = fits["0.3"]
    assert f["aspect_ratios"] == 4 and f["height_fit"]["n_boot_drawn"] == 200
    assert f["height_fit"]["n_boot"] < 200   # resamplings with fewer than 3 distinct a dropped
    assert "4 aspect ratios" in f["caveat"] and "add aspect ratios" in f["caveat"]
    doc = {"sweep": "s", "finished": 4, "members": 4, "fits": fits, "unfinished": [],
           "warnings": [f["caveat"]]}
    text = sweep.format_summary(doc)
    assert "(see the warning)" in text and "warning: mu = 0.3" in text
    rows += [dict(rows[0], name=f"b{a}", aspect_ratio=a, final_height=a ** 0.3) for a in (2.0, 6.0, 9.0)]
    assert sweep.analyse(rows)["0.3"]["caveat"] is None


def test_members_held_to_max_time_enter_the_height_fit_alone():
    """A member that did not arrest but whose resting deposit has a centre and covers the
    column's base enters the height fit (held), not the runout's; one without a resting
    centre, or narrower than the column (still spreading as a whole), enters neither."""
    law = lambda a: a if a < 0.5 else 0.5 ** 0.7 * a ** 0.3   # noqa: E731  (a_crit 0.5, b 0.3)
    rows = [{"name": f"a{a}", "friction": 0.3, "arrested": a >= 1.0, "aspect_ratio": a,
             "final_height": law(a), "flat_top": a < 0.5, "runout": 2 * a}
            for a in (0.2, 0.3, 0.4, 0.7, 1.0, 2.0, 4.0, 8.0)]
    rows[3]["runout"] = 50.0                     # a held member's flickering edge: not fitted
    rows.append(dict(rows[0], name="gone", aspect_ratio=0.25, final_height=float("nan")))
    rows.append(dict(rows[0], name="spreading", aspect_ratio=0.35, final_height=0.05, runout=-0.4))
    f = sweep.analyse(rows)["0.3"]
    assert f["held"] == ["a0.2", "a0.3", "a0.4", "a0.7"] and f["left_out"] == ["gone", "spreading"]
    assert set(f["not_arrested"]) == {"a0.2", "a0.3", "a0.4", "a0.7", "gone", "spreading"}
    assert f["members"] == 8 and f["arrested"] == 4 and f["caveat"] is None
    assert f["height_fit"]["a_crit"] == pytest.approx(0.5, rel=0.05)
    assert f["runout_fit"]["n_points"] == 4 and f["runout_fit"]["b"] == pytest.approx(1.0)


def test_an_a_crit_below_every_member_is_called_extrapolated():
    """With no member on the lower branch (here: the short columns did not arrest and have no
    resting centre) the fit's a_crit is an extrapolation, and the caveat says so."""
    rows = [{"name": f"a{a}", "friction": 0.57, "arrested": a >= 2, "aspect_ratio": a,
             "final_height": 0.9 * a ** 0.05 if a >= 2 else float("nan"), "flat_top": False,
             "runout": 2 * a} for a in (0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 10.0, 12.0, 15.0)]
    f = sweep.analyse(rows)["0.57"]
    assert f["height_fit"]["a_crit"] < 2.0
    assert "extrapolated" in f["caveat"] and len(f["left_out"]) == 3


def test_paper_sweep_files_validate():
    full = sweep.load_sweep(CONFIGS / "sweep.toml")
    assert len(full.members) == 3 * 2 * 15
    assert full.members[0].name == "seed1_mu0.3_a0.2"
    quick = sweep.load_sweep(CONFIGS / "sweep.toml", quick=True)
    assert len(quick.members) == 8 and quick.output.name == "zenit2005_quick"
    assert "n_particles = 400" in quick.members[0].text and "half_width" not in quick.members[0].text
    eps = sweep.load_sweep(CONFIGS / "sweep_restitution.toml")
    assert sorted({m.values["material.restitution"] for m in eps.members}) == [0.5, 0.95]   # 0.75: the main sweep
    assert sorted({m.values["column.aspect_ratio"] for m in eps.members}) == [0.5, 3.0, 8.0, 10.0]
    ku = sweep.load_sweep(CONFIGS / "sweep_stiffness.toml")
    assert all("unloading_stiffness = 799000.0" in m.text for m in ku.members)
    assert len(sweep.load_sweep(CONFIGS / "sweep_n600.toml").members) == 40
    wide = sweep.load_sweep(CONFIGS / "sweep_wide.toml")
    assert len(wide.members) == 36 and all("half_width = 36.0" in m.text for m in wide.members)


def test_kill_in_the_middle_then_same_command_finishes(tmp_path):
    """SIGKILL the whole sweep (its process group, members too) after the first member
    finished; the same command then runs only the rest."""
    p = write_sweep(tmp_path, '"column.aspect_ratio" = [0.6, 1.0, 2.0]\n')
    members = tmp_path / "out" / "members"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "granucol.cli", "sweep", str(p), "--workers", "1", "--no-figures"]
    proc = subprocess.Popen(cmd, env=env, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.time() + 120
    while not list(members.glob("*.json")) and time.time() < deadline:
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    time.sleep(0.2)
    first = {x.stem: x.stat().st_mtime_ns for x in members.glob("*.json")}
    assert 1 <= len(first) < 3
    err = io.StringIO()   # the same command again, in process
    with contextlib.redirect_stderr(err):
        assert main(cmd[3:]) == 0
    err = err.getvalue()
    assert f"{len(first)} finished already, running {3 - len(first)}" in err
    assert "[3/3]" in err and "left" in err
    assert {n: (members / f"{n}.json").stat().st_mtime_ns for n in first} == first
    assert len(list(members.glob("*.json"))) == 3
    with open(tmp_path / "out" / "results.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 3


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    p = write_sweep(tmp_path, '"material.friction" = [0.3, 0.57]\n"column.aspect_ratio" = [1.0]\n')
    sw = sweep.load_sweep(p)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        res = sweep.run_sweep(sw, scheduler=cluster.scheduler_address, log=lambda s: None)
    assert sorted(res["done"]) == ["mu0.3_a1", "mu0.57_a1"] and not res["failed"]
    doc = sweep.write_results(sw, figures=False)
    assert [r["friction"] for r in sorted(doc["rows"], key=lambda r: r["friction"])] == [0.3, 0.57]


def test_piecewise_fit_recovers_known_law():
    rng = np.random.default_rng(1)
    a = np.repeat(np.geomspace(0.2, 15, 12), 2)
    ac, b = 0.45, 0.3
    h = np.where(a < ac, a, ac ** (1 - b) * a ** b) * np.exp(0.02 * rng.standard_normal(a.size))
    f = fit.fit_piecewise(a, h, n_boot=100)
    assert f["a_crit"] == pytest.approx(ac, rel=0.1)
    assert f["b"] == pytest.approx(b, abs=0.03)
    assert 0 < f["a_crit_std"] < 0.1 and 0 < f["b_std"] < 0.05
    assert f["c"] == pytest.approx(f["a_crit"] ** (1 - f["b"]))
    flat = fit.direct_a_crit([0.2, 0.3, 0.5, 1.0], [True, True, False, False])
    assert flat == {"largest_flat": 0.3, "smallest_not_flat": 0.5, "consistent": True}
    pl = fit.power_law([1, 2, 4, 8], [2 * x ** 0.5 for x in (1, 2, 4, 8)], 1.5)
    assert pl["b"] == pytest.approx(0.5) and pl["n_points"] == 3
    assert math.isclose(pl["c"], 2.0)


@pytest.mark.slow
def test_paper_quick_sweep_end_to_end(tmp_path):
    """granucol sweep configs/zenit2005/sweep.toml --quick (8 members of 400 disks, a few
    minutes): the table matches the member files, the figures exist, and both frictions get an
    a_crit between 0.2 and 1 with the tall columns (a >= 1.5) lower than they were built and
    the arrested short ones (a = 0.3) flat. One seed per member: a column near a_crit may
    break up without arresting (the kernels package's reordered arithmetic did that to
    mu = 0.57, a = 0.3); at most one may, and it is listed as not arrested, out of the fits."""
    out = tmp_path / "quick"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    r = subprocess.run([sys.executable, "-m", "granucol.cli", "sweep", str(CONFIGS / "sweep.toml"),
                        "--quick", "--output", str(out)], env=env, capture_output=True, text=True,
                       timeout=1800)
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "results.json").read_text())
    assert doc["finished"] == 8
    for row in doc["rows"]:
        with RunFile(out / "members" / f"{row['name']}.h5") as run:
            rep = report(run)
        assert row["n_particles"] == 400 and rep["arrested"] == row["arrested"]
        assert row["final_height"] == pytest.approx(rep["final_height"], rel=1e-12)
        assert row["final_spread"] == pytest.approx(rep["final_spread"], rel=1e-12)
        if row["arrested"] and row["aspect_ratio_target"] < 0.5:
            assert row["flat_top"]
        if row["aspect_ratio_target"] >= 1.5:
            assert row["arrested"] and not row["flat_top"]
    lost = [r["name"] for r in doc["rows"] if not r["arrested"]]
    assert len(lost) <= 1
    for mu in ("0.3", "0.57"):
        assert 0.2 < doc["fits"][mu]["height_fit"]["a_crit"] < 1.0
        assert set(doc["fits"][mu]["not_arrested"]) <= set(lost)
    for f in ("fig3_height.png", "fig3_height.pdf", "fig4_spread.png", "fig4_spread.pdf"):
        assert (out / f).stat().st_size > 1000


def test_reanalyze_measures_the_run_files_again(swept):
    """--results-only --reanalyze rewrites each finished member's report from its run file: a
    report written by an older version (no surface measures) gets them, and the fits use them."""
    d, p, _ = swept
    rep_path = d / "out" / "members" / "max_time60_a2.json"
    old = json.loads(rep_path.read_text())
    for k in ("final_height_surface", "initial_height_surface", "aspect_ratio_surface"):
        old.pop(k)
    rep_path.write_text(json.dumps(old))
    assert main(["sweep", str(p), "--results-only", "--no-figures"]) == 0
    assert json.loads((d / "out" / "results.json").read_text())["measures"] == "classic"
    assert main(["sweep", str(p), "--results-only", "--reanalyze", "--no-figures"]) == 0
    new = json.loads(rep_path.read_text())
    assert new["final_height_surface"] > 0 and new["final_height"] == old["final_height"]
    assert json.loads((d / "out" / "results.json").read_text())["measures"] == "surface"
