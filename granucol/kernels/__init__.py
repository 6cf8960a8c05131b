"""The numerical kernels, around a contact model that is one module per law.

Modules (each opens with what it owns, its inputs and outputs):
    model           ContactModel: one normal, one tangential and one rolling law; the registry
                    of laws (register adds one), the packed parameter array with named
                    indices, the history block hist[H, P] (H = 2, or 3 with a rolling law; P
                    pairs), the names of its history columns and loss roles
    walton_braun    normal law: hysteretic linear spring (the default)
    hooke           normal law: linear spring-dashpot, as LAMMPS gran/hooke/history
    cundall_strack  tangential law: linear spring and Coulomb slider (the default)
    linear_history  tangential law: spring-dashpot and Coulomb cap, as LAMMPS
    no_rolling      rolling law: none (the default, contact.rolling_friction = 0; the kernels
                    are built without rolling code)
    rolling_spring  rolling law: elastic-plastic rolling spring, its couple capped at
                    mu_r R* F_n
    capped_spring   the capped spring with its trapezoidal loss, shared by cundall_strack,
                    linear_history and rolling_spring
    records         the named records the step kernels take (Disks, Lists, History, Walls,
                    Books)
    cells           cell binning and neighbour lists (CSR, ordered by persistent id)
    history         contact history carried over rebuilds (hash table keyed by pair id)
    step            pair forces, per-disk gather with walls and kicks, the step loop,
                    built once per model with the laws' functions inlined
A law is a module; what it declares (model.REQUIRED lists it by kind):
    NAME            its name in the config (contact.normal, contact.tangential)
    CONFIG_KEYS     the config keys it reads
    derive(cfg)     its fields of core.model.ModelParameters (a tangential law's also from the
                    normal law's: derive(cfg, normal)); a normal law also collision_time(m, p)
                    and TANGENTIAL_DEFAULT
    check(cfg)      its cross-checks of a config (a list of error messages)
    PARAMETERS, parameters(p)   the names and values of its packed parameters
    HISTORY, LOSS   the name of its history column (at most one) and of its loss channel's
                    role: the keys of a State's history block and losses (model.py)
    make(P)         its kernel functions (load, force or torque, stored), parameters at prm[P:]
    (a rolling law also ACTIVE; the flags MARKS_CONTACT and UNLOADED_ZERO are optional: model.py)
A new law is a new module registered with model.register(kind, module) (the built-in laws are
in model.NORMAL_LAWS, TANGENTIAL_LAWS and ROLLING_LAWS); tests/constant_dashpot_law.py is one
kept outside the package.
"""
