"""Exact steady states of the discrete 1D hydrodynamics by Newton's method (hydro/steady.py)."""

from __future__ import annotations

import numpy as np
import pytest

from shearband.hydro import steady
from shearband.hydro.hydro1d import Hydro1D, Hydro1DParams, simulate

NU0 = 0.45
L_SUPER = 4000.0
"""A box ~6 % taller than the critical box of nu0 = 0.45 (theta0 = 1, eps = 0.01): a supercritical band."""


def model(L: float = L_SUPER, N: int = 24, nu0: float = NU0) -> Hydro1D:
    return Hydro1D(Hydro1DParams(nu0=nu0, eps=0.01, theta0=1.0, L=L, N=N, resolution_tol=None))


def eigen_guess(md: Hydro1D, a: float) -> np.ndarray:
    _, v, _ = md.slow_eigenmode(1)
    return md.base_state() + md.mode_state(a * v, 1)


@pytest.fixture(scope="module")
def band() -> steady.Steady:
    md = model()
    st = steady.newton(md, eigen_guess(md, 0.05))
    assert st.converged
    return st


def test_packing_keeps_exactly_the_two_thirds_band_and_round_trips():
    md = model()
    rng = np.random.default_rng(2)
    x = rng.standard_normal(4 * (2 * md.M + 1))
    S = steady.unpack(md, x)
    assert np.all(S[:, md.M + 1 :] == 0)
    assert np.allclose(steady.pack(md, S), x, rtol=1e-15, atol=1e-15)


def test_the_right_hand_side_leaves_the_modes_above_the_band_at_zero_so_they_are_pinned():
    md = model()
    S = eigen_guess(md, 0.05)
    S[:, md.M + 1 :] = 1e-3 * md.N  # even if they were set, their own equations vanish: neutral, hence left out
    assert np.all(md.rhs(S)[:, md.M + 1 :] == 0)


def test_newton_finds_a_steady_band_with_the_constraints_held(band):
    md = band.model
    assert band.residual < 1e-15  # units of 1/t; the rates of the problem are >= 1e-9
    c = band.coeffs
    assert c[0, 0].real == pytest.approx(NU0, abs=1e-15)  # the mass of phi_0
    assert c[1, 0] == 0.0 and abs(c[0, 1].imag) < 1e-15 * abs(c[0, 1])  # mean u' and the translation fixed
    assert c[0, 1].real > 0.03
    ph = md.to_physical(band.state)
    assert ph[0].max() < 0.7 and ph[3].min() > 0


def test_the_jacobian_has_three_neutral_directions_which_the_constraints_remove(band):
    J = steady.jacobian(band.model, band.x)
    scale = np.abs(J).max(axis=1, keepdims=True)
    s = np.linalg.svd(J / np.where(scale > 0, scale, 1.0), compute_uv=False)
    assert np.sum(s < 1e-12 * s[0]) == 3  # mass (a zero row), u' -> u' + U (a zero column), translation
    assert s[-4] > 1e-9 * s[0]


def test_the_steady_band_is_a_fixed_point_of_the_etdrk4_time_integration(band):
    md = band.model
    p = Hydro1DParams(nu0=NU0, eps=0.01, theta0=1.0, L=md.L, N=md.N, stepper="etdrk4", adaptive=False, dt=1000.0,
                      initial=md.to_physical(band.state), amplitude=0.0, t_end=1e6, output_every=5e5,
                      resolution_tol=None)  # fmt: skip
    res = simulate(p)
    c = md.to_coeffs(steady.rotate(md, md.from_coeffs(res.coeffs[-1])))  # up to a translation
    c[1, 0] = band.coeffs[1, 0]  # and the mean u'
    assert np.abs(c - band.coeffs).max() < 1e-10 * np.abs(band.coeffs[0, 1])


def test_the_supercritical_band_is_stable_and_relaxes_at_minus_twice_the_growth_rate(band):
    md = band.model
    lam = md.slow_eigenmode(1)[0].real
    stab = steady.stability(band)
    assert stab["stable"]
    rate = stab["amplitude_rate"].real
    assert -3.0 * lam < rate < -1.5 * lam  # -2 sigma, up to the O(|A|^2) correction of the saturated state


def test_the_amplitude_parametrised_branch_passes_the_subcritical_fold():
    md = model(L=6170.0, N=24, nu0=0.37)  # c3 > 0, c5 < 0: the branch bends back below L_c
    states = list(steady.branch(md, [0.01, 0.02, 0.035, 0.05, 0.06, 0.07]))
    L = np.array([s.L for s in states])
    i = int(np.argmin(L))
    assert 0 < i < len(L) - 1 and L[i] < 0.96 * md.L
    stable = [steady.stability(s)["stable"] for s in states]
    assert not stable[0] and stable[-1]


def test_the_implicit_march_keeps_the_band_and_relaxes_to_it_at_the_jacobian_rate(band):
    md = band.model
    _, c = steady.march(md, band.state, t_end=2e7, dt=1e6)
    assert np.abs(c[-1] - band.coeffs).max() < 1e-12  # a fixed point
    rate = steady.stability(band)["amplitude_rate"].real  # units of 1/t
    S0 = md.base_state()
    start = S0 + 0.98 * (band.state - S0)
    t, c = steady.march(md, start, t_end=6e7, dt=1e6, output_every=3e7)
    a = band.coeffs[0, 1].real
    d = np.abs(np.abs(c[:, 0, 1]) / a - 1)
    measured = np.log(d[2] / d[1]) / (t[2] - t[1])  # past the damped fast transient
    assert 0.8 < measured / rate < 1.2
