"""The files of a DNS run directory (hydro/runner.py writes them, hydro/figures.py and the studies read them).

Every file appears whole (temporary name, then rename): run.json, summary.json, fields/snap_NN.h5, checkpoint.h5,
series.h5; see hydro/runner.py for what each holds.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import h5py
import numpy as np

__all__ = ["CHECKPOINT", "FIELD_FORMAT", "FORMAT", "SERIES", "read_series", "read_snapshot", "read_summary"]

FORMAT = "shearband-dns-run/1"
FIELD_FORMAT = "shearband-dns-field/1"
CHECKPOINT = "checkpoint.h5"
SERIES = "series.h5"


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


