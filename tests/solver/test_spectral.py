"""The pseudo-spectral integrating-factor RK4 (solver/spectral.py) against exact solutions."""

import math

import mpmath
import numpy as np
import pytest

from shearband.solver import closure, spectral
from shearband.solver.closure import CallableClosure, ConstantClosure, HybridClosure
from shearband.solver.coefficients import Coefficients

SIGMA, D, d1, d2, T = 1.0, 0.1, 0.3, 0.2, 0.5


def d12_fn(tau):
    return d1 * math.exp(-tau / T), d2 * math.exp(-tau / T)


D12_T = CallableClosure(d12_fn)


def grid(n):
    return -1.0 + 2.0 * np.arange(n) / n


def mode(nx, nz, mx, mz, amp=1.0):
    """amp exp(i pi (mx xi + mz zeta)) on the grid."""
    return amp * np.exp(1j * np.pi * (mx * grid(nx)[:, None] + mz * grid(nz)[None, :]))


def int_exp(tau):
    """int_0^tau exp(-s / T) ds."""
    return T * (1 - math.exp(-tau / T))


def linear_exponent(mx, mz, tau):
    kx, kz = math.pi * mx, math.pi * mz
    return (SIGMA - D * kz**2) * tau - (d1 * kx**2 + d2 * kx * kz) * int_exp(tau)


def solver(A, dt, model="cubic", beta=0.0, gamma=0.0, d12=D12_T, eps=0.01, dim=2):
    return spectral.IFRK4(A, dt, Coefficients(model, dim, SIGMA, D, beta, gamma, eps, d12))


def rates(errs):
    return [math.log2(errs[i] / errs[i + 1]) for i in range(len(errs) - 1)]


def test_linear_part_is_exact_for_any_step_with_time_dependent_d1_d2():
    """Sum of Fourier modes, D1(tau), D2(tau) decaying: exact continuum solution to round-off, dt = 0.1."""
    modes = [(1, 2, 0.5), (-3, 1, 0.2 + 0.1j), (2, -5, 0.3j), (0, 0, 0.1)]
    A0 = sum(mode(16, 24, mx, mz, a) for mx, mz, a in modes)
    s = solver(A0, 0.1)
    s.advance(10)
    exact = sum(mode(16, 24, mx, mz, a) * math.exp(linear_exponent(mx, mz, 1.0)) for mx, mz, a in modes)
    assert s.tau == pytest.approx(1.0)
    assert np.max(np.abs(s.A - exact)) <= 1e-13 * np.max(np.abs(exact))


def plane_wave_exact(A0, mx, mz, beta, tau):
    """Cubic plane wave A = c(tau) e^{i k.x}: |A| is uniform, so A|A|^2 = |c|^2 A and the PDE is the ODE
    c' = (lambda(tau) + beta |c|^2) c, lambda = sigma - D kz^2 - D1 kx^2 - D2 kx kz. With rho = |c|^2 and
    Lam = int lambda: rho = e^{2 Lam} / (1/rho0 - 2 beta int_0^tau e^{2 Lam(s)} ds); the phase is constant."""
    with mpmath.workdps(30):
        lam = lambda s: mpmath.mpf(linear_exponent(mx, mz, float(s)))  # noqa: E731
        integral = mpmath.quad(lambda s: mpmath.exp(2 * lam(s)), [0, tau / 4, tau / 2, tau])
        rho0 = mpmath.mpf(abs(A0)) ** 2
        rho = mpmath.exp(2 * lam(tau)) / (1 / rho0 - 2 * beta * integral)
        return A0 * float(mpmath.sqrt(rho / rho0))


def test_fourth_order_in_dt_on_a_nonlinear_plane_wave_with_time_dependent_d1_d2():
    n, mx, mz, beta, tau, c0 = 16, 1, 2, -1.5, 1.0, 0.6 * np.exp(0.3j)
    exact = mode(n, n, mx, mz, plane_wave_exact(c0, mx, mz, beta, tau))
    errs = []
    for dt in (0.1, 0.05, 0.025):
        s = solver(mode(n, n, mx, mz, c0), dt, beta=beta)
        s.advance(round(tau / dt))
        errs.append(np.max(np.abs(s.A - exact)))
    assert all(3.8 < r < 4.2 for r in rates(errs)), (errs, rates(errs))


