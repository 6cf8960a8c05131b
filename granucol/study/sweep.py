"""Sweeps: many columns from one base config, run locally or on a Dask cluster.

A sweep file (TOML) names a base config and the axes to vary::

    [sweep]
    name = "zenit2005"
    base = "base.toml"              # relative to the sweep file
    output = "../../sweep_runs/zenit2005"   # directory of the members and results
    unset = []                      # base keys to drop (e.g. "column.half_width" to vary N)

    [axes]                          # every combination is one member
    "column.aspect_ratio" = [0.2, 0.5, 1.0, 3.0, 10.0]
    "material.friction" = [0.3, 0.57]
    "run.seed" = [1, 2]

    [set]                           # keys set in every member
    "column.half_width" = 18.0

    [[where]]                       # settings that depend on the member, applied after [set]
    match = { "column.aspect_ratio" = [0.2, 0.5] }
    set = { "contact.stiffness" = 6.91e5 }

    [quick]                         # --quick: these replace [axes] / merge over [set]
    output = "../../sweep_runs/zenit2005_quick"
    unset = ["column.half_width"]   # dropped from [set] and the base
    axes = { "column.aspect_ratio" = [0.5, 3.0] }
    set = { "column.n_particles" = 80 }

Each member is an ordinary config <output>/members/<name>.toml (the base's keys with the
overrides) with run file <name>.h5 next to it, named from its varied parameters
(``a0.5_mu0.3_seed1``). Every member is validated before any starts.

Running: each member is one ``python -m granucol.study.sweep member.toml`` process (collapse with
resume, then its report as <name>.json), NUMBA_NUM_THREADS set for it, submitted to a
concurrent.futures executor: a local pool of ``workers`` slots, or a dask.distributed
``Client(scheduler).get_executor()`` -- the same code path. The members' folder must then be
on a filesystem all workers see. A member with a run file is skipped; a killed or failed
member is run again with ``--resume`` (continuing from its checkpoint); a member that fails
writes <name>.failed with why and the others go on.
"""
from __future__ import annotations

import concurrent.futures as cf
import copy
import csv
import io
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from granucol.core.config import TABLES, build_config, tomllib
from granucol.errors import GranucolError, Interrupted, SimulationError
from granucol.core.progress import format_duration

SHORT = {"column.aspect_ratio": "a", "material.friction": "mu", "material.restitution": "eps",
         "column.n_particles": "N", "run.seed": "seed", "column.half_width": "R0",
         "contact.unloading_stiffness": "kU", "contact.stiffness": "kL",
         "material.wall_friction": "muw", "floor.kind": "floor",
         "contact.rolling_friction": "mur", "contact.wall_rolling_friction": "murw",
         "contact.normal": "normal", "contact.tangential": "tangential",
         "column.packing": "packing", "floor.glued_diameter": "dg"}
# how a varied key is written in figure legends, axis labels and the summary table
SYMBOL = {"column.aspect_ratio": "a", "material.friction": "μ", "material.restitution": "ε",
          "column.n_particles": "N", "column.half_width": "R0", "contact.rolling_friction": "μr",
          "contact.wall_rolling_friction": "μr (walls)", "material.wall_friction": "μ (walls)",
          "floor.kind": "floor", "contact.stiffness": "kL*", "contact.unloading_stiffness": "kU*",
          "contact.normal": "normal law", "contact.tangential": "tangential law"}
SEED_KEY, A_KEY = "run.seed", "column.aspect_ratio"
MIN_ASPECT_RATIOS = 3      # the a-fits (a_crit, b, runout exponent) need this many distinct target a
# the quantities the summary table and the axes figure give for each setting (seed means)
# (figure labels in matplotlib's mathtext: a plain "H_f" can lose its underscore on the way)
SUMMARY_QUANTITIES = {"final_height": "$H_f$ / $R_0$", "final_spread": "$R_f$ / $R_0$",
                      "runout": "($R_f$ − $R_0$) / $R_0$", "final_height_surface": "$H_f$ / $R_0$ (surface)",
                      "runout_mass99": "runout, 99 % mass edge", "flank_angle_deg_mean": "deposit flank slope (deg)",
                      "loose_fraction": "loose share of the disks", "arrest_time": "arrest time t*"}
SUMMARY_STATS = ("mean", "ci95", "dof", "sd", "n")   # summary.csv's columns per quantity
SWEEP_KEYS = {"name", "base", "output", "unset", "threads_per_member", "packing"}
TABLE_COLUMNS = ["name", "friction", "restitution", "n_particles", "aspect_ratio",
                 "aspect_ratio_target", "seed", "initial_height", "final_height",
                 "final_spread", "runout", "height_ratio", "flat_top", "loose_particles",
                 "energy_potential", "energy_kinetic", "energy_rotational",
                 "energy_dissipated", "energy_dissipated_direct", "arrested", "arrest_time",
                 "wall_seconds", "prepare_wall_seconds",
                 # the measures that lean less on thresholds (analysis.py), and the end of the run
                 "aspect_ratio_surface", "initial_height_surface", "final_height_surface",
                 "height_ratio_surface", "flat_top_surface", "final_spread_mass99", "runout_mass99",
                 "end_time", "max_overlap",
                 # the deposit's flank slope (deg) and height (R0), analysis.deposit.flank_angles,
                 # also under its name before the rename (flank_angle_deg_*, the same values)
                 "deposit_flank_slope_deg_left", "deposit_flank_slope_deg_right",
                 "deposit_flank_slope_deg_mean",
                 "flank_angle_deg_left", "flank_angle_deg_right", "flank_angle_deg_mean", "heap_height",
                 # a poured heap's angle of repose (deg) and its hold (analysis/repose.py)
                 "repose_angle_deg_left", "repose_angle_deg_right", "repose_angle_deg_mean",
                 "repose_hold_time", "repose_drift_deg", "repose_flank_creep_max",
                 # where the collapse's wall time went (s; core/timing.py) and its rate
                 "timing_steps", "timing_rebuild", "timing_history", "timing_checks",
                 "timing_frames", "timing_checkpoints", "timing_other", "timing_rebuilds",
                 "timing_particle_steps_per_second", "timing_particle_steps_per_second_in_steps",
                 "timing_kernel_rate_fraction",
                 # every option that shapes the physics (analysis.deposit.physics_of), and the flank
                 "physics_wall_friction", "physics_rolling_friction", "physics_wall_rolling_friction",
                 "physics_normal_law", "physics_tangential_law", "physics_floor", "physics_preparation",
                 "creeping_particles"]
