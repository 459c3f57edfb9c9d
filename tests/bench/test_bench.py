"""`shearband bench`: counts from the generated code, the stability bound against bisection, every
implementation of the paper's scheme against the kernel, the spectral method's order, the CLI.

No test asserts a wall-clock time."""

import json
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from shearband.bench import speed as bench
from shearband.bench import suite
from shearband.derive import codegen
from shearband.solver import spectral
from shearband.solver.closure import ConstantClosure
from shearband.solver.initial import initial_field

VARIANTS = ("cubic2d", "quintic2d", "cubic1d", "quintic1d")


def test_counts_from_the_generated_code():
    c = bench.step_counts("quintic2d")
    st = c["stages"]
    # compulsory traffic of the four-array RK4: first reads U, writes N and C; mid reads U, A, C, writes N, C;
    # last reads U, C and writes A
    assert (st["first"]["bytes"], st["mid"]["bytes"], st["last"]["bytes"]) == (48, 80, 48)
    assert c["bytes_per_point_step"] == 48 + 2 * 80 + 48
    # the 9-point stencil is loaded in full (18 doubles) and F costs the same in every stage kind
    assert st["mid"]["element_loads"] == 18 + 4
    assert 30 < st["first"]["flops"] < 80
    # F is the same in every stage; first and mid store two updates (4 flops each), last one (2 flops each)
    assert st["mid"]["flops"] == st["first"]["flops"] == st["last"]["flops"] + 4
    cubic = bench.step_counts("cubic2d")
    assert cubic["flops_per_point_step"] < c["flops_per_point_step"]
    one = bench.step_counts("quintic1d")
    assert one["stages"]["mid"]["element_loads"] == 6 + 4


def test_the_benchmark_reads_the_counts_the_generator_printed():
    for variant in VARIANTS:
        assert bench.step_counts(variant)["stages"] == {k: codegen.stage_counts(variant, k) for k in ("first", "mid",
                                                                                                      "last")}


def test_stepper_zeroes_gamma_for_cubic_scenes():
    st = bench.make_stepper(bench.scene_case("paper-supercritical")[1], np.zeros((4, 4), complex), 1e-4)
    assert st.variant == "cubic2d" and st._args()[1] == 0.0


@pytest.mark.parametrize("n", [8, 12, 16])
def test_predicted_bound_within_5_percent_of_bisection(n):
    """Paper nu0 = 0.20 coefficients with D1 frozen at D1_0, and a mixed term D2 = 0.15 (the derived D2 is 0)."""
    case = bench.scene_case("paper-supercritical")[1]
    d0 = case.closure(0.0)
    case = replace(case, closure=ConstantClosure(float(d0[0]), 0.15))
    pred = bench.bound(case, n, 1e-4, 1.0).dtau_max
    obs = bench.observed_dtau_max(case, n, pred, rel_tol=5e-3)
    assert abs(obs / pred - 1) < 0.05, (pred, obs)
    assert obs >= pred * 0.999  # the bound is not optimistic


def test_paper_setting_is_inside_the_bound():
    case = bench.scene_case("paper-supercritical")[1]
    rep = bench.bound(case, 100, 1e-4, 1.35)
    assert rep.ok and 2.4e-4 < rep.dtau_max < 2.5e-4 and rep.tau_at == 0.0


@pytest.fixture(scope="module")
def same_scheme():
    """The headline case (quintic2d, time-dependent D1, D2 != 0) on a 16 x 12 grid, 60 steps of every
    implementation from the same data."""
    _, case = bench.speed_case()
    A0 = np.ascontiguousarray(initial_field(bench.PAPER_INITIAL, 16, 2)[:, :12])  # non-square
    A0 = A0 + 0.02 * np.exp(1j * np.arange(A0.size).reshape(A0.shape))  # every mode, a complex field
    dtau = 0.5 * bench.bound(case, 16, 1e-4, 0.01).dtau_max
    return case, A0, dtau


def test_numpy_reference_agrees_with_the_kernel_to_round_off(same_scheme):
    case, A0, dtau = same_scheme
    impls = [bench.KernelImpl(case, A0, dtau), bench.NumpyImpl(case, A0, dtau)]
    diffs = bench.agreement(impls, 60)
    assert diffs["numpy"] < 1e-13


