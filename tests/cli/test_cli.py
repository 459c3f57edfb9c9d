"""The theorist's command line: keys, units and one-line refusals of bad input."""

import json
import math
import subprocess
import sys

import pytest

from shearband.solver import linear_theory, state


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shearband.cli.main", *args], capture_output=True, text=True)


def test_transport_prints_the_six_table1_keys_as_json():
    out = run("transport", "--nu0", "0.26", "--e", "0.9", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert list(data) == ["g", "p", "xi", "eta", "kappa", "lambda"]
    assert data["g"] == pytest.approx((1 - 7 * 0.26 / 16) / (1 - 0.26) ** 2, rel=1e-14)
    assert data["lambda"] < 0


def test_linear_reports_resolved_state_sorted_eigenvalues_and_asymptotic_rate():
    out = run("linear", "--nu0", "0.2", "--eps", "0.001", "--theta0", "1", "--q-zeta", str(math.pi), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["theta0"] == 1.0
    assert data["e"] == pytest.approx(state.e_of_theta0(0.2, 1.0, 0.001), rel=1e-15)
    re = [z[0] for z in data["eigenvalues"]]
    assert len(re) == 4 and re == sorted(re, reverse=True)
    assert data["sigma_asymptotic"] == pytest.approx(linear_theory.sigma_asymptotic(0.2, 1.0, 0.0, math.pi))
    assert data["sigma_asymptotic"] == pytest.approx(re[0] / 0.001**2, rel=1e-3)


def test_linear_with_e_resolves_theta0_from_the_energy_balance():
    data = json.loads(run("linear", "--nu0", "0.3", "--eps", "0.01", "--e", "0.9999", "--q-zeta", "3", "--json").stdout)
    assert data["theta0"] == pytest.approx(state.theta0_of_e(0.3, 0.9999, 0.01), rel=1e-14)


@pytest.mark.parametrize(
    "args, word",
    [
        (["linear", "--nu0", "0.7", "--eps", "0.01", "--theta0", "1", "--q-zeta", "1"], "nu0"),
        (["linear", "--nu0", "0", "--eps", "0.01", "--theta0", "1", "--q-zeta", "1"], "nu0"),
        (["linear", "--nu0", "0.2", "--eps", "0", "--theta0", "1", "--q-zeta", "1"], "eps"),
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--e", "1.2", "--q-zeta", "1"], "e"),
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--e", "0", "--q-zeta", "1"], "e"),
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--q-zeta", "1"], "theta0"),
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--e", "0.9", "--theta0", "1", "--q-zeta", "1"], "theta0"),
        (["transport", "--nu0", "0.75", "--e", "0.9"], "nu0"),
        (["transport", "--nu0", "abc", "--e", "0.9"], "nu0"),
    ],
)
def test_bad_input_gets_a_one_line_error_and_exit_status_2(args, word):
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert "Traceback" not in out.stderr
    assert len(lines) == 1 and word in lines[0] and "error" in lines[0]
    assert out.stdout == ""


def test_coefficients_row_has_the_table_keys():
    data = json.loads(run("coefficients", "--nu0", "0.26", "--json").stdout)
    assert {"nu0", "theta0", "q_c", "sigma_c", "D", "beta_bar", "gamma_bar"} <= set(data)