def test_quintic_uniform_state_against_a_high_accuracy_ode_solution():
    A0, beta, gamma, eps = 0.3 * np.exp(-1.1j), 1.0, -50.0, 0.01
    closure = ConstantClosure(0.1, 0.05)
    s = solver(np.full((8, 8), A0), 1e-3, model="quintic", beta=beta, gamma=gamma, eps=eps, d12=closure)
    s.advance(1000)
    with mpmath.workdps(30):
        R0 = mpmath.mpf(abs(A0)) ** 2
        f = mpmath.odefun(lambda t, R: 2 * R * (SIGMA + beta * R + eps * gamma * R**2), 0, R0)
        ref = A0 * float(mpmath.sqrt(f(mpmath.mpf(1)) / R0))
    assert np.max(np.abs(s.A - ref)) <= 1e-11 * abs(ref)


def test_spectral_convergence_in_space_on_a_nonlinear_multimode_solution():
    """Smooth data: the error against n = 64 falls faster than any power of n (n = 12, 16, 24)."""
    A_fn = lambda n: 0.6 * (mode(n, n, 1, 1) + 0.5 * mode(n, n, -1, 2, 1j) + 0.3 * mode(n, n, 2, 0))  # noqa: E731
    runs = {}
    for n in (12, 16, 24, 64):
        s = solver(A_fn(n), 0.01, beta=-2.0, d12=ConstantClosure(0.05, 0.02))
        s.advance(50)
        runs[n] = s
    errs = [np.max(np.abs(runs[n].A - spectral.evaluate_on_grid(runs[64].Ahat, n, n))) for n in (12, 16, 24)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-11, errs
    assert errs[1] / errs[2] > 1.5**4 * 10  # far faster than fourth order from 16 to 24


def test_graded_steps_land_on_tau_end_and_converge():
    A0 = mode(16, 16, 1, 1, 0.5) + mode(16, 16, 3, -2, 0.2)
    ref = solver(A0, 1e-3, beta=-1.0)
    ref.advance(600)
    errs = []
    for dt in (0.08, 0.04, 0.02):
        s = solver(A0, dt, beta=-1.0)
        steps = s.advance_graded(0.6, dt, tau_ramp=0.3)
        assert s.tau == pytest.approx(0.6, abs=1e-14) and steps > round(0.6 / dt)
        errs.append(np.max(np.abs(s.A - ref.A)))
    assert all(3.5 < r < 4.5 for r in rates(errs)), (errs, rates(errs))


def test_one_dimensional_rows_are_independent_zeta_lines():
    rows = np.stack([mode(1, 16, 0, 1, 0.4)[0], mode(1, 16, 0, 3, 0.2)[0]])
    s = solver(rows, 0.05, beta=-1.0, dim=1)
    s.advance(20)
    for r in range(2):
        one = solver(rows[r : r + 1], 0.05, beta=-1.0, dim=1)
        one.advance(20)
        np.testing.assert_allclose(s.A[r], one.A[0], rtol=0, atol=1e-15)


def test_evaluate_on_grid_is_the_exact_trigonometric_interpolant():
    coarse = mode(12, 16, 2, -3, 0.7) + mode(12, 16, -1, 5, 0.2j)
    fine = mode(36, 20, 2, -3, 0.7) + mode(36, 20, -1, 5, 0.2j)
    out = spectral.evaluate_on_grid(np.fft.fft2(coarse), 36, 20)
    assert np.max(np.abs(out - fine)) < 1e-13


def test_quadrature_of_the_closed_form_d1_d2():
    d = HybridClosure(nu0=0.2, theta0=1.0, eps=0.01, S0=0.29, sigma_c=-9.4, D_T=2.3, q_c=math.pi, q_xi=math.pi,
                      D1_0=0.1, D2_0=0.04)
    with mpmath.workdps(30):
        exact = mpmath.quad(lambda t: mpmath.exp(mpmath.mpf(float(d.log_weight(float(t))))), [0, 0.01, 0.03, 0.07])
    i1, i2 = closure.integrate_d12(d, 0.0, 0.07)
    assert i1 == pytest.approx(0.1 * float(exact), rel=1e-12)
    assert i2 == pytest.approx(0.04 * float(exact), rel=1e-12)
    assert closure.integrate_d12(ConstantClosure(0.3, -0.2), 0.1, 0.35) == pytest.approx((0.075, -0.05), rel=1e-14)
