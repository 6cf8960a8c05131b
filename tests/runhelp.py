"""Helpers of the run-survival tests: the command line in a subprocess, and comparing files."""
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

TESTS = Path(__file__).parent


def survival_toml(extra_run: str = "checkpoint_interval = 2.0\n") -> str:
    """The tiny config (120 disks) with a checkpoint every 2 t* (or ``extra_run`` keys)."""
    sys.path.insert(0, str(TESTS))
    from conftest import TINY_TOML
    return TINY_TOML.replace("arrest_window = 1.0\n", "arrest_window = 1.0\n" + extra_run)


def cli(args, cwd, env=None, **kw):
    """Start ``python -m granucol.cli *args`` in cwd (one thread); returns the Popen."""
    e = dict(os.environ, NUMBA_NUM_THREADS="1", **(env or {}))
    return subprocess.Popen([sys.executable, "-m", "granucol.cli", *args], cwd=cwd, env=e,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def run_cli(args, cwd, env=None, timeout=300, **kw):
    p = cli(args, cwd, env, **kw)
    out, err = p.communicate(timeout=timeout)
    return p.returncode, out, err


def run_here(args):
    """``granucol.cli.main(args)`` in this process (where no separate process is needed: no
    signal, crash or second lock holder), its output captured: (status, stdout, stderr)."""
    import contextlib
    import io

    from granucol.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


WALL_CLOCK_DATASETS = ("granucol/log",)   # time-stamped messages and progress lines


def contents(path) -> dict:
    """Every dataset of an HDF5 file but the log, and the granucol/ attributes that do not
    depend on the wall clock (the log and its checksum, wall times, the time breakdown)."""
    data = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name not in WALL_CLOCK_DATASETS:
                data[name] = obj[()]
        f.visititems(visit)
        for k, v in f["granucol"].attrs.items():
            if k not in ("wall_seconds", "timing", "log_sha256"):
                data["@" + k] = v
        for k, v in f["parameters"].attrs.items():
            if k not in ("wall_seconds", "timing"):
                data["@parameters/" + k] = v
    return data


def assert_same_run(a, b, ignore=()):
    """Two run files hold bit-identical data (all frames, energies, final state, results)."""
    ca, cb = contents(a), contents(b)
    for k in ignore:
        ca.pop(k), cb.pop(k)
    assert sorted(ca) == sorted(cb)
    differ = [k for k in ca if not np.array_equal(ca[k], cb[k], equal_nan=_floaty(ca[k]))]
    assert not differ, f"{a} and {b} differ in {differ[:5]}"


def _floaty(v):
    return np.asarray(v).dtype.kind == "f"


def limit_file_size(limit):
    """A preexec_fn for run_cli: files of the child may grow to ``limit`` bytes, as on a
    full disk (write() then fails with EFBIG instead of killing the process)."""
    def pre():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    return pre
