"""Direct numerical simulation of the full 1D (layering) hydrodynamics of Saitoh & Hayakawa, Eqs. (1)-(6).

Independent of ``derive/``: plain numpy, written from the paper (Eqs. (1)-(6), Table 1, Eq. (7)) only.
It is the direct-simulation check of the weakly nonlinear coefficients.

Model
-----
Units: mass m, length d, time 2d/U; ``eps`` is the dimensionless shear rate.  Fields depend on (y, t)
only (x-independent, "layering" disturbances)::

    nu(y, t),  u(y, t) = eps*y + u'(y, t),  w(y, t),  theta(y, t),     u', nu, w, theta periodic in y,

on the box y in [-L/2, L/2) (default L = 2/eps, so zeta = eps*y in [-1, 1)).  For x-independent fields
the Lees-Edwards (sheared) frame is the lab frame, and the base flow only enters through
d_y u = eps + d_y u'.  With d_x = 0, Eqs. (1)-(6) read (component order (nu, u', w, theta))::

    d_t nu     = - d_y (nu w)                                              (conservative: mass exact)
    d_t u'     = - w (eps + d_y u') - d_y P_xy / nu
    d_t w      = - w d_y w          - d_y P_yy / nu
    d_t theta  = - w d_y theta + (2/nu) [ - P_xy d_y u - P_yy d_y w - d_y q_y - chi ]

    P_xy = - eta theta^(1/2) d_y u / 2                 (e_xy = d_y u / 2)
    P_yy = p theta - (xi + eta/2) theta^(1/2) d_y w    (e_yy = d_y w / 2)
    q_y  = - kappa theta^(1/2) d_y theta - lambda theta^(3/2) d_y nu
    chi  = (1 - e^2)/(4 sqrt(2 pi)) nu^2 g theta^(1/2) [4 theta - 3 sqrt(pi/2) theta^(1/2) d_y w]

with p, xi, eta, kappa, lambda of Table 1 and g of Eq. (7) (hydro/transport.py, shared with hydro2d, which
also holds the energy balance of the homogeneous state phi_0 = (nu0, 0, 0, theta0), i.e. u = eps*y).

Numerics
--------
* Pseudo-spectral in y.  The state is stored as real-FFT coefficients of the four fields restricted to
  the 2/3-rule band |m| <= M = (N - 1) // 3 (the top third and the Nyquist mode are kept at zero).
  Derivatives are exact in spectral space; the non-polynomial nonlinearities (theta^(1/2), g(nu), 1/nu)
  are evaluated pointwise on the N-point grid and the right-hand side is truncated back to the band.
  (For non-polynomial terms the 2/3 rule does not remove aliasing exactly; for the smooth, long-wave
  solutions studied here the aliased tail is below round-off, see the N -> 2N convergence test.)
* The mean density is the k = 0 coefficient of nu; its right-hand side is - i*0*FFT(nu w) = 0 exactly, so
  the total mass is conserved bit for bit.
* Time stepping, two choices (``stepper``):
  - "rk4" (default): classical explicit RK4.  At k = O(eps) the fastest rates are the sound modes,
    |lambda| ~ c k_max, then the viscous / conductive ones ~ eta k_max^2 / nu (k_max = 2 pi M / L); RK4 with
    dt = cfl * 2.5 / max|lambda| (its stability region reaches ~2.8 on the imaginary and the negative real
    axis) is stable, and the slow O(eps^2) dynamics carries a relative error O((sigma dt)^4).  Right for
    the paper's box L = 2/eps, where the slow rates are ~1e-3 and max|lambda| ~ 0.05-0.25.
  - "etdrk4": exponential RK4 (Cox & Matthews 2002) with the exact propagator of the 4x4 linearisation at
    phi_0 of every retained mode (phi-functions from one exponential of an augmented matrix, so exact
    also for the singular k = 0 block).  For long boxes (L ~ 1e3-1e4, where the layering mode is unstable)
    the growth rates are ~1e-8 against sound rates ~1e-2: RK4 would need ~1e8 steps.  The sound is then
    integrated exactly and dt is limited by max|Re lambda| and by the nonlinearity.  Because the linear
    part is that of phi_0, a strongly nonlinear state makes part of the sound stiffness explicit again;
    by default (``adaptive``) the step is controlled by step doubling.  (A fixed large step produced a
    spurious drifting layer in a saturation run, which the adaptive run does not show.)
  Both are fourth order (tests measure the order).  max|lambda| is taken from the numerical 4x4
  linearisation over all retained modes.

Conventions of the outputs
--------------------------
Fourier coefficients are taken about the box centre: f(y) = sum_m c_m exp(i k_m y), k_m = 2 pi m / L,
so a single mode reads f = f_0 + c_m exp(i k_m y) + c.c. = f_0 + 2 |c_m| cos(k_m y + arg c_m).
``Result.amplitude("nu", m)`` is c_m of nu(y, t); ``Result.mean_u`` and ``Result.mean_theta`` are c_0 of
u' and theta.  The eigenvector used by ``eigen`` seeding is normalised so that its density component is 1
(so the seed amplitude is the density coefficient c_m).

Public API: ``Hydro1DParams`` (``validate()`` raises ``shearband.rundir.errors.ParameterError``, a
``ValueError``), ``simulate(params, progress) -> Result`` (raises ``shearband.rundir.errors.BlowUp`` with the
partial Result in ``.partial``), ``Hydro1D`` (the model: ``rhs``, ``linear_matrix``, ``eigen``,
``slow_eigenmode``, ``slow_projector``), and the transport / energy-balance helpers of hydro/transport.py.
``add_hydro1d_arguments`` / ``main_hydro1d`` serve the CLI.
"""

from __future__ import annotations

