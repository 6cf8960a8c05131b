"""Every benchmark (benchmarks/) and study tool (studies/) runs from the repository alone.

Each runs in a subprocess at a tiny size (a few hundred steps, the 5000-disk scene in
benchmarks/data) with the probe and LAMMPS left out, and its output must parse; the study
tools that need finished sweeps or LAMMPS are run on the committed tables where those exist,
else only as far as their --help (their imports and arguments).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "benchmarks" / "data" / "lammps_column_N5000.txt"


def run(*args, timeout=300) -> str:
    env = dict(os.environ, NUMBA_NUM_THREADS="1", GRANUCOL_PROBE="")
    res = subprocess.run([sys.executable, *map(str, args)], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=timeout)
    assert res.returncode == 0, res.stderr[-3000:]
    return res.stdout


def test_the_scene_is_in_the_repository():
    from granucol.checks import bench
    pos, radius = bench.read_lammps_dump(SCENE)
    assert pos.shape == (5000, 2) and radius.shape == (5000,)


def test_ablation_replay_without_the_probe(tmp_path):
    out = tmp_path / "ablation.json"
    text = run(ROOT / "benchmarks" / "ablation.py", "--replay", "--variants",
               "granucol,granucol_nochecks", "--threads", "1", "--rounds", "1", "--steps", "100",
               "--phases", "0,100", "--probe", "", "--json", out)
    doc = json.loads(out.read_text())["1"]
    assert set(doc) == {"granucol", "granucol_nochecks"}
    assert all(v["rate"] > 0 and v["ratio"] is None for v in doc.values())
    assert "granucol_nochecks" in text
    table = run(ROOT / "benchmarks" / "tables.py", "ablation", out)
    assert table.count("| granucol") == 2


def test_ablation_in_processes_without_the_probe(tmp_path):
    out = tmp_path / "runs.json"
    run(ROOT / "benchmarks" / "ablation.py", "--variants", "granucol", "--threads", "1",
        "--rounds", "1", "--steps", "200", "--probe", "", "--json", out)
    runs = json.loads(out.read_text())
    assert [r["variant"] for r in runs] == ["granucol"] and runs[0]["rate"] > 0


def test_ablation_lists_its_variants():
    assert "granucol_index32" in run(ROOT / "benchmarks" / "ablation.py", "--list")


def test_bench_vs_lammps_granucol_alone(tmp_path):
    text = run(ROOT / "benchmarks" / "bench_vs_lammps.py", "--n", "5000", "--procs", "1",
               "--steps", "200", "--repeats", "1", "--styles", "gran/hooke/history",
               "--lmp", tmp_path / "no-lmp", "--no-probe", "--json")
    doc = json.loads(text)
    row, = doc["rows"]
    assert list(row["rate"]) == ["granucol"]             # LAMMPS left out: no executable
    assert row["n_particles"] == 5000 and row["rate"]["granucol"] > 0
    assert row["bytes_per_particle"] < 1024
    (tmp_path / "side.json").write_text(text)
    assert "| 5 000 | 1 |" in run(ROOT / "benchmarks" / "tables.py", "side-by-side",
                                  tmp_path / "side.json")


def test_rebuild_share():
    line = run(ROOT / "benchmarks" / "rebuild_share.py", "--n", "5000", "--steps", "200",
               "--json").strip().splitlines()[-1]
    r = json.loads(line)
    assert r["n"] == 5000 and 0 < r["share_kernels_and_rest"] <= 1


def test_rolling_cost_settings(tmp_path):
    text = run(ROOT / "benchmarks" / "rolling_cost_settings.py", "--scene", SCENE,
               "--n", "5000", "--mu-r", "0,0.1", "--rounds", "1", "--steps", "50",
               "--phases", "0,50", "--json")
    doc = json.loads(text)
    assert [v["rolling_friction"] for v in doc["variants"]] == [0.0, 0.1]
    assert doc["variants"][0]["relative_to_first"] == 1.0
    (tmp_path / "options.json").write_text(text)
    table = run(ROOT / "benchmarks" / "tables.py", "options", tmp_path / "options.json")
    assert "| flat, 0.1 |" in table


def test_studies_on_the_committed_tables():
    rep = ROOT / "docs" / "reproduction"
    assert "|" in run(ROOT / "studies" / "compare_sweeps.py", rep / "before_flank" / "results.csv",
                      rep / "restitution" / "results.csv")
    assert run(ROOT / "studies" / "sweep_time_budget.py", rep / "fast" / "results.csv").strip()
    assert run(ROOT / "studies" / "rolling_predictions.py").strip()
    heap = run(ROOT / "studies" / "heap_table.py", ROOT / "docs" / "contact_properties" / "heap.csv")
    # docs/contact_properties.md's heap tables: the pooled seed sd and its intervals
    assert "flat floor, a = 0.5: 0.87 deg (10 dof, 20 members); 95 % interval of a two-seed mean ± 1.36" in heap
    assert "glued floor, a = 0.5: 1.55 deg (10 dof" in heap


@pytest.mark.parametrize("tool", ["contact_study", "cross_check_hooke", "heap_table",
                                  "height_exponents", "measure_sensitivity", "paired_bias",
                                  "seed_means", "skin_cost", "speed_accuracy", "stability_limits"])
def test_study_tool_starts(tool):
    assert "usage" in run(ROOT / "studies" / f"{tool}.py", "--help")


def test_reproduce_script_parses():
    subprocess.run(["bash", "-n", str(ROOT / "studies" / "reproduce.sh")], check=True)
