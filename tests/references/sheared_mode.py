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
accumulated separately), exact apart from one rounding per Taylor coefficient and summed until the terms vanish
at that resolution: extended precision at a few times the speed of mpmath objects.  mpmath is used for the
coefficients, the energy balance and the eigenvectors.

Why extended precision: while k_y(t) passes through 0 all four branches mix at O(1); afterwards one real branch
is least damped and the others fall behind it by e^-(hundreds); when an acoustic branch later becomes the least
damped one, it grows back from that exponentially small seed.  Round-off seeds it too, at 10^-dps, so the
answer is right only once 10^-dps is far below the true seed (dps ~ 50 at nu0 = 0.2, ~ 150 at nu0 = 0.26 for the
table's cases; `python -m tests.references.sheared_mode` regenerates sheared_mode_table.json with the checks).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import mpmath
import numpy as np

Matrix = list[list[Any]]
_NAMES = ("C0", "Ax", "Ay", "Bxx", "Bxy", "Byy")


# --------------------------------------------------------------------------------------------------------------
# Table 1, Eq. (7) and their nu-derivatives, in mpmath (any working precision)
# --------------------------------------------------------------------------------------------------------------


class Mode(NamedTuple):
    """One sheared-frame Fourier mode about phi_0 = (nu0, eps y, 0, theta0): k(0) = eps (q_xi, q_zeta)."""

    nu0: float
    theta0: float
    eps: float
    q_xi: float
    q_zeta: float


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
    return {
        "g": g,
        "n2g": n2g,
        "dn2g": dn2g,
        "p": p,
        "dp": dp,
        "xi": xi,
        "eta": eta,
        "deta": deta,
        "kappa": kappa,
        "lambda": lam,
    }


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
    return (
        mats["C0"]
        + kx * mats["Ax"]
        + ky * mats["Ay"]
        + kx * kx * mats["Bxx"]
        + kx * ky * mats["Bxy"]
        + ky * ky * mats["Byy"]
    )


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


def _taylor_step(
    yr: list[int], yi: list[int], rows: Sequence[list[list[tuple[int, int, int]]]], bits: int, max_order: int = 4000
) -> tuple[list[int], list[int], int]:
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


def _trajectory(
    mode: Mode,
    taus: Sequence[float],
    start: str | Sequence[complex],
    dps: int,
    rho: float,
    stats: dict[str, Any] | None,
) -> Iterator[tuple[Any, Any, list[Any], Any]]:
    """Yield (t, k_y(t), y, ln_scale) at each t = tau/eps^2, the solution being y e^ln_scale (mpmath numbers).

    Steps are sized so that ||h M0|| + h^2 ||M1|| + h^3 ||M2|| <= rho (inf-norms) and land on every output time.
    After each step the fixed-point vector is renormalised by a power of two (exact for the usual decay) and
    the exponent accumulated, so no scale leaves the fixed-point range.
    """
    nu0, theta0, eps, q_xi, q_zeta = mode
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


def ln_ratio_mp(
    mode: Mode,
    taus: Sequence[float],
    start: str | Sequence[complex] = "least-stable",
    dps: int = 200,
    rho: float = 12.0,
    stats: dict[str, Any] | None = None,
) -> list[Any]:
    """ln(|nu_hat(t)| / |nu_hat(0)|) at t = tau/eps^2 as mpmath numbers (see ln_ratio); stats gets the cost."""
    nu0, theta0, eps, q_xi, q_zeta = mode
    _, wdps = _precision(dps, rho)
    with mpmath.workdps(wdps):
        out = []
        ln_nu0 = None
        for _, _, y, ln_scale in _trajectory(mode, [0.0, *taus], start, dps, rho, stats):
            ln_nu = mpmath.log(abs(y[0])) + ln_scale if y[0] != 0 else -mpmath.inf
            if ln_nu0 is None:
                ln_nu0 = ln_nu
            else:
                out.append(ln_nu - ln_nu0)
    return out


def ln_ratio(mode: Mode, taus: Sequence[float], **kw: Any) -> list[float]:
    """ln(|nu_hat(t)| / |nu_hat(0)|) of one sheared-frame mode, k(0) = eps (q_xi, q_zeta), at t = tau/eps^2.

    Keywords as ln_ratio_mp: start='least-stable' begins on the eigenvector of L(k(0)) with the largest real
    part (or pass a 4-vector); dps, rho set the resolution and the step.
    Resolution 10^-dps is what matters beyond the change of least damped branch: the branch that takes over
    is seeded by components far below the solution (about 10^-40 at nu0 = 0.2 and beyond 10^-100 at
    nu0 = 0.26, for the table's parameters), which round-off must not swamp.  The default dps = 200 converges
    every case of the table (checked there against dps 150 and 300 with other step sizes).
    """
    return [float(v) for v in ln_ratio_mp(mode, taus, **kw)]


def _decompose(mats: dict[str, Any], kx: Any, ky: Any, y: list[Any]) -> dict[str, Any]:
    """Split y = sum_j a_j r_j over the right eigenvectors of L(k) (max-abs 1), by decreasing real part."""
    vals, vecs = mpmath.eig(_combine(mats, kx, ky))
    order = sorted(range(4), key=lambda j: -vals[j].real)
    cols = []
    for j in order:
        col = [vecs[r, j] for r in range(4)]
        big = max(col, key=abs)
        cols.append([z / big for z in col])
    amp = mpmath.lu_solve(mpmath.matrix([[cols[j][r] for j in range(4)] for r in range(4)]), mpmath.matrix(y))
    ynorm = max(abs(z) for z in y)
    entry: dict[str, Any] = {"k_y": float(ky), "eigenvalues": [], "log10_density_share": [], "log10_norm_share": []}
    for j in range(4):
        lam = vals[order[j]]
        dens = abs(amp[j] * cols[j][0])
        entry["eigenvalues"].append([float(lam.real), float(lam.imag)])
        entry["log10_density_share"].append(round(float(mpmath.log10(dens / abs(y[0]))), 2) if dens else None)
        entry["log10_norm_share"].append(round(float(mpmath.log10(abs(amp[j]) / ynorm)), 2) if amp[j] else None)
    return entry


def ln_ratio_double(
    mode: Mode,
    taus: Sequence[float],
    rtol: float = 1e-13,
    chunk: float = 20.0,
) -> list[float]:
    """The same quantity in plain double precision (scipy DOP853, renormalised every `chunk` time units).

    An independent check of the integrator where the problem is well conditioned (before the least damped
    branch changes); beyond that it shows how far round-off alone moves the answer.
    """
    nu0, theta0, eps, q_xi, q_zeta = mode
    from scipy.integrate import solve_ivp

    mats = coefficients(nu0, theta0, eps)
    kx, ky0 = eps * q_xi, eps * q_zeta
    vals, vecs = np.linalg.eig(_combine(mats, kx, ky0))
    y = vecs[:, int(np.argmax(vals.real))]
    y = y / y[np.argmax(np.abs(y))]
    ln_nu0 = math.log(abs(y[0]))

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        return _combine(mats, kx, ky0 - eps * kx * t) @ z

    t, ln_scale, out = 0.0, 0.0, []
    for tau in taus:
        t_out = tau / eps**2
        while t < t_out:
            t_next = min(t + chunk, t_out)
            sol = solve_ivp(rhs, (t, t_next), y, method="DOP853", rtol=rtol, atol=1e-300)
            y = sol.y[:, -1]
            big = np.max(np.abs(y))
            y, ln_scale, t = y / big, ln_scale + math.log(big), t_next
        out.append(math.log(abs(y[0])) + ln_scale - ln_nu0)
    return out


# --------------------------------------------------------------------------------------------------------------
# Reference table: sheared_mode_table.json
# --------------------------------------------------------------------------------------------------------------

TABLE_PATH = Path(__file__).with_name("sheared_mode_table.json")
TABLE_COMMAND = "nice .venv/bin/python -m tests.references.sheared_mode --workers 2"
TABLE_THETA0 = 1.0
TABLE_EPS = 0.01
TABLE_NU0 = (0.20, 0.26)
TABLE_Q = (("pi", "pi"), ("pi", "0"), ("pi", "-pi"), ("2 pi", "pi"), ("pi", "10 pi"))
TABLE_TAUS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.7)
REFERENCE_RUN = {"dps": 200, "rho": 12.0}
CHECK_RUNS = ({"dps": 150, "rho": 8.0}, {"dps": 300, "rho": 16.0})
LOW_PRECISION_RUNS = ({"dps": 30, "rho": 8.0}, {"dps": 100, "rho": 8.0})


