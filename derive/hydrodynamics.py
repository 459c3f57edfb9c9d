"""The dimensionless 2D granular hydrodynamic equations (1)-(3) with (4)-(6).

The fields phi = (nu, u, w, theta) and their spatial derivatives are *jet symbols*:
``jet("u", 0, 1)`` is d u / d y. A right-hand side is an expression in jet symbols, so
linearising it, expanding it or printing any single term is plain SymPy algebra. The
transport functions of Table 1 stay abstract functions of nu here (``p(nu)``, ``eta(nu)``,
...); :func:`transport_values` turns them and their nu-derivatives into numbers.

Units: mass m, length d, time 2d/U, so the shear rate is eps = 2d/L.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from . import transport

FIELDS = ("nu", "u", "w", "theta")
"""Order of the components of phi everywhere in the project."""

MAX_DERIVATIVE = 2
"""Highest total spatial derivative the equations contain (the viscous and conductive terms)."""

# Parameters of the model. Delta is 1 - e^2, the inelasticity of Eq. (6); keeping it a symbol
# lets the long-wave expansion treat it as O(eps^2) (theta_0 = O(1)), as the paper does.
eps, Delta = sp.symbols("epsilon Delta", positive=True)
nu0, theta0 = sp.symbols("nu_0 theta_0", positive=True)

TRANSPORT = {name: sp.Function(name) for name in transport.NAMES}
"""Abstract transport functions of nu (Table 1, Eq. (7)), keyed like :data:`transport.NAMES`."""


@cache
def jet(field: str, nx: int = 0, ny: int = 0) -> sp.Symbol:
    """The jet symbol for d^(nx+ny) field / dx^nx dy^ny."""
    if field not in FIELDS:
        raise KeyError(field)
    latex = {"nu": r"\nu", "theta": r"\theta"}.get(field, field)
    sub = "x" * nx + "y" * ny
    name = latex if not sub else f"{latex}_{{{sub}}}"
    return sp.Symbol(name, positive=(field in ("nu", "theta") and not sub), real=True)


def jets(order: int = MAX_DERIVATIVE + 1) -> list[tuple[str, int, int]]:
    """All (field, nx, ny) with nx + ny <= order, in a fixed order."""
    return [(f, a, n - a) for f in FIELDS for n in range(order + 1) for a in range(n, -1, -1)]


def total_derivative(expr: sp.Expr, direction: str) -> sp.Expr:
    """Total derivative D_x or D_y of an expression in jet symbols (chain rule through nu)."""
    dx, dy = (1, 0) if direction == "x" else (0, 1)
    out = sp.Integer(0)
    for f, a, b in jets(MAX_DERIVATIVE + 1):
        s = jet(f, a, b)
        if expr.has(s):
            out += sp.diff(expr, s) * jet(f, a + dx, b + dy)
    return out


@dataclass(frozen=True)
class Constitutive:
    """Stress, heat flux and dissipation, Eqs. (4)-(6), in jet symbols."""

    P: sp.Matrix
    q: sp.Matrix
    chi: sp.Expr
    div_v: sp.Expr


@cache
def constitutive() -> Constitutive:
    """Eqs. (4)-(6): P_ij, q_i and chi with abstract transport functions."""
    n, th = jet("nu"), jet("theta")
    T = {k: f(n) for k, f in TRANSPORT.items()}
    grad_v = sp.Matrix([[jet("u", 1, 0), jet("u", 0, 1)], [jet("w", 1, 0), jet("w", 0, 1)]])  # [i, j] = d_j v_i
    div_v = grad_v.trace()
    e_ij = (grad_v + grad_v.T - div_v * sp.eye(2)) / 2
    P = (T["p"] * th - T["xi"] * sp.sqrt(th) * div_v) * sp.eye(2) - T["eta"] * sp.sqrt(th) * e_ij
    q = -T["kappa"] * sp.sqrt(th) * sp.Matrix([jet("theta", 1, 0), jet("theta", 0, 1)]) - T[
        "lambda"
    ] * th ** sp.Rational(3, 2) * sp.Matrix([jet("nu", 1, 0), jet("nu", 0, 1)])
    chi = (
        Delta
        / (4 * sp.sqrt(2 * sp.pi))
        * n**2
        * T["g"]
        * sp.sqrt(th)
        * (4 * th - 3 * sp.sqrt(sp.pi / 2) * sp.sqrt(th) * div_v)
    )
    return Constitutive(P=P, q=q, chi=chi, div_v=div_v)


@cache
def rhs() -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """d phi / dt of Eqs. (1)-(3), solved for the time derivatives, in the lab frame.

    (1) d_t nu = -v.grad nu - nu div v
    (2) d_t v_i = -v.grad v_i - (1/nu) d_j P_ij
    (3) d_t theta = -v.grad theta - (2/nu) (P:grad v + div q + chi)
    """
    c = constitutive()
    n = jet("nu")
    u, w = jet("u"), jet("w")

    def advect(f: str) -> sp.Expr:
        return u * jet(f, 1, 0) + w * jet(f, 0, 1)

    grad_v = sp.Matrix([[jet("u", 1, 0), jet("u", 0, 1)], [jet("w", 1, 0), jet("w", 0, 1)]])
    divP = [total_derivative(c.P[i, 0], "x") + total_derivative(c.P[i, 1], "y") for i in range(2)]
    P_grad_v = sum(c.P[i, j] * grad_v[i, j] for i in range(2) for j in range(2))
    div_q = total_derivative(c.q[0], "x") + total_derivative(c.q[1], "y")
    r_nu = -advect("nu") - n * c.div_v
    r_u = -advect("u") - divP[0] / n
    r_w = -advect("w") - divP[1] / n
    r_theta = -advect("theta") - 2 / n * (P_grad_v + div_q + c.chi)
    return r_nu, r_u, r_w, r_theta


def base_jets(frame: str = "sheared") -> dict[sp.Symbol, sp.Expr]:
    """Jet values of the homogeneous shear state phi_0 = (nu_0, eps y, 0, theta_0).

    In the lab frame u = eps y. In the sheared (Lees-Edwards) frame the advection eps y d_x
    is absorbed into d_t and into the time-dependent wavevector q(t) = (q_x, q_y - eps t q_x),
    so the base velocity enters only through its gradient d_y u = eps.
    """
    y = sp.Symbol("y", real=True)
    values = {jet(f, a, b): sp.Integer(0) for f, a, b in jets(MAX_DERIVATIVE + 1)}
    values[jet("nu")] = nu0
    values[jet("theta")] = theta0
    values[jet("u")] = eps * y if frame == "lab" else sp.Integer(0)
    values[jet("u", 0, 1)] = eps
    return values


def transport_symbol(name: str, order: int) -> sp.Symbol:
    """Symbol for the order-th nu-derivative of a Table 1 function at nu_0."""
    tex = {"eta": r"\eta", "kappa": r"\kappa", "lambda": r"\lambda", "xi": r"\xi"}.get(name, name)
    return sp.Symbol(tex + "_{" + str(order) + "}", real=True)


def at_base(expr: sp.Expr, frame: str = "sheared") -> sp.Expr:
    """Evaluate an expression in jet symbols at phi_0, naming f^(n)(nu_0) as f_n."""
    n = jet("nu")
    expr = sp.sympify(expr)
    reps = {}
    for name, f in TRANSPORT.items():
        for order in range(6, 0, -1):
            reps[sp.Derivative(f(n), (n, order))] = transport_symbol(name, order)
        reps[f(n)] = transport_symbol(name, 0)
    expr = expr.subs(reps)
    return expr.subs(base_jets(frame))


def transport_values(nu_value: sp.Expr, e_value: sp.Expr, order: int = 1) -> dict[sp.Symbol, sp.Expr]:
    """Values of the symbols f_n (n <= order) from Table 1 at (nu_value, e_value)."""
    x = sp.Dummy("x", positive=True)
    t = transport.table1(x, e_value)
    out = {}
    for name, expr in t.items():
        d = expr
        for k in range(order + 1):
            out[transport_symbol(name, k)] = d.subs(x, nu_value)
            d = sp.diff(d, x)
    return out
