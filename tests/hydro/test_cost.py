"""The cost survey of hydro/cost.py on tiny settings: it runs and reports consistent numbers (no timing asserted)."""

from __future__ import annotations

import math

from shearband.hydro.cost import cost_survey


def test_cost_survey_reports_every_size_with_consistent_steps():
    r = cost_survey(sizes=(12, 16), steps=1, accuracy_grid=12, accuracy_time=40.0, accuracy_dts=(4.0, 2.0))
    etd = r["accuracy"]["etdrk4"]
    assert 10 < etd[4.0] / etd[2.0] < 24  # fourth order
    assert [row["N"] for row in r["sizes"]] == [12, 16]
    for row in r["sizes"]:
        assert row["rk4_dt"] <= 0.9 * row["rk4_stable_dt"]
        assert row["etdrk4_steps_per_unit_time"] == 1.0 / row["etdrk4_dt"]
        for key in ("etdrk4_seconds_per_step", "rk4_seconds_per_step", "speedup_at_equal_accuracy"):
            assert math.isfinite(row[key]) and row[key] > 0
        assert 0 < row["etdrk4_fft_share"] < 1 and 0 < row["rk4_fft_share"] < 1
