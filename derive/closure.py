"""The adiabatic closure of the 2D TDGL equations (16)-(17): the xi-dependence of the linear part, per
sheared-frame Fourier mode, from the exact linear operator L(k, eps) of Eqs. (1)-(6) (derive/linear.py).

The paper's D-bar_1(tau), D-bar_2(tau) (its Ref. [saitoh1], Eqs. (64)-(65), not printed) are replaced by
what the linear hydrodynamics does to an oblique mode in the sheared frame. Assumptions:

A1 (envelope, Eqs. (8), (13)): A is the complex envelope of the layering wave e^{i q_c zeta} in the sheared
   frame. Its Fourier mode e^{i (K_xi xi + K_zeta zeta)} is the hydrodynamic sheared-frame mode of scaled
   wavevector (K_xi, q_c + K_zeta) at tau = 0, whose lab wavevector drifts with the shear,
       q(tau) = (K_xi, q_c + K_zeta - tau K_xi / eps)        (k(t) = (k_x, k_y - eps t k_x), k = eps q).
A2 (adiabatic, least damped branch): the density of that mode grows at the rate of the least damped
   eigenvalue of the instantaneous operator at the drifting wavevector,
       s(q) = max Re spec L(eps q, eps) / eps^2     (units of tau; L exact, generated/closure.operator_parts),
   i.e. transfer between branches (non-adiabatic coupling) and the change of the eigenvector's density
   share along the drift are neglected, and a change of least damped branch is taken at once.
A3 (the layering part stays the TDGL's): the closure adds to the TDGL's own rate sigma_c - D K_zeta^2 only
   the change of s along the drift relative to the layering mode with the same K_zeta,
       Lambda_K(tau) = sigma_c - D K_zeta^2 + s(K_xi, q_c + K_zeta - tau K_xi/eps) - s(0, q_c + K_zeta),
   so the closure is the TDGL's rate at K_xi = 0 (Eqs. (11), (12) unchanged), an oblique mode's amplitude
   relative to its layering counterpart follows A2 exactly, and an oblique mode inherits the TDGL's error of
   the layering rate at its initial K_zeta (sigma_c - D K_zeta^2 - s(0, q_c + K_zeta)).

Consequences (derived below and printed into generated/closure.py):
- exponent: with F(K_xi, q) an antiderivative of s in q, the drift at constant speed gives the exact
  integrating factor of every mode, int_t0^t1 (Lambda_K - sigma_c + D K_zeta^2)
  = (eps / K_xi) [F(K_xi, q(t0)) - F(K_xi, q(t1))] - (t1 - t0) s(0, q_c + K_zeta).
- long-wave expansion about K = 0 (for the stencils (18)-(20)): with s_x = ds/dq_xi etc. at (0, q_c),
      D-bar_1(tau) = -s_xx/2 + s_xz tau/eps - s_zz tau^2/(2 eps^2),   D-bar_2(tau) = -s_xz + s_zz tau/eps,
  plus a first-derivative term V(tau) K_xi, V = s_x - s_z tau/eps, that Eq. (16) has no place for; the
  diffusion tensor [[D1, D2/2], [D2/2, D]] has D1 D - D2^2/4 -> -(D s_xx/2 + s_xz^2/4) + O(tau^2) (D + s_zz/2):
  where s_xx > 0 (oblique modes of the layering band are the less stable, the transient growth) the
  expansion is backward diffusion in some direction, and D1 grows like (tau/eps)^2 (the swept wavevector).
"""

from __future__ import annotations

from functools import cache

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from . import emit, linear
from . import hydrodynamics as hd

INPUTS = (*emit.MODEL_INPUTS, "closure.py")
"""The derive/ sources generated/closure.py depends on."""

K_XI, K_ZETA, TAU, T0, T1 = sp.symbols("K_xi K_zeta tau t0 t1", real=True)
EPS_, Q_C, SIGMA_C, D_ = sp.symbols("eps q_c sigma_c D", real=True)
S = sp.Function("s")
"""s(q_xi, q_zeta): the least damped rate (A2), units of tau; the runtime supplies it."""
F = sp.Function("F")
"""F(q_xi, q_zeta): an antiderivative of s in q_zeta; the runtime supplies it."""
S_X, S_Z, S_XX, S_XZ, S_ZZ = sp.symbols("s_x s_z s_xx s_xz s_zz", real=True)
"""Derivatives of s at (0, q_c)."""
PART_POWERS = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))
"""L(k) = sum_p k_x^a k_y^b P_p, (a, b) = PART_POWERS[p]: the parts C0, A_x, A_y, B_xx, B_xy, B_yy."""


