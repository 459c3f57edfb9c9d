"""Weakly nonlinear expansion of Eqs. (1)-(3) for layering (x-independent) disturbances.

The disturbance of phi_0 is expanded in powers of the mode amplitude A(t) and its conjugate,
each power carrying its harmonic of the critical mode exp(i k y), k = eps q_c:

    phi - phi_0 = sum_{m+n >= 1} A^m conj(A)^n phi_mn exp(i (m - n) k y),
    dA/dt = lambda A + c3 A |A|^2 + c5 A |A|^4,                                     (*)

with phi_10 = r the slow eigenvector of L(k). With A = eps A_1 + eps^2 A_2 + ... (Eq. (9)) the
power A^m conj(A)^n is of order eps^(m+n), so the problem at total degree p = m + n is the
O(eps^p) problem of the paper's expansion: degree 2 gives the mean-field (h = 0) and second
harmonic (h = 2) corrections, degree 3 the third harmonic and, at h = 1, the solvability
condition fixing c3 (Eq. (10)); degree 4 the next corrections, degree 5 at h = 1 fixes c5
(Eq. (12)). At each degree the operator L(h k) - (m lambda + n conj(lambda)) is inverted
(Stuart-Watson: the growth of the slaved term is kept, since sigma_c is O(1) in tau units like
the slaved slow rates); the amplitude is defined by l . phi_mn = 0 for h = 1, m + n > 1, with
l the left (adjoint) eigenvector, l . r = 1, and r normalised to unit density component.

Here lambda, c3(eps), c5(eps) are in units of t. In units of tau = eps^2 t the density amplitude obeys
dA/dtau = sigma_c A + c3 |A|^2 A + c5 |A|^4 A with c3 = c3(eps)/eps^2, c5 = c5(eps)/eps^2, both O(1) as
eps -> 0; the paper's rescaled amplitude A / eps^(1/2) carries beta_bar = eps c3 and gamma_bar = eps c5
(Eqs. (11), (12)). The expansion is done at finite eps with 30-digit arithmetic; derive/coefficients.py
extrapolates eps -> 0.

The nonlinear terms are not expanded by hand: the SymPy right-hand side of Eqs. (1)-(3) is
evaluated over truncated power series in (A, conj(A)) (:class:`Series`), so every product,
1/nu, theta^(1/2) and Table 1 function is Taylor-expanded exactly to the order needed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache

import mpmath
import sympy as sp

from . import hydrodynamics as hd
from . import transport

DPS = 30
Key = tuple[int, int]


class Series:
    """A truncated power series in (A, conj A): {(m, n): coefficient}, total degree <= order."""

    __slots__ = ("c", "order")

    def __init__(self, c: dict[Key, object], order: int) -> None:
        self.c = {k: v for k, v in c.items() if k[0] + k[1] <= order}
        self.order = order

    @classmethod
    def const(cls, value: object, order: int) -> Series:
        return cls({(0, 0): mpmath.mpmathify(value)}, order)

    def __add__(self, other: Series) -> Series:
        out = dict(self.c)
        for k, v in other.c.items():
            out[k] = out.get(k, 0) + v
        return Series(out, self.order)

    def __mul__(self, other: Series) -> Series:
        out: dict[Key, object] = {}
        for (a, b), v in self.c.items():
            for (c, d), w in other.c.items():
                if a + b + c + d <= self.order:
                    k = (a + c, b + d)
                    out[k] = out.get(k, 0) + v * w
        return Series(out, self.order)

    def scale(self, s: object) -> Series:
        return Series({k: s * v for k, v in self.c.items()}, self.order)

    def split(self) -> tuple[object, Series]:
        """(constant term, the rest)."""
        rest = {k: v for k, v in self.c.items() if k != (0, 0)}
        return self.c.get((0, 0), mpmath.mpf(0)), Series(rest, self.order)

    def compose(self, taylor: Sequence[object]) -> Series:
        """f(self) from f's derivatives at the constant term: sum_j f^(j)(x0) (x - x0)^j / j!."""
        _, s = self.split()
        out = Series.const(taylor[0], self.order)
        power = Series.const(1, self.order)
        for j in range(1, self.order + 1):
            power = power * s
            if not power.c:
                break
            out = out + power.scale(taylor[j] / mpmath.factorial(j))
        return out

    def power(self, alpha: sp.Rational) -> Series:
        """self ** alpha by the binomial series about the constant term."""
        x0, _ = self.split()
        a = mpmath.mpf(alpha.p) / alpha.q
        taylor = [mpmath.mpf(1)]
        for j in range(1, self.order + 1):
            taylor.append(taylor[-1] * (a - j + 1))
        return self.compose([t * x0 ** (a - j) for j, t in enumerate(taylor)])