def q_value(label: str) -> float:
    """'2 pi' -> 2 pi, '0' -> 0."""
    parts = label.replace("pi", "").strip()
    factor = 1.0 if parts in ("", "+") else -1.0 if parts == "-" else float(parts)
    return factor * math.pi if "pi" in label else float(label)


def _agreement_digits(a: Any, b: Any, cap: int = 30) -> int:
    """Number of significant decimal digits on which a and b agree (capped)."""
    if a == b:
        return cap
    return max(0, min(cap, int(math.floor(-float(mpmath.log10(abs(a - b) / max(abs(a), abs(b))))))))


def table_case(nu0: float, q_labels: tuple[str, str]) -> dict[str, Any]:
    """One row of the table: reference run (with branch content), precision and step checks, low-precision runs."""
    q_xi, q_zeta = q_value(q_labels[0]), q_value(q_labels[1])
    mode = Mode(nu0, TABLE_THETA0, TABLE_EPS, q_xi, q_zeta)
    dps, rho = REFERENCE_RUN["dps"], REFERENCE_RUN["rho"]
    _, wdps = _precision(int(dps), rho)
    mats = {name: mpmath.matrix(val) for name, val in coefficients_mp(nu0, TABLE_THETA0, TABLE_EPS, wdps).items()}
    stats: dict[str, Any] = {}
    clock = time.perf_counter()
    values, content = [], []
    with mpmath.workdps(wdps):
        kx = mpmath.mpf(TABLE_EPS) * mpmath.mpf(q_xi)
        ln0 = None
        traj = _trajectory(mode, [0.0, *TABLE_TAUS], "least-stable", int(dps), rho, stats)
        for tau, (_, ky, y, ln_scale) in zip([0.0, *TABLE_TAUS], traj, strict=True):
            ln_nu = mpmath.log(abs(y[0])) + ln_scale
            if ln0 is None:
                ln0 = ln_nu
                continue
            values.append(ln_nu - ln0)
            content.append({"tau": tau, **_decompose(mats, kx, ky, y)})
    runs = [
        {
            **REFERENCE_RUN,
            "seconds": round(time.perf_counter() - clock, 1),
            "steps": stats["steps"],
            "taylor_terms": stats["terms"],
            "bits": stats["bits"],
        }
    ]
    lam0 = stats["eigenvalue"]
    digits = [30] * len(values)
    low: dict[str, Any] = {}
    for run in (*CHECK_RUNS, *LOW_PRECISION_RUNS):
        st: dict[str, Any] = {}
        clock = time.perf_counter()
        other = ln_ratio_mp(mode, TABLE_TAUS, dps=int(run["dps"]), rho=run["rho"], stats=st)
        agree = [_agreement_digits(a, b) for a, b in zip(values, other, strict=True)]
        runs.append(
            {
                **run,
                "seconds": round(time.perf_counter() - clock, 1),
                "steps": st["steps"],
                "taylor_terms": st["terms"],
                "bits": st["bits"],
                "agreement_digits": agree,
            }
        )
        if run in CHECK_RUNS:
            digits = [min(d, a) for d, a in zip(digits, agree, strict=True)]
        else:
            low[f"dps{run['dps']}"] = [float(v) for v in other]
    clock = time.perf_counter()
    low["double_dop853"] = ln_ratio_double(mode, TABLE_TAUS)
    runs.append({"double_dop853": True, "rtol": 1e-13, "seconds": round(time.perf_counter() - clock, 1)})
    return {
        "nu0": nu0,
        "q_xi": q_labels[0],
        "q_zeta": q_labels[1],
        "q_xi_value": q_xi,
        "q_zeta_value": q_zeta,
        "start_eigenvalue": [float(lam0.real), float(lam0.imag)],
        "tau": list(TABLE_TAUS),
        "ln_ratio": [float(v) for v in values],
        "ln_ratio_25_digits": [mpmath.nstr(v, 25) for v in values],
        "converged_digits": digits,
        "insufficient_precision": low,
        "branch_content": content,
        "runs": runs,
    }


