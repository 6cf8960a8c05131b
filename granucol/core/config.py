"""The TOML configuration: one frozen dataclass per table, every default in one place.

Every key has a unit and a meaning (``field(metadata=...)``); README's table of keys is
generated from these (``python -m granucol.core.config``). Unknown keys are rejected with the
dotted path and a close-match suggestion, and all problems are reported together.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from granucol.errors import GranucolError


def _key(default, unit: str, doc: str, check=None):
    """A config key: default value, unit, one-line meaning, and an optional range check
    (a callable returning an error text, or None when the value is fine)."""
    return field(default=default, metadata={"unit": unit, "doc": doc, "check": check})


def _positive(v):
    return None if v > 0 else "must be > 0"


def _non_negative(v):
    return None if v >= 0 else "must be >= 0"


def _fraction_open(v):
    return None if 0 < v < 1 else "must be in (0, 1)"


def _restitution(v):
    return None if 0 < v <= 1 else "must be in (0, 1]"


def _spread(v):
    return None if 0 <= v < 0.5 else "must be in [0, 0.5)"


def _dt_fraction(v):
    return None if 0 < v <= 1.0 else "must be in (0, 1] (dt / collision time)"


def _integrator(v):
    from granucol.core.model import INTEGRATORS
    return None if v in INTEGRATORS else f"must be one of {', '.join(map(repr, INTEGRATORS))}"


def _n_particles(v):
    if v is None:
        return None
    return None if 2 <= v <= 2_000_000 else "must be between 2 and 2000000"


def _law(kind, v):
    from granucol.kernels.model import NORMAL_LAWS, TANGENTIAL_LAWS   # no numba import
    laws = NORMAL_LAWS if kind == "normal" else TANGENTIAL_LAWS
    return None if v in laws else f"must be one of {', '.join(map(repr, laws))}"


def _optional_positive(v):
    return None if v is None or v > 0 else "must be > 0"


MAX_FRICTION = 2.0   # Coulomb coefficients of grains lie below ~1 (rubber up to ~2)


def _friction(v):
    if v is None:
        return None
    if v < 0:
        return "must be >= 0"
    return None if v <= MAX_FRICTION else (
        f"must be <= {MAX_FRICTION:g} (measured coefficients of grains lie below about 1, rubber up "
        f"to about 2: a typo?)")


MAX_ROLLING_FRICTION = 1.0   # mu_r of grains in the literature lies below ~0.5


def _rolling(v):
    if v is None:
        return None
    if v < 0:
        return "must be >= 0"
    return None if v <= MAX_ROLLING_FRICTION else (
        f"must be <= {MAX_ROLLING_FRICTION:g} (rolling resistances of grains lie below about 0.5: "
        f"a typo?)")


SEED_LIMIT = 2 ** 63   # seeds are stored as 64-bit signed integers in the run files


def _seed(v):
    return None if 0 <= v < SEED_LIMIT else "must be in [0, 2**63 - 1] (stored as a 64-bit integer)"


def _settled_fraction(v):
    return None if 0.5 <= v < 1 else (
        "must be in [0.5, 1): the area fraction the column settles to (random disk packings "
        "settle at about 0.8); below 0.5 the column is sized far wider than it settles")


PACKINGS = ("random", "file", "pour")


def _packing(v):
    return None if v in PACKINGS else f"must be one of {', '.join(map(repr, PACKINGS))}"


# one frozen dataclass per table, one _key per config key: a schema, alike by design
@dataclass(frozen=True)
class Material:
    diameter: float = _key(3.5e-4, "m", "mean disk diameter d (sets SI scales only; results are in units of d)", _positive)
    size_spread: float = _key(0.1, "-", "diameters uniform in [d(1-s), d(1+s)]", _spread)
    density: float = _key(2500.0, "kg/m^3", "solid density; a disk of diameter d weighs as a sphere of diameter d (SI scales only)", _positive)
    restitution: float = _key(0.75, "-", "normal restitution eps; unloading stiffness kU = kL/eps^2", _restitution)
    friction: float = _key(0.57, "-", "Coulomb friction mu, particle-particle", _friction)
    wall_friction: Optional[float] = _key(None, "-", "Coulomb friction at floor and walls (default: friction)", _friction)


@dataclass(frozen=True)
class Contact:
    stiffness: float = _key(1.0e5, "m g / d", "loading stiffness kL* = kL d/(m g), m the mass of a disk of diameter d (default: README 'Speed and accuracy', publication row; the paper's is 6.91e5)", _positive)
    tangential_stiffness_ratio: float = _key(2.0 / 7.0, "-", "tangential spring kT = ratio * kL", _positive)
    unloading_stiffness: Optional[float] = _key(None, "m g / d", "unloading stiffness kU* given directly (the paper's printed 7.99e5); overrides restitution", _optional_positive)
    normal: str = _key("walton_braun", "-", "normal contact law: 'walton_braun' (hysteretic spring, kU = kL/eps^2) or 'hooke' (linear spring-dashpot as LAMMPS gran/hooke/history: kn = stiffness, damping from restitution for two disks of diameter d)", lambda v: _law("normal", v))
    tangential: Optional[str] = _key(None, "-", "tangential law: 'cundall_strack' (spring and Coulomb slider) or 'linear_history' (spring-dashpot and Coulomb cap, as LAMMPS); default: cundall_strack with walton_braun, linear_history with hooke", lambda v: None if v is None else _law("tangential", v))
    tangential_damping: float = _key(0.5, "-", "linear_history only: tangential damping gamma_t = this * gamma_n (LAMMPS's default 1/2; 0 is its dampflag 0)", _non_negative)
    rolling_friction: float = _key(0.0, "-", "rolling resistance mu_r, disk-disk: an elastic-plastic rolling spring k_r = kT R*^2 whose couple is capped at mu_r R* F_n, R* = r_i r_j/(r_i + r_j) (r/2 for equal disks, r at the floor and walls: README 'Model' converts other conventions; docs/rolling_resistance.md); 0, the paper's model, compiles no rolling code", _rolling)
    wall_rolling_friction: Optional[float] = _key(None, "-", "rolling resistance mu_r at the floor and walls, capped at mu_r r F_n (default: rolling_friction, so a disk on the floor resists twice as much as against an equal disk; rolling_friction / 2 for the same couple)", _rolling)


@dataclass(frozen=True)
class Column:
    aspect_ratio: float = _key(2.0, "-", "target a = H0/R0; the measured a is what outputs report", _positive)
    half_width: Optional[float] = _key(None, "d", "R0, half-width between the walls; N follows (give this or n_particles)", _optional_positive)
    n_particles: Optional[int] = _key(None, "-", "N; R0 follows (give this or half_width)", _n_particles)
    packing_fraction: float = _key(0.78, "-", "expected settled area fraction, used only to size the column from a", _settled_fraction)
    stripes: int = _key(6, "-", "number of horizontal tracer stripes of the settled column", lambda v: None if v >= 1 else "must be >= 1")
    packing: str = _key("random", "-", "'random': prepare settles disks placed at random; 'file': collapse starts from column.packing_file (no prepare stage: N, R0, H0 and stripes are the file's); 'pour': prepare pours column.n_particles disks from a narrow source onto the floor, a heap for the angle of repose ([pour]; docs/repose.md)", _packing)
    packing_file: Optional[str] = _key(None, "path", "with packing = 'file': a granucol prepared run file (.h5) or a LAMMPS text dump (columns id radius x y, optional vx vy omegaz stripe), relative to the config file")


FLOOR_KINDS = ("flat", "glued")
GLUED_DIAMETER_RANGE = (0.1, 10.0)   # d: finer is a flat floor at 1/d_g times the cost, coarser no grain-scale roughness


def _floor_kind(v):
    return None if v in FLOOR_KINDS else f"must be one of {', '.join(map(repr, FLOOR_KINDS))}"


def _glued_diameter(v):
    lo, hi = GLUED_DIAMETER_RANGE
    if v is None:
        return None
    return None if lo <= v <= hi else f"must be in [{lo:g}, {hi:g}] (d)"


@dataclass(frozen=True)
class Floor:
    kind: str = _key("flat", "-", "'flat': the frictional floor y = 0 (material.wall_friction); 'glued': a row of fixed disks on it (touching by default) that the column rests on and flows over, contacts by the disk-disk law; heights are then measured from the row top y = floor.glued_diameter", _floor_kind)
    glued_diameter: Optional[float] = _key(None, "d", "glued only: diameter d_g of the fixed disks, centres at y = d_g/2, one at x = 0 (default 1)", _glued_diameter)
    glued_spacing: Optional[float] = _key(None, "d", "glued only: centre pitch of the fixed disks, >= glued_diameter; the gap must stop the smallest column disk (default: glued_diameter, touching)", _optional_positive)

    @property
    def diameter(self) -> float:
        """d_g in d (1 when not given)."""
        return 1.0 if self.glued_diameter is None else float(self.glued_diameter)

    @property
    def spacing(self) -> float:
        """Centre pitch in d (d_g when not given)."""
        return self.diameter if self.glued_spacing is None else float(self.glued_spacing)

    @property
    def top(self) -> float:
        """Height of the floor's top in d: 0 (flat) or d_g (glued); heights are measured from it."""
        return self.diameter if self.kind == "glued" else 0.0


