"""Landau coefficients of the critical layering mode for any box and temperature, at run time (no SymPy).

The amplitude A of the critical mode (density component of the slow eigenvector r, r[0] = 1) obeys

    dA/dtau = sigma_c A + D d_zeta^2 A + c3 |A|^2 A + c5 |A|^4 A,

the TDGL of Eqs. (10)/(12) in the unscaled amplitude; the paper's A-bar = A / eps^(1/2) of Eqs. (11),
(12), (16), (17) carries beta_bar = eps c3 and gamma_bar = eps c5. c3 and c5 are the eps -> 0 limits
(at fixed theta0 and q) of c3(eps)/eps^2 and c5(eps)/eps^2, the coefficients of dA/dt of the
Stuart-Watson hierarchy at finite eps, built as derive/multiscale.amplitude_expansion builds it: same
normalisation (r[0] = 1, l.r = 1), amplitude condition l.phi_mn = 0 on the first harmonic for m + n > 1,
slaved terms that keep their growth rate m lambda + n conj(lambda).

How: generated/layering.py is the right-hand side of Eqs. (1)-(3) for y-dependent fields, printed
type-generically; evaluated on :class:`Series` (truncated power series in A, conj A to total degree 5)
it Taylor-expands every product, power and Table 1 function by itself. The hierarchy is solved in
double precision at six eps, all columns of one batch (several parameter points may share it), and
the limits are extrapolated in eps^2 (the expansion is even in eps: x -> -x, u -> -u maps eps to -eps).

The assumption that matters: Eqs. (1)-(6) are invariant under theta -> s^2 theta, v -> s v, t -> t/s,
eps -> s eps, so the small parameters are eps / theta0^(1/2) and k = eps q (units of 1/d); the
extrapolation points are placed on those scales (:func:`extrapolation_points`). The slow rates are
O(eps^2 q^2) against the O(eps) shear coupling, so normwise-stable linear algebra would lose
1 / (eps min(1, q theta0^(1/2))^2) digits; the eigenpair is Newton-refined and every solve equilibrated
and iteratively refined, which leaves the (much smaller) componentwise condition of the problem.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from functools import cache

import numpy as np

from shearband.generated import layering, model
from shearband.rundir.errors import ParameterError

ORDER = 5
"""Total degree of the amplitude expansion: c3 at degree 3, c5 at degree 5."""
GAP_FACTOR = 3.0
"""gap_ok: every slaved slow mode decays at least GAP_FACTOR times faster than |sigma_c| (as derive/coefficients)."""
ORDERING_FACTOR = 3.0
"""A box harmonic is resolved by the long-wave ordering if, in the exact spectrum of L(k) at the given eps,
the slower sound mode is at least ORDERING_FACTOR times faster (in modulus) than the faster slow mode."""
K_MAX = 1.0
"""No harmonic with k = 2 pi m / L above K_MAX (units of 1/d: wavelengths below 2 pi d) is considered."""
EPS_SCALE = tuple(0.016 / 2**j for j in range(6))
"""Extrapolation points s: eps = s theta0^(1/2) / max(1, q theta0^(1/2)), i.e. eps / theta0^(1/2) <= s and k <= s."""
DELTA_MAX = 0.1
"""Largest inelasticity 1 - e^2 among the extrapolation points (see :func:`extrapolation_points`)."""
NU_MAX = 0.7
BATCH = 8
"""Parameter points per amplitude-expansion batch in :func:`coefficients_batch` (arrays stay in cache)."""
L_C_RTOL = 1e-12
"""critical_box: relative tolerance of the root q_max of sigma(q) = 0, hence of L_c."""
_N_FIELDS = 4
_FIELD = {f: i for i, f in enumerate(layering.FIELDS)}


# --- truncated bivariate power series -------------------------------------------------------------


@cache
def _monomials(order: int) -> tuple[tuple[int, int], ...]:
    """(m, n) of A^m conj(A)^n, m + n <= order, by total degree: truncation to a lower order is a prefix."""
    return tuple((d - j, j) for d in range(order + 1) for j in range(d + 1))


@cache
def _index(order: int) -> dict[tuple[int, int], int]:
    return {mn: i for i, mn in enumerate(_monomials(order))}


@cache
def _product_tables(order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(I, J, starts): the monomial pairs whose product survives truncation, grouped by their product."""
    mono, index = _monomials(order), _index(order)
    pairs = sorted(
        (index[(a + c, b + d)], i, j)
        for i, (a, b) in enumerate(mono)
        for j, (c, d) in enumerate(mono)
        if a + b + c + d <= order
    )
    k, i, j = (np.array(x) for x in zip(*pairs, strict=True))
    starts = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
    return i, j, starts


