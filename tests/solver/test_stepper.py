"""RK4 driver: measured convergence orders, the linear stability bound, blow-up detection."""

import math

import numpy as np
import pytest

from shearband.rundir.errors import BlowUp
from shearband.solver import reference, stepper
from shearband.solver.closure import CallableClosure, ConstantClosure
from shearband.solver.coefficients import Coefficients
from shearband.solver.stepper import RK4_REAL_LIMIT, Stepper, stability

SIGMA, D, d1, d2, T = 1.0, 0.1, 0.3, 0.2, 0.5


def d12_fn(tau):
    return d1 * math.exp(-tau / T), d2 * math.exp(-tau / T)


def mode(n, mx, mz):
    """exp(i pi (mx xi + mz zeta)) on the grid: a periodic Fourier mode of the box [-1, 1)."""
    z = -1.0 + 2.0 * np.arange(n) / n
    return np.exp(1j * np.pi * (mx * z[:, None] + mz * z[None, :]))


D12_T = CallableClosure(d12_fn)


def coef(sigma_c, D, beta_bar=0.0, closure=D12_T, model="cubic", dim=2, gamma_bar=0.0):
    return Coefficients(model, dim, sigma_c, D, beta_bar, gamma_bar, 0.01, closure)


def linear_stepper(A, dtau, n):
    return Stepper(A, dtau, 2.0 / n, coef(SIGMA, D))


def semi_discrete_exact(n, mx, mz, tau):
    """Exact solution of the linear semi-discrete problem for a grid Fourier mode (D1, D2 integrated)."""
    h, a, b = 2.0 / n, 2 * np.pi * mx / n, 2 * np.pi * mz / n
    int_d = T * (1 - math.exp(-tau / T))  # int_0^tau exp(-s/T) ds
    expo = SIGMA * tau - 4 * D * math.sin(b / 2) ** 2 / h**2 * tau
    expo -= (4 * d1 * math.sin(a / 2) ** 2 + d2 * math.sin(a) * math.sin(b)) / h**2 * int_d
    return mode(n, mx, mz) * math.exp(expo)


def continuum_exact(n, mx, mz, tau):
    kx, kz = np.pi * mx, np.pi * mz
    int_d = T * (1 - math.exp(-tau / T))
    return mode(n, mx, mz) * math.exp(SIGMA * tau - D * kz**2 * tau - (d1 * kx**2 + d2 * kx * kz) * int_d)


def rate(errors, ratio=2.0):
    return [math.log(errors[i] / errors[i + 1]) / math.log(ratio) for i in range(len(errors) - 1)]


def test_rk4_real_axis_limit():
    z = RK4_REAL_LIMIT
    assert z == pytest.approx(-2.785293563405282, abs=1e-12)
    assert 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24 == pytest.approx(1.0, abs=1e-12)


def test_fourth_order_in_dtau_with_time_dependent_d1_d2():
    n, tau = 16, 1.0
    exact = semi_discrete_exact(n, 1, 2, tau)
    errs = []
    for dtau in (0.02, 0.01, 0.005):
        st = linear_stepper(mode(n, 1, 2), dtau, n)
        st.advance(int(round(tau / dtau)))
        errs.append(np.max(np.abs(st.A - exact)))
    rates = rate(errs)
    assert all(3.8 < r < 4.2 for r in rates), (errs, rates)


def test_fourth_order_in_dtau_of_the_numpy_reference_too():
    n, tau = 16, 1.0
    exact = semi_discrete_exact(n, 1, 2, tau)
    m = coef(SIGMA, D)
    errs = [
        np.max(np.abs(reference.integrate(mode(n, 1, 2), 0.0, dt, int(round(tau / dt)), m, 2.0 / n) - exact))
        for dt in (0.02, 0.01, 0.005)
    ]
    assert all(3.8 < r < 4.2 for r in rate(errs)), errs


def test_second_order_in_dxi_with_time_dependent_d1_d2():
    tau, dtau = 0.2, 2.5e-4  # time error far below the space error on every grid
    errs = []
    for n in (16, 32, 64):
        st = linear_stepper(mode(n, 1, 1), dtau, n)
        st.advance(int(round(tau / dtau)))
        errs.append(np.max(np.abs(st.A - continuum_exact(n, 1, 1, tau))))
    rates = rate(errs)
    assert all(1.95 < r < 2.05 for r in rates), (errs, rates)


@pytest.mark.parametrize("n", [8, 16, 24])
def test_eigenvalue_formula_matches_the_reference_operator(n):
    """F(mode) = lambda(a, b) mode for the numpy reference; the stability bound uses lambda's minimum."""
    h = 2.0 / n
    m = coef(0.4, 0.7, closure=ConstantClosure(0.5, 0.6))
    lam_min = math.inf
    for mx in range(n):
        for mz in range(n):
            A = mode(n, mx, mz)
            lam = (reference.rhs(A, m, 0.5, 0.6, h) / A).real.mean()
            lam_min = min(lam_min, lam)
    rep = stability((n, n), h, 1e-4, 1e-3, m)
    assert rep.lambda_min == pytest.approx(lam_min, rel=1e-12)


