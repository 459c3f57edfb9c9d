"""The xi-dependence of the linear part of Eqs. (16)-(17): the closures.

A closure maps stage times (a float or an array) to (D1, D2), the D-bar_1(tau), D-bar_2(tau) of Eq. (16)
that the finite-difference stencils (18)-(20) take. Kinds: constants; a user hook; the closure of
assumptions H1-H3 (derive/hybrid.py), whose formula is the generated function
shearband.generated.hybrid.d12 and whose constants per nu0 are the rows of generated/hybrid.json; and the
adiabatic closure of assumptions A1-A3 (derive/closure.py, :class:`AdiabaticClosure`), which is exact per
sheared-frame Fourier mode (`per_mode`): it gives each mode's exponent over [t0, t1], and its (D1, D2) are
only its long-wave expansion.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shearband.generated import hybrid as generated_hybrid
from shearband.rundir.errors import ParameterError

from .tables import GENERATED, TableError, row_at

HYBRID_JSON = GENERATED / "hybrid.json"


class Closure:
    """D1(tau), D2(tau): call with a float or an array of stage times.

    per_mode = False: the linear part of Eq. (16) is sigma_c - D1 K_xi^2 - D2 K_xi K_zeta - D K_zeta^2 per Fourier
    mode; a per_mode closure supplies the xi-part of every mode's rate and exponent itself (AdiabaticClosure)."""

    per_mode = False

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


# --- the adiabatic closure (assumptions A1-A3 of derive/closure.py) ---------------------------------------
TABLE_H0 = 0.02
"""Initial node spacing in q_zeta of a rate table near q_zeta = 0 (|q| <= TABLE_UNIFORM)."""
TABLE_REL = 8e-3
"""... and relative to |q_zeta| beyond (the blocks grow geometrically, by TABLE_GROWTH)."""
TABLE_UNIFORM = 8.0
TABLE_GROWTH = 1.25
TABLE_ATOL = 1e-6
TABLE_RTOL = 1e-8
"""An interval is split until the quadratic through its ends and midpoint misses s at the quarter points by
at most TABLE_ATOL + TABLE_RTOL |s| (units of tau); the largest miss kept is the stated interpolation error."""
TABLE_MAX_LEVELS = 48


class SlowRate:
    """s(q) = max Re spec L(eps q, eps) / eps^2 (assumption A2): the least damped rate of the exact operator of
    generated/closure.py (its parts), units of tau, and its derivatives by eigenvalue perturbation theory."""

    def __init__(self, nu0: float, theta0: float, eps: float, e: float) -> None:
        from shearband.generated import closure as generated_closure

        self.nu0, self.theta0, self.eps, self.e = float(nu0), float(theta0), float(eps), float(e)
        parts = np.array(generated_closure.operator_parts(self.nu0, self.e, self.theta0, self.eps), dtype=complex)
        self.parts = parts.reshape(len(generated_closure.PART_POWERS), 4, 4)
        self.powers = generated_closure.PART_POWERS

    def operator(self, k_x, k_y) -> np.ndarray:
        """L(k) at arrays k_x, k_y (broadcast): shape (..., 4, 4), units of t."""
        k_x, k_y = np.broadcast_arrays(np.asarray(k_x, float), np.asarray(k_y, float))
        out = np.zeros(k_x.shape + (4, 4), dtype=complex)
        for (a, b), P in zip(self.powers, self.parts, strict=True):
            out += (k_x**a * k_y**b)[..., None, None] * P
        return out

    def _operator_derivative(self, k_x: float, k_y: float, dx: int, dy: int) -> np.ndarray:
        """d^dx/dk_x^dx d^dy/dk_y^dy L at one k."""
        out = np.zeros((4, 4), dtype=complex)
        for (a, b), P in zip(self.powers, self.parts, strict=True):
            if a >= dx and b >= dy:
                c = math.perm(a, dx) * math.perm(b, dy)
                out += c * k_x ** (a - dx) * k_y ** (b - dy) * P
        return out

    def __call__(self, q_xi, q_zeta) -> np.ndarray:
        """s at arrays of scaled wavevectors (broadcast), units of tau."""
        q_xi, q_zeta = np.broadcast_arrays(np.asarray(q_xi, float), np.asarray(q_zeta, float))
        out = np.empty(q_xi.shape)
        flat_x, flat_z, flat_o = q_xi.ravel(), q_zeta.ravel(), out.reshape(-1)
        for i in range(0, flat_x.size, 50_000):
            L = self.operator(self.eps * flat_x[i : i + 50_000], self.eps * flat_z[i : i + 50_000])
            flat_o[i : i + 50_000] = np.linalg.eigvals(L).real.max(axis=-1)
        return out / self.eps**2

    def derivatives(self, q_xi: float, q_zeta: float) -> dict[str, float]:
        """s and its first and second q-derivatives at one wavevector whose least damped eigenvalue is simple
        (first- and second-order perturbation theory on the eigen-decomposition of L)."""
        e2 = self.eps**2
        kx, ky = self.eps * q_xi, self.eps * q_zeta
        lam, R = np.linalg.eig(self.operator(kx, ky))
        Lft = np.linalg.inv(R)  # rows: left vectors, Lft R = 1
        n = int(np.argmax(lam.real))
        gap = np.abs(lam - lam[n])
        gap[n] = np.inf
        if gap.min() <= 1e-9 * max(1.0, np.abs(lam).max()):
            raise ValueError(f"the least damped eigenvalue at q = ({q_xi:g}, {q_zeta:g}) is not simple")
        d1 = {(1, 0): self._operator_derivative(kx, ky, 1, 0), (0, 1): self._operator_derivative(kx, ky, 0, 1)}

        def first(i):
            return Lft[n] @ d1[i] @ R[:, n]

        def second(i, j):
            dd = (i[0] + j[0], i[1] + j[1])
            out = Lft[n] @ self._operator_derivative(kx, ky, *dd) @ R[:, n]
            for m in range(4):
                if m != n:
                    out += ((Lft[n] @ d1[i] @ R[:, m]) * (Lft[m] @ d1[j] @ R[:, n])
                            + (Lft[n] @ d1[j] @ R[:, m]) * (Lft[m] @ d1[i] @ R[:, n])) / (lam[n] - lam[m])  # fmt: skip
            return out

        x, z = (1, 0), (0, 1)
        return {
            "s": float(lam[n].real) / e2,
            "s_x": float(first(x).real) * self.eps / e2,
            "s_z": float(first(z).real) * self.eps / e2,
            "s_xx": float(second(x, x).real),
            "s_xz": float(second(x, z).real),
            "s_zz": float(second(z, z).real),
        }  # second derivatives: eps^2 from d/dq = eps d/dk, over eps^2 for units of tau


