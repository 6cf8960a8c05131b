"""Trust nothing on disk: a damaged run file or member report is never taken as finished
(it is moved aside, never deleted, and the run continues or runs again); write errors at
any point end with one line and exit 1; inputs that cannot work are refused up front naming
the config file and key; a foreign file at the output is never replaced; a resumed run file
equals the uninterrupted one in everything but its log and wall times."""
import json
import os
import shutil
import signal

import h5py
import numpy as np
import pytest

from granucol.cli import main
from granucol.io.compare import compare_runs
from granucol.io.runfile import RunFile, damage, kind_of
from runhelp import limit_file_size, run_cli, survival_toml

CHECKPOINTS = "checkpoint_interval = 4.0\n"


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """An uninterrupted run (prepare + collapse, a checkpoint every 4 t*), and a checkpoint
    of the same collapse from t* = 8 (a run killed during its third checkpoint write)."""
    d = tmp_path_factory.mktemp("finished")
    (d / "tiny.toml").write_text(survival_toml(CHECKPOINTS))
    rc, _, err = run_cli(["collapse", "tiny.toml", "--quiet"], d)
    assert rc == 0, err
    k = tmp_path_factory.mktemp("killed")
    (k / "tiny.toml").write_text(survival_toml(CHECKPOINTS))
    shutil.copy(d / "tiny_prepared.h5", k)
    rc, _, _ = run_cli(["collapse", "tiny.toml", "--quiet"], k,
                       env={"GRANUCOL_TEST_CRASH_CHECKPOINT": "3:rename"})
    assert rc == -signal.SIGKILL
    return d, k / "tiny.h5.checkpoint"


def _workdir(tmp_path, finished, run=True, checkpoint=True):
    """A folder with the config and the prepared column, and the finished run file and the
    mid-run checkpoint when asked (a run killed right after its final rename leaves both)."""
    d, ck = finished
    tmp_path.mkdir(exist_ok=True)
    (tmp_path / "tiny.toml").write_text(survival_toml(CHECKPOINTS))
    shutil.copy(d / "tiny_prepared.h5", tmp_path)
    if run:
        shutil.copy(d / "tiny.h5", tmp_path)
    if checkpoint:
        shutil.copy(ck, tmp_path / "tiny.h5.checkpoint")
    return tmp_path


def _truncate(path, fraction=0.5):
    with open(path, "r+b") as f:
        f.truncate(int(os.path.getsize(path) * fraction))


def _scribble(path, offset_fraction, n_bytes=64, seed=0):
    data = bytearray(path.read_bytes())
    at = int(len(data) * offset_fraction)
    data[at:at + n_bytes] = np.random.default_rng(seed).integers(0, 256, n_bytes, dtype=np.uint8).tobytes()
    path.write_bytes(bytes(data))


