"""Direct numerical simulation of the full 2D hydrodynamics, Eqs. (1)-(6), under Lees-Edwards shear.

Independent of ``derive/``: plain numpy / scipy, written from the paper (Eqs. (1)-(6), Table 1, Eq. (7)).

Model
-----
Units: mass m, length d, time 2d/U; ``eps`` = 2d/L is the shear rate.  Fields (nu, u', w, theta) with
u = eps*y + u' on the box [-Lx/2, Lx/2) x [-Ly/2, Ly/2) (default Lx = Ly = 2/eps, so (xi, zeta) = eps (x, y)
covers [-1, 1)^2), Lees-Edwards periodic.  In the sheared frame x' = x - eps s y (frame time s, see the
remap below) the fields are doubly periodic and the base-flow advection -eps y d_x drops out: Eqs. (1)-(3)
read, with v' = (u', w) and the lab gradient d_x = d_x', d_y = d_y' - eps s d_x',

    d_s nu     = - d_x (nu u') - d_y (nu w)                          (conservative: mass exact)
    d_s u'     = - u' d_x u' - w (eps + d_y u') - (d_x P_xx + d_y P_xy) / nu
    d_s w      = - u' d_x w  - w d_y w          - (d_x P_xy + d_y P_yy) / nu
    d_s theta  = - v'.grad theta - (2/nu) [ P : grad v + div q + chi ]

with the stress, heat flux and dissipation of Eqs. (4)-(6) evaluated on the total velocity gradient
(d_y u = eps + d_y u'), Table 1 for p, xi, eta, kappa, lambda and Eq. (7) for g.  A Fourier mode
exp(i (k_x x' + k_y y)) of the sheared frame has the lab wavevector K(s) = (k_x, k_y - eps s k_x).

Numerics
--------
* Rogallo's sheared-frame pseudo-spectral method.  The state holds the Fourier coefficients c_mn
  (about the box centre: f = sum c_mn exp(i (k_m x' + k_n y)), k_m = 2 pi m / Lx, k_n = 2 pi n / Ly) of
  the four fields on the 2/3-rule band 0 <= m <= Mx = (Nx - 1) // 3, |n| <= My = (Ny - 1) // 3, as an
  array (4, 2 My + 1, Mx + 1), row My + n, column m (m < 0 follow from reality).  Products are evaluated
  on the Nx x Ny grid of the sheared frame and truncated back to the band, as in hydro1d (the 2/3 rule
  removes quadratic aliasing exactly; the non-polynomial terms alias below round-off for resolved fields).
* Remap.  The sheared lattice realigns every t_r = Lx / (eps Ly): K(s + t_r) of label (m, n) is K(s) of
  label (m, n - m).  The frame time s runs in [-t_r/2, t_r/2) (lab frame at t = 0, so the largest tilt is
  half a period); when s reaches t_r/2 every coefficient moves from (m, n) to (m, n - m), s jumps to
  -t_r/2, and the modes pushed out of the band (|n - m| > My, the most strongly sheared) are dropped.  Lab
  values of a field whose dropped modes vanish are unchanged (the relabelling is exact).
* Time stepping: exponential RK4 (Cox & Matthews 2002) on d u/ds = L(K(s)) u + N(u, s), u = state - phi_0,
  with L the 4x4 linearisation at phi_0 of every retained mode (written out by hand from Eqs. (1)-(6)).
  L depends on s through K(s); it is frozen at the midpoint of each step and the rest,
  (L(K(s)) - L(K(s_mid))) u, stays in N, which the scheme integrates to fourth order (measured order 3.7-4.0
  for dt <= 0.04 / eps).  The blocks are real after the change of basis (u', w) -> -i (u', w), so the
  phi-functions of h L are computed per step for all modes at once by Horner's rule on h L / 2^j and j
  doublings (real 4x4 products, about a third of a step).  The sound modes (fast, weakly damped at small K)
  and the stiff viscous / conductive decay at large K (rates up to ~100 at 256^2, where explicit RK4 needs
  dt < 0.026) are integrated exactly; the error comes from the explicit remainder, mostly the shear-time
  dependence of L (it is the same for a linear disturbance; a fourth-order Magnus average in place of the
  midpoint value does not reduce it).  The default dt = 0.02 / eps leaves a density error of ~1e-6 of the
  disturbance after t = 400 (32^2, eps = 0.01), 3e-7 after t = 1000 (64^2).
* FFTs: scipy.fft (pocketfft) with ``fft_workers`` threads, forward-normalised (as fast as numpy.fft here, a
  little faster at 64^2 and 256^2; a second worker does not pay on a shared two-core machine).

Public API: ``Hydro2DParams`` (``validate()`` raises ``ParameterError``), ``Hydro2D`` (the model: ``rhs``,
``linear_block`` / ``band_blocks``, ``to_physical`` / ``from_physical`` (sheared frame), ``to_lab`` /
``from_lab`` (lab frame at any frame time), ``remap``, ``mass``, ``density_profile``, ``x_variance``,
``resolution_message``, seeds ``base_state`` / ``mode_state`` / ``perturbed_state``), ``ETDRK4`` (the
integrator: ``advance``, ``lab_fields``, ``state`` / ``set_state`` for bit-identical resumes), ``run``
(advance to output times, callback(t, lab fields) at each, raises ``BlowUp``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft
from scipy import sparse

from shearband.rundir.errors import BlowUp, ParameterError

from .transport import (
    NU_MAX,
    SQ2PI,
    SQPI2,
    finite_real,
    integer,
    resolve_balance,
    transport,
    transport_derivatives,
    unphysical,
)

__all__ = ["ETDRK4", "FIELDS", "Hydro2D", "Hydro2DParams", "run"]

FIELDS = ("nu", "u", "w", "theta")
MAX_N = 2048  # grid points per direction
MAX_POINTS = 2**20  # Nx * Ny
MAX_LENGTH = 1.0e6  # box side in units of d
MAX_STEPS = 10**8  # steps of one advance
DT_EPS = 0.02  # default step: dt = DT_EPS / eps
FFT_CHUNK = 4  # fields per batched FFT call (larger stacks fall out of cache)
PHI_CACHE_MB = 512.0  # default memory cap of the cached phi-functions
_D = np.array([1.0, 1j, 1j, 1.0])  # L(K) = D L'(K) D^-1 with L' real
_D_INV = 1.0 / _D


@dataclass(frozen=True)
class Hydro2DParams:
    """Parameters of the 2D direct simulation.  Either ``theta0`` or ``e`` (if neither: theta0 = 1).

    nu0          mean area fraction, 0 < nu0 < 0.7 (validity of g, Eq. (7))
    eps          shear rate (units (2d/U)^-1), 0 < eps <= 1
    theta0 / e   homogeneous temperature / restitution coefficient (the other follows from the energy balance)
    Lx, Ly       box sides in units of d (default 2/eps each, the paper's square), at most 1e6
    Nx, Ny       grid points (even, 8..2048, Nx * Ny <= 2^20); modes 0 <= m <= (Nx-1)//3, |n| <= (Ny-1)//3
    dt           largest time step of the integrator (units 2d/U; None: 0.02 / eps, i.e. 2 at the paper's
                 eps = 0.01, where the density error of a run is ~1e-7 of the disturbance after t = 1000 at
                 64^2); steps are shortened to land on remaps and output times
    nu_limit     blow-up when nu reaches it (default 0.7, validity limit of g); values up to 1 go beyond
                 the stated validity of the model
    resolution_tol  blow-up at an output if the outer third of the band holds more than this fraction of
                 the largest non-mean coefficient (under-resolution); None disables
    fft_workers  threads of scipy.fft (1..64)
    """

    nu0: float
    eps: float = 0.01
    theta0: float | None = None
    e: float | None = None
    Lx: float | None = None
    Ly: float | None = None
    Nx: int = 64
    Ny: int = 64
    dt: float | None = None
    nu_limit: float = NU_MAX
    resolution_tol: float | None = 1.0e-3
    fft_workers: int = 1

    def validate(self) -> Hydro2DParams:
        """Check every parameter; raise ParameterError with a one-line message naming it and its range."""
        nu0 = finite_real("nu0", self.nu0)
        if not 0.0 < nu0 < NU_MAX:
            raise ParameterError(f"nu0={nu0:g}: must satisfy 0 < nu0 < 0.7 (validity of g(nu), Eq. (7))")
        eps = finite_real("eps", self.eps)
        if not 0.0 < eps <= 1.0:
            raise ParameterError(f"eps={eps:g}: must satisfy 0 < eps <= 1")
        if self.theta0 is not None and self.e is not None:
            raise ParameterError("theta0 and e: give one of them, not both (the other follows from the energy balance)")
        if self.theta0 is not None and not 0.0 < finite_real("theta0", self.theta0) <= 1e6:
            raise ParameterError(f"theta0={self.theta0:g}: must satisfy 0 < theta0 <= 1e6")
        if self.e is not None and not 0.0 < finite_real("e", self.e) < 1.0:
            raise ParameterError(f"e={self.e:g}: must satisfy 0 < e < 1 (e = 1 has no shear-heated steady state)")
        for name in ("Lx", "Ly"):
            v = getattr(self, name)
            if v is not None and not 0.0 < finite_real(name, v) <= MAX_LENGTH:
                raise ParameterError(f"{name}={v:g}: must satisfy 0 < {name} <= {MAX_LENGTH:g}")
        for name in ("Nx", "Ny"):
            v = integer(name, getattr(self, name), 8, MAX_N)
            if v % 2:
                raise ParameterError(f"{name}={v}: must be even")
        if self.Nx * self.Ny > MAX_POINTS:
            raise ParameterError(f"Nx*Ny={self.Nx * self.Ny}: must be at most {MAX_POINTS} (memory cap)")
        if self.dt is not None and not 0.0 < finite_real("dt", self.dt) <= 1e4:
            raise ParameterError(f"dt={self.dt:g}: must satisfy 0 < dt <= 1e4")
        if not NU_MAX <= finite_real("nu_limit", self.nu_limit) < 1.0:
            raise ParameterError(f"nu_limit={self.nu_limit:g}: must satisfy 0.7 <= nu_limit < 1")
        if self.resolution_tol is not None and not 0.0 < finite_real("resolution_tol", self.resolution_tol) < 1.0:
            raise ParameterError(f"resolution_tol={self.resolution_tol:g}: must satisfy 0 < resolution_tol < 1")
        integer("fft_workers", self.fft_workers, 1, 64)
        return self


class _Unphysical(Exception):
    """Raised inside the right-hand side when the fields leave the physical domain."""


class ShearedBox:
    """The periodic box of a 2D run under Lees-Edwards shear: homogeneous state (heating = dissipation), sizes, grid.

    The sheared lattice realigns every t_r = Lx / (eps Ly); the paper's box is Lx = Ly = 2/eps.
    """

    def __init__(self, params: Hydro2DParams):
        self.params = params.validate()
        self.nu0, self.eps = float(params.nu0), float(params.eps)
        self.delta, self.theta0 = resolve_balance(self.nu0, self.eps, params.theta0, params.e)
        self.e = 1.0 - self.delta
        self.Lx = 2.0 / self.eps if params.Lx is None else float(params.Lx)
        self.Ly = 2.0 / self.eps if params.Ly is None else float(params.Ly)
        self.Nx, self.Ny = int(params.Nx), int(params.Ny)
        self.t_r = self.Lx / (self.eps * self.Ly)


class Hydro2D(ShearedBox):
    """The pseudo-spectral model: band states (4, 2 My + 1, Mx + 1) of centred coefficients c_mn."""

    def __init__(self, params: Hydro2DParams):
        super().__init__(params)
        self.Mx, self.My = (self.Nx - 1) // 3, (self.Ny - 1) // 3
        self.dt = DT_EPS / self.eps if params.dt is None else float(params.dt)
        self.nu_limit = float(params.nu_limit)
        self.workers = int(params.fft_workers)
        m = np.arange(self.Mx + 1)
        n = np.arange(-self.My, self.My + 1)
        self.m, self.n = m, n
        self.kx = 2.0 * np.pi * m / self.Lx
        self.ky = 2.0 * np.pi * n / self.Ly
        self.band_shape = (2 * self.My + 1, self.Mx + 1)
        # grid origin at the corner of the box: FFT coefficient = c_mn (-1)^(m+n)
        self._sign = np.where((n[:, None] + m[None, :]) % 2 == 0, 1.0, -1.0)
        self.x = -self.Lx / 2.0 + self.Lx * np.arange(self.Nx) / self.Nx
        self.y = -self.Ly / 2.0 + self.Ly * np.arange(self.Ny) / self.Ny
        self.ce = self.delta * (2.0 - self.delta) / (4.0 * SQ2PI)
        self._lin = self._linear_constants()
        # the integrator's layout: band modes flattened row-major (row My + n, column m)
        self._modes = (2 * self.My + 1) * (self.Mx + 1)
        self._rows = np.r_[self.Ny - self.My : self.Ny, 0 : self.My + 1]
        self._mean = self.My * (self.Mx + 1)
        self._sign_flat = self._sign.ravel()
        self._dsign = _D[:, None] * self._sign_flat[None, :]
        self._ikx_flat = np.broadcast_to(1j * self.kx[None, :], self.band_shape).ravel()
        self._inbuf = np.zeros((12, self.Ny, self.Nx // 2 + 1), complex)
        self._inbuf3 = np.zeros((3, self.Ny, self.Nx // 2 + 1), complex)
        self._out7 = np.empty((7, self.Ny, self.Nx))
        self._out3 = np.empty((3, self.Ny, self.Nx))
        e, d = self.e, self.delta
        self._tc = {
            "p": 0.5 * (1.0 + e),
            "xi": (1.0 + e) / SQ2PI,
            "e1": SQPI2 / (7.0 - 3.0 * e),
            "e2": SQPI2 * (1.0 + e) * (3.0 * e + 1.0) / (4.0 * (7.0 - 3.0 * e)),
            "e3": SQPI2 * ((1.0 + e) * (3.0 * e - 1.0) / (8.0 * (7.0 - 3.0 * e)) + 1.0 / math.pi) * (1.0 + e),
            "k1": SQ2PI / ((1.0 + e) * (19.0 - 15.0 * e)),
            "k2": SQ2PI * 3.0 * (2.0 * e * e + e + 1.0) / (8.0 * (19.0 - 15.0 * e)),
            "k3": SQ2PI * (9.0 * (1.0 + e) * (2.0 * e - 1.0) / (32.0 * (19.0 - 15.0 * e)) + 1.0 / (4.0 * math.pi))
            * (1.0 + e),
            "l0": -SQPI2 * 3.0 * e * d / (16.0 * (19.0 - 15.0 * e)),
            "l1": 3.0 * (1.0 + e),
        }

    # -- conversions -----------------------------------------------------------------------------------
    def _to_fft(self, B: np.ndarray) -> np.ndarray:
        """Band coefficients (..., 2My+1, Mx+1) -> forward-normalised rfft2 layout (..., Ny, Nx//2+1)."""
        My, Mx = self.My, self.Mx
        F = np.zeros(B.shape[:-2] + (self.Ny, self.Nx // 2 + 1), complex)
        Bs = B * self._sign
        F[..., : My + 1, : Mx + 1] = Bs[..., My:, :]
        F[..., self.Ny - My :, : Mx + 1] = Bs[..., :My, :]
        return F

    def _from_fft(self, F: np.ndarray) -> np.ndarray:
        My, Mx = self.My, self.Mx
        B = np.concatenate([F[..., self.Ny - My :, : Mx + 1], F[..., : My + 1, : Mx + 1]], axis=-2)
        return B * self._sign

    def _irfft(self, B: np.ndarray) -> np.ndarray:
        return sfft.irfft2(self._to_fft(B), s=(self.Ny, self.Nx), norm="forward", workers=self.workers)

    def _rfft(self, f: np.ndarray) -> np.ndarray:
        return self._from_fft(sfft.rfft2(f, norm="forward", workers=self.workers))

    def to_physical(self, S: np.ndarray) -> np.ndarray:
        """Fields (4, Ny, Nx) on the sheared-frame grid (x'_i, y_j) = (-Lx/2 + i Lx/Nx, -Ly/2 + j Ly/Ny)."""
        return self._irfft(S)

    def from_physical(self, f: np.ndarray) -> np.ndarray:
        """Band state of fields given on the sheared-frame grid (projected on the band)."""
        f = np.asarray(f, float)
        if f.shape[-2:] != (self.Ny, self.Nx):
            raise ParameterError(f"fields: shape {f.shape} must end with (Ny, Nx) = ({self.Ny}, {self.Nx})")
        return self._rfft(f)

    def to_lab(self, S: np.ndarray, s: float) -> np.ndarray:
        """Fields (4, Ny, Nx) on the lab grid (x_i, y_j) at frame time s: row y_j of the sheared frame shifted by
        eps s y_j in x (the lab density map at any time)."""
        Mx = self.Mx
        rows = np.exp(1j * self.ky[:, None] * self.y[None, :])  # (2My+1, Ny)
        Sx = np.einsum("...nm,nj->...jm", S, rows)  # x-spectra of every row, (..., Ny, Mx+1)
        Sx = Sx * np.exp(-1j * self.kx[None, :] * self.eps * s * self.y[:, None])
        Sx = Sx * np.where(self.m % 2 == 0, 1.0, -1.0)
        F = np.zeros(S.shape[:-2] + (self.Ny, self.Nx // 2 + 1), complex)
        F[..., : Mx + 1] = Sx
        return sfft.irfft(F, n=self.Nx, axis=-1, norm="forward", workers=self.workers)

    def from_lab(self, f: np.ndarray, s: float) -> np.ndarray:
        """Band state of fields (4, Ny, Nx) on the lab grid at frame time s (inverse of ``to_lab`` on the band)."""
        f = np.asarray(f, float)
        if f.shape[-2:] != (self.Ny, self.Nx):
            raise ParameterError(f"fields: shape {f.shape} must end with (Ny, Nx) = ({self.Ny}, {self.Nx})")
        Sx = sfft.rfft(f, axis=-1, norm="forward", workers=self.workers)[..., : self.Mx + 1]
        Sx = Sx * np.where(self.m % 2 == 0, 1.0, -1.0) * np.exp(1j * self.kx[None, :] * self.eps * s * self.y[:, None])
        rows = np.exp(-1j * self.ky[:, None] * self.y[None, :]) / self.Ny  # (2My+1, Ny)
        return np.einsum("...jm,nj->...nm", Sx, rows)

    def base_state(self) -> np.ndarray:
        """phi_0 = (nu0, u' = 0, w = 0, theta0)."""
        S = np.zeros((4,) + self.band_shape, complex)
        S[0, self.My, 0] = self.nu0
        S[3, self.My, 0] = self.theta0
        return S

    def mode_state(self, m: int, n: int, vec: Iterable[complex]) -> np.ndarray:
        """Band array of the disturbance sum_i vec_i exp(i (k_m x' + k_n y)) e_i + c.c. (0 <= m <= Mx, |n| <= My)."""
        if not (0 <= m <= self.Mx and abs(n) <= self.My) or (m, n) == (0, 0):
            raise ParameterError(f"mode (m, n) = ({m}, {n}): must satisfy 0 <= m <= {self.Mx}, |n| <= {self.My}, != 0")
        v = np.asarray(list(vec), complex)
        S = np.zeros((4,) + self.band_shape, complex)
        S[:, self.My + n, m] = v
        if m == 0:
            S[:, self.My - n, 0] = v.conj()
        return S

    def perturbed_state(self, amplitude: float, max_mode: int, seed: int = 0) -> np.ndarray:
        """phi_0 plus a density disturbance of random phases on the modes 0 <= m, |n| <= max_mode (each mode
        |c_mn| = amplitude); a band-limited, smooth seed for runs and tests."""
        if not 1 <= max_mode <= min(self.Mx, self.My):
            raise ParameterError(f"max_mode={max_mode}: must be in [1, {min(self.Mx, self.My)}]")
        rng = np.random.default_rng(seed)
        S = self.base_state()
        for m in range(max_mode + 1):
            for n in range(-max_mode, max_mode + 1):
                if m == 0 and n <= 0:
                    continue
                S += self.mode_state(m, n, [amplitude * np.exp(2j * np.pi * rng.random()), 0, 0, 0])
        return S

    def wavevector_y(self, s: float) -> np.ndarray:
        """Lab k_y of every band label at frame time s: k_n - eps s k_m, shape (2My+1, Mx+1)."""
        return self.ky[:, None] - self.eps * s * self.kx[None, :]

    def remap(self, S: np.ndarray) -> np.ndarray:
        """Relabel (m, n) -> (m, n - m) at s = t_r/2 (then s = -t_r/2); modes leaving the band are dropped."""
        out = np.zeros_like(S)
        rows = S.shape[-2]
        for m in range(self.Mx + 1):
            out[..., : rows - m, m] = S[..., m:, m]
        return out

    # -- right-hand side -------------------------------------------------------------------------------
    def rhs(self, S: np.ndarray, s: float, check: bool = False) -> np.ndarray:
        """d S / ds in the sheared frame at frame time s (Eqs. (1)-(6)); ``check`` raises on unphysical fields."""
        U = ((S - self.base_state()).reshape(4, -1) * _D_INV[:, None]).T
        return (self.rhs_modes(np.ascontiguousarray(U), s, check).T * _D[:, None]).reshape(S.shape)

    def rhs_modes(self, U: np.ndarray, s: float, check: bool = False) -> np.ndarray:
        """The right-hand side on the integrator's layout: U (modes, 4) complex is the disturbance S - phi_0 in
        the basis D^-1 = diag(1, -i, -i, 1) where the linear blocks are real; returns d U / ds in the same layout.

        Grid coefficients carry the sign (-1)^(m+n) of the corner origin and the factor D; both are folded into
        the multipliers of the values and the derivatives i k_x, i K_y(s), so a right-hand side is three batched
        inverse and two forward real FFTs plus the pointwise algebra of Eqs. (4)-(6)."""
        eps, M = self.eps, self._modes
        ky = (self.ky[:, None] - eps * s * self.kx[None, :]).ravel()
        G = U.T * self._dsign  # (4, modes): grid coefficients of the disturbance
        G[0, self._mean] += self.nu0
        G[3, self._mean] += self.theta0
        buf = self._inbuf
        buf[:, self._rows, : self.Mx + 1] = np.concatenate([G, G * self._ikx_flat, G * (1j * ky)]).reshape(
            (12,) + self.band_shape
        )
        f = self._irfft_buf(buf)
        nu, up, w, th, nux, upx, wx, thx, nuy, upy, wy, thy = f
        if check and not (th.min() > 0.0 and nu.min() > 0.0 and nu.max() < self.nu_limit):
            raise _Unphysical(self.physical_message(nu, th))
        p, xi, eta, kappa, lam, nu2g = self._transport_grid(nu)
        sq = np.sqrt(th)
        hes = eta * sq
        hes *= 0.5  # eta theta^(1/2) / 2
        div = upx + wy
        d = upx - wy  # 2 e_xx = -2 e_yy
        exy = upy + eps
        exy += wx  # 2 e_xy (total velocity)
        iso = p * th
        xi *= sq
        xi *= div
        iso -= xi  # p theta - xi theta^(1/2) div v, Eq. (4)
        half = hes * d
        out7 = self._out7
        np.multiply(nu, up, out=out7[0])
        np.multiply(nu, w, out=out7[1])
        np.subtract(iso, half, out=out7[2])  # P_xx
        np.multiply(hes, exy, out=out7[3])
        np.negative(out7[3], out=out7[3])  # P_xy
        np.add(iso, half, out=out7[4])  # P_yy
        lam *= th
        qx = np.multiply(kappa, thx, out=out7[5])  # q, Eq. (5)
        nux *= lam
        qx += nux
        qx *= sq
        np.negative(qx, out=qx)
        qy = np.multiply(kappa, thy, out=out7[6])
        nuy *= lam
        qy += nuy
        qy *= sq
        np.negative(qy, out=qy)
        F = self._rfft_band(out7)  # (7, modes), grid sign removed
        ikx, iky = self._ikx_flat, 1j * ky
        out = np.empty((M, 4), complex)
        out[:, 0] = -(ikx * F[0] + iky * F[1])
        div_in = self._inbuf3
        fl = np.stack([ikx * F[2] + iky * F[3], ikx * F[3] + iky * F[4], ikx * F[5] + iky * F[6]])
        div_in[:, self._rows, : self.Mx + 1] = (fl * self._sign_flat).reshape((3,) + self.band_shape)
        Dv = self._irfft_buf(div_in)
        inv = 1.0 / nu
        r3 = self._out3
        r_u = np.multiply(w, upy, out=r3[0])  # Eq. (2), x: -(u' d_x u' + w (eps + d_y u')) - div P_x / nu
        r_u += eps * w
        upx *= up
        r_u += upx
        Dv[0] *= inv
        r_u += Dv[0]
        np.negative(r_u, out=r_u)
        r_w = np.multiply(up, wx, out=r3[1])  # Eq. (2), y
        wy_w = w * wy
        r_w += wy_w
        Dv[1] *= inv
        r_w += Dv[1]
        np.negative(r_w, out=r_w)
        # P : grad v = P_xx d_x u + P_yy d_y w + P_xy (2 e_xy) = iso div - hes (d^2 + (2 e_xy)^2)
        d *= d
        exy *= exy
        d += exy
        d *= hes
        pgv = iso * div
        pgv -= d
        chi = 4.0 * th
        div *= sq
        div *= 3.0 * SQPI2
        chi -= div
        chi *= nu2g
        chi *= sq
        chi *= self.ce  # Eq. (6)
        pgv += Dv[2]
        pgv += chi
        pgv *= inv
        r_t = np.multiply(up, thx, out=r3[2])  # Eq. (3)
        thy *= w
        r_t += thy
        pgv *= 2.0
        r_t += pgv
        np.negative(r_t, out=r_t)
        R = self._rfft_band(r3)
        out[:, 1] = -1j * R[0]
        out[:, 2] = -1j * R[1]
        out[:, 3] = R[2]
        return out

    def _transport_grid(self, nu: np.ndarray) -> tuple[np.ndarray, ...]:
        """Table 1 and Eq. (7) on the grid with the e-dependent constants folded: p, xi, eta, kappa, lambda, nu^2 g."""
        c = self._tc
        om = 1.0 - nu
        a = 1.0 - (7.0 / 16.0) * nu
        inv_om2 = 1.0 / (om * om)
        g = a * inv_om2
        ig = (om * om) / a
        nu2g = nu * nu * g
        p = 0.5 * nu + c["p"] * nu2g
        xi = c["xi"] * nu2g
        eta = c["e1"] * ig + c["e2"] * nu + c["e3"] * nu2g
        kappa = c["k1"] * ig + c["k2"] * nu + c["k3"] * nu2g
        dnu2g = (2.0 * nu * a - (7.0 / 16.0) * nu * nu) * inv_om2 + 2.0 * nu2g / om
        lam = c["l0"] * (4.0 * ig / nu + c["l1"]) * dnu2g
        return p, xi, eta, kappa, lam, nu2g

    def _irfft_buf(self, buf: np.ndarray) -> list[np.ndarray]:
        """Inverse real FFTs of a stack of rfft2-layout coefficients, in chunks of FFT_CHUNK fields; the grid fields
        as a list (views into the chunks' outputs, no copy)."""
        out: list[np.ndarray] = []
        for i in range(0, buf.shape[0], FFT_CHUNK):
            out.extend(sfft.irfft2(buf[i : i + FFT_CHUNK], s=(self.Ny, self.Nx), norm="forward", workers=self.workers))
        return out

    def _rfft_band(self, f: np.ndarray) -> np.ndarray:
        """Forward real FFTs of a stack of grid fields, restricted to the band: (k, modes), centred coefficients."""
        k = f.shape[0]
        out = np.empty((k, self._modes), complex)
        for i in range(0, k, FFT_CHUNK):
            F = sfft.rfft2(f[i : i + FFT_CHUNK], norm="forward", workers=self.workers)
            out[i : i + FFT_CHUNK] = F[:, self._rows, : self.Mx + 1].reshape(F.shape[0], -1)
        out *= self._sign_flat
        return out

    def physical_message(self, nu: np.ndarray, th: np.ndarray) -> str:
        """Why fields are unphysical ('' if they are not)."""
        return unphysical(nu, th, self.nu_limit)

    def resolution_message(self, S: np.ndarray) -> str:
        """Under-resolution: the outer third of the band (|n| > 2My/3 or m > 2Mx/3) holds more than
        resolution_tol of the largest non-mean coefficient, and more than round-off (1e-14 of the mean fields)
        ('' if resolved, decayed to round-off, or the check is off)."""
        tol = self.params.resolution_tol
        if tol is None:
            return ""
        a = np.abs(S).max(axis=0)
        floor = 1e-14 * float(a[self.My, 0])
        a[self.My, 0] = 0.0
        outer = (np.abs(self.n)[:, None] > (2 * self.My) // 3) | (self.m[None, :] > (2 * self.Mx) // 3)
        big, edge = a.max(), a[outer].max()
        if big > 0.0 and edge > tol * big and edge > floor:
            return (
                f"under-resolved (increase Nx, Ny): the outer third of the band holds {edge / big:.2e} "
                f"of the largest mode (> resolution_tol={tol:g})"
            )
        return ""

    # -- diagnostics -----------------------------------------------------------------------------------
    def mass(self, S: np.ndarray) -> float:
        """Total mass int nu dx dy (units m)."""
        return float(S[0, self.My, 0].real * self.Lx * self.Ly)

    def density_profile(self, S: np.ndarray) -> np.ndarray:
        """x-averaged density <nu>_x (y_j), shape (Ny,) (the same in the sheared and the lab frame)."""
        return np.real(np.exp(1j * self.y[:, None] * self.ky[None, :]) @ S[0, :, 0])

    def x_variance(self, S: np.ndarray) -> np.ndarray:
        """<(nu - <nu>_x)^2>_x (y_j), shape (Ny,) (Parseval on every row; the same in both frames)."""
        rows = np.exp(1j * self.y[:, None] * self.ky[None, :]) @ S[0]  # (Ny, Mx+1): x-spectra of the rows
        return 2.0 * np.sum(np.abs(rows[:, 1:]) ** 2, axis=1)

    # -- linearisation ---------------------------------------------------------------------------------
    def _linear_constants(self) -> dict:
        nu0, th0, eps = self.nu0, self.theta0, self.eps
        tr = transport(nu0, self.e, self.delta)
        dtr = transport_derivatives(nu0, self.e, self.delta)
        s0 = math.sqrt(th0)
        G = nu0 * nu0 * tr["g"]
        c = {
            "pp": dtr["p"] * th0,
            "p": tr["p"],
            "xs": tr["xi"] * s0,
            "es": tr["eta"] * s0,
            "ed": 0.5 * eps * dtr["eta"] * s0,
            "et": 0.25 * eps * tr["eta"] / s0,
            "lam": tr["lambda"] * th0 * s0,
            "kap": tr["kappa"] * s0,
        }
        c["A"] = -tr["p"] * th0 + 3.0 * self.ce * SQPI2 * G * th0
        c["Tn"] = eps * (-c["ed"]) + 4.0 * self.ce * dtr["nu2g"] * th0 * s0
        c["TT"] = eps * (-c["et"]) + 6.0 * self.ce * G * s0
        return c

    def real_block(self, kx: np.ndarray, ky: np.ndarray) -> np.ndarray:
        """L'(K) = D^-1 L(K) D, D = diag(1, i, i, 1): the real form of the 4x4 linearisation at phi_0 of a mode
        of lab wavevector K = (kx, ky), shape kx.shape + (4, 4) (broadcast)."""
        c, nu0, eps = self._lin, self.nu0, self.eps
        kx, ky = np.broadcast_arrays(np.asarray(kx, float), np.asarray(ky, float))
        zero = np.zeros(kx.shape)
        K2 = kx * kx + ky * ky
        hp, hm = c["xs"] + 0.5 * c["es"], c["xs"] - 0.5 * c["es"]
        rxx = (c["pp"] + zero, hp * kx, hm * ky, c["p"] + zero)
        ryy = (c["pp"] + zero, hm * kx, hp * ky, c["p"] + zero)
        rxy = (-c["ed"] + zero, 0.5 * c["es"] * ky, 0.5 * c["es"] * kx, -c["et"] + zero)
        J = np.zeros(kx.shape + (4, 4))
        J[..., 0, 1] = nu0 * kx
        J[..., 0, 2] = nu0 * ky
        for j in range(4):
            J[..., 1, j] = -(kx * rxx[j] + ky * rxy[j]) / nu0
            J[..., 2, j] = -(kx * rxy[j] + ky * ryy[j]) / nu0
        J[..., 1, 2] -= eps
        f = -2.0 / nu0
        J[..., 3, 0] = f * (c["Tn"] + K2 * c["lam"])
        J[..., 3, 1] = f * (c["A"] * kx + eps * c["es"] * ky)
        J[..., 3, 2] = f * (c["A"] * ky + eps * c["es"] * kx)
        J[..., 3, 3] = f * (c["TT"] + K2 * c["kap"])
        return J

    def linear_block(self, kx: np.ndarray | float, ky: np.ndarray | float) -> np.ndarray:
        """4x4 complex L(K): d c/ds = L(K(s)) c for a small disturbance c exp(i K.r) + c.c. at phi_0, written
        out by hand from Eqs. (1)-(6) (components (nu, u', w, theta))."""
        d = np.array([1.0, 1j, 1j, 1.0])
        return self.real_block(kx, ky) * d[:, None] / d[None, :]

    def band_blocks(self, s: float) -> np.ndarray:
        """Real blocks L'(K(s)) of every band label, shape (2My+1, Mx+1, 4, 4)."""
        return self.real_block(np.broadcast_to(self.kx[None, :], self.band_shape), self.wavevector_y(s))


# ----------------------------------------------------------------------------------------------------
# Exponential RK4
# ----------------------------------------------------------------------------------------------------
_HORNER = 10  # Taylor degree of phi_3 on h L / 2^j with |h L / 2^j| <= 1/2: truncation < 1e-15


def phi_functions(A: np.ndarray) -> tuple[np.ndarray, ...]:
    """(exp(A/2), phi_1(A/2), exp(A), phi_1(A), phi_2(A), phi_3(A)) for a stack of real square matrices.

    phi_3 of X = A / 2^j (infinity norm <= 1/2) by Horner's rule, phi_2, phi_1, exp from phi_k = I/k! + X phi_(k+1);
    then j doublings phi_k(2X) = 2^-k [exp(X) phi_k(X) + sum_(l=1..k) phi_l(X) / (k-l)!]."""
    n = A.shape[-1]
    eye = np.eye(n)
    nrm = float(np.abs(A).sum(axis=-1).max()) if A.size else 0.0
    j = max(1, math.ceil(math.log2(2.0 * nrm))) if nrm > 0.25 else 1
    X = A / 2.0**j
    P = eye / math.factorial(_HORNER + 3) + 0.0 * X
    for q in range(_HORNER - 1, -1, -1):
        P = X @ P + eye / math.factorial(q + 3)
    p3 = P
    p2 = X @ p3 + eye / 2.0
    p1 = X @ p2 + eye
    E = X @ p1 + eye
    half = None
    for level in range(j):
        if level == j - 1:
            half = (E, p1)
        Z = E @ np.concatenate([E, p1, p2, p3], axis=-1)
        E, p1, p2, p3 = (
            Z[..., :n],
            0.5 * (Z[..., n : 2 * n] + p1),
            0.25 * (Z[..., 2 * n : 3 * n] + p1 + p2),
            0.125 * (Z[..., 3 * n :] + 0.5 * p1 + p2 + p3),
        )
    return half[0], half[1], E, p1, p2, p3


class ETDRK4:
    """Exponential RK4 (Cox & Matthews 2002) in the sheared frame with remaps, for ``Hydro2D``.

    One step from frame time s over h: L = L(K(s + h/2)) per mode (real form), u = S - phi_0,
    N(u, s) = F(phi_0 + u, s) - L u, and
        a = E2 u + Q N(u, s),    b = E2 u + Q N(a, s + h/2),    c = E2 a + Q (2 N(b, s + h/2) - N(u, s)),
        u' = E u + f1 N(u, s) + f2 (N(a) + N(b)) + f3 N(c, s + h),
    E = exp(hL), E2 = exp(hL/2), Q = h/2 phi_1(hL/2), f1 = h (phi_1 - 3 phi_2 + 4 phi_3), f2 = h (2 phi_2 - 4 phi_3),
    f3 = h (4 phi_3 - phi_2).  The mean density coefficient is carried unchanged (its right-hand side is
    exactly zero), so the mass is conserved bit for bit.

    Step lattice and phase cache.  The steps run on a lattice of the remap period: P (even) steps of
    h0 = t_r / P <= dt per period, s_j = -t_r/2 + j h0 (s = 0, the start, is s_(P/2)).  The blocks depend on s only
    through K_y(s) = k_y - eps s k_x, so the P phases of a period repeat after every remap and their
    phi-functions (seven real 4x4 matrices per mode, 896 bytes, held as block-diagonal sparse matrices) are
    computed once and kept, up to ``cache_mb`` megabytes; phases beyond the cap are recomputed at every use (same
    values, bit for bit).  An output time
    off the lattice is reached by a shortened step and the lattice rejoined by another (both computed afresh).
    """

    def __init__(self, model: Hydro2D, S: np.ndarray, dt: float | None = None, cache_mb: float | None = None):
        """Start at t = 0 (sheared frame = lab frame) from the band state S; ``dt`` overrides the model's step,
        ``cache_mb`` the memory cap of the phase cache (default PHI_CACHE_MB; 0 disables the cache).  A run
        resumes from a checkpoint with ``set_state``."""
        self.model = model
        dt = model.dt if dt is None else finite_real("dt", dt)
        if not dt > 0.0:
            raise ParameterError(f"dt={dt:g}: must be > 0")
        cache_mb = PHI_CACHE_MB if cache_mb is None else finite_real("cache_mb", cache_mb)
        if not 0.0 <= cache_mb <= 1e6:
            raise ParameterError(f"cache_mb={cache_mb:g}: must satisfy 0 <= cache_mb <= 1e6")
        self.dt = dt
        self.P = 2 * max(1, math.ceil(model.t_r / (2.0 * dt) - 1e-9))
        self.h0 = model.t_r / self.P
        self.cap_bytes = int(cache_mb * 2**20)
        self._cache: dict[int, tuple[np.ndarray, ...]] = {}
        self._cached_bytes = 0
        self.cache_stats = {"hits": 0, "misses": 0, "fresh": 0}
        self.S0 = model.base_state()
        self.set_state({"S": S, "t": 0.0, "step": 0, "remaps": 0})

    # -- state -----------------------------------------------------------------------------------------
    def state(self) -> dict:
        """Everything needed to resume bit-identically: band state, time, step count, number of remaps."""
        return {"S": self.S.copy(), "t": self.t, "step": self.steps, "remaps": self.remaps}

    def set_state(self, st: dict) -> None:
        """Restore a ``state()`` (the frame time t - remaps t_r must lie in [-t_r/2, t_r/2])."""
        S = np.array(st["S"], complex)
        if S.shape != (4,) + self.model.band_shape:
            raise ParameterError(f"state S: shape {S.shape} must be {(4,) + self.model.band_shape}")
        t, remaps = finite_real("t", st["t"]), int(st["remaps"])
        if abs(t - remaps * self.model.t_r) > 0.5 * self.model.t_r * (1.0 + 1e-12):
            raise ParameterError(f"state: t={t:g} with remaps={remaps} is outside the remap period")
        self.S, self.t = S, t
        self.steps, self.remaps = int(st["step"]), remaps

    def lab_fields(self) -> np.ndarray:
        """The current fields (4, Ny, Nx) (nu, u', w, theta) on the lab grid."""
        return self.model.to_lab(self.S, self.s)

    @property
    def s(self) -> float:
        """Frame time, t - remaps * t_r, in [-t_r/2, t_r/2]."""
        return self.t - self.remaps * self.model.t_r

    def cache_info(self) -> dict:
        """Phases per remap period, phases held, their memory against the cap, hits / misses / fresh steps."""
        nbytes = self._cached_bytes
        M = self.model._modes
        per = 7 * (16 * 8 * M + 4 * M + 4 * (M + 1))  # float64 blocks, int32 block indices and pointers
        return {"phases_per_period": self.P, "h0": self.h0, "phases_cached": len(self._cache), "bytes": nbytes,
                "bytes_per_phase": per, "bytes_all_phases": per * self.P, "cap_bytes": self.cap_bytes,
                **self.cache_stats}  # fmt: skip

    # -- one step --------------------------------------------------------------------------------------
    def _U(self) -> np.ndarray:
        """The disturbance S - phi_0 in the real-block basis, layout (modes, 4) complex."""
        return np.ascontiguousarray(((self.S - self.S0).reshape(4, -1) * _D_INV[:, None]).T)

    def _set_U(self, U: np.ndarray) -> None:
        mean = self.S[0, self.model.My, 0]
        self.S = self.S0 + (U.T * _D[:, None]).reshape(self.S.shape)
        self.S[0, self.model.My, 0] = mean

    def _phis(self, h: float, s_mid: float) -> tuple[np.ndarray, ...]:
        """(E2, Q, phi_1, phi_2, f1, f2, f3) of h L(K(s_mid)) for every mode (the step's seven real 4x4 stacks)."""
        L = self.model.band_blocks(s_mid).reshape(-1, 4, 4)
        E2, q1, _, p1, p2, p3 = phi_functions(h * L)
        stacks = (E2, 0.5 * h * q1, p1, p2, h * (p1 - 3.0 * p2 + 4.0 * p3), h * (2.0 * p2 - 4.0 * p3),
                  h * (4.0 * p3 - p2))  # fmt: skip
        return tuple(_block_diagonal(A) for A in stacks)

    def _lattice_phis(self, j: int) -> tuple[np.ndarray, ...]:
        hit = self._cache.get(j)
        if hit is not None:
            self.cache_stats["hits"] += 1
            return hit
        self.cache_stats["misses"] += 1
        ph = self._phis(self.h0, -0.5 * self.model.t_r + (j + 0.5) * self.h0)
        size = sum(a.data.nbytes + a.indices.nbytes + a.indptr.nbytes for a in ph)
        if self._cached_bytes + size <= self.cap_bytes:
            self._cache[j] = ph
            self._cached_bytes += size
        return ph

    def _step(self, h: float, s: float, ph: tuple[np.ndarray, ...]) -> None:
        """The scheme of the class docstring written on F = L u + N (no L u to subtract at each stage): with
        z = hL, Q L = E2 - I, f1 L = E - 3 phi_1 + 4 phi_2, f2 L = 2 phi_1 - 4 phi_2, f3 L = 4 phi_2 - phi_1 - I,
            a = u + Q F(u),   b = a - E2 Q F(u) + Q F(a),   c = E2 (u + a - 2b) + 2b - u + Q (2 F(b) - F(u)),
            u' = phi_1 (3u - 2(a + b) + c) - 4 phi_2 (u - (a + b) + c) + c + f1 F(u) + f2 (F(a) + F(b)) + f3 F(c)."""
        E2, Q, p1, p2, f1, f2, f3 = ph
        rhs = self.model.rhs_modes
        u = self._U()
        Fu = rhs(u, s, check=True)
        QFu = _mv(Q, Fu)
        a = u + QFu
        Fa = rhs(a, s + 0.5 * h)
        b = _mv(Q, Fa)
        b -= _mv(E2, QFu)
        b += a
        Fb = rhs(b, s + 0.5 * h)
        w = u + a
        w -= 2.0 * b
        c = _mv(E2, w)
        w = 2.0 * Fb
        w -= Fu
        c += _mv(Q, w)
        c += 2.0 * b
        c -= u
        Fc = rhs(c, s + h)
        ab = a + b
        w = 3.0 * u
        w -= 2.0 * ab
        w += c
        new = _mv(p1, w)
        w = u - ab
        w += c
        w *= 4.0
        new -= _mv(p2, w)
        new += c
        new += _mv(f1, Fu)
        Fa += Fb
        new += _mv(f2, Fa)
        new += _mv(f3, Fc)
        self._set_U(new)

    # -- advancing -------------------------------------------------------------------------------------
    def advance(self, t_end: float) -> None:
        """Step to t_end (>= t) on the step lattice (steps h0 <= dt, every remap time (j + 1/2) t_r a lattice
        point), with shortened steps to land on an off-lattice t_end.  Raises BlowUp (step, time) if the fields
        leave the physical domain."""
        t_end = finite_real("t_end", t_end)
        if t_end < self.t:
            raise ParameterError(f"t_end={t_end:g}: must be >= the current time {self.t:g}")
        if (t_end - self.t) / self.dt > MAX_STEPS:
            raise ParameterError(f"t_end={t_end:g}: more than {MAX_STEPS:.0e} steps of dt={self.dt:g} in one advance")
        t_r, h0, P = self.model.t_r, self.h0, self.P
        snap = 1e-9 * h0
        while self.t < t_end - snap:
            base = self.remaps * t_r - 0.5 * t_r  # time of lattice point 0 of this period
            x = (self.t - base) / h0
            j = round(x)
            on = abs(x - j) <= 1e-9
            nxt = j + 1 if on else math.floor(x) + 1
            t_next = base + nxt * h0
            if t_end >= t_next - snap:
                target, lattice = t_next, True
            else:
                target, lattice = t_end, False
            s = self.t - self.remaps * t_r
            if on and lattice:
                h, s = h0, -0.5 * t_r + j * h0
                ph = self._lattice_phis(j)
            else:
                h = target - self.t
                self.cache_stats["fresh"] += 1
                ph = self._phis(h, s + 0.5 * h)
            try:
                self._step(h, s, ph)
            except _Unphysical as exc:
                raise BlowUp(f"blow-up at t={self.t:.6g} (step {self.steps}): {exc}", self.steps, self.t) from None
            self.steps += 1
            if lattice and nxt == P:
                self.S = self.model.remap(self.S)
                self.remaps += 1
                self.t = self.remaps * t_r - 0.5 * t_r
            else:
                self.t = target


def _block_diagonal(A: np.ndarray) -> sparse.bsr_matrix:
    """A stack of real 4x4 blocks (modes, 4, 4) as one block-diagonal sparse matrix (BSR: a compiled product
    about twice as fast as numpy's stacked matmul on 4x4 blocks)."""
    M = A.shape[0]
    return sparse.bsr_matrix((np.ascontiguousarray(A), np.arange(M), np.arange(M + 1)), shape=(4 * M, 4 * M))


def _mv(A: sparse.bsr_matrix, U: np.ndarray) -> np.ndarray:
    """Real blocks (block-diagonal, 4x4) times complex vectors (modes, 4), real and imaginary parts at once."""
    V = A @ U.view(float).reshape(4 * U.shape[0], 2)
    return V.reshape(U.shape[0], 8).view(complex)


def run(
    integrator: ETDRK4,
    times: Iterable[float],
    callback: Callable[[float, np.ndarray], None] | None = None,
) -> ETDRK4:
    """Advance to every output time (increasing, >= the current time) and call ``callback(t, fields)`` with the
    lab-frame fields (4, Ny, Nx) (nu, u', w, theta) at each.  The fields and the resolution are checked at every
    output; a failure raises BlowUp whose ``partial`` is the integrator state at the last good output."""
    model = integrator.model
    last_good = integrator.state()
    for T in times:
        try:
            integrator.advance(T)
        except BlowUp as exc:
            exc.partial = last_good
            raise
        fields = integrator.lab_fields()
        where = f"at t={integrator.t:.6g} (step {integrator.steps})"
        msg = model.physical_message(fields[0], fields[3])
        if msg:
            raise BlowUp(f"blow-up {where}: {msg}", integrator.steps, integrator.t, last_good)
        msg = model.resolution_message(integrator.S)
        if msg:
            raise BlowUp(f"{msg} {where}", integrator.steps, integrator.t, last_good)
        last_good = integrator.state()
        if callback is not None:
            callback(integrator.t, fields)
    return integrator