@dataclass(frozen=True)
class Prepare:
    max_time: float = _key(400.0, "t*", "longest settling time before preparation gives up", _positive)
    rest_kinetic_energy: float = _key(1e-6, "m g d", "at rest when the mean kinetic energy per disk is below this ...", _positive)
    rest_height_change: float = _key(0.02, "d", "... and the column height changed less than this over one check interval", _positive)
    check_interval: float = _key(1.0, "t*", "how often the rest criterion is tested", _positive)
    output_interval: float = _key(5.0, "t*", "trajectory frame interval during settling", _positive)
    placement_pitch: float = _key(1.15, "d_max", "pitch of the grid of cells, one random disk per cell, used for placement", lambda v: None if v >= 1.0 else "must be >= 1")
    cut_from: Optional[str] = _key(None, "path", "instead of placing disks: a prepared run file of a taller column with this config's physics (relative to the config file); the column is its column.n_particles lowest disks, contacts kept, settled again between the walls until at rest (docs/preparation.md)")


@dataclass(frozen=True)
class Pour:
    source_width: float = _key(4.0, "d", "column.packing = 'pour' only: width of the source at x = 0; each batch is placed at random in cells across it", lambda v: None if 1.0 <= v <= 100.0 else "must be in [1, 100] (d)")
    drop_height: float = _key(2.0, "d", "... the gap between the bottom of each batch and the highest disk under the source when the batch is placed, disks still falling (faster than 1 sqrt(g d)) left out: the fall height onto the heap", lambda v: None if 0.0 <= v <= 100.0 else "must be in [0, 100] (d)")
    batch: int = _key(8, "-", "... disks per batch", lambda v: None if isinstance(v, int) and 1 <= v <= 10000 else "must be an integer in [1, 10000]")
    interval: float = _key(4.0, "t*", "... time between two batches (the pour rate is batch / interval); the last batch falls for one interval, then the collapse stage holds the heap until it arrests (docs/repose.md)", _positive)


