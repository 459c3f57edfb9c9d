"""Tests of the 1D direct simulation of the full hydrodynamics, hydro/hydro1d.py (the independent check).

All fast (the whole file runs in well under a minute)."""

from __future__ import annotations

import argparse
import io
import json
import math

import numpy as np
import pytest

from shearband.hydro.hydro1d import (
    Hydro1D,
    Hydro1DParams,
    add_hydro1d_arguments,
    d_nu2g,
    g_radial,
    main_hydro1d,
    simulate,
    theta0_from_e,
    transport,
)
from shearband.rundir.errors import BlowUp, ParameterError
from tests.references import hydrodynamics as ref


# ----------------------------------------------------------------------------------------------------
# Table 1 and the energy balance
# ----------------------------------------------------------------------------------------------------
def test_transport_hand_values():
    # g(0.2) = (1 - 1.4/16) / 0.64 = 0.9125 / 0.64
    assert g_radial(0.2) == pytest.approx(0.9125 / 0.64, rel=1e-15)
    tr = transport(0.2, 1.0)
    g = 0.9125 / 0.64
    assert tr["p"] == pytest.approx(0.1 * (1 + 2 * 0.2 * g), rel=1e-14)
    assert tr["xi"] == pytest.approx(2 * 0.04 * g / math.sqrt(2 * math.pi), rel=1e-14)
    eta = math.sqrt(math.pi / 2) * (1 / (4 * g) + 2 * 4 * 0.2 / 16 + (2 * 2 / 32 + 1 / math.pi) * 2 * 0.04 * g)
    kap = math.sqrt(2 * math.pi) * (
        1 / (2 * 4 * g) + 3 * 4 * 0.2 / 32 + (9 * 2 / 128 + 1 / (4 * math.pi)) * 2 * 0.04 * g
    )
    assert tr["eta"] == pytest.approx(eta, rel=1e-14)
    assert tr["kappa"] == pytest.approx(kap, rel=1e-14)
    assert tr["lambda"] == 0.0  # e = 1
    # lambda at e = 0.9: d(nu^2 g)/dnu against a complex-step derivative
    nu = 0.3
    dG = (nu + 1e-30j) ** 2 * g_radial(nu + 1e-30j)
    assert d_nu2g(nu) == pytest.approx(dG.imag / 1e-30, rel=1e-14)
    lam = -math.sqrt(math.pi / 2) * 3 * 0.9 * 0.1 / (16 * 5.5) * (4 / (nu * g_radial(nu)) + 5.7) * d_nu2g(nu)
    assert transport(nu, 0.9)["lambda"] == pytest.approx(lam, rel=1e-12)


@pytest.mark.parametrize("nu0,theta0,eps", [(0.2, 1.0, 0.01), (0.45, 2.5, 0.05), (0.1, 0.3, 0.1)])
def test_energy_balance_roundtrip(nu0, theta0, eps):
    md = Hydro1D(Hydro1DParams(nu0=nu0, theta0=theta0, eps=eps))
    assert 0.0 < md.e < 1.0
    assert md.theta0 == pytest.approx(theta0, rel=1e-13)
    tr = transport(nu0, md.e, md.delta)
    heating = tr["eta"] * math.sqrt(md.theta0) * eps**2 / 2
    chi = (1 - md.e**2) / (4 * math.sqrt(2 * math.pi)) * nu0**2 * tr["g"] * math.sqrt(md.theta0) * 4 * md.theta0
    assert chi == pytest.approx(heating, rel=1e-10)
    md2 = Hydro1D(Hydro1DParams(nu0=nu0, e=md.e, eps=eps))
    assert md2.theta0 == pytest.approx(theta0_from_e(nu0, eps, e=md.e), rel=1e-15)
    assert md2.theta0 == pytest.approx(theta0, rel=1e-9)  # e rounded to a double near 1


