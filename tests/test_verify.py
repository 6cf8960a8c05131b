"""The verification cases (granucol verify) pass, through the pytest suite and the CLI."""
import functools
import json
from pathlib import Path

import pytest

from granucol.checks import registry, verify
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


def test_cli_verify_help_lists_every_registered_case(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["verify", "--help"])
    assert exit_.value.code == 0
    text = capsys.readouterr().out
    listed = {line.split()[1] for line in text.splitlines()
              if line.strip() and line.split()[0] in {c.number for c in registry.CASES}}
    assert listed == set(verify.CASES) == set(registry.NAMES)


def test_case_names_have_one_style_and_the_old_spellings_still_select_them():
    assert all("_" not in name and name == name.lower() for name in verify.CASES)
    assert registry.canonical("two_supports") == "two-supports" in verify.CASES
    assert registry.canonical("rolling_stop") == "rolling-stop" in verify.CASES
    with pytest.raises(ValueError, match="two_support'"):
        verify.run_all(["two_support"])


def test_cli_verify_prints_a_line_per_case_unless_quiet(capsys):
    assert main(["verify", "--case", "elastic"]) == 0
    out, err = capsys.readouterr()
    (line,) = [ln for ln in err.splitlines() if ln.startswith("[verify]")]
    n = sum(1 for ln in out.splitlines() if ln.startswith("1 elastic impact"))
    assert line.split()[1:3] == ["1", "elastic"] and f"{n} of {n:3d} checks passed" in line
    assert line.endswith(" s")
    assert main(["verify", "--case", "elastic", "--quiet"]) == 0
    assert "[verify]" not in capsys.readouterr().err


def test_readme_numbers_every_case_without_a_gap():
    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = text.split("## Verification", 1)[1].split("\n## ", 1)[0]
    numbers = [int(line.split(".", 1)[0]) for line in section.splitlines() if line[:1].isdigit()]
    assert numbers == list(range(1, len(numbers) + 1))
    assert {c.number for c in registry.CASES} <= {str(n) for n in numbers} | {"2b"}
    for name in verify.CASES:
        assert f"`{name}`" in section
