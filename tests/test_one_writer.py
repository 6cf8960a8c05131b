"""One writer per output (granucol/io/lock.py): a second prepare/collapse/--resume/sweep on an
output that a live process is writing is refused at once with one line naming that process,
a stale lock left by SIGKILL is taken over with a line saying so, a sweep member run twice
waits for its first run, and a finished file is checked before success is reported. Every
finished file must open whole (RunFile reads all of it and checks every checksum)."""
import json
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time

import pytest

from granucol.io import lock
from granucol.study import sweep
from granucol.errors import SimulationError
from granucol.io.runfile import RunFile, RunWriter
from runhelp import cli, run_here, survival_toml
from test_sweep import write_sweep

# the survival config (120 disks, a checkpoint every 2 t*), its collapse stopped at 12 t* (before
# arrest: one writer does not need a deposit); a first run is paused with SIGSTOP while the
# second tries, so that it is certainly still running
TOML = survival_toml().replace("max_time = 60.0\noutput_interval", "max_time = 12.0\noutput_interval")
assert TOML != survival_toml()


def _wait_for_lock(path, proc, timeout=240):
    """Wait until ``proc`` holds the lock file ``path`` (its pid written in it)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        assert proc.poll() is None, proc.communicate()
        try:
            if json.loads(path.read_text() or "{}").get("pid") == proc.pid:
                return
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    raise AssertionError(f"{path} never held by pid {proc.pid}")


def _one_error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    return lines[0]


def _assert_whole(path):
    with RunFile(path) as run:
        assert run.attrs["complete"]


@pytest.fixture(scope="module")
def prepared_once(tmp_path_factory):
    """tiny.toml and its prepared column, prepared once in process."""
    from granucol.cli import main
    d = tmp_path_factory.mktemp("prepared")
    (d / "tiny.toml").write_text(TOML)
    assert main(["prepare", str(d / "tiny.toml"), "--quiet"]) == 0
    assert sorted(x.name for x in d.iterdir()) == ["tiny.toml", "tiny_prepared.h5"]
    return d


@pytest.fixture
def prepared(prepared_once, tmp_path):
    """A folder with tiny.toml and its prepared column (a copy per test)."""
    d = tmp_path / "prepared"
    shutil.copytree(prepared_once, d)
    return d


@pytest.mark.parametrize("second", [["collapse", "tiny.toml"], ["collapse", "tiny.toml", "--overwrite"],
                                    ["collapse", "tiny.toml", "--resume"]])
def test_second_run_on_one_output_is_refused_and_first_stays_whole(prepared, second):
    """The issue's scenario: the same collapse twice in one folder (and the second with
    --overwrite or --resume): the second is refused with one line naming the first's pid; the
    first finishes and its file is whole."""
    first = cli(["collapse", "tiny.toml", "--quiet"], prepared)
    _wait_for_lock(prepared / "tiny.h5.lock", first)
    first.send_signal(signal.SIGSTOP)   # certainly still running while the second tries
    try:
        rc, _, err = run_here([second[0], prepared / second[1], *second[2:], "--quiet"])   # pytest's process
    finally:
        first.send_signal(signal.SIGCONT)
    line = _one_error_line(err)
    assert rc == lock.BUSY_EXIT_STATUS
    assert f"pid {first.pid} on " in line and "another granucol process is writing it" in line
    assert "nothing was done" in line and "tiny.h5" in line
    out, err1 = first.communicate(timeout=300)
    assert first.returncode == 0, err1
    _assert_whole(prepared / "tiny.h5")
    assert not (prepared / "tiny.h5.lock").exists()
    assert not list(prepared.glob("*.partial")) and not list(prepared.glob("*.checkpoint*"))


def test_two_resumes_one_refused(prepared):
    first = cli(["collapse", "tiny.toml", "--resume", "--quiet"], prepared)
    _wait_for_lock(prepared / "tiny.h5.lock", first)
    first.send_signal(signal.SIGSTOP)
    try:
        rc, _, err = run_here(["collapse", prepared / "tiny.toml", "--resume"])
    finally:
        first.send_signal(signal.SIGCONT)
    assert rc == lock.BUSY_EXIT_STATUS and f"pid {first.pid}" in _one_error_line(err)
    assert first.wait(timeout=300) == 0
    _assert_whole(prepared / "tiny.h5")


def test_prepare_twice_refused(tmp_path):
    (tmp_path / "tiny.toml").write_text(TOML)
    first = cli(["prepare", "tiny.toml", "--quiet"], tmp_path)
    _wait_for_lock(tmp_path / "tiny_prepared.h5.lock", first)
    first.send_signal(signal.SIGSTOP)
    try:   # a collapse that would prepare the same column is refused too
        rc, _, err = run_here(["collapse", tmp_path / "tiny.toml", "--quiet"])
    finally:
        first.send_signal(signal.SIGCONT)
    assert rc == lock.BUSY_EXIT_STATUS and "tiny_prepared.h5" in _one_error_line(err)
    assert first.wait(timeout=300) == 0
    _assert_whole(tmp_path / "tiny_prepared.h5")
    assert not (tmp_path / "tiny.h5").exists()


def test_stale_lock_after_sigkill_is_taken_over(prepared):
    """SIGKILL leaves the lock file behind; the next run says it takes it over and finishes."""
    first = cli(["collapse", "tiny.toml", "--quiet"], prepared)
    _wait_for_lock(prepared / "tiny.h5.lock", first)
    first.send_signal(signal.SIGKILL)
    first.wait()
    assert (prepared / "tiny.h5.lock").exists()
    rc, _, err = run_here(["collapse", prepared / "tiny.toml", "--resume", "--quiet"])
    assert rc == 0, err
    line = _one_error_line(err)
    assert "took over a stale lock" in line and f"pid {first.pid} " in line
    _assert_whole(prepared / "tiny.h5")
    assert not (prepared / "tiny.h5.lock").exists()
    with RunFile(prepared / "tiny.h5") as run:   # the take-over is in the run's log
        assert any("took over a stale lock" in ln for ln in run.log())


def test_lock_is_reentrant_and_released(tmp_path):
    out = tmp_path / "x.h5"
    with lock.OutputLock.for_output(out) as a:
        with lock.OutputLock.for_output(out) as b:   # the same process again: the same lock
            assert a is b
        assert lock.lock_path(out).exists()
        other = subprocess.run([sys.executable, "-c", (
            "import sys; from granucol.io import lock\n"
            "try:\n    lock.OutputLock.for_output(sys.argv[1]).__enter__()\n"
            "except lock.OutputBusy as e:\n    print(e); sys.exit(75)\n"), str(out)],
            capture_output=True, text=True, timeout=60)
        assert other.returncode == 75 and f"pid {os.getpid()} " in other.stdout
    assert not lock.lock_path(out).exists()


def test_damaged_finished_file_fails_the_run(tmp_path, monkeypatch):
    """A finished file that does not pass its checks after the rename (here: bytes of a
    dataset overwritten, as another writer would) fails the stage with exit 1 and the
    reason; the final name is left free, the file kept as '.damaged', the checkpoint kept."""
    from granucol.cli import main
    from granucol.core.config import load_config
    from granucol.pipeline.stages import prepare
    (tmp_path / "tiny.toml").write_text(TOML)
    finish = RunWriter.finish

    def finish_then_damage(self, state, results):
        finish(self, state, results)
        import h5py
        with h5py.File(self.path, "r") as f:
            offset = f["particles/all/radius"].id.get_chunk_info(0).byte_offset
        with open(self.path, "r+b") as fh:
            fh.seek(offset)
            fh.write(b"\xff" * 16)
    monkeypatch.setattr(RunWriter, "finish", finish_then_damage)
    with pytest.raises(SimulationError, match="does not pass its checks.*damaged file.*checkpoint .* is kept"):
        prepare(load_config(tmp_path / "tiny.toml"), quiet=True)
    assert not (tmp_path / "tiny_prepared.h5").exists()
    assert (tmp_path / "tiny_prepared.h5.damaged").exists()
    assert not (tmp_path / "tiny_prepared.h5.lock").exists()
    monkeypatch.setattr(RunWriter, "finish", finish)   # --resume writes it again from the checkpoint
    assert main(["prepare", str(tmp_path / "tiny.toml"), "--resume", "--quiet"]) == 0
    _assert_whole(tmp_path / "tiny_prepared.h5")


def _small_sweep(d, frictions="0.3, 0.57"):
    return write_sweep(d, f'"material.friction" = [{frictions}]\n"column.aspect_ratio" = [1.0]\n')


def test_two_sweeps_on_one_file_second_refused(tmp_path):
    p = _small_sweep(tmp_path, "0.3")   # one member: the lock is the sweep's
    first = cli(["sweep", str(p), "--workers", "1", "--no-figures"], tmp_path)
    _wait_for_lock(tmp_path / "out" / "sweep.lock", first)
    first.send_signal(signal.SIGSTOP)
    try:
        rc, _, err = run_here(["sweep", p, "--workers", "1", "--no-figures"])
    finally:
        first.send_signal(signal.SIGCONT)
    line = _one_error_line(err)
    assert rc == lock.BUSY_EXIT_STATUS and f"pid {first.pid} " in line and "sw.toml" in line
    out, err1 = first.communicate(timeout=600)
    assert first.returncode == 0, err1
    with open(tmp_path / "out" / "results.csv") as fh:
        names = [ln.split(",")[0] for ln in fh.read().splitlines()[1:]]
    assert names == ["mu0.3_a1"]
    for name in names:
        _assert_whole(tmp_path / "out" / "members" / f"{name}.h5")


def test_member_run_twice_waits_for_the_first(tmp_path):
    """A member process started while another holds its output waits, then finds the run
    and writes its report (a Dask task run again while its first run goes on)."""
    sw = sweep.load_sweep(_small_sweep(tmp_path))
    sweep.write_members(sw)
    m = sw.members[0]
    with lock.OutputLock.for_output(m.run):
        second = subprocess.Popen([sys.executable, "-m", "granucol.study.sweep", str(m.toml)],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                  env=dict(os.environ, NUMBA_NUM_THREADS="1"))
        lines = queue.Queue()
        reader = threading.Thread(target=lambda: [lines.put(ln) for ln in second.stderr], daemon=True)
        reader.start()
        said = []
        while not any("waiting for it to finish" in ln for ln in said):   # it found the lock held
            try:
                said.append(lines.get(timeout=240))
            except queue.Empty:
                raise AssertionError(f"no line saying it waits: {said}") from None
        time.sleep(0.5)
        assert second.poll() is None   # waiting, not refused
        assert not m.run.exists()
    second.wait(timeout=300)
    reader.join(timeout=60)
    err = "".join(said + list(lines.queue))
    assert second.returncode == 0, err
    assert "waiting for it to finish" in err and f"pid {os.getpid()} " in err
    assert m.finished()
    _assert_whole(m.run)


def test_dask_member_submitted_twice(tmp_path):
    """The same member submitted twice at once to a LocalCluster (as a scheduler that lost
    contact with a worker does): both attempts end 'done', the file is whole, and the table
    lists every member once."""
    distributed = pytest.importorskip("distributed")
    sw = sweep.load_sweep(_small_sweep(tmp_path, "0.3"))   # one member, submitted twice at once
    sweep.write_members(sw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster.scheduler_address) as client:
        ex = client.get_executor(pure=False)
        futures = [ex.submit(sweep.run_member, str(m.toml), 1) for m in sw.members for _ in range(2)]
        results = [f.result(timeout=600) for f in futures]
    assert [r["status"] for r in results] == ["done"] * 2, results
    for m in sw.members:
        _assert_whole(m.run)
        assert not lock.lock_path(m.run).exists()
    doc = sweep.write_results(sw, figures=False)
    assert sorted(r["name"] for r in doc["rows"]) == sorted(m.name for m in sw.members)
    assert doc["finished"] == len(sw.members) == 1


def test_without_flock_the_lock_file_is_exclusive(tmp_path, monkeypatch):
    """On a file system that refuses flock: a leftover lock of a dead pid on this host is
    taken over; a live pid's, or another host's, refuses with what to do."""
    import errno
    import socket

    def no_flock(fd, op):
        raise OSError(errno.ENOLCK, "No locks available")
    monkeypatch.setattr(lock.fcntl, "flock", no_flock)
    out = tmp_path / "x.h5"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    said = []
    for who, refused in [({"pid": dead.pid, "host": socket.gethostname()}, None),
                         ({"pid": 1, "host": socket.gethostname()}, "kill 1"),
                         ({"pid": 4242, "host": "elsewhere"}, "remove .*x.h5.lock by hand")]:
        lock.lock_path(out).write_text(json.dumps(dict(who, started="then", command="granucol collapse")))
        if refused:
            with pytest.raises(lock.OutputBusy, match=refused):
                lock.OutputLock.for_output(out).__enter__()
            assert json.loads(lock.lock_path(out).read_text())["pid"] == who["pid"]   # untouched
        else:
            with lock.OutputLock.for_output(out, on_stale=said.append) as held:
                assert json.loads(lock.lock_path(out).read_text())["pid"] == os.getpid()
                assert held.taken_over["pid"] == dead.pid
            assert len(said) == 1 and f"pid {dead.pid} " in said[0]
            assert not lock.lock_path(out).exists()

