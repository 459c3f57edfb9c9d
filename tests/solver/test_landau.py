"""solver/landau.py: run-time Landau coefficients equal the 30-digit derivation, for any box and temperature."""

import json
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from shearband.derive import coefficients as dcoef
from shearband.derive import multiscale
from shearband.rundir.errors import ParameterError
from shearband.solver import landau

GENERATED = Path(landau.__file__).resolve().parent.parent / "generated"


def _neville(xs: list, ys: list) -> mpmath.mpf:
    t = list(ys)
    for level in range(1, len(xs)):
        t = [(xs[i] * t[i + 1] - xs[i + level] * t[i]) / (xs[i] - xs[i + level]) for i in range(len(t) - 1)]
    return t[0]


def derive_limits(nu: sp.Rational, theta: sp.Rational, q: object, eps0: str = "2e-3", n: int = 3) -> dict:
    """c3, c5 and the slaved rates (units of tau) from derive/multiscale at 30 digits, extrapolated eps -> 0.

    As derive/coefficients.nonlinear: c(eps)/eps^2 at a few eps, polynomial extrapolation in eps^2 (three
    points eps0, eps0/2, eps0/4 on the scale eps / theta0^(1/2), so the truncation error is far below 1e-10).
    """
    with mpmath.workdps(30):
        scale = mpmath.sqrt(mpmath.mpf(theta)) / max(1, mpmath.mpf(q) * mpmath.sqrt(mpmath.mpf(theta)))
        eps = [mpmath.mpf(eps0) * scale / 2**j for j in range(n)]
        c3, c5, rates = [], [], []
        for e in eps:
            ex = multiscale.amplitude_expansion(multiscale.granular_system(nu, theta, e), e * mpmath.mpf(q))
            c3.append(mpmath.re(ex.c[1]) / e**2)
            c5.append(mpmath.re(ex.c[2]) / e**2)
            rates.append(dcoef._slaved_slow_rates(ex, e))
        xs = [e**2 for e in eps]
        return {
            "c3": float(_neville(xs, c3)),
            "c5": float(_neville(xs, c5)),
            "rates": {k: float(_neville(xs, [mpmath.mpf(r[k]) for r in rates])) for k in rates[0]},
        }


# --- truncated series -------------------------------------------------------------------------------


def _series(const: float, a: float, b: float, order: int = 5) -> landau.Series:
    c = np.zeros((len(landau._monomials(order)), 1), dtype=complex)
    idx = landau._index(order)
    c[idx[(0, 0)]], c[idx[(1, 0)]], c[idx[(0, 1)]] = const, a, b
    return landau.Series(c, order)


def test_series_product_is_the_truncated_polynomial_product():
    p = _series(1.0, 1.0, 0.0) * _series(1.0, 0.0, 1.0)  # (1 + A)(1 + conj A)
    idx = landau._index(5)
    expected = {(0, 0): 1, (1, 0): 1, (0, 1): 1, (1, 1): 1}
    for mn, i in idx.items():
        assert p.c[i, 0] == expected.get(mn, 0)
    q = _series(0.0, 1.0, 1.0) ** 6  # degree 6 is truncated away
    assert not np.any(q.c)


@pytest.mark.parametrize("a", [0.5, -1, -2, 1.5, -0.5])
def test_series_power_has_the_binomial_coefficients(a):
    s = _series(4.0, 3.0, 0.0) ** a  # (4 + 3A)^a = 4^a sum_j binom(a, j) (3A/4)^j
    idx = landau._index(5)
    for j in range(6):
        binom = math.prod(a - i for i in range(j)) / math.factorial(j)
        assert s.c[idx[(j, 0)], 0] == pytest.approx(4.0**a * binom * 0.75**j, rel=1e-14)


def test_series_powers_compose_like_numbers():
    s = _series(2.0, 0.3 - 0.2j, 0.3 + 0.2j) + _series(0.0, 0.1, 0.0) * _series(0.0, 0.0, 0.4)
    for left, right in [(s**0.5 * s**0.5, s), (s * s**-1, 1.0 + 0 * s), (s**1.5, s * s**0.5), (s**2, s * s),
                        (1 / s, s**-1), (3.0 - s, -(s - 3.0))]:
        assert np.allclose(left.c, right.c, rtol=0, atol=1e-14)


# --- the hierarchy against derive/multiscale --------------------------------------------------------


@pytest.fixture(scope="module")
def granular():
    with mpmath.workdps(30):
        eps = mpmath.mpf("1e-3")
        system = multiscale.granular_system(sp.Rational(1, 5), 1, eps)
        return multiscale.amplitude_expansion(system, eps * mpmath.pi)


