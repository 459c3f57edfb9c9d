"""The amplitude expansion against the independent direct simulation (hydro/hydro1d.py), shortened."""

import dataclasses

import pytest
import sympy as sp

from shearband.studies import direct_check


def case(name: str, **kw) -> direct_check.Case:
    base = next(c for c in direct_check.CASES if c.name == name)
    return dataclasses.replace(base, **kw)


def test_decay_on_the_slow_manifold_measures_the_predicted_cubic_coefficient():
    out = direct_check.run(case("decay", A0=0.003, seed="manifold"))
    assert out["c3_rel_error"] < 2e-3
    assert out["c5_rel_error"] < 0.1


def test_error_of_the_measured_cubic_coefficient_shrinks_with_the_amplitude():
    small = direct_check.run(case("decay", A0=0.003, seed="manifold"))["c3_rel_error"]
    large = direct_check.run(case("decay", A0=0.012, seed="manifold"))["c3_rel_error"]
    assert small < large / 10


def test_growth_in_a_tall_box_measures_the_predicted_negative_cubic_coefficient():
    out = direct_check.run(case("growth", A0=0.005, growth_factor=1.5))
    assert out["c3_predicted"] < 0 and out["lambda"] > 0
    assert out["c3_measured"] == pytest.approx(out["c3_predicted"], rel=1e-3)


def test_from_the_bare_eigenmode_the_slow_mean_mode_spoils_the_single_amplitude_equation():
    """gap_ok = false in the paper's box: the fit from an eigenmode seed is off by more than 100 %."""
    out = direct_check.run(case("decay", A0=0.003, seed="eigen"))
    assert out["c3_rel_error"] > 1.0


def test_cases_cover_a_decaying_and_a_growing_regime():
    names = {(c.name, c.nu0, c.theta0) for c in direct_check.CASES}
    assert ("decay", sp.Rational(1, 5), 1) in names and ("growth", sp.Rational(1, 2), sp.Rational(1, 10)) in names