def _block_edges(index: int) -> tuple[float, float]:
    """The fixed edges of block `index` of a rate table (index >= 0: q >= 0, mirrored below)."""
    if index < 0:
        a, b = _block_edges(-index - 1)
        return -b, -a
    n_uniform = int(TABLE_UNIFORM)
    if index < n_uniform:
        return float(index), float(index + 1)
    a = TABLE_UNIFORM * TABLE_GROWTH ** (index - n_uniform)
    return a, a * TABLE_GROWTH


_L25 = np.array([0.375, 0.75, -0.125])  # the quadratic through u = 0, 1/2, 1 at u = 1/4 ...
_L75 = _L25[::-1]  # ... and at u = 3/4


class RateTable:
    """s(kappa, q) along q for one kappa = |K_xi| > 0, and its antiderivative F (F(0) = 0): piecewise quadratic
    through each interval's ends and midpoint (F its exact integral, Simpson's rule per interval), on fixed
    blocks refined until the quarter-point miss is within TABLE_ATOL + TABLE_RTOL |s|. Blocks are built on
    demand, outward from q = 0, each independently of the order of requests (so results are reproducible)."""

    def __init__(self, rate: SlowRate, kappa: float) -> None:
        self.rate, self.kappa = rate, float(kappa)
        self.blocks: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, float]] = {}  # nodes, s, s_mid, integral
        self.error = 0.0
        self._packed: tuple[np.ndarray, ...] | None = None
        self.lo, self.hi = 0, -1  # block indices covered: lo .. hi

    def _build(self, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
        """Nodes, s at the nodes and midpoints, the block's integral and its largest quarter-point miss."""
        a, b = _block_edges(index)
        h = max(TABLE_H0, TABLE_REL * min(abs(a), abs(b)))
        n = max(1, math.ceil((b - a) / h - 1e-9))
        x = np.linspace(a, b, n + 1)
        left, right = x[:-1], x[1:]
        s = self.rate(self.kappa, np.concatenate([x, 0.5 * (left + right)]))
        sl, sr, sm = s[:n], s[1 : n + 1], s[n + 1 :]
        done_l, done_r, err = [], [], 0.0
        for _level in range(TABLE_MAX_LEVELS):
            w = right - left
            q = self.rate(self.kappa, np.concatenate([left + 0.25 * w, left + 0.75 * w]))
            s1, s3 = q[: left.size], q[left.size :]
            stack = np.stack([sl, sm, sr])
            miss = np.maximum(np.abs(s1 - _L25 @ stack), np.abs(s3 - _L75 @ stack))
            tol = TABLE_ATOL + TABLE_RTOL * np.abs(stack).max(axis=0)
            bad = (miss > tol) & (w > 1e-12 * max(1.0, abs(a), abs(b)))
            ok = ~bad
            done_l.append(np.stack([left[ok], sl[ok], sm[ok]]))
            done_r.append(sr[ok])
            if ok.any():
                err = max(err, float(miss[ok].max()))
            if not bad.any():
                break
            mid = 0.5 * (left[bad] + right[bad])
            left, right = np.concatenate([left[bad], mid]), np.concatenate([mid, right[bad]])
            sl, sr = np.concatenate([sl[bad], sm[bad]]), np.concatenate([sm[bad], sr[bad]])
            sm = np.concatenate([s1[bad], s3[bad]])
        else:  # pragma: no cover - refinement depth exhausted: keep what is there, with its miss as the error
            done_l.append(np.stack([left, sl, sm]))
            done_r.append(sr)
            err = max(err, float(miss.max()))
        lft = np.concatenate(done_l, axis=1)
        order = np.argsort(lft[0], kind="stable")
        xl, sl, sm = lft[0][order], lft[1][order], lft[2][order]
        sr = np.concatenate(done_r)[order]
        x = np.append(xl, b)
        s_nodes = np.append(sl, sr[-1])
        integral = float(np.sum((x[1:] - x[:-1]) * (s_nodes[:-1] + 4 * sm + s_nodes[1:]) / 6))
        return x, s_nodes, sm, integral, err

    def cover(self, q_lo: float, q_hi: float) -> None:
        """Build every block from q = 0 out to [q_lo, q_hi]."""
        need_lo, need_hi = min(self.lo, _block_index(q_lo)), max(self.hi, _block_index(q_hi))
        need_lo, need_hi = min(need_lo, -1), max(need_hi, 0)
        if need_lo >= self.lo and need_hi <= self.hi:
            return
        for i in range(need_lo, need_hi + 1):
            if i not in self.blocks:
                x, s, sm, integral, err = self._build(i)
                self.blocks[i] = (x, s, sm, integral)
                self.error = max(self.error, err)
        self.lo, self.hi = need_lo, need_hi
        xs, ss, ms, F0 = [], [], [], []
        acc = 0.0
        offsets = {}
        for i in range(0, self.hi + 1):  # F from q = 0 outward, in a fixed order
            offsets[i] = acc
            acc += self.blocks[i][3]
        acc = 0.0
        for i in range(-1, self.lo - 1, -1):
            acc -= self.blocks[i][3]
            offsets[i] = acc
        for i in range(self.lo, self.hi + 1):
            x, s, sm, _ = self.blocks[i]
            w = x[1:] - x[:-1]
            F = offsets[i] + np.concatenate([[0.0], np.cumsum(w * (s[:-1] + 4 * sm + s[1:]) / 6)])
            last = i == self.hi
            xs.append(x if last else x[:-1])
            ss.append(s if last else s[:-1])
            ms.append(sm)
            F0.append(F if last else F[:-1])
        self._packed = tuple(np.concatenate(v) for v in (xs, ss, ms, F0))

    def _locate(self, q: np.ndarray) -> tuple:
        x, s, sm, F = self._packed  # type: ignore[misc]
        i = np.clip(np.searchsorted(x, q, side="right") - 1, 0, x.size - 2)
        h = x[i + 1] - x[i]
        return (q - x[i]) / h, h, s[i], sm[i], s[i + 1], F[i]

    def antiderivative(self, q) -> np.ndarray:
        """F(kappa, q) = int_0^q s(kappa, q') dq' of the interpolant."""
        q = np.asarray(q, float)
        self.cover(float(q.min()), float(q.max()))
        u, h, s0, sm, s1, F = self._locate(q)
        u2, u3 = u * u, u * u * u
        return F + h * (s0 * (2 * u3 / 3 - 1.5 * u2 + u) + sm * (2 * u2 - 4 * u3 / 3) + s1 * (2 * u3 / 3 - 0.5 * u2))

    def __call__(self, q) -> np.ndarray:
        """The interpolated s(kappa, q) (the derivative of antiderivative)."""
        q = np.asarray(q, float)
        self.cover(float(q.min()), float(q.max()))
        u, _, s0, sm, s1, _ = self._locate(q)
        return s0 * (2 * u * u - 3 * u + 1) + sm * 4 * u * (1 - u) + s1 * u * (2 * u - 1)


def _block_index(q: float) -> int:
    """The block holding q (a q on an edge belongs to the outer block)."""
    a = abs(q)
    if a < TABLE_UNIFORM:
        i = int(math.floor(a))
    else:
        i = int(TABLE_UNIFORM) + int(math.floor(math.log(a / TABLE_UNIFORM) / math.log(TABLE_GROWTH) + 1e-12))
    return i if q >= 0 else -i - 1


class AdiabaticClosure(Closure):
    """The closure of assumptions A1-A3 (derive/closure.py), exact per sheared-frame Fourier mode:

        Lambda_K(tau) = sigma_c - D K_zeta^2 + s(K_xi, q_c + K_zeta - tau K_xi/eps) - s(0, q_c + K_zeta),

    s the least damped rate of the exact operator (SlowRate). It supplies the xi-part of each mode's rate
    (`xi_rate`) and its exact integral over [t0, t1] (`xi_exponent`, through the antiderivative tables, the
    formula of generated/closure.py); (D1, D2) are its long-wave expansion about K = 0 (generated long_wave),
    for the stencils (18)-(20), which have no place for its first-derivative part V K_xi.
    """

    per_mode = True

    def __init__(self, nu0: float, theta0: float, eps: float, q_c: float, e: float | None = None) -> None:
        from .homogeneous import e_of_theta0

        self.nu0, self.theta0, self.eps, self.q_c = float(nu0), float(theta0), float(eps), float(q_c)
        self.e = float(e_of_theta0(self.nu0, self.theta0, self.eps) if e is None else e)
        self.rate = SlowRate(self.nu0, self.theta0, self.eps, self.e)
        self.tables: dict[float, RateTable] = {}
        self._layering: dict[bytes, np.ndarray] = {}
        self._lw: dict[str, float] | None = None
        self._plans: dict[bytes, _GridPlan] = {}

    @classmethod
    def derived(cls, nu0: float, theta0: float, eps: float, L: float | None = None) -> AdiabaticClosure:
        """q_c of the box: in the paper's (L = 2/eps) from generated/coefficients.json (the linear theory's n pi
        of largest sigma if the row is absent); in a box of height L (particle diameters) its critical harmonic
        2 pi m / (eps L) (solver/landau.py critical_mode)."""
        from . import landau, linear_theory, tables

        if L is not None and abs(eps * L - 2.0) > 1e-12:
            theta0, e = landau.resolve(nu0, theta0, None, eps)
            return cls(nu0, theta0, eps, 2 * math.pi * landau.critical_mode(nu0, theta0, e, eps, L) / (eps * L))
        try:
            q_c = float(tables.coefficient_row(nu0, theta0)["q_c"])
        except TableError:
            q_c = float(linear_theory.coefficient_row(nu0, theta0)["q_c"])
        return cls(nu0, theta0, eps, q_c)

    # -- the closure's pieces -----------------------------------------------------------------------------
    def table(self, kappa: float) -> RateTable:
        kappa = abs(float(kappa))
        if kappa not in self.tables:
            self.tables[kappa] = RateTable(self.rate, kappa)
        return self.tables[kappa]

    def s(self, q_xi, q_zeta) -> np.ndarray:
        """The tabulated s(q_xi, q_zeta) for one q_xi (s(-q) = s(q): the operator's k -> -k symmetry)."""
        q_xi = float(np.ravel(q_xi)[0]) if np.ndim(q_xi) else float(q_xi)
        q_zeta = np.asarray(q_zeta, float)
        if q_xi == 0.0:
            return self.layering(q_zeta)
        return self.table(q_xi)(np.sign(q_xi) * q_zeta)

    def F(self, q_xi, q_zeta) -> np.ndarray:
        """An antiderivative of s(q_xi, .) for one q_xi != 0: F(-q_xi, q) = -F(q_xi, -q)."""
        q_xi = float(np.ravel(q_xi)[0]) if np.ndim(q_xi) else float(q_xi)
        sign = 1.0 if q_xi > 0 else -1.0
        return sign * self.table(q_xi).antiderivative(sign * np.asarray(q_zeta, float))

    def layering(self, q_zeta) -> np.ndarray:
        """s(0, q_zeta), exact (direct eigenvalues), cached per array of q_zeta."""
        q_zeta = np.asarray(q_zeta, float)
        key = q_zeta.tobytes() + str(q_zeta.shape).encode()
        if key not in self._layering:
            self._layering[key] = self.rate(0.0, q_zeta)
        return self._layering[key]

    def xi_rate(self, k_xi: float, k_zeta, tau: float) -> np.ndarray:
        """Lambda_K(tau) - (sigma_c - D K_zeta^2) for one K_xi and an array of K_zeta (tabulated s)."""
        from shearband.generated import closure as generated_closure

        k_zeta = np.asarray(k_zeta, float)
        if k_xi == 0.0:
            return np.zeros_like(k_zeta)
        return generated_closure.xi_rate(self.s, self.q_c, self.eps, float(k_xi), k_zeta, tau)

    def xi_rate_exact(self, k_xi, k_zeta, tau) -> np.ndarray:
        """The same with s from fresh eigenvalues (no table), any broadcast arrays."""
        from shearband.generated import closure as generated_closure

        return generated_closure.xi_rate(self.rate, self.q_c, self.eps, np.asarray(k_xi, float),
                                         np.asarray(k_zeta, float), np.asarray(tau, float))  # fmt: skip

    def xi_exponent(self, k_xi: float, k_zeta, t0, t1) -> np.ndarray:
        """int_t0^t1 (Lambda_K - sigma_c + D K_zeta^2) for one K_xi, K_zeta and t0, t1 broadcast (exact for the
        tabulated s: the generated xi_exponent through the antiderivative F)."""
        from shearband.generated import closure as generated_closure

        k_zeta, t0, t1 = np.broadcast_arrays(np.asarray(k_zeta, float), np.asarray(t0, float), np.asarray(t1, float))
        if k_xi == 0.0:
            return np.zeros(k_zeta.shape)
        return generated_closure.xi_exponent(self.F, self._layering_of, self.q_c, self.eps, float(k_xi), k_zeta,
                                             t0, t1)  # fmt: skip

    def _layering_of(self, q_xi, q_zeta) -> np.ndarray:
        return self.layering(q_zeta)

    def xi_cumulative_grid(self, k_xi: np.ndarray, k_zeta: np.ndarray, taus) -> np.ndarray:
        """int_0^tau xi_rate for every mode of a grid, shape (len(taus), len(k_xi), len(k_zeta)): the generated
        xi_exponent on the whole grid at once (t0 = 0), F from one packed lookup. Exponents over [t0, t1] are
        differences of it (exact for the tabulated s, to the round-off of |int_0^tau|)."""
        from shearband.generated import closure as generated_closure

        taus = np.atleast_1d(np.asarray(taus, float))
        plan = self._plan(k_xi, k_zeta)
        plan.cover(0.0, float(taus.max()))
        out = generated_closure.xi_exponent(plan.F, plan.layering, self.q_c, self.eps, plan.k_xi, plan.k_zeta,
                                            0.0, taus[:, None, None])  # fmt: skip
        out[:, plan.zero_rows, :] = 0.0
        return out

    def xi_rate_grid(self, k_xi: np.ndarray, k_zeta: np.ndarray, tau: float) -> np.ndarray:
        """xi_rate of every mode of a grid at tau, shape (len(k_xi), len(k_zeta))."""
        from shearband.generated import closure as generated_closure

        plan = self._plan(k_xi, k_zeta)
        plan.cover(float(tau), float(tau))
        out = generated_closure.xi_rate(plan.s, self.q_c, self.eps, plan.k_xi, plan.k_zeta, float(tau))
        out[plan.zero_rows, :] = 0.0
        return out

    def _plan(self, k_xi: np.ndarray, k_zeta: np.ndarray) -> _GridPlan:
        k_xi, k_zeta = np.asarray(k_xi, float), np.asarray(k_zeta, float)
        key = k_xi.tobytes() + b"|" + k_zeta.tobytes()
        if key not in self._plans:
            self._plans[key] = _GridPlan(self, k_xi, k_zeta)
        return self._plans[key]

    def interpolation_error(self) -> float:
        """The largest quarter-point miss of the rate tables built so far (units of tau): a bound on the
        tabulated rate's error, and times (t1 - t0) on the exponent's."""
        return max((t.error for t in self.tables.values()), default=0.0)

    # -- the long-wave expansion (the stencils' D1, D2) ---------------------------------------------------
    def long_wave_derivatives(self) -> dict[str, float]:
        """s and its derivatives at (0, q_c)."""
        if self._lw is None:
            self._lw = self.rate.derivatives(0.0, self.q_c)
        return self._lw

    def long_wave(self, tau) -> dict[str, np.ndarray]:
        """D1, D2 and V (the first-derivative part) of the expansion at tau (generated long_wave)."""
        from shearband.generated import closure as generated_closure

        d = self.long_wave_derivatives()
        tau = np.asarray(tau, float)
        out = generated_closure.long_wave(tau, self.eps, d["s_x"], d["s_z"], d["s_xx"], d["s_xz"], d["s_zz"])
        return {k: np.broadcast_to(np.asarray(v, float), tau.shape) for k, v in out.items()}

    def __call__(self, tau):
        lw = self.long_wave(tau)
        if np.ndim(tau) == 0:
            return float(lw["D1"]), float(lw["D2"])
        return lw["D1"].copy(), lw["D2"].copy()

    def describe(self) -> dict:
        d = self.long_wave_derivatives()
        return {
            "kind": "adiabatic",
            "source": "assumptions A1-A3 of derive/closure.py; formulas and operator parts from generated/closure.py,"
            " s = max Re spec L(eps q) / eps^2 by numpy eigenvalues; per Fourier mode: Lambda_K(tau) = sigma_c -"
            " D K_zeta^2 + s(K_xi, q_c + K_zeta - tau K_xi / eps) - s(0, q_c + K_zeta)",
            "nu0": self.nu0, "theta0": self.theta0, "eps": self.eps, "e": self.e, "q_c": self.q_c,
            "long_wave_derivatives": d,
            "D1_D2": "long-wave expansion (the stencils of the paper's method); the spectral method is exact per mode",
            "interpolation": {"scheme": "piecewise quadratic in q_zeta (ends, midpoint), exact antiderivative",
                              "atol": TABLE_ATOL, "rtol": TABLE_RTOL,
                              "max_rate_error_so_far": self.interpolation_error()},
            "at_tau": self._at(),
        }  # fmt: skip


class _GridPlan:
    """The modes of one grid (k_xi rows, k_zeta columns) and a packed lookup of their rows' rate tables: each
    row's table is searched in one sorted key array, key = table number + 1/2 + arctan(q)/pi (monotone in q
    within a table, tables apart), so one searchsorted serves every mode and time."""

    def __init__(self, closure: AdiabaticClosure, k_xi: np.ndarray, k_zeta: np.ndarray) -> None:
        self.closure = closure
        safe = np.where(k_xi == 0.0, 1.0, k_xi)  # rows with K_xi = 0 have no xi-part: computed with 1, set to 0
        self.zero_rows = np.flatnonzero(k_xi == 0.0)
        self.k_xi, self.k_zeta = safe[:, None], np.asarray(k_zeta, float)[None, :]
        self.kappas = sorted({abs(float(k)) for k in safe})
        self.row_table = np.array([self.kappas.index(abs(float(k))) for k in safe])[:, None]
        self.sign = np.sign(safe)[:, None]
        start = self.sign * (closure.q_c + self.k_zeta)  # the table's q at tau = 0, per mode
        self.q0_lo = np.array([start[self.row_table[:, 0] == j].min() for j in range(len(self.kappas))])
        self.q0_hi = np.array([start[self.row_table[:, 0] == j].max() for j in range(len(self.kappas))])
        self._layering = closure.layering(closure.q_c + np.asarray(k_zeta, float))[None, :]
        self._covered = (math.inf, -math.inf)
        self._pack: tuple[np.ndarray, ...] | None = None
        self._start_key: tuple | None = None
        self._start_F = np.zeros(0)

    def cover(self, t_lo: float, t_hi: float) -> None:
        """Tables out to every mode's q over [t_lo, t_hi] (q' = sign (q_c + K_zeta) - t |K_xi| / eps)."""
        lo, hi = min(self._covered[0], t_lo), max(self._covered[1], t_hi)
        if (lo, hi) == self._covered and self._pack is not None:
            return
        eps = self.closure.eps
        for j, kappa in enumerate(self.kappas):
            drift = kappa / eps
            self.closure.table(kappa).cover(float(self.q0_lo[j] - hi * drift), float(self.q0_hi[j] - lo * drift))
        self._covered = (lo, hi)
        keys, xs, ss, ms, Fs, first, last = [], [], [], [], [], [], []
        n = 0
        for j, kappa in enumerate(self.kappas):
            x, s, sm, F = self.closure.table(kappa)._packed  # type: ignore[misc]
            keys.append(j + 0.5 + np.arctan(x) / np.pi)
            xs.append(x), ss.append(s), ms.append(np.append(sm, 0.0)), Fs.append(F)
            first.append(n)
            last.append(n + x.size - 2)
            n += x.size
        self._pack = tuple(np.concatenate(v) for v in (keys, xs, ss, ms, Fs))
        self._first, self._last = np.array(first)[self.row_table], np.array(last)[self.row_table]
        self._hint: dict[tuple, np.ndarray] = {}  # the packed arrays changed: no interval is known
        self._start_key = None

    def _locate(self, q: np.ndarray) -> tuple:
        """Interval of every query: the previous call's interval for this shape where it still holds (the modes
        drift slowly), a search of the packed keys for the rest."""
        keys, x, s, sm, F = self._pack  # type: ignore[misc]
        qq = self.sign * q
        first, last = np.broadcast_to(self._first, qq.shape), np.broadcast_to(self._last, qq.shape)
        i = self._hint.get(qq.shape)
        if i is None:
            i = np.empty(qq.shape, dtype=np.intp)
            miss = np.ones(qq.shape, dtype=bool)
        else:
            miss = (qq < x[i]) | (qq >= x[i + 1])
            miss |= (i < first) | (i > last)
        if miss.any():
            rows = np.broadcast_to(self.row_table, qq.shape)[miss]
            lo, hi, qm = first[miss], last[miss], qq[miss]
            found = np.clip(np.searchsorted(keys, rows + 0.5 + np.arctan(qm) / np.pi, side="right") - 1, lo, hi)
            found = np.where((qm < x[found]) & (found > lo), found - 1, found)  # the key's rounding, corrected
            found = np.where((qm >= x[found + 1]) & (found < hi), found + 1, found)  # so the interval is unique
            i[miss] = found
        self._hint[qq.shape] = i
        h = x[i + 1] - x[i]
        return (qq - x[i]) / h, h, s[i], sm[i], s[i + 1], F[i]

    def F(self, k_xi, q) -> np.ndarray:
        """The antiderivative of s(K_xi, .) of each row at q (k_xi is the plan's own row array); the value at the
        modes' starting points (q of tau = 0, asked at every call) is kept."""
        q = np.asarray(q, float)
        key = (q.shape, q.tobytes())
        if key == self._start_key:
            return self._start_F
        out = self._F(q)
        if self._start_key is None:
            self._start_key, self._start_F = key, out
        return out

    def _F(self, q: np.ndarray) -> np.ndarray:
        u, h, s0, sm, s1, F = self._locate(q)
        u2, u3 = u * u, u * u * u
        return self.sign * (F + h * (s0 * (2 * u3 / 3 - 1.5 * u2 + u) + sm * (2 * u2 - 4 * u3 / 3)
                                     + s1 * (2 * u3 / 3 - 0.5 * u2)))  # fmt: skip

    def s(self, k_xi, q) -> np.ndarray:
        """s(K_xi, q) of each row (tabulated), or s(0, q_c + K_zeta) when called with K_xi = 0."""
        if np.ndim(k_xi) == 0 and float(k_xi) == 0.0:
            return self._layering
        u, _, s0, sm, s1, _ = self._locate(np.asarray(q, float))
        return s0 * (2 * u * u - 3 * u + 1) + sm * 4 * u * (1 - u) + s1 * u * (2 * u - 1)

    def layering(self, k_xi, q) -> np.ndarray:
        return self._layering


class XiGrowth:
    """How much the xi-structure of a field can still grow relative to a reference layering mode (rate
    sigma_c + reference, constant), from the linear part:

        g(tau) = max(0, sup_{tau' in [tau, tau_end]} max_{K_xi != 0} int_tau^tau' (Lambda_K - sigma_c - reference
                 + L_N) ds),

    Lambda_K the rate of the mode K the method integrates (the per-mode closure's exact rate, or sigma_c -
    D1 k_xi^2 - D2 k_xi k_zeta - D k_zeta^2 with the method's symbols for the wavenumbers), L_N a bound on the
    nonlinear coupling (of both). tau' runs over SAMPLES_EVEN even and SAMPLES_NEAR geometrically spaced times."""

    SAMPLES_EVEN = 301
    SAMPLES_NEAR = 200

    def __init__(self, closure: Closure, tau_end: float) -> None:
        self.closure, self.tau_end = closure, float(tau_end)

    def times(self, tau: float) -> np.ndarray:
        span = self.tau_end - tau
        if span <= 0:
            return np.array([tau])
        near = tau + np.geomspace(min(1e-6, span), span, self.SAMPLES_NEAR)
        return np.unique(np.concatenate([[tau], np.linspace(tau, self.tau_end, self.SAMPLES_EVEN), near]))

    def bound(self, tau: float, D: float, k_xi: np.ndarray, k_zeta: np.ndarray, L_N: float = 0.0,
              symbols: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None, per_mode: bool | None = None,
              reference: float = 0.0) -> float:
        """g(tau) for the grid of wavenumbers k_xi (rows), k_zeta (columns); `symbols` = (k_xi^2 per row,
        k_xi k_zeta, k_zeta^2 per column) of the D1, D2 form (default: the exact k's), unused per mode;
        per_mode = False uses a per-mode closure's long-wave D1, D2 (what the stencils integrate)."""
        ts = self.times(float(tau))
        dt = ts - ts[0]
        rows = np.flatnonzero(np.asarray(k_xi) != 0.0)
        if rows.size == 0 or dt[-1] == 0.0:
            return 0.0
        k_xi, k_zeta = np.asarray(k_xi, float), np.asarray(k_zeta, float)
        best = -math.inf
        if self.closure.per_mode if per_mode is None else per_mode:
            for i in range(0, ts.size, 32):
                chunk = np.concatenate([[ts[0]], ts[i : i + 32]])
                G = self.closure.xi_cumulative_grid(k_xi[rows], k_zeta, chunk)  # type: ignore[attr-defined]
                lin = (L_N - reference - D * k_zeta**2)[None, None, :] * (chunk[1:] - ts[0])[:, None, None]
                rel = G[1:] - G[0] + lin
                best = max(best, float(rel.max()))
        else:
            kx2, kxz, kz2 = symbols if symbols is not None else (k_xi**2, k_xi[:, None] * k_zeta[None, :], k_zeta**2)
            pieces = np.array(_integrals(self.closure, list(zip(ts[:-1], ts[1:], strict=True))))
            I1, I2 = (np.concatenate([[0.0], np.cumsum(pieces[:, m])]) for m in (0, 1))
            for j in range(1, ts.size):
                rel = -kx2[rows, None] * I1[j] - kxz[rows] * I2[j] + (L_N - reference - D * kz2)[None, :] * dt[j]
                best = max(best, float(rel.max()))
        return max(0.0, best)


# --- integrals of D1, D2 over time (the spectral method's integrating factor) ----------------------------
GL_NODES = 12
GL_PANEL = 2.5e-3
_X, _W = np.polynomial.legendre.leggauss(GL_NODES)


def integrate_d12(closure: Closure, t0: float, t1: float) -> tuple[float, float]:
    """int_t0^t1 D1, int_t0^t1 D2 by composite Gauss-Legendre (GL_NODES per panel <= GL_PANEL)."""
    ((i1, i2),) = _integrals(closure, [(t0, t1)])
    return i1, i2


def _integrals(closure: Closure, intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """integrate_d12 over several intervals with one call of the closure."""
    nodes, weights, owner = [], [], []
    for k, (t0, t1) in enumerate(intervals):
        if t1 == t0:
            continue
        panels = max(1, math.ceil(abs(t1 - t0) / GL_PANEL - 1e-9))
        edges = np.linspace(t0, t1, panels + 1)
        half = 0.5 * (edges[1:] - edges[:-1])
        mid = 0.5 * (edges[1:] + edges[:-1])
        nodes.append((mid[:, None] + half[:, None] * _X[None, :]).ravel())
        weights.append((half[:, None] * _W[None, :]).ravel())
        owner.append(np.full(nodes[-1].size, k))
    out = [(0.0, 0.0)] * len(intervals)
    if not nodes:
        return out
    x, w, o = np.concatenate(nodes), np.concatenate(weights), np.concatenate(owner)
    d1, d2 = closure.values(x)
    s1 = np.bincount(o, weights=w * d1, minlength=len(intervals))
    s2 = np.bincount(o, weights=w * d2, minlength=len(intervals))
    return [(float(s1[k]), float(s2[k])) for k in range(len(intervals))]


# --- which closure a scene runs with ----------------------------------------------------------------------
def closure_for_scene(scene) -> tuple[Closure, str]:
    """The closure a scene asks for and the label of its source (summary.json coefficients.sources.D1_D2).

    coefficients.closure names it; absent, numbers for coefficients.D1, D2 mean a constant closure and
    'derived' (or nothing, in 2D) the adiabatic one. A 1D scene with neither has none (D1 = D2 = 0)."""
    from .scene import CLOSURES, SceneError

    vals = scene.coeff_values
    kind = getattr(scene, "closure", None)
    d1, d2 = vals.get("D1", "derived"), vals.get("D2", "derived")
    numbers = not isinstance(d1, str) or not isinstance(d2, str)
    if numbers and (isinstance(d1, str) or isinstance(d2, str)):
        raise SceneError("D1 and D2 must both be 'derived' or both numbers")
    if kind is None:
        if scene.dim == 1 and "D1" not in vals and "D2" not in vals:
            return ConstantClosure(0.0, 0.0), "none (1D: no xi dependence)"
        kind = "constant" if numbers else "adiabatic"
    if kind not in CLOSURES:
        raise SceneError(f"coefficients.closure = {kind!r} is out of range: want one of {', '.join(CLOSURES)}")
    if kind == "constant":
        if not numbers:
            raise SceneError("coefficients.closure = 'constant' needs numbers for coefficients.D1 and D2")
        overridden = {"coefficients.D1", "coefficients.D2"} & set(scene.overrides)
        return ConstantClosure(float(d1), float(d2)), "override" if overridden else "scene"
    if numbers:
        raise SceneError(f"coefficients.closure = {kind!r} derives D1, D2: give D1 = D2 = 'derived' (or leave them"
                         " out), or numbers with closure = 'constant'")  # fmt: skip
    try:
        if kind == "hybrid-H1-H3":
            return HybridClosure.derived(scene.nu0, scene.theta0, scene.eps), "derived (hybrid-H1-H3)"
        return AdiabaticClosure.derived(scene.nu0, scene.theta0, scene.eps, scene.L), "derived (adiabatic)"
    except (TableError, ParameterError) as exc:
        raise SceneError(str(exc)) from None
