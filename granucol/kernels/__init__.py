"""The numerical kernels, around a contact model that is one module per law.

Modules (each opens with what it owns, its inputs and outputs):
    model           ContactModel: which normal and tangential law, the packed parameter array
                    with named indices, the history block [H, P] and its map onto a State
    walton_braun    normal law: hysteretic linear spring (the default)
    hooke           normal law: linear spring-dashpot, as LAMMPS gran/hooke/history
    cundall_strack  tangential law: linear spring and Coulomb slider (the default)
    linear_history  tangential law: spring-dashpot and Coulomb cap, as LAMMPS
    cells           cell binning and neighbour lists (CSR, ordered by persistent id)
    history         contact history carried over rebuilds (hash table keyed by pair id)
    step            pair forces, per-disk gather with walls and kicks, the step loop,
                    built once per model with the laws' functions inlined
A new law is a new module that declares NAME, PARAMETERS, HISTORY, LOSS, parameters(p) and
make(P, H), registered in model.NORMAL_LAWS or model.TANGENTIAL_LAWS.
"""
