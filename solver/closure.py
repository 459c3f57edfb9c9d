"""The time-dependent diffusion coefficients D-bar_1(tau), D-bar_2(tau) of Eqs. (16)-(17): the hybrid closure.

A closure maps stage times (a float or an array) to (D1, D2). Kinds: constants; a user hook; and the
derived closure of assumptions H1-H3 (derive/hybrid.py), whose formula is the generated function
shearband.generated.hybrid.d12 and whose constants per nu0 are the rows of generated/hybrid.json.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shearband.generated import hybrid as generated_hybrid

from .tables import GENERATED, TableError, row_at

HYBRID_JSON = GENERATED / "hybrid.json"


class Closure:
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

    def _at(self, times: tuple[float, ...] = (0.0, 0.7, 1.35)) -> dict[str, list[float]]:
        return {f"{t:g}": [float(v) for v in self(t)] for t in times}


@dataclass(frozen=True)
class ConstantClosure(Closure):
    D1: float
    D2: float

    def __call__(self, tau):
        return self.D1, self.D2

    def describe(self) -> dict:
        return {"kind": "constant", "D1": self.D1, "D2": self.D2}


@dataclass(frozen=True)
class CallableClosure(Closure):
    """A user hook fn(tau) -> (D1, D2) on floats; called once per distinct stage time."""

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
class HybridClosure(Closure):
    """The H1-H3 closure: generated/hybrid.py's d12 with the constants of one generated/hybrid.json row."""

    nu0: float
    theta0: float
    eps: float
    S0: float
    sigma_c: float
    D_T: float
    q_c: float
    q_xi: float
    D1_0: float
    D2_0: float

    @classmethod
    def derived(cls, nu0: float, theta0: float, eps: float, path: Path | None = None) -> HybridClosure:
        """The row of generated/hybrid.json (or `path`) at (nu0, theta0); TableError if there is none."""
        path = HYBRID_JSON if path is None else path
        if not path.exists():
            raise TableError(f"{path.name} not found in generated/: run `make derive`")
        doc = json.loads(path.read_text())
        r = row_at(doc["table"], nu0, theta0, path.name)
        return cls(nu0, theta0, float(eps), *(float(r[k]) for k in ("S0", "sigma_c", "D_T", "q_c")),
                   float(doc["q_xi"]), float(r["D1_0"]), float(r["D2_0"]))  # fmt: skip

    def _args(self) -> tuple[float, ...]:
        return (self.eps, self.S0, self.sigma_c, self.D_T, self.q_c, self.q_xi)

    def log_weight(self, tau):
        """ln a(tau) of assumption H2."""
        return generated_hybrid.log_weight(np.asarray(tau, float), *self._args())

    def __call__(self, tau):
        d1, d2 = generated_hybrid.d12(np.asarray(tau, float), *self._args(), self.D1_0, self.D2_0)
        if np.ndim(tau) == 0:
            return float(d1), float(d2)
        return d1, d2

    def describe(self) -> dict:
        return {
            "kind": "hybrid-H1-H3",
            "source": "generated/hybrid.py (formula) and generated/hybrid.json (constants); assumptions H1-H3 of"
            " derive/hybrid.py",
            **{k: getattr(self, k) for k in ("nu0", "theta0", "eps", "S0", "sigma_c", "D_T", "q_c", "q_xi")},
            "D1_0": self.D1_0,
            "D2_0": self.D2_0,
            "at_tau": self._at(),
        }
