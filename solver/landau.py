"""Landau coefficients of the critical layering mode for any box and temperature, at run time (no SymPy).

The amplitude A of the critical mode (density component of the slow eigenvector r, r[0] = 1) obeys

    dA/dtau = sigma_c A + D d_zeta^2 A + c3 |A|^2 A + c5 |A|^4 A,

the TDGL of Eqs. (10)/(12) in the unscaled amplitude; the paper's A-bar = A / eps^(1/2) of Eqs. (11),
(12), (16), (17) carries beta_bar = eps c3 and gamma_bar = eps c5. c3 and c5 are the eps -> 0 limits
(at fixed theta0 and q) of c3(eps)/eps^2 and c5(eps)/eps^2, the coefficients of dA/dt of the
Stuart-Watson hierarchy at finite eps, exactly as derive/multiscale.amplitude_expansion builds it:
same normalisation (r[0] = 1, l.r = 1), amplitude condition l.phi_mn = 0 on the first harmonic for
m + n > 1, and slaved terms that keep their growth rate m lambda + n conj(lambda).

How: generated/layering.py is the right-hand side of Eqs. (1)-(3) for y-dependent fields, printed
type-generically; evaluating it on :class:`Series` (truncated power series in A, conj A to total
degree 5) Taylor-expands every product, power and Table 1 function automatically. The hierarchy is
solved in double precision at a few eps, all in one batch, and the limits are Richardson-extrapolated
in eps^2 (the expansion is even in eps: x -> -x, u -> -u maps eps to -eps).

The assumption that matters: Eqs. (1)-(6) are invariant under theta -> s^2 theta, v -> s v, t -> t/s,
eps -> s eps, so the expansion parameters are eps / theta0^(1/2) and the wavenumber k = eps q in units
of d; the extrapolation points are chosen on those scales (:data:`EPS_SCALE`), which keeps the
truncation error below the double-precision round-off (which grows like 1/eps) everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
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
the slowest sound mode is at least ORDERING_FACTOR times faster (in modulus) than both slow modes."""
EPS_SCALE = (4e-3, 2e-3, 1e-3)
"""Extrapolation points s: eps = s theta0^(1/2) / max(1, q theta0^(1/2)), i.e. eps / theta0^(1/2) <= s and k <= s."""
NU_MAX = 0.7
L_C_RTOL = 1e-12
"""critical_box: relative tolerance of the root q_max of sigma(q) = 0 (so of L_c)."""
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
    """(I, J, S): the pairs of monomials whose product survives truncation, and the scatter matrix onto it."""
    mono, index = _monomials(order), _index(order)
    pairs = [(i, j, index[(a + c, b + d)]) for i, (a, b) in enumerate(mono) for j, (c, d) in enumerate(mono)
             if a + b + c + d <= order]
    idx_i, idx_j, idx_k = (np.array(x) for x in zip(*pairs, strict=True))
    scatter = np.zeros((len(mono), len(pairs)))
    scatter[idx_k, np.arange(len(pairs))] = 1.0
    return idx_i, idx_j, scatter


class Series:
    """Truncated power series sum_{m+n <= order} c_mn A^m conj(A)^n with complex coefficients.

    ``c`` has shape (n_monomials, batch): one independent series per batch column (eps points,
    Jacobian columns). Products are truncated 2D convolutions; ``x ** a`` for non-integer or negative
    a is the binomial series about the constant term, which must not vanish.
    """

    __slots__ = ("c", "order")
    __array_ufunc__ = None  # numpy scalars and arrays defer to the reflected operators below

    def __init__(self, c: np.ndarray, order: int) -> None:
        self.c = c
        self.order = order

    def _coerce(self, other: object) -> np.ndarray | None:
        return other.c if isinstance(other, Series) else None

    def __add__(self, other: object) -> Series:
        oc = self._coerce(other)
        if oc is not None:
            return Series(self.c + oc, self.order)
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
        oc = self._coerce(other)
        if oc is None:
            return Series(self.c * other, self.order)
        idx_i, idx_j, scatter = _product_tables(self.order)
        return Series(scatter @ (self.c[idx_i] * oc[idx_j]), self.order)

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
        for j in range(1, self.order + 1):  # binomial coefficients binom(a, j)
            coef *= (a - j + 1) / j
            terms.append(coef)
        out = Series(np.zeros_like(self.c), self.order) + terms[-1]
        for t in reversed(terms[:-1]):  # Horner in y
            out = out * y + t
        return out * x0**a


