"""The overlaps a run reports include the floor's and the walls', for a law that keeps no
delta_max history (hooke) as for one that does (walton_braun)."""
import json

import numpy as np
import pytest

from granucol.analysis.deposit import final_overlap
from granucol.cli import main
from granucol.core.simulation import wall_overlaps
from granucol.io.runfile import RunFile
from runhelp import survival_toml


@pytest.mark.parametrize("law", ["hooke", "walton_braun"])
def test_reported_overlaps_include_the_floor(tmp_path, capsys, law):
    text = survival_toml("").replace("[contact]", f'[contact]\nnormal = "{law}"')
    (tmp_path / "c.toml").write_text(text)
    assert main(["collapse", str(tmp_path / "c.toml"), "--quiet"]) == 0
    with RunFile(tmp_path / "tiny.h5") as run:
        st = run.state()
        peak = run.attrs["max_overlap"]
    floor_now = float(np.max(st.radius - st.pos[:, 1]))
    assert floor_now > 0                       # the column rests on the floor, overlapping it
    assert final_overlap(st) >= floor_now and peak >= floor_now
    assert main(["analyze", str(tmp_path / "tiny.h5"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["max_overlap_final"] >= floor_now


def test_wall_overlaps_from_the_positions():
    pos = np.array([[0.0, 0.4], [-2.8, 1.0], [2.9, 3.0]])
    radius = np.array([0.5, 0.5, 0.5])
    got = wall_overlaps(pos, radius, True, 3.0)
    assert np.allclose(got, [[0.1, 0, 0], [0, 0.3, 0], [0, 0, 0.4]])
    assert np.allclose(wall_overlaps(pos, radius, False, 3.0)[:, 1:], 0.0)
