"""RK4 driver around the generated kernels: stage-time D1, D2, blow-up detection, the stability bound.

Linear stability of the scheme. On the periodic grid the mode exp(i(a i + b j)), a = 2 pi k / n_xi,
b = 2 pi l / n_zeta, is an eigenvector of the discretised linear part of Eqs. (16)/(17) (stencils
(18)-(20)), with the real eigenvalue

    lambda(a, b) = sigma_c - (4 D1 / h^2) sin^2(a/2) - (4 D / h^2) sin^2(b/2) - (D2 / h^2) sin(a) sin(b)

(the mixed stencil gives (2 cos(a+b) - 2 cos(a-b)) / (4 h^2) = -sin a sin b / h^2). Classic RK4 is
stable for real lambda dtau in [RK4_REAL_LIMIT, 0], RK4_REAL_LIMIT = -2.78529356..., the negative real
root of 1 + z + z^2/2 + z^3/6 + z^4/24 = 1. Linearising instead about the uniform steady state
|A|^2 = R (sigma_c + beta_bar R + eps gamma_bar R^2 = 0) replaces sigma_c by 2 R G'(R) on the amplitude
mode and by 0 on the phase mode (Coefficients.uniform_linear_rates). The bound is
dtau_max = |RK4_REAL_LIMIT| / |lambda_min|, lambda_min the most negative eigenvalue over all modes, both
linearisations and every stage time of the run (D1, D2 depend on tau).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shearband.rundir.errors import BlowUp

from . import kernels
from .coefficients import Coefficients

RK4_REAL_LIMIT = float(min(r.real for r in np.roots([1 / 24, 1 / 6, 1 / 2, 1]) if abs(r.imag) < 1e-12))
STAGE_OFFSETS = np.array([0.0, 0.5, 0.5, 1.0])


class StabilityError(ValueError):
    """dtau above the linear RK4 stability bound (pass force=True / --force to run anyway)."""


def _diffusion_min(nx: int, nz: int, h: float, D: float, D1: np.ndarray, D2: np.ndarray) -> np.ndarray:
    """min over grid modes of the diffusive eigenvalue (without sigma), for each (D1, D2) pair."""
    a = 2 * np.pi * np.arange(nx) / nx
    b = 2 * np.pi * np.arange(nz) / nz
    sa2, sb2 = np.sin(a / 2) ** 2, np.sin(b / 2) ** 2
    sa, sb = np.sin(a), np.sin(b)
    D1, D2 = np.asarray(D1, float), np.asarray(D2, float)
    out = np.empty(len(D1))
    base = 4 * D * sb2[None, :]
    step = max(1, 2_000_000 // (nx * nz))
    for k0 in range(0, len(D1), step):  # chunks of samples, broadcast over the modes
        d1, d2 = D1[k0 : k0 + step, None, None], D2[k0 : k0 + step, None, None]
        lam = -(4 * d1 * sa2[None, :, None] + base[None] + d2 * (sa[:, None] * sb[None, :])[None]) / h**2
        out[k0 : k0 + step] = lam.reshape(len(lam), -1).min(axis=1)
    return out


def _hull_vertices(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the vertices of the convex hull of the points (x, y) (Andrew's monotone chain),
    the first index of each distinct point; a single point or a segment gives its end points."""
    pts, first = np.unique(np.stack([x, y], axis=1), axis=0, return_index=True)
    if len(pts) <= 2:
        return np.sort(first)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[int] = []
    upper: list[int] = []
    for i in range(len(pts)):
        while len(lower) >= 2 and cross(pts[lower[-2]], pts[lower[-1]], pts[i]) <= 0:
            lower.pop()
        lower.append(i)
    for i in reversed(range(len(pts))):
        while len(upper) >= 2 and cross(pts[upper[-2]], pts[upper[-1]], pts[i]) <= 0:
            upper.pop()
        upper.append(i)
    verts = sorted(set(lower[:-1] + upper[:-1]))
    return np.sort(first[verts])


