"""granucol: DEM simulation of the collapse of a 2D granular column.

Modules: config (TOML), model (derived parameters, units), contact (scalar laws), neighbors,
history, forces, integrate (kernels), simulation (state and stepping), stages (prepare and
collapse), runfile (HDF5 / H5MD), analysis, plotting, reference (plain float64 path), cli.
"""
import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"


def _numba_cache_dir() -> str:
    """A numba cache folder keyed by a hash of this package's sources.

    Numba's own cache does not notice when a function it inlined from another file changes,
    so stale machine code could survive an upgrade or an edit; a new folder per source
    version avoids that. NUMBA_CACHE_DIR set by the user wins.
    """
    here = Path(__file__).parent
    digest = hashlib.sha1()
    for p in sorted(here.glob("*.py")):
        digest.update(p.name.encode())
        digest.update(p.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return str(base / "granucol" / "numba" / f"{__version__}-{digest.hexdigest()[:12]}")


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
