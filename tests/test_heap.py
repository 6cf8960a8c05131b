"""The heap (issue 14 part 3; pytest -m slow): the flank angle of the deposit of a wide short
column (a = 0.5, N = 1500, flat floor, seed 1: members of configs/contact_properties/heap.toml
at the recommended speed settings) against the sliding friction mu and the rolling friction
mu_r, and one member of heap_glued.toml (the same column on the glued floor). Six runs of about
20-40 s each on 2 cores.

Every heap arrests but those on the flat floor without rolling resistance, whose flanks keep
losing disks that roll away (the arrest waits for the deposit's members to stop changing over
three check intervals): those end arrested or say why not. Asserted, with numbers from the sweep (docs/contact_properties/heap.csv; docs/contact_properties.md,
"Angle of repose of a heap"): the angle grows with mu_r and with mu; at mu_r = 0 on the flat
floor disks roll away and the flanks are low, and the glued floor, which stops them, raises
them; and the angle at (mu = 0.57, mu_r = 0.2) is the
table's two-seed mean within a tolerance from the seed scatter measured there.
"""
import math
from pathlib import Path

import pytest

import granucol
from granucol.study.sweep import load_sweep

pytestmark = pytest.mark.slow

CONFIGS = Path(__file__).resolve().parent.parent / "configs" / "contact_properties"
HEAP, HEAP_GLUED = CONFIGS / "heap.toml", CONFIGS / "heap_glued.toml"
# docs/contact_properties/heap.csv, flat floor, a = 0.5: the two-seed mean flank angle (deg) at
# mu = 0.57, mu_r = 0.2, and the seed-to-seed sd of one run's mean angle pooled over the ten
# (mu, mu_r) settings there (studies/heap_table.py). A single run differs from a two-seed mean
# with sd SEED_SD * sqrt(1 + 1/2) = 1.07 deg; the tolerance is three of those.
MEAN_057_02 = 19.80
SEED_SD = 0.87
TOLERANCE = 3.0 * SEED_SD * math.sqrt(1.5)   # 3.2 deg
LOW = 13.0   # deg: mu_r = 0, either mu: the table's 8.2 and 11.2 plus two seed sd


@pytest.fixture(scope="module")
def heaps(tmp_path_factory):
    """{(mu, mu_r): report} of heap.toml's members seed 1, a = 0.5, run here from their own
    config text (so the settings are the table's); ("glued", mu, mu_r) for heap_glued.toml's."""
    d = tmp_path_factory.mktemp("heap")
    out = {}
    runs = [(HEAP, (mu, mu_r)) for mu, mu_r in ((0.57, 0.0), (0.57, 0.1), (0.57, 0.2), (0.3, 0.0), (0.3, 0.2))]
    runs.append((HEAP_GLUED, ("glued", 0.57, 0.0)))
    for sweep_file, key in runs:
        mu, mu_r = key[-2:]
        want = {"run.seed": 1, "material.friction": mu, "contact.rolling_friction": mu_r,
                "column.aspect_ratio": 0.5}
        (member,) = [m for m in load_sweep(sweep_file).members
                     if all(m.values.get(k, v) == v for k, v in want.items())]
        cfg = d / sweep_file.stem / f"{member.name}.toml"
        cfg.parent.mkdir(exist_ok=True)
        cfg.write_text(member.text)
        granucol.collapse(granucol.load_config(cfg), quiet=True)
        with granucol.open_run(cfg.with_suffix(".h5")) as run:
            out[key] = run.report()
    return out


def angle(rep):
    return rep["flank_angle_deg"]["mean"]


def test_heaps_arrest_with_both_flanks_measured(heaps):
    for key, rep in heaps.items():
        rolls_off = key[-1] == 0.0 and key[0] != "glued"
        if rolls_off:   # flat floor, mu_r = 0: disks keep rolling off the flank; said if not arrested
            assert rep["arrested"] or any("not arrested" in w or "creeping" in w for w in rep["warnings"]), key
        else:
            assert rep["arrested"], key
        f = rep["flank_angle_deg"]
        assert f["left"] > 0 and f["right"] > 0, key
        # the flanks are the failed edges of a column of H0 = 0.5 R0 = 19.5 d
        assert 14.0 < rep["heap_height"] * rep["half_width"] < 22.0, key


def test_angle_grows_with_rolling_friction(heaps):
    a = [angle(heaps[(0.57, m)]) for m in (0.0, 0.1, 0.2)]
    assert a[0] < a[1] < a[2], a
    assert angle(heaps[(0.3, 0.2)]) > angle(heaps[(0.3, 0.0)]) + 5.0   # table: 17.0 against 8.2


def test_angle_grows_with_sliding_friction(heaps):
    for mu_r in (0.0, 0.2):   # table: 8.2 -> 11.2 and 17.0 -> 19.8 deg
        assert angle(heaps[(0.57, mu_r)]) > angle(heaps[(0.3, mu_r)]), mu_r


def test_free_rolling_leaves_low_flanks_and_rollers(heaps):
    """mu_r = 0 on the flat floor: disks roll off the flanks and away (the table's 81-157 loose
    disks, against 15-25 at mu_r = 0.2), and the flanks stay low."""
    for mu in (0.3, 0.57):
        free, held = heaps[(mu, 0.0)], heaps[(mu, 0.2)]
        assert angle(free) < LOW, mu
        assert free["loose_particles"] > 2 * held["loose_particles"], mu
        assert free["loose_particles"] >= 50, mu


def test_the_glued_floor_stops_the_rollers_and_steepens_the_flanks(heaps):
    """mu = 0.57, mu_r = 0: the table's 15.8 deg and 14 loose disks on the glued floor against
    11.2 deg and 81 on the flat one (single runs scatter by 1.55 and 0.87 deg there)."""
    flat, glued = heaps[(0.57, 0.0)], heaps[("glued", 0.57, 0.0)]
    assert glued["floor"] == "glued" and flat.get("floor", "flat") == "flat"
    assert angle(glued) > angle(flat) + 1.5
    assert glued["loose_particles"] < flat["loose_particles"] / 2


def test_angle_matches_the_table_within_the_seed_scatter(heaps):
    assert abs(angle(heaps[(0.57, 0.2)]) - MEAN_057_02) < TOLERANCE
