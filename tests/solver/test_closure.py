"""The adiabatic closure (derive/closure.py, solver/closure.py): against the independent sheared-mode reference,
its reduction at K_xi = 0, its long-wave D1, D2, the spectral path's exactness, the stencils' refusal, the
2D -> 1D switch, the H1-H3 closure's closed form, the scene key and `shearband closure`."""

from __future__ import annotations

import argparse
import json
import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from shearband.bench.accuracy import shortened_scene
from shearband.derive import closure as derive_closure
from shearband.derive import hybrid as derive_hybrid
from shearband.generated import closure as generated_closure
from shearband.rundir.errors import BlowUp
from shearband.solver import closure_query, landau, linear_theory, runner, spectral
from shearband.solver.closure import AdiabaticClosure, HybridClosure, closure_for_scene
from shearband.solver.coefficients import Coefficients
from shearband.solver.scene import SceneError, with_overrides
from tests.references import sheared_mode

THETA0, EPS = 1.0, 0.01
TAUS = (0.05, 0.1, 0.2)
MODES = (("pi", "pi"), ("pi", "0"), ("pi", "-pi"), ("2 pi", "pi"), ("pi", "10 pi"))
ERROR_BOUND = {  # |closure - reference| in units of ln, at tau = 0.05, 0.1, 0.2 (both densities), as measured
    ("pi", "pi"): (0.1, 1.6, 2.3),
    ("pi", "0"): (2.3, 2.0, 3.1),
    ("pi", "-pi"): (2.9, 2.6, 1.6),
    ("2 pi", "pi"): (0.4, 1.1, 47.0),  # tau = 0.2: the least damped branch has changed (A2 takes it at once)
    ("pi", "10 pi"): (7.8, 14.3, 34.1),  # the TDGL's own layering error at K_zeta = 9 pi (A3), see below
}
ADIABATIC_BOUND = 2.4
"""|int s - reference| without A3's layering offset, for (pi, 10 pi): the adiabatic part alone."""


def reference(nu0: float, q: tuple[str, str]) -> list[float]:
    """ln_ratio of tests/references at TAUS: its table if present, else its integrator."""
    if sheared_mode.TABLE_PATH.exists():
        for case in json.loads(sheared_mode.TABLE_PATH.read_text())["cases"]:
            if case["nu0"] == nu0 and (case["q_xi"], case["q_zeta"]) == q:
                return [case["ln_ratio"][case["tau"].index(t)] for t in TAUS]
    qx, qz = (sheared_mode.q_value(s) for s in q)
    return sheared_mode.ln_ratio(sheared_mode.Mode(nu0, THETA0, EPS, qx, qz), TAUS, dps=40)


LONG_BOX = (0.45, 3964.63)
"""nu0 and box height L (d) of the unstable band scene (scenes/dns-band-nu045.toml): 1.05 L_c."""
LONG_BOX_BOUND = 1.6
"""|closure - reference| in units of ln over TAUS in that box, as measured (at most 1.48); a zero closure is off by
up to 3.8 there (the transient growth of (1, 1), the decay of (2, 0))."""


def test_adiabatic_closure_of_a_long_box_takes_its_critical_harmonic_and_follows_the_hydrodynamics():
    nu0, L = LONG_BOX
    row = landau.coefficients(nu0, THETA0, None, EPS, L)
    closure = AdiabaticClosure.derived(nu0, THETA0, EPS, L)
    assert closure.q_c == pytest.approx(2 * math.pi / (EPS * L), rel=1e-14) == row["q_c"]
    for m_xi, m_zeta in ((1, 0), (2, 0), (1, 1), (1, -1)):
        K_xi, K_zeta = (2 * math.pi * m / (EPS * L) for m in (m_xi, m_zeta))
        mode = sheared_mode.Mode(nu0, THETA0, EPS, K_xi, row["q_c"] + K_zeta)
        ref = np.array(sheared_mode.ln_ratio(mode, TAUS, dps=30))
        got = np.array(closure_query.ln_ratio(closure, row["sigma_c"], row["D"], K_xi, K_zeta, TAUS))
        assert np.all(np.abs(got - ref) <= LONG_BOX_BOUND), f"mode ({m_xi}, {m_zeta}): {got - ref}"
        assert np.max(np.abs(ref - row["sigma_c"] * np.array(TAUS))) > 0.3  # the hydrodynamics does act here


