"""Pseudo-spectral integrating-factor RK4 (Lawson IFRK4) for the hybrid TDGL equations (16)/(17).

On the periodic box [-1, 1)^2 (n_xi x n_zeta points, A[i, j] at xi = -1 + i h, zeta = -1 + j h, the grid
of the finite-difference kernels) the linear part of Eqs. (16)/(17) is diagonal in Fourier space: the
mode exp(i (k_xi xi + k_zeta zeta)), k = pi m, has the rate

    L_k(tau) = sigma_c - D1(tau) k_xi^2 - D2(tau) k_xi k_zeta - D k_zeta^2,

whose integral over a step is exact here:

    Lambda_k(t0, t1) = (sigma_c - D k_zeta^2)(t1 - t0) - k_xi^2 I1 - k_xi k_zeta I2,   I_m = int_t0^t1 D_m.

A per-mode closure (closure.per_mode, the adiabatic closure of derive/closure.py) replaces the D1, D2 terms
by its own xi-part of each mode's rate, and supplies its exact integral G_k(tau) = int_0^tau of it
(xi_cumulative_grid); then Lambda_k(t0, t1) = (sigma_c - D k_zeta^2)(t1 - t0) + G_k(t1) - G_k(t0), with
G at the end of a step kept for the start of the next.

The hybrid D1 = D1_0 a(tau), D2 = D2_0 a(tau) with ln a a cubic in tau (generated/hybrid.json) has no
closed-form integral (it is an incomplete integral of exp(cubic)); I1, I2 are computed by composite
Gauss-Legendre quadrature of the closure itself (solver/closure.py: GL_NODES nodes per panel <= GL_PANEL)
(a(tau) is entire and varies on the scale 0.01, so this is exact to round-off; a constant closure is
integrated exactly). The nonlinear part N(A) = A (beta_bar |A|^2 [+ eps gamma_bar |A|^4]) is evaluated
pointwise on the grid (no dealiasing: the solutions we compare are resolved, and aliasing errors fall
with the spectral truncation error).

Lawson's integrating-factor RK4 (v = exp(-Lambda(t_n, t)) hat A, classic RK4 on v), with E1 = exp(Lambda
over the first half step), E2 = exp(Lambda over the second half), E = E1 E2:

    k1 = F N(A_n)                     at t_n
    a  = E1 (hat A_n + dt/2 k1);      k2 = F N(a)   at t_n + dt/2
    b  = E1 hat A_n + dt/2 k2;        k3 = F N(b)   at t_n + dt/2
    c  = E hat A_n + dt E2 k3;        k4 = F N(c)   at t_n + dt
    hat A_{n+1} = E hat A_n + dt/6 (E k1 + 2 E2 (k2 + k3) + k4)

The linear part is exact for any dt (no diffusive step limit); the error is fourth order in dt from
the nonlinear coupling, and spectral in h. The mixed term uses k_xi k_zeta with the Nyquist
wavenumbers set to 0 (the odd-derivative convention), d_xi^2 and d_zeta^2 use the full k^2.

The nonlinear term is numpy, not a generated kernel: a step is 4 forward and 4 inverse 2D FFTs plus 4
pointwise evaluations of N, and the bench measures N as a small fraction of the step.
"""

from __future__ import annotations

import numpy as np

from shearband.rundir.errors import BlowUp

from .closure import _integrals
from .coefficients import Coefficients