class Series:
    """Truncated power series sum_{m+n <= order} c_mn A^m conj(A)^n with complex coefficients.

    ``c`` has shape (n_monomials, batch): one independent series per batch column. Products are
    truncated 2D convolutions; ``x ** a`` for negative or non-integer a is the binomial series about
    the constant term (which must not vanish). Operands may be numbers or arrays of shape (batch,).
    """

    __slots__ = ("c", "order")
    __array_ufunc__ = None  # numpy arrays defer to the reflected operators below

    def __init__(self, c: np.ndarray, order: int) -> None:
        self.c = c
        self.order = order

    def __add__(self, other: object) -> Series:
        if isinstance(other, Series):
            return Series(self.c + other.c, self.order)
        c = self.c.copy()
        c[0] = c[0] + other
        return Series(c, self.order)

    __radd__ = __add__

    def __neg__(self) -> Series:
        return Series(-self.c, self.order)

    def __sub__(self, other: object) -> Series:
        return self + (-other)  # type: ignore[operator]

    def __rsub__(self, other: object) -> Series:
        return (-self) + other

    def __mul__(self, other: object) -> Series:
        if not isinstance(other, Series):
            return Series(self.c * other, self.order)
        i, j, starts = _product_tables(self.order)
        return Series(np.add.reduceat(self.c.take(i, axis=0) * other.c.take(j, axis=0), starts, axis=0), self.order)

    __rmul__ = __mul__

    def __truediv__(self, other: object) -> Series:
        if isinstance(other, Series):
            return self * other ** (-1)
        return Series(self.c / other, self.order)

    def __rtruediv__(self, other: object) -> Series:
        return self ** (-1) * other

    def __pow__(self, a: float) -> Series:
        if isinstance(a, int) and a > 0:
            out = self
            for _ in range(a - 1):
                out = out * self
            return out
        x0 = self.c[0]
        y = Series(self.c / x0, self.order)
        y.c[0] = 0.0
        coef, terms = 1.0, [1.0]
        for j in range(1, self.order + 1):  # binom(a, j)
            coef *= (a - j + 1) / j
            terms.append(coef)
        out = Series(np.zeros_like(self.c), self.order) + terms[-1]
        for t in reversed(terms[:-1]):  # Horner in y = x / x0 - 1
            out = out * y + t
        return out * x0**a


# --- the layering equations on the amplitude ansatz ------------------------------------------------


def inelasticity(nu0: np.ndarray, theta0: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """Delta = 1 - e^2 from the energy balance 1 - e^2 = sqrt(2 pi) eta(nu0; e) eps^2 / (2 nu0^2 g theta0).

    Solved for Delta itself, so Delta keeps full relative precision however small eps is (computing it
    as 1 - e^2 would not): false position (Illinois) on Delta in [0, 1], where the residual
    Delta - c eta(nu0; (1 - Delta)^(1/2)) is negative at 0 and, if a steady state exists, positive at 1.
    """
    nu0, theta0, eps = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (nu0, theta0, eps)))
    c = np.sqrt(2 * np.pi) * eps**2 / (2 * nu0**2 * model.table1(nu0, np.ones_like(nu0))["g"] * theta0)

    def f(delta: np.ndarray) -> np.ndarray:
        return delta - c * model.table1(nu0, np.sqrt(1.0 - delta))["eta"]

    a, b = np.zeros_like(c), np.ones_like(c)
    fa, fb = f(a), f(b)
    if not np.all(fb > 0):
        i = np.unravel_index(np.argmin(fb), fb.shape)
        raise ParameterError(
            f"theta0 = {float(theta0[i]):g} is too small for eps = {float(eps[i]):g} at nu0 = {float(nu0[i]):g}: "
            "no e in (0, 1) balances the shear heating"
        )
    delta, side = a, np.zeros(c.shape, dtype=int)
    for _ in range(200):
        new = (a * fb - b * fa) / (fb - fa)
        fn = f(new)
        done = np.all((np.abs(new - delta) <= 4e-16 * new) | (fn == 0))
        delta = new
        if done:
            break
        right = (fn > 0) == (fb > 0)  # new replaces b; the end kept twice in a row has its value halved
        fa = np.where(right, np.where(side == -1, fa / 2, fa), fn)
        fb = np.where(right, fn, np.where(side == 1, fb / 2, fb))
        a, b = np.where(right, a, new), np.where(right, new, b)
        side = np.where(right, -1, 1)
    return delta


