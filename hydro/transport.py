"""Table 1, Eq. (7) and the energy balance of the homogeneous shear state, shared by hydro1d and hydro2d.

Plain numpy, written from the paper (Saitoh & Hayakawa, "Basic Equations").  The homogeneous state
phi_0 = (nu0, u = eps*y, w = 0, theta0) is steady when shear heating balances dissipation, Eqs. (3)-(6) with
div v = 0, d_y u = eps:  eta(nu0, e) theta0^(1/2) eps^2 / 2 = chi(phi_0), i.e.

    eta(nu0, e) eps^2 / 2 = (1 - e^2) nu0^2 g(nu0) theta0 / sqrt(2 pi).

Given theta0 it is solved for delta = 1 - e (to full relative precision, since e is close to 1 when eps is
small); given e it is solved for theta0.
"""

from __future__ import annotations

import math

import numpy as np

from shearband.rundir.errors import ParameterError

__all__ = [
    "NU_MAX",
    "balance_delta",
    "d_nu2g",
    "g_radial",
    "theta0_from_e",
    "transport",
    "transport_derivatives",
    "unphysical",
]

NU_MAX = 0.7  # validity limit of g(nu), stated under Eq. (7)
SQ2PI = math.sqrt(2.0 * math.pi)
SQPI2 = math.sqrt(math.pi / 2.0)
TRANSPORT_NAMES = ("g", "p", "xi", "eta", "kappa", "lambda")


def unphysical(nu: np.ndarray, th: np.ndarray, nu_limit: float = NU_MAX) -> str:
    """Why fields lie outside the model ('' if they do not): non-finite, theta or nu <= 0, nu at its limit."""
    if not (np.all(np.isfinite(nu)) and np.all(np.isfinite(th))):
        return "non-finite field values"
    parts = []
    if th.min() <= 0.0:
        parts.append(f"theta reached {th.min():.3g} <= 0")
    if nu.min() <= 0.0:
        parts.append(f"nu reached {nu.min():.3g} <= 0")
    if nu.max() >= nu_limit:
        what = "validity limit of g(nu), Eq. (7)" if nu_limit == NU_MAX else "nu_limit"
        parts.append(f"nu reached {nu.max():.4g} >= {nu_limit:g} ({what})")
    return ", ".join(parts)


