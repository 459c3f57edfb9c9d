"""generated/model.py: the numeric functions of the linear theory the solver evaluates (no SymPy)."""

from __future__ import annotations

import sympy as sp

from . import emit, linear, transport
from . import hydrodynamics as hd


def source() -> str:
    """Source of generated/model.py: the numeric functions the solver evaluates."""
    x, r = sp.symbols("nu e", positive=True)
    t1 = transport.table1(x, r)
    funcs = [
        emit.function_source(
            "table1", [x, r], [(k, t1[k]) for k in transport.NAMES], "Table 1 and Eq. (7) at (nu, e)."
        )
    ]
    tv = hd.transport_values(x, r, order=1)
    L = linear.operator().subs(tv).subs({hd.nu0: x, hd.Delta: 1 - r**2})
    kx, ky = linear.k_x, linear.k_y
    funcs.append(
        emit.function_source(
            "operator",
            [x, r, hd.theta0, hd.eps, kx, ky],
            [(f"L{i}{j}", L[i, j]) for i in range(4) for j in range(4)],
            "L(k, eps) on (nu, u, w, theta), units of t, sheared frame, wavevector (kx, ky)."
            " theta0 must be the steady temperature of (nu, e, eps).",
            returns="matrix",
            shape=(4, 4),
        )
    )
    th, q = hd.theta0, linear.q_zeta
    lo = linear.leading_order_values(x, th)
    M = linear.reduced_matrix_layering().subs(lo)
    funcs.append(
        emit.function_source(
            "reduced_layering",
            [x, th, q],
            [(f"M{i}{j}", M[i, j]) for i in range(2) for j in range(2)],
            "M(q_zeta): slow 2x2 dynamics of layering modes at O(eps^2), units of tau, e -> 1.",
            returns="matrix",
            shape=(2, 2),
        )
    )
    sig = linear.slow_growth_rate().subs(lo)
    funcs.append(
        emit.function_source(
            "slow_rate",
            [x, th, q],
            [("sigma", sig), ("dsigma", sp.diff(sig, q)), ("d2sigma", sp.diff(sig, q, 2))],
            "sigma(q_zeta) of the top slow layering branch (units of tau) and its q-derivatives.",
        )
    )
    _, _, rate = linear.neutral_oblique()
    funcs.append(
        emit.function_source(
            "neutral_oblique_rate",
            [x, th, linear.q_xi, q],
            [("sigma", rate.subs(lo))],
            "O(eps^2) rate (units of tau) of the one neutral mode of L1 when q_xi != 0.",
        )
    )
    body = "from math import pi, sqrt  # noqa: F401\n\n\n" + "\n\n".join(funcs)
    stamp = emit.header("shearband.derive.numeric_model", inputs=emit.MODEL_INPUTS)
    return stamp + '"""Numeric model of the linear theory."""\n\n' + body
