"""Tests of the 2D direct simulation under Lees-Edwards shear, hydro/hydro2d.py, and its RK4 reference.

Short settings: grids of 8-64 points a side.  Where a test needs several remaps or a whole transient it runs at
eps = 0.05 (box 40 x 40, remap period t_r = 20, tau = 0.2 at t = 80): every rate of the problem scales with eps
(wavenumbers ~ eps, slow rates ~ eps^2), so this is the paper's eps = 0.01 set-up five times faster, with the
same number of remaps per unit tau and the same step in units of 1/eps (dt = 0.02 / eps by default)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shearband.hydro import hydro1d
from shearband.hydro.hydro2d import ETDRK4, Hydro2D, Hydro2DParams, run
from shearband.hydro.reference2d import Reference2D
from shearband.rundir.errors import BlowUp, ParameterError
from tests.references import hydrodynamics as ref


def _model(**kw) -> Hydro2D:
    base = dict(nu0=0.2, eps=0.05, theta0=1.0, Nx=16, Ny=16)
    base.update(kw)
    return Hydro2D(Hydro2DParams(**base))


def _smooth_state(md: Hydro2D, amp: float, max_mode: int = 2) -> np.ndarray:
    """Band-limited disturbance of all four fields (random phases, the same on every grid)."""
    S = md.perturbed_state(amp, max_mode, seed=1)
    for i, scale in ((1, 0.5), (2, 0.5), (3, 2.0)):
        S[i] += scale * (md.perturbed_state(amp, max_mode, seed=1 + i) - md.base_state())[0]
    return S


def _deviation(md: Hydro2D, S: np.ndarray) -> float:
    return float(np.abs(S - md.base_state()).max())


# ----------------------------------------------------------------------------------------------------
# Right-hand side and linearisation against the independent references
# ----------------------------------------------------------------------------------------------------
def test_rhs_matches_reference_rhs_2d_on_smooth_fields():
    """At s = 0 the sheared frame is the lab frame of tests/references/hydrodynamics.py.  The reference keeps the
    whole grid spectrum of every product while hydro2d truncates fluxes to the 2/3 band; for small smooth fields on
    a fine grid that truncated tail is below round-off, so the band projections agree to round-off."""
    md = _model(nu0=0.3, Nx=96, Ny=72)
    S = _smooth_state(md, 1e-3, max_mode=3)
    f = md.to_physical(S)
    dphi = f - np.array([md.nu0, 0.0, 0.0, md.theta0])[:, None, None]
    want = md.from_physical(ref.rhs_2d(dphi, md.nu0, md.e, md.theta0, md.eps, md.Lx, md.Ly))
    got = md.rhs(S, 0.0)
    for i in range(4):
        assert np.abs(got[i] - want[i]).max() < 1e-11 * np.abs(want[i]).max()


def test_rhs_matches_rk4_reference_at_any_frame_time():
    """Same semi-discretisation written twice (band arrays and rfft2 / full fft2 with a mask): equal to round-off,
    also at s != 0 where the lab wavevector is tilted."""
    md = _model(nu0=0.3, Nx=24, Ny=18)
    R = Reference2D(md.params)
    S = _smooth_state(md, 3e-3, max_mode=3)
    F = R.from_fields(md.to_physical(S))
    for s in (0.0, 3.7, -md.t_r / 2):
        a, b = md.to_physical(md.rhs(S, s)), R.fields(R.rhs(F, s))
        for i in range(4):
            assert np.abs(a[i] - b[i]).max() < 1e-13 * np.abs(b[i]).max()


@pytest.mark.parametrize("kx,ky", [(0.0, 0.3), (0.1, 0.0), (0.157, -0.42), (0.6, 0.25), (1.2, -1.5)])
def test_linear_block_matches_reference_jacobian(kx, ky):
    md = _model(nu0=0.26)
    J = ref.jacobian_mode(md.nu0, md.e, md.theta0, md.eps, kx, ky)
    assert np.abs(md.linear_block(kx, ky) - J).max() < 1e-12 * np.abs(J).max()


def test_linear_blocks_are_the_jacobian_of_the_rhs():
    """d rhs / d S on a few band modes at s != 0 equals the (real-basis) blocks used by the integrator."""
    md = _model(Nx=12, Ny=12)
    s = 0.3 * md.t_r
    K = md.wavevector_y(s)
    for m, n in ((0, 2), (1, -3), (2, 1), (3, 3)):
        J = md.linear_block(md.kx[m], K[md.My + n, m])
        for c in range(4):
            v = np.zeros(4)
            v[c] = 1e-7
            dS = md.mode_state(m, n, v)
            col = (md.rhs(md.base_state() + dS, s) - md.rhs(md.base_state() - dS, s))[:, md.My + n, m] / 2e-7
            assert np.abs(col - J[:, c]).max() < 1e-7 * np.abs(J).max()


# ----------------------------------------------------------------------------------------------------
# Exact properties
# ----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("nu0", [0.2, 0.26])
def test_homogeneous_shear_state_stays_homogeneous(nu0):
    """phi_0 through 20 remaps at the paper's eps = 0.01 (t = 2000)."""
    md = _model(nu0=nu0, eps=0.01, Nx=12, Ny=12)
    it = ETDRK4(md, md.base_state())
    it.advance(2000.0)
    assert it.remaps == 20
    d = it.S - md.base_state()
    assert np.abs(d[:, :, 1:]).max() < 1e-15 and np.abs(d[:, : md.My, 0]).max() < 1e-15
    assert abs(d[0, md.My, 0]) == 0.0 and abs(d[3, md.My, 0]) < 1e-15 * md.theta0
    assert abs(d[1, md.My, 0]) < 1e-15 and abs(d[2, md.My, 0]) < 1e-15