# ----------------------------------------------------------------------------------------------------
# Exact properties
# ----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("nu0,theta0,eps", [(0.2, 1.0, 0.01), (0.5, 2.0, 0.03)])
def test_homogeneous_state_is_steady(nu0, theta0, eps):
    md = Hydro1D(Hydro1DParams(nu0=nu0, theta0=theta0, eps=eps))
    r = md.to_coeffs(md.rhs(md.base_state()))
    # the shear heating of the theta equation is ~ eta eps^2 / nu; the residual is round-off of it
    scale = transport(nu0, md.e)["eta"] * eps**2 / nu0
    assert np.abs(r).max() < 1e-14 * scale
    for stepper in ("rk4", "etdrk4"):
        p = Hydro1DParams(nu0=nu0, theta0=theta0, eps=eps, N=16, t_end=300.0, dt=1.5, amplitude=0.0, stepper=stepper)
        res = simulate(p)
        c = res.coeffs[-1]
        assert abs(c[0, 0] - nu0) < 1e-15 and abs(c[3, 0] - md.theta0) < 1e-13
        assert np.abs(c[:, 1:]).max() == 0.0 and abs(c[1, 0]) < 1e-15 and abs(c[2, 0]) < 1e-15


@pytest.mark.parametrize("stepper", ["rk4", "etdrk4"])
def test_mass_conserved_to_round_off(stepper):
    N, L = 32, 200.0
    y = -L / 2 + L * np.arange(N) / N
    kk = 2 * np.pi / L
    init = np.array(
        [
            0.3 + 0.02 * np.cos(kk * y) + 0.01 * np.sin(3 * kk * y + 0.3),
            0.3 * np.sin(kk * y) + 0.1 * np.cos(2 * kk * y),
            0.01 * np.cos(2 * kk * y + 1.0),
            1.0 + 0.1 * np.sin(kk * y + 0.5),
        ]
    )
    p = Hydro1DParams(
        nu0=0.3,
        theta0=1.0,
        eps=0.01,
        N=N,
        initial=init,
        amplitude=0.0,
        t_end=3000.0,
        stepper=stepper,
        adaptive=False,
        resolution_tol=None,
    )
    res = simulate(p)
    assert res.mass[0] == pytest.approx(0.3 * L, rel=1e-15)
    assert np.all(res.mass == res.mass[0])  # bit for bit: the k = 0 density coefficient is never changed
    assert np.abs(res.amplitude("nu", 1)[-1]) < np.abs(res.amplitude("nu", 1)[0])  # something happened


def test_y_momentum_conserved():
    """d_t int nu w = - int d_y(nu w^2 + P_yy) = 0; with int nu w = 0 also int nu u' is conserved."""
    p = Hydro1DParams(nu0=0.25, theta0=1.0, eps=0.01, N=24, amplitude=2e-3, t_end=2000.0, store_fields=True)
    res = simulate(p)
    nu, u, w = res.fields[:, 0], res.fields[:, 1], res.fields[:, 2]
    assert np.abs((nu * w).mean(axis=1)).max() < 1e-14
    pu = (nu * u).mean(axis=1)
    assert np.abs(pu - pu[0]).max() < 1e-12 * np.abs(u).max()


@pytest.mark.parametrize("nu0,theta0,eps", [(0.3, 1.0, 0.01), (0.45, 2.0, 0.05)])
def test_rhs_matches_reference_rhs_1d_on_smooth_fields(nu0, theta0, eps):
    """tests/references/hydrodynamics.rhs_1d keeps the whole grid spectrum of every product, hydro1d truncates the
    fluxes to the 2/3 band: for small smooth fields on a fine grid the truncated tail is below round-off, so the
    band projections agree to round-off (for theta ~1e-12 of its right-hand side: round-off of the O(theta0^(3/2))
    terms of Eq. (3) that cancel between heating and dissipation)."""
    md = Hydro1D(Hydro1DParams(nu0=nu0, theta0=theta0, eps=eps, N=96))
    k = 2 * np.pi / md.L
    y = md.y
    fields = np.array(
        [
            nu0 + 1e-3 * np.cos(k * y) + 5e-4 * np.sin(2 * k * y + 0.4),
            1e-3 * np.sin(k * y + 1.0) - 4e-4 * np.cos(3 * k * y),
            7e-4 * np.cos(2 * k * y + 0.2) + 3e-4 * np.sin(k * y),
            md.theta0 * (1.0 + 2e-3 * np.sin(k * y + 0.5) - 1e-3 * np.cos(3 * k * y + 0.1)),
        ]
    )
    S = md.from_physical(fields)
    dphi = md.to_physical(S) - np.array([nu0, 0.0, 0.0, md.theta0])[:, None]
    want = md.from_physical(ref.rhs_1d(dphi, nu0, md.e, md.theta0, eps, md.L))
    got = md.rhs(S)
    for i in range(4):
        assert np.abs(got[i] - want[i]).max() < 1e-11 * np.abs(want[i]).max()


