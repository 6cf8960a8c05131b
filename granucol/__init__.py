"""granucol: DEM simulation of the collapse of a 2D granular column.

The Python API (api.py) is exported here: ``granucol.load_config``, ``granucol.prepare``,
``granucol.collapse``, ``granucol.open_run`` (imported on first use, so that ``import
granucol`` stays light). Subpackages, each importing only from those before it:
kernels (numba: the contact laws, cells, history, the step), core (config, model parameters,
state and Simulation, progress), io (run files, checkpoints, locks, exports), analysis
(deposit measures, fits, figures), pipeline (packings, the prepare and collapse stages),
study (sweeps), checks (verify, the float64 reference, stability, bench); then api and cli.
"""
import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"
_API = ("load_config", "prepare", "collapse", "open_run", "Run")


def __getattr__(name):
    if name in _API:
        from granucol import api
        return getattr(api, name)
    raise AttributeError(f"module 'granucol' has no attribute {name!r}")


# What numba compiles: the kernels package, which imports nothing else of granucol, and the
# deposit analysis's cluster labels (a file of its own that imports nothing). Keep this in
# step with `grep -rln "njit" granucol/` when compiled code moves.
_COMPILED = ("kernels", "analysis/clusters.py")


def _kernel_sources_digest(root: Path) -> str:
    """sha1 of the compiled sources (names and bytes) under the package folder ``root``; the
    other modules (the command line, help strings, io, docs) do not change the compiled code."""
    digest = hashlib.sha1()
    for entry in _COMPILED:
        where = root / entry
        for p in sorted(where.rglob("*.py")) if where.is_dir() else [where]:
            digest.update(str(p.relative_to(root)).encode())
            digest.update(p.read_bytes())
    return digest.hexdigest()


def _numba_cache_dir() -> str:
    """A numba cache folder keyed by a hash of the kernels' sources.

    Numba's own cache does not notice when a function it inlined from another file changes,
    so stale machine code could survive an upgrade or an edit; a new folder per version of the
    kernels avoids that, and an edit elsewhere in the package keeps the compiled kernels.
    NUMBA_CACHE_DIR set by the user wins.
    """
    digest = _kernel_sources_digest(Path(__file__).parent)
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return str(base / "granucol" / "numba" / f"{__version__}-{digest[:12]}")


def _preload_tbb():
    """Make Intel TBB (the `tbb` wheel, a dependency on x86-64 Linux) loadable as numba's
    threading layer. The wheel puts libtbb.so.12 in <prefix>/lib, which the dynamic linker
    does not search; loading it here by path lets numba's default layer order (tbb, omp,
    workqueue) find it. TBB matters on a busy machine: with OpenMP, every parallel region
    waits for a descheduled thread (measured: 0.4-2.4 ms per region on 2 loaded cores, against
    2 us with TBB). Nothing happens when NUMBA_THREADING_LAYER is set or TBB is absent."""
    if os.environ.get("NUMBA_THREADING_LAYER", "default") != "default":
        return
    import ctypes
    import site
    import sys
    bases = [sys.prefix, sys.base_prefix, getattr(site, "USER_BASE", None) or ""]
    for base in bases:
        lib = Path(base) / "lib" / "libtbb.so.12"
        if lib.exists():
            try:
                ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
                return
            except OSError:
                continue


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
    if "numba" in sys.modules:   # imported first: it read its config already; the kernels'
        sys.modules["numba"].config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]   # caches are made later
_preload_tbb()