def test_mass_conserved_bit_for_bit_through_remaps():
    md = _model(nu0=0.3, Nx=32, Ny=32)
    S = _smooth_state(md, 5e-3)
    masses, times = [], []

    def record(t, fields):
        times.append(t)
        masses.append(md.mass(it.S))

    it = ETDRK4(md, S)
    run(it, np.arange(1, 9) * 10.0, record)
    assert it.remaps == 4 and times == list(np.arange(1, 9) * 10.0)
    assert md.mass(S) == pytest.approx(0.3 * md.Lx * md.Ly, rel=1e-15)
    assert all(mass == md.mass(S) for mass in masses)
    assert _deviation(md, it.S) > 1e-4  # the flow did evolve


def test_remap_keeps_lab_frame_values_of_band_limited_fields():
    """Lab values at s = t_r/2 in the old labels equal those at s = -t_r/2 in the new ones; a field with content in
    the modes the remap drops (|n - m| > My) does change."""
    md = _model(nu0=0.3, Nx=24, Ny=18)
    S = _smooth_state(md, 3e-3, max_mode=2)  # |n - m| <= 4 <= My = 5: nothing dropped
    before = md.to_lab(S, md.t_r / 2)
    after = md.to_lab(md.remap(S), -md.t_r / 2)
    assert np.abs(after - before).max() < 1e-15
    S = S + md.mode_state(3, -3, [1e-3, 0, 0, 0])
    assert np.abs(md.to_lab(md.remap(S), -md.t_r / 2) - md.to_lab(S, md.t_r / 2)).max() > 1e-4


def test_lab_frame_map_of_a_single_mode():
    """c exp(i(k_m x' + k_n y)) + c.c. in the sheared frame is 2 Re c exp(i(k_m x + (k_n - eps s k_m) y)) in the lab."""
    md = _model(Nx=16, Ny=12)
    c = 1e-3 * (0.3 - 0.7j)
    S = md.base_state() + md.mode_state(2, -1, [c, 0, 0, 0])
    s = 7.3
    X, Y = np.meshgrid(md.x, md.y)
    want = md.nu0 + 2 * np.real(c * np.exp(1j * (md.kx[2] * X + (md.ky[md.My - 1] - md.eps * s * md.kx[2]) * Y)))
    assert np.abs(md.to_lab(S, s)[0] - want).max() < 1e-16


