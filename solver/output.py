"""What a TDGL run writes into its run directory; every file appears whole (temporary name, then rename).

    run.json            the resolved run: scene (as validated), overrides, scene file sha256, method choice;
                        written once, first (it makes the folder a run directory and lets --resume check)
    summary.json        format "shearband-run/2": status (running | finished-steady | decayed | tau-end |
                        blown-up | interrupted | failed), coefficients, stability, snapshots, not_reached,
                        steady test, model reduction, checkpoints, provenance, method_choice (time.method = "auto":
                        the choice, every candidate's modelled error and cost, the model's basis); rewritten at
                        every snapshot
    fields/snap_NN.h5   one HDF5 file per snapshot: dataset A (complex128, A[i, j] at xi_i, zeta_j), datasets
                        xi, zeta, and the run's parameters as attributes (format "shearband-field/1")
    checkpoint.h5       the last checkpoint: the field A, the method's state and the run loop's state
    series.h5           tau, max|A|, mean|A| at every check (the amplitude figure)
    fig_*.png           the figures (solver/figures.py, from these files only)
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import h5py
import numpy as np

from shearband.rundir import files
from shearband.rundir.directory import MARKER

FORMAT = "shearband-run/2"
FIELD_FORMAT = "shearband-field/1"
CHECKPOINT = "checkpoint.h5"
SERIES = "series.h5"




def write_field(path: Path, A: np.ndarray, xi: np.ndarray, zeta: np.ndarray, attrs: Mapping) -> Path:
    """One snapshot: A, xi, zeta and the attributes (dicts and lists as JSON text)."""
    with files.h5_replacing(path) as f:
        f.create_dataset("A", data=np.asarray(A, dtype=np.complex128))
        f.create_dataset("xi", data=xi)
        f.create_dataset("zeta", data=zeta)
        files.write_attrs(f, {"format": FIELD_FORMAT, **attrs})
    return Path(path)


def read_field(path: str | Path) -> np.ndarray:
    """The field A of a snapshot or checkpoint file."""
    with h5py.File(path, "r") as f:
        return np.array(f["A"])


def read_snapshot(run_dir: Path, entry: Mapping) -> dict:
    """A snapshot of a run: A, xi, zeta and the attributes (JSON text decoded)."""
    with h5py.File(Path(run_dir) / entry["file"], "r") as f:
        attrs = {k: (json.loads(v) if isinstance(v, str) and v[:1] in "[{" else v) for k, v in f.attrs.items()}
        return {"A": np.array(f["A"]), "xi": np.array(f["xi"]), "zeta": np.array(f["zeta"]),
                "tau": float(f.attrs["tau"]), "attrs": attrs}  # fmt: skip


def read_summary(run_dir: Path) -> dict:
    return json.loads((Path(run_dir) / "summary.json").read_text())


def read_run(run_dir: Path) -> dict:
    return json.loads((Path(run_dir) / MARKER).read_text())


def write_checkpoint(path: Path, arrays: Mapping[str, np.ndarray], state: Mapping) -> Path:
    """Arrays (the field A first, then the method's arrays) and the JSON state of the run loop."""
    with files.h5_replacing(path) as f:
        for k, v in arrays.items():
            f.create_dataset(k, data=v)
        f.attrs["format"] = "shearband-checkpoint/1"
        f.attrs["state"] = json.dumps(files.json_safe(state))
    return Path(path)


def read_checkpoint(path: Path) -> tuple[dict[str, np.ndarray], dict]:
    with h5py.File(path, "r") as f:
        return {k: np.array(f[k]) for k in f}, json.loads(f.attrs["state"])


def write_series(path: Path, series: Mapping[str, list[float]]) -> Path:
    with files.h5_replacing(path) as f:
        for k, v in series.items():
            f.create_dataset(k, data=np.asarray(v, dtype=float))
    return Path(path)


def read_series(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        return {k: np.array(f[k]) for k in f}
