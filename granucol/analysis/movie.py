"""Animation of a run: the disks at their true radii frame by frame, with the time in t*.

MP4 (and other video suffixes) through ffmpeg when it is found (on PATH, or the binary of the
optional imageio-ffmpeg package); otherwise, and for .gif, an animated GIF through Pillow.
"""
from __future__ import annotations

import shutil
from pathlib import Path

from granucol.errors import GranucolError
from granucol.analysis.plotting import DiskColours, draw_disks, draw_floor, draw_glued, plt, view_limits

VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov", ".avi", ".webm")


def find_ffmpeg():
    """Path of an ffmpeg executable, or None."""
    exe = shutil.which("ffmpeg")
    if exe:
        return exe
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except Exception:  # noqa: BLE001 - not installed, or no binary for this platform
        return None


def choose_writer(out: Path, fps: float, ffmpeg=None):
    """(matplotlib writer, path actually written, description) for the output suffix; a video
    suffix without ffmpeg falls back to a GIF beside it."""
    from matplotlib import animation, rcParams
    suffix = out.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps), out, "Pillow (GIF)"
    if suffix not in VIDEO_SUFFIXES:
        raise GranucolError(f"{out}: unknown movie format '{suffix}' (use .mp4 or .gif)")
    if ffmpeg:
        rcParams["animation.ffmpeg_path"] = ffmpeg
        extra = ["-pix_fmt", "yuv420p"] if suffix in (".mp4", ".mov", ".mkv") else []
        return (animation.FFMpegWriter(fps=fps, bitrate=-1, extra_args=extra), out,
                f"ffmpeg ({ffmpeg})")
    return (animation.PillowWriter(fps=fps), out.with_suffix(".gif"),
            "Pillow (GIF): ffmpeg was not found, so a GIF was written instead")


def write_movie(run, out, color: str = "stripe", fps: float = 15.0, every: int = 1,
                width_px: int = 800, ffmpeg="auto"):
    """Animate the frames of a run (every ``every``-th, the last always) into out.

    Returns (path written, description of the writer used). x, y in R0 as in Figure 1;
    colours as in plotting.DiskColours, limits shared by all frames. ffmpeg: 'auto' to look
    for it, None to use Pillow only, or a path.
    """
    from matplotlib.animation import FuncAnimation

    from granucol.io.export import frame_indices
    out = Path(out)
    if fps <= 0:
        raise GranucolError(f"--fps {fps}: must be > 0")
    exe = find_ffmpeg() if ffmpeg == "auto" else ffmpeg
    writer, path, how = choose_writer(out, fps, exe)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise GranucolError(f"{path}: cannot write here ({exc.strerror})") from None
    idx = frame_indices(run, every)
    r0 = float(run.parameters["half_width"])
    frames = [run.frame(i) for i in idx]
    colours = DiskColours(color, frames)
    xmax, ymax = view_limits(run, frames)
    dpi = 100
    width = width_px / dpi
    axes_w = 0.85 * width if colours.mappable is None else 0.7 * width
    height = max(2.0, min(axes_w * (1.1 * ymax) / (2.1 * xmax) + 0.9, 1.5 * width))
    height = 2 * round(height * dpi / 2) / dpi   # even pixel sizes for yuv420p video
    fig, ax = plt.subplots(figsize=(width, height), dpi=dpi, layout="compressed")
    first = frames[0]
    coll = draw_disks(ax, first["pos"], first["radius"], first["stripe"], r0, colours(first))
    draw_glued(ax, run, r0)
    draw_floor(ax, 0.05 * ymax)
    ax.set_xlim(-1.05 * xmax, 1.05 * xmax)
    ax.set_ylim(-0.05 * ymax, 1.05 * ymax)
    ax.set_xlabel("x / R0")
    ax.set_ylabel("y / R0")
    if colours.mappable is not None:
        fig.colorbar(colours.mappable, ax=ax, label=colours.label, shrink=0.8)
    prm = run.parameters
    from granucol.analysis.deposit import title_of
    ax.set_title(title_of(prm), fontsize="small")
    label = ax.text(0.01, 0.95, "", transform=ax.transAxes, va="top", family="monospace")

    def update(k):
        f = frames[k]
        coll.set_offsets(f["pos"] / r0)
        coll.set_facecolors(colours(f))
        label.set_text(f"t* = {f['time']:.1f}")
        return coll, label

    anim = FuncAnimation(fig, update, frames=len(frames), blit=False, repeat=False)
    try:
        anim.save(str(path), writer=writer, dpi=dpi)
    except (OSError, RuntimeError) as exc:
        raise GranucolError(f"{path}: writing the movie with {how} failed ({exc})") from None
    finally:
        plt.close(fig)
    return path, how