def test_lab_frame_round_trip():
    md = _model(nu0=0.3, Nx=16, Ny=12)
    S = _smooth_state(md, 3e-3, max_mode=3)
    for s in (0.0, 4.2, -md.t_r / 2):
        assert np.abs(md.from_lab(md.to_lab(S, s), s) - S).max() < 1e-15
    assert np.abs(md.to_lab(S, 0.0) - md.to_physical(S)).max() < 1e-15


def test_diagnostics_against_lab_frame_fields():
    md = _model(nu0=0.3, Nx=24, Ny=18)
    S = _smooth_state(md, 3e-3, max_mode=3)
    lab = md.to_lab(S, 6.1)
    assert np.abs(md.density_profile(S) - lab[0].mean(axis=1)).max() < 1e-15
    assert np.abs(md.x_variance(S) - lab[0].var(axis=1)).max() < 1e-15 * lab[0].var(axis=1).max() + 1e-20
    assert md.mass(S) == pytest.approx(lab[0].sum() * md.Lx * md.Ly / (md.Nx * md.Ny), rel=1e-14)


# ----------------------------------------------------------------------------------------------------
# Against hydro1d and the linear theory
# ----------------------------------------------------------------------------------------------------
def test_kx0_data_reproduce_hydro1d():
    """Fields depending on y only, the paper's eps = 0.01, t up to 1000 (10 remaps, no-ops on k_x = 0): the 2D
    coefficients c_0n equal hydro1d's c_n (both exponential RK4 at the same steps) and k_x != 0 stays zero."""
    N, L = 16, 200.0
    y = -L / 2 + L * np.arange(N) / N
    k = 2 * np.pi / L
    init = np.array(
        [
            0.3 + 0.02 * np.cos(k * y) + 0.01 * np.sin(3 * k * y + 0.3),
            0.05 * np.sin(k * y),
            0.01 * np.cos(2 * k * y + 1.0),
            1.0 + 0.05 * np.sin(k * y + 0.5),
        ]
    )
    p1 = hydro1d.Hydro1DParams(
        nu0=0.3, theta0=1.0, eps=0.01, N=N, initial=init, amplitude=0.0, t_end=1000.0, output_every=100.0,
        stepper="etdrk4", adaptive=False, dt=5.0, resolution_tol=None,
    )  # fmt: skip
    r1 = hydro1d.simulate(p1)
    md = _model(nu0=0.3, eps=0.01, Nx=8, Ny=N, dt=5.0)
    it = ETDRK4(md, md.from_physical(np.repeat(init[:, :, None], md.Nx, axis=2)))
    scale = np.abs(r1.coeffs[:, :, 1:]).max()
    assert np.abs(r1.coeffs[-1] - r1.coeffs[0]).max() > 0.1 * scale  # the layers did evolve
    for t, c in zip(r1.t, r1.coeffs, strict=True):
        it.advance(t)
        assert np.abs(it.S[:, md.My :, 0] - c).max() < 1e-10 * scale
    assert it.remaps == 10 and np.abs(it.S[:, :, 1:]).max() == 0.0


def _quadratic_in_ky(kx: float, nodes: tuple[float, ...], md: Hydro2D):
    """L(kx, ky) of the reference's finite-difference Jacobian, exactly: Eqs. (1)-(6) have at most two gradients,
    so L is a quadratic polynomial in ky and three samples determine it."""
    Js = [ref.jacobian_mode(md.nu0, md.e, md.theta0, md.eps, kx, q) for q in nodes]

    def L(ky: float) -> np.ndarray:
        w = [math.prod((ky - nodes[j]) / (nodes[i] - nodes[j]) for j in range(3) if j != i) for i in range(3)]
        return sum(wi * Ji for wi, Ji in zip(w, Js, strict=True))

    return L


