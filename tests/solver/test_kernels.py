"""The generated kernels against the numpy reference and against exact solutions of the uniform ODE."""

import math

import mpmath
import numpy as np
import pytest

from shearband.solver import kernels, reference
from shearband.solver.closure import ConstantClosure
from shearband.solver.stepper import Stepper
from tests.conftest import COEF, TIME_DEPENDENT, decaying_d12, make_coefficients
from tests.conftest import random_field as field

BUILDS = kernels.available()
VARIANTS = [("cubic", 2), ("quintic", 2), ("cubic", 1), ("quintic", 1)]


def model(m, dim, **kw):
    return make_coefficients(m, dim, **kw)


def stepper(A, dtau, m, dim, which, closure=TIME_DEPENDENT, **kw):
    return Stepper(A, dtau, 2.0 / A.shape[1], make_coefficients(m, dim, closure, **kw), which=which)


def test_at_least_the_baseline_build_is_available():
    assert "baseline" in BUILDS


@pytest.mark.parametrize("which", BUILDS)
@pytest.mark.parametrize("m,dim", VARIANTS)
def test_rhs_kernel_equals_reference_rhs(which, m, dim):
    shape = (12, 16) if dim == 2 else (3, 16)
    A = field(shape)
    st = stepper(A, 1e-3, m, dim, which)
    d1, d2 = decaying_d12(0.37)
    ref = reference.rhs(A, model(m, dim), d1, d2, 2.0 / 16)
    got = st.rhs(A, 0.37)
    assert np.max(np.abs(got - ref)) <= 1e-13 * np.max(np.abs(ref))


@pytest.mark.parametrize("which", BUILDS)
@pytest.mark.parametrize("m,dim", VARIANTS)
def test_kernel_equals_numpy_reference_to_round_off_over_1000_steps(which, m, dim):
    shape = (12, 16) if dim == 2 else (2, 16)  # non-square: axes cannot be confused
    A0 = field(shape)
    dtau = 2e-4
    st = stepper(A0, dtau, m, dim, which)
    st.advance(1000)
    ref = reference.integrate(A0, 0.0, dtau, 1000, model(m, dim), 2.0 / 16)
    scale = np.max(np.abs(ref))
    assert scale > 0.05  # the run did something
    assert np.max(np.abs(st.A - ref)) <= 1e-12 * scale
    assert st.step == 1000 and st.tau == pytest.approx(0.2)


@pytest.mark.parametrize("which", BUILDS)
def test_kernel_equals_reference_at_100_by_100_with_time_dependent_d1_d2(which):
    A0 = field((100, 100), amp=0.3)
    dtau = 1e-4
    for m in ("cubic", "quintic"):
        st = stepper(A0, dtau, m, 2, which, D=0.5)
        st.advance(25)
        ref = reference.integrate(A0, 0.0, dtau, 25, model(m, 2, D=0.5), 0.02)
        assert np.max(np.abs(st.A - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_chunked_advance_equals_one_call():
    A0 = field((8, 8))
    a = stepper(A0, 1e-3, "quintic", 2, None)
    b = stepper(A0, 1e-3, "quintic", 2, None)
    a.advance(300)
    for n in (1, 99, 200):
        b.advance(n)
    np.testing.assert_array_equal(a.A, b.A)


# --- uniform data: the ODE dA/dtau = A (sigma + beta |A|^2 + eps gamma |A|^4) ----------------------------
def cubic_exact(A0: complex, sigma: float, beta: float, tau: float) -> complex:
    """Closed form: R = |A|^2 solves R' = 2 R (sigma + beta R) (Bernoulli), the phase is constant."""
    R0 = abs(A0) ** 2
    y = (1.0 / R0 + beta / sigma) * math.exp(-2 * sigma * tau) - beta / sigma
    return A0 * math.sqrt((1.0 / y) / R0)


def quintic_reference(A0: complex, sigma: float, beta: float, eg: float, tau: float) -> complex:
    """R' = 2 R (sigma + beta R + eg R^2) integrated by mpmath's Taylor ODE solver at 30 digits."""
    with mpmath.workdps(30):
        R0 = mpmath.mpf(abs(A0)) ** 2
        f = mpmath.odefun(lambda t, R: 2 * R * (sigma + beta * R + eg * R**2), 0, R0)
        R = f(mpmath.mpf(tau))
        return A0 * float(mpmath.sqrt(R / R0))


@pytest.mark.parametrize("which", BUILDS)
@pytest.mark.parametrize("dim", [2, 1])
def test_uniform_data_follow_the_closed_form_cubic_solution(which, dim):
    A0, sigma, beta = 0.3 * np.exp(0.4j), 2.0, -1.5
    shape = (8, 8) if dim == 2 else (1, 8)
    st = stepper(np.full(shape, A0), 1e-4, "cubic", dim, which, sigma_c=sigma, beta_bar=beta)
    st.advance(10000)
    exact = cubic_exact(A0, sigma, beta, 1.0)
    assert np.max(np.abs(st.A - exact)) <= 1e-10 * abs(exact)


@pytest.mark.parametrize("which", BUILDS)
def test_uniform_data_follow_a_high_accuracy_quintic_ode_solution(which):
    A0, sigma, beta, gamma, eps = 0.3 * np.exp(-1.1j), 1.0, 1.0, -50.0, 0.01
    st = stepper(np.full((8, 8), A0), 1e-4, "quintic", 2, which, sigma_c=sigma, beta_bar=beta, gamma_bar=gamma, eps=eps)
    st.advance(10000)
    ref = quintic_reference(A0, sigma, beta, eps * gamma, 1.0)
    assert np.max(np.abs(st.A - ref)) <= 1e-10 * abs(ref)


@pytest.mark.parametrize(
    "m,kw",
    [
        ("cubic", {"sigma_c": 2.0, "beta_bar": -1.5}),
        ("quintic", {"sigma_c": 1.0, "beta_bar": 1.0, "gamma_bar": -50.0, "eps": 0.01}),
        ("quintic", {"sigma_c": 0.5, "beta_bar": -1.0, "gamma_bar": -30.0, "eps": 0.01}),
    ],
)
def test_uniform_run_settles_on_the_saturated_amplitude_of_the_coefficients(m, kw):
    c = {**COEF, **kw}
    R = make_coefficients(m, 2, **kw).saturated_state()
    g = c["eps"] * c["gamma_bar"] if m == "quintic" else 0.0
    assert c["sigma_c"] + c["beta_bar"] * R + g * R**2 == pytest.approx(0.0, abs=1e-12)
    st = stepper(np.full((4, 4), 0.2 + 0.1j), 2e-3, m, 2, None, closure=ConstantClosure(0.1, 0.05), **kw)
    for _ in range(40):
        st.advance(1000)
        if st.steady_ratio() < 1e-13:
            break
    assert np.max(np.abs(np.abs(st.A) - math.sqrt(R))) <= 1e-10 * math.sqrt(R)
    assert np.allclose(np.angle(st.A), np.angle(0.2 + 0.1j), atol=1e-12)
