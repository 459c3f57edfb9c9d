"""Transport functions of the 2D Jenkins-Richman model: Table 1 and Eq. (7) of the paper.

Every function is a SymPy expression in the area fraction ``nu`` and the restitution
coefficient ``e``; ``e`` stays symbolic. ``g(nu)`` (Eq. (7)) is valid only for
``0 < nu < 0.7``; numeric arguments outside that range are refused.
"""

from __future__ import annotations

import sympy as sp

nu, e = sp.symbols("nu e", positive=True)

NU_MAX = sp.Rational(7, 10)
"""Upper end of the validity range of g(nu), Eq. (7)."""

NAMES = ("g", "p", "xi", "eta", "kappa", "lambda")
"""Keys of :func:`table1`, in the order the paper lists them."""


class RangeError(ValueError):
    """A numeric argument outside the range where the paper's formulas hold (symbolic side)."""


def check_nu(value: object) -> None:
    """Refuse a numeric area fraction outside (0, 0.7), the validity range of Eq. (7)."""
    if isinstance(value, sp.Basic) and not value.is_number:
        return
    v = float(value)  # type: ignore[arg-type]
    if not 0.0 < v < float(NU_MAX):
        raise RangeError(f"nu0 = {v} is outside the validity range 0 < nu0 < 0.7 of g(nu), Eq. (7)")


def check_e(value: object) -> None:
    """Refuse a numeric restitution coefficient outside (0, 1]."""
    if isinstance(value, sp.Basic) and not value.is_number:
        return
    v = float(value)  # type: ignore[arg-type]
    if not 0.0 < v <= 1.0:
        raise RangeError(f"e = {v} is outside the valid range 0 < e <= 1")


def g(x: sp.Expr = nu) -> sp.Expr:
    """Radial distribution function at contact, Eq. (7): (1 - 7 nu/16) / (1 - nu)^2."""
    check_nu(x)
    return (1 - sp.Rational(7, 16) * x) / (1 - x) ** 2


def table1(x: sp.Expr = nu, r: sp.Expr = e) -> dict[str, sp.Expr]:
    """The functions of Table 1 (and g of Eq. (7)) at area fraction ``x`` and restitution ``r``.

    Returns expressions keyed by :data:`NAMES`: p (static pressure), xi (bulk viscosity),
    eta (shear viscosity), kappa (heat conductivity), lambda (density-gradient heat flux).
    """
    check_nu(x)
    check_e(r)
    gx = g(x)
    pi = sp.pi
    p = x * (1 + (1 + r) * x * gx) / 2
    xi = (1 + r) * x**2 * gx / sp.sqrt(2 * pi)
    eta = sp.sqrt(pi / 2) * (
        1 / (gx * (7 - 3 * r))
        + (1 + r) * (3 * r + 1) / (4 * (7 - 3 * r)) * x
        + ((1 + r) * (3 * r - 1) / (8 * (7 - 3 * r)) + 1 / pi) * (1 + r) * x**2 * gx
    )
    kappa = sp.sqrt(2 * pi) * (
        1 / (gx * (1 + r) * (19 - 15 * r))
        + 3 * (2 * r**2 + r + 1) / (8 * (19 - 15 * r)) * x
        + (9 * (1 + r) * (2 * r - 1) / (32 * (19 - 15 * r)) + 1 / (4 * pi)) * (1 + r) * x**2 * gx
    )
    s = sp.Dummy("s")
    d_nu2g = sp.diff(s**2 * g(s), s).subs(s, x)
    lam = (
        -sp.sqrt(pi / 2)
        * 3 * r * (1 - r) / (16 * (19 - 15 * r))
        * (4 / (x * gx) + 3 * (1 + r))
        * d_nu2g
    )
    return {"g": gx, "p": p, "xi": xi, "eta": eta, "kappa": kappa, "lambda": lam}


def evaluate(x: float, r: float, digits: int = 30) -> dict[str, sp.Float]:
    """Table 1 evaluated at a numeric point to ``digits`` significant digits."""
    check_nu(x)
    check_e(r)
    xs, rs = sp.nsimplify(x), sp.nsimplify(r)
    return {k: sp.N(v, digits) for k, v in table1(xs, rs).items()}
