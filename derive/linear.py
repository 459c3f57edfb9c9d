"""Linear theory of the homogeneous shear state in the sheared (Lees-Edwards) frame.

A disturbance phi - phi_0 = phi_hat(t) exp(i k(t).r) with k(t) = (k_x, k_y - eps t k_x)
obeys d phi_hat/dt = L(k(t), eps) phi_hat: :func:`operator` is L, a 4x4 matrix on
(nu, u, w, theta), in units of t.

Long-wave scaling of the paper (section "Weakly Nonlinear Analysis"): k = eps q with
q = (q_xi, q_zeta), tau = eps^2 t, and 1 - e^2 = O(eps^2) because theta_0 = O(1). Then

    L(eps q, eps) = eps L1(q) + eps^2 L2(q) + eps^3 L3(q) + O(eps^4),

L1 holds the acoustic terms and the shear coupling, L2 viscosity, conduction, shear heating
and dissipation. The slow (neutral) subspace is the kernel of L1; on it the O(eps^2) growth
rates, in units of tau, are the eigenvalues of the reduced matrix M(q) = Lk L2 R with
right kernel vectors R and left kernel vectors Lk normalised so that Lk R = 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from . import hydrodynamics as hd
from .hydrodynamics import Delta, eps, nu0, theta0

k_x, k_y = sp.symbols("k_x k_y", real=True)
q_xi, q_zeta = sp.symbols("q_xi q_zeta", real=True)
delta_bar = sp.Symbol(r"\bar{\Delta}", positive=True)
"""(1 - e^2) / eps^2, fixed by the energy balance of :mod:`homogeneous`."""


@cache
def operator() -> sp.Matrix:
    """L(k, eps): the Jacobian of Eqs. (1)-(3) at phi_0 on the mode exp(i k.r), sheared frame."""
    r = hd.rhs()
    L = sp.zeros(4, 4)
    for i in range(4):
        for f, a, b in hd.jets():
            s = hd.jet(f, a, b)
            if r[i].has(s):
                j = hd.FIELDS.index(f)
                L[i, j] += hd.at_base(sp.diff(r[i], s)) * (sp.I * k_x) ** a * (sp.I * k_y) ** b
    return L.applyfunc(sp.expand)


@cache
def long_wave_orders() -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """(L1, L2, L3) of L(eps q, eps) with 1 - e^2 = delta_bar eps^2 and transport values held fixed.

    Transport values depend on e = e(eps) only at relative O(eps^2), so the leading orders
    L1 and L2 are to be evaluated with Table 1 at e = 1 (where lambda vanishes).
    """
    L = operator().subs({k_x: eps * q_xi, k_y: eps * q_zeta, Delta: delta_bar * eps**2})
    L = L.applyfunc(sp.expand)
    orders = []
    for n in (1, 2, 3):
        orders.append(L.applyfunc(lambda x, n=n: x.coeff(eps, n)))
    rest = (L - sum((eps**n * m for n, m in zip((1, 2, 3), orders, strict=True)), sp.zeros(4, 4))).applyfunc(
        sp.expand
    )
    if rest.applyfunc(lambda x: x.subs(eps, 0)) != sp.zeros(4, 4) or any(
        sp.expand(x).coeff(eps, 0) != 0 for x in L
    ):
        raise RuntimeError("L(eps q, eps) is not of the form eps L1 + eps^2 L2 + eps^3 L3 + ...")
    return tuple(orders)  # type: ignore[return-value]


def delta_bar_value() -> sp.Expr:
    """delta_bar = (1 - e^2)/eps^2 from the energy balance, in transport symbols."""
    from .homogeneous import delta_of_theta0

    return sp.simplify(delta_of_theta0() / eps**2)


@dataclass(frozen=True)
class SlowSubspace:
    """Kernel of L1 for layering modes (q_xi = 0): right vectors R (4x2), left Lk (2x4), Lk R = 1."""

    R: sp.Matrix
    Lk: sp.Matrix


@cache
def slow_subspace_layering() -> SlowSubspace:
    """Right and left (adjoint) kernel of L1(0, q_zeta).

    R[:, 0] is the shear mode (pure u), R[:, 1] the pressure-balanced density-temperature
    mode (p_nu theta delta nu + p delta theta = 0); Lk is the dual basis, Lk R = 1.
    """
    L1 = long_wave_orders()[0].subs(q_xi, 0)
    right = L1.nullspace()
    left = L1.T.nullspace()
    if len(right) != 2 or len(left) != 2:
        raise RuntimeError("expected a two-dimensional neutral subspace for layering modes")
    u_mode = sp.Matrix([0, 1, 0, 0])
    th_mode = sp.Matrix([-hd.transport_symbol("p", 0), 0, 0, (theta0 * hd.transport_symbol("p", 1))])
    R = sp.Matrix.hstack(u_mode, th_mode)
    if (L1 * R).applyfunc(sp.simplify) != sp.zeros(4, 2):
        raise RuntimeError("R does not span the kernel of L1")
    Lraw = sp.Matrix.vstack(*[v.T for v in left])
    Lk = (Lraw * R).inv() * Lraw
    return SlowSubspace(R=R, Lk=Lk.applyfunc(sp.simplify))


@cache
def reduced_matrix_layering() -> sp.Matrix:
    """M(q_zeta) = Lk L2 R: the 2x2 slow dynamics at O(eps^2), in units of tau."""
    s = slow_subspace_layering()
    L2 = long_wave_orders()[1].subs(q_xi, 0)
    return (s.Lk * L2 * s.R).applyfunc(sp.simplify)


@cache
def slow_growth_rate() -> sp.Expr:
    """sigma(q_zeta): the larger slow eigenvalue of M(q_zeta), in units of tau.

    sigma = tr M / 2 + sqrt((tr M / 2)^2 - det M); the other root is the second slow branch.
    """
    M = reduced_matrix_layering()
    tr, det = sp.simplify(M.trace()), sp.simplify(M.det())
    return tr / 2 + sp.sqrt(tr**2 / 4 - det)


def leading_order_values(nu_value: sp.Expr, theta_value: sp.Expr) -> dict[sp.Symbol, sp.Expr]:
    """Substitutions for L1, L2 and M: Table 1 at e = 1, delta_bar from the energy balance."""
    tv = hd.transport_values(nu_value, sp.Integer(1), order=1)
    sub = {**tv, nu0: nu_value, theta0: theta_value}
    sub[delta_bar] = delta_bar_value().subs(sub)
    return sub


@cache
def neutral_oblique() -> tuple[sp.Matrix, sp.Matrix, sp.Expr]:
    """For q_xi != 0: the one-dimensional kernel of L1 (right r, left l) and its O(eps^2) rate l L2 r / l r.

    The shear mode leaves the kernel once q_xi != 0: L1 then has the root
    lambda1 ~ q_xi q_zeta / |q|^2 (units of eps, the frozen-wavevector shear-acoustic
    coupling), so only the pressure-balanced mode stays neutral.
    """
    L1, L2, _ = long_wave_orders()
    (r,) = L1.nullspace()
    (lt,) = L1.T.nullspace()
    rate = sp.simplify((lt.T * L2 * r)[0, 0] / (lt.T * r)[0, 0])
    return r, lt.T, rate
