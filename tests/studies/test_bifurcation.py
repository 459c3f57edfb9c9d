"""The TDGL's saturated bands against the exact steady states of the full 1D hydrodynamics, shortened."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from shearband.studies import bifurcation as bf
from shearband.studies import sweep


def test_uniform_states_are_the_roots_of_the_amplitude_equation_with_their_stability():
    # supercritical cubic: one stable state
    assert bf.uniform_states(2e-4, -0.05) == [(pytest.approx(4e-3), True)]
    assert math.isnan(bf.saturated(2e-4, 0.05))  # subcritical cubic: unbounded growth
    # subcritical quintic below onset: threshold (unstable) below the band (stable), both roots of the quadratic
    (r1, s1), (r2, s2) = bf.uniform_states(-1e-5, 0.02, -3.0)
    assert not s1 and s2 and r1 < r2
    for R in (r1, r2):
        assert -1e-5 + 0.02 * R - 3.0 * R * R == pytest.approx(0.0, abs=1e-15)
    assert bf.threshold(-1e-5, 0.02, -3.0) == pytest.approx(math.sqrt(r1))
    assert bf.uniform_states(-1e-3, 0.02, -3.0) == []  # below the fold sigma = -c3^2 / (4 |c5|)


def test_the_exact_critical_box_at_finite_eps_is_slightly_shorter_than_the_limit_one():
    crit = bf.critical(0.5)
    assert 0.999 < crit["L_c_exact_over_L_c"] < 1.0
    assert bf.exact_mode(0.5, crit["L_c_exact"])[0] == pytest.approx(0.0, abs=1e-12)
    assert bf.exact_mode(0.5, crit["L_c"])[0] > 0


def test_c3_from_exact_steady_states_near_onset_matches_the_expansion_at_the_critical_box():
    """No expansion in the fit: Newton states of the discrete equations and the exact linear growth rate."""
    out = bf.c3_check(nu0=0.5, N=16)
    assert abs(out["rel_error_finite_eps"]) < 1e-4
    # the eps -> 0 limit differs at O(eps^2): far more than the check's error, far less than c3
    assert abs(out["rel_error_finite_eps"]) < abs(out["rel_error_limit_exact_box"]) < 1e-2


def test_a_tiny_bifurcation_sweep_measures_first_and_second_order_errors(tmp_path):
    doc = {
        "sweep": {"name": "tiny-bifurcation", "command": "steady"},
        "fixed": {"nu0": 0.45, "N": 16},
        "axes": {"L_over_Lc": [1.01, 1.03]},
    }
    rep = sweep.run_sweep(sweep.from_dict(doc), out=tmp_path, workers=0, stream=io.StringIO())
    t = rep.table.sort_values("L_over_Lc")
    assert list(t["status"]) == ["ok", "ok"] and t["valid"].all() and t["stable"].all()
    x = t["eps_L"].to_numpy()

    def exponent(col: str) -> float:
        y = np.abs(t[col].to_numpy())
        return math.log(y[1] / y[0]) / math.log(x[1] / x[0])

    assert 0.7 < exponent("err_cubic_fe_projected") < 1.3  # the cubic misses the O(|A|^4) term
    assert 1.5 < exponent("err_quintic_fe_projected") < 2.5  # the quintic misses O(|A|^6)
    assert np.all(np.abs(t["err_quintic_fe_projected"]) < np.abs(t["err_cubic_fe_projected"]))


def test_a_box_whose_band_would_leave_the_validity_of_g_is_recorded_as_not_valid():
    out = bf.steady_point({"nu0": 0.5, "L_over_Lc": 1.25, "N": 16, "step": 0.02})
    assert out["valid"] is False and "nu" in out["note"]
    assert out["A_quintic_L"] > 0  # the TDGL still predicts a band there