@dataclass(frozen=True)
class Run:
    seed: int = _key(1, "-", "random seed (placement, sizes); same seed and config give bit-identical results", _seed)
    output: str = _key("run.h5", "path", "collapse run file (relative to the config file); the settled column goes to <stem>_prepared.h5")
    integrator: str = _key("verlet", "-", "time integrator: 'verlet' (velocity Verlet, second order) or 'euler' (symplectic Euler: the same positions, velocities and energies first order)", _integrator)
    dt_fraction: float = _key(0.1, "-", "time step / binary collision time of the stiffest pair (smallest disk on a wall); default: the publication row of README 'Speed and accuracy'", _dt_fraction)
    max_time: float = _key(300.0, "t*", "longest collapse time; runs stop earlier at arrest", _positive)
    output_interval: float = _key(1.0, "t*", "trajectory and energy frame interval", _positive)
    neighbor_skin: float = _key(0.5, "d", "Verlet skin of the neighbour list (no result depends on it; 0.5 d rebuilds the lists least often for their cost at dt = t_c/10)", _positive)
    arrest_kinetic_energy: float = _key(1e-5, "m g d", "deposit at rest when the mean kinetic energy per deposit disk is below this ...", _positive)
    arrest_extent_change: float = _key(0.05, "d", "... and its centre height and spread changed less than this over arrest_window", _positive)
    arrest_window: float = _key(2.0, "t*", "interval between arrest checks", _positive)
    arrest_checks: int = _key(3, "-", "... and all of this many consecutive check intervals were quiet (the deposit's members and extents unchanged): one quiet interval can be a creeping flank pausing", lambda v: None if isinstance(v, int) and 1 <= v <= 100 else "must be an integer in [1, 100]")
    arrest_min_deposit: float = _key(0.5, "-", "... and the deposit holds at least this fraction of the disks (a few disks resting early do not end the run)", lambda v: None if 0 <= v <= 1 else "must be in [0, 1]")
    arrest_max_creeping: float = _key(0.02, "-", "... and at most this fraction of the disks (and at least one) still move while they touch it: a flank still creeping holds the run open (1: it never does)", lambda v: None if 0 <= v <= 1 else "must be in [0, 1]")
    sleep: bool = _key(False, "-", "collapse only: resting disks fall asleep (frozen, like a glued disk, until their forces change: docs/sleep.md); off keeps the paper's model bit for bit")
    sleep_speed: float = _key(0.005, "sqrt(g d)", "... a disk is quiet while it and every disk it touches are slower than this (speed plus spin times radius; a quarter of the deposit's rest speed)", _positive)
    sleep_time: float = _key(1.0, "t*", "... and falls asleep after being quiet this long", _positive)
    wake_force: float = _key(0.5, "m g", "... a sleeper wakes when a disk it touches moves, or when its net force, or its torque / r, moves from what it was when it fell asleep by more than this many times its weight (a resting disk's net force vibrates by 0.1-0.5 m g)", _positive)
    progress_interval: float = _key(10.0, "s", "wall-clock seconds between progress lines on stderr", _positive)
    checkpoint_interval: float = _key(0.0, "t*", "simulated time between checkpoints (<output>.checkpoint, for --resume); 0: none on this count", _non_negative)
    checkpoint_wall_seconds: float = _key(300.0, "s", "wall-clock seconds between checkpoints (whichever of the two comes first); 0: none on this count", _non_negative)


