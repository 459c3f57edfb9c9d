"""bench/dns.py: the FFT clock sees every transform of a step, the rows are consistent with their parts, the report
renders.  Tiny grids; no wall-clock asserts."""

from __future__ import annotations

import pytest

from shearband.bench import dns
from shearband.hydro import hydro2d


def test_the_fft_clock_counts_every_transform_and_restores_the_library():
    r = dns.step_cost(16, steps=2, repeats=1)
    # per right-hand side: 12 fields inverse (chunks of 4), 3 inverse, 7 forward (chunks of 4), 3 forward
    assert r["fft_calls_per_step"] == 4 * (3 + 1 + 2 + 1)
    assert 0.0 < r["fft_share"] < 1.0
    c = r["cache"]
    assert c["phases_per_period"] == 50 and c["phases_cached"] == 50 and c["bytes"] == c["bytes_all_phases"]
    assert c["hits"] >= 2
    assert hydro2d.sfft is dns.sfft


def test_a_capped_cache_holds_what_fits_and_the_rest_is_recomputed():
    r = dns.step_cost(16, steps=50, repeats=1, cache_mb=1.0)  # two remap periods of 50 lattice steps
    c = r["cache"]
    assert 0 < c["phases_cached"] < 50 and c["bytes"] <= c["cap_bytes"] < c["bytes"] + c["bytes_per_phase"]
    assert c["misses"] == 50 + (50 - c["phases_cached"]) and c["hits"] == c["phases_cached"]


def test_reference_rows_are_the_ratio_of_their_parts_and_the_report_renders():
    ref = dns.reference_speedup((16,), t_end=40.0, dts=(4.0, 2.0), log=lambda m: None)
    row = ref["rows"][0]
    assert row["rk4_dt"] <= 0.9 * row["rk4_stable_dt"]
    assert row["speedup"] == pytest.approx(row["rk4_s_per_unit_time"] / row["etdrk4_s_per_unit_time"])
    assert row["etdrk4_s_per_unit_time"] == pytest.approx(row["etdrk4_ms_per_step"] / 1e3 / row["etdrk4_dt"])
    steps = dns.step_costs((16,), steps=2, repeats=1, log=lambda m: None)
    res = {"steps": steps, "fft": dns.fft_choice(16, 2, 1, log=lambda m: None), "reference": ref,
           "targets": {"N": 16, "fft_share": steps[0]["fft_share"], "fft_share_met": False, "speedup_vs_rk4": 1.0,
                       "speedup_met": False}}  # fmt: skip
    text = "\n".join(dns.report_lines(res))
    assert "| 16^2 |" in text and "missed" in text and "numpy-1" in text