# --- the layering equations on the amplitude ansatz ------------------------------------------------


class _Base:
    """phi_0 at a batch of eps points: jets nu0, theta0, u_y = eps, restitution e and Delta = 1 - e^2."""

    def __init__(self, nu0: float, theta0: float, eps: np.ndarray) -> None:
        self.nu0, self.theta0 = nu0, theta0
        self.eps = np.asarray(eps, dtype=float)
        self.delta = np.array([_inelasticity(nu0, theta0, x) for x in self.eps])
        self.e = np.sqrt(1.0 - self.delta)

    def value(self, field: str, ny: int) -> np.ndarray:
        if ny:
            return self.eps * (field == "u" and ny == 1)
        return np.full_like(self.eps, {"nu": self.nu0, "theta": self.theta0}.get(field, 0.0))

    def repeat(self, times: int) -> _Base:
        out = object.__new__(_Base)
        out.nu0, out.theta0 = self.nu0, self.theta0
        out.eps, out.delta, out.e = (np.repeat(a, times) for a in (self.eps, self.delta, self.e))
        return out


def _inelasticity(nu0: float, theta0: float, eps: float) -> float:
    """Delta = 1 - e^2 from the energy balance 1 - e^2 = sqrt(2 pi) eta(nu0; e) eps^2 / (2 nu0^2 g theta0).

    Iterated on Delta itself (a contraction: eta depends weakly on e), so Delta keeps full relative
    precision however small eps is.
    """
    g = model.table1(nu0, 1.0)["g"]
    c = math.sqrt(2 * math.pi) * eps**2 / (2 * nu0**2 * g * theta0)
    delta = c * model.table1(nu0, 1.0)["eta"]
    for _ in range(200):
        if not delta < 1.0:
            raise ParameterError(
                f"theta0 = {theta0} is too small for eps = {eps} at nu0 = {nu0}: no e in (0, 1) balances the heating"
            )
        new = c * model.table1(nu0, math.sqrt(1.0 - delta))["eta"]
        if abs(new - delta) <= 4e-16 * new:
            return new
        delta = new
    return delta


def _evaluate(base: _Base, phi: dict[tuple[int, int], np.ndarray], k: np.ndarray, order: int) -> list[Series]:
    """The layering right-hand side on phi_0 + sum A^m conj(A)^n phi_mn e^{i(m-n)ky}, to total degree ``order``.

    ``phi[(m, n)]`` has shape (4, batch); ``k`` (batch,) is the wavenumber in units of 1/d.
    """
    index = _index(order)
    n_mono = len(index)
    args = []
    for field, ny in layering.JETS:
        c = np.zeros((n_mono, k.size), dtype=complex)
        c[0] = base.value(field, ny)
        i = _FIELD[field]
        for (m, n), vec in phi.items():
            if m + n <= order:
                c[index[(m, n)]] += (1j * (m - n) * k) ** ny * vec[i]
        args.append(Series(c, order))
    return list(layering.rhs(*args, base.e, base.delta))


def _operators(base: _Base, k: np.ndarray, harmonics: Sequence[int]) -> np.ndarray:
    """L(h k) for every harmonic h and batch column: shape (len(harmonics), batch, 4, 4), units of t.

    The Jacobian of the same generated right-hand side, by one first-order evaluation per column
    (Delta kept exact, see :func:`_inelasticity`).
    """
    nh, nb = len(harmonics), k.size
    cols = _N_FIELDS * nh
    big = base.repeat(cols)  # column order: (batch, harmonic, field j)
    kk = np.repeat(k, cols) * np.tile(np.repeat(np.asarray(harmonics, dtype=float), _N_FIELDS), nb)
    unit = np.tile(np.eye(_N_FIELDS), (1, nh * nb))
    F = _evaluate(big, {(1, 0): unit}, kk, order=1)
    idx = _index(1)[(1, 0)]
    L = np.stack([f.c[idx] for f in F])  # (4 rows, batch * harmonics * 4 columns)
    return L.reshape(_N_FIELDS, nb, nh, _N_FIELDS).transpose(2, 1, 0, 3)


