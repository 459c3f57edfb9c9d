"""The homogeneous shear state phi_0 = (nu_0, eps y, 0, theta_0) and its energy balance.

Eqs. (1) and (2) hold identically at phi_0; Eq. (3) reduces to the balance of shear heating
and collisional dissipation, -P_xy eps = chi, i.e.

    eta(nu_0) theta_0^(1/2) eps^2 / 2 = (1 - e^2) nu_0^2 g(nu_0) theta_0^(3/2) / sqrt(2 pi),

which fixes theta_0 given e, or e given theta_0 (eta depends on e, so that direction is a
one-dimensional root find).
"""

from __future__ import annotations

import mpmath
import sympy as sp

from . import transport
from .hydrodynamics import Delta, at_base, eps, nu0, rhs, theta0, transport_symbol


def energy_balance() -> sp.Expr:
    """Residual of Eq. (3) at phi_0 (times -nu_0/2): P_xy eps + chi, in transport symbols f_0."""
    return sp.expand(-nu0 / 2 * at_base(rhs()[3], frame="lab"))


def delta_of_theta0() -> sp.Expr:
    """1 - e^2 that makes phi_0 steady, as a function of theta_0 (with eta_0 = eta(nu_0; e))."""
    sol = sp.solve(sp.Eq(energy_balance(), 0), Delta)
    if len(sol) != 1:
        raise RuntimeError("the energy balance must be linear in Delta")
    return sp.simplify(sol[0])


def theta0_of_e() -> sp.Expr:
    """theta_0 from the energy balance, with Delta = 1 - e^2 and eta_0, g_0 at (nu_0, e)."""
    sol = sp.solve(sp.Eq(delta_of_theta0(), Delta), theta0)
    return sp.simplify(sol[0])


def residual(frame: str = "lab") -> tuple[sp.Expr, ...]:
    """Eqs. (1)-(3) evaluated at phi_0 with theta_0 from the balance: all four vanish."""
    sub = {Delta: delta_of_theta0()}
    return tuple(sp.simplify(at_base(r, frame).subs(sub)) for r in rhs())


def theta0_value(nu_value: float, e_value: float, eps_value: float, digits: int = 30) -> sp.Float:
    """theta_0 for given (nu_0, e, eps), to ``digits`` digits; e = 1 gives no finite state."""
    transport.check_nu(nu_value)
    transport.check_e(e_value)
    if e_value == 1:
        raise transport.RangeError("e = 1 has no steady homogeneous shear state (theta_0 diverges)")
    x, r = sp.nsimplify(nu_value), sp.nsimplify(e_value)
    t = transport.table1(x, r)
    expr = theta0_of_e().subs(
        {
            transport_symbol("eta", 0): t["eta"],
            transport_symbol("g", 0): t["g"],
            Delta: 1 - r**2,
            nu0: x,
            eps: sp.nsimplify(eps_value),
        }
    )
    return sp.N(expr, digits)


def e_value(nu_value: float, theta0_val: float, eps_value: float, digits: int = 30) -> mpmath.mpf:
    """The restitution coefficient e in (0, 1) that makes theta_0 the steady temperature."""
    transport.check_nu(nu_value)
    if theta0_val <= 0:
        raise transport.RangeError(f"theta0 = {theta0_val} must be > 0")
    with mpmath.workdps(digits + 10):
        x = mpmath.mpf(sp.nsimplify(nu_value).evalf(digits + 10))
        r = sp.Symbol("r")
        t = transport.table1(sp.Float(x, digits + 10), r)
        eta = sp.lambdify(r, t["eta"], "mpmath")
        gx = mpmath.mpf(sp.N(t["g"], digits + 10))
        c = mpmath.sqrt(2 * mpmath.pi) * mpmath.mpf(eps_value) ** 2 / (2 * x**2 * gx * mpmath.mpf(theta0_val))

        def f(rr: mpmath.mpf) -> mpmath.mpf:
            return 1 - rr**2 - c * eta(rr)

        if f(mpmath.mpf("1e-9")) <= 0:
            raise transport.RangeError(
                f"no e in (0, 1] gives theta0 = {theta0_val} at eps = {eps_value}: theta0 must be larger"
            )
        start = mpmath.sqrt(1 - c * eta(mpmath.mpf(1)))  # one fixed-point step from e = 1
        return +mpmath.findroot(f, start, tol=mpmath.mpf(10) ** (-digits))
