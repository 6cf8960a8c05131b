"""The numerical kernels, around a contact model that is one module per law.

Modules (each opens with what it owns, its inputs and outputs):
    model           ContactModel: one normal, one tangential and one rolling law; the packed
                    parameter array with named indices, the history block hist[H, P] (H = 2,
                    or 3 with a rolling law; P pairs) and its map onto a State
    walton_braun    normal law: hysteretic linear spring (the default)
    hooke           normal law: linear spring-dashpot, as LAMMPS gran/hooke/history
    cundall_strack  tangential law: linear spring and Coulomb slider (the default)
    linear_history  tangential law: spring-dashpot and Coulomb cap, as LAMMPS
    no_rolling      rolling law: none (the default, contact.rolling_friction = 0; the kernels
                    are built without rolling code)
    rolling_spring  rolling law: elastic-plastic rolling spring, its couple capped at
                    mu_r R* F_n
    cells           cell binning and neighbour lists (CSR, ordered by persistent id)
    history         contact history carried over rebuilds (hash table keyed by pair id)
    step            pair forces, per-disk gather with walls and kicks, the step loop,
                    built once per model with the laws' functions inlined
A new law is a new module that declares NAME, PARAMETERS, HISTORY, LOSS, parameters(p) and
make(P) (its kernel functions, with its parameters at prm[P:]; a rolling law also ACTIVE),
registered in model.NORMAL_LAWS, model.TANGENTIAL_LAWS or model.ROLLING_LAWS.
"""