import argparse
import json
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TextIO

import numpy as np

from shearband.rundir.errors import BlowUp, ParameterError

from .transport import (
    NU_MAX,
    SQ2PI,
    SQPI2,
    balance_delta,
    d_nu2g,
    finite_real,
    g_radial,
    integer,
    resolve_balance,
    theta0_from_e,
    transport,
    unphysical,
)

__all__ = [
    "FIELDS",
    "Hydro1D",
    "Hydro1DParams",
    "Result",
    "add_hydro1d_arguments",
    "balance_delta",
    "d_nu2g",
    "g_radial",
    "main_hydro1d",
    "simulate",
    "theta0_from_e",
    "transport",
]

FIELDS = ("nu", "u", "w", "theta")
_FIELD_INDEX = {name: i for i, name in enumerate(FIELDS)}
MAX_N = 2**16  # grid points
MAX_LENGTH = 1.0e9  # box length in units of d
MAX_STEPS = 10**9  # t_end / dt
MAX_OUTPUTS = 10**6  # t_end / output_every


# ----------------------------------------------------------------------------------------------------
# Parameters and result
# ----------------------------------------------------------------------------------------------------
@dataclass
class Hydro1DParams:
    """Parameters of a run.  Either ``theta0`` or ``e`` (if neither: theta0 = 1).

    nu0          mean area fraction, 0 < nu0 < 0.7
    eps          shear rate (units (2d/U)^-1), 0 < eps <= 1
    theta0 / e   homogeneous temperature (<= 1e6) / restitution coefficient (the other follows from the balance)
    L            box length in units of d (default 2/eps, so zeta = eps*y in [-1, 1)), at most 1e9
    N            grid points (even, 8..2^16); modes |m| <= (N-1)//3 are retained (2/3 rule)
    dt           time step (None: automatic, see ``stepper``); reduced so that an integer number of steps
                 fills every output interval; at most 1e9 steps (t_end / dt)
    cfl          safety factor for the automatic dt (0 < cfl <= 1)
    stepper      "rk4": classical RK4, automatic dt = cfl * 2.5 / max|lambda| (stability of the sound modes);
                 "etdrk4": exponential RK4 (Cox & Matthews 2002) with the exact 4x4 linear propagator of
                 every retained mode at phi_0, automatic dt = cfl * 2.5 / max|Re lambda| (the sound
                 oscillation is integrated exactly; for the slow, O(eps^2) dynamics near phi_0)
    adaptive     (None: True for etdrk4, False for rk4) step-doubling control of the step (halving /
                 doubling between dt and dt/2^12) with local
                 error, relative to max|state - phi_0|, below ``tol``, checked every ``error_check_steps``
                 steps;
                 a step that leaves the physical domain is retried from the last check with half the step.
                 Needed for etdrk4 once the disturbance is strongly nonlinear (the linear propagator is that
                 of phi_0; the rest of the sound stiffness is explicit): a fixed large etdrk4 step produced
                 a spurious drifting state in a saturation run that the adaptive step does not reproduce
    t_end        final time (units 2d/U)
    mode         Fourier mode m of the initial disturbance and of the recorded amplitude
    init_field   "eigen" (slow eigenmode with the largest real part, density component = amplitude),
                 or one of "nu", "u", "w", "theta" (coefficient c_m of that field = amplitude)
    amplitude    complex amplitude of the disturbance (about the box centre, see module doc)
    initial      optional array (4, N) of the full initial fields (nu, u', w, theta) on the grid
                 y_j = -L/2 + j L/N; projected on the retained band; the disturbance is added on top
    output_every output cadence in time units (None: about 200 outputs); always includes t = 0, t_end; at
                 most 1e6 outputs
    nu_limit     the run stops (BlowUp) when nu reaches this value; default 0.7, the validity limit of
                 g(nu) stated under Eq. (7).  Values in (0.7, 1) continue BEYOND the stated validity of the
                 model (for exploration only; flagged in Result.info["beyond_validity"])
    store_fields also keep the physical fields at every output (Result.fields)
    resolution_tol  blow-up if the top retained third of the spectrum carries more than this fraction
                 of the amplitude of the largest non-mean mode (under-resolution); None disables
    """

    nu0: float
    eps: float = 0.01
    theta0: float | None = None
    e: float | None = None
    L: float | None = None
    N: int = 32
    dt: float | None = None
    cfl: float = 0.5
    stepper: str = "rk4"
    adaptive: bool | None = None
    tol: float = 1e-8
    error_check_steps: int = 10
    t_end: float = 1.0e4
    mode: int = 1
    init_field: str = "eigen"
    amplitude: complex = 1.0e-4
    initial: np.ndarray | None = field(default=None, repr=False)
    output_every: float | None = None
    nu_limit: float = NU_MAX
    store_fields: bool = False
    resolution_tol: float | None = 1.0e-3

    def validate(self) -> Hydro1DParams:
        """Check every parameter; raise ParameterError with a one-line message naming it and its range."""

        def real(name: str) -> float:
            return finite_real(name, getattr(self, name))

        def bad(msg: str) -> None:
            raise ParameterError(msg)

        nu0 = real("nu0")
        if not 0.0 < nu0 < NU_MAX:
            bad(f"nu0={nu0:g}: must satisfy 0 < nu0 < 0.7 (validity of g(nu), Eq. (7))")
        eps = real("eps")
        if not 0.0 < eps <= 1.0:
            bad(f"eps={eps:g}: must satisfy 0 < eps <= 1")
        if self.theta0 is not None and self.e is not None:
            bad("theta0 and e: give one of them, not both (the other follows from the energy balance)")
        if self.theta0 is not None and not 0.0 < real("theta0") <= 1e6:
            bad(f"theta0={self.theta0:g}: must satisfy 0 < theta0 <= 1e6")
        if self.e is not None and not 0.0 < real("e") < 1.0:
            bad(f"e={self.e:g}: must satisfy 0 < e < 1 (e = 1 has no shear-heated steady state at eps > 0)")
        if self.L is not None and not 0.0 < real("L") <= MAX_LENGTH:
            bad(f"L={self.L:g}: must satisfy 0 < L <= {MAX_LENGTH:g}")
        if integer("N", self.N, 8, MAX_N) % 2:
            bad(f"N={self.N}: must be even")
        if self.dt is not None and not real("dt") > 0.0:
            bad(f"dt={self.dt:g}: must be > 0")
        if not 0.0 < real("cfl") <= 1.0:
            bad(f"cfl={self.cfl:g}: must satisfy 0 < cfl <= 1")
        if self.stepper not in ("rk4", "etdrk4"):
            bad(f"stepper={self.stepper!r}: must be rk4 or etdrk4")
        if not 0.0 < real("tol") < 1.0:
            bad(f"tol={self.tol:g}: must satisfy 0 < tol < 1")
        integer("error_check_steps", self.error_check_steps, 1, 10**6)
        t_end = real("t_end")
        if t_end < 0.0:
            bad(f"t_end={t_end:g}: must be >= 0")
        if self.dt is not None and t_end / float(self.dt) > MAX_STEPS:
            bad(f"t_end/dt={t_end / float(self.dt):.3g}: must be at most {MAX_STEPS:.0e} steps")
        M = (int(self.N) - 1) // 3
        integer("mode", self.mode, 1, M)
        if self.init_field not in ("eigen",) + FIELDS:
            bad(f"init_field={self.init_field!r}: must be one of eigen, nu, u, w, theta")
        try:
            a = complex(self.amplitude)
        except (TypeError, ValueError):
            bad(f"amplitude={self.amplitude!r}: must be a (complex) number")
        if not np.isfinite(a):
            bad(f"amplitude={self.amplitude!r}: must be finite")
        if self.initial is not None:
            arr = np.asarray(self.initial, dtype=float)
            if arr.shape != (4, int(self.N)):
                bad(f"initial: shape {arr.shape} must be (4, N) = (4, {self.N}) for (nu, u', w, theta)")
            if not np.all(np.isfinite(arr)):
                bad("initial: must be finite")
        if self.output_every is not None:
            if not real("output_every") > 0.0:
                bad(f"output_every={self.output_every:g}: must be > 0")
            if t_end / float(self.output_every) > MAX_OUTPUTS:
                bad(f"t_end/output_every={t_end / self.output_every:.3g}: must be at most {MAX_OUTPUTS:.0e} outputs")
        if not NU_MAX <= real("nu_limit") < 1.0:
            bad(f"nu_limit={self.nu_limit:g}: must satisfy 0.7 <= nu_limit < 1")
        if self.resolution_tol is not None and not real("resolution_tol") > 0.0:
            bad(f"resolution_tol={self.resolution_tol:g}: must be > 0")
        return self


