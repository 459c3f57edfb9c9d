"""The theorist's command line: keys, units and one-line refusals of bad input."""

import json
import math
import subprocess
import sys

import pytest

from shearband.solver import homogeneous, linear_theory
from tests.conftest import SCENES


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
    assert data["e"] == pytest.approx(homogeneous.e_of_theta0(0.2, 1.0, 0.001), rel=1e-15)
    re = [z[0] for z in data["eigenvalues"]]
    assert len(re) == 4 and re == sorted(re, reverse=True)
    assert data["sigma_asymptotic"] == pytest.approx(linear_theory.sigma_asymptotic(0.2, 1.0, 0.0, math.pi))
    assert data["sigma_asymptotic"] == pytest.approx(re[0] / 0.001**2, rel=1e-3)


def test_linear_with_e_resolves_theta0_from_the_energy_balance():
    data = json.loads(run("linear", "--nu0", "0.3", "--eps", "0.01", "--e", "0.9999", "--q-zeta", "3", "--json").stdout)
    assert data["theta0"] == pytest.approx(homogeneous.theta0_of_e(0.3, 0.9999, 0.01), rel=1e-14)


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
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--theta0", "1", "--q-zeta", "nan"], "q-zeta"),
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--theta0", "1", "--q-zeta", "inf"], "q-zeta"),
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--theta0", "1", "--q-zeta", "1e300"], "q-zeta"),
        (["linear", "--nu0", "0.2", "--eps", "0.01", "--theta0", "1", "--q-zeta", "1", "--q-xi", "-inf"], "q-xi"),
        (["coefficients", "--nu0", "0.2", "--eps", "-1"], "eps"),
        (["coefficients", "--nu0", "0.2", "--eps", "nan"], "eps"),
        (["hydro1d", "--nu0", "0.8"], "nu0"),
    ],
)
def test_bad_input_gets_a_one_line_error_and_exit_status_2(args, word):
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert "Traceback" not in out.stderr
    assert len(lines) == 1 and word in lines[0] and "error" in lines[0]
    assert out.stdout == ""


def test_coefficients_give_both_conventions_and_use_eps():
    data = json.loads(run("coefficients", "--nu0", "0.26", "--json").stdout)
    assert {"nu0", "theta0", "q_c", "sigma_c", "D", "c3", "c5", "beta_bar", "gamma_bar"} <= set(data)
    assert data["beta_bar"] == pytest.approx(0.01 * data["c3"])
    assert data["gamma_bar"] == pytest.approx(0.01 * data["c5"])
    other = json.loads(run("coefficients", "--nu0", "0.26", "--eps", "0.02", "--json").stdout)
    assert other["c3"] == data["c3"] and other["beta_bar"] == pytest.approx(0.02 * data["c3"])


@pytest.mark.parametrize("convention", ["paper", "density"])
def test_values_from_coefficients_json_passed_to_set_are_the_ones_the_run_uses(tmp_path, convention):
    data = json.loads(run("coefficients", "--nu0", "0.2", "--json").stdout)
    names = ("beta_bar", "gamma_bar") if convention == "paper" else ("c3", "c5")
    sets = [f"coefficients.sigma_c={data['sigma_c']!r}", f"coefficients.D={data['D']!r}",
            *(f"coefficients.{k}={data[k]!r}" for k in names), "grid.n=16", "time.tau_end=0.01",
            "time.snapshots="]  # fmt: skip
    out = tmp_path / "r"
    argv = ["run", str(SCENES / "band-demo.toml"), "--out", str(out), "--force"]
    argv += [a for kv in sets for a in ("--set", kv)]
    res = run(*argv)
    assert res.returncode == 0, res.stderr
    used = json.loads((out / "summary.json").read_text())["coefficients"]
    assert used["beta_bar"] == pytest.approx(data["beta_bar"], rel=1e-15)
    assert used["c3"] == pytest.approx(data["c3"], rel=1e-15)
    assert used["sigma_c"] == data["sigma_c"] and used["D"] == data["D"]