def test_oblique_mode_follows_linear_sheared_frame_ode_through_remaps():
    """A small mode (m, n) = (1, 1) seeded on its slow eigenvector at t = 0.  Its lab wavevector K(t) = (k_x,
    k_y - eps t k_x) swings through K_y = 0 at t = t_r (tau = 0.05) and on: |nu_k| first grows 2.6-fold (transient
    growth of the tilted mode), then decays by e^-7 by tau = 0.2, through 4 remaps.  The DNS at its default step
    follows d phi/dt = L(K(t)) phi (reference Jacobian, DOP853 at rtol 1e-12): ln|nu_k| to 1e-6.
    Amplitude 1e-7: the nonlinear correction (~2e4 |a|^2) and the round-off of the decayed mode both stay < 1e-8."""
    md = _model()
    m, n0 = 1, 1
    kx, ky = float(md.kx[m]), 2 * np.pi * n0 / md.Ly
    L = _quadratic_in_ky(kx, (-0.3, 0.05, 0.4), md)
    lam, V = np.linalg.eig(L(ky))
    slow = np.argsort(np.abs(lam))[:2]
    i = slow[np.argmax(lam[slow].real)]
    v = V[:, i] / V[0, i]
    T = 0.2 / md.eps**2
    ts = np.linspace(0.0, T, 81)
    sol = solve_ivp(lambda t, y: L(ky - md.eps * t * kx) @ y, (0.0, T), v, method="DOP853", rtol=1e-12, atol=1e-16,
                    t_eval=ts)  # fmt: skip
    ln_ode = np.log(np.abs(sol.y[0]))
    assert ln_ode.max() > math.log(2.5) and ln_ode[-1] < -7.0
    a = 1e-7
    it = ETDRK4(md, md.base_state() + md.mode_state(m, n0, a * v))
    ln = []
    for t in ts:
        it.advance(t)
        ln.append(math.log(abs(it.S[0, md.My + n0 - m * it.remaps, m]) / a))
    assert it.remaps == 4
    assert np.abs(np.array(ln) - ln_ode).max() < 1e-6


# ----------------------------------------------------------------------------------------------------
# Convergence
# ----------------------------------------------------------------------------------------------------
def test_time_step_convergence_order_is_four():
    """Errors against a dt0/16 run at dt0, dt0/2, dt0/4 (dt0 = 0.8 = 0.04/eps, through four remaps)."""
    md = _model(nu0=0.26)
    S = _smooth_state(md, 3e-3)

    def final(dt):
        it = ETDRK4(md, S, dt=dt)
        it.advance(80.0)
        return it.S

    dt0 = 0.8
    want = final(dt0 / 16)
    e = [np.abs(final(dt0 / 2**j) - want).max() for j in range(3)]
    orders = [math.log2(e[j] / e[j + 1]) for j in range(2)]
    assert all(3.5 < q < 4.5 for q in orders), orders
    assert e[2] < 1e-6 * _deviation(md, want)


def test_spectral_convergence_in_space():
    """The same band-limited finite-amplitude seed on N^2 grids, t = 30 (one remap): the error against N = 64 on
    the coarse band falls faster than any power of N (the local algebraic order grows with N)."""
    runs = {}
    for N in (12, 24, 48, 64):
        md = _model(nu0=0.3, Nx=N, Ny=N)
        it = ETDRK4(md, md.perturbed_state(1e-2, 2, seed=3))
        it.advance(30.0)
        runs[N] = (md, it.S)
    mdf, Sf = runs[64]

    def err(N):
        md, S = runs[N]
        return np.abs(S - Sf[:, mdf.My - md.My : mdf.My + md.My + 1, : md.Mx + 1]).max() / _deviation(mdf, Sf)

    e12, e24, e48 = err(12), err(24), err(48)
    p1, p2 = math.log2(e12 / e24), math.log2(e24 / e48)
    assert e48 < 1e-10
    assert p1 > 8 and p2 > p1 + 2, (p1, p2)


def test_rk4_reference_and_etdrk4_agree_as_both_converge():
    """t = 30 through two remaps on 12^2; RK4 needs dt < 0.6 here (stability at the largest K), ETDRK4 does not."""
    md = _model(nu0=0.3, Nx=12, Ny=12)
    R = Reference2D(md.params)
    S = _smooth_state(md, 3e-3)
    F = R.from_fields(md.to_physical(S))
    diffs = []
    for dt in (0.2, 0.1, 0.05):
        it = ETDRK4(md, S, dt=dt)
        it.advance(30.0)
        G, s = R.integrate(F, 30.0, dt)
        assert s == it.s and it.remaps == 2
        diffs.append(np.abs(md.to_physical(it.S) - R.fields(G)).max() / _deviation(md, it.S))
    assert diffs[0] < 1e-4 and diffs[2] < 1e-6
    assert all(8 < diffs[j] / diffs[j + 1] < 32 for j in range(2)), diffs


