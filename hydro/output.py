"""The files of a DNS run directory (hydro/runner.py writes them, hydro/figures.py and the studies read them).

Every file appears whole (temporary name, then rename): run.json, summary.json, fields/snap_NN.h5, checkpoint.h5,
series.h5; see hydro/runner.py for what each holds.
"""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Iterator, Mapping
from pathlib import Path

import h5py
import numpy as np

from shearband.rundir import atomic

__all__ = ["CHECKPOINT", "FIELD_FORMAT", "FORMAT", "SERIES", "clean", "read_series", "read_snapshot", "read_summary",
           "write_json"]  # fmt: skip

FORMAT = "shearband-dns-run/1"
FIELD_FORMAT = "shearband-dns-field/1"
CHECKPOINT = "checkpoint.h5"
SERIES = "series.h5"


def clean(x):
    """JSON-safe: numpy scalars to Python, floats that are not finite to strings."""
    if isinstance(x, Mapping):
        return {str(k): clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [clean(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


def write_json(path: Path, data: Mapping) -> Path:
    return atomic.write_text(path, json.dumps(clean(data), indent=1) + "\n")


@contextlib.contextmanager
def h5_replacing(path: Path) -> Iterator[h5py.File]:
    with atomic.replacing(Path(path)) as tmp:
        try:
            with h5py.File(tmp, "w") as f:
                yield f
        except RuntimeError as exc:  # a failed flush on close
            raise OSError(f"cannot write {Path(path).name}: {exc}") from None


def write_attrs(target: h5py.HLObject, attrs: Mapping) -> None:
    for k, v in attrs.items():
        if v is None:
            continue
        target.attrs[k] = json.dumps(clean(v)) if isinstance(v, Mapping | list | tuple) else v


def read_snapshot(run_dir: Path, entry: Mapping) -> dict:
    """A snapshot: the lab fields, coordinates, profile, x-variance and the attributes (JSON decoded)."""
    with h5py.File(Path(run_dir) / entry["file"], "r") as f:
        out = {k: np.array(f[k]) for k in f}
        out["attrs"] = {k: (json.loads(v) if isinstance(v, str) and v[:1] in "[{" else v) for k, v in f.attrs.items()}
    out["tau"] = float(out["attrs"]["tau"])
    return out


def read_series(run_dir: Path) -> dict[str, np.ndarray]:
    with h5py.File(Path(run_dir) / SERIES, "r") as f:
        return {k: np.array(f[k]) for k in f}


def read_summary(run_dir: Path) -> dict:
    return json.loads((Path(run_dir) / "summary.json").read_text())