# ----------------------------------------------------------------------------------------------------
# Linearisation
# ----------------------------------------------------------------------------------------------------
def _hand_linearisation(md: Hydro1D, k: float) -> np.ndarray:
    """The 4x4 linear operator at phi_0, derived by hand from Eqs. (1)-(6) (d/dnu by complex step)."""
    nu0, th0, eps, e, d = md.nu0, md.theta0, md.eps, md.e, md.delta
    h = 1e-30

    def dnu(q):
        return transport(nu0 + 1j * h, e, d)[q].imag / h

    tr = transport(nu0, e, d)
    eta, p, xi, kap, lam = (tr[q] for q in ("eta", "p", "xi", "kappa", "lambda"))
    G, Gp = nu0**2 * tr["g"], d_nu2g(nu0)
    s, ik = math.sqrt(th0), 1j * k
    ce = d * (2 - d) / (4 * math.sqrt(2 * math.pi))
    dPxy = np.array([-0.5 * dnu("eta") * s * eps, -0.5 * eta * s * ik, 0, -0.25 * eta * eps / s])
    dPyy = np.array([dnu("p") * th0, 0, -(xi + eta / 2) * s * ik, p])
    dq = np.array([-lam * th0 * s * ik, 0, 0, -kap * s * ik])
    dchi = ce * np.array([4 * Gp * th0**1.5, 0, -3 * math.sqrt(math.pi / 2) * G * th0 * ik, 6 * G * s])
    e1, e2 = np.eye(4)[1], np.eye(4)[2]
    J = np.zeros((4, 4), complex)
    J[0] = -ik * nu0 * e2
    J[1] = -eps * e2 - ik * dPxy / nu0
    J[2] = -ik * dPyy / nu0
    J[3] = (2 / nu0) * (-eps * dPxy + 0.5 * eta * s * eps * ik * e1 - p * th0 * ik * e2 - ik * dq - dchi)
    return J


@pytest.mark.parametrize(
    "nu0,theta0,eps,L", [(0.2, 1.0, 0.01, None), (0.4, 2.0, 0.05, 300.0), (0.1, 0.5, 0.1, 50.0), (0.5, 1.0, 0.01, 5e3)]
)
def test_linear_matrix_matches_hand_linearisation(nu0, theta0, eps, L):
    md = Hydro1D(Hydro1DParams(nu0=nu0, theta0=theta0, eps=eps, L=L))
    for m in (0, 1, 2, 5):
        J, H = md.linear_matrix(m), _hand_linearisation(md, md.k[m])
        assert np.abs(J - H).max() < 1e-9 * np.abs(H).max()
    # k = 0: the mean temperature relaxes at eta eps^2 / (nu0 theta0^(1/2)), the other three are neutral
    lam0 = np.sort(np.linalg.eigvals(md.linear_matrix(0)).real)
    rate = transport(nu0, md.e)["eta"] * eps**2 / (nu0 * math.sqrt(md.theta0))
    assert lam0[0] == pytest.approx(-rate, rel=1e-8)
    assert np.abs(lam0[1:]).max() < 1e-10 * rate