def g_radial(nu: np.ndarray | float) -> np.ndarray | float:
    """Radial distribution function at contact, Eq. (7): g = (1 - 7 nu/16) / (1 - nu)^2, nu < 0.7."""
    return (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2


def d_nu2g(nu: np.ndarray | float) -> np.ndarray | float:
    """d(nu^2 g)/d nu, differentiated by hand from Eq. (7)."""
    a = 1.0 - 7.0 * nu / 16.0
    return (2.0 * nu * a - 7.0 * nu**2 / 16.0) / (1.0 - nu) ** 2 + 2.0 * nu**2 * a / (1.0 - nu) ** 3


def transport(nu: np.ndarray | float, e: float, one_minus_e: float | None = None) -> dict:
    """Table 1: p, xi, eta, kappa, lambda (and g) at area fraction ``nu`` and restitution ``e``.

    ``one_minus_e`` may be passed to carry 1 - e at full relative precision (it only enters lambda).
    All entries are rational in nu, so complex ``nu`` gives complex-step derivatives.
    """
    d = (1.0 - e) if one_minus_e is None else one_minus_e
    g = g_radial(nu)
    nu2g = nu * nu * g
    p = 0.5 * nu * (1.0 + (1.0 + e) * nu * g)
    xi = (1.0 + e) * nu2g / SQ2PI
    eta = SQPI2 * (
        1.0 / (g * (7.0 - 3.0 * e))
        + (1.0 + e) * (3.0 * e + 1.0) * nu / (4.0 * (7.0 - 3.0 * e))
        + ((1.0 + e) * (3.0 * e - 1.0) / (8.0 * (7.0 - 3.0 * e)) + 1.0 / math.pi) * (1.0 + e) * nu2g
    )
    kappa = SQ2PI * (
        1.0 / (g * (1.0 + e) * (19.0 - 15.0 * e))
        + 3.0 * (2.0 * e * e + e + 1.0) * nu / (8.0 * (19.0 - 15.0 * e))
        + (9.0 * (1.0 + e) * (2.0 * e - 1.0) / (32.0 * (19.0 - 15.0 * e)) + 1.0 / (4.0 * math.pi)) * (1.0 + e) * nu2g
    )
    lam = -SQPI2 * 3.0 * e * d / (16.0 * (19.0 - 15.0 * e)) * (4.0 / (nu * g) + 3.0 * (1.0 + e)) * d_nu2g(nu)
    return {"g": g, "p": p, "xi": xi, "eta": eta, "kappa": kappa, "lambda": lam}


def transport_derivatives(nu: float, e: float, one_minus_e: float | None = None) -> dict:
    """d/dnu of every entry of ``transport`` (and of nu^2 g as "nu2g") at a real nu, by complex step (exact to
    round-off: the Table 1 functions are rational in nu)."""
    h = 1e-30
    z = complex(nu, h)
    tr = transport(z, e, one_minus_e)
    out = {k: float(v.imag / h) for k, v in tr.items()}
    out["nu2g"] = float(d_nu2g(nu))
    return out


def theta0_from_e(nu0: float, eps: float, e: float | None = None, delta: float | None = None) -> float:
    """theta0 = sqrt(pi/2) eta eps^2 / ((1 - e^2) nu0^2 g); give e or delta = 1 - e."""
    if delta is None:
        delta = 1.0 - e
    e = 1.0 - delta
    tr = transport(nu0, e, delta)
    return SQPI2 * tr["eta"] * eps**2 / (delta * (2.0 - delta) * nu0**2 * tr["g"])


def _balance(nu0: float, theta0: float, eps: float, delta: float) -> float:
    """(1 - e^2) nu0^2 g theta0 / sqrt(2 pi) - eta eps^2 / 2, divided by the shear heating."""
    e = 1.0 - delta
    tr = transport(nu0, e, delta)
    heat = tr["eta"] * eps**2 / 2.0
    return (delta * (2.0 - delta) * nu0**2 * tr["g"] * theta0 / SQ2PI - heat) / heat


def balance_delta(nu0: float, theta0: float, eps: float) -> float:
    """Solve the energy balance for delta = 1 - e in (0, 1) by bisection (to full relative precision)."""
    lo, hi = 0.0, 1.0  # f(0) = -1 < 0 (elastic: no dissipation); need f(1) > 0 (e = 0)
    if _balance(nu0, theta0, eps, hi) <= 0.0:
        raise ParameterError(
            f"theta0={theta0:g}: no restitution coefficient e in (0,1) balances shear heating at nu0={nu0:g}, "
            f"eps={eps:g} (theta0 must exceed {theta0_from_e(nu0, eps, delta=1.0):.6g})"
        )
    for _ in range(2000):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if _balance(nu0, theta0, eps, mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return hi


def resolve_balance(nu0: float, eps: float, theta0: float | None, e: float | None) -> tuple[float, float]:
    """(delta = 1 - e, theta0) of the steady homogeneous state from one of theta0 or e (neither: theta0 = 1).

    Given theta0, delta is solved and theta0 re-derived from the rounded delta, so that phi_0 is steady to
    round-off (it reproduces the requested theta0 to ~1e-15 relative)."""
    if e is not None:
        delta = 1.0 - float(e)
    else:
        delta = balance_delta(nu0, 1.0 if theta0 is None else float(theta0), eps)
    return delta, theta0_from_e(nu0, eps, delta=delta)


def finite_real(name: str, v: object) -> float:
    """``float(v)`` if v is a finite real number, else ParameterError naming the parameter."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v):
        raise ParameterError(f"{name}={v!r}: must be a finite real number")
    return float(v)


def integer(name: str, v: object, lo: int, hi: int) -> int:
    """``int(v)`` if v is an integer in [lo, hi], else ParameterError naming the parameter and the range."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
        raise ParameterError(f"{name}={v!r}: must be an integer in [{lo}, {hi}]")
    return int(v)