def drift() -> sp.Expr:
    """q_zeta(tau) of the mode K (A1), from k(t) = (k_x, k_y - eps t k_x) with k = eps q, t = tau / eps^2."""
    t = TAU / EPS_**2
    k_y = EPS_ * (Q_C + K_ZETA) - EPS_ * t * (EPS_ * K_XI)
    return sp.expand(k_y / EPS_)


def layering_rate() -> sp.Expr:
    """The TDGL's own rate of the mode (0, K_zeta): sigma_c - D K_zeta^2 (Eqs. (11), (16) at K_xi = 0)."""
    return SIGMA_C - D_ * K_ZETA**2


def xi_rate() -> sp.Expr:
    """Lambda_K(tau) - (sigma_c - D K_zeta^2) of A3: the closure's xi-part of the rate."""
    return S(K_XI, drift()) - S(0, Q_C + K_ZETA)


def xi_exponent() -> sp.Expr:
    """int_t0^t1 of :func:`xi_rate` for K_xi != 0, through the antiderivative F.

    Checked for s a cubic in q_zeta with coefficients any functions of q_xi: d/dt1 gives the rate, t1 = t0 gives 0.
    """
    q = drift()
    expr = EPS_ / K_XI * (F(K_XI, q.subs(TAU, T0)) - F(K_XI, q.subs(TAU, T1))) - (T1 - T0) * S(0, Q_C + K_ZETA)
    a, z = sp.symbols("a z", real=True)
    c = [sp.Function(f"c{n}") for n in range(4)]
    s_test = sp.Lambda((a, z), sum(c[n](a) * z**n for n in range(4)))
    f_test = sp.Lambda((a, z), sum(c[n](a) * z ** (n + 1) / (n + 1) for n in range(4)))
    concrete = expr.replace(F, f_test).replace(S, s_test)
    rate = xi_rate().subs(TAU, T1).replace(S, s_test)
    if sp.expand(sp.diff(concrete, T1) - rate) != 0 or sp.expand(concrete.subs(T1, T0)) != 0:
        raise RuntimeError("the exponent is not the integral of the xi-rate")
    return expr


@cache
def long_wave() -> dict[str, sp.Expr]:
    """D-bar_1, D-bar_2 and V of the second-order expansion of :func:`xi_rate` in K about 0.

    Checked: the expansion has no constant term and no pure-K_zeta terms (the closure vanishes at K_xi = 0).
    """
    lam = sp.Symbol("lambda")
    derivs = {(1, 0): S_X, (0, 1): S_Z, (2, 0): S_XX, (1, 1): S_XZ, (0, 2): S_ZZ}

    def taylor(dx: sp.Expr, dz: sp.Expr) -> sp.Expr:
        """s(dx, q_c + dz) to second order, in the derivative symbols (s0 for the value)."""
        out = sp.Symbol("s0")
        for (a, b), sym in derivs.items():
            out += sym * dx**a * dz**b / (sp.factorial(a) * sp.factorial(b))
        return out

    zeta_shift = drift() - Q_C  # K_zeta - tau K_xi / eps
    rate = taylor(K_XI, zeta_shift) - taylor(0, K_ZETA)
    rate = sp.expand(rate.subs({K_XI: lam * K_XI, K_ZETA: lam * K_ZETA}))
    second = rate.coeff(lam, 2)
    out = {
        "V": rate.coeff(lam, 1).coeff(K_XI, 1),
        "D1": sp.expand(-second.coeff(K_XI, 2)),
        "D2": sp.expand(-second.coeff(K_XI, 1).coeff(K_ZETA, 1)),
    }
    rest = sp.expand(
        rate - lam * out["V"] * K_XI + lam**2 * (out["D1"] * K_XI**2 + out["D2"] * K_XI * K_ZETA)
    )
    if rest != 0:
        raise RuntimeError(f"the long-wave expansion has terms outside V, D1, D2: {rest}")
    return out


def operator_parts() -> list[sp.Matrix]:
    """The matrices P_p of L(k) = sum_p k_x^a k_y^b P_p at (nu, e, theta_0, eps) symbols.

    P_(a,b) = d^a/dk_x^a d^b/dk_y^b L(0) / (a! b!), and every third derivative of L vanishes (checked on the
    operator in transport symbols), so the parts are exact.
    """
    kx, ky = linear.k_x, linear.k_y
    L = linear.operator()
    for a in range(4):
        third = L.applyfunc(lambda x, a=a: sp.diff(x, kx, a, ky, 3 - a) if a < 3 else sp.diff(x, kx, 3))
        if third.applyfunc(sp.expand) != sp.zeros(4, 4):
            raise RuntimeError("L(k) is not quadratic in k")
    x, r = sp.symbols("nu e", positive=True)
    tv = hd.transport_values(x, r, order=1)
    parts = []
    for a, b in PART_POWERS:
        scale = sp.factorial(a) * sp.factorial(b)
        P = L.applyfunc(lambda y, a=a, b=b, scale=scale: sp.diff(y, kx, a, ky, b).subs({kx: 0, ky: 0}) / scale)
        parts.append(P.subs(tv).subs({hd.nu0: x, hd.Delta: 1 - r**2}))
    return parts