def _one_line(err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err, err
    return lines


def _same(a, b):
    result = compare_runs(a, b)
    assert result.identical, result.differences[:5]


# -- 1: resume never trusts a damaged run file --------------------------------------------------
def _scribble_dataset(path, name, chunk=0, n_bytes=16):
    """Overwrite bytes inside one stored chunk of a dataset (a damage its checksum must find)."""
    with h5py.File(path, "r") as f:
        info = f[name].id.get_chunk_info(chunk)
    data = bytearray(path.read_bytes())
    at = info.byte_offset + info.size // 2
    data[at:at + n_bytes] = bytes(255 - b for b in data[at:at + n_bytes])
    path.write_bytes(bytes(data))


DAMAGES = {
    "half": lambda p: _truncate(p, 0.5),
    "empty": lambda p: _truncate(p, 0.0),
    "a-frame": lambda p: _scribble_dataset(p, "particles/all/position/value", chunk=5),
    "the-final-state": lambda p: _scribble_dataset(p, "granucol/state/pos"),
    "the-superblock": lambda p: _scribble(p, 12 / os.path.getsize(p), n_bytes=24),   # after the signature
}


@pytest.mark.parametrize("kind", sorted(DAMAGES))
def test_resume_moves_a_damaged_run_file_aside_and_continues(finished, tmp_path, kind):
    d = _workdir(tmp_path, finished)
    DAMAGES[kind](d / "tiny.h5")
    original = (d / "tiny.h5").read_bytes()
    rc, _, err = run_cli(["collapse", "tiny.toml", "--resume"], d)
    assert rc == 0, err
    assert "does not pass its checks" in err and "tiny.h5.damaged" in err and "continuing from its checkpoint" in err
    assert (d / "tiny.h5.damaged").read_bytes() == original        # kept, never deleted
    assert damage(d / "tiny.h5") is None
    _same(finished[0] / "tiny.h5", d / "tiny.h5")
    assert not (d / "tiny.h5.checkpoint").exists()                  # removed once the file passed


def test_resume_of_a_whole_run_file_removes_only_the_checkpoint(finished, tmp_path):
    d = _workdir(tmp_path, finished)
    before = (d / "tiny.h5").read_bytes()
    assert main(["collapse", str(d / "tiny.toml"), "--resume", "--quiet"]) == 0
    assert (d / "tiny.h5").read_bytes() == before and not (d / "tiny.h5.checkpoint").exists()


def test_a_damaged_run_file_in_the_way_says_how_to_go_on(finished, tmp_path, capsys):
    d = _workdir(tmp_path, finished, checkpoint=False)
    _truncate(d / "tiny.h5")
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 2
    (line,) = _one_line(capsys.readouterr().err)
    assert "a damaged run file is in the way" in line and "--resume" in line and "--overwrite" in line
    assert main(["collapse", str(d / "tiny.toml"), "--resume", "--quiet"]) == 0   # no checkpoint: again
    _same(finished[0] / "tiny.h5", d / "tiny.h5")
    assert (d / "tiny.h5.damaged").exists()


def test_a_damaged_prepared_file_is_prepared_again_on_resume(finished, tmp_path, capsys):
    d = _workdir(tmp_path, finished, run=False, checkpoint=False)
    _truncate(d / "tiny_prepared.h5")
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 2
    (line,) = _one_line(capsys.readouterr().err)
    assert "tiny_prepared.h5" in line and "--resume" in line
    assert main(["collapse", str(d / "tiny.toml"), "--resume", "--quiet"]) == 0
    _same(finished[0] / "tiny_prepared.h5", d / "tiny_prepared.h5")
    _same(finished[0] / "tiny.h5", d / "tiny.h5")
    assert (d / "tiny_prepared.h5.damaged").exists()


# -- 11: a resumed run file is the uninterrupted one ----------------------------------------------
@pytest.mark.parametrize("k", [2, 3, 5])
def test_a_resumed_run_file_equals_the_uninterrupted_one(finished, tmp_path, k):
    """Every dataset byte for byte and every attribute, the rebuild count included; only the
    log and the wall times differ."""
    d = _workdir(tmp_path, finished, run=False, checkpoint=False)
    rc, _, _ = run_cli(["collapse", "tiny.toml", "--quiet"], d, env={"GRANUCOL_TEST_CRASH_CHECKPOINT": f"{k}:rename"})
    assert rc == -signal.SIGKILL
    rc, _, err = run_cli(["collapse", "tiny.toml", "--resume", "--quiet"], d)
    assert rc == 0, err
    _same(finished[0] / "tiny.h5", d / "tiny.h5")
    with RunFile(d / "tiny.h5") as a, RunFile(finished[0] / "tiny.h5") as b:
        assert a.attrs["rebuilds"] == b.attrs["rebuilds"]
        assert any("resuming from" in line for line in a.log())


def test_compare_tells_where_two_runs_first_differ(finished, tmp_path, capsys):
    d = _workdir(tmp_path, finished, checkpoint=False)
    assert main(["compare", str(finished[0] / "tiny.h5"), str(d / "tiny.h5")]) == 0
    assert capsys.readouterr().out.startswith("identical:")
    with h5py.File(d / "tiny.h5", "r+") as f:
        f["particles/all/position/value"][7, 3, 0] += 1e-9
    assert main(["compare", str(finished[0] / "tiny.h5"), str(d / "tiny.h5")]) == 1
    out = capsys.readouterr().out
    assert "particles/all/position/value: first differs at frame 7" in out
    assert main(["compare", str(finished[0] / "tiny.h5"), str(d / "tiny.toml")]) == 2
    digests = []
    for path in (finished[0] / "tiny.h5", d / "tiny.h5"):   # info's digest: the final state
        assert main(["info", str(path)]) == 0
        digests.append(capsys.readouterr().out.split("final state sha256 ")[1][:16])
    assert digests[0] == digests[1]                          # only a frame was changed
    with h5py.File(d / "tiny.h5", "r+") as f:
        f["granucol/state/vel"][0, 0] += 1e-12
    assert main(["info", str(d / "tiny.h5")]) == 0
    assert capsys.readouterr().out.split("final state sha256 ")[1][:16] != digests[0]


# -- 2, 3: the sweep's "finished" ------------------------------------------------------------
SWEEP_BASE_EXTRA = "[sweep]\nname = \"t\"\nbase = \"base.toml\"\noutput = \"out\"\n[axes]\n\"run.seed\" = [12, 13]\n"


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    (d / "base.toml").write_text(survival_toml("").replace("n_particles = 120", "n_particles = 60"))
    (d / "sw.toml").write_text(SWEEP_BASE_EXTRA)
    rc, _, err = run_cli(["sweep", "sw.toml", "--no-figures", "--workers", "2"], d, timeout=600)
    assert rc == 0, err
    return d


def _sweep_copy(swept, tmp_path):
    d = tmp_path / "s"
    shutil.copytree(swept, d)
    members = sorted((d / "out" / "members").glob("*.h5"))
    return d, [m for m in members if not m.name.endswith("_prepared.h5")]


def test_a_sweep_runs_a_truncated_member_again(swept, tmp_path):
    d, (first, second) = _sweep_copy(swept, tmp_path)
    want = json.loads(first.with_suffix(".json").read_text())
    _truncate(first)
    rc, out, _ = run_cli(["sweep", "sw.toml", "--list"], d)
    assert rc == 0 and f"{first.stem}\tdamaged, runs again" in out and f"{second.stem}\tfinished" in out
    rc, out, err = run_cli(["sweep", "sw.toml", "--no-figures"], d, timeout=600)
    assert rc == 0, err
    assert "finished already" in err and f"{first.stem}: {first.name} does not pass its checks" in err
    assert "2/2 members finished" in out
    assert damage(first) is None and (first.parent / (first.name + ".damaged")).exists()
    got = json.loads(first.with_suffix(".json").read_text())
    assert got["final_height"] == want["final_height"] and got["final_spread"] == want["final_spread"]


def test_a_truncated_member_report_is_written_again(swept, tmp_path):
    d, (first, _) = _sweep_copy(swept, tmp_path)
    report = first.with_suffix(".json")
    want = json.loads(report.read_text())
    _truncate(report)
    for args in (["--results-only", "--no-figures"], ["--list"]):
        rc, out, err = run_cli(["sweep", "sw.toml", *args], d)
        assert rc == 0 and "Traceback" not in err, err
    rc, out, err = run_cli(["sweep", "sw.toml", "--no-figures"], d, timeout=600)
    assert rc == 0 and "Traceback" not in err, err
    assert f"moved it to {report.name}.damaged" in err
    got = json.loads(report.read_text())
    assert got["final_height"] == want["final_height"]
    assert (report.parent / (report.name + ".damaged")).exists()


# -- 4: write errors at every point ------------------------------------------------------------
def test_write_errors_anywhere_end_with_one_line_and_the_checkpoint_kept(finished, tmp_path):
    """Limits that stop the run in a frame append, a checkpoint write and the final write."""
    size = os.path.getsize(finished[0] / "tiny.h5")
    outcomes = set()
    for i, fraction in enumerate((0.3, 0.9, 0.97, 0.995)):
        d = _workdir(tmp_path / str(i), finished, run=False, checkpoint=False)
        rc, _, err = run_cli(["collapse", "tiny.toml", "--quiet"], d, preexec_fn=limit_file_size(int(size * fraction)))
        if rc == 0:
            continue
        assert rc == 1, err
        (line,) = _one_line(err)
        assert line.startswith("granucol: error: ") and "File too large" in line
        outcomes.add("checkpoint" if "cannot write the checkpoint" in line else "run")
        assert not (d / "tiny.h5").exists()
        rc, _, err = run_cli(["collapse", "tiny.toml", "--resume", "--quiet"], d)
        assert rc == 0, err
        _same(finished[0] / "tiny.h5", d / "tiny.h5")
    assert outcomes == {"checkpoint", "run"}


def test_the_final_file_reaches_the_disk_before_its_rename(finished, tmp_path, monkeypatch):
    calls = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (calls.append(("fsync", os.readlink(f"/proc/self/fd/{fd}"))), real_fsync(fd))[1])
    monkeypatch.setattr(os, "replace", lambda a, b: (calls.append(("replace", str(a))), real_replace(a, b))[1])
    d = _workdir(tmp_path, finished, run=False, checkpoint=False)
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 0
    final = next(i for i, c in enumerate(calls) if c == ("replace", str(d / "tiny.h5.partial")))
    assert ("fsync", str(d / "tiny.h5.partial")) in calls[:final]
    assert ("fsync", str(d)) in calls[final:]


