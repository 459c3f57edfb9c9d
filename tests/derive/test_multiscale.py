"""The amplitude expansion (derive/multiscale.py): a toy with closed-form Landau coefficients, and
the granular expansion's solvability, normalisation independence and eps-scaling."""

import mpmath
import pytest
import sympy as sp

from shearband.derive import coefficients, multiscale


@pytest.fixture(autouse=True)
def thirty_digits():
    with mpmath.workdps(30):
        yield


def toy_system(g: float, mu_value: str = "0.3") -> multiscale.System:
    """u_t = mu u + u_yy + g u^2 - u^3: a one-field model run through the same code path."""
    u = sp.symbols("u u_y u_yy u_yyy", real=True)
    mu = sp.Symbol("mu")
    rhs = mu * u[0] + u[2] + sp.nsimplify(g) * u[0] ** 2 - u[0] ** 3
    return multiscale.System(fields=("u",), rhs=(rhs,), jets={"u": u}, base={}, constants={mu: mpmath.mpf(mu_value)})


def test_toy_cubic_coefficient_matches_the_hand_derivation():
    mu, k, g = mpmath.mpf(3) / 10, mpmath.mpf(7) / 10, mpmath.mpf(1) / 2
    ex = multiscale.amplitude_expansion(toy_system(0.5), k, order=3, n_slow=1)
    lam = mu - k**2
    phi_mean = 2 * g / (2 * lam - mu)  # |A|^2 harmonic: (L(0) - 2 lambda) phi = -2 g
    phi_2k = g / (2 * lam - (mu - 4 * k**2))  # A^2 harmonic
    assert abs(ex.lam - lam) < 1e-28
    assert abs(ex.c[1] - (2 * g * (phi_mean + phi_2k) - 3)) < 1e-25


def test_toy_quintic_coefficient_matches_the_hand_derivation():
    mu, k = mpmath.mpf(3) / 10, mpmath.mpf(7) / 10
    ex = multiscale.amplitude_expansion(toy_system(0.0), k, order=5, n_slow=1)
    assert abs(ex.c[1] + 3) < 1e-25
    assert abs(ex.c[2] - 3 / (2 * mu + 6 * k**2)) < 1e-25


def test_toy_expansion_solves_every_order_through_five():
    system = toy_system(0.5)
    ex = multiscale.amplitude_expansion(system, mpmath.mpf(7) / 10, order=5, n_slow=1)
    assert multiscale.residual(system, ex, 5) < 1e-25


@pytest.fixture(scope="module")
def granular():
    system = multiscale.granular_system(sp.Rational(1, 5), 1, mpmath.mpf("1e-3"))
    return system, multiscale.amplitude_expansion(system, mpmath.mpf("1e-3") * mpmath.pi)


def test_granular_expansion_satisfies_each_orders_solvability_and_equation(granular):
    system, ex = granular
    assert multiscale.residual(system, ex, 5) < 1e-22
    for (m, n), vec in ex.phi.items():
        if m - n == 1 and m + n > 1:
            assert abs(sum(a * b for a, b in zip(ex.left, vec, strict=True))) < 1e-25


def test_granular_growth_rate_agrees_with_the_symbolic_operator(granular):
    import numpy as np

    from shearband.derive import homogeneous
    from shearband.generated import model

    _, ex = granular
    e = float(homogeneous.e_value(0.2, 1.0, 1e-3))
    L = np.array(model.operator(0.2, e, 1.0, 1e-3, 0.0, 1e-3 * float(mpmath.pi)), dtype=complex)
    top = max(np.linalg.eigvals(L), key=lambda z: z.real)
    assert float(mpmath.re(ex.lam)) == pytest.approx(top.real, rel=1e-10)


def test_landau_coefficient_signs_do_not_depend_on_the_eigenvector_normalisation(granular):
    system, ex = granular
    s = mpmath.mpc("0.3", "2")
    scaled = multiscale.amplitude_expansion(system, ex.k, scale=s)
    assert abs(scaled.c[1] - ex.c[1] * abs(s) ** 2) < 1e-20 * abs(ex.c[1])
    assert abs(scaled.c[2] - ex.c[2] * abs(s) ** 4) < 1e-18 * abs(ex.c[2])
    assert mpmath.sign(mpmath.re(scaled.c[1])) == mpmath.sign(mpmath.re(ex.c[1]))


def test_cubic_coefficient_scales_like_eps_squared_not_eps():
    """Refutes the paper's beta = eps beta-bar: c3/eps^2 converges, c3/eps does not."""
    a = coefficients.landau(sp.Rational(1, 5), 1, mpmath.mpf("1e-3")).c[1]
    b = coefficients.landau(sp.Rational(1, 5), 1, mpmath.mpf("1e-4")).c[1]
    assert abs(a / mpmath.mpf("1e-3") ** 2 / (b / mpmath.mpf("1e-4") ** 2) - 1) < 1e-4
    assert abs((a / mpmath.mpf("1e-3")) / (b / mpmath.mpf("1e-4")) - 10) < 1e-2