@pytest.fixture(scope="module", params=[0.20, 0.26])
def setup(request):
    nu0 = request.param
    row = linear_theory.coefficient_row(nu0, THETA0)
    closure = AdiabaticClosure(nu0, THETA0, EPS, row["q_c"])
    return nu0, row, closure, HybridClosure.derived(nu0, THETA0, EPS)


@pytest.mark.parametrize("q", MODES, ids=["-".join(m).replace(" ", "") for m in MODES])
def test_adiabatic_closure_follows_the_linear_sheared_frame_hydrodynamics(setup, q):
    nu0, row, closure, hybrid = setup
    qx, qz = (sheared_mode.q_value(s) for s in q)
    K_xi, K_zeta = qx, qz - row["q_c"]  # A1: the TDGL mode of the hydrodynamic mode (q_xi, q_zeta)
    ref = np.array(reference(nu0, q))
    got = np.array(closure_query.ln_ratio(closure, row["sigma_c"], row["D"], K_xi, K_zeta, TAUS))
    h13 = np.array(closure_query.ln_ratio(hybrid, row["sigma_c"], row["D"], K_xi, K_zeta, TAUS))
    err = np.abs(got - ref)
    assert np.all(err <= ERROR_BOUND[q]), f"errors {err} at tau = {TAUS}"
    assert np.all(np.abs(h13 - ref) > err)  # the H1-H3 closure is further off at every time
    if q == ("pi", "10 pi"):
        offset = row["sigma_c"] - row["D"] * K_zeta**2 - float(closure.layering(np.array([qz]))[0])
        assert np.all(np.abs(got - offset * np.array(TAUS) - ref) <= ADIABATIC_BOUND)


def test_closure_is_the_tdgl_layering_rate_at_k_xi_zero(setup):
    _, row, closure, _ = setup
    kz = np.pi * np.arange(-6, 7)
    for tau in (0.0, 0.03, 0.4):
        assert np.all(closure.xi_rate(0.0, kz, tau) == 0.0)
        assert np.all(closure.xi_exponent(0.0, kz, 0.0, tau) == 0.0)
        assert np.all(closure.xi_rate_grid(np.array([0.0, np.pi]), kz, tau)[0] == 0.0)
    assert generated_closure.layering_rate(row["sigma_c"], row["D"], 0.0) == row["sigma_c"]
    # and the rate is continuous there: the exact xi-part vanishes with K_xi
    small = [abs(float(closure.xi_rate_exact(d, np.pi, 0.02))) for d in (1e-3, 1e-5)]
    assert small[1] < small[0] < 0.5


def test_a_xi_uniform_field_evolves_as_the_1d_equation(setup):
    """Eqs. (11)-(12) unchanged: a xi-uniform field under the closure is the 1D solution (to round-off)."""
    _, row, closure, _ = setup
    n = 16
    z = -1.0 + 2.0 * np.arange(n) / n
    line = 0.02 * np.cos(np.pi * z) + 0.01j * np.sin(3 * np.pi * z)
    out = []
    for cl, dim, A0 in ((closure, 2, np.broadcast_to(line, (n, n)).copy()), (closure, 1, line[None, :])):
        c = Coefficients("cubic", dim, row["sigma_c"], row["D"], 30.0, 0.0, EPS, cl)
        s = spectral.IFRK4(A0, 2e-3, c)
        s.advance(20)
        out.append(s.A)
    assert np.max(np.abs(out[0] - out[1])) <= 1e-15 * np.max(np.abs(out[1]))


