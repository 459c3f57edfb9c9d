"""Independent plain-numpy reference for the Jenkins-Richman hydrodynamics of the paper.

Written from the paper alone (Saitoh & Hayakawa, "Basic Equations", Eqs. (1)-(7) and Table 1), without
looking at the project's derivation, so that the two can disagree.  Units: mass m, length d, time 2d/U.

Equations (dimensionless, v = (u, w), D/Dt = d_t + v.grad):

    (1)  D nu / Dt        = - nu div v
    (2)  nu D v_i / Dt    = - d_j P_ij
    (3)  (nu/2) D theta/Dt = - P_ij d_j v_i - div q - chi

    (4)  P_ij = [p theta - xi theta^(1/2) div v] delta_ij - eta theta^(1/2) e_ij,
         e_ij = (d_j v_i + d_i v_j - delta_ij div v) / 2
    (5)  q_i  = - kappa theta^(1/2) d_i theta - lambda theta^(3/2) d_i nu
    (6)  chi  = (1 - e^2) / (4 sqrt(2 pi)) nu^2 g theta^(1/2) [4 theta - 3 sqrt(pi/2) theta^(1/2) div v]
    (7)  g    = (1 - 7 nu / 16) / (1 - nu)^2      (only for nu < 0.7)

Homogeneous shear state phi_0 = (nu_0, u = eps y, w = 0, theta_0).  There div v = 0, d_y u = eps, so
P_xy = -eta theta^(1/2) eps / 2, P:grad v = P_xy eps = -eta theta^(1/2) eps^2 / 2 and the balance
0 = -P:grad v - chi reads

    eta(nu_0, e) eps^2 / 2 = (1 - e^2) nu_0^2 g(nu_0) theta_0 / sqrt(2 pi)
    =>  theta_0 = sqrt(pi/2) eta eps^2 / ((1 - e^2) nu_0^2 g).

Sheared (Lees-Edwards) frame at t = 0: the state is phi_0 + dphi with dphi periodic.  The only
non-periodic piece of the lab-frame right-hand side F(phi_0 + dphi) is the advection by the base flow,
-eps y d_x(dphi); the sheared frame removes it, so the function implemented here is

    R(dphi) = F(phi_0 + dphi) + eps y d_x(dphi),

in which the base velocity enters only through d_y u_0 = eps (in the velocity gradient, and in the
advection w d_y u of the u-equation).  A perturbation dphi = phi_hat exp(i k.r) then obeys
d phi_hat / dt = L(k) phi_hat with L the Jacobian of R on that mode, at the instant where the
wavevector in the sheared frame is k (afterwards k_y(t) = k_y - eps t k_x).

Component order everywhere: (nu, u, w, theta).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

SQRT_2PI = np.sqrt(2.0 * np.pi)
SQRT_PI_2 = np.sqrt(np.pi / 2.0)
NU_MAX = 0.7

Array = np.ndarray
Deriv = Callable[[Array], Array]


# --------------------------------------------------------------------------------------------------------------
# Eq. (7) and Table 1
# --------------------------------------------------------------------------------------------------------------


def g_radial(nu: Array | float) -> Array:
    """Radial distribution at contact, Eq. (7): g = (1 - 7 nu/16) / (1 - nu)^2."""
    nu_arr = np.asarray(nu)
    if np.any(np.real(nu_arr) >= NU_MAX):
        raise ValueError("g(nu), Eq. (7), is only valid for nu < 0.7")
    return (1.0 - 7.0 * nu_arr / 16.0) / (1.0 - nu_arr) ** 2


def d_nu2g_dnu(nu: Array | float) -> Array:
    """d(nu^2 g)/dnu, differentiated by hand.

    nu^2 g = (nu^2 - 7 nu^3 / 16) (1 - nu)^-2, so
    d/dnu = [(2 nu - 21 nu^2/16)(1 - nu) + 2 (nu^2 - 7 nu^3/16)] / (1 - nu)^3
          = nu (32 - 21 nu + 7 nu^2) / (16 (1 - nu)^3).
    """
    nu_arr = np.asarray(nu)
    return nu_arr * (32.0 - 21.0 * nu_arr + 7.0 * nu_arr**2) / (16.0 * (1.0 - nu_arr) ** 3)


def transport(nu: Array | float, e: float) -> dict[str, Array]:
    """Table 1 (plus g): p, xi, eta, kappa, lambda as functions of the area fraction nu, restitution e."""
    nu_arr = np.asarray(nu)
    g = g_radial(nu_arr)
    n2g = nu_arr**2 * g
    p = 0.5 * nu_arr * (1.0 + (1.0 + e) * nu_arr * g)
    xi = (1.0 + e) * n2g / SQRT_2PI
    eta = SQRT_PI_2 * (
        1.0 / (g * (7.0 - 3.0 * e))
        + (1.0 + e) * (3.0 * e + 1.0) / (4.0 * (7.0 - 3.0 * e)) * nu_arr
        + ((1.0 + e) * (3.0 * e - 1.0) / (8.0 * (7.0 - 3.0 * e)) + 1.0 / np.pi) * (1.0 + e) * n2g
    )
    kappa = SQRT_2PI * (
        1.0 / (g * (1.0 + e) * (19.0 - 15.0 * e))
        + 3.0 * (2.0 * e**2 + e + 1.0) / (8.0 * (19.0 - 15.0 * e)) * nu_arr
        + (9.0 * (1.0 + e) * (2.0 * e - 1.0) / (32.0 * (19.0 - 15.0 * e)) + 1.0 / (4.0 * np.pi)) * (1.0 + e) * n2g
    )
    lam = (
        -SQRT_PI_2
        * 3.0
        * e
        * (1.0 - e)
        / (16.0 * (19.0 - 15.0 * e))
        * (4.0 / (nu_arr * g) + 3.0 * (1.0 + e))
        * d_nu2g_dnu(nu_arr)
    )
    return {"g": g, "p": p, "xi": xi, "eta": eta, "kappa": kappa, "lambda": lam}


# --------------------------------------------------------------------------------------------------------------
# Homogeneous shear state: energy balance
# --------------------------------------------------------------------------------------------------------------


def theta0_from_e(nu0: float, e: float, eps: float) -> float:
    """Steady temperature of phi_0: shear heating eta theta^(1/2) eps^2/2 equals chi (needs e < 1)."""
    if not 0.0 < e < 1.0:
        raise ValueError("a steady homogeneous shear state needs 0 < e < 1")
    tr = transport(nu0, e)
    return float(SQRT_PI_2 * tr["eta"] * eps**2 / ((1.0 - e**2) * nu0**2 * tr["g"]))


def _balance_residual(nu0: float, e: float, theta0: float, eps: float) -> float:
    """(1 - e^2) nu^2 g theta0 - sqrt(pi/2) eta(e) eps^2, zero at the steady state (theta0^(1/2) divided out)."""
    tr = transport(nu0, e)
    return float((1.0 - e**2) * nu0**2 * tr["g"] * theta0 - SQRT_PI_2 * tr["eta"] * eps**2)


def e_from_theta0(nu0: float, theta0: float, eps: float) -> float:
    """Restitution coefficient for which theta0 is the steady temperature (eta depends on e: root find).

    The residual is negative at e = 1 (no cooling); a sign change is searched on a grid in (0, 1) and the
    root closest to e = 1 is refined by bisection to round-off.
    """
    grid = np.linspace(1e-6, 1.0, 4001)
    res = np.array([_balance_residual(nu0, float(ei), theta0, eps) for ei in grid])
    changes = np.nonzero(np.sign(res[:-1]) != np.sign(res[1:]))[0]
    if changes.size == 0:
        raise ValueError("no e in (0, 1) gives this theta0 (theta0 too small for this eps)")
    i = int(changes[-1])
    lo, hi = float(grid[i]), float(grid[i + 1])
    f_lo = _balance_residual(nu0, lo, theta0, eps)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        f_mid = _balance_residual(nu0, mid, theta0, eps)
        if np.sign(f_mid) == np.sign(f_lo):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# --------------------------------------------------------------------------------------------------------------
# Full nonlinear right-hand side in the sheared frame
# --------------------------------------------------------------------------------------------------------------


def _spectral_derivative(n: int, length: float, axis: int) -> Deriv:
    """FFT derivative along `axis` of an n-periodic grid of period `length` (Nyquist derivative set to 0)."""
    k = 2.0 * np.pi * np.fft.fftfreq(n, d=length / n)
    if n % 2 == 0:
        k[n // 2] = 0.0

    def deriv(f: Array) -> Array:
        shape = [1] * f.ndim
        shape[axis] = n
        out = np.fft.ifft(1j * k.reshape(shape) * np.fft.fft(f, axis=axis), axis=axis)
        return out if np.iscomplexobj(f) else out.real

    return deriv


def _zero_derivative(f: Array) -> Array:
    return np.zeros_like(f)


def _rhs_core(dphi: Array, nu0: float, e: float, theta0: float, eps: float, dx: Deriv, dy: Deriv) -> Array:
    """R(dphi) = F(phi_0 + dphi) + eps y d_x dphi for fields on a periodic grid; dphi[0..3] = dnu, du, dw, dtheta."""
    dnu, du, dw, dth = dphi
    nu = nu0 + dnu
    th = theta0 + dth
    sq = np.sqrt(th)
    tr = transport(nu, e)

    # total velocity gradient G[i][j] = d_j v_i, base part d_y u_0 = eps
    gxx = dx(du)
    gxy = eps + dy(du)
    gyx = dx(dw)
    gyy = dy(dw)
    div = gxx + gyy
    exx = gxx - 0.5 * div
    eyy = gyy - 0.5 * div
    exy = 0.5 * (gxy + gyx)

    iso = tr["p"] * th - tr["xi"] * sq * div
    pxx = iso - tr["eta"] * sq * exx
    pyy = iso - tr["eta"] * sq * eyy
    pxy = -tr["eta"] * sq * exy  # = P_yx

    # advection by the total velocity minus eps*y*d_x (removed by the sheared frame)
    def adv(fx: Array, fy: Array) -> Array:
        return du * fx + dw * fy

    dnu_x, dnu_y = dx(dnu), dy(dnu)
    dth_x, dth_y = dx(dth), dy(dth)

    rhs_nu = -adv(dnu_x, dnu_y) - nu * div
    rhs_u = -adv(gxx, gxy) - (dx(pxx) + dy(pxy)) / nu
    rhs_w = -adv(gyx, gyy) - (dx(pxy) + dy(pyy)) / nu

    qx = -tr["kappa"] * sq * dth_x - tr["lambda"] * th * sq * dnu_x
    qy = -tr["kappa"] * sq * dth_y - tr["lambda"] * th * sq * dnu_y
    p_grad_v = pxx * gxx + pxy * gxy + pxy * gyx + pyy * gyy
    chi = (1.0 - e**2) / (4.0 * SQRT_2PI) * nu**2 * tr["g"] * sq * (4.0 * th - 3.0 * SQRT_PI_2 * sq * div)
    rhs_th = -adv(dth_x, dth_y) - (2.0 / nu) * (p_grad_v + dx(qx) + dy(qy) + chi)

    return np.stack([rhs_nu, rhs_u, rhs_w, rhs_th])


def rhs_2d(dphi: Array, nu0: float, e: float, theta0: float, eps: float, lx: float, ly: float) -> Array:
    """Sheared-frame RHS for dphi of shape (4, ny, nx) on a doubly periodic lx-by-ly box (y along axis 0)."""
    _, ny, nx = dphi.shape
    return _rhs_core(
        dphi, nu0, e, theta0, eps, _spectral_derivative(nx, lx, axis=1), _spectral_derivative(ny, ly, axis=0)
    )


def rhs_1d(dphi: Array, nu0: float, e: float, theta0: float, eps: float, ly: float) -> Array:
    """Sheared-frame RHS for fields depending on y only: dphi of shape (4, ny), period ly."""
    _, ny = dphi.shape
    return _rhs_core(dphi, nu0, e, theta0, eps, _zero_derivative, _spectral_derivative(ny, ly, axis=0))


# --------------------------------------------------------------------------------------------------------------
# Finite-difference Jacobian on a single Fourier mode
# --------------------------------------------------------------------------------------------------------------


def _box(k: float) -> float:
    """Box length holding exactly one period of the mode exp(i k s) (an arbitrary 2 pi if k = 0)."""
    return 2.0 * np.pi if k == 0.0 else 2.0 * np.pi / abs(k)


def _component_scales(nu0: float, theta0: float) -> Array:
    """Natural size of each field at phi_0, used to make finite-difference steps relative: (nu0, v, v, theta0).

    A step in theta must stay well below theta0 (theta^(1/2) has a branch point at 0); velocities scale
    with the thermal speed theta0^(1/2).
    """
    v = np.sqrt(theta0)
    return np.array([nu0, v, v, theta0])


def _richardson_central(func: Callable[[float], Array], h: float) -> Array:
    """(4 D(h/2) - D(h)) / 3 with D(s) = (func(s) - func(-s)) / (2 s): error O(h^4)."""

    def central(s: float) -> Array:
        return (func(s) - func(-s)) / (2.0 * s)

    return (4.0 * central(0.5 * h) - central(h)) / 3.0


def jacobian_mode(
    nu0: float,
    e: float,
    theta0: float,
    eps: float,
    kx: float,
    ky: float,
    n: int = 16,
    h: float = 1e-3,
    force_2d: bool = False,
) -> Array:
    """4x4 L(k): d phi_hat/dt = L phi_hat for dphi = phi_hat exp(i(kx x + ky y)), by finite differences.

    Column c is the response to the perturbation s_c h e_c exp(i k.r) (s_c = _component_scales, h relative),
    projected back onto exp(i k.r).  For k != 0 the perturbation is complex, so the order-n terms of R land
    on the harmonic exp(i n k.r) and the projection keeps the linear term only (aliasing enters at order
    h^(n_grid)): the difference quotient is exact to round-off.  For k = 0 all harmonics coincide, and the
    Richardson-extrapolated central difference leaves an O(h^4) error.  kx = 0 uses the 1D grid (fields
    depending on y only) unless force_2d.
    """
    lx = _box(kx)
    ly = _box(ky)
    scales = _component_scales(nu0, theta0)
    jac = np.zeros((4, 4), dtype=complex)
    one_d = kx == 0.0 and not force_2d
    y = np.arange(n) * ly / n
    if one_d:
        mode = np.exp(1j * ky * y)
    else:
        x = np.arange(n) * lx / n
        mode = np.exp(1j * (kx * x[None, :] + ky * y[:, None]))
    for c in range(4):

        def response(step: float, c: int = c) -> Array:
            d = np.zeros((4, *mode.shape), dtype=complex)
            d[c] = step * scales[c] * mode
            if one_d:
                return rhs_1d(d, nu0, e, theta0, eps, ly)
            return rhs_2d(d, nu0, e, theta0, eps, lx, ly)

        diff = _richardson_central(response, h) / scales[c]
        axes = tuple(range(1, diff.ndim))
        jac[:, c] = np.mean(diff * np.conj(mode)[None, ...], axis=axes)
    return jac


def jacobian_mode_real(
    nu0: float, e: float, theta0: float, eps: float, kx: float, ky: float, n: int = 16, h: float = 1e-3
) -> Array:
    """Same L(k) from REAL perturbations h e_c cos(k.r), h e_c sin(k.r) (R evaluated on real fields only).

    L v = P_k[J cos(k.r) v + i J sin(k.r) v]; central differences Richardson-extrapolated in h (O(h^4)).
    """
    lx = _box(kx)
    ly = _box(ky)
    scales = _component_scales(nu0, theta0)
    x = np.arange(n) * lx / n
    y = np.arange(n) * ly / n
    phase = kx * x[None, :] + ky * y[:, None]
    mode = np.exp(1j * phase)
    jac = np.zeros((4, 4), dtype=complex)
    for c in range(4):
        for shape_fn, weight in ((np.cos, 1.0), (np.sin, 1j)):
            pert = np.zeros((4, n, n))
            pert[c] = scales[c] * shape_fn(phase)

            def response(step: float, pert: Array = pert) -> Array:
                return rhs_2d(step * pert, nu0, e, theta0, eps, lx, ly)

            diff = _richardson_central(response, h) / scales[c]
            jac[:, c] += weight * np.mean(diff * np.conj(mode)[None, :, :], axis=(1, 2))
    return jac