FLAT_TOP_TOLERANCE = 1.0   # d: (classic) the centre kept its height when H0 - H_f is below this
FLAT_TOP_FRACTION = 0.1    # (surface) the centre kept its height when it lost less than this of H0
FEW_ASPECT_RATIOS = 6      # a fit of a_crit, b (and c) from fewer distinct a gets a caveat
# The two sets of measures a sweep can be fitted and drawn with: "surface" (one estimator for
# H0 and H_f, the 99 % mass edge, a flat top scaled with H0; the default when every row has
# them) and "classic" (the estimators of the committed paper-settings tables).
MEASURES = {
    "surface": {"a": "aspect_ratio_surface", "height": "final_height_surface",
                "runout": "runout_mass99", "flat_top": "flat_top_surface"},
    "classic": {"a": "aspect_ratio", "height": "final_height", "runout": "runout",
                "flat_top": "flat_top"},
}


def measures_of(rows: list) -> str:
    """'surface' when every row carries those measures (reports from this version), else
    'classic' (reports written before they existed)."""
    return "surface" if rows and all(r.get("final_height_surface") is not None for r in rows) else "classic"


@dataclass
class Member:
    name: str
    values: dict           # varied key -> value
    text: str              # the member's config text
    toml: Path
    run: Path
    n_particles: int = 0   # N of the column (from the geometry), for the time estimate
    dt: float = 1.0        # its time step (t*): a member's cost grows about as N / dt
    model: object = None   # its contact model (kernels.model.ContactModel): its kernels to compile

    @property
    def cost(self) -> float:
        """Disk-steps per t* (N / dt): what the schedule and the time estimate weigh a member
        by, so that a column at the paper's stiffness (a shorter dt) counts for its steps."""
        return max(self.n_particles, 1) / self.dt

    @property
    def report_path(self) -> Path:
        return self.run.with_suffix(".json")

    @property
    def failed_path(self) -> Path:
        return self.run.with_suffix(".failed")

    def trouble(self):
        """Why the member is not finished, one line, or None when it is: its run file is
        whole (every checksum read: the test resume makes, runfile.damage) and its report
        reads as one. "not run yet" when neither file is there; STALE when it ran with
        another config than the sweep file gives now (its results are not this sweep's)."""
        if not self.run.exists():
            return "not run yet"
        if self.stale():
            return STALE
        why = _run_damage(self.run)
        if why:
            return f"{self.run.name} does not pass its checks ({why})"
        if not self.report_path.exists():
            return "no report yet"
        return _report_damage(self)

    def finished(self) -> bool:
        return self.trouble() is None

    def stale(self) -> bool:
        """Its run file is there, but its config file (written when it ran) is not the
        sweep file's now."""
        return self.run.exists() and self.toml.exists() and self.toml.read_text() != self.text


TO_RUN = ("not run yet", "no report yet")   # Member.trouble of a member that has not finished
STALE = "ran with another config than the sweep file gives now (remove its files to run it again)"
_WHOLE = set()   # (path, size, mtime) of run files that passed their checks in this process


def _run_damage(path: Path):
    """runfile.damage of a member's run file, read once per process while it is unchanged."""
    from granucol.io.runfile import damage
    st = path.stat()
    key = (str(path), st.st_size, st.st_mtime_ns)
    if key in _WHOLE:
        return None
    why = damage(path)
    if why is None:
        _WHOLE.add(key)
    return why


def _report_damage(m: "Member"):
    """None when the member's report reads and gives a table row; else why not."""
    try:
        member_row(m, json.loads(m.report_path.read_text()))
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, AttributeError) as exc:
        return f"{m.report_path.name} does not read ({type(exc).__name__}: {str(exc)[:80]})"
    return None


@dataclass
class Sweep:
    source: Path
    name: str
    output: Path
    axes: dict
    members: list = field(default_factory=list)
    threads_per_member: int = 1

    @property
    def members_dir(self) -> Path:
        return self.output / "members"


# -- the sweep file ------------------------------------------------------------------------
def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    raise GranucolError(f"cannot write {v!r} into a config")


def to_toml(data: dict) -> str:
    """Config tables of scalars as TOML text."""
    out = []
    for tname, table in data.items():
        out.append(f"[{tname}]")
        out += [f"{k} = {_toml_value(v)}" for k, v in table.items()]
        out.append("")
    return "\n".join(out)


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def member_name(values: dict) -> str:
    parts = []
    for k, v in values.items():
        tag = SHORT.get(k, k.split(".")[-1])
        parts.append(f"{tag}{_fmt(v)}")
    return "_".join(parts).replace("/", "-").replace(" ", "")


def _split_key(where: str, key: str) -> tuple:
    parts = key.split(".")
    if len(parts) != 2 or parts[0] not in TABLES:
        raise GranucolError(f"{where}: '{key}' is not a config key 'table.key' "
                            f"(tables: {', '.join(TABLES)})")
    return parts[0], parts[1]


def _line_of(text: str, key: str) -> str:
    """', line N' of the first line of a sweep file that names ``key``, or ''."""
    for k, line in enumerate(text.splitlines(), 1):
        if line.split("=")[0].strip().strip('"\'') == key or f'"{key}"' in line:
            return f", line {k}"
    return ""


def _check_key(path: Path, text: str, where: str, key: str):
    """A key of [axes], [set] or sweep.unset must be a config key: else one error against the
    sweep file and its line (not against every member built from it)."""
    import dataclasses
    import difflib
    t, k = _split_key(f"{path}{_line_of(text, key)}: {where}", key)
    fields = [f.name for f in dataclasses.fields(TABLES[t])]
    if k not in fields:
        close = difflib.get_close_matches(k, fields, n=1, cutoff=0.6)
        hint = f" (did you mean '{t}.{close[0]}'?)" if close else f" ({t} has {', '.join(fields)})"
        raise GranucolError(f"{path}{_line_of(text, key)}: {where} \"{key}\": unknown config key{hint}")