def test_long_wave_d1_d2_are_the_second_derivatives_of_the_closure(setup):
    """D1 = -(1/2) d^2/dK_xi^2, D2 = -d^2/dK_xi dK_zeta, V = d/dK_xi of the exact xi-rate at K = 0 (finite
    differences of fresh eigenvalues), at times where the swept wavevector has moved by up to 5 K_xi."""
    *_, closure, _ = setup
    d = 2e-3
    for tau in (0.0, 0.01, 0.05):
        def r(kx, kz, tau=tau):
            return float(closure.xi_rate_exact(kx, kz, tau))

        d2x = (r(d, 0.0) - 2 * r(0.0, 0.0) + r(-d, 0.0)) / d**2
        dxz = (r(d, d) - r(d, -d) - r(-d, d) + r(-d, -d)) / (4 * d * d)
        dx = (r(d, 0.0) - r(-d, 0.0)) / (2 * d)
        lw = closure.long_wave(tau)
        D1, D2 = closure(tau)
        assert (D1, D2) == (float(lw["D1"]), float(lw["D2"]))
        scale = 1.0 + (tau / EPS) ** 2
        assert D1 == pytest.approx(-0.5 * d2x, abs=2e-4 * scale)
        assert D2 == pytest.approx(-dxz, abs=2e-4 * scale)
        assert float(lw["V"]) == pytest.approx(dx, abs=2e-4 * scale)


def test_tabulated_rate_is_within_its_stated_interpolation_error(setup):
    *_, closure, _ = setup
    q = np.concatenate([np.linspace(-60.0, 20.0, 401), [-3000.0, -0.3, 1e-3]])
    for kappa in (np.pi, 7 * np.pi):
        tab = closure.table(kappa)(q)
        exact = closure.rate(kappa, q)
        tol = 4 * (1e-6 + 1e-8 * np.abs(exact))  # TABLE_ATOL, TABLE_RTOL: the quarter points' test, anywhere else
        assert np.all(np.abs(tab - exact) <= tol + closure.interpolation_error())
    assert closure.interpolation_error() < 1e-2


def test_spectral_path_integrates_a_single_oblique_mode_exactly(setup):
    _, row, closure, _ = setup
    n, mx, mz, tau = 16, 1, 0, 0.06  # the hydrodynamic mode (pi, pi): transient growth, then decay
    z = -1.0 + 2.0 * np.arange(n) / n
    A0 = 1e-3 * np.exp(1j * np.pi * (mx * z[:, None] + mz * z[None, :]))
    c = Coefficients("cubic", 2, row["sigma_c"], row["D"], 0.0, 0.0, EPS, closure)
    s = spectral.IFRK4(A0, 0.01, c)
    steps = s.advance_graded(tau, 0.01, tau_ramp=0.05, min_ratio=0.05)
    assert steps > 10
    expect = closure_query.ln_ratio(closure, row["sigma_c"], row["D"], np.pi * mx, np.pi * mz, [tau])[0]
    got = np.log(np.abs(s.A) / np.abs(A0))
    assert np.max(np.abs(got - expect)) < 1e-12 * max(1.0, abs(expect))
    assert np.ptp(np.angle(s.A * np.conj(A0))) < 1e-12


def test_spectral_rhs_holds_the_closure_rate(setup):
    _, row, closure, _ = setup
    n, mx, mz = 16, 2, 1
    z = -1.0 + 2.0 * np.arange(n) / n
    A0 = np.exp(1j * np.pi * (mx * z[:, None] + mz * z[None, :]))
    c = Coefficients("cubic", 2, row["sigma_c"], row["D"], 0.0, 0.0, EPS, closure)
    s = spectral.IFRK4(A0, 0.01, c, tau0=0.03)
    rate = generated_closure.layering_rate(row["sigma_c"], row["D"], np.pi * mz) + float(
        closure.xi_rate_exact(np.pi * mx, np.pi * mz, 0.03))
    assert np.allclose(s.rhs(), rate * A0, rtol=1e-6, atol=0)