class _Base:
    """phi_0 per batch column: jets nu0, theta0, u_y = eps; restitution e and Delta = 1 - e^2."""

    def __init__(self, nu0: np.ndarray, theta0: np.ndarray, eps: np.ndarray) -> None:
        self.nu0, self.theta0, self.eps = (np.asarray(a, dtype=float) for a in (nu0, theta0, eps))
        self.delta = inelasticity(self.nu0, self.theta0, self.eps)
        self.e = np.sqrt(1.0 - self.delta)

    def value(self, field: str, ny: int) -> np.ndarray:
        if ny:
            return self.eps * (field == "u" and ny == 1)
        return {"nu": self.nu0, "theta": self.theta0}.get(field, np.zeros_like(self.eps))

    def repeat(self, times: int) -> _Base:
        out = object.__new__(_Base)
        for name in ("nu0", "theta0", "eps", "delta", "e"):
            setattr(out, name, np.repeat(getattr(self, name), times))
        return out


def _evaluate(base: _Base, phi: dict[tuple[int, int], np.ndarray], k: np.ndarray, order: int) -> list[Series]:
    """The layering right-hand side on phi_0 + sum A^m conj(A)^n phi_mn e^{i(m-n)ky}, to total degree ``order``.

    ``phi[(m, n)]`` has shape (4, batch); ``k`` (batch,) is the wavenumber in units of 1/d.
    """
    index = _index(order)
    coef = np.zeros((len(index), _N_FIELDS, k.size), dtype=complex)
    for mn, vec in phi.items():
        if sum(mn) <= order:
            coef[index[mn]] = vec
    h = np.array([m - n for m, n in index], dtype=float)
    ik = 1j * h[:, None] * k[None, :]  # d/dy of the (m, n) term
    args = []
    for field, ny in layering.JETS:
        c = coef[:, _FIELD[field]] * ik**ny
        c[0] += base.value(field, ny)
        args.append(Series(c, order))
    return list(layering.rhs(*args, base.e, base.delta))


def operators(base: _Base, k: np.ndarray, harmonics: list[int]) -> np.ndarray:
    """L(h k) for every harmonic h and batch column: shape (len(harmonics), batch, 4, 4), units of t.

    The Jacobian of the generated right-hand side, by one first-order evaluation with a column per
    unit vector (so Delta stays exact, see :func:`inelasticity`).
    """
    nh, nb = len(harmonics), k.size
    cols = _N_FIELDS * nh
    big = base.repeat(cols)  # column order: (batch, harmonic, field j)
    kk = np.repeat(k, cols) * np.tile(np.repeat(np.asarray(harmonics, dtype=float), _N_FIELDS), nb)
    unit = np.tile(np.eye(_N_FIELDS), (1, nh * nb))
    F = _evaluate(big, {(1, 0): unit}, kk, order=1)
    idx = _index(1)[(1, 0)]
    L = np.stack([f.c[idx] for f in F])  # (row i, column)
    return L.reshape(_N_FIELDS, nb, nh, _N_FIELDS).transpose(2, 1, 0, 3)


def _newton_eigenvector(L: np.ndarray, lam: np.ndarray, v: np.ndarray, pin: np.ndarray, steps: int = 3
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Newton refinement of L v = lam v per batch, with v[pin] held fixed; returns (lam, v).

    The residual is exact to round-off componentwise, so the refined pair carries the componentwise
    condition of the problem, not LAPACK's normwise backward error 1e-16 |L| (which the O(eps) shear
    coupling makes large against O(eps^2) slow eigenvalues). Rows and columns are equilibrated.
    """
    b = np.arange(L.shape[0])
    eye = np.eye(L.shape[-1])
    for _ in range(steps):
        res = np.einsum("bij,bj->bi", L, v) - lam[:, None] * v
        J = L - lam[:, None, None] * eye
        J[b, :, pin] = -v  # the unknown in the pinned slot is d lam
        col = np.max(np.abs(J), axis=1)
        J = J / col[:, None, :]
        row = np.max(np.abs(J), axis=2)
        z = np.linalg.solve(J / row[:, :, None], (-res / row)[:, :, None])[:, :, 0] / col
        d_lam = z[b, pin]
        z[b, pin] = 0.0
        lam, v = lam + d_lam, v + z
    return lam, v


def _slow_eigenpair(L: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per batch: (lambda, r, l, both slow eigenvalues) of the top slow mode; r[0] = 1, l.r = 1.

    Slow = the two eigenvalues of smallest modulus; top = the larger real part (derive's slow_eigenpair).
    LAPACK's pair is refined by Newton's method (:func:`_newton_eigenvector`) for r and for l.
    """
    ev, V = np.linalg.eig(L)
    W = np.linalg.inv(V)  # rows: left eigenvectors, W V = 1
    order = np.argsort(np.abs(ev), axis=-1, kind="stable")[:, :2]
    slow = np.take_along_axis(ev, order, axis=-1)
    top = np.take_along_axis(order, np.argmax(slow.real, axis=-1)[:, None], axis=-1)[:, 0]
    b = np.arange(L.shape[0])
    r = V[b, :, top]
    r = r / r[:, :1]
    lam, r = _newton_eigenvector(L, ev[b, top], r, np.zeros(len(b), dtype=int))
    left = W[b, top, :]
    pin = np.argmax(np.abs(left), axis=-1)
    left = left / left[b, pin][:, None]
    _, left = _newton_eigenvector(np.swapaxes(L, 1, 2), lam, left, pin)
    left = left / np.sum(left * r, axis=-1, keepdims=True)
    return lam, r, left, slow


