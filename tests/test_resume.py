"""Runs that survive: SIGKILL at random moments and in the middle of checkpoint writes,
SIGINT/SIGTERM, a full disk; every resumed run ends bit-identical to an uninterrupted one."""
import shutil
import signal
import time

import numpy as np
import pytest

from granucol.cli import main
from granucol.io.runfile import RunFile
from runhelp import assert_same_run, cli, limit_file_size, run_cli, run_here, survival_toml

FILES = ("tiny_prepared.h5", "tiny.h5")


@pytest.fixture(scope="module")
def reference(survival_run):
    """The uninterrupted run (prepare + collapse, a checkpoint every 2 t*; conftest)."""
    return survival_run


def _fresh(tmp_path, text=None):
    tmp_path.mkdir(exist_ok=True)
    (tmp_path / "tiny.toml").write_text(text or survival_toml())
    return tmp_path


def _finish_and_compare(d, reference):
    rc, _, err = run_here(["collapse", d / "tiny.toml", "--resume", "--quiet"])   # in process
    assert rc == 0, err
    for name in FILES:
        assert_same_run(reference / name, d / name)
    assert not list(d.glob("*.checkpoint*")) and not list(d.glob("*.partial"))


def test_a_checkpoint_left_beside_a_finished_prepared_file_is_removed(reference, tmp_path):
    # a kill between the prepared file's move into place and the removal of its checkpoint
    # leaves both; the next collapse uses the file and removes the stale checkpoint
    d = _fresh(tmp_path)
    shutil.copy(reference / "tiny_prepared.h5", d / "tiny_prepared.h5")
    shutil.copy(reference / "tiny_prepared.h5", d / "tiny_prepared.h5.checkpoint")
    _finish_and_compare(d, reference)


def test_checkpoints_do_not_change_the_run(reference, tmp_path):
    d = _fresh(tmp_path, survival_toml("checkpoint_interval = 0.0\ncheckpoint_wall_seconds = 0.0\n"))
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 0
    for name in FILES:   # the config texts differ, in the checkpoint keys only
        assert_same_run(reference / name, d / name, ignore=("parameters/config", "@config_sha256"))


# One chain of attempts: the checkpoints each attempt writes before it is killed (0: a random
# moment of its start: imports, the packing, the first steps), so that the kills fall in the
# preparation, about its end and in the collapse. Counted in checkpoints, not in wall seconds,
# so that a loaded machine does not bunch them.
KILL_PLAN = ((0, 2, 3, 4),)


def test_sigkill_at_random_moments_then_resume_is_bit_identical(reference, tmp_path):
    """Chains of runs: each attempt is SIGKILLed at a random moment after the number of new
    checkpoints its plan says (in the preparation, across its end, in the collapse), then the
    chain is resumed to the end and compared with the reference."""
    rng = np.random.default_rng(7)
    seen = set()     # (checkpoint, step) each kill left behind
    kills = 0
    for chain, plan in enumerate(KILL_PLAN):
        d = _fresh(tmp_path / f"chain{chain}")
        for wait_for in plan:
            p = cli(["collapse", "tiny.toml", "--resume", "--quiet"], d)
            if _kill_after_checkpoints(p, d, wait_for, rng):
                kills += 1
                seen.add(tuple((ck.name, _step(ck)) for ck in sorted(d.glob("*.checkpoint"))))
        _finish_and_compare(d, reference)
    assert kills == sum(len(plan) for plan in KILL_PLAN)
    assert len(seen) == kills   # each kill came after new checkpoints: at a point of its own


def _checkpoints(d):
    """The checkpoint files now in d, each write a new (name, inode, mtime)."""
    out = set()
    for ck in d.glob("*.checkpoint"):
        try:
            st = ck.stat()
        except FileNotFoundError:   # replaced or removed meanwhile
            continue
        out.add((ck.name, st.st_ino, st.st_mtime_ns))
    return out


def _kill_after_checkpoints(p, d, n, rng, timeout=300):
    """SIGKILL ``p`` a random part of a checkpoint interval after it wrote ``n`` new
    checkpoints (n = 0: 0.1-1 s after its start); False if it finished first."""
    t0 = last = time.perf_counter()
    before, new, gap = _checkpoints(d), set(), 0.1
    while len(new) < n:
        if p.poll() is not None:
            _, err = p.communicate()
            assert p.returncode == 0, err
            return False
        assert time.perf_counter() - t0 < timeout, f"{len(new)} of {n} checkpoints written"
        fresh = _checkpoints(d) - before - new
        if fresh:
            now = time.perf_counter()
            gap, last = now - last, now
            new |= fresh
        time.sleep(0.005)
    time.sleep(rng.uniform(0.1, 1.0) if n == 0 else rng.uniform(0.0, 0.5) * gap)
    if p.poll() is not None:
        _, err = p.communicate()
        assert p.returncode == 0, err
        return False
    p.send_signal(signal.SIGKILL)
    p.communicate()
    return True