@dataclass
class Result:
    """Time series of a run.

    t        (n,) output times
    coeffs   (n, 4, M+1) complex Fourier coefficients c_m (about the box centre) of (nu, u', w, theta),
             m = 0..M
    mass     (n,) total mass per unit length in x, sum(nu) * L / N
    fields   (n, 4, N) physical fields if store_fields, else None; grid y = -L/2 + j L/N
    info     resolved parameters (e, delta = 1 - e, theta0, L, k_m, dt, steps, eigenvalues used...)
    status   "ok" or the blow-up message
    """

    t: np.ndarray
    coeffs: np.ndarray
    mass: np.ndarray
    fields: np.ndarray | None
    info: dict
    status: str = "ok"

    def amplitude(self, fld: str = "nu", m: int | None = None) -> np.ndarray:
        m = self.info["mode"] if m is None else m
        return self.coeffs[:, _FIELD_INDEX[fld], m]

    @property
    def A(self) -> np.ndarray:
        """Density coefficient at the run's mode (complex)."""
        return self.amplitude("nu")

    @property
    def mean_u(self) -> np.ndarray:
        return self.coeffs[:, 1, 0].real

    @property
    def mean_theta(self) -> np.ndarray:
        return self.coeffs[:, 3, 0].real

    def slow_amplitude(self) -> np.ndarray:
        """Amplitude of the slow linear eigenmode at the run's mode: w^H c_m with the left eigenvector w
        (w^H v = 1, v with density component 1), so it equals the density coefficient for a pure eigenmode
        and filters out the sound pair and the other slow branch."""
        w = np.array([complex(*z) for z in self.info["slow_left_eigenvector"]])
        return self.coeffs[:, :, self.info["mode"]] @ w.conj()

    def growth_rate(self, slow: bool = False) -> np.ndarray:
        """d ln|A|/dt at the output times (second-order finite differences of ln|A|); slow=True uses
        ``slow_amplitude()`` instead of the density coefficient."""
        a = self.slow_amplitude() if slow else self.A
        return np.gradient(np.log(np.abs(a)), self.t)

    def summary(self) -> dict:
        a = np.abs(self.A)
        return {
            **{k: v for k, v in self.info.items() if k not in ("eigenvalues_all",)},
            "status": self.status,
            "t_final": float(self.t[-1]),
            "abs_A_initial": float(a[0]),
            "abs_A_final": float(a[-1]),
            "mean_theta_final": float(self.mean_theta[-1]),
            "mean_u_final": float(self.mean_u[-1]),
            "mass_drift": float(self.mass[-1] - self.mass[0]),
        }


# ----------------------------------------------------------------------------------------------------
# The model
# ----------------------------------------------------------------------------------------------------
class _Unphysical(Exception):
    """Raised inside a step when the fields leave the physical domain."""


