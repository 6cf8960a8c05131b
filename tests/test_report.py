"""What the report adds for a researcher: the largest overlaps, warnings that say what to do,
the deposit's profile h(x) and mask, and H_f, R_f in granucol info."""
import csv
import json

import numpy as np
import pytest

from granucol.analysis import deposit as analysis
from granucol.analysis.deposit import Deposit, deposit_warnings, final_deposit
from granucol.cli import main
from granucol.io.runfile import RunFile


def test_largest_overlaps_reported(tiny_run, tmp_path, capsys):
    assert main(["analyze", str(tiny_run / "tiny.h5"), "--json", "--csv", str(tmp_path / "r.csv")]) == 0
    rep = json.loads(capsys.readouterr().out)
    with RunFile(tiny_run / "tiny.h5") as run:
        attrs, st = run.attrs, run.state()
    # the run's peak, sampled after every batch of steps, is at least what the end holds
    assert rep["max_overlap"] == attrs["max_overlap"] > 0
    assert 0 < rep["max_overlap_radius"] < 0.2
    assert rep["max_overlap"] == pytest.approx(rep["max_overlap_radius"] * 0.5, rel=0.11)
    final = max(st.contact_history["delta_max"].max(), st.wall_history["delta_max"].max())
    assert rep["max_overlap_final"] == final and 0 < final <= rep["max_overlap"] * (1 + 1e-12)
    with open(tmp_path / "r.csv", newline="") as f:
        row = next(csv.DictReader(f))
    assert float(row["max_overlap"]) == rep["max_overlap"]
    assert main(["analyze", str(tiny_run / "tiny.h5")]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("largest overlap"))
    assert line.endswith(f"{rep['max_overlap']:.3g} ({rep['max_overlap_radius']:.3g} of the smaller radius) / "
                         f"{rep['max_overlap_final']:.3g}")
    log = "\n".join(RunFile(tiny_run / "tiny.h5").log())
    assert f"largest overlap {rep['max_overlap']:.3g} d" in log


def test_warnings_in_report_log_and_csv(tiny_run, tmp_path, capsys):
    assert main(["analyze", str(tiny_run / "tiny.h5"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    n_loose = rep["loose_particles"]
    assert n_loose > 0.1 * 120   # a 120-disk column loses many
    loose = [w for w in rep["warnings"] if "loose" in w]
    assert len(loose) == 1 and f"{n_loose} of 120 disks" in loose[0] and "use more disks" in loose[0]
    assert main(["analyze", str(tiny_run / "tiny.h5")]) == 0
    assert f"warning: {loose[0]}" in capsys.readouterr().out
    with RunFile(tiny_run / "tiny.h5") as run:
        log = run.log()
    assert any("warning:" in line and f"{n_loose} of 120 disks" in line for line in log)
    assert "warning:" in (tiny_run / "stderr.txt").read_text()


def test_deposit_warnings_say_what_to_do():
    narrow = Deposit(height=3.0, spread=4.0, spread_left=4.0, spread_right=4.0, n_deposit=950,
                     n_loose=50, kinetic_per_disk=0.0)
    (w,) = deposit_warnings(narrow, 1000, 5.0, "r.h5")
    assert w.startswith("r.h5: the deposit (R_f = 0.80 R0) is narrower than the column") and "use a wider column" in w
    fine = Deposit(3.0, 8.0, 8.0, 8.0, 950, 50, 0.0)
    assert deposit_warnings(fine, 1000, 5.0) == []
    many = Deposit(3.0, 8.0, 8.0, 8.0, 800, 200, 0.0)
    (w,) = deposit_warnings(many, 1000, 5.0)
    assert "200 of 1000 disks (20%) are loose" in w
    none = Deposit(*[float("nan")] * 4, 0, 1000, float("nan"))
    (w,) = deposit_warnings(none, 1000, 5.0)
    assert "no deposit" in w and "column.n_particles" in w


def test_profile_and_mask(tiny_run, tmp_path, capsys):
    prof, disks = tmp_path / "p.csv", tmp_path / "d.csv"
    assert main(["analyze", str(tiny_run / "tiny.h5"), "--json", "--profile", str(prof),
                 "--deposit", str(disks)]) == 0
    rep = json.loads(capsys.readouterr().out)
    r0 = rep["half_width"]
    with open(prof, newline="") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    x = np.array([r["x_d"] for r in rows])
    h = np.array([r["h_d"] for r in rows])
    assert np.allclose(np.diff(x), analysis.PROFILE_STEP)
    assert x[0] == pytest.approx(-rep["final_spread_left"] * r0, abs=1e-9)
    assert x[-1] == pytest.approx(rep["final_spread_right"] * r0, abs=analysis.PROFILE_STEP)
    assert np.allclose([r["h_R0"] for r in rows], h / r0)
    with RunFile(tiny_run / "tiny.h5") as run:
        dep = final_deposit(run)
    m = dep["mask"]
    px, py, pr = dep["pos"][m, 0], dep["pos"][m, 1], dep["radius"][m]
    # every deposit disk's top is on or under the surface at the sample nearest to it, and the
    # surface is nowhere above the highest top
    half = analysis.PROFILE_STEP / 2
    near = np.abs(x[:, None] - px[None, :]).argmin(axis=0)
    assert (h[near] >= py + np.sqrt(pr ** 2 - half ** 2) - 1e-12).all()
    assert h.max() <= (py + pr).max() + 1e-12 and (h >= 0).all()
    # H_f is the top of a deposit disk within 1 d of the axis (or, when none is, of the one
    # nearest to it): the surface reaches it over that disk's footprint
    ax = np.abs(px) < analysis.CENTRE_HALF_WIDTH
    if not ax.any():
        ax = np.abs(px) == np.abs(px).min()
    lo, hi = (px[ax] - pr[ax]).min(), (px[ax] + pr[ax]).max()
    centre = (x >= lo - half) & (x <= hi + half)
    assert h[centre].max() >= rep["final_height"] * r0 - (0.55 - np.sqrt(0.55 ** 2 - half ** 2)) - 1e-12
    with open(disks, newline="") as f:
        drows = list(csv.DictReader(f))
    assert len(drows) == 120
    assert sum(int(r["in_deposit"]) for r in drows) == 120 - rep["loose_particles"]
    assert [bool(int(r["in_deposit"])) for r in drows] == list(dep["mask"])
    assert main(["analyze", str(tiny_run / "tiny.h5"), "--profile", "-"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "x_d,h_d,x_R0,h_R0" and len(out) == len(rows) + 1


def test_info_gives_the_deposit(tiny_run, capsys):
    assert main(["analyze", str(tiny_run / "tiny.h5"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert main(["info", str(tiny_run / "tiny.h5")]) == 0
    out = capsys.readouterr().out
    assert (f"H_f/R0 = {rep['final_height']:.3f}, R_f/R0 = {rep['final_spread']:.3f}, "
            f"{rep['loose_particles']} loose disks; largest overlap {rep['max_overlap']:.3g} d") in out