def test_h1_h3_closure_reproduces_its_generated_closed_form():
    h = HybridClosure.derived(0.20, THETA0, EPS)
    expr = derive_hybrid.log_weight_expr()
    vals = {derive_hybrid.EPS: EPS, derive_hybrid.S0_: h.S0, derive_hybrid.SIGMA_C: h.sigma_c,
            derive_hybrid.D_T_: h.D_T, derive_hybrid.Q_C: h.q_c, derive_hybrid.Q_XI_: h.q_xi}  # fmt: skip
    for tau in (0.0, 0.01, 0.05, 0.2):
        with mpmath.workdps(30):
            exact = mpmath.exp(mpmath.mpf(str(sp.N(expr.subs({**vals, derive_hybrid.TAU: tau}), 30))))
        d1, d2 = h(tau)
        assert d1 == pytest.approx(float(h.D1_0 * exact), rel=1e-12, abs=1e-300)
        assert d2 == 0.0 == h.D2_0
    assert not h.per_mode


def test_derived_formulas_are_the_generated_ones():
    lw = derive_closure.long_wave()
    syms = dict(zip(("tau", "eps", "s_x", "s_z", "s_xx", "s_xz", "s_zz"), (0.07, 0.01, 1.3, -2.1, 0.7, -0.4, -1.9),
                    strict=True))  # fmt: skip
    got = generated_closure.long_wave(**syms)
    subs = {sp.Symbol(k, real=True): v for k, v in syms.items()}
    for key in ("D1", "D2", "V"):
        assert got[key] == pytest.approx(float(lw[key].subs(subs)), rel=1e-14)
    assert derive_closure.drift().subs({derive_closure.TAU: 0}) == derive_closure.Q_C + derive_closure.K_ZETA


def test_paper_scheme_refuses_the_adiabatic_closure_and_a_forced_run_stops_as_blown_up(tmp_path):
    sc = shortened_scene("paper-supercritical", n=32, dtau=1e-4, tau_end=0.01)
    closure = AdiabaticClosure.derived(sc.nu0, sc.theta0, sc.eps)
    with pytest.raises(runner.StabilityError, match=r"indefinite .*time\.method=spectral"):
        runner.run_scene(sc, out=tmp_path / "refused", closure=closure, figures=False)
    assert not (tmp_path / "refused").exists() or not any((tmp_path / "refused").iterdir())
    with pytest.raises(BlowUp):
        runner.run_scene(sc, out=tmp_path / "forced", closure=closure, figures=False, force=True)
    summary = json.loads((tmp_path / "forced" / "summary.json").read_text())
    assert summary["status"] == "blown-up" and summary["blow_up"]["tau"] < 0.01


def test_spectral_run_switches_to_1d_once_the_xi_structure_is_gone_without_changing_it(tmp_path):
    from shearband.solver.scene import InitialSpec

    sc = shortened_scene("paper-supercritical", n=16, dtau=2e-3, tau_end=0.24, method="spectral", zero_tol=0.0,
                         initial=InitialSpec(seed=3, modes=6, max_wavenumber=2, amplitude=0.01))  # fmt: skip
    closure = AdiabaticClosure.derived(sc.nu0, sc.theta0, sc.eps)
    s1 = runner.run_scene(sc, out=tmp_path / "switch", closure=closure, figures=False, switch_tol=1e-6)
    s2 = runner.run_scene(sc, out=tmp_path / "2d", closure=closure, figures=False, switch_tol=None)
    red = s1["model_reduction"]
    assert red["switched"] and 0 < red["tau"] < 0.24 and red["xi_coupling_bound"] <= 1e-6
    from shearband.solver import output

    A1 = output.read_snapshot(tmp_path / "switch", s1["snapshots"][-1])["A"]
    A2 = output.read_snapshot(tmp_path / "2d", s2["snapshots"][-1])["A"]
    assert np.linalg.norm(A1 - A2) <= 1e-6 * np.linalg.norm(A2)