def _origin(line: str, member_toml: Path, path: Path, base_path: Path, axes: dict, fixed: dict,
            values: dict) -> str:
    """A member's config error told against where the bad key was written: the sweep file
    ([axes], [set]) or the base config; errors that come from a combination of keys stay
    with the member's file."""
    prefix = f"{member_toml}: "
    if not line.startswith(prefix):
        return line
    rest = line[len(prefix):]
    key = rest.split(" = ")[0].split(":")[0]
    for word in ("unknown key ", "unknown table "):
        if rest.startswith(word):
            key = rest[len(word):].split(" ")[0]
    if key in axes:
        return f"{path}: axes {rest}"
    if key in fixed:
        return f"{path}: set {rest}"
    if " = " in rest.split(":")[0] or rest.startswith("unknown "):
        return f"{base_path}: {rest}"
    return line


def _value(cfg: dict, key: str):
    t, k = key.split(".")
    return cfg.get(t, {}).get(k)


def load_sweep(path, quick: bool = False, output=None) -> Sweep:
    """Read a sweep file, build and validate every member (GranucolError listing all
    problems; nothing is written). ``output`` replaces the file's output folder."""
    path, output_override = Path(path), output
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise GranucolError(f"{path}: sweep file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GranucolError(f"{path}: cannot read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise GranucolError(f"{path}: malformed TOML: {exc}") from None
    text = path.read_text(encoding="utf-8")
    unknown = set(data) - {"sweep", "axes", "set", "quick", "where"}
    if unknown:
        raise GranucolError(f"{path}: unknown table(s) {', '.join(sorted(unknown))} "
                            f"(a sweep file has [sweep], [axes], [set], [[where]], [quick])")
    rules = data.get("where", [])
    if not isinstance(rules, list) or not all(isinstance(r, dict) and set(r) == {"match", "set"}
                                              and isinstance(r["match"], dict) and isinstance(r["set"], dict)
                                              for r in rules):
        raise GranucolError(f"{path}: each [[where]] needs match = {{ key = [values] }} and set = {{ key = value }}")
    head = data.get("sweep", {})
    bad = set(head) - SWEEP_KEYS
    if bad:
        raise GranucolError(f"{path}: unknown key(s) sweep.{', sweep.'.join(sorted(bad))} "
                            f"(known: {', '.join(sorted(SWEEP_KEYS))})")
    if "base" not in head:
        raise GranucolError(f"{path}: sweep.base (the base config) is missing")
    axes = dict(data.get("axes", {}))
    fixed = dict(data.get("set", {}))
    output = head.get("output", path.stem)
    if quick:
        q = data.get("quick", {})
        badq = set(q) - {"axes", "set", "output", "unset"}
        if badq:
            raise GranucolError(f"{path}: unknown key(s) in [quick]: {', '.join(sorted(badq))}")
        axes.update(q.get("axes", {}))
        fixed.update(q.get("set", {}))
        output = q.get("output", str(output) + "_quick")
        for key in q.get("unset", []):
            fixed.pop(key, None)
            head = dict(head, unset=list(head.get("unset", [])) + [key])
    for k, v in axes.items():
        if not isinstance(v, list) or not v:
            raise GranucolError(f"{path}: axes.\"{k}\" must be a non-empty list of values")
    base_path = (path.parent / head["base"])
    try:
        base = tomllib.loads(base_path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise GranucolError(f"{path}: sweep.base = {head['base']!r}: {base_path} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise GranucolError(f"{base_path}: malformed TOML: {exc}") from None
    for key in head.get("unset", []):
        _check_key(path, text, "sweep.unset", key)
        t, k = _split_key(f"{path}: sweep.unset", key)
        base.get(t, {}).pop(k, None)
    for key in axes:
        _check_key(path, text, "axes", key)
    for key, v in fixed.items():
        _check_key(path, text, "set", key)
        t, k = _split_key(f"{path}: set", key)
        base.setdefault(t, {})[k] = v
    for rule in rules:
        for key in list(rule["match"]) + list(rule["set"]):
            _check_key(path, text, "where", key)
    if output_override is not None:
        out_dir = Path(output_override).resolve()
    else:
        out_dir = Path(output)
        out_dir = out_dir if out_dir.is_absolute() else (path.parent / out_dir).resolve()
    sw = Sweep(source=path, name=head.get("name", path.stem), output=out_dir, axes=axes,
               threads_per_member=int(head.get("threads_per_member", 1)))
    keys = list(axes)
    shared = _shared_packing(path, text, head, keys, out_dir)
    if shared is not None:
        base.setdefault("column", {}).update(packing="file", packing_file=shared["relative"])
    errors, names = [], {}
    for combo in itertools.product(*(axes[k] for k in keys)):
        values = dict(zip(keys, combo))
        name = member_name(values)
        cfg = copy.deepcopy(base)
        for key, v in values.items():
            t, k = key.split(".")
            cfg.setdefault(t, {})[k] = v
        for rule in rules:   # settings that depend on the member (e.g. on a): [[where]]
            if all(_value(cfg, key) in (want if isinstance(want, list) else [want])
                   for key, want in rule["match"].items()):
                for key, v in rule["set"].items():
                    t, k = key.split(".")
                    cfg.setdefault(t, {})[k] = v
        cfg.setdefault("run", {})["output"] = name + ".h5"
        header = (f"# member {name} of sweep {sw.name} ({path.name}); base {head['base']}\n"
                  f"# varied: {', '.join(f'{k} = {_fmt(v)}' for k, v in values.items()) or '-'}\n")
        text = header + to_toml(cfg)
        toml_path = sw.members_dir / f"{name}.toml"
        try:
            built = build_config(cfg, source=str(toml_path), text=text)
        except GranucolError as exc:
            for line in str(exc).splitlines():
                line = _origin(line, toml_path, path, base_path, axes, fixed, values)
                if line not in errors:
                    errors.append(line)
            continue
        if name in names:
            errors.append(f"{path}: members {values} and {names[name]} get the same name {name}")
        names[name] = values
        from granucol.core.model import column_geometry, model_parameters
        n = shared["n"] if shared is not None else column_geometry(built)[0]
        from granucol.kernels.model import model_of
        prm = model_parameters(built)
        sw.members.append(Member(name, values, text, toml_path, sw.members_dir / f"{name}.h5", n,
                                 prm.dt, model_of(prm)))
    if errors:
        raise GranucolError("\n".join(errors))
    if shared is not None:
        _check_shared_packing(path, sw, shared)
    if not sw.members:
        raise GranucolError(f"{path}: the sweep has no members")
    return sw


def _shared_packing(path: Path, text: str, head: dict, keys: list, out_dir: Path):
    """sweep.packing: one prepared column (or LAMMPS dump) shared by every member, which then
    collapses it with column.packing = "file"; the axes may vary only collapse keys. Returns
    {'path', 'relative' (from the members' folder), 'n'} or None."""
    if "packing" not in head:
        return None
    from granucol.pipeline.packing import PACKING_KEYS
    value = head["packing"]
    where = f"{path}{_line_of(text, 'packing')}: sweep.packing = {value!r}"
    if not isinstance(value, str) or not value:
        raise GranucolError(f"{where}: must be the path of a prepared run file or a LAMMPS dump")
    bad = [k for k in keys if k.startswith(PACKING_KEYS + ("floor.",))]   # a packing keeps its floor
    if bad:
        raise GranucolError(f"{path}{_line_of(text, bad[0])}: axes \"{bad[0]}\" changes the packing, but "
                            f"sweep.packing shares one packing: vary only collapse keys (material.friction, "
                            f"material.restitution, contact.*, run.dt_fraction, ...), or drop sweep.packing")
    p = Path(value)
    p = p if p.is_absolute() else (path.parent / p).resolve()
    if not p.exists():
        raise GranucolError(f"{where}: {p} not found; prepare it first (granucol prepare <config> writes "
                            f"<run.output stem>_prepared.h5)")
    return {"path": p, "relative": os.path.relpath(p, out_dir / "members"), "n": 0, "where": where}


def _check_shared_packing(path: Path, sw: Sweep, shared: dict):
    """Read the shared packing once, as the first member would, so that a bad file is one error
    against the sweep file before anything starts; and learn N for the time estimate."""
    from granucol.core.config import config_from_text
    from granucol.pipeline.packing import load_packing
    cfg = config_from_text(sw.members[0].text, source=str(sw.members[0].toml))
    try:
        pk = load_packing(cfg)
    except GranucolError as exc:
        msg = str(exc).split(": ", 2)[-1] if str(exc).startswith(str(sw.members[0].toml)) else str(exc)
        raise GranucolError(f"{shared['where']}: {msg}") from None
    for m in sw.members:
        m.n_particles = pk.state.n


# -- running one member ----------------------------------------------------------------------
_LIVE: set = set()          # Popen objects of members running in this process
_LIVE_LOCK = threading.Lock()
_STOPPING = threading.Event()   # set on SIGINT/SIGTERM: start no more members


PARENT_ENV = "GRANUCOL_SWEEP_PARENT"   # the sweep's pid, given to each member process


def _die_with_parent():
    """In the member process, first thing: receive SIGTERM when the sweep process dies (Linux),
    so a killed sweep leaves checkpoints rather than orphans; a member whose sweep died
    before this (its parent is no longer the pid in PARENT_ENV) stops at once.

    Done here, after exec, rather than in a preexec_fn: a preexec_fn makes subprocess fork
    the whole sweep process, and numba's TBB threading layer, loaded in the sweep process,
    then prints "Attempted to fork from a non-main thread" from its fork handler for every
    member (members start from the threads of a pool). Without preexec_fn, subprocess starts
    the member with vfork (or posix_spawn), which runs no fork handlers."""
    want = os.environ.get(PARENT_ENV)
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG
    except Exception:   # pragma: no cover - not Linux
        return
    if want and os.getppid() != int(want):
        os.kill(os.getpid(), signal.SIGTERM)


def run_member(toml: str, threads: int = 1) -> dict:
    """Run one member in a child process; returns {'name', 'status', 'seconds', 'message'}.
    status: 'done', 'failed' (the reason in message and <name>.failed) or 'interrupted'."""
    toml = Path(toml)
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), **{PARENT_ENV: str(os.getpid())})
    t0 = time.time()
    if _STOPPING.is_set():
        return {"name": toml.stem, "status": "interrupted", "seconds": 0.0, "message": "not started"}
    proc = subprocess.Popen([sys.executable, "-m", "granucol.study.sweep", str(toml)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    with _LIVE_LOCK:
        _LIVE.add(proc)
    try:
        _, err = proc.communicate()
    finally:
        with _LIVE_LOCK:
            _LIVE.discard(proc)
    seconds = time.time() - t0
    failed = toml.with_suffix(".failed")
    if proc.returncode == 0:
        failed.unlink(missing_ok=True)
        return {"name": toml.stem, "status": "done", "seconds": seconds, "message": ""}
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    why = next((ln for ln in reversed(lines) if "error" in ln.lower()), lines[-1] if lines else "")
    status = "interrupted" if proc.returncode in (130, 143, -signal.SIGTERM, -signal.SIGINT) else "failed"
    if status == "failed":
        failed.write_text(f"exit status {proc.returncode}\n{why}\n\n" + "\n".join(lines[-30:]) + "\n")
    return {"name": toml.stem, "status": status, "seconds": seconds,
            "message": f"exit {proc.returncode}: {why}"}


def member_main(argv=None) -> int:
    """``python -m granucol.study.sweep member.toml``: collapse (with resume) and write <name>.json."""
    from granucol.analysis.deposit import report
    from granucol.core.config import load_config
    from granucol.io.runfile import RunFile
    from granucol.pipeline.stages import collapse
    from granucol.io.lock import OutputLock
    argv = sys.argv[1:] if argv is None else argv
    if os.environ.get(PARENT_ENV):
        _die_with_parent()
    try:
        cfg = load_config(argv[0])
        # a member run twice (a Dask task resubmitted while its first run goes on) waits for
        # the first, then resumes: finds the run finished, or continues the first's checkpoint
        with OutputLock.for_output(cfg.output_path, on_wait=lambda text: print(f"granucol: {text}", file=sys.stderr)):
            out = collapse(cfg, resume=True, quiet=True)
            with RunFile(out) as run:
                rep = report(run)
            write_atomic(out.with_suffix(".json"), json.dumps(rep, indent=1))
    except (GranucolError, SimulationError) as exc:
        print(f"granucol: {exc}" if isinstance(exc, Interrupted) else f"granucol: error: {exc}", file=sys.stderr)
        return exc.exit_status
    return 0


# -- running a sweep --------------------------------------------------------------------------
def local_workers() -> int:
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:   # pragma: no cover
        return max(os.cpu_count() or 1, 1)


class _Stop:
    """SIGINT/SIGTERM during a local sweep: stop the running members (they checkpoint) and
    submit no more."""

    def __enter__(self):
        self.signum, self._old = None, {}
        _STOPPING.clear()
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handle)
            except ValueError:   # not the main thread
                pass
        return self

    def _handle(self, signum, frame):
        self.signum = signum
        _STOPPING.set()
        with _LIVE_LOCK:
            for p in list(_LIVE):
                try:
                    p.send_signal(signal.SIGTERM)
                except OSError:
                    pass

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)


def write_atomic(path: Path, text: str):
    """Write ``text`` to ``path`` through a temporary of this process's own, renamed into place."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_members(sw: Sweep):
    """Write each member's config (unchanged ones are left alone). A member that has run
    with another config is refused (GranucolError naming them): its results would not be
    this sweep's."""
    sw.members_dir.mkdir(parents=True, exist_ok=True)
    stale = [m.name for m in sw.members if m.stale()]
    if stale:
        raise GranucolError(f"{sw.source}: {len(stale)} member(s) ran with another config than the sweep "
                            f"file gives now ({', '.join(stale[:4])}{', ...' if len(stale) > 4 else ''}); "
                            f"remove their files in {sw.members_dir} to run them again, or give another "
                            f"--output")
    for m in sw.members:
        if not m.toml.exists() or m.toml.read_text() != m.text:
            write_atomic(m.toml, m.text)


def run_sweep(sw: Sweep, workers: int = None, scheduler: str = None, log=None,
              threads: int = None) -> dict:
    """Run every unfinished member; returns {'done', 'skipped', 'failed', 'interrupted'}
    (lists of names). Progress lines (done/total, time left) go to ``log``."""
    from granucol.io.lock import OutputLock
    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    sw.output.mkdir(parents=True, exist_ok=True)
    with OutputLock(sw.output / "sweep.lock", subject=f"{sw.source}: sweep output {sw.output}",
                    advice="let it finish (or stop it: kill PID, its members checkpoint), then "
                           "run the same command again", on_stale=lambda text: log(f"warning: {text}")):
        return _run_sweep(sw, workers, scheduler, log, threads)


def _run_sweep(sw: Sweep, workers, scheduler, log, threads) -> dict:
    threads = threads or sw.threads_per_member
    write_members(sw)
    total = len(sw.members)
    # the costliest members first (a member's cost grows about as N / dt: Member.cost), so
    # that the last minutes are not one long member alone on one core while the others idle
    trouble = {m.name: m.trouble() for m in sw.members}
    _set_aside_damaged(sw, trouble, log)
    todo = sorted((m for m in sw.members if trouble[m.name]), key=lambda m: -m.cost)
    skipped = [m.name for m in sw.members if not trouble[m.name]]
    result = {"done": [], "skipped": skipped, "failed": [], "interrupted": []}
    if not todo:
        log(f"sweep {sw.name}: all {total} members finished already")
        return result
    client = None
    if scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise GranucolError("--scheduler needs dask.distributed: pip install 'granucol[sweep]'") from None
        try:
            client = Client(scheduler, timeout=20)
        except (OSError, TimeoutError) as exc:
            raise GranucolError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
        slots = max(sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()), 1)
        executor = client.get_executor(pure=False)
        where = f"Dask scheduler {scheduler} ({slots} worker threads)"
    else:
        slots = workers or local_workers()
        executor = cf.ThreadPoolExecutor(max_workers=slots)
        where = f"{slots} local processes"
    log(f"sweep {sw.name}: {total} members, {len(skipped)} finished already, running {len(todo)} "
        f"on {where}, {threads} numba thread(s) each; members in {sw.members_dir}")
    if client is None:   # local members share this machine's numba cache
        for line in cold_models(todo):
            log(line)
    t0 = time.time()
    finished = len(skipped)
    durations = []
    done_n, left_n = 0.0, sum(m.cost for m in todo)
    try:
        with _Stop() as stop:
            futures = {executor.submit(run_member, str(m.toml), threads): m for m in todo}
            pending = set(futures)
            while pending:
                done, pending = cf.wait(pending, timeout=0.5, return_when=cf.FIRST_COMPLETED)
                for fut in done:
                    m = futures[fut]
                    try:
                        r = fut.result()
                    except Exception as exc:   # e.g. a Dask worker lost
                        r = {"name": m.name, "status": "failed", "seconds": math.nan,
                             "message": f"{type(exc).__name__}: {exc}"}
                        m.failed_path.write_text(r["message"] + "\n")
                    finished += r["status"] == "done"
                    result[r["status"]].append(m.name)
                    if r["status"] == "done":
                        durations.append(r["seconds"])
                    left = total - finished - len(result["failed"]) - len(result["interrupted"])
                    if r["status"] == "done":
                        done_n += m.cost
                    left_n -= m.cost
                    # time left: seconds per disk-step so far (Member.cost: N / dt) times
                    # those still to run, shared among the slots
                    eta = sum(durations) / done_n * left_n / min(slots, max(left, 1)) if durations else math.nan
                    if r["status"] == "done":
                        log(f"[{finished}/{total}] {m.name}: done in {format_duration(r['seconds'])}; "
                            f"{left} to go, about {format_duration(eta)} left "
                            f"({format_duration(time.time() - t0)} so far)")
                    elif r["status"] == "failed":
                        log(f"[{finished}/{total}] {m.name}: FAILED ({r['message']}); details in "
                            f"{m.failed_path}; the others go on")
                    else:
                        log(f"[{finished}/{total}] {m.name}: interrupted (checkpoint kept)")
                if stop.signum and pending:   # the running members checkpoint and stop
                    for fut in pending:
                        fut.cancel()
                    pending = {f for f in pending if not f.cancelled()}
            if stop.signum:
                name = signal.Signals(stop.signum).name
                raise Interrupted(f"sweep stopped by {name}: {finished}/{total} members finished; "
                                  f"run the same command again to finish the rest", stop.signum)
    finally:
        if client is None:
            executor.shutdown(wait=False, cancel_futures=True)
        else:
            client.close()
    return result


