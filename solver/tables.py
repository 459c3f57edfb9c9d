"""The derived tables in generated/ (JSON), looked up by (nu0, theta0)."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

GENERATED = Path(__file__).resolve().parent.parent / "generated"
COEFFICIENTS_JSON = GENERATED / "coefficients.json"
NU0_TOL = 1e-9


class TableError(ValueError):
    """A derived value cannot be had: missing table, missing row, or not derived yet."""


def row_at(rows: list[dict], nu0: float, theta0: float, name: str) -> dict:
    """The row with |nu0 - row.nu0| < NU0_TOL and the same theta0; TableError naming the tabulated range."""
    for r in rows:
        if abs(float(r["nu0"]) - nu0) < NU0_TOL and abs(float(r.get("theta0", 1.0)) - theta0) < NU0_TOL:
            return r
    nus = sorted({float(r["nu0"]) for r in rows})
    span = f"{nus[0]:g} ... {nus[-1]:g}" if nus else "none"
    raise TableError(f"no row for nu0 = {nu0:g}, theta0 = {theta0:g} in {name} (tabulated nu0: {span})")


@cache
def _document(path: Path) -> dict:
    return json.loads(path.read_text())


def coefficient_row(nu0: float, theta0: float = 1.0, path: Path = COEFFICIENTS_JSON) -> dict:
    """The row of generated/coefficients.json at (nu0, theta0): q_c, sigma_c, D, c3, c5, ... (the paper's box)."""
    if not path.exists():
        raise TableError(f"{path.name} not found in generated/: run `make derive`")
    return row_at(_document(path)["table"], nu0, theta0, path.name)
