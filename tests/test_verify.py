"""The verification cases (granucol verify) pass, through the pytest suite and the CLI."""
import functools
import json

import pytest

from granucol.checks import verify
from granucol.cli import main


@functools.lru_cache(maxsize=None)
def _gas_errors():
    return verify.gas_errors()


@pytest.fixture
def gas_errors(monkeypatch):
    """Case 7's sweep (8 gases at 4 time steps, a long case) runs once for the module, when
    first asked for: the case's test and the command line's JSON and figure test share it."""
    monkeypatch.setitem(verify.SWEEPS, "gas", _gas_errors)


@pytest.mark.parametrize("case", list(verify.CASES))
def test_verification_case_passes(case, gas_errors):
    checks, _ = verify.run_all([case])
    assert checks
    failed = [(c.name, c.quantity, c.measured, c.expected, c.rel_error, c.tolerance)
              for c in checks if not c.passed]
    assert not failed


def test_check_fails_outside_tolerance():
    assert not verify.Check("x", "q", 1.01, 1.0, 1e-3).passed
    assert verify.Check("x", "q", 1.0005, 1.0, 1e-3).passed
    assert not verify.Check("x", "q", float("nan"), 1.0, 1e-3).passed
    assert verify.Check("x", "q", 1e-13, 0.0, 1e-12, scale=1.0).passed


def test_lever_arm_moment_matches_the_impact_integral():
    # at eps = 1 the contact is a half sine of length pi/w: integral of kL delta^2 = kL dm^2 pi/(2 w)
    m, kl, v = 1.0, 1e4, 2.0
    dm, w = v * (m / kl) ** 0.5, (kl / m) ** 0.5
    assert verify.lever_arm_moment(v, m, kl, kl) == pytest.approx(kl * dm ** 2 * 3.141592653589793 / (2 * w))


def test_cli_verify_json_and_plots(tmp_path, capsys, gas_errors):
    rc = main(["verify", "--json", "--case", "elastic", "--case", "gas", "--plot", str(tmp_path)])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["passed"] is True
    row = doc["cases"][0]
    for key in ("name", "quantity", "measured", "expected", "rel_error", "tolerance", "passed",
                "inputs"):
        assert key in row
    assert [p.split("/")[-1] for p in doc["figures"]] == ["verify_gas_energy.png"]


def test_cli_verify_unknown_case_is_an_input_error(capsys):
    assert main(["verify", "--case", "nonsense"]) == 2
    assert "nonsense" in capsys.readouterr().err
