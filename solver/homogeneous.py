"""The homogeneous shear state phi_0 at run time: validated parameters, e <-> theta_0.

The energy balance (see derive/homogeneous.py) reads
    1 - e^2 = sqrt(2 pi) eta(nu_0; e) eps^2 / (2 nu_0^2 g(nu_0) theta_0),
solved here for e by fixed-point iteration (a contraction: eta varies slowly with e).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from shearband.generated import model
from shearband.rundir.errors import ParameterError

NU_MAX = 0.7


def check_nu0(nu0: float) -> None:
    """0 < nu0 < 0.7, the validity range of g(nu), Eq. (7)."""
    if not (math.isfinite(nu0) and 0.0 < nu0 < NU_MAX):
        raise ParameterError(f"nu0 = {nu0} is outside the valid range 0 < nu0 < 0.7 (validity of g(nu), Eq. (7))")


def check_e(e: float) -> None:
    """0 < e <= 1."""
    if not (math.isfinite(e) and 0.0 < e <= 1.0):
        raise ParameterError(f"e = {e} is outside the valid range 0 < e <= 1")


def check_eps(eps: float) -> None:
    """eps > 0 (the dimensionless shear rate 2d/L)."""
    if not (math.isfinite(eps) and eps > 0.0):
        raise ParameterError(f"eps = {eps} is outside the valid range eps > 0")


def check_theta0(theta0: float) -> None:
    """theta0 > 0."""
    if not (math.isfinite(theta0) and theta0 > 0.0):
        raise ParameterError(f"theta0 = {theta0} is outside the valid range theta0 > 0")


def theta0_of_e(nu0: float, e: float, eps: float) -> float:
    """Steady temperature for (nu0, e, eps); e = 1 has none (theta0 diverges)."""
    check_nu0(nu0)
    check_e(e)
    check_eps(eps)
    if e == 1.0:
        raise ParameterError("e = 1 has no steady homogeneous shear state: choose 0 < e < 1 or give theta0")
    t = model.table1(nu0, e)
    return math.sqrt(2 * math.pi) * t["eta"] * eps**2 / (2 * (1 - e**2) * nu0**2 * t["g"])


def e_of_theta0(nu0: float, theta0: float, eps: float) -> float:
    """Restitution coefficient that makes theta0 steady at (nu0, eps)."""
    check_nu0(nu0)
    check_theta0(theta0)
    check_eps(eps)
    c = math.sqrt(2 * math.pi) * eps**2 / (2 * nu0**2 * model.table1(nu0, 1.0)["g"] * theta0)
    e = 1.0
    for _ in range(200):
        one_minus_e2 = c * model.table1(nu0, e)["eta"]
        if one_minus_e2 >= 1.0:
            raise ParameterError(
                f"theta0 = {theta0} is too small for eps = {eps} at nu0 = {nu0}: no e in (0, 1] balances the heating"
            )
        e_new = math.sqrt(1.0 - one_minus_e2)
        if abs(e_new - e) <= 1e-16:
            return e_new
        e = e_new
    return e


@dataclass(frozen=True)
class HomogeneousState:
    """phi_0 = (nu0, eps y, 0, theta0) with the restitution coefficient e that keeps it steady."""

    nu0: float
    eps: float
    theta0: float
    e: float


def resolve(nu0: float, eps: float, theta0: float | None = None, e: float | None = None) -> HomogeneousState:
    """Exactly one of theta0, e given; the other follows from the energy balance."""
    if (theta0 is None) == (e is None):
        raise ParameterError("give exactly one of theta0 and e (the other follows from the energy balance)")
    if theta0 is not None:
        return HomogeneousState(nu0, eps, theta0, e_of_theta0(nu0, theta0, eps))
    assert e is not None
    return HomogeneousState(nu0, eps, theta0_of_e(nu0, e, eps), e)
