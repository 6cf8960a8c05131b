"""Where a run's wall time goes: a breakdown at call granularity, as LAMMPS ends a run with.

A ``Timer`` adds up wall seconds per section around the calls of one stage (a few clock reads
per batch of steps and per rebuild: well under 1 % of a run). The pair forces, the gather and
the integration are one compiled loop (kernels/step.py ``advance``) and are timed together as
"steps"; ``granucol bench`` splits them. The first call of each kernel includes its
compilation or its load from the numba cache. What no section covers (the stage's own
bookkeeping between calls) is "other": the wall time of the stage less the sections.
"""
from __future__ import annotations

import time

# section -> what it times, in the order of the table
SECTIONS = {
    "steps": "steps: pair forces, gather, integration",
    "rebuild": "neighbour-list rebuilds",
    "history": "contact history carried over",
    "energy": "stored energy after each batch",
    "slots": "state copied to and from the kernels",
    "guard": "blow-up checks",
    "checks": "rest/arrest checks",
    "frames": "frames written",
    "checkpoints": "checkpoints written",
    "progress": "progress display",
    "final": "last frame and the final deposit measured",
}


class Timer:
    """Wall seconds and call counts per section (SECTIONS) of one stage."""

    clock = staticmethod(time.perf_counter)

    def __init__(self):
        self.seconds = dict.fromkeys(SECTIONS, 0.0)
        self.calls = dict.fromkeys(SECTIONS, 0)

    def add(self, section: str, seconds: float):
        self.seconds[section] += seconds
        self.calls[section] += 1

    def section(self, name: str):
        """A context manager timing one call of ``name``."""
        return _Section(self, name)

    def merge(self, record: dict):
        """Add the sections of an earlier process's record (``as_record``) of the same run."""
        for name in SECTIONS:
            self.seconds[name] += float(record.get("seconds", {}).get(name, 0.0))
            self.calls[name] += int(record.get("calls", {}).get(name, 0))

    def as_record(self) -> dict:
        return {"seconds": dict(self.seconds), "calls": dict(self.calls)}


class _Section:
    __slots__ = ("timer", "name", "t0")

    def __init__(self, timer: Timer, name: str):
        self.timer, self.name = timer, name

    def __enter__(self):
        self.t0 = self.timer.clock()

    def __exit__(self, *exc):
        self.timer.add(self.name, self.timer.clock() - self.t0)


def breakdown(record: dict, wall_seconds: float, steps: int, n_particles: int, rebuilds: int) -> dict:
    """The flat breakdown stored in a run file (``timing``) and reported: seconds per section,
    'other' (wall less the sections), 'wall', rebuild count and mean cost, and the rate."""
    seconds = {name: float(record["seconds"].get(name, 0.0)) for name in SECTIONS}
    out = dict(seconds)
    out["other"] = max(wall_seconds - sum(seconds.values()), 0.0)
    out["wall"] = float(wall_seconds)
    out["rebuilds"] = int(rebuilds)
    out["rebuild_ms"] = 1e3 * (seconds["rebuild"] + seconds["history"]) / rebuilds if rebuilds else 0.0
    out["steps_done"] = int(steps)
    out["particle_steps_per_second"] = steps * n_particles / wall_seconds if wall_seconds > 0 else 0.0
    out["particle_steps_per_second_in_steps"] = \
        steps * n_particles / seconds["steps"] if seconds["steps"] > 0 else 0.0
    # the run's rate against its kernels' own: the steps' share of the wall time
    out["kernel_rate_fraction"] = seconds["steps"] / wall_seconds if wall_seconds > 0 else 0.0
    return out


def summary_line(t: dict) -> str:
    """The breakdown in one line: the rate and the four largest shares."""
    wall = t["wall"] or 1.0
    names = sorted([n for n in SECTIONS if t.get(n, 0.0) > 0.0] + ["other"], key=lambda n: -t[n])[:4]
    return (f"{t['wall']:.1f} s, {t['particle_steps_per_second']:.3g} particle-steps/s; "
            + ", ".join(f"{n} {100 * t[n] / wall:.0f} %" for n in names)
            + f"; {t['rebuilds']} rebuilds of {t['rebuild_ms']:.3g} ms")


def format_breakdown(t: dict) -> list:
    """The breakdown as a short table (lines), the largest sections first."""
    wall = t["wall"] or 1.0
    names = sorted([n for n in SECTIONS if t.get(n, 0.0) > 0.0] + ["other"], key=lambda n: -t[n])
    width = max(len(SECTIONS.get(n, "other (between calls)")) for n in names)
    lines = [f"time: {t['wall']:.1f} s wall, {t['steps_done']} steps, "
             f"{t['particle_steps_per_second']:.3g} particle-steps/s "
             f"({t['particle_steps_per_second_in_steps']:.3g} within the steps: the run at "
             f"{t.get('kernel_rate_fraction', 0.0):.2f} of its kernels' rate)"]
    for n in names:
        what = SECTIONS.get(n, "other (between calls)")
        extra = f"  ({t['rebuilds']} rebuilds, {t['rebuild_ms']:.3g} ms each with the history)" \
            if n == "rebuild" and t["rebuilds"] else ""
        lines.append(f"  {what:<{width}}  {t[n]:8.2f} s  {100 * t[n] / wall:5.1f} %{extra}")
    return lines
