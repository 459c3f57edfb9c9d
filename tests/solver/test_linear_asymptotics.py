"""The long-wave theory (L1, L2, slow subspace, sigma, D) against the exact 4x4 operator."""

import math

import numpy as np
import pytest
import sympy as sp

from shearband.derive import linear
from shearband.solver import homogeneous, linear_theory


def exact_slow_rate(nu0: float, theta0: float, eps: float, q_xi: float, q_zeta: float) -> float:
    """Top real part among the slow eigenvalues of the full operator, divided by eps^2."""
    st = homogeneous.resolve(nu0, eps, theta0=theta0)
    ev = linear_theory.eigenvalues(st, eps * q_xi, eps * q_zeta)
    n_slow = 2 if q_xi == 0 else 1
    return max(z.real for z in sorted(ev, key=abs)[:n_slow]) / eps**2


# Layering modes converge like eps^2, not eps: the reflection x -> -x, u -> -u maps the shear
# eps to -eps and leaves k = (0, k_y) alone, so the slow eigenvalue is even in eps. Oblique modes
# (q_xi != 0) lack that symmetry and converge like eps. At eps = 1e-2 the oblique slow root is
# not yet separated from the O(eps) shear-acoustic root, hence the smaller eps there.
@pytest.mark.parametrize(
    "nu0, theta0, q_xi, q_zeta, epsilons, order",
    [
        (0.2, 1.0, 0.0, math.pi, (1e-2, 1e-3, 1e-4), 2),
        (0.26, 1.0, 0.0, 2 * math.pi, (1e-2, 1e-3, 1e-4), 2),
        (0.4, 0.5, 0.0, 0.05, (1e-2, 1e-3, 1e-4), 2),
        (0.1, 2.0, 0.0, math.pi, (1e-2, 1e-3, 1e-4), 2),
        (0.3, 1.0, math.pi, 2 * math.pi, (1e-3, 1e-4, 1e-5), 1),
        (0.2, 1.0, -math.pi, math.pi, (1e-3, 1e-4, 1e-5), 1),
    ],
)
def test_asymptotic_sigma_error_shrinks_at_the_measured_order_in_eps(nu0, theta0, q_xi, q_zeta, epsilons, order):
    asym = linear_theory.sigma_asymptotic(nu0, theta0, q_xi, q_zeta)
    errors = [abs(exact_slow_rate(nu0, theta0, eps, q_xi, q_zeta) - asym) for eps in epsilons]
    rates = np.diff(np.log(errors)) / np.diff(np.log(epsilons))
    assert np.all(np.abs(rates - order) < 0.1), (errors, rates)


def test_leading_operator_has_the_shear_and_pressure_balanced_modes_as_kernel():
    L1 = linear.long_wave_orders()[0].subs(linear.q_xi, 0)
    s = linear.slow_subspace_layering()
    assert (L1 * s.R).applyfunc(sp.simplify) == sp.zeros(4, 2)
    assert (s.Lk * L1).applyfunc(sp.simplify) == sp.zeros(2, 4)
    assert (s.Lk * s.R).applyfunc(sp.simplify) == sp.eye(2)


def test_long_wave_expansion_reassembles_the_operator():
    L1, L2, L3 = linear.long_wave_orders()
    eps = linear.eps
    full = linear.operator().subs(
        {linear.k_x: eps * linear.q_xi, linear.k_y: eps * linear.q_zeta, linear.Delta: linear.delta_bar * eps**2}
    )
    assert (full - eps * L1 - eps**2 * L2 - eps**3 * L3).applyfunc(sp.expand) == sp.zeros(4, 4)


@pytest.mark.parametrize("nu0", [0.2, 0.26, 0.4])
def test_diffusion_coefficient_matches_finite_differences_of_the_exact_spectrum(nu0):
    eps, h = 1e-4, 1e-2
    row = linear_theory.coefficient_row(nu0)
    qc = row["q_c"]
    s = [exact_slow_rate(nu0, 1.0, eps, 0.0, qc + k * h) for k in (-1, 0, 1)]
    d2 = (s[0] - 2 * s[1] + s[2]) / h**2
    assert -d2 / 2 == pytest.approx(row["D"], rel=5e-3)
    assert (s[2] - s[0]) / (2 * h) == pytest.approx(row["dsigma_dq"], rel=5e-3)
    assert s[1] == pytest.approx(row["sigma_c"], rel=5e-3)


def test_no_layering_mode_of_the_box_is_unstable_at_the_papers_densities():
    for nu0 in (0.20, 0.26):
        assert exact_slow_rate(nu0, 1.0, 0.01, 0.0, math.pi) < 0
        assert linear_theory.coefficient_row(nu0)["sigma_c"] < 0


def test_long_waves_are_unstable_above_the_derived_crossing():
    assert exact_slow_rate(0.4, 1.0, 1e-3, 0.0, 0.05) > 0
    assert exact_slow_rate(0.3, 1.0, 1e-3, 0.0, 0.05) < 0
