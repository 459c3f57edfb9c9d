"""The file formats every run shares: JSON made safe for floats and numpy, HDF5 written whole, one-line failures."""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path

import h5py
import numpy as np

from . import atomic, provenance


def json_safe(x: object, digits: int | None = None) -> object:
    """JSON-safe: numpy scalars to Python, tuples to lists, floats that are not finite to strings.

    With digits: floats to that many significant digits and non-finite ones to null (committed result files,
    which must not change with the last bits of a platform's arithmetic).
    """
    if isinstance(x, Mapping):
        return {str(k): json_safe(v, digits) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v, digits) for v in x]
    if isinstance(x, np.ndarray):
        return json_safe(x.tolist(), digits)
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and digits is not None:
        return float(f"{x:.{digits}g}") if math.isfinite(x) else None
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


def write_json(path: Path, data: Mapping) -> Path:
    """Indented JSON of `data`, written whole."""
    return atomic.write_text(Path(path), json.dumps(json_safe(data), indent=1) + "\n")


@contextlib.contextmanager
def h5_replacing(path: Path) -> Iterator[h5py.File]:
    """An HDF5 file written under a temporary name and renamed; HDF5's own write errors become OSError."""
    with atomic.replacing(Path(path)) as tmp:
        try:
            with h5py.File(tmp, "w") as f:
                yield f
        except RuntimeError as exc:  # h5py reports a failed flush on close as RuntimeError
            raise OSError(f"cannot write {Path(path).name}: {exc}") from None


def write_attrs(target: h5py.HLObject, attrs: Mapping) -> None:
    """HDF5 attributes; dicts and lists as JSON text, None left out."""
    for k, v in attrs.items():
        if v is None:
            continue
        target.attrs[k] = json.dumps(json_safe(v)) if isinstance(v, Mapping | list | tuple) else v


def write_failure(exc: OSError) -> str:
    """One line: what failed to be written and why."""
    return f"{exc.strerror or exc}" + (f" ({exc.filename})" if exc.filename else "")


def mark_failed(summary: dict, write_summary: Callable[[], object], exc: OSError) -> None:
    """Status failed with the one-line reason in a started run's summary, if it can still be written."""
    if not summary:
        return
    summary.update({"status": "failed", "failure": write_failure(exc), "finished": provenance.now()})
    with contextlib.suppress(OSError):
        write_summary()
