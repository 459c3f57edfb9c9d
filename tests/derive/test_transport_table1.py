"""Table 1 and Eq. (7) of the paper, transcribed by hand, against the project's transport functions.

Every value here is computed from the paper's formulas with exact fractions (the rational parts) times
mpmath constants (sqrt(2 pi), sqrt(pi/2), 1/pi) at 50 digits; d(nu^2 g)/dnu in lambda is differentiated
by hand (and checked against mpmath's numerical derivative).
"""

from __future__ import annotations

from fractions import Fraction

import mpmath
import pytest
import sympy

DPS = 50  # working precision of the hand computation (set locally, not globally)

KEYS = ("g", "p", "xi", "eta", "kappa", "lambda")
# (nu, e): elastic, weakly and strongly inelastic, dilute to dense
POINTS = [
    (Fraction(1, 5), Fraction(1)),
    (Fraction(13, 50), Fraction(9, 10)),
    (Fraction(2, 5), Fraction(1, 2)),
    (Fraction(1, 10), Fraction(99, 100)),
    (Fraction(11, 20), Fraction(7, 10)),
    (Fraction(13, 20), Fraction(1)),
]
RTOL = 1e-12


def g_exact(nu: Fraction) -> Fraction:
    """Eq. (7): g = (1 - 7 nu/16) / (1 - nu)^2."""
    return (1 - Fraction(7, 16) * nu) / (1 - nu) ** 2


def dnu2g_exact(nu: Fraction) -> Fraction:
    """d(nu^2 g)/dnu by hand: nu (32 - 21 nu + 7 nu^2) / (16 (1 - nu)^3)."""
    return nu * (32 - 21 * nu + 7 * nu**2) / (16 * (1 - nu) ** 3)


def mp(x: Fraction) -> mpmath.mpf:
    return mpmath.mpf(x.numerator) / x.denominator


@mpmath.workdps(DPS)
def table1_by_hand(nu: Fraction, e: Fraction) -> dict[str, mpmath.mpf]:
    """Table 1 of the paper, rational parts exact, transcendental prefactors in mpmath."""
    g = g_exact(nu)
    n2g = nu**2 * g
    sqrt_2pi = mpmath.sqrt(2 * mpmath.pi)
    sqrt_pi_2 = mpmath.sqrt(mpmath.pi / 2)
    inv_pi = 1 / mpmath.pi
    p = Fraction(1, 2) * nu * (1 + (1 + e) * nu * g)
    xi = mp((1 + e) * n2g) / sqrt_2pi
    eta = sqrt_pi_2 * (
        mp(1 / (g * (7 - 3 * e)))
        + mp((1 + e) * (3 * e + 1) / (4 * (7 - 3 * e)) * nu)
        + (mp((1 + e) * (3 * e - 1) / (8 * (7 - 3 * e))) + inv_pi) * mp((1 + e) * n2g)
    )
    kappa = sqrt_2pi * (
        mp(1 / (g * (1 + e) * (19 - 15 * e)))
        + mp(3 * (2 * e**2 + e + 1) / (8 * (19 - 15 * e)) * nu)
        + (mp(9 * (1 + e) * (2 * e - 1) / (32 * (19 - 15 * e))) + inv_pi / 4) * mp((1 + e) * n2g)
    )
    lam = -sqrt_pi_2 * mp(3 * e * (1 - e) / (16 * (19 - 15 * e)) * (4 / (nu * g) + 3 * (1 + e)) * dnu2g_exact(nu))
    return {"g": mp(g), "p": mp(p), "xi": xi, "eta": eta, "kappa": kappa, "lambda": lam}


def assert_close(name: str, got: float | mpmath.mpf, want: mpmath.mpf) -> None:
    if want == 0:
        assert abs(got) < 1e-300, f"{name}: expected exactly 0, got {got}"
        return
    rel = abs((mpmath.mpf(got) - want) / want)
    assert rel < RTOL, f"{name}: got {got}, paper gives {mpmath.nstr(want, 20)} (rel. error {mpmath.nstr(rel, 3)})"


@pytest.fixture(scope="module")
def transport_module():
    try:
        from shearband.derive import transport
    except ImportError as exc:  # pragma: no cover - reported as a failure, not a skip
        pytest.fail(f"shearband.derive.transport not importable: {exc}")
    return transport


@pytest.fixture(scope="module")
def model_module():
    try:
        from shearband.generated import model
    except ImportError as exc:  # pragma: no cover
        pytest.fail(f"shearband.generated.model not importable: {exc}")
    return model


@mpmath.workdps(DPS)
def test_hand_derivative_of_nu2g_matches_numerical_derivative() -> None:
    for nu in (Fraction(1, 10), Fraction(13, 50), Fraction(3, 5)):
        numeric = mpmath.diff(lambda x: x**2 * (1 - 7 * x / 16) / (1 - x) ** 2, mp(nu))
        assert abs(mp(dnu2g_exact(nu)) - numeric) < mpmath.mpf(10) ** -40


def test_lambda_vanishes_only_for_elastic_disks() -> None:
    assert table1_by_hand(Fraction(1, 5), Fraction(1))["lambda"] == 0
    assert table1_by_hand(Fraction(13, 50), Fraction(9, 10))["lambda"] < 0


@pytest.mark.parametrize(("nu", "e"), POINTS, ids=[f"nu{float(n)}-e{float(e)}" for n, e in POINTS])
def test_derive_table1_matches_paper(transport_module, nu: Fraction, e: Fraction) -> None:
    got = transport_module.table1(
        sympy.Rational(nu.numerator, nu.denominator), sympy.Rational(e.numerator, e.denominator)
    )
    want = table1_by_hand(nu, e)
    assert set(KEYS) <= set(got), f"missing keys: {set(KEYS) - set(got)}"
    for key in KEYS:
        value = sympy.N(got[key], 40)
        assert_close(f"derive.table1[{key}]", mpmath.mpf(str(value)), want[key])


@pytest.mark.parametrize(("nu", "e"), POINTS, ids=[f"nu{float(n)}-e{float(e)}" for n, e in POINTS])
def test_generated_table1_matches_paper(model_module, nu: Fraction, e: Fraction) -> None:
    got = model_module.table1(float(nu), float(e))
    want = table1_by_hand(nu, e)
    for key in KEYS:
        assert_close(f"model.table1[{key}]", float(got[key]), want[key])


@pytest.mark.parametrize("nu", [sympy.Rational(7, 10), sympy.Rational(3, 4), sympy.Rational(99, 100)])
def test_g_refuses_area_fraction_at_or_above_0_7(transport_module, nu) -> None:
    with pytest.raises(transport_module.RangeError):
        transport_module.table1(nu, sympy.Integer(1))


def test_g_accepts_area_fraction_just_below_0_7(transport_module) -> None:
    got = transport_module.table1(sympy.Rational(699, 1000), sympy.Integer(1))
    assert_close("g(0.699)", mpmath.mpf(str(sympy.N(got["g"], 40))), mp(g_exact(Fraction(699, 1000))))