def _diffusion_max(nx: int, nz: int, h: float, D: float, d1: float, d2: float) -> float:
    a = 2 * np.pi * np.arange(nx) / nx
    b = 2 * np.pi * np.arange(nz) / nz
    lam = -(4 * d1 * np.sin(a / 2)[:, None] ** 2 + 4 * D * np.sin(b / 2)[None, :] ** 2) / h**2
    lam -= d2 * np.sin(a)[:, None] * np.sin(b)[None, :] / h**2
    return float(lam.max())


@dataclass(frozen=True)
class StabilityReport:
    lambda_min: float  # most negative eigenvalue (units 1/tau)
    tau_at: float  # stage time where it occurs
    dtau_max: float  # |RK4_REAL_LIMIT| / |lambda_min|
    dtau: float
    lambda_max: float  # most positive eigenvalue over the sampled times (growth; > 0 if sigma_c > 0)
    well_posed: bool  # D1 >= 0, D >= 0, D1 D >= D2^2 / 4 at every sampled time
    samples: int

    @property
    def ok(self) -> bool:
        return self.dtau <= self.dtau_max

    def as_dict(self) -> dict:
        return {
            "rk4_real_axis_limit": RK4_REAL_LIMIT,
            "lambda_min": self.lambda_min,
            "tau_of_lambda_min": self.tau_at,
            "dtau_max": self.dtau_max,
            "dtau": self.dtau,
            "lambda_min_dtau": self.lambda_min * self.dtau,
            "lambda_max": self.lambda_max,
            "diffusion_tensor_psd": self.well_posed,
            "tau_samples": self.samples,
        }


def stability(
    shape: tuple[int, int],
    h: float,
    dtau: float,
    tau_end: float,
    c: Coefficients,
    max_samples: int = 2001,
    dense_steps: int = 2000,
) -> StabilityReport:
    """The linear RK4 bound over the stage times of [0, tau_end]: every stage time of the first
    dense_steps steps, and max_samples evenly spaced times over the whole run."""
    nx, nz = shape if c.dim == 2 else (1, shape[1])
    nsteps = max(1, int(math.ceil(tau_end / dtau - 1e-9)))
    # every stage time of the first dense_steps steps (where the hybrid D1, D2 change fastest), then an even
    # sampling of the whole run
    dense = min(nsteps, dense_steps)
    taus = np.unique(
        np.concatenate(
            [np.arange(dense + 1) * dtau, (np.arange(dense) + 0.5) * dtau, np.linspace(0.0, tau_end, max_samples)]
        )
    )
    D1, D2 = c.closure.values(taus)
    if c.dim == 1:
        D1, D2 = np.zeros_like(taus), np.zeros_like(taus)
    # Over the modes, the diffusive eigenvalue is affine in (D1, D2): its minimum is concave and its
    # maximum convex in (D1, D2), so both extremes over the sampled times sit at vertices of the convex
    # hull of the sampled (D1, D2) points. Only those are evaluated (exact, and fast for any closure).
    hull = _hull_vertices(D1, D2)
    diff_h = _diffusion_min(nx, nz, h, c.D, D1[hull], D2[hull])
    diff = np.full(len(taus), np.inf)
    diff[hull] = diff_h
    lam = diff + min(c.uniform_linear_rates())
    k = int(np.argmin(lam))
    lam_min = float(lam[k])
    dmax = math.inf if lam_min >= 0 else abs(RK4_REAL_LIMIT) / abs(lam_min)
    psd = bool(np.all(D1 >= 0) and c.D >= 0 and np.all(D1 * c.D >= D2**2 / 4 - 1e-15))
    lam_max = c.sigma_c + max(_diffusion_max(nx, nz, h, c.D, float(D1[i]), float(D2[i])) for i in hull)
    return StabilityReport(lam_min, float(taus[k]), dmax, dtau, lam_max, psd, len(taus))