def cold_models(members) -> list:
    """A line for each contact model whose kernels the first of ``members`` using it will
    compile (core.compiling: a cold numba cache), with about how long: the members are quiet,
    and without this the first member of a model with rolling resistance took minutes where
    the others took seconds, unannounced and unforeseen by the time estimate."""
    from granucol.core.compiling import compile_seconds, model_tag
    out, seen = [], set()
    for m in members:
        if m.model is None or model_tag(m.model) in seen:
            continue
        seen.add(model_tag(m.model))
        seconds = compile_seconds(m.model)
        if seconds is not None:
            out.append(f"{m.name}: compiles the kernels of the {model_tag(m.model).replace('__', ' / ')} "
                       f"model first, about {seconds} s, once (a cold numba cache); the time left "
                       f"is overestimated until later members, which load them, finish")
    return out


def _set_aside_damaged(sw: Sweep, trouble: dict, log):
    """Members whose run file or report is damaged run again: a damaged report is moved
    aside here ('.damaged', never deleted); a damaged run file is moved aside by the
    member's own collapse --resume, which continues from its checkpoint (stages.py)."""
    from granucol.io.runfile import set_aside
    for m in sw.members:
        why = trouble[m.name]
        if not why or why in TO_RUN:
            continue
        if why.startswith(m.report_path.name):
            moved = set_aside(m.report_path)
            log(f"warning: {m.name}: {why}; moved it to {moved.name}; the member runs again")
        else:
            log(f"warning: {m.name}: {why}; the member runs again (its collapse moves the file "
                f"aside and continues from its checkpoint)")