def _printer() -> PythonCodePrinter:
    return PythonCodePrinter({"fully_qualified_modules": False, "standard": "python3",
                              "allow_unknown_functions": True})  # fmt: skip


def _function(name: str, args: list[str], body: list[tuple[str, sp.Expr]], doc: str) -> str:
    """def name(args): the outputs of body (pairs name, expression; the last one returned), after sympy.cse."""
    printer = _printer()
    exprs = [e for _, e in body]
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")
    lines = [f"def {name}({', '.join(args)}):", f'    """{doc}"""']
    lines += [f"    {sym} = {printer.doprint(e)}" for sym, e in subs]
    if len(body) == 1:
        lines.append(f"    return {printer.doprint(reduced[0])}")
    else:
        lines.append("    return {")
        lines += [f"        {key!r}: {printer.doprint(e)}," for (key, _), e in zip(body, reduced, strict=True)]
        lines.append("    }")
    return "\n".join(lines) + "\n"


def source() -> str:
    """generated/closure.py: the operator parts and the closure's formulas (A1-A3), printed from SymPy."""
    x, r = sp.symbols("nu e", positive=True)
    parts = operator_parts()
    outputs = [(f"P{p}_{i}{j}", parts[p][i, j]) for p in range(len(parts)) for i in range(4) for j in range(4)]
    funcs = [
        emit.function_source(
            "operator_parts",
            [x, r, hd.theta0, hd.eps],
            outputs,
            "The parts P_p of L(k, eps) = sum_p k_x^a k_y^b P_p, (a, b) = PART_POWERS[p], stacked as 4 rows each"
            " (row 4 p + i, column j); units of t, sheared frame, theta_0 the steady temperature of (nu, e, eps).",
            returns="matrix",
            shape=(4 * len(parts), 4),
        ),
        _function("drift", ["q_c", "eps", "K_xi", "K_zeta", "tau"], [("q_zeta", drift())],
                  "q_zeta(tau) of the TDGL mode K (A1): the drifting lab wavevector is (K_xi, q_zeta(tau))."),
        _function("layering_rate", ["sigma_c", "D", "K_zeta"], [("rate", layering_rate())],
                  "The TDGL's own rate of the mode (0, K_zeta), units of tau."),
        _function("xi_rate", ["s", "q_c", "eps", "K_xi", "K_zeta", "tau"], [("rate", xi_rate())],
                  "Lambda_K(tau) - (sigma_c - D K_zeta^2) (A3); s(q_xi, q_zeta) the least damped rate (A2)."),
        _function("xi_exponent", ["F", "s", "q_c", "eps", "K_xi", "K_zeta", "t0", "t1"], [("x", xi_exponent())],
                  "int_t0^t1 xi_rate for K_xi != 0 (0 at K_xi = 0); F(q_xi, q) an antiderivative of s in q."),
        _function("long_wave", ["tau", "eps", "s_x", "s_z", "s_xx", "s_xz", "s_zz"],
                  [(k, v) for k, v in long_wave().items()],
                  "D-bar_1, D-bar_2 of Eq. (16) and the first-derivative rate V K_xi (no place in Eq. (16)) of the"
                  " long-wave expansion of xi_rate; s derivatives at (0, q_c)."),
    ]  # fmt: skip
    stamp = emit.header("shearband.derive.closure", inputs=INPUTS)
    return (
        stamp
        + '"""The adiabatic closure of Eqs. (16)-(17), assumptions A1-A3 of derive/closure.py; units of tau."""\n\n'
        + "from math import pi, sqrt  # noqa: F401\n\n"
        + f"PART_POWERS = {PART_POWERS!r}\n\n\n"
        + "\n\n".join(funcs)
    )


def write(out: str | None = None) -> str:
    """Write generated/closure.py (or `out`); returns the path written."""
    from pathlib import Path

    path = Path(out) if out is not None else Path(__file__).resolve().parent.parent / "generated" / "closure.py"
    path.write_text(source())
    return str(path)


if __name__ == "__main__":  # pragma: no cover - `python -m shearband.derive.closure`
    print(write())
