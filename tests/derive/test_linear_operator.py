"""The project's symbolic linear operator against an independent finite-difference linearisation.

The reference (tests/references/hydrodynamics.py) is the full nonlinear right-hand side of Eqs. (1)-(6) with Table 1,
written from the paper alone, evaluated pseudo-spectrally on a periodic grid in the sheared frame at t = 0.
Its Jacobian on a single Fourier mode exp(i k.r) (component order nu, u, w, theta) is compared with
`shearband.generated.model.operator(nu0, e, theta0, eps, kx, ky)`.

Spectrum found at kx = 0 (layering modes), documented and pinned below:
  * k = 0 exactly: eigenvalues {0, 0, 0, -eta eps^2 / (nu0 theta0^(1/2))}; the triple zero is defective
    (rank 2 matrix: the shear advection w d_y u_0 gives L[u, w] = -eps, a Jordan block u <- w).
  * long waves k = eps q at fixed theta0 (e from the balance), eps -> 0: an acoustic pair
    lambda = +- i c eps q + O(eps^2), c^2 = theta0 (p'(nu0) + 2 p^2 / nu0^2), whose damping is O(eps^2), and two
    real eigenvalues of order eps^2 (lambda / eps^2 converging with O(eps^2) corrections):
      - the heat mode: -eta eps^2 / (nu0 theta0^(1/2)) at k = 0 exactly (isochoric), but for eps << k it is
        the isobaric rate (sound equilibrates the pressure first), which needs the shear-advection coupling
        u <- w (L[u, w] = -eps) feeding back through the viscous heating L[theta, u]; e.g. theta0 = 1,
        nu0 = 0.26: -1.84 eps^2 isochoric vs -0.985 eps^2 isobaric;
      - the slow density/shear mode (-> 0 as q -> 0): negative (stable) for dilute nu0 = 0.1, positive
        (long-wave layering instability) for dense nu0 = 0.55; the sign change at small q lies near
        nu0 ~ 0.345.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.references import hydrodynamics as ref

RTOL = 1e-6
NU0S = [0.1, 0.2, 0.26, 0.4, 0.55]
# (e, eps): theta0 from the balance.  All have e < 1, so lambda != 0.
E_EPS = [(0.9, 0.05), (0.5, 0.1), (0.99, 0.02)]
# layering modes (kx = 0, 1D grid) and oblique modes (kx != 0, 2D grid); each fits its box exactly
K_LAYER = [(0.0, 0.05), (0.0, 0.3), (0.0, 1.2), (0.0, -0.7)]
K_OBLIQUE = [(0.1, 0.2), (0.3, -0.7), (1.0, 0.5), (0.25, 0.0), (-0.4, 0.9)]


@pytest.fixture(scope="module")
def model():
    try:
        from shearband.generated import model as m
    except ImportError as exc:  # pragma: no cover - a missing operator is a failure, not a skip
        pytest.fail(f"shearband.generated.model not importable: {exc}")
    return m


def discrepancy(project: np.ndarray, reference: np.ndarray, tiny: float = 1e-9) -> tuple[float, float]:
    """(Frobenius relative error, max elementwise relative error over elements > tiny * ||reference||)."""
    norm = np.linalg.norm(reference)
    frob = float(np.linalg.norm(project - reference) / norm)
    big = np.abs(reference) > tiny * norm
    elem = float(np.max(np.abs(project - reference)[big] / np.abs(reference)[big]))
    return frob, elem


def assert_operator_matches(model, nu0: float, e: float, theta0: float, eps: float, kx: float, ky: float) -> None:
    reference = ref.jacobian_mode(nu0, e, theta0, eps, kx, ky)
    project = np.array(model.operator(nu0, e, theta0, eps, kx, ky), dtype=complex)
    assert project.shape == (4, 4)
    frob, elem = discrepancy(project, reference)
    if frob >= RTOL or elem >= RTOL:
        names = ("nu", "u", "w", "theta")
        worst = np.unravel_index(np.argmax(np.abs(project - reference)), (4, 4))
        pytest.fail(
            f"operator mismatch at nu0={nu0}, e={e}, theta0={theta0}, eps={eps}, k=({kx}, {ky}): "
            f"Frobenius rel {frob:.3e}, elementwise rel {elem:.3e}; worst L[{names[worst[0]]}, {names[worst[1]]}] "
            f"project {project[worst]:.12g} vs reference {reference[worst]:.12g}"
        )


def _case_id(nu0: float, e: float, eps: float) -> str:
    return f"nu{nu0}-e{e}-eps{eps}"


CASES = [(nu0, e, eps) for nu0 in NU0S for e, eps in E_EPS]


# --------------------------------------------------------------------------------------------------------------
# The project's operator
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("nu0", "e", "eps"), CASES, ids=[_case_id(*c) for c in CASES])
def test_operator_matches_fd_jacobian_for_layering_modes(model, nu0: float, e: float, eps: float) -> None:
    theta0 = ref.theta0_from_e(nu0, e, eps)
    for kx, ky in K_LAYER:
        assert_operator_matches(model, nu0, e, theta0, eps, kx, ky)


@pytest.mark.parametrize(("nu0", "e", "eps"), CASES, ids=[_case_id(*c) for c in CASES])
def test_operator_matches_fd_jacobian_for_oblique_modes(model, nu0: float, e: float, eps: float) -> None:
    theta0 = ref.theta0_from_e(nu0, e, eps)
    for kx, ky in K_OBLIQUE:
        assert_operator_matches(model, nu0, e, theta0, eps, kx, ky)


@pytest.mark.parametrize("nu0", NU0S)
def test_operator_matches_fd_jacobian_at_unit_temperature_long_waves(model, nu0: float) -> None:
    """theta0 = 1 (the paper's O(1) temperature), e from the balance, k of order eps."""
    eps = 0.01
    e = ref.e_from_theta0(nu0, 1.0, eps)
    for kx, ky in [(0.0, 0.0), (0.0, eps), (0.0, 3 * eps), (eps, 2 * eps), (0.5 * eps, -eps)]:
        assert_operator_matches(model, nu0, e, 1.0, eps, kx, ky)


@pytest.mark.parametrize(
    ("nu0", "e", "theta0", "eps"), [(0.2, 1.0, 1.0, 0.05), (0.4, 1.0, 0.7, 0.02), (0.26, 0.9, 0.3, 0.05)]
)
def test_operator_is_the_jacobian_also_off_the_steady_temperature(
    model, nu0: float, e: float, theta0: float, eps: float
) -> None:
    """Elastic e = 1 (no steady state) and an arbitrary theta0: the Jacobian is still defined."""
    for kx, ky in [(0.0, 0.4), (0.3, -0.5)]:
        assert_operator_matches(model, nu0, e, theta0, eps, kx, ky)


# --------------------------------------------------------------------------------------------------------------
# The reference itself
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("nu0", "e", "eps"), CASES, ids=[_case_id(*c) for c in CASES])
def test_homogeneous_shear_state_is_steady_at_balance_temperature(nu0: float, e: float, eps: float) -> None:
    theta0 = ref.theta0_from_e(nu0, e, eps)
    zero2 = np.zeros((4, 8, 8))
    zero1 = np.zeros((4, 8))
    # the theta equation's size: heating term (2/nu0) eta theta0^(1/2) eps^2 / 2
    scale = ref.transport(nu0, e)["eta"] * np.sqrt(theta0) * eps**2 / nu0
    assert np.max(np.abs(ref.rhs_2d(zero2, nu0, e, theta0, eps, 3.0, 5.0))) < 1e-13 * scale
    assert np.max(np.abs(ref.rhs_1d(zero1, nu0, e, theta0, eps, 5.0))) < 1e-13 * scale
    # off balance only the temperature moves: d theta/dt = (2/nu0)(eta theta^(1/2) eps^2/2 - chi)
    hot = 1.05 * theta0
    res = ref.rhs_1d(zero1, nu0, e, hot, eps, 5.0)
    tr = ref.transport(nu0, e)
    chi = (1 - e**2) / np.sqrt(2 * np.pi) * nu0**2 * tr["g"] * hot**1.5
    expected = (2 / nu0) * (tr["eta"] * np.sqrt(hot) * eps**2 / 2 - chi)
    assert expected < 0
    assert np.allclose(res[3], expected, rtol=1e-12, atol=0)
    assert np.max(np.abs(res[:3])) == 0.0