# -- results ------------------------------------------------------------------------------------
def member_row(m: Member, rep: dict) -> dict:
    """One table row: the varied parameters, then the measured values."""
    from granucol.io.export import flatten_report
    flat = flatten_report(rep)
    row = {"name": m.name}
    for k, v in m.values.items():
        row[k] = v
    cfg = tomllib.loads(m.text)
    flat["seed"] = cfg.get("run", {}).get("seed", 1)
    flat["aspect_ratio_target"] = cfg.get("column", {}).get("aspect_ratio", math.nan)
    h0_d = rep["initial_height"] * rep["half_width"]
    hf_d = rep["final_height"] * rep["half_width"]
    flat["height_ratio"] = rep["final_height"] / rep["initial_height"]
    flat["flat_top"] = bool(h0_d - hf_d < FLAT_TOP_TOLERANCE)
    if rep.get("height_ratio_surface") is not None:
        flat["flat_top_surface"] = bool(rep["height_ratio_surface"] > 1.0 - FLAT_TOP_FRACTION)
    prepared = m.run.with_name(m.run.stem + "_prepared" + m.run.suffix)
    if "prepare_wall_seconds" not in flat and prepared.exists():
        import h5py
        with h5py.File(prepared, "r") as f:
            flat["prepare_wall_seconds"] = float(f["parameters"].attrs.get("wall_seconds", math.nan))
    for c in TABLE_COLUMNS[1:]:
        row.setdefault(c, flat.get(c))
    row["warnings"] = rep.get("warnings", [])   # results.json only
    return row