def test_bound_takes_the_worst_stage_time_of_d1_d2():
    grow = CallableClosure(lambda t: (0.1 + t, 0.0))  # D1 largest at the end
    rep = stability((16, 16), 0.125, 1e-3, 1.0, coef(0.0, 0.1, closure=grow))
    assert rep.tau_at == pytest.approx(1.0)
    assert rep.lambda_min == pytest.approx(-4 * (1.1 + 0.1) / 0.125**2, rel=1e-12)


@pytest.mark.parametrize("n", [12, 16, 20])
def test_dtau_just_above_the_bound_blows_up_and_just_below_does_not(n):
    c = coef(0.0, 1.0, closure=ConstantClosure(0.5, 0.3))
    rep = stability((n, n), 2.0 / n, 1e-3, 1.0, c)
    A0 = 1e-3 * (np.random.default_rng(0).standard_normal((n, n)) + 0j)

    def run(dtau):
        st = Stepper(A0, dtau, 2.0 / n, c, runaway=1e3)
        st.advance(3000)
        return st

    ok = run(0.98 * rep.dtau_max)
    assert np.max(np.abs(ok.A)) <= np.max(np.abs(A0))
    with pytest.raises(BlowUp) as info:
        run(1.02 * rep.dtau_max)
    assert 0 < info.value.step < 3000 and info.value.time == pytest.approx(info.value.step * 1.02 * rep.dtau_max)
    assert f"step {info.value.step}" in str(info.value) and "tau =" in str(info.value)


def test_blow_up_on_nan_names_the_step():
    A = np.full((6, 6), 0.1 + 0j)
    A[2, 3] = np.nan
    st = Stepper(A, 1e-3, 2.0 / 6, coef(1.0, 0.1, -1.0, ConstantClosure(0.0, 0.0), "quintic", gamma_bar=-1.0))
    with pytest.raises(BlowUp, match=r"blow-up at step 1 \(tau = 0.001\): NaN/Inf"):
        st.advance(10)
    assert st.step == 1


def test_runaway_amplitude_is_detected():
    st = Stepper(np.full((1, 8), 1.0 + 0j), 1e-3, 0.25, coef(50.0, 0.0, closure=ConstantClosure(0, 0), dim=1),
                 runaway=10.0)  # fmt: skip
    with pytest.raises(BlowUp, match="runaway"):
        st.advance(1000)
    assert st.tau == pytest.approx(math.log(10.0) / 50.0, abs=2e-3)


def test_paper_grid_bound_at_the_derived_nu0_020_coefficients():
    """h = 0.02, D = 1.039 (generated/coefficients.json), D1 = D2 = 0: d tau = 1e-4 is inside the bound."""
    rep = stability((100, 100), 0.02, 1e-4, 1.35, coef(-9.4215, 1.0391, -1.0, ConstantClosure(0, 0)))
    assert rep.ok
    assert rep.dtau_max == pytest.approx(abs(RK4_REAL_LIMIT) / (9.4215 + 4 * 1.0391 / 0.02**2), rel=1e-9)


def test_uniform_steady_state_roots():
    assert coef(2.0, 0.0, -1.0).saturated_state() == pytest.approx(2.0)
    assert coef(-1.0, 0.0, -1.0).saturated_state() is None
    sub = coef(-0.1, 0.0, 1.0, model="quintic", gamma_bar=-50.0)  # subcritical: bistable
    (r_low, low_stable), (R, high_stable) = sub.uniform_states()
    assert sub.saturated_state() == R and not low_stable and high_stable
    assert -0.1 + R - 0.5 * R**2 == pytest.approx(0.0, abs=1e-12) and R > 1.0
    assert sub.threshold_amplitude() == pytest.approx(math.sqrt(r_low))
    assert -0.1 + r_low - 0.5 * r_low**2 == pytest.approx(0.0, abs=1e-12)


def test_bound_over_wiggly_d1_d2_equals_brute_force_over_all_sampled_times():
    wig = CallableClosure(lambda t: (0.3 + 0.2 * math.sin(7 * t), 0.25 * math.cos(5 * t)))
    rep = stability((24, 24), 2 / 24, 1e-3, 3.0, coef(0.0, 0.1, -1.0, wig))
    taus = np.unique(np.concatenate([np.arange(2001) * 1e-3, (np.arange(2000) + 0.5) * 1e-3, np.linspace(0, 3, 2001)]))
    taus = taus[taus <= 3.0 + 1e-12]
    d1s, d2s = wig.values(taus)
    brute = stepper._diffusion_min(24, 24, 2 / 24, 0.1, d1s, d2s).min()  # every sampled time
    assert rep.lambda_min == pytest.approx(brute, rel=1e-12)
    assert not rep.well_posed  # D2^2 > 4 D1 D at some times: flagged