def write_table(path: Path = TABLE_PATH, workers: int = 1) -> dict[str, Any]:
    """Compute every case of the table (in `workers` processes) and write the JSON file."""
    from concurrent.futures import ProcessPoolExecutor

    jobs = [(nu0, q) for nu0 in TABLE_NU0 for q in TABLE_Q]
    clock = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers) as pool:
        cases = list(pool.map(table_case, *zip(*jobs, strict=True)))
    table = {
        "description": "ln(|nu_hat(t)| / |nu_hat(0)|) of one sheared-frame Fourier mode of the linearised "
        "hydrodynamics (Eqs. (1)-(7), Table 1) about phi_0 = (nu0, eps y, 0, theta0), started on the least "
        "stable eigenvector of L(k(0)), k(t) = eps (q_xi, q_zeta - eps t q_xi), t = tau / eps^2.",
        "regenerate": TABLE_COMMAND + "  (from the project root)",
        "generator": "tests/references/sheared_mode.py (write_table)",
        "units": "mass m, length d, time 2d/U; eps = 2d/L; tau = eps^2 t; k = eps q",
        "method": "analytic L(k) (mpmath); Taylor series in t exact for L quadratic in t, summed to round-off, "
        "steps with ||h L||_inf <= rho; fixed-point big-integer arithmetic with resolution 10^-dps (plus guard "
        "bits) relative to the solution, renormalised by powers of two every step.",
        "converged_digits": "significant digits on which the reference run agrees with both check runs "
        "(other dps, other rho), capped at 30; the float ln_ratio carries at most ~16 of them",
        "theta0": TABLE_THETA0,
        "eps": TABLE_EPS,
        "restitution": {str(nu0): mpmath.nstr(restitution(nu0, TABLE_THETA0, TABLE_EPS), 20) for nu0 in TABLE_NU0},
        "reference_run": REFERENCE_RUN,
        "check_runs": list(CHECK_RUNS),
        "insufficient_precision_runs": [*LOW_PRECISION_RUNS, "double precision scipy DOP853, rtol 1e-13"],
        "total_seconds": round(time.perf_counter() - clock, 1),
        "workers": workers,
        "cases": cases,
    }
    path.write_text(json.dumps(table, indent=1) + "\n")
    return table


def main(argv: Sequence[str] | None = None) -> None:
    """Command line: regenerate the reference table."""
    parser = argparse.ArgumentParser(description="Regenerate " + TABLE_PATH.name)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", type=Path, default=TABLE_PATH)
    ns = parser.parse_args(argv)
    write_table(ns.out, ns.workers)


if __name__ == "__main__":
    main()