def reanalyze(sw: Sweep) -> int:
    """Rewrite the report (<name>.json) of every finished member from its run file with this
    version's analysis, under the member's lock; returns how many."""
    from granucol.analysis.deposit import report
    from granucol.io.lock import OutputLock
    from granucol.io.runfile import RunFile
    done = 0
    for m in sw.members:
        if m.finished():
            with OutputLock.for_output(m.run), RunFile(m.run) as run:
                write_atomic(m.report_path, json.dumps(report(run), indent=1))
            done += 1
    return done


def collect(sw: Sweep) -> tuple:
    """Rows of the finished members, and the names of the unfinished/failed ones."""
    rows, missing = [], []
    for m in sw.members:
        trouble = m.trouble()
        if trouble is None:
            rows.append(member_row(m, json.loads(m.report_path.read_text())))
        else:
            why = m.failed_path.read_text().splitlines()[1] if m.failed_path.exists() else trouble
            missing.append({"name": m.name, "why": why})
    return rows, missing


def _sortable(v):
    return (0, v, "") if isinstance(v, (int, float)) and not isinstance(v, bool) else (1, 0, str(v))


def label_of(values: dict) -> str:
    """A setting as people read it: 'μ = 0.5, μr = 0.1'."""
    return ", ".join(f"{SYMBOL.get(k, k)} = {_fmt(v)}" for k, v in values.items())


def varied_keys(axes: dict) -> list:
    """The axes that take more than one value, but the seed (over which results are averaged)."""
    return [k for k, v in axes.items() if k != SEED_KEY and len({json.dumps(x) for x in v}) > 1]


def group_rows(rows: list, by) -> list:
    """[(values, rows)]: the rows split by the keys ``by`` (each a varied sweep key, which
    member_row puts in every row), in sorted order of their values."""
    out = {}
    for r in rows:
        values = {k: r.get(k) for k in by}
        out.setdefault(json.dumps(values, default=str), (values, []))[1].append(r)
    return sorted(out.values(), key=lambda g: [_sortable(v) for v in g[0].values()])


def _targets(rows: list, a_key: str) -> int:
    """How many distinct aspect ratios the rows were built at (the target a; the measured a
    where a row has no target): seeds of one target are one a, not several."""
    return len({round(r["aspect_ratio_target"] if r.get("aspect_ratio_target") is not None
                      else r[a_key], 9) for r in rows})


def _positive(v) -> bool:
    return v is not None and v == v and v > 0


def held_rows(rows: list, keys: dict) -> list:
    """The rows of ``rows`` held to run.max_time without arresting whose resting deposit has a
    centre (a positive height) and covers the column's base (a runout >= 0); ``keys``: a value
    of MEASURES. analyse() fits their heights with the arrested members'."""
    return [r for r in rows if not r["arrested"] and _positive(r[keys["height"]])
            and r[keys["runout"]] is not None and r[keys["runout"]] >= 0]