def _solve(A: np.ndarray, b: np.ndarray, steps: int = 2) -> np.ndarray:
    """x with A x = b per batch: equilibrated LU plus iterative refinement (componentwise backward stable)."""
    col = np.max(np.abs(A), axis=1)
    As = A / col[:, None, :]
    row = np.max(np.abs(As), axis=2)
    As = As / row[:, :, None]
    x = np.zeros_like(b)
    for _ in range(steps + 1):
        res = b - np.einsum("bij,bj->bi", A, x)
        x = x + np.linalg.solve(As, (res / row)[:, :, None])[:, :, 0] / col
    return x


def hierarchy(nu0: np.ndarray, theta0: np.ndarray, q: np.ndarray, eps: np.ndarray) -> dict[str, object]:
    """The Stuart-Watson hierarchy to degree 5 per batch column (nu0, theta0, q, eps all of one length).

    Returns lambda, c3, c5 (units of t), phi[(m, n)] (4, batch), r, l and the slaved slow rates
    (units of tau, derive/coefficients._slaved_slow_rates: the largest real part per harmonic h = 0..5).
    """
    base = _Base(nu0, theta0, eps)
    k = base.eps * np.asarray(q, dtype=float)
    nb = k.size
    harmonics = list(range(ORDER + 1))
    Lh = operators(base, k, harmonics)
    lam, r, left, slow1 = _slow_eigenpair(Lh[1])
    eye = np.eye(_N_FIELDS)
    phi: dict[tuple[int, int], np.ndarray] = {(1, 0): r.T.copy(), (0, 1): r.T.conj()}
    c: dict[int, np.ndarray] = {}
    for p in range(2, ORDER + 1):
        F = _evaluate(base, phi, k, order=p)
        index = _index(p)
        new = {}
        for m in range(p, (p - 1) // 2, -1):
            n = p - m
            h = m - n
            s = m * lam + n * lam.conj()
            b = -np.stack([f.c[index[(m, n)]] for f in F], axis=-1)  # (batch, 4)
            for j in range(1, n + 1):
                if j in c:
                    b = b + ((m - j) * c[j] + (n - j) * c[j].conj())[:, None] * phi[(m - j, n - j)].T
            if h == 0:
                # Mean field: only theta is forced. The nu forcing vanishes by mass conservation (Eq. (1) is a
                # divergence), the u, w forcing by the reflection (y, u, w) -> (-y, -u, -w); L(0) is singular on
                # exactly those components, so a full solve would only amplify their round-off by 1/s.
                v = np.zeros((_N_FIELDS, nb), dtype=complex)
                v[3] = b[:, 3] / (Lh[0][:, 3, 3] - s)
                new[(m, n)] = v
                continue
            A = Lh[h] - s[:, None, None] * eye
            if h == 1:  # (m, n) = (j + 1, j): solvability fixes c_j; the bordered matrix imposes l.phi = 0
                c[n] = -np.sum(left * b, axis=-1)
                b = b + c[n][:, None] * r
                mu = np.abs(np.min(slow1.real, axis=-1)) + 2 * np.abs(s - lam)  # on the O(eps^2) scale, never s - lam
                A = A + mu[:, None, None] * r[:, :, None] * left[:, None, :]
            new[(m, n)] = _solve(A, b).T
        for (m, n), v in new.items():
            phi[(m, n)] = v
            if m != n:
                phi[(n, m)] = v.conj()
    ev = np.linalg.eigvals(Lh)  # (harmonic, batch, 4)
    rates = np.empty((len(harmonics), nb))
    for h in harmonics:
        z = ev[h]
        if h == 0:
            sel = np.where(np.abs(z) > base.eps[:, None] ** 3, z.real, -np.inf)  # drop the conserved modes
        elif h == 1:
            sel = np.min(slow1.real, axis=-1, keepdims=True)  # the second slow branch
        else:
            sel = np.take_along_axis(z, np.argsort(np.abs(z), axis=-1, kind="stable")[:, :2], axis=-1).real
        rates[h] = np.max(sel, axis=-1) / base.eps**2
    return {"lam": lam, "c3": c[1], "c5": c[2], "rates": rates, "phi": phi, "r": r, "left": left}


def extrapolate(values: np.ndarray, eps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Limit eps -> 0 of values(eps) = v0 + v1 eps^2 + v2 eps^4 + ... (last axis: the eps points, decreasing).

    Neville's polynomial extrapolation in x = eps^2 over every window of >= 3 consecutive points; per
    entry the window with the smallest error estimate wins, the estimate being the larger change on
    dropping the window's first or last point. Large eps carry truncation error, small eps round-off:
    the choice balances the two. ``eps`` has the shape of ``values`` or of its last axis.
    """
    x = np.broadcast_to(np.asarray(eps, dtype=float) ** 2, values.shape)
    n_pts = values.shape[-1]
    tab = [[np.asarray(values[..., i], dtype=complex) for i in range(n_pts)]]
    for level in range(1, n_pts):
        prev = tab[-1]
        tab.append([(x[..., i] * prev[i + 1] - x[..., i + level] * prev[i]) / (x[..., i] - x[..., i + level])
                    for i in range(n_pts - level)])
    best = np.full(values.shape[:-1], np.inf)
    value = np.zeros(values.shape[:-1], dtype=complex)
    for level in range(2, n_pts):
        for i in range(n_pts - level):
            t = tab[level][i]
            err = np.maximum(np.abs(t - tab[level - 1][i + 1]), np.abs(t - tab[level - 1][i]))
            better = err < best
            best = np.where(better, err, best)
            value = np.where(better, t, value)
    return value, best


def extrapolation_points(nu0: float, theta0: float, q: float) -> np.ndarray:
    """The eps of the extrapolation: eps = s theta0^(1/2) / max(1, q theta0^(1/2)) for s in EPS_SCALE.

    Scaled down where the largest point would make the inelasticity 1 - e^2 exceed DELTA_MAX (dilute
    gases: (1 - e^2) theta0 / eps^2 = sqrt(2 pi) eta / (2 nu0^2 g) is large).
    """
    t = model.table1(nu0, 1.0)
    c = math.sqrt(2 * math.pi) * t["eta"] / (2 * nu0**2 * t["g"])
    s = np.array(EPS_SCALE) / max(1.0, q * math.sqrt(theta0))
    s = s * min(1.0, math.sqrt(DELTA_MAX / c) / s[0])
    return s * math.sqrt(theta0)


def landau_limits(nu0: list[float], theta0: list[float], q: list[float]) -> list[dict[str, object]]:
    """c3, c5 (units of tau, eps -> 0 at fixed theta0 and q) with error estimates, and the slaved rates.

    One batch for all points (lists of equal length): a few milliseconds per point.
    """
    pts = [extrapolation_points(a, b, c) for a, b, c in zip(nu0, theta0, q, strict=True)]
    n_eps = len(EPS_SCALE)
    eps = np.concatenate(pts)
    rep = [np.repeat(np.asarray(v, dtype=float), n_eps) for v in (nu0, theta0, q)]
    res = hierarchy(rep[0], rep[1], rep[2], eps)
    e2 = (eps**2).reshape(-1, n_eps)
    vals = np.stack([res["c3"].reshape(-1, n_eps) / e2, res["c5"].reshape(-1, n_eps) / e2,
                     res["lam"].reshape(-1, n_eps) / e2])
    limit, err = extrapolate(vals, eps.reshape(-1, n_eps))
    rates, rate_err = extrapolate(res["rates"].reshape(ORDER + 1, -1, n_eps), eps.reshape(-1, n_eps))
    out = []
    for i in range(len(pts)):
        out.append({
            "c3": float(limit[0, i].real),
            "c5": float(limit[1, i].real),
            "c3_imag": float(limit[0, i].imag),
            "c5_imag": float(limit[1, i].imag),
            "sigma_expansion": float(limit[2, i].real),
            "c3_extrapolation_error": float(err[0, i]),
            "c5_extrapolation_error": float(err[1, i]),
            "slaved_slow_rates": {f"h={h}": float(rates[h, i].real) for h in range(ORDER + 1)},
            "slaved_rate_error": float(np.max(rate_err[:, i])),
        })
    return out


# --- boxes, modes and the public API ---------------------------------------------------------------


def _finite(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def resolve(nu0: float, theta0: float | None, e: float | None, eps: float) -> tuple[float, float]:
    """Validate (nu0, theta0 or e, eps); returns (theta0, e) with the other one from the energy balance."""
    if not (_finite(nu0) and 0.0 < nu0 < NU_MAX):
        raise ParameterError(f"nu0 = {nu0} is outside the valid range 0 < nu0 < 0.7 (validity of g(nu), Eq. (7))")
    if not (_finite(eps) and eps > 0.0):
        raise ParameterError(f"eps = {eps} is outside the valid range eps > 0")
    if (theta0 is None) == (e is None):
        raise ParameterError("give exactly one of theta0 and e (the other follows from the energy balance)")
    if theta0 is not None:
        if not (_finite(theta0) and theta0 > 0.0):
            raise ParameterError(f"theta0 = {theta0} is outside the valid range theta0 > 0")
        return float(theta0), float(np.sqrt(1.0 - inelasticity(nu0, theta0, eps)))
    if not (_finite(e) and 0.0 < e < 1.0):  # type: ignore[operator]
        raise ParameterError(f"e = {e} is outside the valid range 0 < e < 1 (e = 1 has no steady sheared state)")
    t = model.table1(nu0, e)
    theta = math.sqrt(2 * math.pi) * t["eta"] * eps**2 / (2 * (1 - e**2) * nu0**2 * t["g"])  # type: ignore[operator]
    return float(theta), float(e)  # type: ignore[arg-type]


def sigma(nu0: float, theta0: float, q: float) -> float:
    """sigma(q): O(eps^2) growth rate of the top slow layering branch (units of tau), generated/model.slow_rate."""
    return float(np.real(model.slow_rate(nu0, theta0, q)["sigma"]))


def ordering_ratio(nu0: float, theta0: float, e: float, eps: float, k: np.ndarray) -> np.ndarray:
    """min |sound eigenvalue| / max |slow eigenvalue| of the exact L(k) at eps, per k (units of 1/d).

    From generated/model.operator: a coarse test, for which its 1 - e^2 recomputed from e is exact enough.
    """
    out = []
    for kk in np.atleast_1d(np.asarray(k, dtype=float)):
        L = np.array(model.operator(nu0, e, theta0, eps, 0.0, float(kk)), dtype=complex)
        ev = np.sort(np.abs(np.linalg.eigvals(L)))
        out.append(ev[2] / ev[1] if ev[1] > 0 else math.inf)
    return np.array(out)


def _resolved_limit(nu0: float, theta0: float, e: float, eps: float, L: float, m_cap: int) -> int:
    """Largest m <= m_cap whose harmonic passes the ordering test (0: none); the ratio falls with k."""

    def ok(m: int) -> bool:
        return bool(ordering_ratio(nu0, theta0, e, eps, 2 * math.pi * m / L)[0] >= ORDERING_FACTOR)

    if not ok(1):
        return 0
    if ok(m_cap):
        return m_cap
    lo, hi = 1, m_cap
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def best_harmonic(nu0: float, theta0: float, eps: float, L: float, m_max: int) -> int:
    """The harmonic m in 1 ... m_max with the largest sigma(2 pi m / (eps L)) (the smaller m on a tie).

    Up to 64 harmonics are compared directly; beyond, sigma is sampled on 64 log-spaced harmonics, the
    bracket of the best one narrowed by golden-section search, and the integers left compared.
    """

    def rate(m: int) -> tuple[float, int]:
        return sigma(nu0, theta0, 2 * math.pi * m / (eps * L)), -m

    if m_max <= 64:
        return max(range(1, m_max + 1), key=rate)
    grid = np.unique(np.geomspace(1, m_max, 64).round().astype(int)).tolist()
    i = max(range(len(grid)), key=lambda j: rate(grid[j]))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    g = (math.sqrt(5) - 1) / 2
    while b - a > 4:
        c1, c2 = round(b - g * (b - a)), round(a + g * (b - a))
        a, b = (a, c2) if rate(c1) >= rate(c2) else (c1, b)
    return max(range(a, b + 1), key=rate)


def _gap(sigma_c: float, rates: dict[str, float]) -> tuple[float | None, bool, float]:
    """(gap_ratio, gap_ok, slowest slaved rate) as derive/coefficients.nonlinear defines them, at eps -> 0."""
    slowest = max(rates.values())
    if sigma_c == 0.0:
        return None, bool(slowest < 0), slowest
    ratio = slowest / sigma_c if sigma_c < 0 else -slowest / sigma_c
    return ratio, bool(ratio >= GAP_FACTOR and slowest < 0), slowest


def _row(nu0: float, theta0: float, e: float, eps: float, L: float, m: int, lim: dict[str, object],
         sigma_c: float | None = None, q: float | None = None) -> dict[str, object]:
    q = 2 * math.pi * m / (eps * L) if q is None else q
    s = model.slow_rate(nu0, theta0, q)
    sig = float(np.real(s["sigma"])) if sigma_c is None else sigma_c
    ratio, ok, slowest = _gap(sig, lim["slaved_slow_rates"])  # type: ignore[arg-type]
    return {
        "nu0": float(nu0), "theta0": float(theta0), "e": float(e), "eps": float(eps), "L": float(L),
        "mode": int(m),
        "q_c": float(q),
        "sigma_c": sig,
        "dsigma_dq": float(np.real(s["dsigma"])),
        "D": float(-np.real(s["d2sigma"]) / 2),
        "c3": lim["c3"],
        "c5": lim["c5"],
        "beta_bar": eps * lim["c3"],  # type: ignore[operator]
        "gamma_bar": eps * lim["c5"],  # type: ignore[operator]
        "gap_ok": ok,
        "gap_ratio": ratio,
        "slowest_slaved_rate": slowest,
        "slaved_slow_rates": lim["slaved_slow_rates"],
        "c3_extrapolation_error": lim["c3_extrapolation_error"],
        "c5_extrapolation_error": lim["c5_extrapolation_error"],
        "ordering_ratio": float(ordering_ratio(nu0, theta0, e, eps, eps * q)[0]),
    }


def critical_mode(nu0: float, theta0: float, e: float, eps: float, L: float) -> int:
    """The resolved box harmonic with the largest sigma; ParameterError if the box resolves none.

    Resolved: m <= L K_MAX / (2 pi) and the ordering test (:data:`ORDERING_FACTOR`) holds at m, hence at
    every m' <= m. The best harmonic over the K_MAX range is taken if it is resolved; otherwise the
    resolved range is found by bisection and the best harmonic within it taken.
    """
    m_cap = int(math.floor(L * K_MAX / (2 * math.pi)))
    short = (f"L = {L:g} is too short: its longest harmonic k = 2 pi/L = {2 * math.pi / L:.3g}/d is not slow "
             f"against sound (ordering ratio >= {ORDERING_FACTOR:g} at k <= {K_MAX:g}/d needed); take a taller box")
    if m_cap < 1:
        raise ParameterError(short)
    m = best_harmonic(nu0, theta0, eps, L, m_cap)
    if ordering_ratio(nu0, theta0, e, eps, 2 * math.pi * m / L)[0] >= ORDERING_FACTOR:
        return m
    m_max = _resolved_limit(nu0, theta0, e, eps, L, m)
    if m_max == 0:
        raise ParameterError(short)
    return best_harmonic(nu0, theta0, eps, L, m_max)


def coefficients(nu0: float, theta0: float | None = None, e: float | None = None, eps: float = 0.01,
                 L: float | None = None) -> dict[str, object]:
    """TDGL coefficients of the critical layering mode of a box of height L (particle diameters).

    L defaults to the paper's box 2/eps (zeta in [-1, 1), q = n pi); in general q_m = 2 pi m / (eps L), and
    the critical mode is :func:`critical_mode`. sigma_c, dsigma_dq = sigma'(q_c), D = -sigma''(q_c)/2 in
    units of tau at O(eps^2); c3, c5 the amplitude coefficients (units of tau, eps -> 0 at fixed theta0);
    beta_bar = eps c3, gamma_bar = eps c5; gap_ratio = slowest slaved slow rate / sigma_c (sign as in
    derive/coefficients), gap_ok = (gap_ratio >= GAP_FACTOR and every slaved mode decays).
    """
    if L is not None and not (_finite(L) and L > 0.0):
        raise ParameterError(f"L = {L} is outside the valid range L > 0 (box height in particle diameters)")
    theta0, e = resolve(nu0, theta0, e, eps)
    L = 2.0 / eps if L is None else float(L)
    m = critical_mode(nu0, theta0, e, eps, L)
    q = 2 * math.pi * m / (eps * L)
    (lim,) = landau_limits([nu0], [theta0], [q])
    return _row(nu0, theta0, e, eps, L, m, lim)


def _root(f: Callable[[float], float], a: float, b: float, rtol: float) -> float:
    """Root of f in [a, b] (f(a) f(b) < 0) by the Illinois false-position method, to relative tolerance rtol."""
    fa, fb = f(a), f(b)
    side = 0
    c = a
    for _ in range(300):
        c = (a * fb - b * fa) / (fb - fa)
        fc = f(c)
        if fc == 0.0 or abs(b - a) <= rtol * abs(c):
            return c
        if (fc > 0) == (fb > 0):
            b, fb = c, fc
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb /= 2
            side = 1
    return c


def q_max(nu0: float, theta0: float) -> float:
    """The q > 0 where sigma(q) falls through zero (long waves q < q_max grow); ParameterError if none."""
    if not sigma(nu0, theta0, 1e-4 / math.sqrt(theta0)) > 0:
        raise ParameterError(
            f"nu0 = {nu0} is at or below the long-wave onset (sigma''(0) <= 0, nu0 ~ 0.335): "
            "no box height is linearly unstable, so there is no critical box L_c"
        )
    lo = 1e-4 / math.sqrt(theta0)
    hi = 2 * lo
    while sigma(nu0, theta0, hi) > 0:
        lo, hi = hi, 2 * hi
        if hi > 1e6:
            raise ParameterError(f"sigma(q) stays positive up to q = 1e6 at nu0 = {nu0}: no critical box")
    return _root(lambda x: sigma(nu0, theta0, x), lo, hi, L_C_RTOL)


def critical_box(nu0: float, theta0: float | None = None, e: float | None = None, eps: float = 0.01
                 ) -> dict[str, object]:
    """The critical box height L_c (particle diameters), sigma(2 pi / (eps L_c)) = 0, and the coefficients there.

    Shorter boxes decay; at L_c the longest harmonic (m = 1, q_c = q_max) is marginal: sigma_c = 0
    exactly, gap_ratio is infinite (reported None) and gap_ok says whether every slaved slow mode decays.
    L_c carries the relative tolerance L_C_RTOL of the root q_max.
    """
    theta0, e = resolve(nu0, theta0, e, eps)
    qm = q_max(nu0, theta0)
    L_c = 2 * math.pi / (eps * qm)
    if not ordering_ratio(nu0, theta0, e, eps, eps * qm)[0] >= ORDERING_FACTOR:
        raise ParameterError(f"the critical box L_c = {L_c:g} at eps = {eps} is not resolved by the long-wave ordering")
    (lim,) = landau_limits([nu0], [theta0], [qm])
    return {**_row(nu0, theta0, e, eps, L_c, 1, lim, sigma_c=0.0, q=qm), "L_c": L_c}


def coefficients_batch(nu0: list[float], theta0: list[float], eps: float = 0.01, box: str = "paper"
                       ) -> list[dict[str, object] | ParameterError]:
    """:func:`coefficients` (box "paper": L = 2/eps) or :func:`critical_box` (box "critical") at many points.

    The amplitude expansions of all accepted points share one batch; a refused point gets its
    ParameterError in its place. Same values as the one-point functions, faster per point.
    """
    if box not in ("paper", "critical"):
        raise ParameterError(f"box = {box!r} is not one of 'paper', 'critical'")
    todo, out = [], []
    for nu, th in zip(nu0, theta0, strict=True):
        try:
            th, e = resolve(nu, th, None, eps)
            if box == "paper":
                L = 2.0 / eps
                m = critical_mode(nu, th, e, eps, L)
                q, sig = 2 * math.pi * m / (eps * L), None
            else:
                q = q_max(nu, th)
                L, m, sig = 2 * math.pi / (eps * q), 1, 0.0
                if not ordering_ratio(nu, th, e, eps, eps * q)[0] >= ORDERING_FACTOR:
                    raise ParameterError(f"the critical box L_c = {L:g} at eps = {eps} is not resolved by the "
                                         "long-wave ordering")
            todo.append((len(out), nu, th, e, L, m, q, sig))
            out.append(None)
        except ParameterError as exc:
            out.append(exc)
    for start in range(0, len(todo), BATCH):
        chunk = todo[start:start + BATCH]
        lims = landau_limits([t[1] for t in chunk], [t[2] for t in chunk], [t[6] for t in chunk])
        for (i, nu, th, e, L, m, q, sig), lim in zip(chunk, lims, strict=True):
            row = _row(nu, th, e, eps, L, m, lim, sigma_c=sig, q=q)
            out[i] = {**row, "L_c": L} if box == "critical" else row
    return out  # type: ignore[return-value]
