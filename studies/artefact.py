"""The committed result files of the studies (studies/results/): deterministic JSON with a stamp of its inputs."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path

from shearband.rundir import atomic, provenance

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "studies" / "results"


def inputs_digest(inputs: Sequence[str]) -> str:
    """sha256 over the named repository files (sorted; name, NUL, bytes, NUL), the project's stamp convention."""
    h = hashlib.sha256()
    for name in sorted(inputs):
        h.update(Path(name).name.encode() + b"\0" + (ROOT / name).read_bytes() + b"\0")
    return h.hexdigest()


def write_json(path: Path, data: dict, generator: str, inputs: Sequence[str]) -> Path:
    """data plus a provenance block: generator, declared inputs and their sha256, package versions."""
    stamp = {
        "generator": generator,
        "inputs": " ".join(sorted(inputs)),
        "inputs_sha256": inputs_digest(inputs),
        "software": {k: v for k, v in provenance.software().items() if k in ("shearband", "numpy", "scipy")},
    }
    return atomic.write_text(path, json.dumps({**data, "provenance": stamp}, indent=1, sort_keys=True) + "\n")


def is_current(path: Path) -> bool:
    """The stamp of a result file matches the files it declares."""
    stamp = json.loads(Path(path).read_text())["provenance"]
    return inputs_digest(stamp["inputs"].split()) == stamp["inputs_sha256"]
