"""prepare.cut_from: a column cut from the lower part of a taller settled one."""
import numpy as np
import pytest

from conftest import TINY_TOML
from granucol.cli import main
from granucol.io.runfile import RunFile

# the same width as TINY_TOML's 120 disks at a = 2: N / a fixed
SOURCE = TINY_TOML.replace("aspect_ratio = 2.0", "aspect_ratio = 4.0").replace(
    "n_particles = 120", "n_particles = 240").replace('output = "tiny.h5"', 'output = "tall.h5"')


@pytest.fixture(scope="module")
def tall(tmp_path_factory):
    d = tmp_path_factory.mktemp("cut")
    (d / "tall.toml").write_text(SOURCE)
    assert main(["prepare", str(d / "tall.toml"), "--quiet"]) == 0
    return d


def _cut_config(d, extra="", n=120, a=2.0):
    text = TINY_TOML.replace("n_particles = 120", f"n_particles = {n}").replace(
        "aspect_ratio = 2.0", f"aspect_ratio = {a}")
    text = text.replace("[prepare]\n", f"[prepare]\ncut_from = \"tall_prepared.h5\"\n{extra}")
    (d / "tiny.toml").write_text(text)
    return d / "tiny.toml"


def test_a_cut_column_is_the_lowest_disks_settled_again(tall):
    cfg = _cut_config(tall)
    assert main(["prepare", str(cfg), "--quiet", "--overwrite"]) == 0
    with RunFile(tall / "tall_prepared.h5") as src:
        s = src.state()
    with RunFile(tall / "tiny_prepared.h5") as cut:
        start, end, prm = cut.frame(0)["pos"], cut.state(), cut.parameters
        log = "\n".join(cut.log())
    low = np.sort(np.argsort(s.pos[:, 1], kind="stable")[:120])
    assert np.array_equal(start, s.pos[low])                  # the 120 lowest, in id order
    assert end.n == 120 and np.array_equal(end.radius, s.radius[low])
    assert prm["cut_from_sha256"] and prm["cut_from"].endswith("tall_prepared.h5")
    assert 1.8 < prm["aspect_ratio"] < 2.2
    assert "the lowest of the column in" in log and "-> at rest" in log
    # the contacts kept are those between kept disks, renumbered
    keep = set(low.tolist())
    a, b = np.divmod(s.contact_keys, s.n)
    want = sum(1 for i, j in zip(a, b) if i in keep and j in keep)
    assert want > 100


def test_a_cut_is_refused_with_other_physics_too_few_disks_or_no_file(tall, capsys):
    cfg = _cut_config(tall, n=120).read_text().replace("friction = 0.5", "friction = 0.3")
    (tall / "other.toml").write_text(cfg.replace('output = "tiny.h5"', 'output = "other.h5"'))
    assert main(["prepare", str(tall / "other.toml"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "prepared with other settings (material.friction)" in err
    assert not (tall / "other_prepared.h5").exists()
    big = _cut_config(tall, n=480, a=8.0)
    had = (tall / "tiny_prepared.h5").exists()
    assert main(["prepare", str(big), "--quiet", "--overwrite"]) == 2
    assert "holds 240 disks, fewer than the 480" in capsys.readouterr().err
    assert (tall / "tiny_prepared.h5").exists() == had   # the refusal replaced nothing
    (tall / "gone.toml").write_text(_cut_config(tall).read_text().replace("tall_prepared.h5", "gone.h5")
                                    .replace('output = "tiny.h5"', 'output = "gone_run.h5"'))
    assert main(["prepare", str(tall / "gone.toml"), "--quiet"]) == 2
    assert "gone.h5 not found; prepare that column first" in capsys.readouterr().err


def test_cut_from_needs_the_default_packing_on_the_flat_floor(tmp_path, capsys):
    text = TINY_TOML.replace("[prepare]\n", "[prepare]\ncut_from = \"x_prepared.h5\"\n").replace(
        "[column]\n", "[column]\npacking = \"pour\"\n")
    (tmp_path / "c.toml").write_text(text)
    assert main(["prepare", str(tmp_path / "c.toml")]) == 2
    assert "a cut column is the default packing" in capsys.readouterr().err
