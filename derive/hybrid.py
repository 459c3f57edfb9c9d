"""The hybrid approach (paper, "Hybrid Approach to the Weakly Nonlinear Analysis", Eqs. (13)-(17)):
the time-dependent diffusion coefficients D-bar_1(tau), D-bar_2(tau) of Eq. (16).

The paper cites Eqs. (64)-(65) of its Ref. [saitoh1] without printing them; what follows is our
derivation, with each assumption stated.

H1 (Eq. (14), the "common amplitude" assumption): the disturbance is
   A(xi, zeta, tau) (phi^L + phi^NL(tau)) e^{i q(tau).z}; one amplitude scales the layering
   mode phi^L (the critical slow mode at q_c) and the non-layering part phi^NL.
H2 phi^NL(tau) = a(tau) r^NL: r^NL is the neutral mode of L1 at an oblique wavevector, the
   pressure-balanced density-temperature mode (the kernel of L1 is one-dimensional for
   q_xi != 0 and independent of q), and the wavevector is the sheared one,
   q(tau) = (q_xi, q_c - tau q_xi / eps) (k(t) = (k_x, k_y - eps t k_x) in scaled units), with
   q_xi = pi, the longest non-layering mode of the box. Its weight solves the time-dependent
   linear problem at O(eps^2), relative to the layering mode:
       d a / d tau = (sigma_NL(q(tau)) - sigma_c) a,   a(0) = 1,
   with sigma_NL(q) = S0 - D_T |q|^2 the neutral mode's rate (linear.neutral_oblique), so
       ln a = (S0 - sigma_c - D_T (q_xi^2 + q_c^2)) tau + D_T q_c q_xi tau^2 / eps - D_T q_xi^2 tau^3 / (3 eps^2).
H3 D-bar_1, D-bar_2 are the xi-derivative terms of the O(eps^2) operator L2 acting on phi^NL,
   projected on the critical mode's adjoint l^L (l^L . r^L = 1):
       D-bar_1(tau) = -a(tau) l^L . C_xixi . r^NL,   D-bar_2(tau) = -a(tau) l^L . C_xizeta . r^NL,
   where L2(q) contains q_xi^2 C_xixi + q_xi q_zeta C_xizeta. The xi-terms acting on phi^L itself
   are not part of Eq. (16) (the paper keeps only D-bar for the layering part) and are dropped.

Consequences: D-bar_1 comes from heat conduction acting on the temperature of r^NL; D-bar_2 = 0
identically (C_xizeta couples only velocities, which r^NL lacks); both decay like
exp(-D_T q_xi^2 tau^3 / (3 eps^2)), so (16) reduces to (11) and (17) to (12) once
tau >> eps^(2/3).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mpmath
import sympy as sp

from . import linear

DPS = 30
Q_XI = sp.pi
"""The longest non-layering mode of the box xi in [-1, 1)."""


@dataclass(frozen=True)
class HybridForms:
    """Symbolic pieces of D-bar_1, D-bar_2 (in transport symbols f_n at nu_0, e = 1)."""

    S0: sp.Expr
    D_T: sp.Expr
    C_xixi: sp.Matrix
    C_xizeta: sp.Matrix
    r_NL: sp.Matrix


@cache
def forms() -> HybridForms:
    """S0, D_T of sigma_NL(q) = S0 - D_T |q|^2; the q_xi^2 and q_xi q_zeta parts of L2; r^NL."""
    r, _, rate = linear.neutral_oblique()
    qx, qz = linear.q_xi, linear.q_zeta
    rate = sp.expand(rate)
    S0 = rate.subs({qx: 0, qz: 0})
    D_T = -sp.diff(rate, qx, 2) / 2
    if sp.simplify(rate - (S0 - D_T * (qx**2 + qz**2))) != 0:
        raise RuntimeError("the neutral oblique rate is not of the form S0 - D_T |q|^2")
    L2 = linear.long_wave_orders()[1].applyfunc(sp.expand)
    C_xixi = L2.applyfunc(lambda x: sp.diff(x, qx, 2).subs({qx: 0, qz: 0}) / 2)
    C_xizeta = L2.applyfunc(lambda x: sp.diff(x, qx, qz).subs({qx: 0, qz: 0}))
    r_NL = (r / r[0]).applyfunc(sp.simplify)  # unit density component, like the layering mode
    return HybridForms(S0=sp.simplify(S0), D_T=sp.simplify(D_T), C_xixi=C_xixi, C_xizeta=C_xizeta, r_NL=r_NL)


def _mp(M: sp.Matrix) -> mpmath.matrix:
    return mpmath.matrix([[mpmath.mpmathify(sp.N(x, DPS))
                           for x in M.row(i)] for i in range(M.rows)])


def critical_adjoint(values: dict) -> tuple[mpmath.matrix, mpmath.matrix, object]:
    """(l^L, r^L, sigma_c) of the critical slow mode: 1x4 and 4x1, unit density, l^L . r^L = 1."""
    s = linear.slow_subspace_layering()
    with mpmath.workdps(DPS):
        M = _mp(linear.reduced_matrix_layering().subs(values))
        ev, left, right = mpmath.eig(M, left=True, right=True)
        i = max(range(len(ev)), key=lambda j: mpmath.re(ev[j]))
        rL = _mp(s.R.subs(values)) * right[:, i]
        rL = rL / rL[0]
        lL = left[i, :] * _mp(s.Lk.subs(values))
        lL = lL / (lL * rL)[0]
        return lL, rL, ev[i]


def coefficients_at(nu_value: sp.Rational, theta_value: sp.Expr, q_c: sp.Expr) -> dict[str, float]:
    """S0, D_T, D1_0 = D-bar_1(0), D2_0 = D-bar_2(0) and sigma_c at (nu0, theta0), e -> 1."""
    f = forms()
    values = {**linear.leading_order_values(nu_value, theta_value), linear.q_zeta: q_c, linear.q_xi: 0}
    lL, _, sigma_c = critical_adjoint(values)
    with mpmath.workdps(DPS):
        rNL = _mp(f.r_NL.subs(values))
        d1 = -(lL * _mp(f.C_xixi.subs(values)) * rNL)[0]
        d2 = -(lL * _mp(f.C_xizeta.subs(values)) * rNL)[0]
        return {
            "S0": float(sp.re(sp.N(f.S0.subs(values), DPS))),
            "D_T": float(sp.re(sp.N(f.D_T.subs(values), DPS))),
            "D1_0": float(mpmath.re(d1)),
            "D2_0": float(mpmath.re(d2)),
            "sigma_c": float(mpmath.re(sigma_c)),
        }


TAU, EPS, S0_, SIGMA_C, D_T_, Q_C, Q_XI_ = sp.symbols("tau eps S0 sigma_c D_T q_c q_xi", real=True)
"""Arguments of the emitted closed form (generated/hybrid.py)."""


def log_weight_expr() -> sp.Expr:
    """ln a(tau) of H2: the integral of sigma_NL(q(s)) - sigma_c along q(s) = (q_xi, q_c - s q_xi / eps)."""
    s = sp.Symbol("s", real=True)
    rate = S0_ - D_T_ * (Q_XI_**2 + (Q_C - s * Q_XI_ / EPS) ** 2) - SIGMA_C
    return sp.expand(sp.integrate(rate, (s, 0, TAU)))


def log_weight(tau: sp.Expr, eps_value: sp.Expr, c: dict[str, float], q_c: sp.Expr) -> sp.Expr:
    """ln a(tau) of H2 at numbers (the constants c of one hybrid.json row)."""
    return log_weight_expr().subs(
        {TAU: tau, EPS: eps_value, S0_: c["S0"], SIGMA_C: c["sigma_c"], D_T_: c["D_T"], Q_C: q_c, Q_XI_: Q_XI}
    )


def _evaluation_form() -> tuple[sp.Expr, sp.Expr]:
    """(lin, ln a) in the order the runtime evaluates it: lin tau + c2 tau^2 - c3 tau^3, lin the tau^1 coefficient.

    Unevaluated products keep the printed order (and so the floating-point rounding) fixed; the form is
    checked equal to :func:`log_weight_expr`.
    """
    lin = sp.Symbol("lin", real=True)
    lin_expr = sp.Add(S0_, -SIGMA_C, -D_T_ * sp.Add(Q_XI_**2, Q_C**2, evaluate=False), evaluate=False)
    t2 = sp.Mul(D_T_, Q_C, Q_XI_, TAU**2, sp.Pow(EPS, -1, evaluate=False), evaluate=False)
    t3 = sp.Mul(D_T_, Q_XI_**2, TAU**3, sp.Pow(sp.Mul(3, EPS**2, evaluate=False), -1, evaluate=False), evaluate=False)
    form = sp.Add(sp.Mul(lin, TAU, evaluate=False), t2, sp.Mul(-1, t3, evaluate=False), evaluate=False)
    if sp.expand(form.subs(lin, lin_expr) - log_weight_expr()) != 0:
        raise RuntimeError("the printed form of ln a differs from its derivation")
    return lin_expr, form


def source() -> str:
    """generated/hybrid.py: D-bar_1(tau), D-bar_2(tau) of H1-H3 as numpy code, printed from log_weight_expr."""
    from sympy.printing.numpy import NumPyPrinter

    from . import emit

    printer = NumPyPrinter({"fully_qualified_modules": False, "order": "none"})
    lin_expr, form = _evaluation_form()
    args = "tau, eps, S0, sigma_c, D_T, q_c, q_xi"
    return (
        emit.header("shearband.derive.hybrid", inputs=emit.HYBRID_INPUTS)
        + '"""D-bar_1(tau), D-bar_2(tau) of Eq. (16) under assumptions H1-H3 (derive/hybrid.py); tau units."""\n\n'
        + "from numpy import exp\n\n\n"
        + f"def log_weight({args}):\n"
        + '    """ln a(tau), the weight of the oblique part with a(0) = 1 (floats or arrays)."""\n'
        + f"    lin = {printer.doprint(lin_expr)}\n"
        + f"    return {printer.doprint(form)}\n\n\n"
        + f"def d12({args}, D1_0, D2_0):\n"
        + '    """(D1, D2) = (D1_0, D2_0) a(tau)."""\n'
        + f"    a = exp(log_weight({args}))\n"
        + "    return D1_0 * a, D2_0 * a\n"
    )


def _round(x: float) -> float:
    return float(f"{x:.15g}")


def hybrid_document(nu_table: list[sp.Rational], q_c: dict[sp.Rational, float]) -> dict[str, object]:
    """generated/hybrid.json: per nu0 (theta0 = 1) the constants of D-bar_1(tau), D-bar_2(tau)."""
    rows = []
    for v in nu_table:
        c = coefficients_at(v, sp.Integer(1), sp.nsimplify(q_c[v] / float(sp.pi)) * sp.pi)
        rows.append({"nu0": float(v), "theta0": 1.0, "q_c": q_c[v], **{k: _round(x) for k, x in c.items()}})
    return {
        "description": "D1(tau) = D1_0 a(tau), D2(tau) = D2_0 a(tau), ln a(tau) = (S0 - sigma_c - D_T (q_xi^2 + "
        "q_c^2)) tau + D_T q_c q_xi tau^2 / eps - D_T q_xi^2 tau^3 / (3 eps^2), q_xi = pi; assumptions H1-H3 "
        "in derive/hybrid.py; units of tau; closed form, no interpolation",
        "q_xi": float(Q_XI),
        "table": rows,
    }


def symbolic_D(name: str) -> sp.Expr:
    """-l^L . C . r^NL with C = C_xixi ('D1') or C_xizeta ('D2'), in the transport symbols (for the report)."""
    f = forms()
    s = linear.slow_subspace_layering()
    C = f.C_xixi if name == "D1" else f.C_xizeta
    return sp.simplify(-(sp.Matrix([[sp.Symbol("l_1"), sp.Symbol("l_2")]]) * s.Lk * C * f.r_NL)[0, 0])


