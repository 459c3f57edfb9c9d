"""phi_0 is an exact steady solution, and the run-time e <-> theta_0 balance equals the derivation's."""


import pytest
import sympy as sp

from shearband.derive import homogeneous
from shearband.solver import homogeneous as runtime


def test_homogeneous_state_is_an_exact_steady_solution_of_eqs_1_to_3():
    assert homogeneous.residual(frame="lab") == (0, 0, 0, 0)


def test_homogeneous_state_is_not_steady_without_the_energy_balance():
    from shearband.derive.hydrodynamics import Delta, at_base, rhs

    r = at_base(rhs()[3], frame="lab").subs(Delta, sp.Rational(1, 10))
    assert sp.simplify(r) != 0


@pytest.mark.parametrize("nu0, e, eps", [(0.1, 0.99, 0.01), (0.26, 0.9995, 0.01), (0.45, 0.7, 0.3)])
def test_theta0_from_e_and_e_from_theta0_invert_each_other(nu0, e, eps):
    theta0 = runtime.theta0_of_e(nu0, e, eps)
    assert runtime.e_of_theta0(nu0, theta0, eps) == pytest.approx(e, rel=1e-14)
    exact = homogeneous.theta0_value(nu0, e, eps)
    assert theta0 == pytest.approx(float(exact), rel=1e-13)


def test_e_from_theta0_matches_a_30_digit_root_of_the_balance():
    mp_e = homogeneous.e_value(0.2, 1.0, 0.01)
    assert runtime.e_of_theta0(0.2, 1.0, 0.01) == pytest.approx(float(mp_e), rel=1e-15)
    assert float(homogeneous.theta0_value(0.2, float(mp_e), 0.01)) == pytest.approx(1.0, rel=1e-12)


def test_theta0_too_small_for_the_shear_rate_is_refused():
    with pytest.raises(runtime.ParameterError, match="too small"):
        runtime.e_of_theta0(0.2, 1e-6, 0.5)


def test_elastic_limit_has_no_steady_temperature():
    with pytest.raises(runtime.ParameterError, match="e = 1"):
        runtime.theta0_of_e(0.2, 1.0, 0.01)