@dataclass(frozen=True)
class System:
    """A 1D (y-only) system d phi/dt = F(phi) on jets, evaluated on Fourier-Taylor series.

    ``rhs`` are SymPy expressions in the jet symbols ``jets[f][ny]`` (field f, ny y-derivatives);
    ``base`` the jet values of the steady state; ``functions`` maps each abstract function of
    one jet to its derivatives at the base value; ``constants`` the numeric parameters.
    """

    fields: tuple[str, ...]
    rhs: tuple[sp.Expr, ...]
    jets: dict[str, tuple[sp.Symbol, ...]]
    base: dict[sp.Symbol, object]
    functions: dict[sp.Function, Callable[[int], object]] = field(default_factory=dict)
    constants: dict[sp.Symbol, object] = field(default_factory=dict)

    def evaluate(self, phi: dict[Key, Sequence[object]], k: object, order: int) -> list[Series]:
        """F(phi_0 + sum A^m conj(A)^n phi_mn e^{i(m-n)ky}), coefficient-wise, to total degree ``order``."""
        values: dict[sp.Basic, Series] = {}
        for i, f in enumerate(self.fields):
            for ny, s in enumerate(self.jets[f]):
                c: dict[Key, object] = {(0, 0): mpmath.mpmathify(self.base.get(s, 0))}
                for (m, n), vec in phi.items():
                    c[(m, n)] = c.get((m, n), 0) + (1j * (m - n) * k) ** ny * vec[i]
                values[s] = Series(c, order)
        for s, v in self.constants.items():
            values[s] = Series.const(v, order)
        memo: dict[sp.Basic, Series] = {}

        def ev(node: sp.Basic) -> Series:
            if node in values:
                return values[node]
            if node in memo:
                return memo[node]
            if node.is_Number or node.is_NumberSymbol or (node.is_number and not node.free_symbols):
                out = Series.const(mpmath.mpmathify(sp.N(node, DPS + 5)), order)
            elif node.is_Add:
                out = Series({}, order)
                for a in node.args:
                    out = out + ev(a)
            elif node.is_Mul:
                out = Series.const(1, order)
                for a in node.args:
                    out = out * ev(a)
            elif node.is_Pow:
                b, ex = node.args
                if ex.is_Integer and ex > 0:
                    out = Series.const(1, order)
                    for _ in range(int(ex)):
                        out = out * ev(b)
                else:
                    out = ev(b).power(sp.Rational(ex))
            elif isinstance(node, sp.Derivative):
                (f_call,) = node.args[:1]
                n_d = sum(c for _, c in node.variable_count)
                fn = self.functions[f_call.func]
                out = ev(f_call.args[0]).compose([fn(n_d + j) for j in range(order + 1)])
            elif isinstance(node, sp.core.function.AppliedUndef):
                fn = self.functions[node.func]
                out = ev(node.args[0]).compose([fn(j) for j in range(order + 1)])
            else:
                raise TypeError(f"cannot expand {node!r}")
            memo[node] = out
            return out

        return [ev(r) for r in self.rhs]

    def linear_matrix(self, k: object) -> mpmath.matrix:
        """L(k): the Jacobian of F at the base state on the mode exp(i k y)."""
        n = len(self.fields)
        L = mpmath.matrix(n, n)
        for j in range(n):
            e_j = [mpmath.mpf(int(i == j)) for i in range(n)]
            col = self.evaluate({(1, 0): e_j}, k, order=1)
            for i in range(n):
                L[i, j] = col[i].c.get((1, 0), 0)
        return L