# -- 5, 6, 7, 8, 9, 10: refusals up front ------------------------------------------------------
def _config(tmp_path, extra_toml="", run_keys="", replace=()):
    text = survival_toml(run_keys)
    for a, b in replace:
        assert a in text
        text = text.replace(a, b)
    path = tmp_path / "bad.toml"
    path.write_text(text + extra_toml)
    return path


@pytest.mark.parametrize("replace,key", [
    (("seed = 12", "seed = 99999999999999999999"), "run.seed"),
    (("[column]", "[column]\npacking_fraction = 1e-12"), "column.packing_fraction"),
    (("[prepare]", "[prepare]\nplacement_pitch = 1e9"), "prepare.placement_pitch"),
    (("[prepare]", "[prepare]\noutput_interval = 1e-9"), "prepare.output_interval"),
    (("output_interval = 1.0", "output_interval = 1e-9"), "run.output_interval"),
])
def test_values_that_cannot_work_are_refused_naming_file_and_key(tmp_path, capsys, replace, key):
    cfg = _config(tmp_path, replace=[replace])
    for command in ("prepare", "collapse"):
        assert main([command, str(cfg), "--quiet"]) == 2
        (line,) = _one_line(capsys.readouterr().err)
        assert line.startswith(f"granucol: error: {cfg}: {key} = ") and ("must" in line or "use" in line)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_a_sparse_placement_is_refused_with_the_pitch_that_works(tmp_path, capsys):
    cfg = _config(tmp_path, replace=[("[prepare]", "[prepare]\nplacement_pitch = 40.0")])
    assert main(["prepare", str(cfg), "--quiet"]) == 2
    line = capsys.readouterr().err
    pitch = float(line.split("use prepare.placement_pitch <= ")[1].split()[0])
    assert 1.15 < pitch < 40
    ok = _config(tmp_path, replace=[("[prepare]", f"[prepare]\nplacement_pitch = {pitch}")])
    from granucol.core.config import load_config
    load_config(ok)   # the pitch it names passes