# ----------------------------------------------------------------------------------------------------
# Small disturbances follow the eigenvalue
# ----------------------------------------------------------------------------------------------------
def _measured_rate(res):
    A = np.abs(res.A)
    return math.log(A[-1] / A[0]) / (res.t[-1] - res.t[0])


@pytest.mark.parametrize(
    "nu0,theta0,eps,L,m,T,stepper",
    [
        (0.2, 1.0, 0.01, None, 1, 400.0, "rk4"),  # stable, paper's box
        (0.26, 1.0, 0.01, None, 2, 200.0, "rk4"),
        (0.4, 2.0, 0.05, 300.0, 1, 200.0, "rk4"),
        (0.5, 1.0, 0.01, 5e3, 1, 2e5, "etdrk4"),  # unstable long-wave layering mode, rate ~ +6e-8
    ],
)
def test_small_disturbance_grows_at_eigenvalue(nu0, theta0, eps, L, m, T, stepper):
    p = Hydro1DParams(
        nu0=nu0, theta0=theta0, eps=eps, L=L, N=16, mode=m, amplitude=1e-7, t_end=T, stepper=stepper, output_every=T
    )
    lam, _, _ = Hydro1D(p).slow_eigenmode(m)
    rate = _measured_rate(simulate(p))
    # tolerance: 1e-6 relative (nonlinear correction ~ b |A|^2 ~ 1e-10 relative, time stepping far below)
    assert abs(rate - lam.real) < 1e-6 * abs(lam.real)
    if nu0 == 0.5:
        assert lam.real > 0 and rate > 0


def test_rate_converges_quadratically_as_amplitude_goes_to_zero():
    lam = None
    errs = []
    for a in (2e-3, 1e-3, 5e-4):
        p = Hydro1DParams(nu0=0.2, theta0=1.0, eps=0.01, N=16, amplitude=a, t_end=400.0, output_every=400.0)
        lam = Hydro1D(p).slow_eigenmode(1)[0].real if lam is None else lam
        errs.append(_measured_rate(simulate(p)) - lam)
    errs = np.array(errs)
    assert np.all(np.abs(errs) > 1e-9 * abs(lam))  # the nonlinear correction is resolved ...
    ratios = errs[:-1] / errs[1:]
    assert np.all((ratios > 3.7) & (ratios < 4.3))  # ... and is O(|A|^2)


def test_eigenmode_seed_keeps_its_shape():
    p = Hydro1DParams(nu0=0.3, theta0=1.0, eps=0.01, N=16, amplitude=1e-7 * (1 + 1j), t_end=500.0, output_every=500.0)
    md = Hydro1D(p)
    _, v, _ = md.slow_eigenmode(1)
    res = simulate(p)
    c = res.coeffs[-1, :, 1]
    assert np.abs(c / c[0] - v).max() < 1e-8 * np.abs(v).max()
    assert np.angle(res.A[-1]) == pytest.approx(np.angle(1 + 1j), abs=1e-10)  # real slow eigenvalue


def test_slow_amplitude_filters_other_branches():
    """Seeding only the density excites all four branches; the left-eigenvector projection w^H c_m still
    evolves exactly as exp(lambda t), while the raw density coefficient does not."""
    p = Hydro1DParams(nu0=0.2, theta0=1.0, eps=0.01, N=16, init_field="nu", amplitude=1e-7, t_end=300.0)
    res = simulate(p)
    lam = complex(*res.info["slow_eigenvalue"])
    a = res.slow_amplitude()
    assert np.abs(a / (a[0] * np.exp(lam * res.t)) - 1).max() < 1e-7
    assert np.abs(res.A / (res.A[0] * np.exp(lam * res.t)) - 1).max() > 1e-2
    # for a pure eigenmode the projection is the density coefficient
    res = simulate(Hydro1DParams(nu0=0.2, theta0=1.0, eps=0.01, N=16, amplitude=1e-7, t_end=10.0))
    assert res.slow_amplitude()[0] == pytest.approx(res.A[0], rel=1e-12)