@dataclass(frozen=True)
class Config:
    material: Material = field(default_factory=Material)
    contact: Contact = field(default_factory=Contact)
    column: Column = field(default_factory=Column)
    floor: Floor = field(default_factory=Floor)
    prepare: Prepare = field(default_factory=Prepare)
    pour: Pour = field(default_factory=Pour)
    run: Run = field(default_factory=Run)
    source: str = ""   # path of the TOML file ("" when built in code)
    text: str = ""     # the TOML text as read

    @property
    def base_dir(self) -> Path:
        return Path(self.source).resolve().parent if self.source else Path.cwd()

    @property
    def output_path(self) -> Path:
        p = Path(self.run.output)
        return p if p.is_absolute() else self.base_dir / p

    @property
    def prepared_path(self) -> Path:
        p = self.output_path
        return p.with_name(p.stem + "_prepared" + p.suffix)

    @property
    def wall_rolling_friction(self) -> float:
        wr = self.contact.wall_rolling_friction
        return self.contact.rolling_friction if wr is None else wr

    @property
    def wall_friction(self) -> float:
        wf = self.material.wall_friction
        return self.material.friction if wf is None else wf

    def flat(self) -> dict:
        """Flat {'table.key': value} of every key."""
        return {f"{name}.{k}": v for name in TABLES for k, v in dataclasses.asdict(getattr(self, name)).items()}

    def physics_tables(self) -> dict:
        """Flat {'table.key': value} of every key that determines the settled column
        (compared when a collapse starts from a prepared file)."""
        flat = {f"{name}.{k}": v for name in ("material", "contact", "column", "prepare", "pour")
                for k, v in dataclasses.asdict(getattr(self, name)).items()}
        flat.update({f"floor.{k}": v for k, v in dataclasses.asdict(self.floor).items()})
        flat.update({f"run.{k}": getattr(self.run, k) for k in ("seed", "integrator", "dt_fraction", "neighbor_skin")})
        return flat


# keys that may change between a checkpoint and its resumption without changing the result
RESUME_FREE = ("run.progress_interval", "run.checkpoint_interval", "run.checkpoint_wall_seconds",
               "prepare.max_time", "run.max_time")


