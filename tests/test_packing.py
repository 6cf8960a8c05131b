"""column.packing = "file": a collapse from a prepared run file or a LAMMPS dump, what the run
file records, bad packing files (one line, exit 2, nothing written), and a sweep whose members
share one packing (runs, resumes after a kill, reports)."""
import contextlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from granucol.cli import main
from granucol.io.lammps_dump import read_dump_columns
from granucol.io.runfile import RunFile
from granucol.pipeline.packing import file_sha256

sys.path.insert(0, str(Path(__file__).parent))
from conftest import TINY_TOML  # noqa: E402
from runhelp import contents  # noqa: E402

PACKING_ATTRS = ("packing", "packing_file", "packing_kind", "packing_sha256", "packing_keys_differ")


def _from(packing: str, output: str, edits=()) -> str:
    text = TINY_TOML.replace("stripes = 3\n", f'stripes = 3\npacking = "file"\npacking_file = "{packing}"\n')
    text = text.replace('output = "tiny.h5"', f'output = "{output}"')
    for old, new in edits:
        assert old in text
        text = text.replace(old, new)
    return text


def _cli(args):
    """main(args) with stderr captured: (status, stderr)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = main(args)
    return status, err.getvalue()


@pytest.fixture(scope="module")
def packed(tmp_path_factory, tiny_run):
    """tiny_run's prepared column collapsed again from column.packing_file, at the config it
    was prepared with (same.h5) and at another friction (mu03.h5)."""
    d = tmp_path_factory.mktemp("packed")
    shutil.copy(tiny_run / "tiny_prepared.h5", d / "col_prepared.h5")
    (d / "same.toml").write_text(_from("col_prepared.h5", "same.h5"))
    (d / "mu03.toml").write_text(_from("col_prepared.h5", "mu03.h5", [("friction = 0.5", "friction = 0.3")]))
    for name in ("same", "mu03"):
        status, err = _cli(["collapse", str(d / f"{name}.toml"), "--quiet"])
        assert status == 0, err
    return d


def test_same_config_from_the_packing_is_the_same_run(packed, tiny_run):
    a, b = contents(tiny_run / "tiny.h5"), contents(packed / "same.h5")
    recorded = {k for k in b if k.startswith("@parameters/packing")}
    assert recorded == {f"@parameters/{k}" for k in PACKING_ATTRS}
    for k in recorded:
        b.pop(k)
    for k in ("parameters/config", "@config_sha256"):   # the configs differ by the packing keys
        a.pop(k), b.pop(k)
    assert sorted(a) == sorted(b)
    differ = [k for k in a if not np.array_equal(a[k], b[k], equal_nan=np.asarray(a[k]).dtype.kind == "f")]
    assert not differ


def test_run_file_records_the_packing_and_the_keys_that_differ(packed):
    with RunFile(packed / "mu03.h5") as run:
        prm, log = run.parameters, "\n".join(run.log())
        assert prm["friction"] == 0.3
    assert prm["packing"] == "file" and prm["packing_kind"] == "prepared run file"
    assert Path(prm["packing_file"]) == packed / "col_prepared.h5"
    assert prm["packing_sha256"] == file_sha256(packed / "col_prepared.h5")
    assert prm["packing_keys_differ"] == "material.friction"
    assert "material.friction = 0.3 (prepared with 0.5)" in log
    with RunFile(packed / "same.h5") as run:
        assert run.parameters["packing_keys_differ"] == ""
    status, err = _cli(["info", str(packed / "mu03.h5")])
    assert status == 0


def test_info_and_analyze_name_the_packing(packed, capsys):
    assert main(["info", str(packed / "mu03.h5")]) == 0
    out = capsys.readouterr().out
    assert "col_prepared.h5" in out and "differs in: material.friction" in out
    assert main(["analyze", str(packed / "mu03.h5"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["packing"] == "file" and rep["packing_file"].endswith("col_prepared.h5")


def test_collapse_from_an_exported_dump(packed, tmp_path):
    dump = tmp_path / "col.dump"
    assert main(["export", str(packed / "col_prepared.h5"), "--lammps-dump", str(dump)]) == 0
    cfg = tmp_path / "d.toml"
    cfg.write_text(_from("col.dump", "d.h5", [("friction = 0.5", "friction = 0.3"),
                                                ("max_time = 60.0\noutput_interval", "max_time = 3.0\noutput_interval")]))
    status, err = _cli(["collapse", str(cfg), "--quiet"])
    assert status == 0, err
    last = read_dump_columns(dump, last=True)
    with RunFile(packed / "col_prepared.h5") as pf:
        settled, r0 = pf.state(), pf.parameters["half_width"]
    with RunFile(tmp_path / "d.h5") as run:
        prm = run.parameters
        first = run.frame(0)
        source = run.f["particles/all/source_id"][()]
    assert prm["packing_kind"] == "LAMMPS dump" and prm["n_particles"] == 120
    assert "unknown" in prm["packing_keys_differ"]
    # the disks numbered in cell order, each keeping its dump id (export: index + 1)
    assert np.array_equal(np.sort(source), np.arange(1, 121))
    cell = 2.0 * first["radius"].max() + prm["neighbor_skin"]
    rows = np.floor((first["pos"][:, 1] - first["pos"][:, 1].min()) / cell)
    assert np.all(np.diff(rows) >= 0) and not np.array_equal(source, np.arange(1, 121))
    # the settled column (the dump's last frame), to the dump's 10 digits, centred
    was = source - 1
    assert np.allclose(first["radius"], settled.radius[was], rtol=1e-9)
    assert np.allclose(first["pos"], settled.pos[was], atol=1e-3)
    assert prm["half_width"] == pytest.approx(r0, abs=2e-2)
    assert np.array_equal(first["stripe"], last["stripe"].astype(int)[was])


def _dump(path, rows, cols="id radius x y"):
    path.write_text(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{len(rows)}\n"
                    f"ITEM: BOX BOUNDS ff ff pp\n-5 5\n0 5\n-0.5 0.5\nITEM: ATOMS {cols}\n"
                    + "".join(" ".join(map(str, r)) + "\n" for r in rows))
    return path


GOOD_ROWS = [(1, 0.5, -0.5, 0.5), (2, 0.5, 0.5, 0.5), (3, 0.5, 0.0, 1.366)]


@pytest.mark.parametrize("make, expected", [
    (lambda d: None, "not found"),
    (lambda d: (d / "p.dump").write_text("just text\n"), "not a LAMMPS text dump"),
    (lambda d: _dump(d / "p.dump", [r[:3] for r in GOOD_ROWS], "id radius x"), "y missing"),
    (lambda d: _dump(d / "p.dump", GOOD_ROWS[:2] + [(3, 0.5, 0.0, 0.6)]), "overlap by"),
    (lambda d: _dump(d / "p.dump", GOOD_ROWS[:2] + [(3, 0.5, 3.0, 0.1)]), "below the floor"),
    (lambda d: _dump(d / "p.dump", [(1, 0.3, -0.5, 0.5), (2, 0.5, 0.5, 0.5)]), "set material.size_spread"),
    (lambda d: h5py.File(d / "p.dump", "w").close(), "not a granucol run file"),
])
def test_bad_packing_files_one_line_nothing_written(tmp_path, make, expected):
    make(tmp_path)
    cfg = tmp_path / "c.toml"
    cfg.write_text(_from("p.dump", "c.h5"))
    before = sorted(os.listdir(tmp_path))
    status, err = _cli(["collapse", str(cfg)])
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("granucol: error: ") and expected in err, err
    assert "p.dump" in err
    assert sorted(os.listdir(tmp_path)) == before


def test_a_collapse_file_is_not_a_packing(tiny_run, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(_from(str(tiny_run / "tiny.h5"), "c.h5"))
    status, err = _cli(["collapse", str(cfg)])
    assert status == 2 and err.count("\n") == 1 and "'collapse' run file" in err
    assert sorted(os.listdir(tmp_path)) == ["c.toml"]


def test_packing_config_errors(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(TINY_TOML.replace("stripes = 3\n", 'stripes = 3\npacking = "file"\n'))
    status, err = _cli(["collapse", str(cfg)])
    assert status == 2 and err.count("\n") == 1 and "give column.packing_file" in err
    cfg.write_text(TINY_TOML.replace("stripes = 3\n", 'stripes = 3\npacking_file = "x.h5"\n'))
    status, err = _cli(["collapse", str(cfg)])
    assert status == 2 and err.count("\n") == 1 and 'set column.packing = "file"' in err
    cfg.write_text(_from("x.h5", "c.h5"))
    status, err = _cli(["prepare", str(cfg)])
    assert status == 2 and err.count("\n") == 1 and "nothing to prepare" in err
    assert sorted(os.listdir(tmp_path)) == ["c.toml"]


# -- a sweep that shares one packing ------------------------------------------------------------
def _shared_sweep(d: Path, tiny_run) -> Path:
    shutil.copy(tiny_run / "tiny_prepared.h5", d / "base_prepared.h5")
    (d / "base.toml").write_text(TINY_TOML.replace('output = "tiny.h5"', 'output = "base.h5"')
                                 .replace("arrest_window = 1.0\n", "arrest_window = 1.0\ncheckpoint_interval = 1.0\n"))
    p = d / "sw.toml"
    p.write_text('[sweep]\nname = "shared"\nbase = "base.toml"\noutput = "out"\npacking = "base_prepared.h5"\n'
                 '[axes]\n"material.friction" = [0.3, 0.5]\n')
    return p


# what differs between a sweep member and the collapse of the same packing at the same physics
# (packed): the config text (names, the checkpoint interval) and the packing file's path
NOT_PHYSICS = ("parameters/config", "@config_sha256", "@parameters/packing_file")


def test_sweep_sharing_one_packing_runs_resumes_and_reports(tmp_path, tiny_run, packed):
    """The sweep is killed while its first member runs (it has written a checkpoint), then the
    same command finishes it: each member, resumed or not, is bit for bit the collapse of the
    same packing at the same physics (packed: mu03.h5, same.h5), nothing is prepared again,
    and the table and run files name the shared packing."""
    p = _shared_sweep(tmp_path, tiny_run)
    out = tmp_path / "out" / "members"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "granucol.cli", "sweep", str(p), "--workers", "1", "--no-figures"]
    proc = subprocess.Popen(cmd, env=env, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while not list(out.glob("*.checkpoint")) and time.time() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert len(list(out.glob("*.json"))) < 2
    out_, err = io.StringIO(), io.StringIO()   # the same command again, in process
    with contextlib.redirect_stdout(out_), contextlib.redirect_stderr(err):
        assert main(cmd[3:]) == 0, err.getvalue()
    doc = json.loads((tmp_path / "out" / "results.json").read_text())
    assert doc["finished"] == 2 and sorted(row["friction"] for row in doc["rows"]) == [0.3, 0.5]
    assert not list(out.glob("*_prepared.h5"))   # nothing prepared again
    sha = file_sha256(tmp_path / "base_prepared.h5")
    for row in doc["rows"]:
        with RunFile(out / f"{row['name']}.h5") as run:
            prm = run.parameters
        assert prm["packing_sha256"] == sha and Path(prm["packing_file"]) == tmp_path / "base_prepared.h5"
        assert prm["packing_keys_differ"] == ("" if row["friction"] == 0.5 else "material.friction")
        a = contents(out / f"{row['name']}.h5")
        b = contents(packed / ("same.h5" if row["friction"] == 0.5 else "mu03.h5"))
        for k in NOT_PHYSICS:
            a.pop(k), b.pop(k)
        assert sorted(a) == sorted(b)
        assert all(np.array_equal(a[k], b[k], equal_nan=np.asarray(a[k]).dtype.kind == "f") for k in a), row["name"]
    assert any(w.startswith("mu") and "loose" in w for w in doc["warnings"])   # members' warnings
    assert "shared" in out_.getvalue() and "μ = 0.3" in out_.getvalue()   # the summary names the setting


def test_sweep_packing_refuses_packing_axes_and_missing_files(tmp_path, tiny_run):
    p = _shared_sweep(tmp_path, tiny_run)
    text = p.read_text()
    p.write_text(text.replace('"material.friction" = [0.3, 0.5]', '"column.aspect_ratio" = [1.0, 2.0]'))
    status, err = _cli(["sweep", str(p)])
    assert status == 2 and err.count("\n") == 1 and "sw.toml, line 7" in err and "changes the packing" in err
    p.write_text(text.replace('"material.friction" = [0.3, 0.5]', '"floor.kind" = ["flat", "glued"]'))
    status, err = _cli(["sweep", str(p)])   # a packing keeps the floor it settled on
    assert status == 2 and err.count("\n") == 1 and '"floor.kind" changes the packing' in err
    p.write_text(text.replace('packing = "base_prepared.h5"', 'packing = "nope.h5"'))
    status, err = _cli(["sweep", str(p)])
    assert status == 2 and err.count("\n") == 1 and "sweep.packing = 'nope.h5'" in err and "prepare it first" in err
    assert not (tmp_path / "out").exists()
