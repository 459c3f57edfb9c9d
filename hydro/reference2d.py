"""Plain numpy reference of the 2D direct simulation (tests and benchmarks use it against hydro2d).

The same equations (Eqs. (1)-(6) in the sheared frame, see hydro2d) and the same pseudo-spectral
semi-discretisation, written the obvious way: full complex FFTs (numpy.fft.fft2) of the fields on the
Nx x Ny grid, a 2/3-rule mask |m| <= (Nx-1)//3, |n| <= (Ny-1)//3, spectral derivatives i k_x and
i K_y(s) = i (k_y - eps s k_x), products on the grid, fluxes differentiated in spectral space, and the result
masked.  Time stepping is classical RK4 with K(s) evaluated at each stage's frame time; the remap at
s = t_r/2 relabels (m, n) -> (m, n - m) as in hydro2d.  Explicit RK4 is stable only for dt below
~2.8 / max|lambda| over the band (the viscous and conductive rates at the largest K), which is the price
of its simplicity.

States are the unnormalised fft2 coefficients (4, Ny, Nx) of (nu, u', w, theta) on the grid with its
origin at the box corner (x_i, y_j) = (-Lx/2 + i Lx/Nx, -Ly/2 + j Ly/Ny).
"""

from __future__ import annotations

import math

import numpy as np

from shearband.rundir.errors import BlowUp

from .hydro2d import Hydro2DParams, ShearedBox
from .transport import SQ2PI, SQPI2, transport

__all__ = ["Reference2D"]


class Reference2D(ShearedBox):
    """RK4 pseudo-spectral integration of the sheared-frame equations, no optimisation."""

    def __init__(self, params: Hydro2DParams):
        super().__init__(params)
        self.m = np.rint(np.fft.fftfreq(self.Nx) * self.Nx).astype(int)[None, :]  # signed mode numbers
        self.n = np.rint(np.fft.fftfreq(self.Ny) * self.Ny).astype(int)[:, None]
        self.Mx, self.My = (self.Nx - 1) // 3, (self.Ny - 1) // 3
        self.mask = (np.abs(self.m) <= self.Mx) & (np.abs(self.n) <= self.My)
        self.kx = 2.0 * np.pi * self.m / self.Lx
        self.ky = 2.0 * np.pi * self.n / self.Ly

    def from_fields(self, f: np.ndarray) -> np.ndarray:
        """Masked fft2 coefficients of fields (4, Ny, Nx) on the sheared-frame grid."""
        return np.fft.fft2(np.asarray(f, float)) * self.mask

    def fields(self, F: np.ndarray) -> np.ndarray:
        """Fields (4, Ny, Nx) on the sheared-frame grid."""
        return np.fft.ifft2(F).real

    def rhs(self, F: np.ndarray, s: float) -> np.ndarray:
        """d F / ds at frame time s: Eqs. (1)-(3) with the base-flow advection removed by the sheared frame."""
        eps, mask = self.eps, self.mask
        ikx = 1j * self.kx * mask
        iky = 1j * (self.ky - eps * s * self.kx) * mask

        def grid(G: np.ndarray) -> np.ndarray:
            return np.fft.ifft2(G).real

        def spec(f: np.ndarray) -> np.ndarray:
            return np.fft.fft2(f)

        nu, up, w, th = grid(F)
        nux, upx, wx, thx = grid(ikx * F)
        nuy, upy, wy, thy = grid(iky * F)
        if not (np.all(np.isfinite(nu)) and np.all(np.isfinite(th)) and th.min() > 0.0 and nu.min() > 0.0):
            raise BlowUp(f"reference: unphysical fields at s={s:.6g}")
        tr = transport(nu, self.e, self.delta)
        sq = np.sqrt(th)
        # velocity gradient G_ij = d_j v_i of the total velocity (d_y u = eps + d_y u')
        gxx, gxy, gyx, gyy = upx, eps + upy, wx, wy
        div = gxx + gyy
        exx, eyy, exy = gxx - 0.5 * div, gyy - 0.5 * div, 0.5 * (gxy + gyx)
        iso = tr["p"] * th - tr["xi"] * sq * div  # Eq. (4)
        pxx = iso - tr["eta"] * sq * exx
        pyy = iso - tr["eta"] * sq * eyy
        pxy = -tr["eta"] * sq * exy
        qx = -tr["kappa"] * sq * thx - tr["lambda"] * th * sq * nux  # Eq. (5)
        qy = -tr["kappa"] * sq * thy - tr["lambda"] * th * sq * nuy
        chi = (1.0 - self.e**2) / (4.0 * SQ2PI) * nu**2 * tr["g"] * sq * (4.0 * th - 3.0 * SQPI2 * sq * div)  # Eq. (6)
        div_px = grid(ikx * spec(pxx) + iky * spec(pxy))
        div_py = grid(ikx * spec(pxy) + iky * spec(pyy))
        div_q = grid(ikx * spec(qx) + iky * spec(qy))
        r_nu = -(ikx * spec(nu * up) + iky * spec(nu * w))  # Eq. (1), conservative
        r_u = -(up * gxx + w * gxy) - div_px / nu  # Eq. (2)
        r_w = -(up * gyx + w * gyy) - div_py / nu
        p_grad_v = pxx * gxx + pxy * gxy + pxy * gyx + pyy * gyy
        r_th = -(up * thx + w * thy) - (2.0 / nu) * (p_grad_v + div_q + chi)  # Eq. (3)
        out = np.stack([r_nu, spec(r_u), spec(r_w), spec(r_th)])
        return out * mask

    def rk4_step(self, F: np.ndarray, s: float, h: float) -> np.ndarray:
        """Classical RK4 over [s, s + h]."""
        k1 = self.rhs(F, s)
        k2 = self.rhs(F + 0.5 * h * k1, s + 0.5 * h)
        k3 = self.rhs(F + 0.5 * h * k2, s + 0.5 * h)
        k4 = self.rhs(F + h * k3, s + h)
        return F + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def remap(self, F: np.ndarray) -> np.ndarray:
        """(m, n) -> (m, n - m), (-1)^m for the corner origin; sources outside the band are zero."""
        out = np.zeros_like(F)
        for j, m in enumerate(self.m[0]):
            if abs(m) > self.Mx:
                continue
            for i, n in enumerate(self.n[:, 0]):
                src = n + m
                if abs(n) <= self.My and abs(src) <= self.My:
                    out[:, i, j] = F[:, src % self.Ny, j] * (-1.0) ** m
        return out

    def integrate(self, F: np.ndarray, t_end: float, dt: float) -> tuple[np.ndarray, float]:
        """From t = 0 to t_end with steps <= dt ending on every remap time (j + 1/2) t_r; returns (F, frame time)."""
        t, remaps = 0.0, 0
        while t < t_end:
            t_remap = (remaps + 0.5) * self.t_r
            b = min(t_end, t_remap)
            n = max(1, math.ceil((b - t) / dt - 1e-9))
            h = (b - t) / n
            a = t
            for i in range(n):
                F = self.rk4_step(F, a + i * h - remaps * self.t_r, h)
            t = b
            if t >= t_remap:
                F = self.remap(F)
                remaps += 1
        return F, t - remaps * self.t_r
