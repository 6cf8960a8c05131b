"""Every option that shapes the physics in every output (issue 33, points 2, 5, 12): a column
with rolling resistance on a glued floor, analysed, exported, summarised and drawn."""
import contextlib
import csv
import io
import json
import re

import numpy as np
import pytest

from granucol.analysis import deposit, plotting
from granucol.cli import main
from granucol.io.runfile import RunFile

from conftest import TINY_TOML

ROLLING_GLUED = (TINY_TOML.replace("[contact]\n", "[contact]\nrolling_friction = 0.1\nwall_rolling_friction = 0.05\n")
                 + '\n[floor]\nkind = "glued"\n')


@pytest.fixture(scope="module")
def rolled(tmp_path_factory):
    d = tmp_path_factory.mktemp("rolled")
    (d / "tiny.toml").write_text(ROLLING_GLUED)
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 0
    return d


def _out(args):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(args) == 0
    return out.getvalue()


def test_report_json_csv_and_table_name_the_physics(rolled):
    run = str(rolled / "tiny.h5")
    rep = json.loads(_out(["analyze", run, "--json"]))
    assert rep["physics"] == {"friction": 0.5, "wall_friction": 0.5, "rolling_friction": 0.1,
                              "wall_rolling_friction": 0.05, "restitution": 0.75,
                              "normal_law": "walton_braun", "tangential_law": "cundall_strack",
                              "floor": "glued", "preparation": "random"}
    cells = next(csv.DictReader(io.StringIO(_out(["analyze", run, "--csv", "-"]))))
    assert cells["physics_rolling_friction"] == "0.1" and cells["physics_floor"] == "glued"
    assert cells["physics_wall_rolling_friction"] == "0.05" and cells["physics_normal_law"] == "walton_braun"
    table = _out(["analyze", run])
    rows = dict(re.split(r"\s{2,}", ln, maxsplit=1) for ln in table.splitlines() if "  " in ln)
    assert rows["rolling friction mu_r, disks / walls"] == "0.1 / 0.05"
    assert rows["contact laws (normal / tangential)"] == "walton_braun / cundall_strack"
    assert rows["wall friction, floor kind"] == "0.5, glued" and rows["preparation"] == "random"


def test_info_physics_line_and_titles(rolled, monkeypatch, tmp_path):
    info = _out(["info", str(rolled / "tiny.h5")])
    line = next(ln for ln in info.splitlines() if ln.startswith("physics"))
    assert "mu_r = 0.1 (walls 0.05)" in line and "glued floor" in line and "walton_braun / cundall_strack" in line
    kept = []
    monkeypatch.setattr(plotting.plt, "close", lambda fig=None: kept.append(fig))
    with RunFile(rolled / "tiny.h5") as run:
        plotting.figure_snapshots(run, tmp_path / "s.png")
        plotting.figure_energies(run, tmp_path / "e.png")
    title = kept[0]._suptitle.get_text()
    assert "μr = 0.1" in title and "μr walls = 0.05" in title and "glued floor" in title
    assert kept[1].axes[0].get_title() == title


def test_plot_hf_is_the_reports_on_a_glued_floor(rolled, monkeypatch, tmp_path):
    """H_f on the figure is measured from the row top as the report is (it was 1 d, one glued
    row, higher), and drawn at that height above the row."""
    kept = []
    monkeypatch.setattr(plotting.plt, "close", lambda fig=None: kept.append(fig))
    with RunFile(rolled / "tiny.h5") as run:
        rep = deposit.report(run)
        last = len(run.frame_times()) - 1
        plotting.figure_snapshots(run, tmp_path / "s.png", [last])
        top, r0 = deposit.floor_top(run.parameters), float(run.parameters["half_width"])
    assert top == 1.0
    ax = kept[-1].axes[0]
    hf = {ln.get_label(): ln.get_ydata() for ln in ax.get_lines() if ln.get_label().startswith("H_f")}
    assert list(hf) == [f"H_f = {rep['final_height']:.2f} R0"]
    assert np.allclose(next(iter(hf.values())), rep["final_height"] + top / r0)


def test_snapshot_legend_and_energy_channels(rolled, monkeypatch, tmp_path):
    kept = []
    monkeypatch.setattr(plotting.plt, "close", lambda fig=None: kept.append(fig))
    with RunFile(rolled / "tiny.h5") as run:
        plotting.figure_snapshots(run, tmp_path / "s.png")
        plotting.figure_energies(run, tmp_path / "e.png")
        rolling = run.energies()["dissipated_rolling"]
    texts = [t.get_text() for t in kept[0].legends[0].get_texts()]
    assert any(t.startswith("tracer stripes") for t in texts)
    assert any(t.startswith("hollow: not in the deposit") for t in texts)
    assert "disk beyond the frame (at its height)" in texts and "glued floor (fixed disks)" in texts
    assert "$H_f$ (last frame)" in texts
    labels = [ln.get_label() for ln in kept[1].axes[0].get_lines()]
    assert rolling[-1] > 0
    for want in ("$E_{rot}^*$", "lost: hysteresis", "lost: sliding friction", "lost: rolling resistance"):
        assert want in labels