def wavenumbers(n: int, length: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """(k, k_odd) of an n-point periodic axis of the given length; k_odd has the Nyquist entry zeroed."""
    k = 2 * np.pi * np.fft.fftfreq(n, d=length / n)
    k_odd = k.copy()
    if n % 2 == 0:
        k_odd[n // 2] = 0.0
    return k, k_odd


class IFRK4:
    """Lawson integrating-factor RK4, pseudo-spectral in space, for Eqs. (16)/(17) on the square of side `extent`.

    dim = 2: A of shape (n_xi, n_zeta); dim = 1: shape (rows, n_zeta), each row an independent zeta line
    (D1, D2 ignored), as the 1D kernels do. tau of step k is tau0 + k dtau.
    """

    def __init__(self, A: np.ndarray, dtau: float, c: Coefficients, tau0: float = 0.0, extent: float = 2.0):
        A = np.asarray(A, dtype=np.complex128)
        if A.ndim != 2:
            raise ValueError("A must be a 2D array")
        self.shape = A.shape
        self.dtau, self.tau0, self.step = float(dtau), float(tau0), 0
        self.c, self.extent = c, float(extent)
        self.dim = c.dim
        self.sigma_c, self.D, self.beta_bar = float(c.sigma_c), float(c.D), float(c.beta_bar)
        self.eg = c.quintic
        self.closure = c.closure
        nx, nz = A.shape
        kz, kz_odd = wavenumbers(nz, self.extent)
        self._base = (self.sigma_c - self.D * kz**2)[None, :] * np.ones((nx, 1))  # rate without D1, D2
        self.per_mode = self.dim == 2 and bool(getattr(self.closure, "per_mode", False))
        if self.dim == 2:
            kx, kx_odd = wavenumbers(nx, self.extent)
            self._kx2 = kx**2
            self._kxz = kx_odd[:, None] * kz_odd[None, :]
            self._k = (kx, kz)  # the per-mode closure's wavenumbers (the FFT's, Nyquist at -n/2)
        else:
            self._kx2 = self._kxz = None
        self._G: tuple[float, np.ndarray] | None = None  # (tau, G_k(tau)) of a per-mode closure
        self._axes = (0, 1) if self.dim == 2 else (1,)
        self.Ahat = np.fft.fftn(A, axes=self._axes)
        self._cache: tuple | None = None
        self._base_h: tuple | None = None
        self.nonlinear_seconds = 0.0

    @property
    def tau(self) -> float:
        return self.tau0 + self.step * self.dtau

    @property
    def A(self) -> np.ndarray:
        return np.fft.ifftn(self.Ahat, axes=self._axes)

    def _N(self, Ahat: np.ndarray) -> np.ndarray:
        a = np.fft.ifftn(Ahat, axes=self._axes)
        s = a.real * a.real + a.imag * a.imag
        g = self.beta_bar * s if self.eg == 0.0 else s * (self.beta_bar + self.eg * s)
        return np.fft.fftn(a * g, axes=self._axes)

    def rhs(self) -> np.ndarray:
        """F(A) at the current tau: the linear rates in Fourier space plus the pointwise nonlinearity."""
        rate = self._base
        if self.per_mode:
            rate = rate + self.closure.xi_rate_grid(*self._k, self.tau)
        elif self.dim == 2:
            d1, d2 = (float(x) for x in self.closure(self.tau))
            rate = rate - d1 * self._kx2[:, None] - d2 * self._kxz
        return np.fft.ifftn(rate * self.Ahat + self._N(self.Ahat), axes=self._axes)

    def _per_mode_factors(self, t: float, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """E1, E2, E from the per-mode closure's G_k at t, t + dt/2, t + dt (G at t from the last step if it ended
        there)."""
        if self._G is not None and self._G[0] == t:
            G0 = self._G[1]
            G1, G2 = self.closure.xi_cumulative_grid(*self._k, [t + 0.5 * dt, t + dt])
        else:
            G0, G1, G2 = self.closure.xi_cumulative_grid(*self._k, [t, t + 0.5 * dt, t + dt])
        self._G = (t + dt, G2)
        if self._base_h is None or self._base_h[0] != dt:
            self._base_h = (dt, np.exp(0.5 * dt * self._base))
        base = self._base_h[1]
        E1, E2 = base * np.exp(G1 - G0), base * np.exp(G2 - G1)
        return E1, E2, E1 * E2

    def _factors(self, t: float, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.per_mode:
            return self._per_mode_factors(t, dt)
        if self.dim == 2:
            (a1, a2), (b1, b2) = _integrals(self.closure, [(t, t + 0.5 * dt), (t + 0.5 * dt, t + dt)])
        else:
            a1 = a2 = b1 = b2 = 0.0
        key = (dt, a1, a2, b1, b2)
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        if self._base_h is None or self._base_h[0] != dt:
            self._base_h = (dt, np.exp(0.5 * dt * self._base))
        base = self._base_h[1]

        def factor(i1: float, i2: float) -> np.ndarray:
            if self.dim == 1 or (i1 == 0.0 and i2 == 0.0):
                return base
            f = base * np.exp(-self._kx2 * i1)[:, None]  # the D1 part is separable: one exp per row
            return f * np.exp(-self._kxz * i2) if i2 != 0.0 else f

        E1, E2 = factor(a1, a2), factor(b1, b2)
        out = (E1, E2, E1 * E2)
        self._cache = (key, out)
        return out

    def _step(self, u: np.ndarray, t: float, dt: float) -> np.ndarray:
        E1, E2, E = self._factors(t, dt)
        k1 = self._N(u)
        k2 = self._N(E1 * (u + 0.5 * dt * k1))
        k3 = self._N(E1 * u + 0.5 * dt * k2)
        k4 = self._N(E * u + dt * E2 * k3)
        return E * u + (dt / 6.0) * (E * k1 + 2.0 * E2 * (k2 + k3) + k4)

    def _check(self, u: np.ndarray) -> None:
        if not np.all(np.isfinite(u)):
            raise BlowUp(f"blow-up at tau = {self.tau:.6g}: the spectral field is not finite; reduce time.dtau",
                         step=self.step, time=self.tau)  # fmt: skip

    def advance(self, nsteps: int) -> None:
        """nsteps IFRK4 steps of dtau; BlowUp if the field stops being finite."""
        u = self.Ahat
        for _ in range(int(nsteps)):
            u = self._step(u, self.tau, self.dtau)
            self.step += 1
        self._check(u)
        self.Ahat = u

    def advance_graded(self, tau_end: float, dt_max: float, tau_ramp: float = 1.0, min_ratio: float = 0.01) -> int:
        """IFRK4 to tau_end with graded steps dt = dt_max * clip(tau / tau_ramp, min_ratio, 1), the last
        one shortened to land on tau_end; returns the number of steps.

        Why graded: the paper scenes start with short waves decaying at rates up to D k^2 ~ 10^3 and
        D1(tau) decaying on tau ~ 0.02; the linear part is integrated exactly, but the nonlinear products
        of those fast-decaying modes are not unless dt * rate <~ 1. At time tau only modes with rate
        <~ 1/tau are left, so dt proportional to tau keeps dt * rate bounded (the error then scales as
        dt_max^4, see bench/report.md); after tau_ramp the step is dt_max. self.tau is not used here:
        the time is tracked exactly in self.tau0 (self.step counts the steps)."""
        t = self.tau
        steps = 0
        u = self.Ahat
        while t < tau_end * (1 - 1e-14):
            dt = dt_max * min(1.0, max(min_ratio, t / tau_ramp))
            dt = min(dt, tau_end - t)
            u = self._step(u, t, dt)
            t += dt
            steps += 1
        self._check(u)
        self.Ahat = u
        self.tau0, self.step = tau_end, 0
        return steps


def evaluate_on_grid(Ahat: np.ndarray, n_xi: int, n_zeta: int) -> np.ndarray:
    """The trigonometric interpolant of a spectral field (coefficients from fftn on its own grid of
    [-1, 1)^2) evaluated on the n_xi x n_zeta grid of the same box (exact separable DFT; the Nyquist
    coefficient of an even axis is split evenly between +N/2 and -N/2 so the interpolant is symmetric)."""
    Nx, Nz = Ahat.shape
    c = Ahat / (Nx * Nz)

    def matrix(N: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        m = np.fft.fftfreq(N, d=1.0 / N)  # integer wavenumbers, -N/2 for the Nyquist one
        x = 2.0 * np.arange(n) / n  # xi + 1: the phase origin of the grid
        M = np.exp(1j * np.pi * np.outer(x, m))
        if N % 2 == 0:  # Nyquist: (e^{-i pi N/2 x} + e^{+i pi N/2 x}) / 2
            M[:, N // 2] = np.cos(np.pi * (N // 2) * x)
        return M, m

    Mx, _ = matrix(Nx, n_xi)
    Mz, _ = matrix(Nz, n_zeta)
    return Mx @ c @ Mz.T