@pytest.mark.parametrize(("nu0", "e", "eps"), CASES, ids=[_case_id(*c) for c in CASES])
def test_e_from_theta0_inverts_theta0_from_e(nu0: float, e: float, eps: float) -> None:
    theta0 = ref.theta0_from_e(nu0, e, eps)
    assert ref.e_from_theta0(nu0, theta0, eps) == pytest.approx(e, rel=1e-12)


def test_steady_temperature_scales_as_eps_squared_over_inelasticity() -> None:
    """theta0 ~ eps^2 / (1 - e^2) (the paper's statement, up to the e-dependence of eta)."""
    t1 = ref.theta0_from_e(0.3, 0.9, 0.01)
    assert ref.theta0_from_e(0.3, 0.9, 0.02) == pytest.approx(4 * t1, rel=1e-14)


def _smooth_random_fields(seed: int, nu0: float, theta0: float, n: int = 16, amp: float = 0.1) -> np.ndarray:
    """Finite-amplitude periodic fields (a few low Fourier modes) with nu, theta staying positive."""
    rng = np.random.default_rng(seed)
    y, x = np.meshgrid(np.arange(n) / n, np.arange(n) / n, indexing="ij")
    out = np.zeros((4, n, n))
    scales = (nu0, np.sqrt(theta0), np.sqrt(theta0), theta0)
    for c in range(4):
        for mx, my in ((1, 0), (0, 1), (1, 1), (2, -1)):
            a, b = rng.normal(size=2)
            out[c] += (
                amp
                * scales[c]
                * (a * np.cos(2 * np.pi * (mx * x + my * y)) + b * np.sin(2 * np.pi * (mx * x + my * y)))
            )
    return out


