"""Writes that can fail: a full disk, a file size limit, a read-only folder.

HDF5 hides the system's reason (no space, file too large) under messages of its own, and an
HDF5 file whose write failed cannot be closed cleanly: h5py then reports every object it frees
("Exception ignored ... Can't decrement id ref count") and the library can crash when it shuts
down at exit. Every HDF5 write of a run goes through ``hdf5_write_guard``, which keeps those
reports off stderr and notes the failure (FAILED_WRITE), so that the command line ends the
process without the library's shutdown (cli.main) and says one line: ``write_failure``.
"""
from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from pathlib import Path

FAILED_WRITE = False   # an HDF5 write of this process failed (see note_failed_write)


def _h5py_dealloc(exc) -> bool:
    return isinstance(exc, RuntimeError) and "decrement id ref count" in str(exc)


def _quiet_hooks():
    """Hooks that drop h5py's reports of objects it could not free (and pass on the rest);
    returns the previous (unraisablehook, excepthook). Cython prints such a report twice:
    the traceback through sys.excepthook, then "Exception ignored in" through
    sys.unraisablehook."""
    previous = sys.unraisablehook, sys.excepthook

    def unraisable(u):
        if not _h5py_dealloc(u.exc_value):
            previous[0](u)

    def excepthook(kind, value, tb):
        if not _h5py_dealloc(value):
            previous[1](kind, value, tb)
    sys.unraisablehook, sys.excepthook = unraisable, excepthook
    return previous


def note_failed_write():
    """An HDF5 file whose write failed cannot be closed cleanly: h5py then reports every
    object it frees ("Exception ignored ... Can't decrement id ref count") and the HDF5
    library can crash when it shuts down at exit. Keep those reports off stderr from now on
    and set FAILED_WRITE, so that the command line ends the process without the library's
    shutdown (cli.main)."""
    global FAILED_WRITE
    if not FAILED_WRITE:
        FAILED_WRITE = True
        _quiet_hooks()


@contextmanager
def hdf5_write_guard():
    """Around HDF5 writes that may fail (a full disk, a file size limit): h5py's reports of
    objects freed while a failure unwinds are kept off stderr, and a failure is noted
    (note_failed_write)."""
    previous = _quiet_hooks()
    try:
        yield
    except (OSError, RuntimeError):
        note_failed_write()
        raise
    finally:
        if not FAILED_WRITE:
            sys.unraisablehook, sys.excepthook = previous


def write_failure(exc: BaseException, path: Path) -> str:
    """Why a write near ``path`` failed, in words. HDF5 hides the system's reason (disk
    full, file size limit) under its own message, so ask the system: try to write 1 MiB
    beside the file."""
    if isinstance(exc, OSError) and exc.errno and exc.strerror == os.strerror(exc.errno):
        return exc.strerror   # the system's own words (h5py's OSError carries HDF5's)
    probe = Path(path).with_name(Path(path).name + ".space-probe")
    try:
        with open(probe, "wb") as f:
            f.write(b"\0" * (1 << 20))
            f.flush()
            os.fsync(f.fileno())
    except OSError as err:
        return err.strerror or str(err)
    finally:
        probe.unlink(missing_ok=True)
    lines = str(exc).strip().splitlines()
    return lines[0][:200] if lines else type(exc).__name__