# ----------------------------------------------------------------------------------------------------
# Checkpoints, blow-up, parameters
# ----------------------------------------------------------------------------------------------------
def test_resume_from_state_is_bit_identical():
    md = _model(nu0=0.3, resolution_tol=None)
    S = _smooth_state(md, 5e-3)
    a = ETDRK4(md, S)
    run(a, [13.0, 47.0])
    b = ETDRK4(md, S)
    run(b, [13.0])
    st = b.state()
    c = ETDRK4(_model(nu0=0.3, resolution_tol=None), md.base_state())
    c.set_state(st)
    run(c, [47.0])
    assert np.array_equal(a.S, c.S) and (a.t, a.steps, a.remaps) == (c.t, c.steps, c.remaps)
    st["S"][:] = 0.0  # state() is a copy
    assert np.abs(b.S).max() > 0
    with pytest.raises(ParameterError, match="remap period"):
        c.set_state({**st, "remaps": st["remaps"] + 1})


def test_blow_up_is_reported_with_step_time_and_last_good_state():
    """A compressive velocity wave drives the density peak (0.68 at t = 0) past 0.7, the validity limit of g."""
    md = _model(nu0=0.6, resolution_tol=None)  # the wave steepens beyond the 16^2 band before it blows up
    S = md.base_state() + md.mode_state(0, 1, [0.04, 0, 0.3j, 0])
    with pytest.raises(BlowUp, match=r"blow-up at t=.*nu reached 0\.7.*>= 0\.7") as exc:
        run(ETDRK4(md, S), [0.25, 0.5, 1.0, 2.0])
    e = exc.value
    assert e.step > 0 and 0.25 <= e.time < 1.0
    assert e.partial["t"] in (0.25, 0.5) and e.partial["t"] < e.time and e.partial["step"] < e.step
    with pytest.raises(BlowUp, match="theta reached"):
        ETDRK4(md, md.base_state() + md.mode_state(0, 1, [0, 0, 0, 0.6])).advance(1.0)


def test_under_resolution_is_detected():
    md = _model(nu0=0.3)
    S = md.base_state() + md.mode_state(1, 1, [1e-3, 0, 0, 0]) + md.mode_state(1, md.My, [1e-5, 0, 0, 0])
    with pytest.raises(BlowUp, match="under-resolved"):
        run(ETDRK4(md, S), [1.0])
    run(ETDRK4(_model(nu0=0.3, resolution_tol=None), S), [1.0])


@pytest.mark.parametrize(
    "kw,word",
    [
        ({"nu0": float("nan")}, "nu0"),
        ({"nu0": 0.7}, "nu0"),
        ({"eps": 0.0}, "eps"),
        ({"eps": float("inf")}, "eps"),
        ({"theta0": -1.0}, "theta0"),
        ({"theta0": 1.0, "e": 0.9}, "theta0 and e"),
        ({"Lx": 0.0}, "Lx"),
        ({"Ly": 1e7}, "Ly"),
        ({"Nx": 15}, "Nx"),
        ({"Ny": 4096}, "Ny"),
        ({"Ny": 3.0}, "Ny"),
        ({"Nx": 2048, "Ny": 1024}, "Nx*Ny"),
        ({"dt": -1.0}, "dt"),
        ({"nu_limit": 1.5}, "nu_limit"),
        ({"resolution_tol": float("nan")}, "resolution_tol"),
        ({"fft_workers": 0}, "fft_workers"),
    ],
)
def test_parameters_refused_with_one_line(kw, word):
    base = dict(nu0=0.2, eps=0.01)
    base.update(kw)
    with pytest.raises(ParameterError) as exc:
        Hydro2DParams(**base).validate()
    assert word in str(exc.value) and "\n" not in str(exc.value)


def test_advance_refuses_absurd_step_counts():
    it = ETDRK4(_model(), _model().base_state(), dt=1e-6)
    with pytest.raises(ParameterError, match="steps"):
        it.advance(1e3)