def test_pypde_agrees_with_the_kernel_to_round_off(same_scheme):
    pytest.importorskip("pde")
    case, A0, dtau = same_scheme
    impls = [bench.KernelImpl(case, A0, dtau), bench.PyPDEImpl(case, A0, dtau)]
    diffs = bench.agreement(impls, 60)
    assert diffs["pypde"] < 1e-13


def test_spectral_method_converges_at_fourth_order_on_the_paper_scene():
    """IFRK4 with graded steps on the paper's nu0 = 0.20 scene (n = 16, to tau = 0.3) against a run with a
    quarter of the smallest step: error ratios of a fourth-order method."""
    sc, case = bench.scene_case("paper-supercritical")
    A0 = initial_field(replace(sc.initial, max_wavenumber=5), 16, 2)

    def run(dt):
        s = spectral.IFRK4(A0, dt, case)
        s.advance_graded(0.3, dt, tau_ramp=0.3)
        return s.A

    ref = run(0.0025)
    errs = [np.max(np.abs(run(dt) - ref)) for dt in (0.04, 0.02, 0.01)]
    r = [np.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(3.5 < x < 4.6 for x in r), (errs, r)


def _bench_cli(*args, env=None):
    e = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "shearband.cli.main", "bench", *args], capture_output=True,
                          text=True, env=e, timeout=120)  # fmt: skip


def test_bench_quick_json_answers_with_the_keys():
    out = _bench_cli("--quick", "--json", env={"SHEARBAND_BENCH_TINY": "1"})
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for k in suite.QUICK_KEYS:
        assert isinstance(data[k], float) and np.isfinite(data[k]) and data[k] > 0, k
    assert data["tiny"] and data["numpy_max_rel_diff_vs_kernel"] < 1e-13
    assert abs(data["dtau_max_observed"] / data["dtau_max_predicted"] - 1) < 0.05


@pytest.mark.parametrize("args", [["--out", "README.md"], ["--bogus"], ["--quick", "extra"]])
def test_bench_bad_input_is_a_one_line_error_with_exit_2(args):
    out = _bench_cli(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "error" in lines[0] and "Traceback" not in out.stderr


def test_the_work_precision_fit_bounds_the_runs_it_was_fitted_on_and_auto_reads_it(tmp_path, monkeypatch):
    """`make bench`'s model pipeline, shrunk (band-demo: explicit coefficients): measure through the run loop, fit,
    write; the modelled error of every fitted run is at least its measured one, and auto on the measured scene
    chooses from the written file with the scene matched."""
    from shearband.bench import accuracy
    from shearband.solver import work_precision

    for name, value in (("MODEL_REFERENCE", (32, 0.02)), ("MODEL_CHECKS", ((24, 0.02), (32, 0.04))),
                        ("MODEL_FD_SIZES", (16, 24)), ("MODEL_FD_FIT_MIN_N", 16), ("MODEL_FD_TIME_N", 16),
                        ("MODEL_SPECTRAL_SIZES", (12, 16)), ("MODEL_SPECTRAL_DT", (0.4, 0.1))):  # fmt: skip
        monkeypatch.setattr(accuracy, name, value)
    path = tmp_path / "work_precision.json"
    res = accuracy.method_model(log=lambda _: None, path=path, scenes=("band-demo",), headline=False)
    model = work_precision.load_model(path)
    entry = model["scenes"]["band-demo"]
    assert entry["signature_of"]["D1_D2"] == {"kind": "constant", "D1": 0.6, "D2": 0.1}
    runs = res["runs"]["band-demo"]
    for r in runs["paper"]:
        h = 2.0 / r["n"]
        assert entry["paper"]["C_h"] * h * h + entry["paper"]["C_t"] * r["dtau"] ** 4 >= r["error"] * (1 - 1e-12)
    for r in runs["spectral"]:
        if not r.get("cost_only"):
            modelled = work_precision.space_error(entry, r["n"]) + entry["spectral"]["C_t"] * r["dtau"] ** 4
            assert modelled >= r["error"] * (1 - 1e-12)
    assert {n for n, _ in entry["cost"]["spectral"]} == {12, 16, 32} and {n for n, _ in entry["cost"]["paper"]} == {
        16, 24}  # fmt: skip
    rows = res["choice_checks"]["band-demo"]
    assert [r["tolerance"] for r in rows] == list(accuracy.MODEL_TOLERANCES)
    assert all(r.get("basis") == "band-demo" or "refused" in r for r in rows)
    assert all(r["steps"] == r["modelled_steps"] for r in rows if "steps" in r)
