"""Two run files compared: identical, or where they first differ.

Every dataset is compared byte for byte and every attribute by value, in both directions
(what one file has and the other lacks is a difference too). Left out by default, since
they differ between two runs of the same config whatever the physics: the stored log (and
its checksum), the wall-clock times and the time breakdown (``IGNORED``). A difference in a dataset names the
first index along its first axis that differs (the frame, for a time series) and the
largest absolute difference of a numeric dataset.
"""
from __future__ import annotations

from dataclasses import dataclass

import h5py
import numpy as np

# "path" for a dataset, "path@attribute" for an attribute ("@name": of the root group)
IGNORED = ("granucol/log", "granucol@log_sha256", "granucol@wall_seconds",
           "parameters@wall_seconds", "granucol@timing", "parameters@timing")


@dataclass
class Comparison:
    """The outcome: ``differences`` (one line each, in file order), and what was compared."""
    differences: list
    datasets: int
    attributes: int
    ignored: tuple

    @property
    def identical(self) -> bool:
        return not self.differences


def _objects(f: h5py.File) -> dict:
    out = {"": f}

    def visit(name, obj):   # returns None: visititems stops at the first other value
        out[name] = obj
    f.visititems(visit)
    return out


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _dataset_difference(name: str, a: h5py.Dataset, b: h5py.Dataset):
    """None when equal byte for byte, else one line saying where they first differ."""
    if a.shape != b.shape or a.dtype != b.dtype:
        return f"{name}: shape {a.shape} {a.dtype} against {b.shape} {b.dtype}"
    x, y = np.asarray(a[()]), np.asarray(b[()])
    if _same(x, y):
        return None
    if x.ndim == 0 or x.dtype.kind not in "iufb":
        return f"{name}: differs"
    unequal = ~((x == y) | (np.isnan(x) & np.isnan(y)) if x.dtype.kind == "f" else (x == y))
    first = int(np.argmax(unequal.reshape(x.shape[0], -1).any(axis=1)))
    largest = float(np.nanmax(np.abs(x.astype(float) - y.astype(float))))
    axis = "frame" if name.endswith(("/value", "/step", "/time")) else "index"
    return f"{name}: first differs at {axis} {first} of {x.shape[0]}; largest difference {largest:.3g}"


def compare_runs(path_a, path_b, ignore: tuple = None) -> Comparison:
    """Compare two HDF5 run files, leaving out ``ignore`` (default IGNORED; () compares
    everything). OSError when one does not open."""
    ignore = IGNORED if ignore is None else tuple(ignore)
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        a, b = _objects(fa), _objects(fb)
        diffs, n_data, n_attr = [], 0, 0
        for name in list(a) + [k for k in b if k not in a]:
            shown = name or "/"
            if name in ignore:
                continue
            if name not in b or name not in a:
                diffs.append(f"{shown}: only in {path_a if name in a else path_b}")
                continue
            oa, ob = a[name], b[name]
            if isinstance(oa, h5py.Dataset) != isinstance(ob, h5py.Dataset):
                diffs.append(f"{shown}: a dataset in one file, a group in the other")
                continue
            if isinstance(oa, h5py.Dataset):
                n_data += 1
                line = _dataset_difference(shown, oa, ob)
                if line:
                    diffs.append(line)
            for key in list(oa.attrs) + [k for k in ob.attrs if k not in oa.attrs]:
                if f"{name}@{key}" in ignore:
                    continue
                n_attr += 1
                if key not in oa.attrs or key not in ob.attrs:
                    diffs.append(f"{shown}@{key}: only in {path_a if key in oa.attrs else path_b}")
                elif not _same(oa.attrs[key], ob.attrs[key]):
                    diffs.append(f"{shown}@{key}: {_show(oa.attrs[key])} against {_show(ob.attrs[key])}")
    return Comparison(diffs, n_data, n_attr, tuple(ignore))


def _show(v) -> str:
    text = v.decode() if isinstance(v, bytes) else str(v)
    return text if len(text) <= 60 else text[:57] + "..."
