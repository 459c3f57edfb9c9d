"""Numeric queries of the linear theory (generated/model.py): spectra, sigma(q), coefficient rows.

Same definitions as derive/coefficients.py (q_c = n pi with the largest sigma, D = -sigma''(q_c)/2),
evaluated in floats from the generated functions, for any (nu0, theta0).
"""

from __future__ import annotations

import math

import numpy as np

from shearband.generated import model

from .homogeneous import HomogeneousState, check_nu0, check_theta0

N_MODES = 8


def eigenvalues(state: HomogeneousState, kx: float, ky: float) -> np.ndarray:
    """Eigenvalues of L(k, eps) at wavevector (kx, ky), units of t, largest real part first."""
    L = np.array(model.operator(state.nu0, state.e, state.theta0, state.eps, kx, ky), dtype=complex)
    ev = np.linalg.eigvals(L)
    return ev[np.argsort(-ev.real, kind="stable")]


def sigma_asymptotic(nu0: float, theta0: float, q_xi: float, q_zeta: float) -> float:
    """O(eps^2) growth rate of the slow branch (units of tau) at scaled wavevector (q_xi, q_zeta).

    Layering modes (q_xi = 0): the top eigenvalue of the 2x2 reduced matrix M(q_zeta).
    Oblique modes: the rate of the single neutral (pressure-balanced) mode of L1.
    """
    check_nu0(nu0)
    check_theta0(theta0)
    if q_xi == 0.0:
        if q_zeta == 0.0:
            return 0.0
        M = np.array(model.reduced_layering(nu0, theta0, q_zeta), dtype=complex)
        return float(np.max(np.linalg.eigvals(M).real))
    return float(np.real(model.neutral_oblique_rate(nu0, theta0, q_xi, q_zeta)["sigma"]))


def coefficient_row(nu0: float, theta0: float = 1.0) -> dict[str, float]:
    """q_c, sigma_c, dsigma_dq and D at (nu0, theta0), from the generated slow-rate functions."""
    check_nu0(nu0)
    check_theta0(theta0)
    rates = [model.slow_rate(nu0, theta0, n * math.pi)["sigma"].real for n in range(1, N_MODES + 1)]
    n = 1 + int(np.argmax(rates))
    s = model.slow_rate(nu0, theta0, n * math.pi)
    return {
        "nu0": nu0,
        "theta0": theta0,
        "q_c": n * math.pi,
        "sigma_c": float(np.real(s["sigma"])),
        "dsigma_dq": float(np.real(s["dsigma"])),
        "D": float(-np.real(s["d2sigma"]) / 2),
    }