def test_neighbour_lists_beyond_the_memory_are_refused_before_they_allocate(tmp_path, capsys):
    cfg = _config(tmp_path, replace=[("n_particles = 120", "n_particles = 30000")], run_keys="neighbor_skin = 1e4\n")
    assert main(["collapse", str(cfg), "--quiet"]) == 2
    (line,) = _one_line(capsys.readouterr().err)
    assert f"{cfg}: run.neighbor_skin = 10000.0: 30000 disks would need about" in line and "GB" in line
    assert not list(tmp_path.glob("*.h5*"))


@pytest.mark.parametrize("output,why", [
    ("/sys/o.h5", "cannot write /sys/o.h5"),
    ("afile/o.h5", "is a file, not a folder"),
])
def test_an_unwritable_output_names_the_config_and_key(tmp_path, capsys, output, why):
    (tmp_path / "afile").write_text("x")
    cfg = _config(tmp_path, replace=[('output = "tiny.h5"', f'output = "{output}"')])
    assert main(["collapse", str(cfg), "--quiet"]) == 2
    (line,) = _one_line(capsys.readouterr().err)
    assert line.startswith(f"granucol: error: {cfg}: run.output = '{output}': cannot write") and why in line


def test_a_foreign_file_at_the_output_is_never_replaced(tmp_path, capsys):
    cfg = _config(tmp_path)
    with h5py.File(tmp_path / "tiny.h5", "w") as f:
        f["mine"] = np.arange(3)
    before = (tmp_path / "tiny.h5").read_bytes()
    assert kind_of(tmp_path / "tiny.h5") == "foreign"
    for extra in ([], ["--overwrite"], ["--resume"]):
        assert main(["collapse", str(cfg), "--quiet", *extra]) == 2
        (line,) = _one_line(capsys.readouterr().err)
        assert "a file granucol did not write is in the way" in line and "run.output" in line
    assert (tmp_path / "tiny.h5").read_bytes() == before