def _slow_eigenpair(L: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per batch: (lambda, r, l, both slow eigenvalues) of the top slow mode; r[0] = 1, l.r = 1.

    Slow = the two eigenvalues of smallest modulus; top = the larger real part (derive's slow_eigenpair).
    """
    ev, V = np.linalg.eig(L)
    W = np.linalg.inv(V)  # rows: left eigenvectors, W V = 1
    order = np.argsort(np.abs(ev), axis=-1, kind="stable")[:, :2]
    slow = np.take_along_axis(ev, order, axis=-1)
    top = np.take_along_axis(order, np.argmax(slow.real, axis=-1)[:, None], axis=-1)[:, 0]
    b = np.arange(L.shape[0])
    lam = ev[b, top]
    r = V[b, :, top]
    r = r / r[:, :1]
    left = W[b, top, :]
    left = left / np.sum(left * r, axis=-1, keepdims=True)
    return lam, r, left, slow


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with A x = b per batch, after diagonal balancing of A (the slow/fast scales differ by 1/eps)."""
    from scipy.linalg import matrix_balance
    out = np.empty_like(b)
    for i in range(A.shape[0]):
        Ab, (sc, perm) = matrix_balance(A[i], permute=False, separate=True)
        out[i] = sc * np.linalg.solve(Ab, b[i] / sc)
    return out


def _hierarchy(nu0: float, theta0: float, q: float, eps: np.ndarray) -> dict[str, np.ndarray]:
    """The Stuart-Watson hierarchy to degree 5 at each eps (a batch): lambda, c3, c5 (units of t), slaved rates."""
    base = _Base(nu0, theta0, eps)
    k = base.eps * q
    harmonics = list(range(ORDER + 1))
    Lh = _operators(base, k, harmonics)
    lam, r, left, slow1 = _slow_eigenpair(Lh[1])
    nb = k.size
    eye = np.eye(_N_FIELDS)
    phi: dict[tuple[int, int], np.ndarray] = {(1, 0): r.T.copy(), (0, 1): r.T.conj()}
    c: dict[int, np.ndarray] = {}
    for p in range(2, ORDER + 1):
        F = _evaluate(base, phi, k, order=p)
        index = _index(p)
        new = {}
        for m in range(p, (p + 1) // 2 - 1, -1):
            n = p - m
            h = m - n
            s = m * lam + n * lam.conj()
            b = -np.stack([f.c[index[(m, n)]] for f in F], axis=-1)  # (batch, 4)
            for j in range(1, n + 1):
                if j in c and (m - j, n - j) in phi:
                    coef = (m - j) * c[j] + (n - j) * c[j].conj()
                    b = b + coef[:, None] * phi[(m - j, n - j)].T
            if h == 0:
                # Mean field: only theta is forced. The nu forcing vanishes by mass conservation (Eq. (1) is a
                # divergence) and the u, w forcing by the reflection (y, u, w) -> (-y, -u, -w); L(0) is singular on
                # exactly those components, so solving the full system would amplify their round-off by 1/s.
                new[(m, n)] = np.zeros((_N_FIELDS, nb), dtype=complex)
                new[(m, n)][3] = b[:, 3] / (Lh[0][:, 3, 3] - s)
                continue
            A = Lh[h] - s[:, None, None] * eye
            if h == 1:
                c[n] = -np.sum(left * b, axis=-1)
                b = b + c[n][:, None] * r
                A = A + r[:, :, None] * left[:, None, :]
            new[(m, n)] = _solve(A, b).T
        for (m, n), v in new.items():
            phi[(m, n)] = v
            if m != n:
                phi[(n, m)] = v.conj()
    # slaved slow rates (derive/coefficients._slaved_slow_rates): largest real part per harmonic
    ev = np.linalg.eigvals(Lh)  # (harmonic, batch, 4)
    rates = np.empty((len(harmonics), nb))
    for h in harmonics:
        for i in range(nb):
            z = ev[h, i]
            if h == 0:
                sel = z[np.abs(z) > base.eps[i] ** 3]
            elif h == 1:
                sel = slow1[i][np.argmin(slow1[i].real)][None]
            else:
                sel = z[np.argsort(np.abs(z), kind="stable")[:2]]
            rates[h, i] = np.max(sel.real) / base.eps[i] ** 2
    return {"lam": lam, "c3": c[1], "c5": c[2], "rates": rates, "k": k, "phi": phi, "r": r, "left": left}


def _richardson(values: np.ndarray, eps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Limit eps -> 0 of values(eps) = v0 + v1 eps^2 + v2 eps^4 + ... (last axis: the eps points).

    Neville's polynomial extrapolation in x = eps^2 to x = 0; the error estimate is the change made by
    the last point (the difference of the two highest-order estimates).
    """
    x = np.asarray(eps, dtype=float) ** 2
    T = [np.asarray(values[..., i], dtype=complex) for i in range(len(x))]
    prev_best = T[-1]
    for level in range(1, len(x)):
        T = [(x[i] * T[i + 1] - x[i + level] * T[i]) / (x[i] - x[i + level]) for i in range(len(T) - 1)]
        if len(T) == 2:
            prev_best = T[-1]
    return T[0], np.abs(T[0] - prev_best)


def extrapolation_points(theta0: float, q: float) -> np.ndarray:
    """The eps values of the extrapolation: EPS_SCALE on the scales eps / theta0^(1/2) and k = eps q."""
    s = math.sqrt(theta0)
    return np.array(EPS_SCALE) * s / max(1.0, q * s)


def landau_limits(nu0: float, theta0: float, q: float) -> dict[str, object]:
    """c3, c5 (units of tau, eps -> 0 at fixed theta0 and q), their extrapolation errors, and the slaved rates."""
    eps = extrapolation_points(theta0, q)
    res = _hierarchy(nu0, theta0, q, eps)
    scale = eps**2
    vals = np.stack([res["c3"] / scale, res["c5"] / scale, res["lam"] / scale])
    limit, err = _richardson(vals, eps)
    rates, rate_err = _richardson(res["rates"], eps)
    return {
        "c3": float(limit[0].real),
        "c5": float(limit[1].real),
        "c3_imag": float(limit[0].imag),
        "c5_imag": float(limit[1].imag),
        "sigma_expansion": float(limit[2].real),
        "c3_extrapolation_error": float(err[0]),
        "c5_extrapolation_error": float(err[1]),
        "slaved_slow_rates": {f"h={h}": float(v.real) for h, v in enumerate(rates)},
        "slaved_rate_error": float(np.max(rate_err)),
    }


# --- boxes, modes and the public API ---------------------------------------------------------------


def _check(nu0: float, theta0: float | None, e: float | None, eps: float, L: float | None) -> tuple[float, float]:
    """Validate the input; returns (theta0, e)."""
    if not (isinstance(nu0, (int, float)) and math.isfinite(nu0) and 0.0 < nu0 < NU_MAX):
        raise ParameterError(f"nu0 = {nu0} is outside the valid range 0 < nu0 < 0.7 (validity of g(nu), Eq. (7))")
    if not (math.isfinite(eps) and eps > 0.0):
        raise ParameterError(f"eps = {eps} is outside the valid range eps > 0")
    if L is not None and not (math.isfinite(L) and L > 0.0):
        raise ParameterError(f"L = {L} is outside the valid range L > 0 (box height in particle diameters)")
    if (theta0 is None) == (e is None):
        raise ParameterError("give exactly one of theta0 and e (the other follows from the energy balance)")
    if theta0 is not None:
        if not (math.isfinite(theta0) and theta0 > 0.0):
            raise ParameterError(f"theta0 = {theta0} is outside the valid range theta0 > 0")
        return float(theta0), math.sqrt(1.0 - _inelasticity(nu0, theta0, eps))
    if not (math.isfinite(e) and 0.0 < e < 1.0):  # type: ignore[arg-type]
        raise ParameterError(f"e = {e} is outside the valid range 0 < e < 1 (e = 1 has no steady sheared state)")
    t = model.table1(nu0, e)
    theta = math.sqrt(2 * math.pi) * t["eta"] * eps**2 / (2 * (1 - e**2) * nu0**2 * t["g"])  # type: ignore[operator]
    return theta, float(e)  # type: ignore[arg-type]


def sigma(nu0: float, theta0: float, q: float) -> float:
    """sigma(q): O(eps^2) growth rate of the top slow layering branch (units of tau), generated/model.slow_rate."""
    return float(np.real(model.slow_rate(nu0, theta0, q)["sigma"]))


def ordering_ratio(nu0: float, theta0: float, e: float, eps: float, k: float) -> float:
    """min |sound eigenvalue| / max |slow eigenvalue| of the exact L(k) at eps (k in units of 1/d)."""
    base = _Base(nu0, theta0, np.array([eps]))
    ev = np.sort(np.abs(np.linalg.eigvals(_operators(base, np.array([k]), [1])[0, 0])))
    return float(ev[2] / ev[1]) if ev[1] > 0 else math.inf


def resolved_modes(nu0: float, theta0: float, e: float, eps: float, L: float, limit: int = 1 << 40) -> int:
    """Largest m such that every box harmonic k = 2 pi m' / L, m' <= m, passes the ordering test (0: none).

    The ratio of :func:`ordering_ratio` falls with k (slow rates ~ k^2, sound ~ k), so the resolved
    harmonics are m = 1 ... m_max, found by doubling and bisection.
    """

    def ok(m: int) -> bool:
        return ordering_ratio(nu0, theta0, e, eps, 2 * math.pi * m / L) >= ORDERING_FACTOR

    if not ok(1):
        return 0
    lo, hi = 1, 2
    while hi < limit and ok(hi):
        lo, hi = hi, 2 * hi
    if hi >= limit:
        return limit
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def critical_mode(nu0: float, theta0: float, eps: float, L: float, m_max: int) -> int:
    """The harmonic m in 1 ... m_max with the largest sigma(2 pi m / (eps L)).

    Up to 64 harmonics are compared directly; beyond, sigma is sampled on 64 log-spaced harmonics, the
    best bracket refined by golden-section search, and the integers next to the maximiser compared.
    """

    def rate(m: int) -> float:
        return sigma(nu0, theta0, 2 * math.pi * m / (eps * L))

    if m_max <= 64:
        return max(range(1, m_max + 1), key=lambda m: (rate(m), -m))
    grid = sorted(set(np.unique(np.geomspace(1, m_max, 64).round().astype(int)).tolist()))
    vals = [rate(m) for m in grid]
    i = int(np.argmax(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    gr = (math.sqrt(5) - 1) / 2
    while b - a > 3:
        c1, c2 = round(b - gr * (b - a)), round(a + gr * (b - a))
        if c1 == c2:
            break
        a, b = (a, c2) if rate(c1) >= rate(c2) else (c1, b)
    return max(range(a, b + 1), key=lambda m: (rate(m), -m))


def _gap(sigma_c: float, rates: dict[str, float]) -> tuple[float | None, bool, float]:
    """(gap_ratio, gap_ok, slowest slaved rate): derive/coefficients.nonlinear's definition at eps -> 0."""
    slowest = max(rates.values())
    if sigma_c == 0.0:
        return None, slowest < 0, slowest
    ratio = slowest / sigma_c if sigma_c < 0 else -slowest / sigma_c
    return ratio, bool(ratio >= GAP_FACTOR and slowest < 0), slowest


def _at_mode(nu0: float, theta0: float, e: float, eps: float, L: float, m: int, sigma_c: float | None = None
             ) -> dict[str, object]:
    q = 2 * math.pi * m / (eps * L)
    s = model.slow_rate(nu0, theta0, q)
    sig = float(np.real(s["sigma"])) if sigma_c is None else sigma_c
    lim = landau_limits(nu0, theta0, q)
    ratio, ok, slowest = _gap(sig, lim["slaved_slow_rates"])  # type: ignore[arg-type]
    return {
        "nu0": float(nu0),
        "theta0": float(theta0),
        "e": float(e),
        "eps": float(eps),
        "L": float(L),
        "mode": int(m),
        "q_c": q,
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
    }


def coefficients(nu0: float, theta0: float | None = None, e: float | None = None, eps: float = 0.01,
                 L: float | None = None) -> dict[str, object]:
    """TDGL coefficients of the critical layering mode of a box of height L (particle diameters).

    L defaults to the paper's box 2/eps (zeta in [-1, 1), q = n pi); in general q_m = 2 pi m / (eps L).
    The critical mode is the resolved harmonic (:func:`resolved_modes`) with the largest sigma(q).
    sigma_c, dsigma_dq = sigma'(q_c), D = -sigma''(q_c)/2 in units of tau; c3, c5 the amplitude
    coefficients (units of tau, eps -> 0); beta_bar = eps c3, gamma_bar = eps c5; gap_ratio = slowest
    slaved slow rate / sigma_c (sign as derive/coefficients), gap_ok = ratio >= GAP_FACTOR and decaying.
    """
    theta0, e = _check(nu0, theta0, e, eps, L)
    L = 2.0 / eps if L is None else float(L)
    m_max = resolved_modes(nu0, theta0, e, eps, L)
    if m_max == 0:
        raise ParameterError(
            f"L = {L:g} is too short: even the longest harmonic k = 2 pi/L is not slow against sound "
            f"(ordering ratio < {ORDERING_FACTOR:g}); the long-wave theory needs a taller box"
        )
    m = critical_mode(nu0, theta0, eps, L, m_max)
    return _at_mode(nu0, theta0, e, eps, L, m)


def _brent(f: Callable[[float], float], a: float, b: float, rtol: float) -> float:
    """Root of f in [a, b] (f(a) f(b) < 0) by bisection-secant (Illinois) to relative tolerance rtol."""
    fa, fb = f(a), f(b)
    side = 0
    for _ in range(200):
        c = (a * fb - b * fa) / (fb - fa)
        fc = f(c)
        if fc == 0.0 or abs(b - a) <= rtol * abs(c):
            return c
        if fc * fb > 0:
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
    """The wavenumber where sigma(q) falls through zero (long waves q < q_max grow); ParameterError if none."""
    s2 = sigma(nu0, theta0, 1e-6) / 1e-12
    if not s2 > 0:
        raise ParameterError(
            f"nu0 = {nu0} is below the long-wave onset (sigma''(0) <= 0 at theta0 = {theta0:g}): "
            "no box is linearly unstable, so there is no critical box height L_c"
        )
    hi = 1e-6
    while sigma(nu0, theta0, hi) > 0:
        hi *= 2
        if hi > 1e6:
            raise ParameterError(f"sigma(q) stays positive for all q at nu0 = {nu0}: no critical box")
    return _brent(lambda x: sigma(nu0, theta0, x), hi / 2, hi, L_C_RTOL)


def critical_box(nu0: float, theta0: float | None = None, e: float | None = None, eps: float = 0.01
                 ) -> dict[str, object]:
    """The critical box height L_c (particle diameters): sigma(2 pi / (eps L_c)) = 0, and the coefficients there.

    Below L_c every harmonic decays; at L_c the longest one (m = 1, q_c = q_max) is marginal, so
    sigma_c = 0 exactly, gap_ratio is infinite (reported None) and gap_ok says whether every slaved
    slow mode decays. L_c is found to relative tolerance L_C_RTOL.
    """
    theta0, e = _check(nu0, theta0, e, eps, None)
    qm = q_max(nu0, theta0)
    L_c = 2 * math.pi / (eps * qm)
    if resolved_modes(nu0, theta0, e, eps, L_c, limit=2) == 0:
        raise ParameterError(f"the critical box L_c = {L_c:g} at eps = {eps} is not resolved by the long-wave ordering")
    out = _at_mode(nu0, theta0, e, eps, L_c, 1, sigma_c=0.0)
    out["L_c"] = L_c
    out["q_c"] = qm
    return out