def config_differences(made: Config, now: Config, scope: str, ignore: tuple = ()) -> list[str]:
    """"Same config", decided in one place: the dotted keys whose values differ between the
    config stored in a file (``made``) and ``now``, in file order. ``scope`` "resume": every
    key but RESUME_FREE (may a checkpoint be continued bit-identically?); "physics": the keys
    of physics_tables() (was a prepared column made with this physics?). Keys starting with
    a prefix in ``ignore`` are left out."""
    if scope == "resume":
        a, b = made.flat(), now.flat()
        keys = [k for k in b if k not in RESUME_FREE]
    elif scope == "physics":
        a, b = made.physics_tables(), now.physics_tables()
        keys = list(b)
    else:
        raise ValueError(f"scope {scope!r}: 'resume' or 'physics'")
    return [k for k in keys if not k.startswith(tuple(ignore)) and a.get(k) != b[k]]


MAX_STEPS = 2.0 ** 31   # most time steps one stage may need
# The measured accuracy range (docs/speed_accuracy.md): deposits within the seed noise at
# dt = t_c/10 with kL* = 1e5 or 6.91e5; R_f 6-9 % long at t_c/5; kL* = 1e4 leaves overlaps of
# 4 % of d and R_f up to 20 % long. Beyond these, config_warnings warns.
ACCURATE_DT_FRACTION = 0.1
ACCURATE_STIFFNESS = 1.0e5
MAX_PACKING = math.pi / (2.0 * math.sqrt(3.0))   # densest packing of equal disks

TABLES = {"material": Material, "contact": Contact, "column": Column, "floor": Floor,
          "prepare": Prepare, "pour": Pour, "run": Run}

_TYPE_NAMES = {float: "a number", int: "an integer", str: "a string", bool: "true or false"}


def _base_type(f: dataclasses.Field):
    t = f.type if not isinstance(f.type, str) else eval(f.type, {"Optional": Optional})  # noqa: S307
    args = getattr(t, "__args__", None)
    if args:  # Optional[X]
        return next(a for a in args if a is not type(None))
    return t


def _coerce(value: Any, typ, where: str, errors: list, strict: bool = True):
    if typ is bool:
        if not isinstance(value, bool):
            errors.append(f"{where} = {value!r}: must be {_TYPE_NAMES[bool]}")
            return None
        return value
    if typ is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            errors.append(f"{where} = {value!r}: must be {_TYPE_NAMES[float]}")
            return None
        value = float(value)
        if not math.isfinite(value):
            errors.append(f"{where} = {value!r}: must be finite")
            return None
        return value
    if typ is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer() and not strict:
                return int(value)   # configs stored by older versions, which took 600.0
            hint = f" (write {int(value)}, not {value!r})" if isinstance(value, float) and value.is_integer() else ""
            errors.append(f"{where} = {value!r}: must be {_TYPE_NAMES[int]}{hint}")
            return None
        return value
    if typ is str:
        if not isinstance(value, str):
            errors.append(f"{where} = {value!r}: must be {_TYPE_NAMES[str]}")
            return None
        return value
    raise TypeError(typ)


