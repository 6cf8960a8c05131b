"""Files.

Modules:
    runfile      H5MD run files: written by a stage, checked on read (RunFile)
    checkpoint   checkpoints and the typed resume state
    lock         the lock of an output (one writer per output)
    export       exports for other tools: XDMF sidecar, VTK point files, CSV of the report and
                 the deposit; the frame helpers every export uses
    lammps_dump  LAMMPS text dumps, read (packings, bench scenes) and written (export)

May import: granucol.errors, granucol.core.
"""
