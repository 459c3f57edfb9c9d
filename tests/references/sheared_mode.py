"""Independent reference: one sheared-frame Fourier mode of the linearised hydrodynamics about phi_0.

Written from the paper alone (Saitoh & Hayakawa, Eqs. (1)-(7), Table 1).  Units: mass m, length d, time
2d/U; eps = 2d/L, tau = eps^2 t, k = eps q.  Component order (nu, u, w, theta).

A disturbance phi_hat(t) exp(i k(t).r) of the homogeneous shear state phi_0 = (nu_0, eps y, 0, theta_0), with
k(t) = (k_x, k_y - eps t k_x), obeys d phi_hat/dt = L(k(t)) phi_hat.  L is written out by hand below; with
v = (u, w), S = theta_0^(1/2), primes d/dnu at nu_0, div v = i(k_x u + k_y w):

    (1)  d nu/dt = -nu_0 div v
    (2)  du/dt = -eps w - (i/nu_0)(k_x dP_xx + k_y dP_xy),   dw/dt = -(i/nu_0)(k_x dP_xy + k_y dP_yy)
    (4)  dP_xx,yy = p' theta_0 nu + p theta - xi S div v -/+ eta S i(k_x u - k_y w)/2
         dP_xy    = -eta' S eps nu/2 - eta eps theta/(4 S) - eta S i(k_y u + k_x w)/2
    (3)  dtheta/dt = (2/nu_0) [-d(P:grad v) - div q - d chi]
         d(P:grad v) = p theta_0 div v - i eta S eps (k_y u + k_x w) - eta' S eps^2 nu/2 - eta eps^2 theta/(4 S)
    (5)  div q = |k|^2 (kappa S theta + lambda theta_0 S nu)
    (6)  d chi = C [4 (nu^2 g)' theta_0 S nu + nu_0^2 g (6 S theta - 3 sqrt(pi/2) theta_0 div v)],
         C = (1 - e^2) / (4 sqrt(2 pi))

(the base-state terms drop because phi_0 is steady: eta S eps^2/2 = 4 C nu_0^2 g theta_0 S fixes e from theta_0).
L(k) = C0 + k_x A_x + k_y A_y + k_x^2 B_xx + k_x k_y B_xy + k_y^2 B_yy, so along k(t) it is a quadratic
polynomial in t.  That makes a Taylor-series integrator natural: with y(t0 + s) = sum_n c_n s^n and
L(t0 + s) = M0 + s M1 + s^2 M2, (n + 1) c_(n+1) = M0 c_n + M1 c_(n-1) + M2 c_(n-2) exactly.  It is run in
fixed-point big-integer arithmetic (2^-bits resolution relative to the renormalised solution, log of the norm
accumulated separately), which is exact apart from one rounding per product: extended precision at a few
times the speed of mpmath objects.  mpmath is used for the coefficients, the energy balance and the eigenvectors.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

import mpmath
import numpy as np

Matrix = list[list[Any]]
_NAMES = ("C0", "Ax", "Ay", "Bxx", "Bxy", "Byy")


# --------------------------------------------------------------------------------------------------------------
# Table 1, Eq. (7) and their nu-derivatives, in mpmath (any working precision)
# --------------------------------------------------------------------------------------------------------------


def _transport_mp(nu: Any, e: Any) -> dict[str, Any]:
    """Table 1 with Eq. (7), and d/dnu of p, eta and nu^2 g, differentiated by hand (mpmath numbers)."""
    pi = mpmath.pi
    sq2pi = mpmath.sqrt(2 * pi)
    sqpi2 = mpmath.sqrt(pi / 2)
    g = (1 - 7 * nu / 16) / (1 - nu) ** 2
    dg = (25 - 7 * nu) / (16 * (1 - nu) ** 3)
    n2g = nu**2 * g
    dn2g = nu * (32 - 21 * nu + 7 * nu**2) / (16 * (1 - nu) ** 3)
    p = nu / 2 + (1 + e) * n2g / 2
    dp = mpmath.mpf(1) / 2 + (1 + e) * dn2g / 2
    xi = (1 + e) * n2g / sq2pi
    a1 = 1 / (7 - 3 * e)
    a2 = (1 + e) * (3 * e + 1) / (4 * (7 - 3 * e))
    a3 = ((1 + e) * (3 * e - 1) / (8 * (7 - 3 * e)) + 1 / pi) * (1 + e)
    eta = sqpi2 * (a1 / g + a2 * nu + a3 * n2g)
    deta = sqpi2 * (-a1 * dg / g**2 + a2 + a3 * dn2g)
    kappa = sq2pi * (
        1 / (g * (1 + e) * (19 - 15 * e))
        + 3 * (2 * e**2 + e + 1) / (8 * (19 - 15 * e)) * nu
        + (9 * (1 + e) * (2 * e - 1) / (32 * (19 - 15 * e)) + 1 / (4 * pi)) * (1 + e) * n2g
    )
    lam = -sqpi2 * 3 * e * (1 - e) / (16 * (19 - 15 * e)) * (4 / (nu * g) + 3 * (1 + e)) * dn2g
    return {"g": g, "n2g": n2g, "dn2g": dn2g, "p": p, "dp": dp, "xi": xi, "eta": eta, "deta": deta,
            "kappa": kappa, "lambda": lam}


def restitution(nu0: float, theta0: float, eps: float, dps: int = 30) -> Any:
    """e in (0, 1) making phi_0 steady: (1 - e^2) nu_0^2 g theta_0 = sqrt(pi/2) eta(nu_0, e) eps^2 (mpmath)."""
    with mpmath.workdps(dps + 10):
        nu, th, ep = mpmath.mpf(nu0), mpmath.mpf(theta0), mpmath.mpf(eps)

        def residual(e: Any) -> Any:
            tr = _transport_mp(nu, e)
            return (1 - e**2) * tr["n2g"] * th - mpmath.sqrt(mpmath.pi / 2) * tr["eta"] * ep**2

        # residual < 0 at e = 1 and, for theta_0 = O(1) and small eps, > 0 well below: bracket next to e = 1
        lo, hi = mpmath.mpf("1e-6"), mpmath.mpf(1)
        grid = [lo + (hi - lo) * i / 400 for i in range(401)]
        vals = [residual(x) for x in grid]
        brackets = [i for i in range(400) if (vals[i] > 0) != (vals[i + 1] > 0)]
        if not brackets:
            raise ValueError("no e in (0, 1) gives this theta0 (theta0 too small for this eps)")
        i = brackets[-1]
        e = mpmath.findroot(residual, (grid[i], grid[i + 1]), solver="anderson")
        return +e


# --------------------------------------------------------------------------------------------------------------
# The linear operator L(k), written out by hand
# --------------------------------------------------------------------------------------------------------------


def coefficients_mp(nu0: float, theta0: float, eps: float, dps: int = 30) -> dict[str, Matrix]:
    """Matrices C0, Ax, Ay, Bxx, Bxy, Byy of L(k) (Eqs. (1)-(6) linearised at phi_0), as mpmath 4x4 lists."""
    e = restitution(nu0, theta0, eps, dps)
    with mpmath.workdps(dps):
        nu, th, ep = mpmath.mpf(nu0), mpmath.mpf(theta0), mpmath.mpf(eps)
        tr = _transport_mp(nu, e)
        s = mpmath.sqrt(th)
        j = mpmath.mpc(0, 1)
        c_chi = (1 - e**2) / (4 * mpmath.sqrt(2 * mpmath.pi))
        p, dp, xi, eta, deta = tr["p"], tr["dp"], tr["xi"], tr["eta"], tr["deta"]
        m = {name: [[mpmath.mpc(0) for _ in range(4)] for _ in range(4)] for name in _NAMES}
        c0, ax, ay, bxx, bxy, byy = (m[name] for name in _NAMES)
        # (1) continuity
        ax[0][1] = -j * nu
        ay[0][2] = -j * nu
        # (2) momentum, x: advection of the base flow by w, pressure gradient, viscous terms
        c0[1][2] = -ep
        ax[1][0] = -j * dp * th / nu
        ay[1][0] = j * deta * s * ep / (2 * nu)
        ax[1][3] = -j * p / nu
        ay[1][3] = j * eta * ep / (4 * s * nu)
        bxx[1][1] = -s * (xi + eta / 2) / nu
        byy[1][1] = -s * eta / (2 * nu)
        bxy[1][2] = -s * xi / nu
        # (2) momentum, y
        ay[2][0] = -j * dp * th / nu
        ax[2][0] = j * deta * s * ep / (2 * nu)
        ay[2][3] = -j * p / nu
        ax[2][3] = j * eta * ep / (4 * s * nu)
        bxy[2][1] = -s * xi / nu
        bxx[2][2] = -s * eta / (2 * nu)
        byy[2][2] = -s * (xi + eta / 2) / nu
        # (3) energy: viscous heating, heat flux (5), dissipation (6)
        c0[3][0] = 2 / nu * (deta * s * ep**2 / 2 - 4 * c_chi * tr["dn2g"] * th * s)
        c0[3][3] = 2 / nu * (eta * ep**2 / (4 * s) - 6 * c_chi * tr["n2g"] * s)
        bxx[3][0] = byy[3][0] = -2 / nu * tr["lambda"] * th * s
        bxx[3][3] = byy[3][3] = -2 / nu * tr["kappa"] * s
        compress = 2 / nu * j * (-p * th + 3 * mpmath.sqrt(mpmath.pi / 2) * c_chi * tr["n2g"] * th)
        ax[3][1] = ay[3][2] = compress
        ay[3][1] = ax[3][2] = 2 / nu * j * eta * s * ep
    return m


def coefficients(nu0: float, theta0: float, eps: float) -> dict[str, np.ndarray]:
    """The same six matrices in double precision (rounded from the 30-digit mpmath values)."""
    mats = coefficients_mp(nu0, theta0, eps, dps=30)
    return {name: np.array([[complex(z) for z in row] for row in mats[name]]) for name in _NAMES}


def _combine(mats: dict[str, Any], kx: Any, ky: Any) -> Any:
    return (mats["C0"] + kx * mats["Ax"] + ky * mats["Ay"] + kx * kx * mats["Bxx"] + kx * ky * mats["Bxy"]
            + ky * ky * mats["Byy"])


def operator(nu0: float, theta0: float, eps: float, kx: float, ky: float, dps: int | None = None) -> Any:
    """L(k) of d phi_hat/dt = L phi_hat, analytic (module docstring): numpy 4x4, or mpmath.matrix if dps given."""
    if dps is None:
        return _combine(coefficients(nu0, theta0, eps), kx, ky)
    mats = {name: mpmath.matrix(val) for name, val in coefficients_mp(nu0, theta0, eps, dps).items()}
    with mpmath.workdps(dps):
        return _combine(mats, mpmath.mpf(kx), mpmath.mpf(ky))


# --------------------------------------------------------------------------------------------------------------
# Sheared-frame mode: Taylor-series integration in fixed-point big-integer arithmetic
# --------------------------------------------------------------------------------------------------------------


def _fixed(z: Any, bits: int) -> tuple[int, int]:
    """Round the mpmath complex z to the nearest Gaussian integer multiple of 2^-bits."""
    z = mpmath.mpc(z)
    return int(mpmath.nint(mpmath.ldexp(z.real, bits))), int(mpmath.nint(mpmath.ldexp(z.imag, bits)))


def _sparse(mat: Any, mask: np.ndarray, bits: int) -> list[list[tuple[int, int, int]]]:
    """Rows of (column, re, im) fixed-point entries of an mpmath 4x4 matrix on the given nonzero pattern."""
    return [[(j, *_fixed(mat[i, j], bits)) for j in range(4) if mask[i, j]] for i in range(4)]


def _taylor_step(yr: list[int], yi: list[int], rows: Sequence[list[list[tuple[int, int, int]]]], bits: int,
                 max_order: int = 4000) -> tuple[list[int], list[int], int]:
    """y(t0 + h) = sum_n c_n from (n + 1) c_(n+1) = N0 c_n + N1 c_(n-1) + N2 c_(n-2), N_m = h^(m+1) M_m.

    Terms are summed until len(rows) consecutive ones vanish at the 2^-bits resolution, after which the exact
    recursion gives only zeros: the truncation error is at round-off.  Returns the new y and the order reached.
    """
    hist = [(yr, yi)] + [([0] * 4, [0] * 4) for _ in range(len(rows) - 1)]  # c_n, c_(n-1), c_(n-2)
    sr, si = list(yr), list(yi)
    zeros = 0
    for n in range(max_order):
        div = (n + 1) << bits
        half = div >> 1
        nr, ni = [0] * 4, [0] * 4
        for i in range(4):
            ar = ai = 0
            for m, rmat in enumerate(rows):
                cr, ci = hist[m]
                for j, mr, mi in rmat[i]:
                    xr, xi = cr[j], ci[j]
                    ar += mr * xr - mi * xi
                    ai += mr * xi + mi * xr
            nr[i] = (ar + half) // div
            ni[i] = (ai + half) // div
        hist = [(nr, ni), *hist[:-1]]
        if any(nr) or any(ni):
            zeros = 0
            for i in range(4):
                sr[i] += nr[i]
                si[i] += ni[i]
        else:
            zeros += 1
            if zeros == len(rows):
                return sr, si, n + 1
    raise RuntimeError("Taylor series did not reach round-off: lower rho")


def _eigen_start(mat: Any, start: str | Sequence[complex]) -> tuple[Any, list[Any]]:
    """Eigenvalue and eigenvector (max-abs component 1) of the start: 'least-stable' = largest real part."""
    if not isinstance(start, str):
        return None, [mpmath.mpc(z) for z in start]
    if start != "least-stable":
        raise ValueError(f"unknown start {start!r}")
    vals, vecs = mpmath.eig(mat)
    i = max(range(4), key=lambda j: vals[j].real)
    vec = [vecs[r, i] for r in range(4)]
    big = max(vec, key=abs)
    return vals[i], [z / big for z in vec]


def _precision(dps: int, rho: float) -> tuple[int, int]:
    """Fixed-point bits (resolution 10^-dps plus guard bits for the e^rho cancellation) and mpmath dps."""
    bits = int(math.ceil(dps * math.log2(10))) + 16 + int(math.ceil(rho / math.log(2)))
    return bits, int(math.ceil(bits / math.log2(10))) + 10


def _trajectory(nu0: float, theta0: float, eps: float, q_xi: float, q_zeta: float, taus: Sequence[float],
                start: str | Sequence[complex], dps: int, rho: float,
                stats: dict[str, Any] | None) -> Iterator[tuple[Any, Any, list[Any], Any]]:
    """Yield (t, k_y(t), y, ln_scale) at each t = tau/eps^2, the solution being y e^ln_scale (mpmath numbers).

    Steps are sized so that ||h M0|| + h^2 ||M1|| + h^3 ||M2|| <= rho (inf-norms) and land on every output time.
    After each step the fixed-point vector is renormalised by a power of two (exact for the usual decay) and
    the exponent accumulated, so no scale leaves the fixed-point range.
    """
    bits, wdps = _precision(dps, rho)
    mats = {name: mpmath.matrix(val) for name, val in coefficients_mp(nu0, theta0, eps, wdps).items()}
    mask = {name: np.array([[mats[name][i, j] != 0 for j in range(4)] for i in range(4)]) for name in _NAMES}
    mask0 = np.logical_or.reduce([mask[name] for name in _NAMES])
    mask1 = mask["Ay"] | mask["Bxy"] | mask["Byy"]
    n_steps = n_terms = 0
    with mpmath.workdps(wdps):
        ep = mpmath.mpf(eps)
        kx, ky_init = ep * mpmath.mpf(q_xi), ep * mpmath.mpf(q_zeta)
        slope = -ep * kx  # k_y(t) = k_y(0) - eps t k_x
        lam0, vec = _eigen_start(_combine(mats, kx, ky_init), start)
        if stats is not None:
            stats.update(bits=bits, eigenvalue=lam0)
        fixed = [_fixed(z, bits) for z in vec]
        yr, yi = [f[0] for f in fixed], [f[1] for f in fixed]
        exp2 = -bits  # solution = (yr + i yi) 2^exp2
        t = mpmath.mpf(0)
        targets = [mpmath.mpf(tau) / ep**2 for tau in taus]
        if any(b < a for a, b in zip(targets, targets[1:], strict=False)) or (targets and targets[0] < 0):
            raise ValueError("taus must be non-negative and increasing")
        for t_out in targets:
            while t < t_out:
                a = ky_init + slope * t
                m0 = _combine(mats, kx, a)
                m1 = slope * mats["Ay"] + kx * slope * mats["Bxy"] + 2 * a * slope * mats["Byy"]
                m2 = slope**2 * mats["Byy"]
                n0, n1, n2 = (float(mpmath.mnorm(m, "inf")) for m in (m0, m1, m2))
                h_f = rho / n0 if n0 > 0 else float(t_out - t)
                while h_f * n0 + h_f**2 * n1 + h_f**3 * n2 > rho:
                    h_f *= 0.9
                h = mpmath.mpf(h_f)
                last = t + h >= t_out
                if last:
                    h = t_out - t
                rows = [_sparse(h * m0, mask0, bits)]
                if slope != 0:
                    rows += [_sparse(h**2 * m1, mask1, bits), _sparse(h**3 * m2, mask["Byy"], bits)]
                yr, yi, order = _taylor_step(yr, yi, rows, bits)
                t = t_out if last else t + h
                n_steps += 1
                n_terms += order
                shift = max(max(abs(v) for v in yr), max(abs(v) for v in yi)).bit_length() - 1 - bits
                if shift > 0:
                    half = 1 << (shift - 1)
                    yr = [(v + half) >> shift for v in yr]
                    yi = [(v + half) >> shift for v in yi]
                elif shift < 0:
                    yr = [v << -shift for v in yr]
                    yi = [v << -shift for v in yi]
                exp2 += shift
            if stats is not None:
                stats.update(steps=n_steps, terms=n_terms)
            y = [mpmath.mpc(mpmath.ldexp(r, -bits), mpmath.ldexp(i, -bits)) for r, i in zip(yr, yi, strict=True)]
            yield t, ky_init + slope * t, y, (exp2 + bits) * mpmath.log(2)


def ln_ratio_mp(nu0: float, theta0: float, eps: float, q_xi: float, q_zeta: float, taus: Sequence[float],
                start: str | Sequence[complex] = "least-stable", dps: int = 60, rho: float = 8.0,
                stats: dict[str, Any] | None = None) -> list[Any]:
    """ln(|nu_hat(t)| / |nu_hat(0)|) at t = tau/eps^2 as mpmath numbers (see ln_ratio); stats gets the cost."""
    _, wdps = _precision(dps, rho)
    with mpmath.workdps(wdps):
        out = []
        ln_nu0 = None
        for _, _, y, ln_scale in _trajectory(nu0, theta0, eps, q_xi, q_zeta, [0.0, *taus], start, dps, rho, stats):
            ln_nu = mpmath.log(abs(y[0])) + ln_scale if y[0] != 0 else -mpmath.inf
            if ln_nu0 is None:
                ln_nu0 = ln_nu
            else:
                out.append(ln_nu - ln_nu0)
    return out


def ln_ratio(nu0: float, theta0: float, eps: float, q_xi: float, q_zeta: float, taus: Sequence[float],
             start: str | Sequence[complex] = "least-stable", dps: int = 60, rho: float = 8.0) -> list[float]:
    """ln(|nu_hat(t)| / |nu_hat(0)|) of one sheared-frame mode, k(0) = eps (q_xi, q_zeta), at t = tau/eps^2.

    start='least-stable' begins on the eigenvector of L(k(0)) with the largest real part (or pass a 4-vector).
    dps digits of resolution are needed beyond the change of least damped branch: the branch that takes over
    is seeded by components some 10^-40 below the solution (parameters of the table), which round-off must not
    swamp; the table's generator checks convergence in dps and rho.
    """
    return [float(v) for v in ln_ratio_mp(nu0, theta0, eps, q_xi, q_zeta, taus, start, dps, rho)]


def branches(nu0: float, theta0: float, eps: float, q_xi: float, q_zeta: float, taus: Sequence[float],
             start: str | Sequence[complex] = "least-stable", dps: int = 60,
             rho: float = 8.0) -> list[dict[str, Any]]:
    """Eigen-decomposition of the solution at each tau: eigenvalues of L(k(t)), sorted by decreasing real part,
    with log10 of |amplitude| x |density component| of each eigenvector relative to the solution's |nu_hat|.

    y = sum_j a_j r_j (right eigenvectors r_j, max-abs 1); reported per branch: lambda_j, log10|a_j r_j[0]/y[0]|
    and log10 ||a_j r_j|| / ||y|| (inf-norms): the branch whose share is ~0 dominates.
    """
    bits, wdps = _precision(dps, rho)
    mats = {name: mpmath.matrix(val) for name, val in coefficients_mp(nu0, theta0, eps, wdps).items()}
    out = []
    with mpmath.workdps(wdps):
        kx = mpmath.mpf(eps) * mpmath.mpf(q_xi)
        traj = _trajectory(nu0, theta0, eps, q_xi, q_zeta, taus, start, dps, rho, None)
        for tau, (_, ky, y, _) in zip(taus, traj, strict=True):
            vals, vecs = mpmath.eig(_combine(mats, kx, ky))
            order = sorted(range(4), key=lambda j: -vals[j].real)
            cols = []
            for j in order:
                col = [vecs[r, j] for r in range(4)]
                big = max(col, key=abs)
                cols.append([z / big for z in col])
            rmat = mpmath.matrix([[cols[j][r] for j in range(4)] for r in range(4)])
            amp = mpmath.lu_solve(rmat, mpmath.matrix(y))
            ynorm = max(abs(z) for z in y)
            entry = {"tau": tau, "k_y": float(ky), "eigenvalues": [], "log10_density_share": [],
                     "log10_norm_share": []}
            for j in range(4):
                lam = vals[order[j]]
                entry["eigenvalues"].append([float(lam.real), float(lam.imag)])
                dens = abs(amp[j] * cols[j][0])
                entry["log10_density_share"].append(float(mpmath.log10(dens / abs(y[0]))) if dens else None)
                entry["log10_norm_share"].append(float(mpmath.log10(abs(amp[j]) / ynorm)) if amp[j] else None)
            out.append(entry)
    return out