def test_hierarchy_at_finite_eps_equals_the_30_digit_expansion(granular):
    res = landau.hierarchy(np.array([0.2]), np.array([1.0]), np.array([math.pi]), np.array([1e-3]))
    assert res["lam"][0] == pytest.approx(complex(granular.lam), rel=1e-12)
    assert res["c3"][0] == pytest.approx(complex(granular.c[1]), rel=1e-12)
    assert res["c5"][0] == pytest.approx(complex(granular.c[2]), rel=1e-12)
    for mn, vec in granular.phi.items():
        ref = np.array([complex(x) for x in vec])
        assert np.max(np.abs(res["phi"][mn][:, 0] - ref)) <= 1e-12 * np.max(np.abs(ref)), mn


@pytest.mark.parametrize("nu0", [0.2, 0.3, 0.45])
def test_paper_box_coefficients_equal_the_committed_table(nu0):
    """generated/coefficients.json (30 digits, theta0 = 1, q = n pi); its own eps -> 0 error is < 2e-11 here."""
    rows = json.loads((GENERATED / "coefficients.json").read_text())["table"]
    row = next(r for r in rows if abs(r["nu0"] - nu0) < 1e-12)
    out = landau.coefficients(nu0, theta0=1.0, eps=0.01)
    assert out["mode"] == round(row["q_c"] / math.pi)
    for key in ("q_c", "sigma_c", "dsigma_dq", "D"):
        assert out[key] == pytest.approx(row[key], rel=1e-12), key
    for key in ("c3", "c5"):
        assert out[key] == pytest.approx(row[key], rel=1e-10), key
    assert out["beta_bar"] == pytest.approx(0.01 * out["c3"], rel=1e-15)
    assert out["gamma_bar"] == pytest.approx(0.01 * out["c5"], rel=1e-15)
    assert out["gap_ok"] == row["gap_ok"]


@pytest.mark.parametrize(
    ("nu0", "theta0", "L", "eps"),
    [
        (0.15, 2.0, None, 0.01),  # paper's box, hotter
        (0.45, 0.3, 4000.0, 0.01),  # a tall box above the long-wave onset: q_c = 2 pi / (eps L)
    ],
)
def test_off_table_coefficients_equal_the_30_digit_expansion(nu0, theta0, L, eps):
    out = landau.coefficients(nu0, theta0=theta0, eps=eps, L=L)
    ref = derive_limits(sp.nsimplify(nu0), sp.nsimplify(theta0), out["q_c"])
    assert out["c3"] == pytest.approx(ref["c3"], rel=1e-10)
    assert out["c5"] == pytest.approx(ref["c5"], rel=1e-10)
    for key, rate in ref["rates"].items():
        assert out["slaved_slow_rates"][key] == pytest.approx(rate, rel=1e-9), key
    slowest = max(ref["rates"].values())
    assert out["slowest_slaved_rate"] == pytest.approx(slowest, rel=1e-9)
    sig = out["sigma_c"]
    assert out["gap_ratio"] == pytest.approx(slowest / sig if sig < 0 else -slowest / sig, rel=1e-9)
    assert out["c3_extrapolation_error"] < 1e-10 * abs(out["c3"])


@pytest.mark.parametrize(("nu0", "q"), [(0.1, math.pi), (0.5, 0.2), (0.6, 2.0)])
def test_coefficients_obey_the_temperature_scaling_of_the_equations(nu0, q):
    """theta -> s^2 theta, v -> s v, t -> t/s, eps -> s eps leaves Eqs. (1)-(6) invariant.

    Hence c(q; theta0) = c(q theta0^(1/2); 1) / theta0^(1/2) for c3, c5 and every rate in units of tau.
    """
    th = 0.09
    a, b = landau.landau_limits([nu0, nu0], [th, 1.0], [q, q * math.sqrt(th)])
    for key in ("c3", "c5"):
        assert a[key] * math.sqrt(th) == pytest.approx(b[key], rel=1e-11)
    for key, rate in b["slaved_slow_rates"].items():
        assert a["slaved_slow_rates"][key] * math.sqrt(th) == pytest.approx(rate, rel=1e-10)


@pytest.mark.parametrize(("nu0", "theta0", "q"), [(0.05, 1.0, math.pi), (0.3, 0.01, 5.0), (0.55, 3.0, 0.1)])
def test_expansion_growth_rate_equals_the_reduced_slow_matrix(nu0, theta0, q):
    """lambda/eps^2 of the hierarchy -> sigma(q) of generated/model (Lk L2 R, derived symbolically)."""
    (lim,) = landau.landau_limits([nu0], [theta0], [q])
    assert lim["sigma_expansion"] == pytest.approx(landau.sigma(nu0, theta0, q), rel=1e-10)


# --- boxes, modes, critical box ---------------------------------------------------------------------


def test_paper_box_is_the_default_box():
    a = landau.coefficients(0.26, theta0=1.0, eps=0.02)
    b = landau.coefficients(0.26, theta0=1.0, eps=0.02, L=100.0)
    assert a == b and a["L"] == 100.0 and a["q_c"] == pytest.approx(math.pi, rel=1e-15)


