"""analysis/structure.py: the measures a preparation is checked by."""
import numpy as np
import pytest

from granucol.analysis import structure
from granucol.cli import main

COLUMN = """
[material]
restitution = 0.75
friction = 0.5
wall_friction = {wall_friction}

[contact]
stiffness = 1.0e5

[column]
aspect_ratio = 4.0
n_particles = 300

[prepare]
max_time = 80.0

[run]
seed = 3
output = "col.h5"
dt_fraction = 0.1
"""


@pytest.fixture(scope="module")
def columns(tmp_path_factory):
    """Two columns of 300 disks prepared to rest, between frictionless and frictional walls."""
    out = {}
    for wf in (0.0, 0.5):
        d = tmp_path_factory.mktemp(f"wall{wf:g}")
        (d / "col.toml").write_text(COLUMN.format(wall_friction=wf))
        assert main(["prepare", str(d / "col.toml"), "-q"]) == 0
        out[wf] = structure.structure_of(d / "col_prepared.h5")
    return out


def test_frictionless_walls_carry_no_weight(columns):
    """Frictionless walls carry no share of the weight above any cut."""
    s = columns[0.0]
    for q in structure.LOAD_CUTS:
        assert abs(s[f"wall_share_{q:g}"]) < 1e-9, q


def test_frictional_walls_carry_some(columns):
    """Frictional walls carry a share of the weight, the larger the deeper the cut (Janssen),
    and the packing is a dense random one: packing fraction and contacts in the ranges of 2D
    polydisperse frictional disks."""
    s = columns[0.5]
    assert 0.02 < s["wall_share_0.1"] < 0.5
    assert s["wall_share_0.1"] > s["wall_share_0.75"]
    assert 0.78 < s["packing_fraction"] < 0.86
    assert 3.0 < s["contacts_per_disk"] < 4.0
    assert s["n_band"] > 100


def test_load_through_counts_each_side():
    """A stack of two disks: the lower pushes the upper up with its weight; a cut between them
    sees it whichever disk is listed first, and a cut below both sees none."""
    y = np.array([0.5, 1.5])
    mass = np.array([1.0, 1.0])
    # the contact listed as (lower, upper): the force on the upper is +1 m g
    assert structure.load_through(1.0, y, mass, np.array([0]), np.array([1]), np.array([1.0])) == (1.0, 1.0)
    # listed as (upper, lower): the force on the lower is -1, so on the upper +1
    assert structure.load_through(1.0, y, mass, np.array([1]), np.array([0]), np.array([-1.0])) == (1.0, 1.0)
    assert structure.load_through(0.2, y, mass, np.array([0]), np.array([1]), np.array([1.0])) == (0.0, 2.0)

