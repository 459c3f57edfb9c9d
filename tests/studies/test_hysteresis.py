"""Subcritical hysteresis at nu0 = 0.37: the exact branch of the full 1D hydrodynamics and the TDGL's, shortened."""

from __future__ import annotations

import pytest

from shearband.hydro import steady
from shearband.studies import bifurcation as bf
from shearband.studies import hysteresis as hy

AMPLITUDES = (0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08)


@pytest.fixture(scope="module")
def states() -> list[steady.Steady]:
    return hy.branch(hy.NU0, N=24, amplitudes=AMPLITUDES)


def test_the_exact_branch_bends_back_below_the_critical_box(states):
    L_c = bf.critical(hy.NU0)["L_c"]
    i = hy.fold_index(states)
    assert 0 < i < len(states) - 1
    assert states[i].L < 0.97 * L_c < states[0].L < L_c  # subcritical: bands exist in boxes below L_c


def test_below_L_c_the_lower_band_is_unstable_the_upper_stable_and_the_quintic_tdgl_brackets_them(states):
    L = 0.97 * bf.critical(hy.NU0)["L_c"]
    lower, upper = hy.state_at(states, L, "lower"), hy.state_at(states, L, "upper")
    assert not steady.stability(lower)["stable"] and steady.stability(upper)["stable"]
    a_lo, a_up = abs(lower.coeffs[0, 1]), abs(upper.coeffs[0, 1])
    pred = hy.tdgl(hy.NU0, L)
    assert pred["sigma_c"] < 0 < pred["c3_L"] and pred["c5_L"] < 0
    assert pred["quintic_threshold"] == pytest.approx(a_lo, rel=0.05)  # the threshold is the quintic's lower root
    assert pred["quintic_band"] == pytest.approx(a_up, rel=0.05)
    assert pred["cubic_threshold"] < pred["quintic_threshold"]  # c5 < 0 raises the threshold above the cubic's


def test_a_trial_well_below_the_threshold_decays_once_the_fast_transients_are_gone():
    L = 0.97 * bf.critical(hy.NU0)["L_c"]
    out = hy.trial(hy.NU0, L, N=24, a0=0.01, low=0.001, high=0.05, t_decide=2e7, t_max=4e7, tol=1e-5)
    assert out["grows"] is False and out["how"] == "slope"
