"""TDGL coefficients over nu_0 in the paper's box: q_c, sigma_c, D-bar, c3, c5, evaluated to 30 digits.

Box and mode rule: zeta = eps y in [-1, 1) (the Lees-Edwards cell of height L = 2d/eps), so
admissible layering modes are q = n pi, n >= 1; q_c is the one with the largest sigma(q).
sigma_c = sigma(q_c); D-bar = -sigma''(q_c)/2, the O(q^2) coefficient about q_c. The paper's
Eq. (10) has no first-derivative term, which is exact only where sigma'(q_c) = 0; we report
sigma'(q_c) as `dsigma_dq` so the size of the dropped term is visible.

c3, c5 are the coefficients of the density amplitude A of the critical mode in units of tau,
dA/dtau = sigma_c A + D d_zeta^2 A + c3 |A|^2 A + c5 |A|^4 A; beta_bar = eps c3 and gamma_bar = eps c5
are the paper's rescaled ones (amplitude A / eps^(1/2)), tabulated at the paper's eps = EPS_PAPER.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import mpmath
import sympy as sp

from . import linear, multiscale
from .hydrodynamics import theta0

DPS = 30
EPS_POINTS = (mpmath.mpf("2e-3"), mpmath.mpf("1e-3"), mpmath.mpf("5e-4"))
"""c3, c5 are c3(eps)/eps^2, c5(eps)/eps^2 (units-of-t coefficients) at eps = these times sqrt(theta0) /
max(1, q_c sqrt(theta0)) (the scaling theta -> s^2 theta, v -> s v, t -> t/s, eps -> s eps of Eqs. (1)-(6)
keeps the expansion's conditioning), extrapolated to eps -> 0 by the quadratic in eps^2 through the three."""
EPS_PAPER = 0.01
"""The paper's eps, at which the table's beta_bar = eps c3 and gamma_bar = eps c5 are given."""
GAP_FACTOR = 3
"""gap_ok: every slaved slow mode decays at least GAP_FACTOR times faster than |sigma_c|."""
N_MODES = 8
NU_TABLE = [sp.Rational(50 + 5 * i, 1000) for i in range(81)]  # 0.050 ... 0.450
CROSSING_RANGE = (0.05, 0.6)
SIGN_SURVEY = tuple(sp.Rational(n, 100) for n in (10, 20, 26, 30, 40, 50))
THETA_SURVEY = (sp.Rational(1, 10), sp.Rational(1, 2), sp.Integer(1), sp.Integer(2), sp.Integer(10))


def _f(x: mpmath.mpf) -> float:
    """A 30-digit value as a float rounded to 15 significant digits (reproducible text)."""
    return float(mpmath.nstr(x, 15))


@cache
def _slow_rate_functions() -> tuple[Callable, Callable, Callable]:
    x, q = sp.Symbol("x", positive=True), linear.q_zeta
    sig = linear.slow_growth_rate().subs(linear.leading_order_values(x, theta0))
    args = (x, theta0, q)
    return tuple(sp.lambdify(args, f, "mpmath") for f in (sig, sp.diff(sig, q), sp.diff(sig, q, 2)))  # type: ignore[return-value]


def sigma(nu_value: object, theta_value: object, q: object) -> mpmath.mpf:
    """sigma(q) of the top slow layering branch at O(eps^2), units of tau."""
    with mpmath.workdps(DPS):
        return mpmath.re(_slow_rate_functions()[0](mpmath.mpf(nu_value), mpmath.mpf(theta_value), mpmath.mpf(q)))


def most_unstable_mode(nu_value: object, theta_value: object) -> int:
    """n of the admissible mode q = n pi with the largest sigma (n = 1 ... N_MODES)."""
    rates = [sigma(nu_value, theta_value, n * mpmath.pi) for n in range(1, N_MODES + 1)]
    return 1 + max(range(N_MODES), key=lambda i: rates[i])


def row(nu_value: sp.Rational, theta_value: sp.Expr = sp.S.One) -> dict[str, object]:
    """One table row: nu0, theta0, q_c, sigma_c, dsigma_dq, D."""
    s, ds, d2s = _slow_rate_functions()
    with mpmath.workdps(DPS):
        x, th = mpmath.mpf(sp.N(nu_value, DPS)), mpmath.mpf(sp.N(theta_value, DPS))
        n = most_unstable_mode(x, th)
        qc = n * mpmath.pi
        return {
            "nu0": float(nu_value),
            "theta0": float(theta_value),
            "q_c": _f(qc),
            "sigma_c": _f(mpmath.re(s(x, th, qc))),
            "dsigma_dq": _f(mpmath.re(ds(x, th, qc))),
            "D": _f(-mpmath.re(d2s(x, th, qc)) / 2),
            **nonlinear(nu_value, theta_value),
        }


def landau(nu_value: object, theta_value: object, eps_value: mpmath.mpf) -> multiscale.Expansion:
    """The amplitude expansion of the q = pi layering mode at finite eps (30 digits)."""
    system = multiscale.granular_system(sp.nsimplify(nu_value), theta_value, eps_value)
    return multiscale.amplitude_expansion(system, eps_value * mpmath.pi * _mode(nu_value, theta_value))


def _mode(nu_value: object, theta_value: object) -> int:
    with mpmath.workdps(DPS):
        return most_unstable_mode(mpmath.mpf(sp.N(nu_value, DPS)), mpmath.mpf(sp.N(theta_value, DPS)))


def _slaved_slow_rates(ex: multiscale.Expansion, eps_value: mpmath.mpf) -> dict[str, float]:
    """Real parts (units of tau) of the slow modes the expansion slaves: the largest per harmonic.

    h = 0: the non-zero rates of L(0) (the conserved mean density, momentum and shear mode are
    excluded); h = 1: the second slow branch; h >= 2: the two slow branches of L(h k).
    """
    out = {}
    for key, ev in sorted(ex.slaved_rates.items()):
        h = int(key.split("=")[1])
        if h == 0:
            slow = [z for z in ev if abs(z) > eps_value**3]
        else:
            slow = sorted(ev, key=abs)[:2]
        if h == 1:
            slow = [min(slow, key=lambda z: mpmath.re(z))]
        out[key] = max(_f(mpmath.re(z) / eps_value**2) for z in slow)
    return out


def _extrapolate(xs: list, ys: list) -> object:
    """The value at x = 0 of the polynomial through (xs, ys) (Neville)."""
    p = list(ys)
    for k in range(1, len(xs)):
        for i in range(len(xs) - k):
            p[i] = (xs[i + k] * p[i] - xs[i] * p[i + 1]) / (xs[i + k] - xs[i])
    return p[0]


@cache
def nonlinear(nu_value: object, theta_value: object) -> dict[str, object]:
    """c3, c5 (eps -> 0, units of tau), their eps-error estimate, beta_bar, gamma_bar at EPS_PAPER, the gap test."""
    vals = []
    with mpmath.workdps(DPS):
        th = mpmath.mpf(sp.N(theta_value, DPS))
        q = _mode(nu_value, theta_value) * mpmath.pi
        scale = mpmath.sqrt(th) / max(1, q * mpmath.sqrt(th))
        points = [e * scale for e in EPS_POINTS]
        for eps_value in points:
            ex = landau(nu_value, theta_value, eps_value)
            vals.append((ex.c[1] / eps_value**2, ex.c[2] / eps_value**2, ex))
        x = [e**2 for e in points]
        beta = [mpmath.re(v[0]) for v in vals]
        gamma = [mpmath.re(v[1]) for v in vals]
        b0, g0 = _extrapolate(x, beta), _extrapolate(x, gamma)
        b_lo, g_lo = _extrapolate(x[1:], beta[1:]), _extrapolate(x[1:], gamma[1:])
        ex = vals[-1][2]
        sigma_c = mpmath.re(ex.lam) / points[-1] ** 2
        rates = _slaved_slow_rates(ex, points[-1])
        slowest = max(rates, key=lambda k: rates[k])
        gap = rates[slowest] / float(sigma_c) if sigma_c < 0 else -rates[slowest] / float(sigma_c)
        return {
            "c3": _f(b0),
            "c5": _f(g0),
            "c3_eps_error": _f(abs(b0 - b_lo)),
            "c5_eps_error": _f(abs(g0 - g_lo)),
            "beta_bar": _f(EPS_PAPER * b0),
            "gamma_bar": _f(EPS_PAPER * g0),
            "slaved_slow_rates": rates,
            "gap_ratio": _f(mpmath.mpf(gap)),
            "gap_ok": bool(gap >= GAP_FACTOR and rates[slowest] < 0),
        }


def _bisect(f: Callable[[mpmath.mpf], mpmath.mpf], a: mpmath.mpf, b: mpmath.mpf) -> mpmath.mpf:
    """Root of f in a bracket [a, b] with f(a) f(b) <= 0, by bisection to DPS digits."""
    fa = f(a)
    for _ in range(int(DPS * 3.4) + 8):
        m = (a + b) / 2
        fm = f(m)
        if fm == 0:
            return m
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
        else:
            b = m
    return (a + b) / 2


def _sign_changes(f: Callable[[mpmath.mpf], mpmath.mpf], lo: float, hi: float, steps: int = 110) -> list[float]:
    """Roots of f in (lo, hi): scan for sign changes, then refine each by bisection-secant."""
    with mpmath.workdps(DPS):
        xs = [mpmath.mpf(lo) + (mpmath.mpf(hi) - lo) * i / steps for i in range(steps + 1)]
        vals = [f(v) for v in xs]
        roots = []
        for a, b, fa, fb in zip(xs, xs[1:], vals, vals[1:], strict=False):
            if fa == 0 or fa * fb < 0:
                roots.append(_f(_bisect(f, a, b)))
        return roots


def crossings(theta_value: sp.Expr = sp.S.One) -> dict[str, object]:
    """nu0 in CROSSING_RANGE where sigma_c, the long-wave coefficient sigma''(0)/2, c3 and c5 change sign."""
    th = mpmath.mpf(sp.N(theta_value, DPS))
    _, _, d2s = _slow_rate_functions()

    def sigma_c(x: mpmath.mpf) -> mpmath.mpf:
        return sigma(x, th, most_unstable_mode(x, th) * mpmath.pi)

    def long_wave(x: mpmath.mpf) -> mpmath.mpf:
        return mpmath.re(d2s(x, th, mpmath.mpf("1e-12")))

    def coefficient(name: str) -> Callable[[mpmath.mpf], mpmath.mpf]:
        return lambda x: mpmath.mpf(nonlinear(_rational(x), theta_value)[name])

    return {
        "sigma_c": _sign_changes(sigma_c, *CROSSING_RANGE),
        "long_wave_sigma2": _sign_changes(long_wave, *CROSSING_RANGE),
        "c3": _sign_changes(coefficient("c3"), *CROSSING_RANGE),
        "c5": _sign_changes(coefficient("c5"), *CROSSING_RANGE),
    }


def _rational(x: mpmath.mpf) -> sp.Rational:
    """Grid points of the scan as exact rationals (so the scan shares the table's cache)."""
    return sp.nsimplify(mpmath.nstr(x, 20), rational=True)


def conventions() -> dict[str, str]:
    """The conventions block of coefficients.json, in words."""
    return {
        "units": "mass m, length d, time 2d/U; tau = eps^2 t, (xi, zeta) = eps (x, y); rates in units of tau",
        "theta0": "theta0 = 1 unless stated; e follows from the energy balance and -> 1 at leading order",
        "box": "zeta in [-1, 1) (Lees-Edwards cell of height L = 2d/eps); admissible modes q = n pi",
        "q_c": "the admissible q = n pi (n = 1..8) with the largest slow growth rate sigma(q)",
        "sigma_c": "top eigenvalue of the reduced slow matrix M(q) = Lk L2 R at q = q_c",
        "D": "-sigma''(q_c)/2; dsigma_dq = sigma'(q_c) is the first-derivative term Eq. (10) omits",
        "normalisation": "right kernel vectors R: shear mode (0,1,0,0), pressure-balanced mode "
        "(-p, 0, 0, theta0 p'); left vectors Lk dual, Lk R = 1",
        "c3, c5": "coefficients of A|A|^2 and A|A|^4 in dA/dtau for A the density amplitude of the q_c mode "
        "(r[0] = 1): lim eps->0 of c3(eps)/eps^2 and c5(eps)/eps^2, the units-of-t coefficients of the amplitude "
        "expansion (multiscale.py), extrapolated to eps -> 0 by the quadratic in eps^2 through eps = (2, 1, 0.5)"
        " 1e-3 sqrt(theta0) / max(1, q_c sqrt(theta0))",
        "beta_bar, gamma_bar": f"the paper's rescaled coefficients of Eqs. (11), (12), (16), (17) (amplitude "
        f"A/eps^(1/2)): beta_bar = eps c3, gamma_bar = eps c5, given at eps = {EPS_PAPER}",
        "gap_ok": f"every slaved slow mode (slaved_slow_rates, units of tau) decays >= {GAP_FACTOR} x faster "
        "than |sigma_c| (gap_ratio = slowest slaved rate / sigma_c)",
        "precision": "evaluated with mpmath at 30 digits, stored rounded to 15 significant digits",
    }


def coefficients_document() -> dict[str, object]:
    """Everything in generated/coefficients.json."""
    return {
        "conventions": conventions(),
        "eps": EPS_PAPER,
        "table": [row(v) for v in NU_TABLE],
        "crossings": crossings(),
    }


def linear_survey() -> dict[str, object]:
    """Linear stability of the box over nu0 in [0.05, 0.6] and several theta0.

    For each theta0: the largest sigma_c found, the long-wave crossing, and for a few nu0 the
    critical box height L_c (units of d, times eps) above which the n = 1 mode is unstable.
    """
    out = []
    grid = [sp.Rational(50 + 5 * i, 1000) for i in range(111)]
    for th in THETA_SURVEY:
        thm = mpmath.mpf(sp.N(th, DPS))
        best = max((sigma(sp.N(v, DPS), thm, mpmath.pi), float(v)) for v in grid)
        boxes = {}
        for v in (sp.Rational(35, 100), sp.Rational(4, 10), sp.Rational(5, 10), sp.Rational(6, 10)):
            xv = mpmath.mpf(sp.N(v, DPS))
            with mpmath.workdps(DPS):
                if sigma(xv, thm, mpmath.mpf("1e-6")) <= 0:
                    boxes[str(float(v))] = None
                    continue
                qmax = _bisect(lambda qq, xv=xv, thm=thm: sigma(xv, thm, qq), mpmath.mpf("1e-6"), mpmath.pi)
                boxes[str(float(v))] = _f(2 * mpmath.pi / qmax)
        out.append(
            {
                "theta0": float(th),
                "max_sigma_q_pi": _f(best[0]),
                "at_nu0": best[1],
                "unstable_box_modes": bool(best[0] > 0),
                "long_wave_crossings": _sign_changes(
                    lambda x, thm=thm: mpmath.re(_slow_rate_functions()[2](x, thm, mpmath.mpf("1e-12"))),
                    *CROSSING_RANGE,
                ),
                "nonlinear_signs": {
                    str(float(v)): {k: nonlinear(v, th)[k] for k in ("c3", "c5", "gap_ok")}
                    for v in SIGN_SURVEY
                },
                "critical_box_eps_L": boxes,
            }
        )
    return {
        "description": "sigma(q = pi) is the least stable admissible layering mode of the box zeta in [-1,1); "
        "critical_box_eps_L is eps * L_c, the box height (units of d, times eps) above which the longest mode "
        "2 pi / (eps L) has sigma > 0 (null: no long-wave instability at that nu0)",
        "survey": out,
    }