def analyse(rows: list, measures: str = None, by=()) -> dict:
    """Per friction and per setting of the keys ``by`` (the varied keys but a and the seed):
    the piecewise fit of H_f/R0 (a_crit, b, bootstrap), the direct flat-top criterion, and a
    power law of the runout above a_crit. A group built at fewer than MIN_ASPECT_RATIOS
    distinct a gets no fit (``a_fit`` False and why in ``no_fit``): a law in a cannot be told
    from one or two a. ``measures``: a key of MEASURES (default measures_of(rows)). Keys: the
    friction ('0.5') when ``by`` is empty, else the member-name form of the setting
    ('mu0.5_mur0.1').

    Which members enter: the height fit and the flat-top criterion take the members that
    arrested and those held to run.max_time without arresting (``held``: their flanks still
    creep) whose resting deposit at the end has a centre (a positive height) and covers the
    column's base (a runout >= 0): the centre's height then holds while a flank creeps
    (docs/reproduction.md, "The short columns' deposits in time"). The runout fit takes the
    arrested members alone: a creeping flank's edge flickers. The other members that did not
    arrest (a column that still spreads as a whole, or one of a few layers broken up into
    disks rolling away) enter no fit (``left_out``); ``not_arrested`` lists every member that
    did not arrest. A fit whose a_crit lies below every fitted member's a has no member on its
    lower branch: its caveat says that a_crit is extrapolated."""
    from granucol.analysis import fit
    keys = MEASURES[measures or measures_of(rows)]
    by = [k for k in by if k not in ("material.friction", A_KEY, SEED_KEY)]
    out = {}
    for mu in sorted({r["friction"] for r in rows}):
        for values, every in group_rows([r for r in rows if r["friction"] == mu], by):
            values = {"material.friction": mu, **values}
            key = _fmt(mu) if not by else member_name(values)
            arrested = [r for r in every if r["arrested"]]
            held = held_rows(every, keys)
            sel, held_names = arrested + held, {r["name"] for r in held}
            a = [r[keys["a"]] for r in sel]
            n_a = len({round(x, 9) for x in a})
            targets = _targets(every, keys["a"])
            entry = {"friction": mu, "values": values, "label": label_of(values), "members": len(sel),
                     "arrested": len(arrested), "aspect_ratios": n_a, "caveat": None,
                     "not_arrested": [r["name"] for r in every if not r["arrested"]],
                     "held": [r["name"] for r in held],
                     "left_out": [r["name"] for r in every if not r["arrested"] and r["name"] not in held_names]}
            if targets < MIN_ASPECT_RATIOS:
                entry.update(a_fit=False, no_fit=(
                    f"{entry['label']}: the members were built at {targets} aspect ratio"
                    f"{'s' if targets != 1 else ''}; fits in a need {MIN_ASPECT_RATIOS}"),
                    height_fit={"n_points": len(sel), "a_crit": None, "b": None, "c": None},
                    flat_top=None, runout_fit={"b": None, "c": None, "n_points": len(arrested)})
                out[key] = entry
                continue
            f = fit.fit_piecewise(a, [r[keys["height"]] for r in sel])
            ac = f["a_crit"] if f["a_crit"] is not None else 0.0
            if f["a_crit"] is not None and n_a < FEW_ASPECT_RATIOS:
                entry["caveat"] = (
                    f"{_caveat_label(entry, by)}: a_crit and b from {len(sel)} members at {n_a} aspect ratios "
                    f"(fewer than {FEW_ASPECT_RATIOS}; {f.get('n_boot', 0)} of {f.get('n_boot_drawn', 0)} "
                    f"bootstrap resamplings had the 3 distinct a a fit needs): take them as rough; add aspect "
                    f"ratios around a_crit (or seeds) for a fit to quote")
            elif f["a_crit"] is None:
                entry["caveat"] = (f"{_caveat_label(entry, by)}: {len(sel)} members with a deposit, too few "
                                   f"for the fit (it needs 3); add aspect ratios")
            elif f["a_crit"] < min(a):
                entry["caveat"] = (
                    f"{_caveat_label(entry, by)}: a_crit = {f['a_crit']:.3g} lies below the smallest a of "
                    f"the {len(sel)} members with a deposit ({min(a):.3g}): no member is on the fit's "
                    f"lower branch, so a_crit is extrapolated, not measured")
            entry.update(a_fit=True, height_fit=f,
                         flat_top=fit.direct_a_crit(a, [r[keys["flat_top"]] for r in sel]),
                         runout_fit=fit.power_law([r[keys["a"]] for r in arrested],
                                                  [r[keys["runout"]] for r in arrested], ac))
            out[key] = entry
    return out


def _caveat_label(entry: dict, by) -> str:
    return f"mu = {_fmt(entry['friction'])}" if not by else entry["label"]


def _interval(xs: list) -> dict:
    """Mean, standard deviation, the half-width of the 95 % Student-t interval of the mean
    (None from one value) and its degrees of freedom (n - 1), min, max and n of the finite
    values ``xs`` (analysis.stats.mean_interval)."""
    from granucol.analysis import stats
    iv = stats.mean_interval([x for x in xs if x is not None])
    return {"mean": iv["mean"], "sd": iv["sd"], "ci95": iv["half"], "dof": iv["dof"],
            "min": iv["min"], "max": iv["max"], "n": iv["n"]}


def summarise(rows: list, by) -> list:
    """One entry per setting of the varied keys ``by`` (varied_keys: every axis but the
    seed): the members, how many arrested, and for each SUMMARY_QUANTITIES its statistics
    over the arrested members (the seeds; _interval). A member that did not arrest has no
    deposit to average and is named in ``not_arrested``."""
    out = []
    for values, grp in group_rows(rows, by):
        sel = [r for r in grp if r["arrested"]]
        entry = {"values": values, "label": label_of(values) or "all members", "members": len(grp),
                 "arrested": len(sel), "not_arrested": [r["name"] for r in grp if not r["arrested"]],
                 "seeds": sorted({r.get("seed") for r in grp}, key=_sortable)}
        for q in SUMMARY_QUANTITIES:
            if q == "loose_fraction":
                xs = [r["loose_particles"] / r["n_particles"] for r in sel
                      if r.get("loose_particles") is not None and r.get("n_particles")]
            else:
                xs = [r.get(q) for r in sel]
            entry[q] = _interval(xs)
        out.append(entry)
    return out


def summary_table(summary: list, by) -> str:
    """The summary as CSV text: the setting, the counts, mean / ci95 (the 95 % interval's
    half-width) / dof (its degrees of freedom) / sd / n of each quantity."""
    cols = list(by) + ["members", "arrested"] + [f"{q}_{s}" for q in SUMMARY_QUANTITIES
                                                  for s in SUMMARY_STATS]
    table = io.StringIO(newline="")
    w = csv.writer(table)
    w.writerow(cols)
    for e in summary:
        w.writerow([e["values"].get(k) for k in by] + [e["members"], e["arrested"]]
                   + ["" if e[q][s] is None else e[q][s] for q in SUMMARY_QUANTITIES
                      for s in SUMMARY_STATS])
    return table.getvalue()