@dataclass
class Expansion:
    """Result of :func:`amplitude_expansion`: lambda, the eigenvectors, the Landau coefficients."""

    k: object
    lam: object
    r: list
    left: list
    c: dict[int, object]
    phi: dict[Key, list]
    slaved_rates: dict[str, list]


def _solve(A: mpmath.matrix, b: Sequence[object]) -> list:
    return list(mpmath.lu_solve(A, mpmath.matrix(list(b))))


def slow_eigenpair(L: mpmath.matrix, n_slow: int, pick: Callable[[list], int] | None = None) -> tuple:
    """(lambda, r, l) of the slow eigenvalue with the largest real part; r[0] = 1, l . r = 1.

    The slow eigenvalues are the n_slow of smallest modulus; ``pick`` may choose another one.
    """
    ev, left, right = mpmath.eig(L, left=True, right=True)
    order = sorted(range(len(ev)), key=lambda i: abs(ev[i]))[:n_slow]
    i = pick(order) if pick else max(order, key=lambda j: mpmath.re(ev[j]))
    n = L.rows
    r = [right[a, i] for a in range(n)]
    norm = r[0] if abs(r[0]) > 0 else r[int(max(range(n), key=lambda a: abs(r[a])))]
    r = [x / norm for x in r]
    lv = [left[i, a] for a in range(n)]
    lr = sum(lv[a] * r[a] for a in range(n))
    return ev[i], r, [x / lr for x in lv]


def amplitude_expansion(
    system: System, k: object, order: int = 5, n_slow: int = 2, scale: object = 1
) -> Expansion:
    """Solve the degree-2 ... degree-``order`` problems; c[1] = c3, c[2] = c5 of Eq. (*).

    ``scale`` multiplies the eigenvector r (r[0] = scale): the amplitude changes by 1/scale,
    so c3 changes by |scale|^2 and c5 by |scale|^4, their signs not at all.
    """
    n = len(system.fields)
    with mpmath.workdps(DPS):
        k = mpmath.mpf(k)
        L1 = system.linear_matrix(k)
        lam, r, left = slow_eigenpair(L1, n_slow)
        r, left = [scale * x for x in r], [x / scale for x in left]
        phi: dict[Key, list] = {(1, 0): r, (0, 1): [mpmath.conj(x) for x in r]}
        c: dict[int, object] = {}
        mats: dict[int, mpmath.matrix] = {1: L1}
        slaved: dict[str, list] = {"h=1": list(mpmath.eig(L1, left=False, right=False))}
        for p in range(2, order + 1):
            F = system.evaluate(phi, k, order=p)
            new: dict[Key, list] = {}
            for m in range(p, -1, -1):
                nn = p - m
                if m < nn:
                    break
                h = m - nn
                s = m * lam + nn * mpmath.conj(lam)
                b = [-F[i].c.get((m, nn), 0) for i in range(n)]
                for j in range(1, nn + 1):
                    if (m - j, nn - j) in phi and j in c:
                        coef = (m - j) * c[j] + (nn - j) * mpmath.conj(c[j])
                        b = [b[i] + coef * phi[(m - j, nn - j)][i] for i in range(n)]
                if h not in mats:
                    mats[h] = system.linear_matrix(h * k)
                    slaved[f"h={h}"] = list(mpmath.eig(mats[h], left=False, right=False))
                A = mats[h] - s * mpmath.eye(n)
                if h == 1:
                    j = nn  # (m, nn) = (j + 1, j): the resonant term c_j r
                    c[j] = -sum(left[i] * b[i] for i in range(n))
                    b = [b[i] + c[j] * r[i] for i in range(n)]
                    A = A + mpmath.matrix(r) * mpmath.matrix(left).T
                new[(m, nn)] = _solve(A, b)
            for (m, nn), v in new.items():
                phi[(m, nn)] = v
                if m != nn:
                    phi[(nn, m)] = [mpmath.conj(x) for x in v]
        return Expansion(k=k, lam=lam, r=r, left=left, c=c, phi=phi, slaved_rates=slaved)


