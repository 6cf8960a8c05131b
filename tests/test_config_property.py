"""Property: any config text gives either a run or a clear error (exit 2, every line naming
the file, nothing written) — never a traceback, a hang or a half-written file."""
import contextlib
import copy
import dataclasses
import io
import json
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from granucol.cli import main
from granucol.core.config import TABLES, load_config
from granucol.errors import GranucolError
from granucol.core.model import model_parameters
from granucol.io.runfile import RunFile

BASE = {
    "material": {"restitution": 0.75, "friction": 0.5},
    "contact": {"stiffness": 1.0e5},
    "column": {"aspect_ratio": 1.0, "n_particles": 40, "stripes": 2},
    "prepare": {"max_time": 12.0, "rest_kinetic_energy": 1e-3, "rest_height_change": 0.1},
    "run": {"seed": 3, "output": "p.h5", "dt_fraction": 0.05, "max_time": 0.5, "output_interval": 0.25,
            "arrest_window": 0.25, "checkpoint_interval": 0.25},
}
KEYS = [(t, f.name) for t, cls in TABLES.items() for f in dataclasses.fields(cls)]
MAX_RUN_STEPS = 100_000   # (steps x N/40) examples that would take longer are only validated


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def to_toml(data: dict) -> str:
    out = []
    for table, keys in data.items():
        if not isinstance(keys, dict):
            out.append(f"{table} = {_toml_value(keys)}")
            continue
        out.append(f"[{table}]")
        out += [f"{k} = {_toml_value(v)}" for k, v in keys.items()]
    return "\n".join(out) + "\n"


numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-2.0, max_value=2.0),
    st.integers(min_value=-5, max_value=10 ** 7),
    st.sampled_from([0, 0.0, 1e-300, 1e300, 0.2, 0.9, 0.95, 1.0, 2_000_001, 2 ** 63 - 1]))
values = st.one_of(numbers, st.booleans(), st.text(max_size=8),
                   st.sampled_from(["p.h5", "sub/dir/q.h5", "/proc/nope/x.h5", "x.txt", "", ".", "p.hdf5"]),
                   st.lists(st.integers(), max_size=2), st.just({"a": 1}))
mutation = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(KEYS), values),
    st.tuples(st.just("drop"), st.sampled_from(KEYS), st.none()),
    st.tuples(st.just("unknown"), st.sampled_from(["material", "run", "colum", "extra"]), st.text(min_size=1, max_size=6)),
    st.tuples(st.just("table"), st.sampled_from(list(TABLES)), values))
garbles = st.tuples(st.integers(0, 400), st.text(max_size=3))   # text cut open, junk inserted
configs = st.tuples(st.lists(mutation, max_size=4), st.none() | st.none() | st.none() | garbles)


def _mutated(plan) -> str:
    muts, garble = plan
    data = json.loads(json.dumps(BASE))
    for kind, where, value in muts:
        value = copy.deepcopy(value)   # st.just({"a": 1}) is one object shared by every example
        table = data.get(where[0] if kind in ("set", "drop") else where)
        if kind in ("set", "drop", "unknown") and not isinstance(table, dict):
            table = data[where[0] if kind != "unknown" else where] = {}
        if kind == "set":
            table[where[1]] = value
        elif kind == "drop":
            table.pop(where[1], None)
        elif kind == "unknown":
            table["k" + "".join(c for c in value if c.isalnum())] = 1
        else:
            data[where] = value
    text = to_toml(data)
    if garble:   # cut the text somewhere and insert a few characters
        at, junk = garble
        at = min(at, len(text))
        text = text[:at] + junk + text[at:]
    return text


def _check_error(err: str, cfg: Path):
    lines = err.strip().splitlines()
    assert lines and "Traceback" not in err
    assert lines[0].startswith("granucol: error: ")
    assert all(str(cfg) in line or "run.output" in line for line in lines), err


def _leftovers(d: Path, cfg: Path):
    return sorted(str(p.relative_to(d)) for p in d.rglob("*") if p.is_file() and p != cfg)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(configs)
def test_random_configs_validate_or_fail_clearly(plan):
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "c.toml"
        cfg.write_text(_mutated(plan))
        try:
            load_config(cfg)
        except GranucolError as exc:
            _check_error("granucol: error: " + str(exc), cfg)


def run_or_fail_clearly(plan):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        cfg = d / "c.toml"
        cfg.write_text(_mutated(plan))
        try:
            c = load_config(cfg)
            n = c.column.n_particles or 2_000_000
            if (c.prepare.max_time + c.run.max_time) / model_parameters(c).dt * n / 40 > MAX_RUN_STEPS:
                return   # valid but too long for this test: the validation test covers it
        except GranucolError:
            pass
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            rc = main(["collapse", str(cfg), "--quiet"])
        err = err.getvalue()
        assert rc in (0, 1, 2)
        if rc == 2:
            _check_error(err, cfg)
            assert _leftovers(d, cfg) == []          # nothing written
        elif rc == 1:                                # a run that failed while running
            assert err.count("\n") == 1 and "Traceback" not in err
        for p in d.rglob("*.h5"):                    # a file with a final name is complete
            with RunFile(p):
                pass
        if rc == 0:
            assert not [p for p in _leftovers(d, cfg) if p.endswith((".partial", ".checkpoint", ".tmp"))]


# About a quarter of the examples are valid and short enough to run (a second each): the quick
# tier draws 12, the slow tier the full 30.

@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(configs)
def test_random_configs_run_or_fail_clearly(plan):
    run_or_fail_clearly(plan)


@pytest.mark.slow
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(configs)
def test_random_configs_run_or_fail_clearly_in_full(plan):
    run_or_fail_clearly(plan)
