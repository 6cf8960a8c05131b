"""granucol plot and granucol movie on the tiny run: formats, colours, times, fallback."""
import numpy as np
import pytest
from PIL import Image

from granucol.analysis import movie
from granucol.analysis import plotting
from granucol.cli import main
from granucol.io.runfile import RunFile
from granucol.study import sweep


def _share(png, colour, tol=12):
    """Fraction of the pixels of a PNG within tol of an RGB colour given as '#rrggbb'."""
    rgb = np.asarray(Image.open(png).convert("RGB")).astype(int)
    target = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    return float(np.mean(np.all(np.abs(rgb - target) <= tol, axis=-1)))


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".pdf", b"%PDF"),
                                           (".svg", b"<?xml")])
def test_plot_format_follows_the_suffix(tiny_run, tmp_path, capsys, suffix, magic):
    out = tmp_path / f"fig{suffix}"
    assert main(["plot", str(tiny_run / "tiny.h5"), "--times", "0,10,80", "-o", str(out)]) == 0
    assert out.read_bytes()[:len(magic)] == magic
    cap = capsys.readouterr()
    assert f"figure: {out}" in cap.out
    assert "t* = 80 is outside the stored frames" in cap.err   # the run ends by run.max_time = 60


def test_plot_draws_stripes_floor_and_true_radii(tiny_run, tmp_path, capsys):
    out = tmp_path / "stripes.png"
    assert main(["plot", str(tiny_run / "tiny.h5"), "--times", "0", "-o", str(out), "--dpi", "60"]) == 0
    a, b = (_share(out, c) for c in plotting.STRIPE_COLOURS)
    assert a > 0.02 and b > 0.01               # both stripe colours are there
    assert _share(out, "#8c8c8c") > 0.005      # the grey floor band (FLOOR_COLOUR 0.55)
    # the disks are circles in data units (R0) of their true diameters, at their centres
    import matplotlib.pyplot as plt
    with RunFile(tiny_run / "tiny.h5") as run:
        fr = run.frame(0)
        r0 = float(run.parameters["half_width"])
    fig, ax = plt.subplots()
    coll = plotting.draw_disks(ax, fr["pos"], fr["radius"], fr["stripe"], r0)
    np.testing.assert_allclose(coll.get_offsets(), fr["pos"] / r0)
    # a disk of radius r drawn in units of R0 covers the same area fraction as r/R0 implies
    ax.set_xlim(-2, 2)
    ax.set_ylim(0, 4)
    ax.set_aspect("equal")
    fig.set_size_inches(4, 4)
    fig.subplots_adjust(0, 0, 1, 1)
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)
    plt.close(fig)
    painted = np.mean(np.any(np.abs(img - 255) > 30, axis=-1))
    inside = (np.abs(fr["pos"][:, 0] / r0) < 2) & (fr["pos"][:, 1] / r0 < 4)
    expected = np.sum(np.pi * (fr["radius"][inside] / r0) ** 2) / 16.0
    assert painted == pytest.approx(expected, rel=0.1)


@pytest.mark.parametrize("color", ["speed", "rotation"])
def test_plot_colour_modes_have_a_colour_bar(tiny_run, tmp_path, capsys, color):
    out = tmp_path / f"{color}.png"
    assert main(["plot", str(tiny_run / "tiny.h5"), "--color", color, "--times", "5",
                 "-o", str(out), "--dpi", "60"]) == 0
    assert _share(out, plotting.STRIPE_COLOURS[1]) < 0.001     # no stripe colours
    with RunFile(tiny_run / "tiny.h5") as run:
        frames = [run.frame(i) for i in plotting.frames_at_times(run, [5])]
    colours = plotting.DiskColours(color, frames)
    assert colours.mappable is not None
    rgba = colours(frames[0])
    assert rgba.shape == (120, 4) and len(np.unique(rgba[:, 0])) > 10   # colours vary


def test_plot_rejects_bad_times_and_colours(tiny_run, capsys):
    for bad in (["--times", "a,b"], ["--color", "pink"]):
        with pytest.raises(SystemExit) as exc:
            main(["plot", str(tiny_run / "tiny.h5"), *bad])
        assert exc.value.code == 2


