"""The sweep's schedule and member settings: the largest members start first; [[where]]
rules give members settings that depend on their axes; a member that ran with another
config is refused, not counted."""
import os

import pytest

from granucol.study import sweep
from granucol.errors import GranucolError
from test_sweep import write_sweep


def test_sweep_runs_the_largest_members_first(tmp_path, monkeypatch):
    p = write_sweep(tmp_path, '"column.n_particles" = [40, 90, 60]\n')
    sw = sweep.load_sweep(p)
    started = []
    monkeypatch.setattr(sweep, "run_member", lambda toml, threads=1: started.append(toml) or
                        {"name": os.path.basename(toml)[:-5], "status": "done", "seconds": 0.0, "message": ""})
    sweep.run_sweep(sw, workers=1, log=lambda s: None)
    assert [os.path.basename(t) for t in started] == ["N90.toml", "N60.toml", "N40.toml"]


def test_where_rules_set_keys_by_member(tmp_path):
    p = write_sweep(tmp_path, '"column.aspect_ratio" = [0.5, 2.0]\n"material.friction" = [0.3, 0.57]\n')
    p.write_text(p.read_text() + '\n[[where]]\nmatch = { "column.aspect_ratio" = [0.5] }\n'
                 'set = { "contact.stiffness" = 6.91e5, "run.dt_fraction" = 0.03 }\n')
    from granucol.core.config import config_from_text
    got = {m.name: config_from_text(m.text) for m in sweep.load_sweep(p).members}
    assert {n: (c.contact.stiffness, c.run.dt_fraction) for n, c in got.items()} == {
        "a0.5_mu0.3": (6.91e5, 0.03), "a0.5_mu0.57": (6.91e5, 0.03),
        "a2_mu0.3": (1.0e5, 0.05), "a2_mu0.57": (1.0e5, 0.05)}
    bad = write_sweep(tmp_path, '"column.aspect_ratio" = [0.5]\n')
    bad.write_text(bad.read_text() + '\n[[where]]\nmatch = { "column.aspect_ratio" = [0.5] }\n'
                   'set = { "contact.stifness" = 1.0 }\n')
    with pytest.raises(GranucolError, match="where \"contact.stifness\": unknown config key.*stiffness"):
        sweep.load_sweep(bad)


def test_a_member_that_ran_with_another_config_is_refused(tmp_path):
    p = write_sweep(tmp_path, '"column.aspect_ratio" = [0.5, 2.0]\n')
    sw = sweep.load_sweep(p)
    sweep.write_members(sw)
    sw.members[0].run.write_bytes(b"")   # as if it had run
    p.write_text(p.read_text().replace('[axes]', '[set]\n"run.max_time" = 30.0\n\n[axes]'))
    changed = sweep.load_sweep(p)
    with pytest.raises(GranucolError, match=r"1 member\(s\) ran with another config.*a0.5"):
        sweep.write_members(changed)
    # nor listed as finished, nor taken into a table (--list, --results-only)
    assert changed.members[0].trouble() == sweep.STALE and not changed.members[0].finished()
    rows, missing = sweep.collect(changed)
    assert rows == [] and {"name": "a0.5", "why": sweep.STALE} in missing


def test_time_left_weighs_members_by_their_steps(tmp_path, monkeypatch):
    """A member at the paper's stiffness and a third of the step (dt 6.4x shorter) costs about
    6.4 times one at the defaults with as many disks: the time left counts its steps, not only
    its disks, and the costliest member starts first."""
    p = write_sweep(tmp_path, '"contact.stiffness" = [1.0e5, 6.91e5]\n"run.dt_fraction" = [0.05, 0.0166]\n')
    sw = sweep.load_sweep(p)
    cost = {m.name: m.cost for m in sw.members}
    assert cost["kL691000_dt_fraction0.0166"] / cost["kL100000_dt_fraction0.05"] == pytest.approx(
        (6.91e5 / 1e5) ** 0.5 * 0.05 / 0.0166, rel=1e-6)
    started, lines = [], []
    monkeypatch.setattr(sweep, "run_member", lambda toml, threads=1: started.append(toml) or
                        {"name": os.path.basename(toml)[:-5], "status": "done",
                         "seconds": 1e-3 * cost[os.path.basename(toml)[:-5]], "message": ""})
    sweep.run_sweep(sw, workers=1, log=lines.append)
    assert os.path.basename(started[0]) == "kL691000_dt_fraction0.0166.toml"
    first = next(ln for ln in lines if ln.startswith("[1/4]"))
    left = sum(cost.values()) - cost["kL691000_dt_fraction0.0166"]
    from granucol.core.progress import format_duration
    assert f"about {format_duration(1e-3 * left)} left" in first
