"""What a new user meets first (issue 33): the compile notice on a cold cache, a refusal
that keeps a shared packing, sweep members started without a fork of the sweep process."""
import contextlib
import io
import shutil
from types import SimpleNamespace

import pytest

from granucol.cli import main
from granucol.core import compiling
from granucol.kernels import step
from granucol.study import sweep

MODEL = SimpleNamespace(normal="walton_braun", tangential="cundall_strack", rolling="none", rolls=False)
ROLLING = SimpleNamespace(normal="walton_braun", tangential="cundall_strack", rolling="rolling_spring", rolls=True)


def test_cold_cache_is_told_from_numbas_index_files(tmp_path, monkeypatch):
    monkeypatch.setattr(step, "_BUILT", {})
    cache = tmp_path / "numba"
    assert compiling.compile_seconds(MODEL, cache) == compiling.FIRST_SECONDS   # no cache at all
    sub = cache / "kernels_0123"
    sub.mkdir(parents=True)
    (sub / "cells.build_neighbor_list-93.py311.nbi").write_text("")
    assert compiling.compile_seconds(MODEL, cache) == compiling.MODEL_SECONDS   # shared kernels cached
    (sub / "step._build.locals.compute_forces__walton_braun__cundall_strack-398.py311.nbi").write_text("")
    assert compiling.compile_seconds(MODEL, cache) is None
    assert compiling.compile_seconds(ROLLING, cache) == compiling.MODEL_SECONDS   # another model
    monkeypatch.setattr(compiling, "_GIVEN", set())
    text = compiling.notice(ROLLING, cache)
    assert text.startswith("compiling the kernels of the walton_braun / cundall_strack / rolling_spring "
                           f"model, about {compiling.MODEL_SECONDS} s, once")
    assert compiling.notice(ROLLING, cache) is None   # once per process
    monkeypatch.setattr(step, "_BUILT", {("walton_braun", "cundall_strack", "rolling_spring"): None})
    monkeypatch.setattr(compiling, "_GIVEN", set())
    assert compiling.notice(ROLLING, cache) is None   # built in this process already


def _collapse(args):
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = main(args)
    return status, err.getvalue()


def test_refusal_names_the_packing_route_and_notice_obeys_quiet(tiny_run, tmp_path, monkeypatch):
    """Another friction than the prepared file's: the refusal names column.packing = "file"
    first and says what --overwrite would replace, and is the only line (the compile notice
    comes after every check that can refuse a run); the notice goes to stderr when a run
    starts, and not with --quiet."""
    shutil.copy(tiny_run / "tiny_prepared.h5", tmp_path / "tiny_prepared.h5")
    cfg = tmp_path / "tiny.toml"
    cfg.write_text((tiny_run / "tiny.toml").read_text().replace("friction = 0.5", "friction = 0.3"))
    monkeypatch.setattr(compiling, "compile_seconds", lambda model, cache_dir=None: 70)
    monkeypatch.setattr(compiling, "_GIVEN", set())
    status, err = _collapse(["collapse", str(cfg)])
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1
    refusal = lines[0]
    assert "material.friction" in refusal
    assert 'column.packing = "file" and column.packing_file = "tiny_prepared.h5"' in refusal
    assert refusal.index("column.packing") < refusal.index("--overwrite")
    assert "replaces this file for every run that uses it" in refusal
    cfg.write_text(cfg.read_text().replace("max_time = 60.0\noutput_interval", "max_time = 1.0\noutput_interval"))
    (tmp_path / "tiny_prepared.h5").unlink()   # a run that starts: prepare, then a short collapse
    status, err = _collapse(["collapse", str(cfg)])
    assert status == 0
    assert "compiling the kernels of the walton_braun / cundall_strack model, about 70 s, once" in err
    assert err.count("compiling the kernels") == 1   # the prepare and the collapse: one notice
    monkeypatch.setattr(compiling, "_GIVEN", set())
    status, err = _collapse(["collapse", str(cfg), "--quiet", "--overwrite"])
    assert status == 0 and "compiling" not in err


def test_members_start_without_a_fork_of_the_sweep(tmp_path, monkeypatch):
    """No preexec_fn (it forces a fork of the whole sweep process, from a pool thread: numba's
    TBB layer warned for every member); the member sets its parent-death signal itself, told
    the sweep's pid."""
    seen = {}

    class Popen:
        def __init__(self, args, **kw):
            seen.update(kw)
            self.returncode = 0

        def communicate(self):
            return "", ""

    monkeypatch.setattr(sweep.subprocess, "Popen", Popen)
    toml = tmp_path / "m.toml"
    toml.write_text("")
    assert sweep.run_member(str(toml))["status"] == "done"
    assert seen.get("preexec_fn") is None
    import os
    assert seen["env"][sweep.PARENT_ENV] == str(os.getpid())


def test_sweep_announces_each_cold_model_once(tmp_path, monkeypatch):
    from test_sweep import write_sweep
    p = write_sweep(tmp_path, '"contact.rolling_friction" = [0.0, 0.05, 0.1]\n"run.seed" = [1, 2]\n')
    members = sweep.load_sweep(p).members
    monkeypatch.setattr(compiling, "compile_seconds", lambda model, cache_dir=None: 60 if model.rolls else None)
    lines = sweep.cold_models(members)
    assert len(lines) == 1   # the rolling model, once; the default one is cached
    assert lines[0].startswith("mur0.05_seed1: compiles the kernels of the walton_braun / cundall_strack / "
                               "rolling_spring model first, about 60 s, once")


def test_loose_warning_says_why_by_the_runs_rolling_resistance():
    from granucol.analysis.deposit import Deposit, deposit_warnings
    dep = Deposit(height=9.0, spread=30.0, spread_left=30.0, spread_right=30.0, n_deposit=80,
                  n_loose=40, kinetic_per_disk=1e-7)
    plain, = deposit_warnings(dep, 120, 10.0)
    rolled, = deposit_warnings(dep, 120, 10.0, rolling=0.1)
    assert "without rolling resistance about 50-300 disks roll away" in plain
    assert "even with rolling resistance (mu_r = 0.1) some disks roll away" in rolled
    assert "without rolling resistance" not in rolled
