"""Plain numpy reference of the scheme the generated kernels implement (tests and benchmarks use it).

Same equations, same stencils, same RK4, written the obvious way so that it can be read against the
paper: Eqs. (16)/(17) with the central differences of Eqs. (18)-(20) on the periodic grid, A[i, j] at
(xi, zeta) = (-1 + i h, -1 + j h), i along xi (axis 0), j along zeta (axis 1), h = 2 / N. The 1D
variant (dim = 1) drops the d_xi terms and treats each row as a zeta line.

    F(A) = sigma_c A + D1(tau) d_xi^2 A + D2(tau) d_xi d_zeta A + D d_zeta^2 A
           + beta_bar A |A|^2 [+ eps gamma_bar A |A|^4]

RK4 (classic): k1 = F(A, tau), k2 = F(A + dtau/2 k1, tau + dtau/2), k3 = F(A + dtau/2 k2, tau + dtau/2),
k4 = F(A + dtau k3, tau + dtau), A += dtau/6 (k1 + 2 k2 + 2 k3 + k4); D1, D2 are evaluated at each
stage's time by the closure `c.closure(tau) -> (D1, D2)`.
"""

from __future__ import annotations

import numpy as np

from .coefficients import Coefficients


def rhs(A: np.ndarray, c: Coefficients, D1: float, D2: float, h: float) -> np.ndarray:
    """F(A) on the periodic grid (a new array)."""
    A = np.asarray(A, dtype=np.complex128)
    zp, zm = np.roll(A, -1, axis=1), np.roll(A, 1, axis=1)  # A[i, j+1], A[i, j-1]
    F = c.sigma_c * A + c.D * (zp - 2 * A + zm) / h**2  # Eq. (20)
    if c.dim == 2:
        xp, xm = np.roll(A, -1, axis=0), np.roll(A, 1, axis=0)  # A[i+1, j], A[i-1, j]
        F += D1 * (xp - 2 * A + xm) / h**2  # Eq. (18)
        pp, pm = np.roll(zp, -1, axis=0), np.roll(zm, -1, axis=0)  # A[i+1, j+1], A[i+1, j-1]
        mp, mm = np.roll(zp, 1, axis=0), np.roll(zm, 1, axis=0)  # A[i-1, j+1], A[i-1, j-1]
        F += D2 * (pp - pm - mp + mm) / (4 * h**2)  # Eq. (19)
    s = (A * A.conj()).real
    F += c.beta_bar * A * s
    if c.model == "quintic":
        F += c.eps * c.gamma_bar * A * s**2
    return F


def rk4_step(A: np.ndarray, tau: float, dtau: float, c: Coefficients, h: float) -> np.ndarray:
    """One classic RK4 step from tau (a new array); D1, D2 from c.closure at each stage's time."""
    d12 = c.closure
    k1 = rhs(A, c, *d12(tau), h)
    k2 = rhs(A + 0.5 * dtau * k1, c, *d12(tau + 0.5 * dtau), h)
    k3 = rhs(A + 0.5 * dtau * k2, c, *d12(tau + 0.5 * dtau), h)
    k4 = rhs(A + dtau * k3, c, *d12(tau + dtau), h)
    return A + dtau / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def integrate(A: np.ndarray, tau0: float, dtau: float, nsteps: int, c: Coefficients, h: float) -> np.ndarray:
    """nsteps RK4 steps from tau0; step n starts at tau0 + n dtau (no accumulated time error)."""
    A = np.array(A, dtype=np.complex128)
    for n in range(nsteps):
        A = rk4_step(A, tau0 + n * dtau, dtau, c, h)
    return A