def test_tall_box_picks_the_harmonic_with_the_largest_growth_rate():
    L, eps = 2.0e4, 0.01
    out = landau.coefficients(0.5, theta0=1.0, eps=eps, L=L)
    m_cap = int(L * landau.K_MAX / (2 * math.pi))
    rates = [landau.sigma(0.5, 1.0, 2 * math.pi * m / (eps * L)) for m in range(1, m_cap + 1)]
    assert out["mode"] == 1 + int(np.argmax(rates)) and out["mode"] > 1
    assert out["sigma_c"] == pytest.approx(max(rates), rel=1e-14) and out["sigma_c"] > 0


def test_ordering_test_bounds_the_resolved_harmonics():
    nu0, th, eps, L = 0.05, 1.0, 0.01, 2000.0
    e = math.sqrt(1 - landau.inelasticity(nu0, th, eps))
    m_max = landau._resolved_limit(nu0, th, e, eps, L, 60)
    ratio = landau.ordering_ratio(nu0, th, e, eps, 2 * math.pi * np.array([m_max, m_max + 1]) / L)
    assert 1 <= m_max < 60 and ratio[0] >= landau.ORDERING_FACTOR > ratio[1]


def test_restitution_or_temperature_give_the_same_state():
    a = landau.coefficients(0.35, theta0=0.5, eps=0.01)
    b = landau.coefficients(0.35, e=a["e"], eps=0.01)
    assert b["theta0"] == pytest.approx(0.5, rel=1e-13)
    assert b["c3"] == pytest.approx(a["c3"], rel=1e-10)


@pytest.mark.parametrize(("theta0", "nu0"), [(0.1, 0.4), (1.0, 0.5), (10.0, 0.6)])
def test_critical_box_equals_the_30_digit_linear_survey(theta0, nu0):
    """generated/linear_survey.json: eps L_c from a 30-digit bisection of the symbolic sigma(q)."""
    survey = json.loads((GENERATED / "linear_survey.json").read_text())["survey"]
    ref = next(s for s in survey if s["theta0"] == theta0)["critical_box_eps_L"][str(nu0)]
    out = landau.critical_box(nu0, theta0=theta0, eps=0.01)
    assert 0.01 * out["L_c"] == pytest.approx(ref, rel=1e-10)
    assert out["L"] == out["L_c"] and out["mode"] == 1 and out["sigma_c"] == 0.0 and out["gap_ratio"] is None
    assert abs(landau.sigma(nu0, theta0, out["q_c"])) < 1e-10 * abs(out["dsigma_dq"]) * out["q_c"]
    assert out["gap_ok"] == (out["slowest_slaved_rate"] < 0)
    json.dumps(out)


def test_critical_box_below_the_long_wave_onset_is_refused():
    with pytest.raises(ParameterError, match="onset") as info:
        landau.critical_box(0.3, theta0=1.0)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [
        ({"nu0": 0.3, "theta0": 1.0, "L": 0.0}, "L ="),
        ({"nu0": 0.3, "theta0": 1.0, "L": -5.0}, "L ="),
        ({"nu0": 0.3, "theta0": 1.0, "L": float("inf")}, "L ="),
        ({"nu0": 0.3, "theta0": 1.0, "L": float("nan")}, "L ="),
        ({"nu0": 0.3, "theta0": 1.0, "L": 5.0}, "too short"),
        ({"nu0": 0.05, "theta0": 1.0, "eps": 0.05, "L": 40.0}, "too short"),
        ({"nu0": 0.7, "theta0": 1.0}, "nu0"),
        ({"nu0": 0.0, "theta0": 1.0}, "nu0"),
        ({"nu0": float("nan"), "theta0": 1.0}, "nu0"),
        ({"nu0": 0.3, "theta0": 0.0}, "theta0"),
        ({"nu0": 0.3, "theta0": -1.0}, "theta0"),
        ({"nu0": 0.3, "theta0": 1e-6}, "theta0"),
        ({"nu0": 0.3}, "exactly one"),
        ({"nu0": 0.3, "theta0": 1.0, "e": 0.9}, "exactly one"),
        ({"nu0": 0.3, "e": 1.0}, "e ="),
        ({"nu0": 0.3, "theta0": 1.0, "eps": 0.0}, "eps"),
    ],
)
def test_bad_input_gets_a_one_line_parameter_error(kwargs, word):
    with pytest.raises(ParameterError, match=word) as info:
        landau.coefficients(**kwargs)
    assert "\n" not in str(info.value)


def test_result_is_json_safe_and_carries_the_contract_keys():
    out = landau.coefficients(0.2, theta0=1.0)
    keys = {"nu0", "theta0", "e", "eps", "L", "mode", "q_c", "sigma_c", "dsigma_dq", "D", "c3", "c5", "beta_bar",
            "gamma_bar", "gap_ok", "gap_ratio"}
    assert keys <= set(out)
    assert json.loads(json.dumps(out)) == out
