"""The saturated 1D band: a steady x-independent solution of Eqs. (1)-(6) other than phi_0, by Newton's method.

With d_x = 0 and d_t = 0, Eq. (1) and the mean momentum give nu w = 0, so w = 0; Eq. (2) says P_xy is uniform and
P_yy = p(nu) theta is uniform; Eq. (3) balances shear heating, conduction and dissipation.  The band is sought
symmetric about y = 0: nu and theta even (cosine series), u' odd (sine series), on the 2/3-rule band m <= M of
hydro1d's N-point grid, with the mean density fixed at nu0.  The unknowns are the M cosine coefficients of nu,
the M + 1 of theta and the M sine coefficients of u'; the equations are the matching components of hydro1d's
right-hand side for u', w and theta (3M + 1 of each).  The start is the slow eigenmode of the band's mode m_b
(hydro1d.slow_eigenmode) with a density amplitude, so Newton's method lands on the branch that grows out of it
(phi_0 is a solution too: a start too small returns it; starts of 0.5-2 times the given amplitude are tried
until the residual is below tol times the linear rate scale and the amplitude is not zero).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import root

from shearband.rundir.errors import ParameterError

from .hydro1d import Hydro1D, Hydro1DParams

__all__ = ["steady_band"]


def _pack(model: Hydro1D, x: np.ndarray) -> np.ndarray:
    M = model.M
    c = np.zeros((4, M + 1), complex)
    c[0, 0] = model.nu0
    c[0, 1:] = x[:M]
    c[3, :] = x[M : 2 * M + 1]
    c[1, 1:] = -1j * x[2 * M + 1 :]  # 2 b sin(k y)
    return model.from_coeffs(c)


def _residual(model: Hydro1D, x: np.ndarray) -> np.ndarray:
    r = model.to_coeffs(model.rhs(_pack(model, x)))
    return np.concatenate([r[1, 1:].imag, r[2, 1:].imag, r[3, :].real])


def steady_band(
    nu0: float,
    eps: float,
    L: float,
    e: float | None = None,
    theta0: float | None = None,
    N: int = 32,
    mode: int = 1,
    amplitude: float = 0.02,
    tol: float = 1e-9,
) -> tuple[np.ndarray, dict]:
    """The steady band on a box of height L: fields (4, N) (nu, u', w, theta) on hydro1d's grid
    y_j = -L/2 + j L / N, and a record (residual, density amplitude, Newton iterations, the slow eigenvalue of
    mode ``mode`` at phi_0).  ``amplitude`` is the starting density coefficient of the slow eigenmode.
    Raises ParameterError if Newton's method does not converge or returns the homogeneous state."""
    model = Hydro1D(Hydro1DParams(nu0=nu0, eps=eps, e=e, theta0=None if e is not None else theta0, L=L, N=N,
                                  mode=mode))  # fmt: skip
    lam, v, _ = model.slow_eigenmode(mode)
    M = model.M
    scale = float(np.abs(model.to_coeffs(model.rhs(model.base_state() + model.mode_state([amplitude, 0, 0, 0], mode))))
                  .max())  # fmt: skip
    tried = []
    for a in (float(amplitude), *(f * float(amplitude) for f in (0.75, 1.5, 0.5, 2.0))):
        x0 = np.zeros(3 * M + 1)
        x0[M] = model.theta0
        x0[mode - 1] = a
        x0[M + mode] = (a * v[3]).real
        x0[2 * M + mode] = (1j * a * v[1]).real  # c_u = -i x
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # trial steps may leave theta > 0
            sol = root(lambda x: _residual(model, x), x0, method="hybr", options={"xtol": 1e-14, "maxfev": 20000})
            r = _residual(model, sol.x)
        res = float(np.abs(r).max()) if np.all(np.isfinite(r)) else float("inf")
        f = model.to_physical(_pack(model, sol.x))
        amp = float(np.abs(f[0] - nu0).max())
        tried.append((a, res, amp))
        if res <= tol * scale and amp > 1e-6:
            break
    else:
        shown = ", ".join(f"start {a:.3g}: residual {r:.2g}, amplitude {m:.2g}" for a, r, m in tried)
        raise ParameterError(f"steady band: Newton found no band ({shown})")
    S = _pack(model, sol.x)
    f = model.to_physical(S)
    amp = float(np.abs(f[0] - nu0).max())
    rec = {"N": N, "L": L, "mode": mode, "start_amplitude": a, "residual": res, "residual_scale": scale,
           "nfev": int(sol.nfev),
           "profile_amplitude": amp, "nu_min": float(f[0].min()), "nu_max": float(f[0].max()),
           "slow_eigenvalue": [float(lam.real), float(lam.imag)], "theta0": model.theta0, "e": model.e,
           "top_third_share": float(np.abs(sol.x[(2 * M) // 3 : M]).max() / max(np.abs(sol.x[:M]).max(), 1e-300))}
    return f, rec