class Hydro1D:
    """Pseudo-spectral model of the 1D hydrodynamics.  States are complex arrays (4, N//2+1) of
    numpy rfft coefficients (grid origin y = -L/2), zero outside the retained band m <= M."""

    def __init__(self, params: Hydro1DParams):
        params.validate()
        self.params = params
        self.nu0 = float(params.nu0)
        self.eps = float(params.eps)
        self.delta, self.theta0 = resolve_balance(self.nu0, self.eps, params.theta0, params.e)
        self.e = 1.0 - self.delta
        self.L = 2.0 / self.eps if params.L is None else float(params.L)
        self.N = int(params.N)
        self.M = (self.N - 1) // 3
        self.nr = self.N // 2 + 1
        m = np.arange(self.nr)
        self.k = 2.0 * np.pi * m / self.L
        self.ik = 1j * self.k
        self.ik[self.M + 1 :] = 0.0
        self.mask = (m <= self.M).astype(float)
        self.y = -self.L / 2.0 + self.L * np.arange(self.N) / self.N
        # box-centre phase: c_m = rfft_m * (-1)^m / N
        self.phase = np.where(m % 2 == 0, 1.0, -1.0) / self.N
        self.ce = self.delta * (2.0 - self.delta) / (4.0 * SQ2PI)
        self._tr_args = (self.e, self.delta)
        self.nu_limit = float(params.nu_limit)

    # -- conversions -----------------------------------------------------------------------------------
    def to_coeffs(self, S: np.ndarray) -> np.ndarray:
        """Internal state -> box-centre Fourier coefficients c_m, m = 0..M, shape (4, M+1)."""
        return (S * self.phase)[:, : self.M + 1]

    def from_coeffs(self, c: np.ndarray) -> np.ndarray:
        S = np.zeros((4, self.nr), complex)
        S[:, : c.shape[1]] = c / self.phase[: c.shape[1]]
        return S * self.mask

    def to_physical(self, S: np.ndarray) -> np.ndarray:
        return np.fft.irfft(S, n=self.N, axis=-1)

    def from_physical(self, f: np.ndarray) -> np.ndarray:
        return np.fft.rfft(np.asarray(f, float), axis=-1) * self.mask

    def base_state(self) -> np.ndarray:
        S = np.zeros((4, self.nr), complex)
        S[0, 0] = self.nu0 * self.N
        S[3, 0] = self.theta0 * self.N
        return S

    def mode_state(self, vec: np.ndarray | list[complex], m: int) -> np.ndarray:
        """Internal coefficients of the disturbance sum_i vec_i exp(i k_m y) e_i + c.c."""
        c = np.zeros((4, m + 1), complex)
        c[:, m] = np.asarray(vec, complex)
        return self.from_coeffs(c)

    # -- right-hand side -------------------------------------------------------------------------------
    def rhs(self, S: np.ndarray, check: bool = False) -> np.ndarray:
        N, ik, eps = self.N, self.ik, self.eps
        f = np.fft.irfft(np.concatenate([S, ik * S]), n=N, axis=-1)
        nu, up, w, th, nu_y, up_y, w_y, th_y = f
        del up
        if check and not (th.min() > 0.0 and nu.min() > 0.0 and nu.max() < self.nu_limit):
            raise _Unphysical(unphysical(nu, th, self.nu_limit))
        tr = transport(nu, *self._tr_args)
        sq = np.sqrt(th)
        uy = eps + up_y
        pxy = -0.5 * tr["eta"] * sq * uy
        pyy = tr["p"] * th - (tr["xi"] + 0.5 * tr["eta"]) * sq * w_y
        qy = -sq * (tr["kappa"] * th_y + tr["lambda"] * th * nu_y)
        chi = self.ce * nu * nu * tr["g"] * sq * (4.0 * th - 3.0 * SQPI2 * sq * w_y)
        F = np.fft.rfft(np.stack([nu * w, pxy, pyy, qy]), axis=-1)
        dflux = np.fft.irfft(ik * F[1:], n=N, axis=-1)
        inv = 1.0 / nu
        r_u = -w * uy - dflux[0] * inv
        r_w = -w * w_y - dflux[1] * inv
        r_t = -w * th_y + 2.0 * inv * (-pxy * uy - pyy * w_y - dflux[2] - chi)
        out = np.empty_like(S)
        out[0] = -ik * F[0]
        out[1:] = np.fft.rfft(np.stack([r_u, r_w, r_t]), axis=-1)
        out[1:, self.M + 1 :] = 0.0
        return out

    # -- linearisation ---------------------------------------------------------------------------------
    def linear_matrix(self, m: int, rel_step: float = 1e-6) -> np.ndarray:
        """4x4 complex matrix J with d c_m/dt = J c_m for a small disturbance c_m exp(i k_m y) + c.c. at
        phi_0: central finite-difference Jacobian of ``rhs`` on Fourier mode m (Richardson-extrapolated,
        error ~ rel_step^4).  m = 0 gives the (real) Jacobian of the box means."""
        if not 0 <= m <= self.M:
            raise ParameterError(f"m={m}: must be in [0, {self.M}]")
        S0 = self.base_state()
        scale = np.array([self.nu0, math.sqrt(self.theta0), math.sqrt(self.theta0), self.theta0])
        J = np.zeros((4, 4), complex)

        def col(j, h):
            dS = np.zeros_like(S0)
            dS[j, m] = h * self.N
            return (self.rhs(S0 + dS)[:, m] - self.rhs(S0 - dS)[:, m]) / (2.0 * h * self.N)

        for j in range(4):
            h = rel_step * scale[j]
            J[:, j] = (4.0 * col(j, h) - col(j, 2.0 * h)) / 3.0
        return J

    def eigen(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues (sorted by decreasing real part) and eigenvectors (columns) of ``linear_matrix(m)``."""
        lam, vec = np.linalg.eig(self.linear_matrix(m))
        order = np.argsort(-lam.real, kind="stable")
        return lam[order], vec[:, order]

    def slow_eigenmode(self, m: int) -> tuple[complex, np.ndarray, np.ndarray]:
        """(lambda, v, all eigenvalues): the slow eigenvalue with the largest real part at mode m, with its
        eigenvector normalised to density component 1.  "Slow" = the two eigenvalues of smallest modulus
        (the two others are the sound pair, |lambda| ~ c k)."""
        lam, vec = self.eigen(m)
        slow = np.argsort(np.abs(lam), kind="stable")[:2]
        i = slow[np.argmax(lam[slow].real)]
        v = vec[:, i]
        if abs(v[0]) < 1e-12 * np.max(np.abs(v)):
            raise ParameterError(f"mode={m}: the slow eigenvector has no density component to normalise on")
        return complex(lam[i]), v / v[0], lam

    def slow_projector(self, m: int) -> tuple[complex, np.ndarray, np.ndarray]:
        """(lambda, v, w): the slow eigenmode of ``slow_eigenmode`` and its left eigenvector w, normalised so
        that w^H v = 1.  w^H c_m is the amplitude of the slow mode in the coefficients c_m (it removes the
        other slow branch and the sound pair)."""
        lam, v, _ = self.slow_eigenmode(m)
        lamh, wv = np.linalg.eig(self.linear_matrix(m).conj().T)
        w = wv[:, np.argmin(np.abs(lamh - np.conj(lam)))]
        w = w / np.conj(np.vdot(w, v))
        return lam, v, w

    def max_rate(self) -> float:
        """max |lambda| of the 4x4 linearisation over the retained modes m = 1..M."""
        return max(float(np.max(np.abs(np.linalg.eigvals(self.linear_matrix(m))))) for m in range(1, self.M + 1))

    def max_decay_rate(self) -> float:
        """max |Re lambda| over the retained modes m = 1..M."""
        return max(float(np.max(np.abs(np.linalg.eigvals(self.linear_matrix(m)).real))) for m in range(1, self.M + 1))


# ----------------------------------------------------------------------------------------------------
# Time integration
# ----------------------------------------------------------------------------------------------------
def _rk4_step(model: Hydro1D, S: np.ndarray, dt: float) -> np.ndarray:
    k1 = model.rhs(S, check=True)
    k2 = model.rhs(S + 0.5 * dt * k1)
    k3 = model.rhs(S + 0.5 * dt * k2)
    k4 = model.rhs(S + dt * k3)
    return S + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _expm(A: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a degree-20 Taylor polynomial (small dense matrices)."""
    nrm = np.abs(A).sum(axis=0).max()
    s = max(0, math.ceil(math.log2(nrm / 0.25))) if nrm > 0.25 else 0
    B = A / 2.0**s
    E = np.eye(A.shape[0], dtype=A.dtype)
    T = np.eye(A.shape[0], dtype=A.dtype)
    for j in range(1, 21):
        T = T @ B / j
        E = E + T
    for _ in range(s):
        E = E @ E
    return E


def _phis(A: np.ndarray) -> tuple[np.ndarray, ...]:
    """exp(A), phi_1(A), phi_2(A), phi_3(A) of a 4x4 matrix from one exponential of the augmented 16x16
    matrix [[A, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]] (exact also for singular A)."""
    n = A.shape[0]
    Z = np.zeros((4 * n, 4 * n), complex)
    Z[:n, :n] = A
    for j in range(3):
        Z[j * n : (j + 1) * n, (j + 1) * n : (j + 2) * n] = np.eye(n)
    X = _expm(Z)
    return tuple(X[:n, j * n : (j + 1) * n] for j in range(4))


class _ETDRK4:
    """Exponential RK4 of Cox & Matthews (2002) for du/dt = L u + N(u), u = S - S_0, with L the block-diagonal
    (one 4x4 block per Fourier mode) linearisation at phi_0 and N(u) = F(S_0 + u) - L u."""

    def __init__(self, model: Hydro1D, dt: float):
        self.model = model
        self.S0 = model.base_state()
        nr, M = model.nr, model.M
        self.L = np.zeros((nr, 4, 4), complex)
        for m in range(M + 1):
            self.L[m] = model.linear_matrix(m)
        shape = (nr, 4, 4)
        self.E, self.E2, self.Q, self.f1, self.f2, self.f3 = (np.zeros(shape, complex) for _ in range(6))
        for m in range(M + 1):
            E, p1, p2, p3 = _phis(dt * self.L[m])
            E2, q1, _, _ = _phis(0.5 * dt * self.L[m])
            self.E[m], self.E2[m], self.Q[m] = E, E2, 0.5 * dt * q1
            self.f1[m] = dt * (p1 - 3.0 * p2 + 4.0 * p3)
            self.f2[m] = dt * (2.0 * p2 - 4.0 * p3)
            self.f3[m] = dt * (4.0 * p3 - p2)

    @staticmethod
    def _mul(A, u):
        return np.einsum("mij,jm->im", A, u)

    def _N(self, u, check=False):
        return self.model.rhs(self.S0 + u, check=check) - self._mul(self.L, u)

    def step(self, S: np.ndarray) -> np.ndarray:
        mul = self._mul
        u = S - self.S0
        Nu = self._N(u, check=True)
        Eu = mul(self.E2, u)
        a = Eu + mul(self.Q, Nu)
        Na = self._N(a)
        b = Eu + mul(self.Q, Na)
        Nb = self._N(b)
        c = mul(self.E2, a) + mul(self.Q, 2.0 * Nb - Nu)
        Nc = self._N(c)
        un = mul(self.E, u) + mul(self.f1, Nu) + mul(self.f2, Na + Nb) + mul(self.f3, Nc)
        out = self.S0 + un
        out[0, 0] = S[0, 0]  # the k = 0 density coefficient has zero right-hand side: keep the mass bit for bit
        return out


def initial_state(model: Hydro1D) -> tuple[np.ndarray, dict]:
    p = model.params
    info = {}
    if p.initial is not None:
        S = model.from_physical(p.initial)
    else:
        S = model.base_state()
    a = complex(p.amplitude)
    lam, v, w = model.slow_projector(p.mode)
    info["slow_eigenvalue"] = [float(lam.real), float(lam.imag)]
    info["slow_eigenvector"] = [[float(c.real), float(c.imag)] for c in v]
    info["slow_left_eigenvector"] = [[float(c.real), float(c.imag)] for c in w]
    if p.init_field == "eigen":
        vec = a * v
    else:
        vec = np.zeros(4, complex)
        vec[_FIELD_INDEX[p.init_field]] = a
    if a != 0:
        S = S + model.mode_state(vec, p.mode)
    return S, info


def _resolution_message(model: Hydro1D, S: np.ndarray, tol: float | None, t: float) -> str | None:
    if tol is None or model.M < 3:
        return None
    amp = np.abs(S[:, 1 : model.M + 1]).max(axis=0)
    top = amp[(2 * model.M) // 3 :].max()
    if amp.max() > 0 and top > tol * amp.max():
        return (
            f"under-resolved at t={t:.6g}: top third of the retained modes holds {top / amp.max():.2e} of the "
            f"largest mode (> resolution_tol={tol:g}); increase N"
        )
    return None


def _initial_step(params: Hydro1DParams, model: Hydro1D) -> tuple[float, float, float]:
    """(dt0, max|lambda|, max|Re lambda|): the requested step, or the automatic one of the stepper."""
    lam_max, re_max = model.max_rate(), model.max_decay_rate()
    if params.dt is not None:
        dt0 = float(params.dt)
    elif params.stepper == "rk4":
        dt0 = params.cfl * 2.5 / lam_max
    else:
        dt0 = params.cfl * 2.5 / re_max
    if params.t_end / dt0 > MAX_STEPS:
        n = params.t_end / dt0
        raise ParameterError(f"t_end/dt={n:.3g} with the automatic dt: must be at most {MAX_STEPS:.0e} steps")
    return dt0, lam_max, re_max


def _output_schedule(t_end: float, output_every: float | None, dt0: float) -> tuple[float, list[tuple[float, float]]]:
    """(cadence, [(start, length)]): outputs at j * cadence and at t_end (a shorter last interval)."""
    out_every = output_every if output_every is not None else t_end / 200.0
    out_every = max(out_every, min(dt0, t_end)) if t_end > 0 else 1.0
    n_full = int(math.floor(t_end / out_every + 1e-9)) if t_end > 0 else 0
    intervals = [(j * out_every, out_every) for j in range(n_full)]
    rem = t_end - n_full * out_every
    if rem > 1e-9 * out_every:
        intervals.append((n_full * out_every, rem))
    return out_every, intervals


class _Steppers:
    """One-step maps S -> S(t + h) of the chosen stepper, cached per step size; counts the steps taken."""

    def __init__(self, model: Hydro1D, kind: str):
        self.model, self.kind = model, kind
        self._cache: dict[float, Callable[[np.ndarray], np.ndarray]] = {}
        self.stats = {"steps": 0, "rejected": 0, "dt_min": math.inf, "dt_max": 0.0}

    def __call__(self, h: float) -> Callable[[np.ndarray], np.ndarray]:
        key = float(h)
        if key not in self._cache:
            if self.kind == "rk4":
                self._cache[key] = lambda S, h=key: _rk4_step(self.model, S, h)
            else:
                self._cache[key] = _ETDRK4(self.model, key).step
        return self._cache[key]

    def took(self, h: float, n: int = 1) -> None:
        st = self.stats
        st["steps"] += n
        st["dt_min"] = min(st["dt_min"], h)
        st["dt_max"] = max(st["dt_max"], h)

    def trim(self) -> None:
        """Bound the memory of the ETDRK4 propagators an adaptive run accumulates."""
        if self.kind == "etdrk4" and len(self._cache) > 64:
            self._cache.clear()


class _StepDoubling:
    """Adaptive step control by step doubling on the levels h / 2^j, j <= J.

    Every ``check_steps`` steps one step is compared with two half steps; the local error relative to
    max|S - phi_0| must stay below ``tol`` (else the level is raised and the step retried); the level is
    lowered again when the error is below tol / 64 on an aligned position.  A step that leaves the physical
    domain is retried from the last check with half the step; after J halvings the run has blown up.
    The level carries over from one output interval to the next."""

    J = 12

    def __init__(self, steppers: _Steppers, S0: np.ndarray, tol: float, check_steps: int):
        self.steppers, self.S0, self.tol, self.check_steps = steppers, S0, tol, check_steps
        self.level = 0

    def advance(self, S: np.ndarray, n_per: int, h: float) -> tuple[np.ndarray, float | None, str]:
        """Advance over n_per steps of h: (S, None, "") or, on a blow-up, (S, time offset, message tail)."""
        J, step, st = self.J, self.steppers, self.steppers.stats
        unit_end = n_per << J  # position in units of h / 2^J
        q, since_check = 0, 0
        ck = (S, 0)
        while q < unit_end:
            hj = h / 2**self.level
            try:
                if since_check == 0:
                    Sa = step(hj)(S)
                    Sb = step(0.5 * hj)(step(0.5 * hj)(S))
                    if not (np.all(np.isfinite(Sa)) and np.all(np.isfinite(Sb))):
                        raise _Unphysical("non-finite field values")
                    err = np.abs(Sa - Sb).max() / max(np.abs(Sb - self.S0).max(), 1e-300)
                    if err > self.tol and self.level < J:
                        self.level += 1
                        st["rejected"] += 1
                        continue
                    S = Sb
                    step.took(0.5 * hj, 2)
                    q += 1 << (J - self.level)
                    ck = (S, q)
                    since_check = self.check_steps
                    if err < self.tol / 64 and self.level > 0 and q % (1 << (J - self.level + 1)) == 0:
                        self.level -= 1
                else:
                    S = step(hj)(S)
                    step.took(hj)
                    q += 1 << (J - self.level)
                    since_check -= 1
            except _Unphysical as exc:
                if self.level >= J:
                    return S, q * h / 2**J, f" (step halved {J} times): {exc}"
                S, q = ck
                self.level += 1
                st["rejected"] += 1
                since_check = 0
        step.trim()
        return S, None, ""


def _fixed_steps(steppers: _Steppers, S: np.ndarray, n_per: int, h: float) -> tuple[np.ndarray, float | None, str]:
    """n_per steps of h: (S, None, "") or, on a blow-up, (S, time offset, message tail)."""
    step = steppers(h)
    for n in range(n_per):
        try:
            S = step(S)
        except _Unphysical as exc:
            return S, n * h, f": {exc}"
    steppers.took(h, n_per)
    return S, None, ""


class _Recorder:
    """Collects the outputs of a run and assembles the Result."""

    def __init__(self, model: Hydro1D, info: dict, stats: dict, progress: Callable | None):
        self.model, self.info, self.stats, self.progress = model, info, stats, progress
        self.ts: list[float] = []
        self.cs: list[np.ndarray] = []
        self.ms: list[float] = []
        self.fs: list[np.ndarray] = []
        self.t0 = _time.perf_counter()

    def record(self, t: float, S: np.ndarray) -> None:
        model = self.model
        c = model.to_coeffs(S)
        self.ts.append(t)
        self.cs.append(c)
        self.ms.append(S[0, 0].real * model.L / model.N)
        if model.params.store_fields:
            self.fs.append(model.to_physical(S))
        if self.progress is not None:
            self.progress(t, c)

    def result(self, status: str = "ok") -> Result:
        info, stats = self.info, self.stats
        info.update(stats)
        info["dt"] = stats["dt_max"] if stats["steps"] else info["dt_requested"]
        info["dt_times_max_rate"] = info["dt"] * info["max_rate"]
        info["wall_seconds"] = _time.perf_counter() - self.t0
        return Result(
            t=np.array(self.ts),
            coeffs=np.array(self.cs),
            mass=np.array(self.ms),
            fields=np.array(self.fs) if self.model.params.store_fields else None,
            info=dict(info),
            status=status,
        )


def _run_info(model: Hydro1D, params: Hydro1DParams, adaptive: bool, rates: tuple[float, float, float]) -> dict:
    dt0, lam_max, re_max = rates
    return {
        "nu0": model.nu0,
        "eps": model.eps,
        "theta0": model.theta0,
        "e": model.e,
        "one_minus_e": model.delta,
        "L": model.L,
        "N": model.N,
        "M": model.M,
        "mode": int(params.mode),
        "k_mode": float(model.k[params.mode]),
        "stepper": params.stepper,
        "adaptive": adaptive,
        "beyond_validity": float(params.nu_limit) > NU_MAX,
        "max_rate": lam_max,
        "max_decay_rate": re_max,
        "dt_requested": dt0,
    }


def simulate(params: Hydro1DParams, progress: Callable[[float, np.ndarray], None] | None = None) -> Result:
    """Run the direct simulation.  Raises ``ParameterError`` for bad parameters and ``BlowUp`` (step, time, and
    the partial Result in ``.partial``) if the solution leaves the physical domain or becomes under-resolved.
    ``progress``: optional callable(t, coeffs) called at every output with the coefficients c_m (4, M+1).

    Outputs are at t = j * output_every (and t_end).  The step is dt (or the automatic one) reduced so that
    an integer number of steps fills each output interval.  With ``adaptive`` the step is further halved /
    doubled (levels dt / 2^j, j <= 12) by step doubling, so that the local error relative to the size of
    the disturbance stays below ``tol``; a step that leaves the physical domain is retried from the last
    check point with half the step before a blow-up is declared."""
    params.validate()
    if progress is not None and not callable(progress):
        raise ParameterError(f"progress={progress!r}: must be callable or None")
    model = Hydro1D(params)
    adaptive = (params.stepper == "etdrk4") if params.adaptive is None else bool(params.adaptive)
    S, info = initial_state(model)
    rates = _initial_step(params, model)
    dt0 = rates[0]
    info.update(_run_info(model, params, adaptive, rates))
    _, intervals = _output_schedule(float(params.t_end), params.output_every, dt0)
    steppers = _Steppers(model, params.stepper)
    controller = _StepDoubling(steppers, model.base_state(), params.tol, params.error_check_steps)
    rec = _Recorder(model, info, steppers.stats, progress)

    def fail(msg: str, t: float) -> None:
        raise BlowUp(msg, step=steppers.stats["steps"], time=t, partial=rec.result(msg))

    rec.record(0.0, S)
    for t_start, length in intervals:
        n_per = max(1, math.ceil(length / dt0 - 1e-9))
        h = length / n_per
        if adaptive:
            S, where, why = controller.advance(S, n_per, h)
        else:
            S, where, why = _fixed_steps(steppers, S, n_per, h)
        if where is not None:
            fail(f"blow-up at t={t_start + where:.6g}{why}", t_start + where)
        t_now = t_start + length
        if not np.all(np.isfinite(S)):
            fail(f"blow-up by t={t_now:.6g}: non-finite values", t_now)
        msg = _resolution_message(model, S, params.resolution_tol, t_now)
        if msg:
            fail(msg, t_now)
        rec.record(t_now, S)
    return rec.result()


# ----------------------------------------------------------------------------------------------------
# Command-line helpers (wired into `shearband hydro1d` by cli/main.py)
# ----------------------------------------------------------------------------------------------------
def add_hydro1d_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the hydro1d options to an argparse parser."""
    a = parser.add_argument
    a("--nu0", type=float, required=True, help="mean area fraction, 0 < nu0 < 0.7")
    a("--eps", type=float, default=0.01, help="shear rate (default 0.01)")
    g = parser.add_mutually_exclusive_group()
    g.add_argument("--theta0", type=float, default=None, help="homogeneous temperature (default 1)")
    g.add_argument("--e", type=float, default=None, help="restitution coefficient (then theta0 follows)")
    a("--L", type=float, default=None, help="box length in units of d (default 2/eps)")
    a("--N", type=int, default=32, help="grid points (even, default 32)")
    a("--dt", type=float, default=None, help="time step (default: automatic, cfl * 2.5 / max|lambda|)")
    a("--cfl", type=float, default=0.5, help="safety factor of the automatic dt (default 0.5)")
    a("--stepper", default="rk4", choices=("rk4", "etdrk4"), help="time stepper (default rk4)")
    a(
        "--adaptive",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="step-doubling step-size control (see --tol); default on for etdrk4, off for rk4",
    )
    a("--tol", type=float, default=1e-8, help="local relative error per step for --adaptive (default 1e-8)")
    a(
        "--error-check-steps",
        dest="error_check_steps",
        type=int,
        default=10,
        help="steps between two step-doubling error checks for --adaptive (default 10)",
    )
    a("--t-end", dest="t_end", type=float, default=1.0e4)
    a("--mode", type=int, default=1, help="Fourier mode m of the disturbance and of the output (default 1)")
    a("--init-field", dest="init_field", default="eigen", choices=("eigen",) + FIELDS)
    a("--amplitude", type=complex, default=1e-4, help="complex amplitude, e.g. 1e-3 or 1e-3+2e-4j")
    a("--output-every", dest="output_every", type=float, default=None)
    a("--linear", action="store_true", help="only print the 4x4 eigenvalues at the mode, no simulation")
    a("--json", action="store_true", help="JSON output")


def params_from_args(args: argparse.Namespace) -> Hydro1DParams:
    names = [f.name for f in Hydro1DParams.__dataclass_fields__.values()]
    kw = {n: getattr(args, n) for n in names if hasattr(args, n)}
    return Hydro1DParams(**kw).validate()


def main_hydro1d(args: argparse.Namespace, out: TextIO | None = None) -> int:
    """Run from parsed arguments; prints a table (or JSON).  Returns the exit status: 0 ok, 2 bad parameter
    (one-line message on stderr), 3 blow-up (message, plus the partial time series)."""
    import sys

    out = sys.stdout if out is None else out
    try:
        p = params_from_args(args)
        if getattr(args, "linear", False):
            model = Hydro1D(p)
            lam_s, v, lam = model.slow_eigenmode(p.mode)
            rep = {
                "nu0": model.nu0,
                "one_minus_e": model.delta,
                "theta0": model.theta0,
                "e": model.e,
                "eps": model.eps,
                "L": model.L,
                "mode": p.mode,
                "k": float(model.k[p.mode]),
                "eigenvalues": [[float(z.real), float(z.imag)] for z in lam],
                "slow_eigenvalue": [float(lam_s.real), float(lam_s.imag)],
                "slow_rate_over_eps2": float(lam_s.real / model.eps**2),
                "slow_eigenvector": [[float(z.real), float(z.imag)] for z in v],
            }
            _print(rep, None, args, out)
            return 0
        status = 0
        try:
            res = simulate(p)
        except BlowUp as exc:
            print(f"error: {exc}", file=sys.stderr)
            res, status = exc.partial, 3
    except ParameterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    _print(res.summary(), res, args, out)
    return status


def _print(rep: dict, res: Result | None, args, out) -> None:
    if getattr(args, "json", False):
        if res is not None:
            rep = dict(rep)
            rep["series"] = {
                "t": res.t.tolist(),
                "A_nu": [[z.real, z.imag] for z in res.A],
                "mean_u": res.mean_u.tolist(),
                "mean_theta": res.mean_theta.tolist(),
            }
        print(json.dumps(rep, default=_jsonable), file=out)
        return
    for k, v in rep.items():
        if "eigenvector" in k:
            continue
        if isinstance(v, list) and v and isinstance(v[0], list):
            v = "  ".join(f"{a:+.6e}{b:+.6e}i" for a, b in v)
        print(f"{k:>22s}  {v}", file=out)
    if res is not None:
        print(f"{'t':>14s} {'|A_nu|':>14s} {'arg A_nu':>10s} {'<u>':>14s} {'<theta>':>16s}", file=out)
        idx = np.unique(np.linspace(0, len(res.t) - 1, min(len(res.t), 21)).astype(int))
        for i in idx:
            a = res.A[i]
            print(
                f"{res.t[i]:14.6g} {abs(a):14.6e} {np.angle(a):10.4f} {res.mean_u[i]:14.6e} {res.mean_theta[i]:16.12f}",
                file=out,
            )


def _jsonable(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, complex):
        return [o.real, o.imag]
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)