def test_movie_gif_has_one_image_per_frame(tiny_run, tmp_path, capsys):
    out = tmp_path / "m.gif"
    assert main(["movie", str(tiny_run / "tiny.h5"), str(out), "--every", "4", "--width", "400"]) == 0
    assert "Pillow" in capsys.readouterr().out
    with RunFile(tiny_run / "tiny.h5") as run:
        n = len(run.frame_times())
    im = Image.open(out)
    assert im.format == "GIF" and im.size[0] == 400
    assert im.n_frames == len(range(0, n, 4)) + (0 if (n - 1) % 4 == 0 else 1)


def test_movie_mp4_without_ffmpeg_falls_back_to_gif(tiny_run, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(movie, "find_ffmpeg", lambda: None)
    out = tmp_path / "m.mp4"
    assert main(["movie", str(tiny_run / "tiny.h5"), str(out), "--every", "8", "--width", "320"]) == 0
    said = capsys.readouterr().out
    assert "ffmpeg was not found" in said and str(tmp_path / "m.gif") in said
    assert not out.exists() and Image.open(tmp_path / "m.gif").format == "GIF"


@pytest.mark.skipif(movie.find_ffmpeg() is None, reason="no ffmpeg on this machine")
def test_movie_mp4_with_ffmpeg(tiny_run, tmp_path, capsys):
    out = tmp_path / "m.mp4"
    assert main(["movie", str(tiny_run / "tiny.h5"), str(out), "--every", "8", "--width", "320"]) == 0
    assert "ffmpeg" in capsys.readouterr().out
    assert out.read_bytes()[4:8] == b"ftyp"


def test_movie_rejects_unknown_suffix(tiny_run, tmp_path, capsys):
    assert main(["movie", str(tiny_run / "tiny.h5"), str(tmp_path / "m.txt")]) == 2
    assert "unknown movie format" in capsys.readouterr().err


def test_sweep_figure_shows_members_a_log_axis_cannot(monkeypatch, tmp_path):
    """Figure 4 of a sweep: an arrested member with a negative runout is drawn on the axis
    (and counted in the legend), one that did not arrest is a cross, the rest are points."""
    rows = [dict(name=f"a{a}", friction=0.3, aspect_ratio=a, arrested=True, runout=r, final_height=0.5,
                 flat_top=False) for a, r in ((0.3, -0.2), (1.0, 1.5), (3.0, 6.0))]
    rows.append(dict(name="held", friction=0.3, aspect_ratio=0.5, arrested=False, runout=0.4,
                     final_height=0.4, flat_top=False))
    drawn = {}

    def keep(fig, base):
        drawn["lines"] = {ln.get_label(): ln.get_xydata().tolist() for ln in fig.axes[0].get_lines()}
        return []

    monkeypatch.setattr(plotting, "_save", keep)
    plotting.figure_spread(rows, {}, tmp_path / "fig4")
    lines = drawn["lines"]
    assert lines["granucol, μ = 0.3"] == [[1.0, 1.5], [3.0, 6.0]]
    assert [xy[0] for xy in lines["1 at or below zero (on the axis)"]] == [0.3]
    assert lines["not arrested by t* max (left out of the fit)"] == [[0.5, 0.4]]
    plotting.figure_height(rows, sweep.analyse(rows), tmp_path / "fig3")   # the height's fit takes it
    assert drawn["lines"]["μ = 0.3, not arrested by t* max (in the fit)"] == [[0.5, 0.4]]
    assert "not arrested by t* max (left out of the fit)" not in drawn["lines"]


def _kept_figures(monkeypatch):
    """Figures that plotting closes are kept (not closed) for the test to look at."""
    kept = []
    monkeypatch.setattr(plotting.plt, "close", lambda fig=None: kept.append(fig))
    return kept


def test_snapshots_mark_cropped_and_loose_disks_and_draw_hf_rf(tiny_run, tmp_path, monkeypatch):
    from granucol.analysis.deposit import deposit_mask, measure_deposit
    kept = _kept_figures(monkeypatch)
    with RunFile(tiny_run / "tiny.h5") as run:
        last = len(run.frame_times()) - 1
        plotting.figure_snapshots(run, tmp_path / "s.png", [5, last])
        fr, r0 = run.frame(last), float(run.parameters["half_width"])
    ax = kept[-1].axes[1]   # the last frame's panel
    coll = ax.collections[0]
    loose = ~deposit_mask(fr["pos"], fr["radius"], fr["vel"], fr["omega"])
    faces, edges = coll.get_facecolors(), coll.get_edgecolors()
    assert loose.sum() > 0
    assert np.array_equal(faces[:, 3] == 0, loose)            # loose disks hollow ...
    assert np.array_equal(edges[:, 3] > 0, loose)             # ... drawn by their outline
    dep = measure_deposit(fr["pos"], fr["radius"], fr["vel"], fr["omega"], fr["mass"])
    lines = {ln.get_label(): ln.get_xydata() for ln in ax.get_lines()}
    hf = lines[f"H_f = {dep.height / r0:.2f} R0"]
    assert np.allclose(hf[:, 1], dep.height / r0)
    rf = [ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_label().startswith("R_f = ")]
    assert sorted(rf) == pytest.approx([-dep.spread_left / r0, dep.spread_right / r0])
    # every disk wholly outside the view is marked on the edge, with a count
    (x0, x1), (_, y1) = ax.get_xlim(), ax.get_ylim()
    x, r = fr["pos"][:, 0] / r0, fr["radius"] / r0
    out_right, out_left = int((x - r > x1).sum()), int((x + r < x0).sum())
    assert out_right + out_left > 0
    marked = {ln.get_label(): len(ln.get_xdata()) for ln in ax.get_lines() if ln.get_label().startswith("cropped")}
    assert marked.get("cropped right", 0) == out_right and marked.get("cropped left", 0) == out_left
    texts = [t.get_text() for t in ax.texts]
    for k in (out_right, out_left):
        if k:
            assert f"{k} disk{'s' if k > 1 else ''} beyond the frame" in texts
    first = kept[-1].axes[0]   # not the last frame: no H_f, R_f
    assert not [ln for ln in first.get_lines() if ln.get_label().startswith(("H_f", "R_f"))]


def test_energy_legend_covers_no_curve(tiny_run, tmp_path, monkeypatch):
    kept = _kept_figures(monkeypatch)
    with RunFile(tiny_run / "tiny.h5") as run:
        plotting.figure_energies(run, tmp_path / "e.png")
    fig = kept[-1]
    ax = fig.axes[0]
    fig.canvas.draw()
    box = ax.get_legend().get_window_extent()
    for ln in ax.get_lines():
        pts = ax.transData.transform(ln.get_xydata())
        inside = (pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)
        assert not inside.any(), ln.get_label()


def _sweep_rows():
    return [dict(name=f"a{a}", friction=mu, aspect_ratio=a, arrested=True, runout=1.2 * a ** 1.2,
                 final_height=min(a, 0.5 * a ** 0.3), flat_top=a < 0.5)
            for mu in (0.3, 0.57) for a in (0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0)]


@pytest.fixture(scope="module")
def sweep_fits():
    """_sweep_rows() and their fits (bootstrapped, the slow part), once for both figures."""
    from granucol.study import sweep
    rows = _sweep_rows()
    return rows, sweep.analyse(rows)


@pytest.mark.parametrize("which", ["height", "spread"])
def test_sweep_figures_span_the_data_and_draw_the_fits(monkeypatch, tmp_path, which, sweep_fits):
    rows, fits = sweep_fits
    kept = _kept_figures(monkeypatch)
    getattr(plotting, f"figure_{which}")(rows, fits, tmp_path / which)
    ax = kept[-1].axes[0]
    lo, hi = ax.get_xlim()
    assert 0.2 < lo < 0.3 and 3.0 < hi < 4.0   # the members' a = 0.3 .. 3, not the laws' 15
    for ln in ax.get_lines():
        xs = np.asarray(ln.get_xdata(), float)
        if xs.size:
            assert xs.min() >= lo * (1 - 1e-9) and xs.max() <= hi * (1 + 1e-9), ln.get_label()
    labels = {ln.get_label(): ln for ln in ax.get_lines()}
    for key in ("0.3", "0.57"):
        if which == "spread":
            rf = fits[key]["runout_fit"]
            ln = labels[f"fit μ = {key}: runout ∝ a^{rf['b']:.2f}"]
            x, y = ln.get_xdata(), ln.get_ydata()
            assert np.allclose(y, rf["c"] * x ** rf["b"]) and x.min() >= rf["a_min"]
        else:
            assert any(lb.startswith(f"fit μ = {key}: a_crit") for lb in labels)