def _step(ck):
    with RunFile(ck, checkpoint=True) as f:
        return f.checkpoint_attrs["step"]


@pytest.mark.parametrize("plan", [
    ["2:copy", "3:state", "4:rename", "5:state", "3:copy"],
])
def test_sigkill_in_the_middle_of_checkpoint_writes(reference, tmp_path, plan):
    d = _fresh(tmp_path)
    for crash in plan:
        rc, _, err = run_cli(["collapse", "tiny.toml", "--resume", "--quiet"], d,
                             env={"GRANUCOL_TEST_CRASH_CHECKPOINT": crash})
        assert rc == -signal.SIGKILL, (crash, rc, err)
        tmp = list(d.glob("*.checkpoint.tmp"))
        assert len(tmp) == 1          # killed while writing it ...
        ck = tmp[0].with_suffix("")   # ... and the previous checkpoint is whole
        with RunFile(ck, checkpoint=True) as f:
            assert f.checkpoint_attrs["step"] > 0
    _finish_and_compare(d, reference)


def _wait_for(path, proc, timeout=120):
    t0 = time.perf_counter()
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.perf_counter() - t0 < timeout
        time.sleep(0.005)


def test_sigint_and_sigterm_write_a_checkpoint_and_say_how_to_resume(reference, tmp_path):
    d = _fresh(tmp_path)
    for sig, ckpt in ((signal.SIGINT, "tiny_prepared.h5.checkpoint"), (signal.SIGTERM, "tiny.h5.checkpoint")):
        p = cli(["collapse", "tiny.toml", "--resume", "--quiet"], d)
        _wait_for(d / ckpt, p)
        p.send_signal(sig)
        _, err = p.communicate(timeout=120)
        assert p.returncode == 128 + sig, err
        assert f"granucol: stopped by {signal.Signals(sig).name} at t* = " in err and "--resume" in err
        assert "error" not in err
        assert err.count("\n") == 1 and "Traceback" not in err
        with RunFile(d / ckpt, checkpoint=True) as f:   # the log so far is in the checkpoint
            assert any(f"{signal.Signals(sig).name} received" in ln for ln in f.log())
    _finish_and_compare(d, reference)
    for name, sig, first in (("tiny_prepared.h5", signal.SIGINT, "disks between walls"),
                             ("tiny.h5", signal.SIGTERM, "walls removed")):
        with RunFile(d / name) as f:   # the resumed run went on with the checkpoint's log
            log = [ln.split("  ", 1)[1] for ln in f.log()]
        k = next(i for i, ln in enumerate(log) if f"{signal.Signals(sig).name} received" in ln)
        assert sum(first in ln for ln in log[:k]) == 1
        assert "resuming from" in log[k + 1]
        assert "arrested at" in log[-1] or "settled at" in log[-1]


def test_full_disk_gives_a_clear_error_and_keeps_the_last_checkpoint(reference, tmp_path):
    d = _fresh(tmp_path)
    shutil.copy(reference / "tiny_prepared.h5", d)
    # files may grow to 150 kB: the collapse file and its checkpoints outgrow that mid-run
    rc, _, err = run_cli(["collapse", "tiny.toml", "--quiet"], d, preexec_fn=limit_file_size(150_000))
    assert rc == 1, err
    assert "File too large" in err and "the last good checkpoint" in err and "--resume" in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (d / "tiny.h5").exists() and not (d / "tiny.h5.checkpoint.tmp").exists()
    with RunFile(d / "tiny.h5.checkpoint", checkpoint=True) as f:
        assert f.checkpoint_attrs["time"] >= 2.0   # at least one checkpoint made it
    _finish_and_compare(d, reference)


def test_fresh_start_refuses_to_drop_an_unfinished_run(reference, tmp_path, capsys):
    d = _fresh(tmp_path)
    rc, _, _ = run_cli(["collapse", "tiny.toml", "--quiet"], d, env={"GRANUCOL_TEST_CRASH_CHECKPOINT": "2:rename"})
    assert rc == -signal.SIGKILL
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--resume" in err and "--overwrite" in err
    # a changed config does not resume from that checkpoint
    (d / "tiny.toml").write_text(survival_toml().replace("friction = 0.5", "friction = 0.4"))
    assert main(["collapse", str(d / "tiny.toml"), "--quiet", "--resume"]) == 2
    assert "material.friction" in capsys.readouterr().err


def test_resume_with_a_longer_max_time(reference, tmp_path, capsys):
    """prepare.max_time may change on resume: a preparation that ran out of time goes on."""
    d = _fresh(tmp_path, survival_toml().replace("max_time = 60.0\nrest_kinetic_energy", "max_time = 7.0\nrest_kinetic_energy"))
    assert main(["prepare", str(d / "tiny.toml"), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "did not come to rest" in err and "the last good checkpoint" in err
    (d / "tiny.toml").write_text(survival_toml())
    assert main(["prepare", str(d / "tiny.toml"), "--quiet", "--resume"]) == 0
    assert_same_run(reference / "tiny_prepared.h5", d / "tiny_prepared.h5")
