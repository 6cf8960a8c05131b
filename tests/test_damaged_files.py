"""Truncated, bit-flipped, foreign and other-version files given to analyze and to
collapse --resume: a one-line error with exit status 2, or (when the damage hit unused
bytes) the very same result as from the undamaged file; never a traceback or a crash."""
import json
import shutil
import signal
import sys

import h5py
import numpy as np
import pytest

from runhelp import TESTS, assert_same_run, run_cli, survival_toml

N_TRUNCATE = 8
N_FLIPS_RUN = 24
N_FLIPS_CHECKPOINT = 10

# One subprocess runs every case (a crash in HDF5 would not take pytest down with it).
WORKER = r"""
import contextlib, io, json, shutil, sys
from pathlib import Path
sys.path.insert(0, {tests!r})
from granucol.cli import main
results = []
for kind, path, workdir in json.loads(sys.stdin.read()):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            if kind == "analyze":
                rc = main(["analyze", path, "--json"])
            else:
                w = Path(workdir)
                shutil.copy(path, w / "tiny.h5.checkpoint")
                rc = main(["collapse", str(w / "tiny.toml"), "--resume", "--quiet"])
        except BaseException as exc:  # noqa: BLE001 - reported as a failure of the test
            rc, err = -1, io.StringIO(f"escaped: {{type(exc).__name__}}: {{exc}}")
    results.append({{"rc": rc, "out": out.getvalue(), "err": err.getvalue()}})
print(json.dumps(results))
"""


@pytest.fixture(scope="module")
def originals(tmp_path_factory, survival_run):
    """A finished run, its prepared column (conftest's survival_run) and a checkpoint from the
    middle of its collapse."""
    d = survival_run
    c = tmp_path_factory.mktemp("checkpoint")
    (c / "tiny.toml").write_text(survival_toml())
    shutil.copy(d / "tiny_prepared.h5", c)
    rc, _, _ = run_cli(["collapse", "tiny.toml", "--quiet"], c, env={"GRANUCOL_TEST_CRASH_CHECKPOINT": "6:rename"})
    assert rc == -signal.SIGKILL
    return d, c / "tiny.h5.checkpoint"


def _damaged(src, dst_dir, n_flips, rng):
    """Copies of src truncated at N_TRUNCATE lengths and with one bit flipped at n_flips
    random offsets."""
    data = src.read_bytes()
    out = []
    lengths = [int(f * len(data)) for f in np.linspace(0.0, 1.0, N_TRUNCATE, endpoint=False)]
    lengths[-1] = len(data) - 1   # one byte short
    for k, length in enumerate(lengths):
        p = dst_dir / f"{src.name}.trunc{k}.h5"
        p.write_bytes(data[:length])
        out.append(p)
    for k, off in enumerate(rng.choice(len(data), n_flips, replace=False)):
        b = bytearray(data)
        b[off] ^= 1 << int(rng.integers(8))
        p = dst_dir / f"{src.name}.flip{k}.h5"
        p.write_bytes(bytes(b))
        out.append(p)
    return out


def _with_attr(src, dst, **attrs):
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        for k, v in attrs.items():
            f["granucol"].attrs[k] = v
    return dst


def _worker(cases):
    import subprocess
    out = subprocess.run([sys.executable, "-c", WORKER.format(tests=str(TESTS))], input=json.dumps(cases),
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def _clean_error(res, path):
    err = res["err"].strip()
    return (res["rc"] == 2 and err.count("\n") == 0 and err.startswith("granucol: error: ")
            and str(path) in err and "Traceback" not in err)


def test_damaged_run_files_given_to_analyze(originals, tmp_path):
    run = originals[0] / "tiny.h5"
    rng = np.random.default_rng(11)
    files = _damaged(run, tmp_path, N_FLIPS_RUN, rng)
    old = _with_attr(run, tmp_path / "format1.h5", format=1)       # granucol 0.1: still read
    ancient = _with_attr(run, tmp_path / "format0.h5", format=0)
    newer = _with_attr(run, tmp_path / "format9.h5", format=9)
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["particles/all/position/value"] = np.zeros((2, 3, 2))
    res = _worker([["analyze", str(p), ""] for p in [run, *files, old, ancient, newer, foreign]])
    good = json.loads(res[0]["out"])
    good.pop("file")
    detected = 0
    for p, r in zip(files, res[1:]):
        if r["rc"] == 0:   # the damage hit bytes nobody reads: the same report
            rep = json.loads(r["out"])
            rep.pop("file")
            assert rep == good, p.name
        else:
            assert _clean_error(r, p), (p.name, r)
            detected += 1
    assert all(r["rc"] == 2 for r in res[1:1 + N_TRUNCATE])   # every truncation is caught
    assert detected >= 0.75 * len(files)
    r_old, r_ancient, r_newer, r_foreign = res[-4:]
    assert r_old["rc"] == 0
    assert _clean_error(r_ancient, ancient) and "older" in r_ancient["err"]
    assert _clean_error(r_newer, newer) and "newer" in r_newer["err"]
    assert _clean_error(r_foreign, foreign) and "not a granucol run file" in r_foreign["err"]


def test_damaged_checkpoints_given_to_collapse_resume(originals, tmp_path):
    ck = originals[1]
    rng = np.random.default_rng(12)
    files = _damaged(ck, tmp_path, N_FLIPS_CHECKPOINT, rng)
    files.append(_with_attr(ck, tmp_path / "format1.ckpt", format=1))
    files.append(originals[0] / "tiny.h5")   # a finished run is not a checkpoint
    cases = []
    for k, p in enumerate(files):
        w = tmp_path / f"w{k}"
        w.mkdir()
        (w / "tiny.toml").write_text(survival_toml())
        shutil.copy(originals[0] / "tiny_prepared.h5", w)
        cases.append(["resume", str(p), str(w)])
    res = _worker(cases)
    detected = 0
    for (_, p, w), r in zip(cases, res):
        target = f"{w}/tiny.h5.checkpoint"
        if r["rc"] == 0:
            assert_same_run(originals[0] / "tiny.h5", f"{w}/tiny.h5")
        else:
            assert _clean_error(r, target), (p, r)
            assert "--overwrite" in r["err"] or "damaged" in r["err"] or "format" in r["err"] \
                or "not a" in r["err"] or "checkpoint" in r["err"]
            detected += 1
    assert all(r["rc"] == 2 for r in res[:N_TRUNCATE])
    assert "older" in res[-2]["err"] and "not a complete checkpoint" in res[-1]["err"]
    assert detected >= 0.75 * len(files)