def test_nonlinear_rhs_is_galilean_invariant_under_uniform_velocity_shift() -> None:
    """R(dphi + U e_u + W e_w) = R(dphi) - (U d_x + W d_y) dphi - W eps e_u (advection of the base shear)."""
    nu0, e, eps, lx, ly = 0.3, 0.8, 0.1, 7.0, 5.0
    theta0 = ref.theta0_from_e(nu0, e, eps)
    dphi = _smooth_random_fields(1, nu0, theta0)
    big_u, big_w = 0.3, -0.2
    shifted = dphi.copy()
    shifted[1] += big_u
    shifted[2] += big_w
    got = ref.rhs_2d(shifted, nu0, e, theta0, eps, lx, ly)
    kx = 2 * np.pi * np.fft.fftfreq(16, d=lx / 16)
    ky = 2 * np.pi * np.fft.fftfreq(16, d=ly / 16)
    kx[8] = ky[8] = 0.0
    spec = np.fft.fft2(dphi, axes=(1, 2))
    ddx = np.fft.ifft2(1j * kx[None, None, :] * spec, axes=(1, 2)).real
    ddy = np.fft.ifft2(1j * ky[None, :, None] * spec, axes=(1, 2)).real
    want = ref.rhs_2d(dphi, nu0, e, theta0, eps, lx, ly) - big_u * ddx - big_w * ddy
    want[1] -= big_w * eps
    assert np.max(np.abs(got - want)) < 1e-12 * np.max(np.abs(want))
    assert np.max(np.abs(big_u * ddx)) > 1e-3 * np.max(np.abs(want))


def test_nonlinear_rhs_conserves_mass() -> None:
    nu0, e, eps = 0.35, 0.7, 0.1
    theta0 = ref.theta0_from_e(nu0, e, eps)
    dphi = _smooth_random_fields(2, nu0, theta0, amp=0.1)
    rate = ref.rhs_2d(dphi, nu0, e, theta0, eps, 4.0, 9.0)
    assert abs(np.mean(rate[0])) < 1e-14 * np.max(np.abs(rate[0]))
    assert np.max(np.abs(rate[0])) > 1e-3


def test_nonlinear_rhs_1d_equals_2d_for_layered_fields() -> None:
    nu0, e, eps = 0.3, 0.8, 0.1
    theta0 = ref.theta0_from_e(nu0, e, eps)
    layered = _smooth_random_fields(3, nu0, theta0)[:, :, 0]
    two_d = np.repeat(layered[:, :, None], 8, axis=2)
    r1 = ref.rhs_1d(layered, nu0, e, theta0, eps, 6.0)
    r2 = ref.rhs_2d(two_d, nu0, e, theta0, eps, 3.0, 6.0)
    assert np.max(np.abs(r2 - r1[:, :, None])) < 1e-13 * np.max(np.abs(r1))