def test_long_box_layering_mode_is_unstable_and_saturates_supercritically():
    """Short version of the direct-simulation check (full runs: the direct-check study).

    nu0 = 0.5, theta0 = 1, eps = 0.01, L = 1.05 L_c (L_c = 3438.67): sigma = +1.92e-8 > 0, and the measured
    cubic coefficient b of d ln|A|/dt = sigma + b |A|^2 (A = slow-mode density amplitude, two-amplitude
    difference quotient after the slaved modes have adjusted) is negative, -7.8e-6 on its plateau (t ~ 1e7;
    -7.6e-6 by t = 1e6 used here): supercritical."""
    L = 3438.67 * 1.05
    runs = {}
    for a in (5e-3, 1e-2):
        p = Hydro1DParams(
            nu0=0.5,
            theta0=1.0,
            eps=0.01,
            L=L,
            N=16,
            amplitude=a,
            t_end=1e6,
            output_every=1e5,
            stepper="etdrk4",
            adaptive=False,
            dt=1000.0,
        )
        runs[a] = simulate(p)
    sigma = runs[a].info["slow_eigenvalue"][0]
    assert sigma == pytest.approx(1.9222e-8, rel=1e-3)
    t = runs[a].t
    rate = {a: np.gradient(np.log(np.abs(r.slow_amplitude())), t) for a, r in runs.items()}
    a2 = {a: np.abs(r.slow_amplitude()) ** 2 for a, r in runs.items()}
    b = (rate[1e-2] - rate[5e-3]) / (a2[1e-2] - a2[5e-3])
    assert np.all((b[5:] < -6.5e-6) & (b[5:] > -8.5e-6))


# ----------------------------------------------------------------------------------------------------
# Convergence
# ----------------------------------------------------------------------------------------------------
def test_spectral_convergence_in_N():
    """A smooth finite-amplitude solution at N and 2N agrees to ~1e-10 (and the error drops fast with N).

    The initial fields are the same band-limited functions on every grid (an eigen-seed would differ between
    grids by the ~1e-10 error of the finite-difference eigenvector)."""
    L = 200.0
    kk = 2 * np.pi / L

    def run(N):
        y = -L / 2 + L * np.arange(N) / N
        init = np.array(
            [
                0.2 + 1e-3 * np.cos(kk * y),
                0.03 * np.sin(kk * y),
                1e-4 * np.sin(kk * y + 0.2),
                1.0 - 7e-3 * np.cos(kk * y),
            ]
        )
        p = Hydro1DParams(nu0=0.2, theta0=1.0, eps=0.01, L=L, N=N, initial=init, amplitude=0.0, t_end=300.0, dt=1.0)
        return simulate(p).coeffs[-1]

    c12, c24, c48 = run(12), run(24), run(48)
    scale = np.abs(c48[:, 1:]).max(axis=1)[:, None]

    def err(c):
        return np.max(np.abs(c[:, 1:] - c48[:, 1 : c.shape[1]]) / scale)

    assert err(c24) < 1e-10
    assert err(c12) > 1e2 * err(c24)


@pytest.mark.parametrize("stepper,dt0,T", [("rk4", 2.0, 120.0), ("etdrk4", 16.0, 480.0)])
def test_time_step_convergence_order(stepper, dt0, T):
    """Errors against a dt0/16 reference at dt0, dt0/2, dt0/4: both measured orders in [3.5, 4.5] (fourth order)."""

    def run(dt):
        p = Hydro1DParams(
            nu0=0.2,
            theta0=1.0,
            eps=0.01,
            N=16,
            amplitude=2e-3,
            t_end=T,
            dt=dt,
            stepper=stepper,
            output_every=T,
            adaptive=False,
        )
        return simulate(p).coeffs[-1]

    ref = run(dt0 / 16)
    e = [np.abs(run(dt0 / 2**j) - ref).max() for j in range(3)]
    orders = [math.log2(e[j] / e[j + 1]) for j in range(2)]
    assert all(3.5 < q < 4.5 for q in orders), orders


