"""Shared helpers: small scenes built directly in internal units (d, m, sqrt(d/g))."""
import numpy as np
import pytest

from granucol.checks.verify import scene_parameters

KL = 6.91e5


def params(eps=0.75, mu=0.5, mu_wall=None, kl=KL, dt_fraction=1 / 50, m_eff=0.5,
           gravity=1.0, skin=0.3, kt_ratio=2 / 7, integrator="verlet"):
    """ModelParameters for hand-built scenes; dt = dt_fraction * t_c(m_eff)."""
    return scene_parameters(eps=eps, mu=mu, mu_wall=mu_wall, kl=kl, m_eff=m_eff,
                            dt_fraction=dt_fraction, gravity=gravity, kt_ratio=kt_ratio, skin=skin,
                            integrator=integrator)


def jammed_box(n=40, seed=3, half_width=3.0):
    """Disks in a narrow box, placed with overlaps and random velocities and spins, so that
    many contacts load, unload, slide and open within a few hundred steps."""
    rng = np.random.default_rng(seed)
    radius = 0.5 * (1.0 + 0.1 * (2 * rng.random(n) - 1))
    cols = 5
    x = -half_width + 0.5 + (np.arange(n) % cols) * 1.2 + 0.05 * rng.standard_normal(n)
    y = 0.5 + (np.arange(n) // cols) * 0.995 + 0.05 * rng.standard_normal(n)
    vel = 0.3 * rng.standard_normal((n, 2))
    omega = 0.5 * rng.standard_normal(n)
    return np.column_stack([x, y]), vel, omega, radius


def contact_rows(sim):
    """A Simulation's live disk-disk contacts as (keys, xi, delta_max) (the default model's
    columns, in the order the tests' recorded hashes take them)."""
    keys, cols = sim.contact_history()
    return keys, cols["xi"], cols["delta_max"]


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """A folder with a tiny column prepared and collapsed once through the command line
    (tiny.toml, tiny_prepared.h5, tiny.h5), run with --verbose; what it printed on stderr (not a
    terminal) is in stderr.txt."""
    import contextlib
    import io

    from granucol.cli import main
    d = tmp_path_factory.mktemp("run")
    cfg = d / "tiny.toml"
    cfg.write_text(TINY_TOML)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["collapse", str(cfg), "--verbose"]) == 0   # prepares the column itself
    (d / "stderr.txt").write_text(err.getvalue())
    return d


@pytest.fixture(scope="session")
def survival_run(tmp_path_factory):
    """A folder with the run-survival tests' column (runhelp.survival_toml: tiny.toml with a
    checkpoint every 2 t*) prepared and collapsed once, uninterrupted, in process: the
    reference the resumed runs must equal bit for bit. Tests only read or copy it."""
    from granucol.cli import main
    from runhelp import survival_toml
    d = tmp_path_factory.mktemp("survival")
    (d / "tiny.toml").write_text(survival_toml())
    assert main(["collapse", str(d / "tiny.toml"), "--quiet"]) == 0
    assert sorted(x.name for x in d.iterdir()) == ["tiny.h5", "tiny.toml", "tiny_prepared.h5"]
    return d


@pytest.fixture
def tiny_config(tmp_path):
    """Write a small, fast config (120 disks, a = 2) and return its path."""
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_TOML)
    return path


TINY_TOML = """
[material]
restitution = 0.75
friction = 0.5

[contact]
stiffness = 1.0e5

[column]
aspect_ratio = 2.0
n_particles = 120
stripes = 3

[prepare]
max_time = 60.0
rest_kinetic_energy = 1e-5

[run]
seed = 12
output = "tiny.h5"
dt_fraction = 0.05
max_time = 60.0
output_interval = 1.0
arrest_window = 1.0
arrest_min_deposit = 0.25
# 120 disks: about half of its pile keeps moving for hundreds of t*; the flank test is off
arrest_max_creeping = 1.0
"""
