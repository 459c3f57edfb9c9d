"""Run-time coefficient queries (no SymPy) against the derivation that wrote generated/."""

import json
import subprocess
import sys

import pytest
import sympy as sp

from shearband.derive import coefficients
from shearband.solver import linear_theory, tables


def test_linear_rows_at_run_time_equal_the_tabulated_derivation():
    table = json.loads(tables.COEFFICIENTS_JSON.read_text())["table"]
    for row in table[::20]:
        live = linear_theory.coefficient_row(row["nu0"])
        for key in ("q_c", "sigma_c", "D", "dsigma_dq"):
            assert live[key] == pytest.approx(row[key], rel=1e-11)


def test_interpolated_c3_and_c5_between_rows_match_a_fresh_expansion_within_the_stated_error():
    live = linear_theory.nonlinear_coefficients(0.2025, eps=0.02)
    fresh = coefficients.nonlinear(sp.Rational(81, 400), sp.Integer(1))
    for key in ("c3", "c5"):
        assert abs(live[key] - fresh[key]) <= 3 * live[f"{key}_interpolation_error"] + 1e-9 * abs(fresh[key])
    assert live["beta_bar"] == 0.02 * live["c3"] and live["gamma_bar"] == 0.02 * live["c5"]


def test_nonlinear_coefficients_outside_the_table_are_null_with_a_reason():
    out = linear_theory.nonlinear_coefficients(0.6)
    assert out["c3"] is None and "tabulated" in out["note"]
    assert linear_theory.nonlinear_coefficients(0.2, theta0=2.0)["c3"] is None


def test_hydro1d_command_refuses_bad_density_with_one_line():
    out = subprocess.run([sys.executable, "-m", "shearband.cli.main", "hydro1d", "--nu0", "0.8"],
                         capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1 and "nu0" in out.stderr
