"""Consistency of the independent sheared-mode reference (tests/references/sheared_mode.py)."""

from __future__ import annotations

import json
import math

import mpmath
import numpy as np
import pytest

from tests.references import hydrodynamics as hydro
from tests.references import sheared_mode as sm

NU0, THETA0, EPS = 0.20, 1.0, 0.01


@pytest.mark.parametrize("nu0", [0.20, 0.26])
@pytest.mark.parametrize(
    ("kx", "ky"), [(0.0, 0.03), (0.0314, 0.0314), (0.0314, -0.45), (0.0628, -2.2), (0.5, 1.3), (-0.2, 0.0)]
)
def test_analytic_operator_matches_finite_difference_jacobian(nu0: float, kx: float, ky: float) -> None:
    e = float(sm.restitution(nu0, THETA0, EPS))
    analytic = sm.operator(nu0, THETA0, EPS, kx, ky)
    numeric = hydro.jacobian_mode(nu0, e, THETA0, EPS, kx, ky)
    assert np.max(np.abs(analytic - numeric)) < 1e-10 * max(1.0, np.max(np.abs(analytic)))


def test_mpmath_operator_rounds_to_the_double_operator() -> None:
    high = sm.operator(NU0, THETA0, EPS, 0.03, -0.7, dps=40)
    low = sm.operator(NU0, THETA0, EPS, 0.03, -0.7)
    assert np.max(np.abs(np.array(high.tolist(), dtype=complex) - low)) < 1e-15 * np.max(np.abs(low))


def test_hand_derivatives_of_table_1_match_numerical_differentiation() -> None:
    with mpmath.workdps(30):
        nu, e = mpmath.mpf("0.23"), mpmath.mpf("0.97")
        tr = sm._transport_mp(nu, e)
        for name, deriv in (("p", "dp"), ("eta", "deta"), ("n2g", "dn2g")):
            numeric = mpmath.diff(lambda x, name=name: sm._transport_mp(x, e)[name], nu)
            assert abs(numeric - tr[deriv]) < mpmath.mpf(10) ** -25 * abs(numeric)
        table = hydro.transport(float(nu), float(e))
        for name in ("g", "p", "xi", "eta", "kappa", "lambda"):
            assert float(tr[name]) == pytest.approx(float(table[name]), rel=1e-14)


@pytest.mark.parametrize("nu0", [0.20, 0.26])
def test_restitution_makes_the_shear_state_steady(nu0: float) -> None:
    e = float(sm.restitution(nu0, THETA0, EPS))
    assert e == pytest.approx(hydro.e_from_theta0(nu0, THETA0, EPS), abs=1e-15)
    rest = hydro.rhs_1d(np.zeros((4, 8)), nu0, e, THETA0, EPS, 10.0)
    heating = (2.0 / nu0) * hydro.transport(nu0, e)["eta"] * np.sqrt(THETA0) * EPS**2 / 2.0
    assert np.max(np.abs(rest)) < 1e-12 * heating  # 1 - e^2 ~ 1e-3 costs digits of the double e


def test_start_is_the_eigenvector_with_the_largest_real_part() -> None:
    with mpmath.workdps(30):
        mat = sm.operator(NU0, THETA0, EPS, EPS * math.pi, EPS * math.pi, dps=30)
        lam, vec = sm._eigen_start(mat, "least-stable")
        residual = mat * mpmath.matrix(vec) - lam * mpmath.matrix(vec)
        assert mpmath.mnorm(residual, "inf") < mpmath.mpf(10) ** -25
        assert all(lam.real >= z.real for z in mpmath.eig(mat)[0])
        assert lam.real > 0  # this oblique mode is momentarily unstable at t = 0


@pytest.mark.parametrize("q_zeta", [3.0, 20.0])
def test_streamwise_uniform_mode_grows_exactly_at_its_eigenvalue(q_zeta: float) -> None:
    """q_xi = 0: k does not move, the start eigenvector stays one, ln|nu_hat| = Re(lambda) t."""
    taus = [0.05, 0.3]
    stats: dict = {}
    got = sm.ln_ratio_mp(sm.Mode(NU0, THETA0, EPS, 0.0, q_zeta), taus, dps=30, stats=stats)
    with mpmath.workdps(40):
        for tau, value in zip(taus, got, strict=True):
            exact = stats["eigenvalue"].real * mpmath.mpf(tau) / mpmath.mpf(EPS) ** 2
            assert abs(value - exact) < mpmath.mpf(10) ** -25 * max(1, abs(exact))


def test_oblique_mode_is_converged_in_precision_and_step() -> None:
    taus = [0.01, 0.05, 0.1]
    coarse = sm.ln_ratio_mp(sm.Mode(NU0, THETA0, EPS, math.pi, math.pi), taus, dps=30, rho=8.0)
    fine = sm.ln_ratio_mp(sm.Mode(NU0, THETA0, EPS, math.pi, math.pi), taus, dps=45, rho=4.0)
    for a, b in zip(coarse, fine, strict=True):
        assert abs(a - b) < mpmath.mpf(10) ** -25 * abs(b)


def test_independent_double_precision_integrator_agrees_before_the_branch_change() -> None:
    taus = [0.01, 0.02, 0.05, 0.1]
    for q_xi, q_zeta in ((math.pi, math.pi), (math.pi, 10 * math.pi)):
        ref = sm.ln_ratio(sm.Mode(NU0, THETA0, EPS, q_xi, q_zeta), taus, dps=30)
        dbl = sm.ln_ratio_double(sm.Mode(NU0, THETA0, EPS, q_xi, q_zeta), taus, rtol=1e-12)
        assert np.allclose(dbl, ref, rtol=1e-10, atol=1e-10)


def _table() -> dict:
    return json.loads(sm.TABLE_PATH.read_text())


def test_table_covers_the_requested_cases_and_is_converged() -> None:
    table = _table()
    assert table["theta0"] == THETA0 and table["eps"] == EPS
    keys = {(case["nu0"], case["q_xi"], case["q_zeta"]) for case in table["cases"]}
    assert keys == {(nu0, *q) for nu0 in sm.TABLE_NU0 for q in sm.TABLE_Q}
    for case in table["cases"]:
        assert case["tau"] == list(sm.TABLE_TAUS)
        assert min(case["converged_digits"]) >= 15


@pytest.mark.parametrize("index", [0, 9])
def test_table_rows_are_reproduced_by_the_code_at_early_times(index: int) -> None:
    case = _table()["cases"][index]
    taus = case["tau"][:3]
    got = sm.ln_ratio(sm.Mode(case["nu0"], THETA0, EPS, case["q_xi_value"], case["q_zeta_value"]), taus, dps=30)
    assert np.allclose(got, case["ln_ratio"][:3], rtol=1e-13, atol=1e-13)