def test_adaptive_etdrk4_matches_fine_rk4():
    """Step-doubling control from a far too large initial step: rejects, settles, and meets the tolerance."""
    base = dict(nu0=0.2, theta0=1.0, eps=0.01, N=16, amplitude=3e-3, t_end=1000.0, output_every=500.0)
    ref = simulate(Hydro1DParams(**base, dt=1.0)).coeffs[-1]
    for tol in (1e-8, 1e-10):
        res = simulate(Hydro1DParams(**base, stepper="etdrk4", dt=400.0, adaptive=True, tol=tol))
        err = np.abs(res.coeffs[-1] - ref).max() / np.abs(ref[:, 1:]).max()
        assert res.info["rejected"] > 0 and res.info["dt_max"] < 400.0
        assert err < 100 * tol


# ----------------------------------------------------------------------------------------------------
# Parameters, blow-up, CLI helper
# ----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kw,word",
    [
        ({"nu0": 0.75}, "nu0"),
        ({"nu0": 0.0}, "nu0"),
        ({"nu0": 0.2, "eps": -1.0}, "eps"),
        ({"nu0": 0.2, "theta0": 1.0, "e": 0.9}, "theta0 and e"),
        ({"nu0": 0.2, "e": 1.0}, "e="),
        ({"nu0": 0.2, "N": 15}, "N="),
        ({"nu0": 0.2, "N": 16, "mode": 6}, "mode="),
        ({"nu0": 0.2, "init_field": "rho"}, "init_field"),
        ({"nu0": 0.2, "stepper": "euler"}, "stepper"),
        ({"nu0": 0.2, "L": 0.0}, "L="),
        ({"nu0": 0.2, "initial": np.zeros((3, 32))}, "initial"),
    ],
)
def test_validate_one_line_errors(kw, word):
    with pytest.raises(ParameterError) as exc:
        Hydro1DParams(**kw).validate()
    msg = str(exc.value)
    assert word in msg and "\n" not in msg
    assert isinstance(exc.value, ValueError)


def test_no_balance_for_tiny_theta0():
    with pytest.raises(ParameterError, match="theta0"):
        Hydro1D(Hydro1DParams(nu0=0.2, theta0=1e-12, eps=0.5))


def test_blow_up_is_detected():
    # a density wave of amplitude 2 * 0.12 around nu0 = 0.5 crosses nu = 0.7 (limit of g) at once
    p = Hydro1DParams(nu0=0.5, theta0=1.0, eps=0.01, N=16, init_field="nu", amplitude=0.12, t_end=100.0)
    with pytest.raises(BlowUp, match=r"blow-up at t=0:.*nu reached .*0\.7") as exc:
        simulate(p)
    assert exc.value.partial is not None and len(exc.value.partial.t) == 1
    # temperature driven negative
    p = Hydro1DParams(nu0=0.2, theta0=1.0, eps=0.01, N=16, init_field="theta", amplitude=0.6, t_end=100.0)
    with pytest.raises(BlowUp, match="theta reached"):
        simulate(p)


def test_main_hydro1d_helper():
    ap = argparse.ArgumentParser()
    add_hydro1d_arguments(ap)
    out = io.StringIO()
    assert main_hydro1d(ap.parse_args(["--nu0", "0.2", "--linear", "--json"]), out=out) == 0
    rep = json.loads(out.getvalue())
    assert len(rep["eigenvalues"]) == 4 and rep["slow_rate_over_eps2"] < 0
    out = io.StringIO()
    args = ap.parse_args(["--nu0", "0.2", "--N", "16", "--t-end", "100", "--amplitude", "1e-4", "--json"])
    assert main_hydro1d(args, out=out) == 0
    rep = json.loads(out.getvalue())
    assert rep["status"] == "ok" and len(rep["series"]["t"]) > 2
    assert main_hydro1d(ap.parse_args(["--nu0", "0.9"]), out=io.StringIO()) == 2
