"""Numeric queries of the linear theory (generated/model.py): spectra, sigma(q), coefficient rows.

Same definitions as derive/coefficients.py (q_c = n pi with the largest sigma, D = -sigma''(q_c)/2),
evaluated in floats from the generated functions, for any (nu0, theta0).
"""

from __future__ import annotations

import json
import math

import numpy as np

from shearband.generated import model

from . import tables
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


def nonlinear_coefficients(nu0: float, theta0: float = 1.0, eps: float = 0.01) -> dict[str, object]:
    """c3, c5 (tau units), beta_bar = eps c3, gamma_bar = eps c5 and gap_ok at nu0 from generated/coefficients.json.

    Tabulated at theta0 = 1 in the paper's box. Between table rows (every 0.005) the values are interpolated
    with a 4-point Lagrange cubic in nu0, and `*_interpolation_error` is its difference from the 3-point
    quadratic through the nearest rows.
    """
    if abs(theta0 - 1.0) > 1e-12:
        return {"c3": None, "c5": None, "note": "c3, c5 are tabulated at theta0 = 1 only"}
    rows = json.loads(tables.COEFFICIENTS_JSON.read_text())["table"]
    nus = np.array([r["nu0"] for r in rows])
    exact = np.flatnonzero(np.abs(nus - nu0) < 1e-9)
    if exact.size:
        r = rows[int(exact[0])]
        out: dict[str, object] = {"c3": r["c3"], "c5": r["c5"], "gap_ok": r["gap_ok"]}
    elif not nus[0] <= nu0 <= nus[-1]:
        return {"c3": None, "c5": None, "note": f"c3, c5 are tabulated for {nus[0]:g} <= nu0 <= {nus[-1]:g}"}
    else:
        i = int(np.clip(np.searchsorted(nus, nu0) - 2, 0, len(nus) - 4))
        out = {}
        for key in ("c3", "c5"):
            y = np.array([rows[j][key] for j in range(i, i + 4)])
            x = nus[i : i + 4]
            cubic = float(np.polyval(np.polyfit(x, y, 3), nu0))
            near = np.argsort(np.abs(x - nu0))[:3]
            quad = float(np.polyval(np.polyfit(x[near], y[near], 2), nu0))
            out[key] = cubic
            out[f"{key}_interpolation_error"] = abs(cubic - quad)
        out["gap_ok"] = all(rows[j]["gap_ok"] for j in range(i, i + 4))
    out["eps"] = eps
    out["beta_bar"] = eps * float(out["c3"])  # type: ignore[arg-type]
    out["gamma_bar"] = eps * float(out["c5"])  # type: ignore[arg-type]
    return out
