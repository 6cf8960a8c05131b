"""A contact model: one normal law, one tangential law and one rolling law, composed.

Owns: the registry of laws (register adds a module), the layout of the packed parameter array
and of the history block, and the names of the model's history columns and loss channels.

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

The State's books by name (core/simulation.py): its history block holds one array per history
column of the model, named by the laws' HISTORY (State.contact_history {name: [K]} for the
disk-disk rows, State.wall_history {name: [N, 3]} for the walls), and its losses one array [N]
per loss channel, named by the laws' LOSS (State.losses {role: [N]}): a law with a new history
column or a new loss role needs nothing outside its module and its registration. The roles of
the built-in laws:
    hysteresis  walton_braun: the area of the loading-unloading cycle (the default normal law)
    damping     hooke: the work of the viscous dashpot
    friction    cundall_strack, linear_history: the work of the Coulomb slider (and of
                linear_history's tangential dashpot)
    rolling     rolling_spring: the work of the capped rolling spring (no_rolling books none:
                its channel stays zero)
The run files keep an energy series ``dissipated_<role>`` per role (io/runfile.py), so the
default model's are dissipated_hysteresis, dissipated_friction and dissipated_rolling.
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

    @property
    def history_columns(self) -> tuple:
        """The names of the model's history columns, in slot order (the laws' HISTORY; a law
        without history has none): the keys of a State's contact_history and wall_history.
        ValueError when two laws name a column alike."""
        return _distinct("history column", self,
                         tuple(name for name in self.history_names if name is not None))

    @property
    def loss_roles(self) -> tuple:
        """The names of the loss channels (normal, tangential, rolling law's LOSS): the keys
        of a State's losses, in the order of the kernels' books (diss_n, diss_t, diss_r).
        ValueError when two laws name their loss alike."""
        return _distinct("loss role", self, tuple(law.LOSS for law in self.laws))

    # -- history <-> State -----------------------------------------------------------------
    def history_from_state(self, columns: dict, k: int) -> np.ndarray:
        """Rows [K, H] from a State's history block ({column name: array}, each K values
        when flattened: [K] disk-disk rows, or a wall block [3, N] with K = 3 N); a column of
        the model that ``columns`` lacks reads as zeros."""
        out = np.zeros((k, self.width))
        for c, name in enumerate(self.history_names):
            if name is not None and name in columns:
                out[:, c] = np.asarray(columns[name]).ravel()
        return out

    def history_to_state(self, rows: np.ndarray) -> dict:
        """{column name: array [K]} of every history column of the model (history_columns),
        from rows [K, H]."""
        return {name: rows[:, c].copy() for c, name in enumerate(self.history_names)
                if name is not None}

def _distinct(what: str, model: ContactModel, names: tuple) -> tuple:
    """names, when no two are alike (the State keeps one array per name)."""
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"the laws {model.normal}, {model.tangential} and {model.rolling} name "
                         f"the {what} {', '.join(map(repr, twice))} twice; each needs a name of its own")
    return names


def model_of(params) -> ContactModel:
    """The ContactModel of ModelParameters (its normal_law and tangential_law; the rolling
    spring when a rolling friction is not zero)."""
    rolling = (getattr(params, "rolling_friction", 0.0) > 0.0
               or getattr(params, "wall_rolling_friction", 0.0) > 0.0)
    return ContactModel(getattr(params, "normal_law", "walton_braun"),
                        getattr(params, "tangential_law", "cundall_strack"),
                        "rolling_spring" if rolling else "none")
