"""Coefficients of the TDGL equations for a scene: the derived tables in generated/, or numbers.

sigma_c, D, beta_bar, gamma_bar come from generated/coefficients.json, the row with
|nu0 - row.nu0| < 1e-9 (rows every 0.005 from 0.05 to 0.45 at theta0 = 1). A null value there means
"not derived yet": the scene is refused unless that coefficient is overridden.

D1(tau), D2(tau) come from a provider `d12(tau) -> (D1, D2)` that accepts a float or an array:
constants (`D1 = <number>`), the derived hybrid coefficients (`D1 = "derived"`, in order: a Python
module shearband.generated.hybrid exposing `d12(tau, nu0, theta0)`; generated/hybrid.json rows with the
closed-form constants {"nu0", "theta0", "q_c", "S0", "D_T", "D1_0", "D2_0", "sigma_c"} and a top-level
"q_xi" (see :class:`ClosedFormD12`); or rows {"nu0", "theta0", "tau": [...], "D1": [...], "D2": [...]}
interpolated linearly in tau, held at the last value beyond the table), or any callable handed in.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

GENERATED = Path(__file__).resolve().parent.parent / "generated"
COEFFICIENTS_JSON = GENERATED / "coefficients.json"
HYBRID_JSON = GENERATED / "hybrid.json"
NU0_TOL = 1e-9
NAMES = ("sigma_c", "D", "beta_bar", "gamma_bar")


class CoefficientError(ValueError):
    """A coefficient cannot be had: missing table, missing row, or not derived yet."""


def lookup_row(nu0: float, theta0: float = 1.0, path: Path = COEFFICIENTS_JSON) -> dict:
    """The table row of generated/coefficients.json at nu0 (exact to 1e-9) and theta0."""
    if not path.exists():
        raise CoefficientError(f"{path.name} not found in generated/: run `make derive`")
    doc = json.loads(path.read_text())
    rows = [
        r
        for r in doc.get("table", [])
        if abs(float(r["nu0"]) - nu0) < NU0_TOL and abs(float(r.get("theta0", 1.0)) - theta0) < NU0_TOL
    ]
    if not rows:
        nus = sorted({float(r["nu0"]) for r in doc.get("table", [])})
        span = f"{nus[0]:g} ... {nus[-1]:g}" if nus else "none"
        raise CoefficientError(
            f"no row for nu0 = {nu0:g}, theta0 = {theta0:g} in {path.name} (tabulated nu0: {span}, step 0.005)"
        )
    return rows[0]


class D12Provider:
    """D1(tau), D2(tau): call with a float or an array of stage times."""

    def __call__(self, tau):  # pragma: no cover - interface
        raise NotImplementedError

    def describe(self) -> dict:  # pragma: no cover - interface
        raise NotImplementedError

    def values(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """D1, D2 at every time of `taus` (any shape), as float arrays of that shape."""
        taus = np.asarray(taus, dtype=float)
        d1, d2 = self(taus)
        return np.broadcast_to(np.asarray(d1, float), taus.shape), np.broadcast_to(np.asarray(d2, float), taus.shape)


@dataclass(frozen=True)
class ConstantD12(D12Provider):
    D1: float
    D2: float

    def __call__(self, tau):
        return self.D1, self.D2

    def describe(self) -> dict:
        return {"kind": "constant", "D1": self.D1, "D2": self.D2}


@dataclass(frozen=True)
class CallableD12(D12Provider):
    """A user hook d12(tau) -> (D1, D2) on floats; called once per distinct stage time."""

    fn: Callable[[float], tuple[float, float]]
    label: str = "callable"

    def __call__(self, tau):
        if np.ndim(tau) == 0:
            return self.fn(float(tau))
        times, inverse = np.unique(np.asarray(tau, float), return_inverse=True)  # stages 2 and 3 share a time
        out = np.array([self.fn(float(t)) for t in times], dtype=float).reshape(times.size, 2)[np.ravel(inverse)]
        shape = np.shape(tau)
        return out[:, 0].reshape(shape), out[:, 1].reshape(shape)

    def describe(self) -> dict:
        return {"kind": "callable", "label": self.label}


@dataclass(frozen=True)
class TableD12(D12Provider):
    """Linear interpolation in tau of tabulated D1, D2; the last value beyond the table."""

    tau: tuple[float, ...]
    d1: tuple[float, ...]
    d2: tuple[float, ...]
    source: str = ""
    meta: dict = field(default_factory=dict)

    def __call__(self, tau):
        t = np.asarray(tau, float)
        v1, v2 = np.interp(t, self.tau, self.d1), np.interp(t, self.tau, self.d2)
        return (float(v1), float(v2)) if t.ndim == 0 else (v1, v2)

    def describe(self) -> dict:
        return {
            "kind": "table",
            "source": self.source,
            "interpolation": "linear in tau, held beyond the last point",
            "tau_range": [self.tau[0], self.tau[-1]],
            "at_tau": {f"{t:g}": [float(v) for v in self(t)] for t in (0.0, 0.7, 1.35)},
            **self.meta,
        }


@dataclass(frozen=True)
class ModuleD12(D12Provider):
    """shearband.generated.hybrid.d12(tau, nu0, theta0) (closed form emitted by the derivation)."""

    nu0: float
    theta0: float

    def _fn(self):
        return importlib.import_module("shearband.generated.hybrid").d12

    def __call__(self, tau):
        return self._fn()(tau, self.nu0, self.theta0)

    def describe(self) -> dict:
        d = {"kind": "derived", "source": "shearband.generated.hybrid.d12", "nu0": self.nu0, "theta0": self.theta0}
        d["at_tau"] = {f"{t:g}": [float(x) for x in self(t)] for t in (0.0, 0.7, 1.35)}
        return d


@dataclass(frozen=True)
class ClosedFormD12(D12Provider):
    """generated/hybrid.json closed form: D1 = D1_0 a(tau), D2 = D2_0 a(tau),
    ln a = (S0 - sigma_c - D_T (q_xi^2 + q_c^2)) tau + D_T q_c q_xi tau^2 / eps - D_T q_xi^2 tau^3 / (3 eps^2)."""

    D1_0: float
    D2_0: float
    S0: float
    D_T: float
    sigma_c: float
    q_c: float
    q_xi: float
    eps: float
    nu0: float

    def log_a(self, tau):
        t = np.asarray(tau, float)
        lin = self.S0 - self.sigma_c - self.D_T * (self.q_xi**2 + self.q_c**2)
        return (
            lin * t
            + self.D_T * self.q_c * self.q_xi * t**2 / self.eps
            - self.D_T * self.q_xi**2 * t**3 / (3 * self.eps**2)
        )

    def __call__(self, tau):
        a = np.exp(self.log_a(tau))
        if np.ndim(tau) == 0:
            return float(self.D1_0 * a), float(self.D2_0 * a)
        return self.D1_0 * a, self.D2_0 * a

    def describe(self) -> dict:
        return {
            "kind": "derived",
            "source": "generated/hybrid.json (closed form, assumptions H1-H3 of derive/hybrid.py)",
            "formula": "D1 = D1_0 a(tau), D2 = D2_0 a(tau), ln a = (S0 - sigma_c - D_T (q_xi^2 + q_c^2)) tau"
            " + D_T q_c q_xi tau^2 / eps - D_T q_xi^2 tau^3 / (3 eps^2)",
            **{k: getattr(self, k) for k in ("nu0", "D1_0", "D2_0", "S0", "D_T", "sigma_c", "q_c", "q_xi", "eps")},
            "at_tau": {f"{t:g}": [float(v) for v in self(t)] for t in (0.0, 0.7, 1.35)},
        }


def derived_d12(nu0: float, theta0: float = 1.0, eps: float = 0.01) -> D12Provider:
    """The derived D1(tau), D2(tau) at nu0 (and eps), or CoefficientError saying what is missing."""
    try:
        mod = importlib.import_module("shearband.generated.hybrid")
    except ImportError:
        mod = None
    if mod is not None and hasattr(mod, "d12"):
        return ModuleD12(nu0, theta0)
    if HYBRID_JSON.exists():
        doc = json.loads(HYBRID_JSON.read_text())
        for r in doc.get("table", []):
            if abs(float(r["nu0"]) - nu0) < NU0_TOL and abs(float(r.get("theta0", 1.0)) - theta0) < NU0_TOL:
                closed = ("D1_0", "D2_0", "S0", "D_T", "sigma_c", "q_c")
                if all(r.get(k) is not None for k in closed) and "q_xi" in doc:
                    return ClosedFormD12(*(float(r[k]) for k in closed), float(doc["q_xi"]), float(eps), nu0)
                if all(r.get(k) is not None for k in ("tau", "D1", "D2")):
                    return TableD12(tuple(r["tau"]), tuple(r["D1"]), tuple(r["D2"]), source="generated/hybrid.json")
                raise CoefficientError(f"generated/hybrid.json row for nu0 = {nu0:g} has null D1/D2 data")
        raise CoefficientError(f"generated/hybrid.json has no D1/D2 row for nu0 = {nu0:g}, theta0 = {theta0:g}")
    raise CoefficientError(
        "D1/D2 = 'derived' needs the hybrid-approach coefficients (generated/hybrid.json or generated/hybrid.py),"
        " which are not derived yet: set coefficients.D1 and coefficients.D2 to numbers"
    )
