"""Run-time coefficient queries (no SymPy) against the derivation that wrote generated/."""

import json

import pytest

from shearband.solver import linear_theory, tables


def test_linear_rows_at_run_time_equal_the_tabulated_derivation():
    table = json.loads(tables.COEFFICIENTS_JSON.read_text())["table"]
    for row in table[::20]:
        live = linear_theory.coefficient_row(row["nu0"])
        for key in ("q_c", "sigma_c", "D", "dsigma_dq"):
            assert live[key] == pytest.approx(row[key], rel=1e-11)
