"""A contact model: one normal law, one tangential law and one rolling law, composed.

Owns: the registry of laws (register adds a module), the layout of the packed parameter array
and of the history block, and the map between a law's history columns and the arrays of a
State.

Each law is a module (walton_braun, hooke, cundall_strack, ...) that declares what REQUIRED
lists (kernels/__init__.py says what each means): among them derive(cfg), its fields of the
ModelParameters, check(cfg), its cross-checks of a config, PARAMETERS (names of its packed
parameters), HISTORY (names of its history columns), LOSS (the name of its one loss channel),
parameters(ModelParameters) -> values, make(P) -> its kernel functions (load, force or
torque, stored), with its parameters at prm[P:] (load gives them as a tuple, which the other
functions unpack by name); the kernels hand each function its history value and store the one it returns
    (its stored-energy function must give +0.0 for a zero history: kernels/step.py books an
    open pair's opening loss from it without testing whether the pair just opened); a rolling
    law declares ACTIVE (False: the kernels are built without rolling code); a law may
    declare MARKS_CONTACT (a normal law: its history is not zero after any step with an
    overlap, and its force zero after a step without) or UNLOADED_ZERO (a tangential or
    rolling law: its spring is zero after a step without normal force); with all three laws
    so marked, the step passes by the open pairs whose normal history is zero (step.py).
A ContactModel lays the laws out one after the other: the packed array ``prm`` (float64) holds
first the GLOBAL entries (named indices below), then the normal law's parameters, the
tangential law's and the rolling law's. A law keeps at most one history value per contact; the
history block of a pair list is hist[H, P] (float64; row 0 the normal law's column, row 1 the
tangential law's, zeros for a law without history; with a rolling law, H = 3 and row 2 its
column; without one, contact.rolling_friction = 0, H = 2 and the kernels hold no rolling code),
and the kernels receive its rows as 1-D arrays
(numba ran the pair loop 1.8x slower on a 2-D block, 1.7x on a tuple of arrays; CHANGELOG.md).
The same model, with the same functions, evaluates disk-disk pairs and
disk-wall contacts (the floor and the two side walls; their history is whist[H, 3 N], column
w N + i for disk i and wall w = FLOOR, LEFT, RIGHT).

Loss channels: the normal law's loss is booked into a State's ``diss_hyst``, the
tangential law's into ``diss_fric`` and the rolling law's into ``diss_roll`` (for walton_braun,
cundall_strack and rolling_spring the hysteresis loss, the friction work and the rolling work).
History columns map onto a State's arrays by name (STATE_HISTORY): ``delta_max`` ->
contact_dmax / wall_dmax, ``xi`` -> contact_xi / wall_xi, ``phi`` -> contact_phi / wall_phi (a
law with another history column needs a State array for it).
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

# the registry: law name -> the module that holds it (imported on first use; register adds one)
NORMAL_LAWS = {"walton_braun": f"{__package__}.walton_braun", "hooke": f"{__package__}.hooke"}
TANGENTIAL_LAWS = {"cundall_strack": f"{__package__}.cundall_strack",
                   "linear_history": f"{__package__}.linear_history"}
ROLLING_LAWS = {"none": f"{__package__}.no_rolling", "rolling_spring": f"{__package__}.rolling_spring"}
LAW_TABLES = {"normal": NORMAL_LAWS, "tangential": TANGENTIAL_LAWS, "rolling": ROLLING_LAWS}
# what a law module declares (kernels/__init__.py lists what each means)
REQUIRED = {"normal": ("NAME", "CONFIG_KEYS", "TANGENTIAL_DEFAULT", "PARAMETERS", "HISTORY",
                       "LOSS", "derive", "check", "parameters", "collision_time", "make"),
            "tangential": ("NAME", "CONFIG_KEYS", "PARAMETERS", "HISTORY", "LOSS", "derive",
                           "check", "parameters", "make"),
            "rolling": ("NAME", "PARAMETERS", "HISTORY", "LOSS", "ACTIVE", "parameters", "make")}

# global entries of the packed parameter array
GLOBAL = ("dt", "gravity", "mu", "mu_wall", "h_open", "h_close", "quarter_skin2", "sleep_speed",
          "sleep_steps", "wake_force2")
(DT, GRAVITY, MU, MU_WALL, H_OPEN, H_CLOSE, QUARTER_SKIN2, SLEEP_SPEED, SLEEP_STEPS,
 WAKE_FORCE2) = range(len(GLOBAL))

# history column name -> (State array of disk-disk rows, State array [N, 3] of wall history)
STATE_HISTORY = {"delta_max": ("contact_dmax", "wall_dmax"), "xi": ("contact_xi", "wall_xi"),
                 "phi": ("contact_phi", "wall_phi")}


def law_module(kind: str, name: str):
    """The module of a registered law (kind 'normal', 'tangential' or 'rolling')."""
    table = LAW_TABLES[kind]
    if name not in table:
        raise ValueError(f"unknown {kind} law {name!r}; choose from {', '.join(table)}")
    return importlib.import_module(table[name])


def register(kind: str, module) -> None:
    """Add a law module (imported, its NAME new or already its own) to the registry: the
    config then accepts contact.normal or contact.tangential = NAME (a rolling law is chosen
    by model_of). Raises ValueError for an unknown kind, a module that lacks a declaration of
    REQUIRED, or a NAME taken by another module."""
    if kind not in LAW_TABLES:
        raise ValueError(f"unknown kind of law {kind!r}; choose from {', '.join(LAW_TABLES)}")
    missing = [a for a in REQUIRED[kind] if not hasattr(module, a)]
    if missing:
        raise ValueError(f"{module.__name__} is no {kind} law: it lacks {', '.join(missing)}")
    table, name = LAW_TABLES[kind], module.NAME
    if table.get(name, module.__name__) != module.__name__:
        raise ValueError(f"the {kind} law {name!r} is {table[name]}, not {module.__name__}")
    table[name] = module.__name__


@dataclass(frozen=True)
class ContactModel:
    """The laws of a model and the layout of its parameters and history."""
    normal: str = "walton_braun"
    tangential: str = "cundall_strack"
    rolling: str = "none"

    @property
    def laws(self):
        """The law modules (normal, tangential, rolling)."""
        return (law_module("normal", self.normal), law_module("tangential", self.tangential),
                law_module("rolling", self.rolling))

    @property
    def rolls(self) -> bool:
        """Whether the model has a rolling law (its kernels then carry the rolling code)."""
        return self.laws[2].ACTIVE

    @property
    def parameter_names(self) -> tuple:
        return GLOBAL + sum((tuple(law.PARAMETERS) for law in self.laws), ())

    def offsets(self) -> tuple[int, int, int]:
        """(first parameter of the normal law, of the tangential law, of the rolling law)."""
        n, t, r = self.laws
        pn = len(GLOBAL)
        return pn, pn + len(n.PARAMETERS), pn + len(n.PARAMETERS) + len(t.PARAMETERS)

    @property
    def history_names(self) -> tuple:
        """Name of the history column of each slot (normal, tangential[, rolling]); None: a law
        without history. The rolling slot exists only in a model with a rolling law."""
        laws = self.laws if self.rolls else self.laws[:2]
        assert all(len(law.HISTORY) <= 1 for law in laws), "a law keeps at most one history value"
        return tuple(law.HISTORY[0] if law.HISTORY else None for law in laws)

    @property
    def width(self) -> int:
        """H, the number of history slots (one per law: 2, or 3 with a rolling law)."""
        return 3 if self.rolls else 2

    def index(self, name: str) -> int:
        """Position of a named entry in the packed parameter array."""
        return self.parameter_names.index(name)

    def pack(self, p, h_open: float, h_close: float) -> np.ndarray:
        """The packed parameter array of ModelParameters p (h_open, h_close in units of dt)."""
        glob = (p.dt, p.gravity, p.friction, p.wall_friction, h_open * p.dt, h_close * p.dt,
                0.25 * p.neighbor_skin ** 2, p.sleep_speed, float(p.sleep_steps),
                p.wake_force ** 2)
        out = np.array(glob + sum((tuple(law.parameters(p)) for law in self.laws), ()), float)
        assert out.size == len(self.parameter_names)
        return out

    # -- history <-> State -----------------------------------------------------------------
    def history_from_state(self, columns: dict) -> np.ndarray:
        """Rows [K, H] from a State's per-contact (or per-wall, flattened) arrays, given by
        history column name (``{"xi": ..., "delta_max": ..., "phi": ...}``, each [K])."""
        k = np.asarray(next(iter(columns.values()))).size
        out = np.zeros((k, self.width))
        for c, name in enumerate(self.history_names):
            if name is not None:
                out[:, c] = np.asarray(columns[name]).ravel()
        return out

    def history_to_state(self, rows: np.ndarray) -> dict:
        """{history column name: array [K]} for every name of STATE_HISTORY, from rows [K, H];
        a column the model lacks is zero."""
        res = {name: np.zeros(rows.shape[0]) for name in STATE_HISTORY}
        for c, name in enumerate(self.history_names):
            if name is not None:
                res[name] = rows[:, c].copy()
        return res


def model_of(params) -> ContactModel:
    """The ContactModel of ModelParameters (its normal_law and tangential_law; the rolling
    spring when a rolling friction is not zero)."""
    rolling = (getattr(params, "rolling_friction", 0.0) > 0.0
               or getattr(params, "wall_rolling_friction", 0.0) > 0.0)
    return ContactModel(getattr(params, "normal_law", "walton_braun"),
                        getattr(params, "tangential_law", "cundall_strack"),
                        "rolling_spring" if rolling else "none")
