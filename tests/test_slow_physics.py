"""Long physics runs (pytest -m slow): the ready-made quick column, end to end, and the
paper's short column at reduced size. Minutes each on 2 cores."""
import json
from pathlib import Path

import pytest

from granucol.cli import main

CONFIGS = Path(__file__).resolve().parent.parent / "configs"

pytestmark = pytest.mark.slow


def _run(tmp_path, source: Path, edits=(), capsys=None):
    text = source.read_text()
    for old, new in edits:
        assert old in text
        text = text.replace(old, new)
    cfg = tmp_path / source.name
    cfg.write_text(text)
    assert main(["collapse", str(cfg), "--quiet"]) == 0
    out = next(p for p in tmp_path.glob("*.h5") if not p.name.endswith("_prepared.h5"))
    assert main(["analyze", str(out), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_quick_column_arrests_as_a_cone_with_a_closed_energy_budget(tmp_path, capsys):
    rep = _run(tmp_path, CONFIGS / "quick.toml", capsys=capsys)
    assert rep["arrested"]
    assert 1.7 < rep["aspect_ratio"] < 2.3
    # a cone: lower than the column and wider than it, most disks in the deposit
    assert 0.3 < rep["final_height"] < 0.9 * rep["aspect_ratio"]
    assert 1.5 < rep["final_spread"] < 6.0
    assert rep["loose_particles"] < 0.4 * rep["n_particles"]
    e = rep["energy"]
    assert e["balance_error_max"] < 1e-4
    # the paper's balance leaves out rotation and the stored spring energy; with them it
    # equals the dissipation booked in the kernels, to the balance error
    gap = (e["dissipated"] - e["dissipated_direct"] - e["rotational"] - e["elastic"]
           + e["initial_elastic"])
    assert abs(gap) < 2 * e["balance_error_max"] + 1e-9
    assert 0.05 < e["kinetic_peak"] < 0.4


def test_short_column_keeps_its_centre(tmp_path, capsys):
    """a ~ 0.33 at N = 1500 (the paper's Fig. 1a at reduced size): only the edges avalanche."""
    rep = _run(tmp_path, CONFIGS / "zenit2005" / "fig1a.toml",
               [("n_particles = 5000", "n_particles = 1500"), ('output = "fig1a.h5"', 'output = "short.h5"')],
               capsys=capsys)
    assert rep["arrested"]
    assert rep["final_height"] > 0.9 * rep["aspect_ratio"]
    assert 1.2 < rep["final_spread"] < 2.5
    assert rep["energy"]["balance_error_max"] < 1e-4