@pytest.mark.parametrize(("kx", "ky"), [(0.0, 0.3), (0.2, -0.3), (0.0, 0.0)])
def test_complex_mode_jacobian_equals_real_perturbation_jacobian(kx: float, ky: float) -> None:
    nu0, e, eps = 0.4, 0.7, 0.05
    theta0 = ref.theta0_from_e(nu0, e, eps)
    a = ref.jacobian_mode(nu0, e, theta0, eps, kx, ky, force_2d=True)
    b = ref.jacobian_mode_real(nu0, e, theta0, eps, kx, ky)
    assert np.linalg.norm(a - b) < 1e-10 * np.linalg.norm(a)


def test_1d_and_2d_grids_agree_for_layering_modes() -> None:
    nu0, e, eps = 0.26, 0.9, 0.05
    theta0 = ref.theta0_from_e(nu0, e, eps)
    for ky in (0.05, 0.3, -1.1):
        a = ref.jacobian_mode(nu0, e, theta0, eps, 0.0, ky)
        b = ref.jacobian_mode(nu0, e, theta0, eps, 0.0, ky, force_2d=True)
        assert np.linalg.norm(a - b) < 1e-12 * np.linalg.norm(a)


def _d_dnu(f, nu0: float) -> float:
    """Complex-step derivative of a real-analytic function of nu."""
    step = 1e-30
    return float(np.imag(f(nu0 + 1j * step)) / step)


@pytest.mark.parametrize(
    ("nu0", "e", "eps", "k"), [(0.26, 0.9, 0.05, 0.3), (0.55, 0.5, 0.1, -1.2), (0.1, 0.99, 0.02, 0.05)]
)
def test_layering_jacobian_matches_hand_linearisation(nu0: float, e: float, eps: float, k: float) -> None:
    """kx = 0: all 16 entries of L linearised by hand from Eqs. (1)-(6) (d_y -> i k, d_x -> 0)."""
    th = ref.theta0_from_e(nu0, e, eps)
    sq = np.sqrt(th)
    tr = {key: float(v) for key, v in ref.transport(nu0, e).items()}
    p, xi, eta, kap, lam, g = (tr[key] for key in ("p", "xi", "eta", "kappa", "lambda", "g"))
    dp = _d_dnu(lambda n: ref.transport(n, e)["p"], nu0)
    deta = _d_dnu(lambda n: ref.transport(n, e)["eta"], nu0)
    c_chi = (1 - e**2) / np.sqrt(2 * np.pi)  # chi = c_chi nu^2 g theta^(3/2) - 3(1-e^2)/8 nu^2 g theta div v
    ik = 1j * k
    hand = np.zeros((4, 4), dtype=complex)
    hand[0, 2] = -nu0 * ik
    # u: -(1/nu) d_y P_xy - w eps, P_xy = -eta theta^(1/2) (eps + d_y u) / 2
    hand[1, 0] = ik * deta * sq * eps / (2 * nu0)
    hand[1, 1] = -eta * sq * k**2 / (2 * nu0)
    hand[1, 2] = -eps
    hand[1, 3] = ik * eta * eps / (4 * sq * nu0)
    # w: -(1/nu) d_y P_yy, P_yy = p theta - (xi + eta/2) theta^(1/2) d_y w
    hand[2, 0] = -ik * dp * th / nu0
    hand[2, 2] = -(xi + eta / 2) * sq * k**2 / nu0
    hand[2, 3] = -ik * p / nu0
    # theta: -(2/nu)[P_xy (eps + d_y u) + P_yy d_y w + d_y q_y + chi]
    dnu2g = float(ref.d_nu2g_dnu(nu0))
    hand[3, 0] = -(2 / nu0) * (-deta * sq * eps**2 / 2 + lam * th**1.5 * k**2 + c_chi * dnu2g * th**1.5)
    hand[3, 1] = (2 / nu0) * eta * sq * eps * ik
    hand[3, 2] = -(2 / nu0) * (p * th - 3 * (1 - e**2) / 8 * nu0**2 * g * th) * ik
    hand[3, 3] = -(2 / nu0) * (-eta * eps**2 / (4 * sq) + kap * sq * k**2 + 1.5 * c_chi * nu0**2 * g * sq)
    fd = ref.jacobian_mode(nu0, e, th, eps, 0.0, k)
    assert np.linalg.norm(fd - hand) < 1e-9 * np.linalg.norm(hand)
    big = np.abs(hand) > 1e-9 * np.linalg.norm(hand)
    assert np.all((np.abs(fd - hand) < 1e-8 * np.abs(hand)) | ~big)
    assert np.all(np.abs(fd[~big]) < 1e-12 * np.linalg.norm(hand))


