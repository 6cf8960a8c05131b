"""prepare -> collapse -> analyze on a tiny column, through the command line."""
import json

import h5py
import numpy as np
import pytest

from granucol.cli import main


# tiny_run (conftest.py): a 120-disk column prepared and collapsed once per session.


def test_collapse_prepares_then_runs_to_arrest(tiny_run, capsys):
    assert (tiny_run / "tiny_prepared.h5").exists() and (tiny_run / "tiny.h5").exists()
    assert main(["analyze", str(tiny_run / "tiny.h5"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    for key in ("aspect_ratio", "n_particles", "friction", "restitution", "final_height",
                "final_spread", "runout", "arrest_time"):
        assert key in rep
    for key in ("potential", "kinetic", "rotational", "dissipated", "dissipated_direct",
                "balance_error"):
        assert key in rep["energy"]
    assert rep["arrested"] and rep["n_particles"] == 120
    assert 1.5 < rep["aspect_ratio"] < 2.5
    assert 0 < rep["final_height"] < rep["aspect_ratio"]
    assert rep["final_spread"] > 1.0
    e = rep["energy"]
    assert e["balance_error_max"] < 1e-3
    # the paper's balance (no rotation, no spring energy) plus those equals the booked losses
    gap = (e["dissipated"] - e["dissipated_direct"] - e["rotational"] - e["elastic"]
           + e["initial_elastic"])
    assert abs(gap) < 2 * e["balance_error_max"] + 1e-9


def test_run_file_is_h5md_with_parameters(tiny_run):
    with h5py.File(tiny_run / "tiny.h5", "r") as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["particles/all/box"].attrs["dimension"] == 2
        pos = f["particles/all/position/value"]
        n_frames = pos.shape[0]
        assert pos.shape[1:] == (120, 2) and n_frames > 3
        assert f["particles/all/angular_velocity/value"].shape == (n_frames, 120)
        assert f["observables/kinetic_energy/value"].shape == (n_frames,)
        prm = f["parameters"].attrs
        for key in ("kappa_loading", "kappa_unloading", "collision_time", "dt", "n_particles",
                    "initial_height", "half_width", "aspect_ratio"):
            assert key in prm
        assert prm["kappa_unloading"] == pytest.approx(prm["kappa_loading"] / 0.75 ** 2)
        assert "[column]" in f["parameters/config"][()].decode()
        stripes = f["particles/all/stripe"][()]
        assert set(np.unique(stripes)) == {0, 1, 2}


def test_analyze_plots(tiny_run, tmp_path, capsys):
    assert main(["analyze", str(tiny_run / "tiny.h5"), "--plot", str(tmp_path)]) == 0
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == ["tiny_energies.png", "tiny_snapshots.png"]
    assert all((tmp_path / p).stat().st_size > 10_000 for p in pngs)


def test_existing_run_is_not_overwritten(tiny_run, capsys):
    before = (tiny_run / "tiny.h5").read_bytes()
    assert main(["collapse", str(tiny_run / "tiny.toml"), "--quiet"]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert (tiny_run / "tiny.h5").read_bytes() == before


def test_changed_config_is_not_run_from_a_stale_prepared_column(tiny_run, tmp_path, capsys):
    text = (tiny_run / "tiny.toml").read_text().replace("friction = 0.5", "friction = 0.3")
    text = text.replace('output = "tiny.h5"', f'output = "{tiny_run / "tiny.h5"}"')
    cfg = tiny_run / "changed.toml"
    cfg.write_text(text)
    assert main(["collapse", str(cfg), "--quiet", "--overwrite"]) == 2
    assert "material.friction" in capsys.readouterr().err