def residual(system: System, ex: Expansion, order: int) -> float:
    """Largest |F(phi) - d phi/dt| over all coefficients of total degree <= order (zero if solved)."""
    with mpmath.workdps(DPS):
        F = system.evaluate(ex.phi, ex.k, order=order)
        worst = mpmath.mpf(0)
        for (m, nn), vec in ex.phi.items():
            if m + nn > order:
                continue
            dt = [(m * ex.lam + nn * mpmath.conj(ex.lam)) * x for x in vec]
            for j, cj in ex.c.items():
                if (m - j, nn - j) in ex.phi:
                    coef = (m - j) * cj + (nn - j) * mpmath.conj(cj)
                    dt = [dt[i] + coef * ex.phi[(m - j, nn - j)][i] for i in range(len(vec))]
            for i in range(len(vec)):
                worst = max(worst, abs(F[i].c.get((m, nn), 0) - dt[i]))
        return float(worst)


# --- the granular system -------------------------------------------------------------------

Y_ORDER = hd.MAX_DERIVATIVE + 1


@cache
def layering_rhs() -> tuple[sp.Expr, ...]:
    """Eqs. (1)-(3) for x-independent fields: x-derivatives vanish; u enters only via d_y u."""
    zero = {hd.jet(f, a, b): 0 for f, a, b in hd.jets() if a > 0}
    zero[hd.jet("u")] = 0  # u multiplies only x-derivatives; its shear eps y lives in d_y u
    return tuple(sp.expand(r.subs(zero)) for r in hd.rhs())


@cache
def _transport_derivatives(name: str, order: int) -> tuple[Callable, ...]:
    """d^j f / d nu^j (nu, e) of a Table 1 function, j = 0 ... order, as mpmath functions."""
    x, r = sp.symbols("x r")
    expr = transport.table1(x, r)[name]
    out = []
    for _ in range(order + 1):
        out.append(sp.lambdify((x, r), expr, "mpmath"))
        expr = sp.diff(expr, x)
    return tuple(out)


def granular_system(nu_value: sp.Rational, theta_value: object, eps_value: object, order: int = 5) -> System:
    """The layering system at (nu0, theta0, eps), e from the energy balance (30 digits)."""
    from .homogeneous import e_value

    with mpmath.workdps(DPS):
        e_num = e_value(float(nu_value), float(theta_value), float(eps_value), digits=DPS)
        jets = {f: tuple(hd.jet(f, 0, ny) for ny in range(Y_ORDER + 1)) for f in hd.FIELDS}
        base = {hd.jet("nu"): mpmath.mpf(sp.N(nu_value, DPS)), hd.jet("theta"): mpmath.mpf(theta_value),
                hd.jet("u", 0, 1): mpmath.mpf(eps_value)}
        functions = {}
        n_deriv = order + 2
        x = base[hd.jet("nu")]
        for name, fn in hd.TRANSPORT.items():
            values = [d(x, e_num) for d in _transport_derivatives(name, n_deriv)]
            functions[fn] = values.__getitem__
        constants = {hd.Delta: 1 - e_num**2, hd.eps: mpmath.mpf(eps_value)}
    return System(fields=hd.FIELDS, rhs=layering_rhs(), jets=jets, base=base, functions=functions,
                  constants=constants)