# --------------------------------------------------------------------------------------------------------------
# Spectrum of the layering modes
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("nu0", NU0S)
def test_uniform_mode_spectrum_is_triple_zero_plus_heat_mode(nu0: float) -> None:
    e, eps = 0.9, 0.05
    theta0 = ref.theta0_from_e(nu0, e, eps)
    jac = ref.jacobian_mode(nu0, e, theta0, eps, 0.0, 0.0)
    heat = -ref.transport(nu0, e)["eta"] * eps**2 / (nu0 * np.sqrt(theta0))
    ev = np.sort(np.linalg.eigvals(jac).real)
    assert ev[0] == pytest.approx(heat, rel=1e-9)
    assert np.all(np.abs(ev[1:]) < 1e-12 * abs(heat))
    # defective zero: the shear advection couples w into u, L[u, w] = -eps, rank 2
    assert jac[1, 2] == pytest.approx(-eps, rel=1e-9)
    assert np.linalg.matrix_rank(jac, tol=1e-9 * np.linalg.norm(jac)) == 2


def _split_spectrum(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(acoustic pair sorted by imaginary part, other two sorted by real part)."""
    ev = np.linalg.eigvals(jac)
    order = np.argsort(-np.abs(ev.imag))
    acoustic = np.sort_complex(ev[order[:2]])
    slow = ev[order[2:]]
    return acoustic[np.argsort(acoustic.imag)], slow[np.argsort(slow.real)]


@pytest.mark.parametrize("nu0", NU0S)
@pytest.mark.parametrize("q", [0.5, 2.0])
def test_long_wave_layering_spectrum_is_sound_pair_plus_two_order_eps2_modes(nu0: float, q: float) -> None:
    theta0 = 1.0
    epss = [0.02, 0.01, 0.005]
    sound_over_eps, slow_over_eps2, damping_over_eps2 = [], [], []
    for eps in epss:
        e = ref.e_from_theta0(nu0, theta0, eps)
        acoustic, slow = _split_spectrum(ref.jacobian_mode(nu0, e, theta0, eps, 0.0, eps * q))
        tr = ref.transport(nu0, e)
        c = np.sqrt(theta0 * (0.5 + 0.5 * (1 + e) * ref.d_nu2g_dnu(nu0) + 2 * tr["p"] ** 2 / nu0**2))
        # acoustic pair: +- i c eps q with O(eps^2) damping and O(eps^3) frequency shift
        assert acoustic[1].imag == pytest.approx(-acoustic[0].imag, rel=1e-9)
        assert acoustic[0].real == pytest.approx(acoustic[1].real, rel=1e-9)
        assert abs(acoustic[1].imag / (eps * q) - c) < 30 * eps**2 * (1 + q**2) * c
        assert acoustic[0].real < 0
        sound_over_eps.append(acoustic[1].imag / eps)
        damping_over_eps2.append(acoustic[0].real / eps**2)
        # the other two: real, O(eps^2)
        assert np.all(np.abs(slow.imag) < 1e-9 * np.abs(slow.real))
        slow_over_eps2.append(slow.real / eps**2)
    slow_over_eps2 = np.array(slow_over_eps2)
    damping_over_eps2 = np.array(damping_over_eps2)
    # lambda / eps^2 converges as eps -> 0 (successive differences shrink by ~4: O(eps^2) corrections)
    for seq in (slow_over_eps2, damping_over_eps2):
        d1 = np.abs(seq[1] - seq[0])
        d2 = np.abs(seq[2] - seq[1])
        assert np.all(d2 < 0.35 * d1 + 1e-9 * np.abs(seq[2]))
        assert np.all(d2 < 0.01 * np.abs(seq[2]))


def isobaric_heat_rate(nu0: float, e: float, theta0: float, eps: float) -> float:
    """Heat-mode rate for eps << k << 1 (sound equilibrates pressure first), hand-derived from the k -> 0 rows.

    Slow eigenvector with rate sigma = O(eps^2), D = div v = i k w:
      sigma dnu = -nu0 D,
      sigma u   = -eps w                (shear advection w d_y u_0; u = O(dnu / q) is NOT small),
      sigma dth = B D + L_tt dth + L_tn dnu + L_tu u,   L_tu = 2 i k eta theta0^(1/2) eps / nu0,
      p_nu theta0 dnu + p dth = 0        (pressure equilibrated by sound),
    with B = -(2/nu0) theta0 (p - 3 (1-e^2) nu0^2 g / 8) and L_tt, L_tn the k = 0 entries.  L_tu u reduces to
    2 eta theta0^(1/2) eps^2 / nu0^2 * dnu, so with r = -p / (p_nu theta0):
      sigma = (L_tt + (L_tn + 2 eta theta0^(1/2) eps^2 / nu0^2) r) / (1 + B r / nu0).
    """
    tr = {key: float(v) for key, v in ref.transport(nu0, e).items()}
    p, eta, g = tr["p"], tr["eta"], tr["g"]
    sq = np.sqrt(theta0)
    p_nu = 0.5 + 0.5 * (1 + e) * float(ref.d_nu2g_dnu(nu0))
    deta = _d_dnu(lambda n: ref.transport(n, e)["eta"], nu0)
    c_chi = (1 - e**2) / np.sqrt(2 * np.pi)
    l_tt = -(2 / nu0) * (-eta * eps**2 / (4 * sq) + 1.5 * c_chi * nu0**2 * g * sq)
    l_tn = -(2 / nu0) * (-deta * sq * eps**2 / 2 + c_chi * float(ref.d_nu2g_dnu(nu0)) * theta0**1.5)
    l_tn_eff = l_tn + 2 * eta * sq * eps**2 / nu0**2
    b = -(2 / nu0) * theta0 * (p - 3 * (1 - e**2) / 8 * nu0**2 * g)
    r = -p / (p_nu * theta0)
    return (l_tt + l_tn_eff * r) / (1 + b * r / nu0)


@pytest.mark.parametrize("nu0", NU0S)
def test_heat_mode_is_isochoric_at_k0_and_isobaric_for_eps_much_less_than_k(nu0: float) -> None:
    theta0, eps = 1.0, 1e-4
    e = ref.e_from_theta0(nu0, theta0, eps)
    isochoric = -ref.transport(nu0, e)["eta"] * eps**2 / (nu0 * np.sqrt(theta0))
    ev0 = np.sort(np.linalg.eigvals(ref.jacobian_mode(nu0, e, theta0, eps, 0.0, 0.0)).real)
    assert ev0[0] == pytest.approx(isochoric, rel=1e-9)
    # k = eps q with c q >> eps: extrapolate q -> 0 in q^2 from q = 0.02, 0.04
    rates = []
    for q in (0.02, 0.04):
        _, slow = _split_spectrum(ref.jacobian_mode(nu0, e, theta0, eps, 0.0, eps * q))
        rates.append(slow[0].real)
        # the other slow mode vanishes as q -> 0
        assert abs(slow[1].real) < 0.02 * abs(slow[0].real)
    extrapolated = (4 * rates[0] - rates[1]) / 3
    isobaric = isobaric_heat_rate(nu0, e, theta0, eps)
    assert extrapolated == pytest.approx(isobaric, rel=1e-3)
    assert isobaric < isochoric < 0 or isochoric < isobaric < 0
    assert abs(isobaric - isochoric) > 0.05 * abs(isochoric)


@pytest.mark.parametrize(("nu0", "unstable"), [(0.1, False), (0.55, True)])
def test_slow_layering_mode_is_unstable_only_in_the_dense_case(nu0: float, unstable: bool) -> None:
    theta0, eps, q = 1.0, 0.005, 0.1
    e = ref.e_from_theta0(nu0, theta0, eps)
    _, slow = _split_spectrum(ref.jacobian_mode(nu0, e, theta0, eps, 0.0, eps * q))
    assert bool(slow[1].real > 0) is unstable