def test_h1_h3_keeps_the_xi_structure_and_the_run_stays_2d(tmp_path):
    from shearband.solver.scene import InitialSpec

    sc = shortened_scene("paper-supercritical", n=16, dtau=2e-3, tau_end=0.12, method="spectral",
                         initial=InitialSpec(seed=3, modes=6, max_wavenumber=2, amplitude=0.01))  # fmt: skip
    s = runner.run_scene(sc, out=tmp_path / "h13", closure=HybridClosure.derived(sc.nu0, sc.theta0, sc.eps),
                         figures=False)  # fmt: skip
    assert s["model_reduction"]["enabled"] and not s["model_reduction"]["switched"]


@pytest.mark.parametrize(
    ("values", "closure", "kind"),
    [({}, None, "adiabatic"), ({"D1": "derived", "D2": "derived"}, None, "adiabatic"), ({"D1": 0.1, "D2": 0.0}, None,
     "constant"), ({}, "hybrid-H1-H3", "hybrid-H1-H3"), ({"D1": 0.2, "D2": 0.1}, "constant", "constant")],
)
def test_scene_key_selects_the_closure(values, closure, kind):
    sc = with_overrides(shortened_scene("paper-supercritical", n=32, tau_end=0.1), coeff_values=values,
                        closure=closure)  # fmt: skip
    got, _ = closure_for_scene(sc)
    assert got.describe()["kind"] == kind


@pytest.mark.parametrize(("values", "closure"), [({"D1": 0.1, "D2": 0.0}, "adiabatic"), ({}, "constant")])
def test_scene_key_refuses_contradictions(values, closure):
    sc = with_overrides(shortened_scene("paper-supercritical", n=32, tau_end=0.1), coeff_values=values,
                        closure=closure)  # fmt: skip
    with pytest.raises(SceneError, match="closure"):
        closure_for_scene(sc)
    with pytest.raises(SceneError, match="coefficients.closure"):
        with_overrides(sc, closure="exact")


def _cli(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    closure_query.add_arguments(p)
    return p.parse_args(argv)


def test_closure_command_prints_the_closure_and_the_hydrodynamics(capsys):
    args = _cli(["--nu0", "0.2", "--theta0", "1", "--q-xi", str(math.pi), "--q-zeta", str(math.pi), "--tau", "0.01",
                 "0.05", "--hydro", "--dps", "30", "--json"])  # fmt: skip
    assert closure_query.main(args) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["K_zeta"] == pytest.approx(0.0) and len(rec["ln_ratio"]) == 2
    ref = reference(0.20, ("pi", "pi"))[0]  # tau = 0.05
    assert rec["ln_ratio_hydro"][1] == pytest.approx(ref, abs=1e-9)
    assert rec["ln_ratio_hydro"][0] == pytest.approx(
        sheared_mode.ln_ratio(sheared_mode.Mode(0.2, THETA0, EPS, math.pi, math.pi), [0.01], dps=30)[0], abs=1e-9)


@pytest.mark.parametrize(
    ("argv", "match"),
    [(["--nu0", "0.9", "--theta0", "1"], "nu0"), (["--nu0", "0.2", "--theta0", "1", "--closure", "constant"],
     "--d1"), (["--nu0", "0.2", "--theta0", "-1"], "theta0"), (["--nu0", "0.2", "--theta0", "1", "--dps", "5"], "dps")],
)
def test_closure_command_bad_input_is_one_line_exit_2(argv, match, capsys):
    args = _cli([*argv, "--q-xi", "3", "--q-zeta", "1", "--tau", "0.1"])
    assert closure_query.main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err


def test_generated_closure_module_is_what_derive_writes():
    from shearband.derive import pipeline

    assert derive_closure.source() == (pipeline.GENERATED / "closure.py").read_text()