def test_info_reads_what_analyze_reads(finished, tmp_path, capsys):
    path = tmp_path / "old.h5"
    shutil.copy(finished[0] / "tiny.h5", path)
    with h5py.File(path, "r+") as f:   # as files written before these attributes existed
        for k in ("end_time", "steps"):
            del f["granucol"].attrs[k]
    assert main(["analyze", str(path), "--json"]) == 0
    end = json.loads(capsys.readouterr().out)["end_time"]
    assert main(["info", str(path)]) == 0
    assert f"end t* = {end:.1f}" in capsys.readouterr().out


# -- random damage over run files, checkpoints and member reports -------------------------------
def test_random_damage_is_never_taken_as_done(finished, swept, tmp_path):
    """Damage at random places: a run file or checkpoint either reads back equal to the
    original or is refused with one line; a resume never loses the checkpoint to a damaged
    file, and a sweep never counts a damaged member as finished."""
    rng = np.random.default_rng(2026)
    d0, ck = finished
    for i in range(4):
        d = _workdir(tmp_path / f"r{i}", finished)
        target = d / ("tiny.h5" if i % 2 == 0 else "tiny.h5.checkpoint")
        if rng.random() < 0.5:
            _truncate(target, float(rng.uniform(0.05, 0.98)))
        else:
            _scribble(target, float(rng.uniform(0.0, 0.99)), int(rng.integers(1, 200)), seed=i)
        rc, _, err = run_cli(["collapse", "tiny.toml", "--resume", "--quiet"], d)
        if rc == 0:
            _same(d0 / "tiny.h5", d / "tiny.h5")
        else:
            assert rc == 2 and len(_one_line(err)) == 1, err
            assert (d / "tiny.h5.checkpoint").exists() or (d / "tiny.h5").exists()
        if (d / "tiny.h5").exists():
            assert damage(d / "tiny.h5") is None
    s, members = _sweep_copy(swept, tmp_path)
    for i, m in enumerate(members):
        target = m if i == 0 else m.with_suffix(".json")
        _scribble(target, float(rng.uniform(0.2, 0.9)), 300, seed=10 + i)
    rc, out, err = run_cli(["sweep", "sw.toml", "--no-figures"], s, timeout=600)
    assert rc == 0 and "Traceback" not in err, err
    assert "2/2 members finished" in out
    for m in members:
        assert damage(m) is None
        json.loads(m.with_suffix(".json").read_text())


def test_a_run_file_or_sweep_file_given_as_config_is_named(finished, tmp_path, capsys):
    (tmp_path / "sw.toml").write_text(SWEEP_BASE_EXTRA)
    for path, want in ((finished[0] / "tiny.h5", "an HDF5 file (a run file?), not a config"),
                       (tmp_path / "sw.toml", "a sweep file, not a config; run it with 'granucol sweep")):
        assert main(["collapse", str(path), "--quiet"]) == 2
        (line,) = _one_line(capsys.readouterr().err)
        assert line.startswith(f"granucol: error: {path}: {want}")
