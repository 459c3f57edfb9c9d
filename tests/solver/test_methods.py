"""The spectral path (solver/methods.py SpectralMethod, through the run loop): exact uniform states, fourth order
in time with graded steps, spectral accuracy in space, agreement with the paper's scheme, a coarser computing
grid written on the scene's grid, and the same outputs, blow-up detection, checkpoints and 2D -> 1D switch as
the paper's path. Explicit coefficients and closures only (no derived closure's numbers)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shearband.rundir.errors import BlowUp
from shearband.solver import methods, output, runner, spectral
from shearband.solver.closure import CallableClosure
from shearband.solver.initial import grid_coordinates
from shearband.solver.scene import from_dict
from tests.conftest import decaying_d12, interrupting_d12, make_coefficients
from tests.solver.test_scene import doc

SIGMA, BETA = 1.0, -1.0


def low_modes(n: int, amp: float = 0.6) -> np.ndarray:
    """A smooth field of a few long waves on the n x n grid of [-1, 1)^2."""
    x = grid_coordinates(n)[:, None]
    z = grid_coordinates(n)[None, :]
    e = lambda mx, mz: np.exp(1j * np.pi * (mx * x + mz * z))  # noqa: E731
    return amp * (e(1, 1) + 0.5j * e(-1, 2) + 0.3 * e(2, 0) + 0.2 * e(0, -1))


def spectral_run(A0, dt, grid=None, closure=None, beta=-2.0, model="cubic"):
    c = make_coefficients(model, 2, closure or TIME_CLOSURE, sigma_c=SIGMA, beta_bar=beta)
    return methods.SpectralMethod(A0, dt, c, runaway=1e6, extent=2.0, grid=grid)


TIME_CLOSURE = CallableClosure(decaying_d12, "decaying test closure")


def uniform_exact(model: str, A0: float, tau: float, gamma: float, eps: float) -> float:
    """|A|^2 = R of a uniform state: R' = 2 R (sigma + beta R + eps gamma R^2); closed form for the cubic
    (1/R relaxes linearly), an 13-digit ODE solution for the quintic. The phase stays."""
    R0 = A0 * A0
    if model == "cubic":
        u = (1 / R0 + BETA / SIGMA) * math.exp(-2 * SIGMA * tau) - BETA / SIGMA
        return A0 * math.sqrt(1 / u / R0)
    sol = solve_ivp(lambda t, R: 2 * R * (SIGMA + BETA * R + eps * gamma * R * R), (0, tau), [R0], method="DOP853",
                    rtol=1e-13, atol=1e-16)  # fmt: skip
    return A0 * math.sqrt(sol.y[0, -1] / R0)


@pytest.mark.parametrize("model", ["cubic", "quintic"])
def test_the_spectral_path_keeps_the_exact_uniform_state_to_1e_10(model, tmp_path):
    s = from_dict(doc(scene__model=model, time__method="spectral", time__dtau=5e-3, time__tau_end=2.0,
                      time__snapshots=[0.5, 1.0, 2.0], time__check_every=0.1, initial__kind="uniform",
                      initial__amplitude=0.2, grid__n=8, initial__max_wavenumber=2, coefficients__sigma_c=SIGMA,
                      coefficients__beta_bar=BETA))  # fmt: skip
    summary = runner.run_scene(s, out=tmp_path / "u", figures=False)
    req = [e for e in summary["snapshots"] if e["kind"] == "requested"]
    assert [e["tau"] for e in req] == [0.5, 1.0, 2.0]
    gamma = summary["coefficients"]["gamma_bar"] or 0.0
    for e in req:
        A = output.read_snapshot(tmp_path / "u", e)["A"]
        exact = uniform_exact(model, 0.2, e["tau"], gamma, 0.01)
        assert np.max(np.abs(A - exact)) <= 1e-10 * exact, (e["tau"], np.max(np.abs(A - exact)) / exact)


def test_graded_steps_are_fourth_order_in_the_largest_step():
    """Measured order of the graded schedule on a nonlinear multi-mode field with time-dependent D1, D2."""
    A0 = low_modes(16)

    def run(dt):
        m = spectral_run(A0, dt)
        for stop in (0.25, 0.5, 1.2):
            m.advance_to(stop)
        return m.field()

    ref = run(0.005)
    errs = [np.max(np.abs(run(dt) - ref)) for dt in (0.16, 0.08, 0.04)]
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(3.6 < p < 4.6 for p in orders), (errs, orders)


def test_the_space_error_falls_faster_than_any_power_of_n():
    """Computed on n = 8 ... 32, written on the 48 x 48 grid: the error against n = 48 falls geometrically
    (each step's algebraic order exceeds the last) down to round-off."""
    A0 = low_modes(48)
    ref = spectral_run(A0, 0.05)
    ref.advance_to(0.5)
    sizes = (8, 12, 16, 24, 32)
    errs = []
    for n in sizes:
        m = spectral_run(A0, 0.05, grid=n)  # the same steps: the difference is the space error
        m.advance_to(0.5)
        assert m.grid == (n, n) and m.field().shape == (48, 48)
        errs.append(float(np.max(np.abs(m.field() - ref.field()))))
    orders = [math.log(errs[i] / errs[i + 1]) / math.log(sizes[i + 1] / sizes[i]) for i in range(len(sizes) - 1)]
    assert all(a < b for a, b in zip(orders, orders[1:], strict=False)), (errs, orders)
    assert orders[-1] > 20 and errs[-1] < 1e-10, (errs, orders)


def test_the_spectral_and_the_paper_scheme_agree_as_both_converge():
    A_of = low_modes
    c = make_coefficients("cubic", 2, TIME_CLOSURE, sigma_c=SIGMA, beta_bar=-2.0)
    ref = spectral_run(A_of(96), 0.02)  # the spectral runs share its steps: their difference is space error
    ref.advance_to(0.3)
    fd_err, sp_err, diff = [], [], []
    for n in (16, 32, 64):
        paper = methods.PaperMethod(A_of(n), 2.5e-4, 2.0 / n, c, runaway=1e6)
        paper.advance_to(paper.position(0.3))
        sp = spectral_run(A_of(n), 0.02)
        sp.advance_to(0.3)
        exact = spectral.evaluate_on_grid(ref.ifrk4.Ahat, n, n)
        fd_err.append(np.max(np.abs(paper.field() - exact)))
        sp_err.append(np.max(np.abs(sp.field() - exact)))
        diff.append(np.max(np.abs(paper.field() - sp.field())))
    fd_orders = [math.log2(fd_err[i] / fd_err[i + 1]) for i in range(2)]
    assert all(1.8 < p < 2.3 for p in fd_orders), (fd_err, fd_orders)  # the central differences: h^2
    assert sp_err[0] > sp_err[1] and sp_err[-1] < 1e-9, sp_err
    assert diff[0] > diff[1] > diff[2] and diff[2] < fd_err[0] / 10


def test_resample_is_the_trigonometric_interpolant_both_ways():
    coarse = low_modes(12)
    fine = low_modes(30)
    assert np.max(np.abs(methods.resample(coarse, (30, 30)) - fine)) < 1e-13
    assert np.max(np.abs(methods.resample(coarse, (30, 30)) - spectral.evaluate_on_grid(np.fft.fft2(coarse), 30, 30)))\
        < 1e-13  # fmt: skip
    assert np.max(np.abs(methods.resample(fine, (12, 12)) - coarse)) < 1e-13  # resolved: the projection is exact
    rows = low_modes(16)[:3]
    out = methods.resample(rows, (3, 40), axes=(1,))
    assert out.shape == (3, 40) and np.max(np.abs(out[:, ::5] - rows[:, ::2])) < 1e-13


def test_the_counted_graded_steps_are_the_steps_the_method_takes():
    stops = [0.01 * k for k in range(1, 31)] + [0.305, 0.7]
    for dt in (0.3, 0.05, 0.004):
        m = spectral_run(low_modes(8), dt)
        for stop in stops:
            m.advance_to(stop)
        assert m.steps == methods.graded_steps(stops, dt)


def test_a_coarse_computation_checkpoints_and_refuses_another_grid():
    m = spectral_run(low_modes(24), 0.05, grid=12)
    m.advance_to(0.3)
    arrays, state = m.state()
    assert arrays["A"].shape == (24, 24) and arrays["Ahat"].shape == (12, 12) and state["grid"] == [12, 12]
    again = spectral_run(low_modes(24), 0.05, grid=12)
    again.restore(arrays, state)
    m.advance_to(0.6)
    again.advance_to(0.6)
    np.testing.assert_array_equal(again.field(), m.field())
    with pytest.raises(ValueError, match="computed on a 12 x 12 grid"):
        spectral_run(low_modes(24), 0.05, grid=16).restore(arrays, state)
    assert "computed on 12 x 12" in m.kernel["variant"]


# --- the spectral path through the run loop, against the paper's ----------------------------------------------
SHORT = dict(time__tau_end=0.3, time__snapshots=[0.1, 0.2], grid__n=24, initial__max_wavenumber=3)


def test_the_spectral_path_writes_what_the_paper_path_writes(tmp_path):
    out = {}
    for method, dtau in (("paper", 2e-4), ("spectral", 0.01)):
        s = from_dict(doc(time__method=method, time__dtau=dtau, **SHORT))
        out[method] = runner.run_scene(s, out=tmp_path / method, figures=False)
    p, sp = out["paper"], out["spectral"]
    assert set(p) == set(sp) and p["status"] == sp["status"] == "tau-end"
    assert [(e["kind"], e.get("requested_tau")) for e in p["snapshots"]] == [
        (e["kind"], e.get("requested_tau")) for e in sp["snapshots"]]  # fmt: skip
    assert [e["tau"] for e in sp["snapshots"]] == pytest.approx([e["tau"] for e in p["snapshots"]], abs=1e-12)
    for a, b in zip(p["snapshots"], sp["snapshots"], strict=True):
        fa, fb = output.read_snapshot(tmp_path / "paper", a), output.read_snapshot(tmp_path / "spectral", b)
        assert fa["A"].shape == fb["A"].shape == (24, 24) and set(fa["attrs"]) == set(fb["attrs"])
        assert np.max(np.abs(fa["A"] - fb["A"])) < 0.05 * np.max(np.abs(fa["A"]))  # the FD error at n = 24
    series = output.read_series(tmp_path / "spectral" / output.SERIES)
    assert len(series["tau"]) == len(output.read_series(tmp_path / "paper" / output.SERIES)["tau"])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the overflow that ends the run
def test_the_spectral_path_detects_blow_up_and_keeps_what_it_reached(tmp_path):
    s = from_dict(doc(time__method="spectral", time__dtau=0.01, time__tau_end=5.0, time__snapshots=[0.05, 4.0],
                      coefficients__beta_bar=5.0, initial__kind="uniform", initial__amplitude=1.0, grid__n=8,
                      initial__max_wavenumber=2))  # fmt: skip
    with pytest.raises(BlowUp, match="blow-up"):
        runner.run_scene(s, out=tmp_path / "b", force=True, figures=False)
    summary = output.read_summary(tmp_path / "b")
    assert summary["status"] == "blown-up" and 0.05 < summary["blow_up"]["tau"] < 4.0
    assert [e["requested_tau"] for e in summary["snapshots"] if e["kind"] == "requested"] == [0.05]
    assert summary["not_reached"] == [4.0]


def test_the_spectral_path_switches_to_1d_and_continues_as_the_1d_equation(tmp_path):
    """D1 = D2 = 0 and data that do not depend on xi: the switch at the first stop is exact."""
    z = grid_coordinates(16)
    A0 = np.broadcast_to(0.3 * np.exp(1j * np.pi * z) + 0.1 * np.cos(2 * np.pi * z), (16, 16))
    output.write_field(tmp_path / "a0.h5", A0, z, z, {"tau": 0.0})
    base = dict(time__method="spectral", time__dtau=0.02, time__tau_end=0.5, time__snapshots=[0.3], grid__n=16,
                initial__kind="file", initial__path=str(tmp_path / "a0.h5"), coefficients__D1=0.0,
                coefficients__D2=0.0)  # fmt: skip
    two = runner.run_scene(from_dict(doc(**base)), out=tmp_path / "2d", figures=False)
    one = runner.run_scene(from_dict(doc(scene__dim=1, **base)), out=tmp_path / "1d", figures=False)
    red = two["model_reduction"]
    assert red["switched"] and red["tau"] == pytest.approx(0.01) and red["variant_after"] == "IFRK4 graded, 1D"
    A2 = output.read_snapshot(tmp_path / "2d", two["snapshots"][-1])["A"]
    A1 = output.read_snapshot(tmp_path / "1d", one["snapshots"][-1])["A"]
    assert A2.shape == (16, 16) and A1.shape == (1, 16)
    assert np.max(np.abs(A2 - A1)) < 1e-13 and two["steps"] == one["steps"]


def test_an_interrupted_spectral_run_resumes_to_bit_identical_fields(tmp_path):
    """SIGINT from inside the run (the D1, D2 hook at tau > 0.3), then --resume, against one uninterrupted run."""
    s = from_dict(doc(time__method="spectral", time__dtau=0.02, time__tau_end=0.8, time__snapshots=[0.2, 0.6],
                      time__checkpoint_every_tau=0.1, grid__n=16, initial__max_wavenumber=3))  # fmt: skip
    interrupting, sent = interrupting_d12(after=0.3)

    ref = runner.run_scene(s, out=tmp_path / "ref", figures=False, closure=CallableClosure(decaying_d12, "d"))
    cut = runner.run_scene(s, out=tmp_path / "cut", figures=False, closure=interrupting)
    assert cut["status"] == "interrupted" and sent
    done = runner.run_scene(s, out=tmp_path / "cut", figures=False, mode="resume",
                            closure=CallableClosure(decaying_d12, "d"))  # fmt: skip
    assert done["status"] == ref["status"] == "tau-end" and done["steps"] == ref["steps"]
    for e in ref["snapshots"]:
        np.testing.assert_array_equal(output.read_field(tmp_path / "cut" / e["file"]),
                                      output.read_field(tmp_path / "ref" / e["file"]))  # fmt: skip
