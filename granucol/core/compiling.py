"""Whether a run will compile its kernels first, and the notice that says so.

Numba compiles the kernels of a contact model (kernels/step.py) on their first use and keeps
the machine code in NUMBA_CACHE_DIR (granucol/__init__.py: one folder per version of the
sources), so a cold cache costs about a minute once and a warm one about a second. Whether the
cache is cold is read from numba's index files (``*.nbi``), one per compiled function, named
after the function's qualified name, which carries the model (``compute_forces__walton_braun__
cundall_strack``). Measured with ``NUMBA_CACHE_DIR=$(mktemp -d)`` on the project's 2-core
machine, shared (one thread): the default model with the neighbour and cluster kernels 71 s,
a second model (a rolling resistance) 60 s more, then 0.8 s from the cache.
"""
from __future__ import annotations

import os
from pathlib import Path

FIRST_SECONDS = 70     # s: a cold cache, the first model and the shared kernels (cells, history)
MODEL_SECONDS = 60     # s: one more model, the shared kernels cached already


def model_tag(model) -> str:
    """The model part of its kernels' names: 'walton_braun__cundall_strack[__rolling_spring]'."""
    return f"{model.normal}__{model.tangential}" + (f"__{model.rolling}" if model.rolls else "")


def _indexed(cache: Path, pattern: str) -> bool:
    return cache.is_dir() and next(cache.rglob(pattern), None) is not None


def compile_seconds(model, cache_dir=None):
    """About how many seconds the kernels of ``model`` will take to compile in this process,
    or None when they will load from the cache (or are built in this process already)."""
    from granucol.kernels import step
    if (model.normal, model.tangential, model.rolling) in step._BUILT:
        return None
    cache = Path(cache_dir or os.environ.get("NUMBA_CACHE_DIR") or "")
    if not str(cache) or str(cache) == ".":
        return None   # numba's own __pycache__ folders: not looked into
    if _indexed(cache, f"*compute_forces__{model_tag(model)}-*.nbi"):
        return None
    return MODEL_SECONDS if _indexed(cache, "cells.build_neighbor_list-*.nbi") else FIRST_SECONDS


_GIVEN = set()   # the models whose notice this process has printed


def notice(model, cache_dir=None):
    """The line to print before a cold compile, or None (and None after the first time in a
    process: a collapse that prepares its column first asks twice)."""
    seconds = compile_seconds(model, cache_dir)
    if seconds is None or model_tag(model) in _GIVEN:
        return None
    _GIVEN.add(model_tag(model))
    what = model_tag(model).replace("__", " / ")
    return (f"compiling the kernels of the {what} model, about {seconds} s, once: later runs of this "
            f"version of granucol load them from the cache ({os.environ.get('NUMBA_CACHE_DIR')}) in "
            f"about a second")