class Stepper:
    """Classic RK4 with the fused generated kernels; A advanced in place, four arrays in all.

    tau of step k is tau0 + k dtau exactly (no accumulated time error); D1, D2 are taken from the closure
    at the stage times tau_k, tau_k + dtau/2 (stages 2 and 3), tau_k + dtau.
    """

    def __init__(
        self,
        A: np.ndarray,
        dtau: float,
        h: float,
        c: Coefficients,
        runaway: float = 1e6,
        tau0: float = 0.0,
        which: str | None = None,
    ):
        self.A = np.ascontiguousarray(A, dtype=np.complex128).copy()
        if self.A.ndim != 2 or self.A.shape[1] < 3:
            raise ValueError("A must be a 2D array with at least 3 points along zeta")
        self._work = [np.zeros_like(self.A) for _ in range(3)]
        self.dtau, self.h, self.tau0 = float(dtau), float(h), float(tau0)
        self.c = c
        self.variant = kernels.variant(c.model, c.dim)
        self.module = kernels.module(which)
        self._rk4 = self.module.RK4[self.variant]
        self._rhs = self.module.RHS[self.variant]
        self.runaway = float(runaway)
        self.step = 0

    @property
    def dim(self) -> int:
        return self.c.dim

    @property
    def tau(self) -> float:
        return self.tau0 + self.step * self.dtau

    def _args(self) -> tuple[float, float]:
        """(beta_bar, gamma_bar) as the kernel takes them; gamma_bar = 0 for Eq. (16)."""
        return self.c.beta_bar, (self.c.gamma_bar if self.c.model == "quintic" else 0.0)

    def _tables(self, nsteps: int) -> tuple[np.ndarray, np.ndarray]:
        k = self.step + np.arange(nsteps)[:, None]
        taus = self.tau0 + (k + STAGE_OFFSETS[None, :]) * self.dtau
        if self.dim == 1:
            z = np.zeros_like(taus)
            return z, z
        d1, d2 = self.c.closure.values(taus)
        return np.ascontiguousarray(d1, dtype=float), np.ascontiguousarray(d2, dtype=float)

    def advance(self, nsteps: int) -> None:
        """nsteps RK4 steps; BlowUp (A keeps the offending step) on NaN, Inf or |Re A|, |Im A| > runaway."""
        if nsteps <= 0:
            return
        d1, d2 = self._tables(nsteps)
        U1, U2, C = self._work
        beta, gamma = self._args()
        done, blown = self._rk4(
            self.A, U1, U2, C, self.dtau, self.c.sigma_c, self.c.D, d1, d2, beta, gamma, self.c.eps, self.h,
            self.runaway,
        )  # fmt: skip
        self.step += done
        if blown:
            what = "NaN/Inf" if not np.all(np.isfinite(self.A)) else f"|A| above the runaway threshold {self.runaway:g}"
            raise BlowUp(
                f"blow-up at step {self.step} (tau = {self.tau:.6g}): {what}; reduce time.dtau (see the stability"
                " bound in summary.json) or check the coefficients",
                step=self.step,
                time=self.tau,
            )

    def rhs(self, A: np.ndarray | None = None, tau: float | None = None) -> np.ndarray:
        """F(A) at time tau (defaults: the current state and time)."""
        A = self.A if A is None else np.ascontiguousarray(A, dtype=np.complex128)
        tau = self.tau if tau is None else tau
        d1, d2 = (0.0, 0.0) if self.dim == 1 else (float(x) for x in self.c.closure(tau))
        out = np.empty_like(A)
        beta, gamma = self._args()
        self._rhs(A, out, self.c.sigma_c, self.c.D, d1, d2, beta, gamma, self.c.eps, self.h)
        return out

    def reduce_to_1d(self) -> None:
        """Continue as the 1D (zeta-only) equation on the xi-mean of A, shape (1, n_zeta); irreversible.

        Exact when D1 = D2 = 0 and A does not depend on xi (the 2D kernel then advances every row as the
        1D equation); the runner decides when both hold to its tolerance."""
        if self.dim == 1:
            return
        self.A = np.ascontiguousarray(self.A.mean(axis=0, keepdims=True))
        self._work = [np.zeros_like(self.A) for _ in range(3)]
        self.c = self.c.with_dim(1)
        self.variant = kernels.variant(self.c.model, 1)
        self._rk4 = self.module.RK4[self.variant]
        self._rhs = self.module.RHS[self.variant]

    def steady_ratio(self) -> float:
        """max |dA/dtau| / max |A| (0 for A = 0)."""
        amax = float(np.abs(self.A).max())
        if amax == 0.0:
            return 0.0
        return float(np.abs(self.rhs()).max()) / amax
