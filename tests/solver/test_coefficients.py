"""The coefficient object and where a scene's coefficients come from: the derived table, overrides, both
conventions of the nonlinear coefficients, closures, and the convergence decisions."""

import json
import math

import numpy as np
import pytest

from shearband.solver import closure, tables
from shearband.solver.closure import CallableClosure, HybridClosure
from shearband.solver.coefficients import Coefficients, ConvergenceError, resolve
from shearband.solver.scene import SceneError, from_dict
from tests.solver.test_scene import EXPLICIT, doc


def test_derived_coefficients_come_from_the_table_row():
    d = doc()
    d["coefficients"] = {"source": "derived", "beta_bar": -1.0, "D1": 0.0, "D2": 0.0}
    c = resolve(from_dict(d)).coefficients
    row = tables.coefficient_row(0.2)
    assert c.sigma_c == row["sigma_c"] and c.D == row["D"]
    assert c.sources["sigma_c"].startswith("generated/coefficients.json")


def test_derived_c3_c5_enter_as_the_papers_rescaled_beta_bar_gamma_bar():
    """The table holds c3, c5 of the density amplitude; the run integrates beta_bar = eps c3, gamma_bar = eps c5."""
    s = from_dict(doc(coefficients__source="derived", scene__model="quintic",
                      **{f"coefficients__{k}": None for k in EXPLICIT}))  # fmt: skip
    row = tables.coefficient_row(s.nu0, s.theta0)
    res = resolve(s, force=True)
    c = res.coefficients
    assert c.beta_bar == s.eps * row["c3"] and c.gamma_bar == s.eps * row["c5"]
    assert c.c3 == pytest.approx(row["c3"], rel=1e-15) and c.c5 == pytest.approx(row["c5"], rel=1e-15)
    assert "c3 times eps" in c.sources["beta_bar"]
    d = c.as_dict()
    assert d["beta_bar"] == c.beta_bar and d["c3"] == pytest.approx(row["c3"]) and "eps c3" in d["convention"]


def test_explicit_c3_is_converted_with_the_scenes_eps():
    s = from_dict(doc(coefficients__beta_bar=None, coefficients__c3=-250.0, physics__eps=0.02))
    c = resolve(s).coefficients
    assert c.beta_bar == pytest.approx(-5.0) and c.c3 == pytest.approx(-250.0)


def test_cubic_equation_refused_where_beta_is_positive():
    with pytest.raises(SceneError, match=r"cubic equation \(16\) does not converge.*quintic"):
        resolve(from_dict(doc(coefficients__beta_bar=0.5)))


def test_neither_equation_converges_for_positive_beta_and_gamma():
    s = from_dict(doc(scene__model="quintic", coefficients__beta_bar=0.5, coefficients__gamma_bar=2.0))
    with pytest.raises(SceneError, match="neither equation converges"):
        resolve(s)


def test_quintic_accepted_for_positive_beta_and_negative_gamma():
    s = from_dict(doc(scene__model="quintic", coefficients__beta_bar=0.5, coefficients__gamma_bar=-2.0))
    assert resolve(s).coefficients.beta_bar == 0.5


def test_override_of_a_derived_coefficient_is_recorded():
    s = from_dict(doc(coefficients__source="derived", physics__nu0=0.26), {"coefficients.beta_bar": -2.0})
    c = resolve(s).coefficients
    assert c.beta_bar == -2.0 and c.sources["beta_bar"] == "override"


def test_off_the_table_and_off_the_papers_box_the_coefficients_come_from_the_runtime_expansion():
    from shearband.solver import landau

    for changes in ({"physics__nu0": 0.2013}, {"physics__nu0": 0.45, "physics__L": 4000.0}):
        s = from_dict(doc(coefficients__source="derived", scene__model="quintic", coefficients__sigma_c=None,
                          coefficients__D=None, coefficients__beta_bar=None, coefficients__gamma_bar=None,
                          **changes))  # fmt: skip
        c = resolve(s, force=True).coefficients
        ref = landau.coefficients(s.nu0, theta0=s.theta0, eps=s.eps, L=s.box_height)
        assert (c.sigma_c, c.D, c.beta_bar, c.gamma_bar) == (ref["sigma_c"], ref["D"], s.eps * ref["c3"],
                                                             s.eps * ref["c5"])  # fmt: skip
        assert c.sources["sigma_c"].startswith("solver/landau.py")


def test_a_box_the_theory_cannot_resolve_is_refused_clearly():
    with pytest.raises(SceneError, match="derived coefficients"):
        resolve(from_dict(doc(coefficients__source="derived", physics__L=1.0)))


def test_l_over_lc_sets_the_box_from_the_critical_height():
    from shearband.solver import landau

    s = from_dict(doc(physics__nu0=0.45, physics__L_over_Lc=1.05))
    assert s.L == pytest.approx(1.05 * landau.critical_box(0.45, theta0=1.0, eps=0.01)["L_c"], rel=1e-14)
    with pytest.raises(SceneError, match="long-wave onset"):
        from_dict(doc(physics__nu0=0.2, physics__L_over_Lc=1.05))
    with pytest.raises(SceneError, match="give one of them"):
        from_dict(doc(physics__L=300.0, physics__L_over_Lc=1.05))


def test_derived_closure_without_the_hybrid_table_is_refused_clearly(tmp_path, monkeypatch):
    monkeypatch.setattr(closure, "HYBRID_JSON", tmp_path / "hybrid.json")
    with pytest.raises(SceneError, match="hybrid.json not found"):
        resolve(from_dict(doc(coefficients__D1="derived", coefficients__D2="derived",
                              coefficients__closure="hybrid-H1-H3")))  # fmt: skip