def write_results(sw: Sweep, figures: bool = True) -> dict:
    """results.csv, results.json (rows, fits, summary, unfinished members), summary.csv (seed
    means and intervals per setting of the varied axes), the figure of those against the
    varied axes (fig_axes) and, where a varies, Figures 3 and 4 in the sweep's output folder;
    returns the JSON document."""
    rows, missing = collect(sw)
    varied = [k for k in sw.axes if k not in TABLE_COLUMNS]
    cols = ["name"] + varied + TABLE_COLUMNS[1:]
    sw.output.mkdir(parents=True, exist_ok=True)
    table = io.StringIO(newline="")
    w = csv.DictWriter(table, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in cols})
    by = varied_keys(sw.axes)
    fit_by = [k for k in by if k not in ("material.friction", A_KEY)]
    measures = measures_of(rows)
    fits = analyse(rows, measures, fit_by) if rows else {}
    summary = summarise(rows, by) if rows else []
    cpu = sum((r.get("wall_seconds") or 0.0) + (r.get("prepare_wall_seconds") or 0.0) for r in rows)
    warnings = [f"{r['name']}: {w}" for r in rows for w in r.get("warnings") or []]
    warnings += [f["caveat"] for f in fits.values() if f.get("caveat")]
    doc = {"sweep": sw.name, "source": str(sw.source), "members": len(sw.members),
           "finished": len(rows), "unfinished": missing, "columns": cols, "rows": rows,
           "measures": measures, "measure_keys": MEASURES[measures], "fits": fits,
           "varied": by, "summary": summary,
           "member_seconds_total": cpu, "flat_top_tolerance_d": FLAT_TOP_TOLERANCE,
           "flat_top_fraction": FLAT_TOP_FRACTION, "warnings": warnings, "figures": []}
    if measures == "surface":   # the classic estimators too, to compare with earlier tables
        doc["fits_classic"] = analyse(rows, "classic", fit_by)
    if figures and rows:
        from granucol.analysis.plotting import figure_axes, figure_height, figure_spread
        keys = MEASURES[measures]
        for values, grp in group_rows(rows, fit_by):
            for r in grp:   # the legend's name of each member's setting (friction and fit_by)
                r["group"] = label_of({"material.friction": r["friction"], **values})
        if _targets(rows, keys["a"]) >= 2:   # Figures 3 and 4 are against a
            doc["figures"] = [str(p) for p in figure_height(rows, fits, sw.output / "fig3_height", keys)]
            doc["figures"] += [str(p) for p in figure_spread(rows, fits, sw.output / "fig4_spread", keys)]
        if by:
            doc["figures"] += [str(p) for p in figure_axes(summary, by, sw.output / "fig_axes",
                                                           title=f"sweep {sw.name}")]
        for r in rows:
            r.pop("group", None)
    write_atomic(sw.output / "results.csv", table.getvalue())
    write_atomic(sw.output / "summary.csv", summary_table(summary, by))
    write_atomic(sw.output / "results.json", json.dumps(doc, indent=1, default=str))
    return doc


def _g(v) -> str:
    return "-" if v is None else f"{v:.3g}"


def _mean_ci(s: dict) -> str:
    if s["mean"] is None:
        return "-"
    return f"{s['mean']:.3g}" + (f" ± {s['ci95']:.2g} ({s['dof']})" if s["ci95"] is not None else "")


SUMMARY_PRINTED = ("final_height", "final_spread", "runout", "loose_fraction", "arrest_time")


def format_summary(doc: dict) -> str:
    lines = [f"sweep {doc['sweep']}: {doc['finished']}/{doc['members']} members finished"]
    no_fit = [f for f in doc["fits"].values() if f.get("a_fit") is False]
    if no_fit:
        lines.append(f"  no fit in a: {no_fit[0]['no_fit']}" + (
            f" (and {len(no_fit) - 1} more settings)" if len(no_fit) > 1 else ""))
    for key, f in doc["fits"].items():
        if f.get("a_fit") is False:
            continue
        name = f"mu = {key}" if "label" not in f or key == _fmt(f["friction"]) else f["label"]
        h = f["height_fit"]
        if h["a_crit"] is None:
            lines.append(f"  {name}: {f['members']} members, too few for the fit")
            continue
        pm = lambda v, s: f"{v:.3g}" + (f" +/- {s:.2g}" if s is not None else "")  # noqa: E731
        ft = f["flat_top"]
        rough = " (see the warning)" if f.get("caveat") else ""
        lines.append(f"  {name}: a_crit = {pm(h['a_crit'], h.get('a_crit_std'))}{rough}, "
                     f"H_f/R0 ~ a^b with b = {pm(h['b'], h.get('b_std'))} ({f['members']} members"
                     + (f", {len(f['held'])} of them held to run.max_time" if f.get("held") else "") + "); "
                     f"flat top up to a = {_g(ft['largest_flat'])}, none from a = {_g(ft['smallest_not_flat'])}"
                     + (f"; not arrested and left out (no resting centre, or still spreading as a whole): "
                        f"{', '.join(f['left_out'])}" if f.get("left_out") else ""))
    summary = doc.get("summary") or []
    if summary and doc.get("varied"):
        heads = ["setting", "arrested"] + [SUMMARY_QUANTITIES[q].replace("$", "") for q in SUMMARY_PRINTED]
        body = [[e["label"], f"{e['arrested']}/{e['members']}"] + [_mean_ci(e[q]) for q in SUMMARY_PRINTED]
                for e in summary]
        widths = [max(len(str(x)) for x in col) for col in zip(heads, *body)]
        lines.append("  seed means ± 95 % interval (its degrees of freedom; Student t over the arrested "
                     "members; summary.csv):")
        for row in [heads] + body:
            lines.append("    " + "  ".join(str(x).ljust(wd) for x, wd in zip(row, widths)).rstrip())
    failed = [m for m in doc["unfinished"] if m["why"] not in TO_RUN]
    for m in failed:
        lines.append(f"  failed: {m['name']} ({m['why']})")
    if len(doc["unfinished"]) > len(failed):
        lines.append(f"  not finished yet: {len(doc['unfinished']) - len(failed)} members")
    lines += [f"  warning: {w}" for w in doc.get("warnings", [])]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(member_main())
