"""studies/regimes.py: the regime map's crossings and regimes agree with the 30-digit derivation."""

import json
import math

import numpy as np
import pytest
import sympy as sp

from shearband.rundir.errors import ParameterError
from shearband.solver import landau
from shearband.studies import regimes
from tests.solver.test_landau import derive_limits

GENERATED = regimes.GENERATED


@pytest.fixture(scope="module")
def tiny() -> dict:
    return regimes.regime_map(nus=[0.2, 0.5], thetas=[0.1, 1.0])


def test_long_wave_onset_equals_the_30_digit_bisection():
    ref = json.loads((GENERATED / "coefficients.json").read_text())["crossings"]["long_wave_sigma2"]
    assert regimes.long_wave_onset(1.0) == pytest.approx(ref[0], rel=1e-11)
    assert regimes.long_wave_onset(0.1) == pytest.approx(ref[0], rel=1e-11)  # theta0-independent (scaling)


def test_critical_box_c3_sign_change_is_bracketed_by_the_30_digit_expansion(tiny):
    nu_c = tiny["crossings"]["c3_sign_change_nu0"]
    assert isinstance(nu_c, float) and regimes.long_wave_onset() < nu_c < 0.6
    delta = 2e-5
    values = []
    for nu in (nu_c - delta, nu_c + delta):
        q = landau.q_max(nu, 1.0)  # checked against the 30-digit linear survey in tests/solver/test_landau.py
        values.append(derive_limits(sp.nsimplify(nu), sp.Integer(1), q)["c3"])
    assert values[0] > 0 > values[1]  # subcritical below, supercritical above
    interpolated = nu_c - delta + 2 * delta * values[0] / (values[0] - values[1])
    assert interpolated == pytest.approx(nu_c, abs=1e-8)  # linear interpolation: exact to O(delta^2) ~ 1e-9


def test_tiny_map_regimes_agree_with_the_30_digit_linear_survey(tiny):
    """generated/linear_survey.json: signs of c3, c5 and gap_ok in the paper's box at theta0 = 0.1 and 1."""
    survey = {s["theta0"]: s["nonlinear_signs"] for s in json.loads((GENERATED / "linear_survey.json").read_text())
              ["survey"]}
    paper = tiny["paper_box_map"]
    for i, th in enumerate(tiny["grid"]["theta0"]):
        for j, nu in enumerate(tiny["grid"]["nu0"]):
            ref = survey[th][str(nu)]
            expected = "supercritical" if ref["c3"] < 0 else ("quintic" if ref["c5"] < 0 else "neither")
            assert regimes.REGIMES[paper["regime"][i][j]] == expected
            assert paper["gap_ok"][i][j] == ref["gap_ok"]
            assert paper["unstable"][i][j] is False
    crit = tiny["critical_box_map"]
    assert [regimes.REGIMES[k] for k in crit["regime"][1]] == ["no L_c", "supercritical"]


def test_paper_box_c3_changes_sign_through_the_mean_temperature_resonance(tiny):
    """Between theta0 = 0.1 and 1 c3 flips through a pole where 2 sigma_c meets the mean-mode rate (h = 0).

    The extrapolation in eps^2 converges slowly next to a pole, so its location is checked to 1e-4.
    """
    (pole,) = [b for b in tiny["paper_box_map"]["boundaries"]["c3"] if b["nu0"] == 0.2]
    assert pole["kind"] == "pole" and 0.1 < pole["theta0"] < 1.0
    (lim,) = landau.landau_limits([0.2], [pole["theta0"]], [math.pi])
    sigma_c = landau.sigma(0.2, pole["theta0"], math.pi)
    assert 2 * sigma_c == pytest.approx(lim["slaved_slow_rates"]["h=0"], rel=1e-4)


def test_critical_box_rows_run_from_the_onset_and_carry_the_contract_keys(tiny):
    rows = [r for r in tiny["critical_box"] if "refused" not in r]
    assert rows and all(regimes.long_wave_onset() < r["nu0"] <= 0.6 for r in tiny["critical_box"])
    for r in rows:
        assert {"nu0", "theta0", "L_c", "q_c", "c3", "c5", "gap_ok"} <= set(r)
        assert r["L_c"] == pytest.approx(2 * math.pi / (regimes.EPS * r["q_c"]), rel=1e-11)


def test_roots_are_told_zero_from_pole():
    xs = np.linspace(0.1, 1.0, 10).tolist()
    for f, kind, at in [(lambda x: x - 0.33, "zero", 0.33), (lambda x: math.tan(math.pi * (x - 0.07)), "pole", 0.57)]:
        (root,) = regimes.roots_on_line(f, xs, [f(x) for x in xs], 1e-12)
        assert root["kind"] == kind and root["at"] == pytest.approx(at, abs=1e-10)


def test_steady_state_limit_is_where_the_energy_balance_loses_its_root():
    th = regimes.steady_state_limit(0.1)
    landau.resolve(0.1, th * (1 + 1e-6), None, regimes.EPS)
    with pytest.raises(ParameterError, match="too small"):
        landau.resolve(0.1, th * (1 - 1e-6), None, regimes.EPS)


def test_figure_is_byte_for_byte_reproducible(tiny, tmp_path):
    a, b = tmp_path / "a.svg", tmp_path / "b.svg"
    regimes.figure(tiny, a)
    regimes.figure(tiny, b)
    text = a.read_text()
    assert text == b.read_text() and "<dc:date>" not in text
    assert regimes.provenance()["inputs_sha256"] in text


def test_committed_regime_map_is_current():
    doc = json.loads((GENERATED / "regimes.json").read_text())
    assert doc["provenance"] == regimes.provenance(), "regimes.json is stale: run `python -m shearband.studies.regimes`"
    assert regimes.provenance()["inputs_sha256"] in (GENERATED / "regimes.svg").read_text()
    assert doc["crossings"]["long_wave_onset_nu0"] == pytest.approx(regimes.long_wave_onset(), rel=1e-11)