def _suggest(name: str, options) -> str:
    close = difflib.get_close_matches(name, list(options), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def build_config(data: dict, source: str = "", text: str = "", strict: bool = True) -> Config:
    """Validate a parsed TOML mapping and return a Config; raise GranucolError listing
    every problem found, each as 'file: table.key = value: reason' (one line per bad key:
    the checks that combine keys run only when every key is fine, so that a bad or
    misplaced key does not also show up as a missing one). ``strict=False`` (configs stored
    in run files) still takes integer-valued floats for integers, as older versions did."""
    errors: list[str] = []
    prefix = f"{source}: " if source else ""
    tables = {}
    for tname, tval in data.items():
        if tname not in TABLES:
            errors.append(f"unknown table [{tname}]{_suggest(tname, TABLES)}")
            continue
        if not isinstance(tval, dict):
            errors.append(f"'{tname}' must be a table [{tname}]")
            continue
        cls = TABLES[tname]
        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for key, value in tval.items():
            where = f"{tname}.{key}"
            if key not in fields:
                errors.append(f"unknown key {where}{_suggest(key, fields)}")
                continue
            f = fields[key]
            v = _coerce(value, _base_type(f), where, errors, strict)
            if v is None:
                continue
            check = f.metadata.get("check")
            problem = check(v) if check else None
            if problem:
                errors.append(f"{where} = {value!r}: {problem}")
                continue
            kwargs[key] = v
        tables[tname] = cls(**kwargs)
    if errors:
        raise GranucolError("\n".join(prefix + e for e in errors))
    cfg = Config(**tables, source=source, text=text)
    errors += _cross_checks(cfg)
    if errors:
        raise GranucolError("\n".join(prefix + e for e in errors))
    return cfg


def _law_checks(cfg: Config) -> list:
    """The contact laws' own cross-checks (each law module's check(cfg))."""
    from granucol.kernels.model import law_module
    if _law("normal", cfg.contact.normal) or (cfg.contact.tangential is not None
                                              and _law("tangential", cfg.contact.tangential)):
        return []       # an unknown law is reported by its key's check
    normal = law_module("normal", cfg.contact.normal)
    tangential = law_module("tangential", cfg.contact.tangential or normal.TANGENTIAL_DEFAULT)
    return normal.check(cfg) + tangential.check(cfg)


class _NoGeometry(Exception):
    """column.packing = 'file': there is no geometry to check in the config."""


def _cross_checks(cfg: Config) -> list:
    errors = []
    col = cfg.column
    if col.half_width is not None and col.n_particles is not None:
        errors.append("column.half_width and column.n_particles are both given: give one")
    errors += _law_checks(cfg)
    if not cfg.run.output.endswith((".h5", ".hdf5")):
        errors.append(f"run.output = {cfg.run.output!r}: must end in .h5 or .hdf5")
    if col.packing_fraction > MAX_PACKING:
        errors.append(f"column.packing_fraction = {col.packing_fraction!r}: more disks than fit; "
                      f"disks cannot pack denser than {MAX_PACKING:.4f} (hexagonal)")
    errors += _floor_checks(cfg)
    from granucol.core.model import column_geometry, max_dt_fraction, model_parameters  # no numba import
    if col.packing == "file" and not col.packing_file:
        errors.append("column.packing = 'file': give column.packing_file (a prepared .h5 run file or a LAMMPS dump)")
    elif col.packing != "file" and col.packing_file is not None:
        errors.append(f"column.packing_file = {col.packing_file!r}: set column.packing = \"file\" to start "
                      f"from it (column.packing is {col.packing!r})")
    errors += _pour_checks(cfg)
    if cfg.prepare.cut_from is not None and (col.packing != "random" or cfg.floor.kind != "flat"):
        errors.append(f"prepare.cut_from = {cfg.prepare.cut_from!r}: a cut column is the default packing "
                      f"(column.packing = \"random\") on the flat floor (column.packing is {col.packing!r}, "
                      f"floor.kind {cfg.floor.kind!r})")
    try:
        if col.packing in ("file", "pour"):   # the file's column, or a heap: no column geometry
            raise _NoGeometry
        n, r0 = column_geometry(cfg)
        if n < 2:
            errors.append(f"column: the geometry gives N = {n} disks; need at least 2")
        elif n > 2_000_000:
            errors.append(f"column: the geometry gives N = {n} disks; at most 2000000")
        elif r0 < 1.0 + cfg.material.size_spread:
            errors.append(f"column: the geometry gives R0 = {r0:.3g} d, narrower than the largest disk")
        elif col.stripes > n:
            errors.append(f"column.stripes = {col.stripes!r}: more stripes than disks (N = {n})")
    except _NoGeometry:
        pass
    except (ValueError, OverflowError) as exc:
        errors.append(f"column: {exc}")
        if not errors and not (math.isfinite(r0) and math.isfinite(r0 * col.aspect_ratio)):
            errors.append(f"column: the geometry gives R0 = {r0:.3g} d, H0 = {r0 * col.aspect_ratio:.3g} d (not finite)")
    if not errors:
        prm = model_parameters(cfg)
        limit = max_dt_fraction(prm)
        bad = [k for k, v in prm.as_dict().items()
               if isinstance(v, float) and not (math.isfinite(v) and v >= 0)]
        longest = max(cfg.prepare.max_time, cfg.run.max_time)
        if bad or not (prm.dt > 0 and limit > 0):
            errors.append(f"contact.stiffness = {cfg.contact.stiffness!r}, material.restitution = "
                          f"{cfg.material.restitution!r}: derived {', '.join(bad) or 'time step'} not finite or zero")
        elif longest / prm.dt > MAX_STEPS:
            which = "prepare.max_time" if cfg.prepare.max_time >= cfg.run.max_time else "run.max_time"
            errors.append(f"{which} = {longest!r}: {longest / prm.dt:.3g} steps of {prm.dt:.3g} t*, more than "
                          f"{MAX_STEPS:.3g}; lower it or contact.stiffness")
        elif _interval_errors(cfg, prm.dt):
            errors += _interval_errors(cfg, prm.dt)
        elif cfg.run.dt_fraction > limit:
            errors.append(f"run.dt_fraction = {cfg.run.dt_fraction!r}: above the measured stability limit "
                          f"{limit:.3g} of {cfg.run.integrator} for these springs (restitution "
                          f"{prm.restitution:.3g}); use run.dt_fraction <= {limit:.3g}, "
                          f"and <= {ACCURATE_DT_FRACTION:g} for accurate deposits (README, 'Speed and accuracy')")
    if not errors and col.packing not in ("file", "pour") and cfg.prepare.cut_from is None:
        errors += _placement_errors(cfg, n, r0)
    return errors


def _pour_checks(cfg: Config) -> list:
    """[pour] keys only with column.packing = 'pour'; a pour needs column.n_particles (the
    heap's size) and no column.half_width (the source's width is pour.source_width)."""
    col, given = cfg.column, [f.name for f in dataclasses.fields(Pour)
                              if getattr(cfg.pour, f.name) != f.default]
    if col.packing != "pour":
        return [f"pour.{given[0]} = {getattr(cfg.pour, given[0])!r}: a pour key; set column.packing = "
                f"\"pour\" to use it (column.packing is {col.packing!r})"] if given else []
    errors = []
    if col.n_particles is None:
        errors.append("column.packing = 'pour': give column.n_particles (the disks poured)")
    elif cfg.pour.batch > col.n_particles:
        errors.append(f"pour.batch = {cfg.pour.batch!r}: more than column.n_particles = {col.n_particles!r}")
    if col.half_width is not None:
        errors.append(f"column.half_width = {col.half_width!r}: not used by a pour (its source is "
                      f"pour.source_width wide); remove it")
    return errors


def _interval_errors(cfg: Config, dt: float) -> list:
    """Frame intervals shorter than a step (a frame every step fills a disk)."""
    return [f"{key} = {v!r}: shorter than the time step dt = {dt:.3g} t* (a frame every step); "
            f"use {key} >= {dt:.3g}, typically 1 t* or more"
            for key, v in (("prepare.output_interval", cfg.prepare.output_interval),
                           ("run.output_interval", cfg.run.output_interval)) if v < dt]


def _placement_errors(cfg: Config, n: int, r0: float) -> list:
    """A placement grid so sparse that its top disks would fall onto the settling column
    fast enough to overlap deeper than a run allows (model.impact_overlap); the refusal
    gives the largest pitch that passes."""
    from granucol.core.model import MAX_OVERLAP, impact_overlap, placement_drop
    s, k, a = cfg.material.size_spread, cfg.contact.stiffness, cfg.column.aspect_ratio
    pitch = cfg.prepare.placement_pitch

    def overlap(p):
        return impact_overlap(placement_drop(n, r0, s, p, a)[1], s, k)
    if overlap(pitch) <= MAX_OVERLAP:
        return []
    top, drop = placement_drop(n, r0, s, pitch, a)
    what = (f"prepare.placement_pitch = {pitch!r}: disks placed up to {top:.3g} d high fall up to "
            f"{drop:.3g} d onto the settling column, overlapping it by about {overlap(pitch):.2g} of "
            f"the radius (a run stops at {MAX_OVERLAP:g})")
    if overlap(1.0) > MAX_OVERLAP:
        return [f"{what}, even at the densest pitch 1; raise contact.stiffness (now {k:g}) or "
                f"make the column lower"]
    lo, hi = 1.0, pitch
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if overlap(mid) <= MAX_OVERLAP else (lo, mid)
    return [f"{what}; use prepare.placement_pitch <= {math.floor(lo * 100) / 100:g} (default 1.15)"]


def _floor_checks(cfg: Config) -> list:
    """[floor]: glued keys only with kind = 'glued'; fixed disks that do not overlap, and a gap
    between them that holds the smallest column disk above the flat floor."""
    fl = cfg.floor
    if fl.kind != "glued":
        given = [k for k in ("glued_diameter", "glued_spacing") if getattr(fl, k) is not None]
        return [f"floor.{given[0]} = {getattr(fl, given[0])!r}: a glued-floor key; set floor.kind = "
                f"\"glued\" to use it (floor.kind is {fl.kind!r})"] if given else []
    dg, s = fl.diameter, fl.spacing
    r_min, big_r = 0.5 * (1.0 - cfg.material.size_spread), 0.5 * dg
    if s < dg * (1 - 1e-12):
        return [f"floor.glued_spacing = {s!r}: below floor.glued_diameter = {dg!r}; the fixed disks "
                f"would overlap (use a spacing >= the diameter; equal: touching)"]
    gap = s - dg
    if gap >= 2.0 * r_min:
        return [f"floor.glued_spacing = {s!r}: the gap {gap:.4g} d between glued disks lets the smallest "
                f"column disk ({2 * r_min:.4g} d, material.size_spread = {cfg.material.size_spread:g}) "
                f"fall through; use a spacing below {dg + 2 * r_min:.4g} d"]
    sink = big_r + math.sqrt((big_r + r_min) ** 2 - (0.5 * s) ** 2) - r_min   # bottom of it in a pocket
    if sink <= 0.0:
        return [f"floor.glued_spacing = {s!r}: the smallest column disk would sink to the flat floor "
                f"between glued disks of diameter {dg:g} d; use a smaller spacing or larger glued disks"]
    return []


def config_warnings(cfg: Config) -> list[str]:
    """Settings that run but lie outside the measured accuracy range (docs/speed_accuracy.md)."""
    warn = []
    if cfg.run.dt_fraction > ACCURATE_DT_FRACTION * (1 + 1e-9):
        warn.append(f"run.dt_fraction = {cfg.run.dt_fraction:g} is above {ACCURATE_DT_FRACTION:g}, beyond "
                    f"the measured accuracy range: deposits may differ from converged ones by more "
                    f"than the seed-to-seed noise (README, 'Speed and accuracy')")
    if cfg.contact.stiffness < ACCURATE_STIFFNESS * (1 - 1e-9):
        warn.append(f"contact.stiffness = {cfg.contact.stiffness:g} is below {ACCURATE_STIFFNESS:g}, beyond "
                    f"the measured accuracy range (overlaps above ~1 % of d; README, 'Speed and accuracy')")
    return warn


def load_config(path) -> Config:
    """Read and validate a TOML config file; GranucolError on any problem."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise GranucolError(f"{p}: config file not found") from None
    except OSError as exc:
        raise GranucolError(f"{p}: cannot read config: {exc.strerror or exc}") from None
    if raw.startswith(b"\x89HDF"):
        raise GranucolError(f"{p}: an HDF5 file (a run file?), not a config; give the TOML config "
                            f"the run was made from")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise GranucolError(f"{p}: not a text file, not a config ({exc.reason} at byte {exc.start})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise GranucolError(f"{p}: malformed TOML: {exc}") from None
    if "sweep" in data and "axes" in data:
        raise GranucolError(f"{p}: a sweep file, not a config; run it with 'granucol sweep {p}'")
    return build_config(data, source=str(p), text=text)


def config_from_text(text: str, source: str = "") -> Config:
    """Parse and validate TOML text (used for configs stored inside run files)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise GranucolError(f"{source or 'config'}: malformed TOML: {exc}") from None
    return build_config(data, source=source, text=text, strict=False)


def keys_markdown() -> str:
    """README's table of every config key, its unit, default and meaning."""
    rows = ["| key | unit | default | meaning |", "|---|---|---|---|"]
    for tname, cls in TABLES.items():
        for f in dataclasses.fields(cls):
            default = f.default
            shown = ("—" if default is None else str(default).lower() if isinstance(default, bool)
                     else f"{default:.6g}" if isinstance(default, float)
                     else repr(default) if isinstance(default, str) else str(default))
            rows.append(f"| `{tname}.{f.name}` | {f.metadata['unit']} | {shown} | {f.metadata['doc']} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(keys_markdown())