def test_derived_closure_from_a_hybrid_table(tmp_path, monkeypatch):
    row = {"nu0": 0.2, "theta0": 1.0, "q_c": 3.14159265358979, "S0": 0.3, "D_T": 2.3, "D1_0": 0.1, "D2_0": 0.0,
           "sigma_c": -9.4}  # fmt: skip
    path = tmp_path / "hybrid.json"
    path.write_text(json.dumps({"q_xi": 3.141592653589793, "table": [row]}))
    monkeypatch.setattr(closure, "HYBRID_JSON", path)
    c = resolve(from_dict(doc(coefficients__D1="derived", coefficients__D2="derived",
                              coefficients__closure="hybrid-H1-H3"))).coefficients  # fmt: skip
    assert c.closure(0.0) == (0.1, 0.0) and c.closure(1.35)[0] < 1e-30
    assert c.as_dict()["D1_D2"]["kind"] == "hybrid-H1-H3"


def test_hybrid_closure_is_the_generated_closed_form_of_assumption_h2():
    """ln a(tau) = (S0 - sigma_c - D_T (q_xi^2 + q_c^2)) tau + D_T q_c q_xi tau^2 / eps - D_T q_xi^2 tau^3 / (3 eps^2),
    the integral of sigma_NL(q(s)) - sigma_c along the sheared wavevector (derive/hybrid.py)."""
    h = HybridClosure(nu0=0.2, theta0=1.0, eps=0.01, S0=-1.0, sigma_c=-9.0, D_T=1.2, q_c=np.pi, q_xi=np.pi,
                      D1_0=0.4, D2_0=0.0)  # fmt: skip
    assert h(0.0) == (0.4, 0.0)
    for tau in (0.003, 0.02):
        rate = lambda s: -1.0 - 1.2 * (np.pi**2 + (np.pi - s * np.pi / 0.01) ** 2) + 9.0  # noqa: E731
        nodes, weights = np.polynomial.legendre.leggauss(12)
        quad = 0.5 * tau * sum(w * rate(0.5 * tau * (x + 1)) for x, w in zip(nodes, weights, strict=True))
        assert float(h.log_weight(tau)) == pytest.approx(quad, rel=1e-12)
    d1, d2 = h.values(np.array([[0.0, 0.7, 1.35]]))
    assert d1.shape == (1, 3) and d1[0, 2] < 1e-12 and np.all(d2 == 0)


def test_derived_d1_d2_in_2d_mean_the_adiabatic_closure_by_default():
    c = resolve(from_dict(doc(coefficients__D1="derived", coefficients__D2="derived"))).coefficients
    assert c.as_dict()["D1_D2"]["kind"] == "adiabatic" and c.sources["D1_D2"] == "derived (adiabatic)"


def test_a_closure_handed_in_replaces_the_scenes():
    c = resolve(from_dict(doc()), closure=CallableClosure(lambda t: (0.1 * t, 0.0), "ramp")).coefficients
    assert c.closure(2.0) == (0.2, 0.0) and c.sources["D1_D2"] == "hook"


def test_force_turns_the_convergence_refusal_into_a_record():
    s = from_dict(doc(coefficients__beta_bar=0.5, coefficients__sigma_c=-1.0, initial__amplitude=1.0))
    with pytest.raises(SceneError, match="--force runs it anyway"):
        resolve(s)
    res = resolve(s, force=True)
    assert res.forced and "does not converge" in res.forced[0]


def test_cubic_with_positive_beta_converges_from_data_below_half_the_threshold():
    s = from_dict(doc(coefficients__beta_bar=0.5, coefficients__sigma_c=-1.0, initial__kind="uniform",
                      initial__amplitude=0.5))  # fmt: skip
    res = resolve(s)
    assert not res.forced and "unstable uniform branch |A| = 1.41421" in res.convergence
    with pytest.raises(SceneError, match="does not converge"):
        resolve(from_dict(doc(coefficients__beta_bar=0.5, coefficients__sigma_c=-1.0, initial__amplitude=0.8)))


@pytest.mark.parametrize(
    "model,sigma,beta,gamma",
    [("cubic", 2.0, -1.5, 0.0), ("quintic", 1.0, 1.0, -50.0), ("quintic", -0.1, 1.0, -50.0), ("quintic", 0.5, -1, -30)],
)
def test_uniform_states_are_the_roots_of_the_uniform_rate_with_their_stability(model, sigma, beta, gamma):
    c = Coefficients(model, 2, sigma, 0.1, beta, gamma, 0.01)
    for R, stable in c.uniform_states():
        assert c.uniform_rate(R) == pytest.approx(0.0, abs=1e-12)
        dR = 1e-6 * R  # stability from the sign of d(rate)/dR, by finite differences
        assert stable == (c.uniform_rate(R + dR) < c.uniform_rate(R - dR))
    assert c.quintic == (0.01 * gamma if model == "quintic" else 0.0)


def test_convergence_note_refuses_what_diverges_from_the_given_data():
    c = Coefficients("quintic", 2, -1.0, 0.1, 1.0, 50.0, 0.01)  # beta_bar > 0, gamma_bar > 0
    with pytest.raises(ConvergenceError, match="neither"):
        c.convergence_note(10.0)
    assert "converges to A = 0" in c.convergence_note(0.1 * c.threshold_amplitude())
    assert Coefficients("cubic", 2, 1.0, 0.1, -1.0, 0.0, 0.01).convergence_note(1.0) == ""
    assert math.isclose(Coefficients("cubic", 2, 1.0, 0.1, -1.0, 0.0, 0.01).saturated_amplitude(), 1.0)
