"""Scene files: validation refusals with reasons, --set overrides, and every scene run end to end (shortened)."""

import json
from pathlib import Path

import numpy as np
import pytest

from shearband.cli import main as cli
from shearband.solver import coefficients, initial, runner
from shearband.solver.scene import SETTABLE, SceneError, from_dict, load, parse_sets, resolve_coefficients
from shearband.solver.stepper import BlowUp, StabilityError

SCENES = Path(__file__).resolve().parents[2] / "scenes"
SCENE_FILES = sorted(SCENES.glob("*.toml"))
EXPLICIT = {"sigma_c": 2.0, "D": 0.1, "beta_bar": -1.0, "gamma_bar": -10.0, "D1": 0.05, "D2": 0.02}


def doc(**changes):
    d = {
        "scene": {"name": "t", "model": "cubic"},
        "physics": {"nu0": 0.2, "eps": 0.01},
        "grid": {"n": 16},
        "time": {"dtau": 1e-4, "tau_end": 0.01, "snapshots": [0.005]},
        "initial": {"kind": "random-sines", "amplitude": 0.01, "seed": 1, "max_wavenumber": 4},
        "coefficients": {"source": "explicit", **EXPLICIT},
    }
    for key, value in changes.items():
        table, name = key.split("__")
        if value is None:
            d[table].pop(name, None)
        else:
            d[table][name] = value
    return d


def test_the_three_scene_files_exist():
    assert {p.stem for p in SCENE_FILES} >= {"paper-supercritical", "paper-subcritical", "band-demo"}


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: p.stem)
def test_scene_files_validate(path):
    s = load(path)
    assert s.n == 100 and s.dtau == 1e-4 and s.eps == 0.01
    assert s.snapshots == (0.70, 1.15, 1.35)


def test_paper_scenes_are_the_papers():
    sup, sub = load(SCENES / "paper-supercritical.toml"), load(SCENES / "paper-subcritical.toml")
    assert (sup.model, sup.nu0, sub.model, sub.nu0) == ("cubic", 0.20, "quintic", 0.26)
    assert sup.coeff_source == sub.coeff_source == "derived"


@pytest.mark.parametrize(
    "changes,match",
    [
        ({"scene__colour": "red"}, "unknown key scene.colour"),
        ({"grid__n": 3}, r"grid.n = 3 is out of range"),
        ({"grid__n": 16.0}, "wrong type"),
        ({"time__dtau": -1e-4}, "time.dtau"),
        ({"time__snapshots": [0.5, 0.2]}, "increasing"),
        ({"physics__nu0": 0.75}, "nu0 < 0.7"),
        ({"scene__model": "septic"}, "scene.model"),
        ({"initial__kind": "gaussian"}, "initial.kind"),
        ({"initial__max_wavenumber": 8}, r"m < n/2"),
        ({"initial__amplitude": 0.0}, "initial.amplitude"),
        ({"coefficients__D": -1.0}, "diffusion"),
        ({"coefficients__D1": "computed"}, "coefficients.D1"),
        ({"coefficients__source": "guess"}, "coefficients.source"),
        ({"coefficients__beta_bar": None}, "needs coefficients.beta_bar"),
        ({"physics__eps": None}, "missing physics.eps"),
    ],
)
def test_validation_refuses_with_a_reason(changes, match):
    with pytest.raises(SceneError, match=match):
        from_dict(doc(**changes))


def test_unknown_table_is_refused():
    d = doc()
    d["solver"] = {"threads": 2}
    with pytest.raises(SceneError, match=r"unknown table \[solver\]"):
        from_dict(d)


def test_cubic_equation_refused_where_beta_is_positive():
    s = from_dict(doc(coefficients__beta_bar=0.5))
    with pytest.raises(SceneError, match=r"cubic equation \(16\) does not converge.*quintic"):
        resolve_coefficients(s)


def test_neither_equation_converges_for_positive_beta_and_gamma():
    s = from_dict(doc(scene__model="quintic", coefficients__beta_bar=0.5, coefficients__gamma_bar=2.0))
    with pytest.raises(SceneError, match="neither equation converges"):
        resolve_coefficients(s)


def test_quintic_accepted_for_positive_beta_and_negative_gamma():
    s = from_dict(doc(scene__model="quintic", coefficients__beta_bar=0.5, coefficients__gamma_bar=-2.0))
    assert resolve_coefficients(s).beta_bar == 0.5


def test_derived_coefficients_come_from_the_table_row():
    d = doc()
    d["coefficients"] = {"source": "derived", "beta_bar": -1.0, "D1": 0.0, "D2": 0.0}
    s = from_dict(d)
    c = resolve_coefficients(s)
    row = coefficients.lookup_row(0.2)
    assert c.sigma_c == row["sigma_c"] and c.D == row["D"]
    assert c.sources["sigma_c"].startswith("generated/coefficients.json")


def test_null_derived_coefficient_is_refused_unless_overridden():
    row = coefficients.lookup_row(0.26)
    s = from_dict(doc(coefficients__source="derived", coefficients__beta_bar=None, physics__nu0=0.26))
    if row.get("beta_bar") is None:
        with pytest.raises(SceneError, match=r"beta_bar at nu0 = 0.26 is null.*--set coefficients.beta_bar"):
            resolve_coefficients(s)
    s = from_dict(doc(coefficients__source="derived", physics__nu0=0.26), {"coefficients.beta_bar": -2.0})
    assert resolve_coefficients(s).beta_bar == -2.0


def test_density_off_the_table_is_refused():
    with pytest.raises(SceneError, match="no row for nu0 = 0.2013"):
        resolve_coefficients(from_dict(doc(coefficients__source="derived", physics__nu0=0.2013)))


def test_derived_d1_d2_without_the_hybrid_tables_is_refused_clearly(tmp_path, monkeypatch):
    monkeypatch.setattr(coefficients, "HYBRID_JSON", tmp_path / "hybrid.json")  # as before the derivation
    s = from_dict(doc(coefficients__D1="derived", coefficients__D2="derived"))
    with pytest.raises(SceneError, match="D1/D2 = 'derived' needs the hybrid-approach coefficients"):
        resolve_coefficients(s)


def test_derived_d1_d2_from_the_hybrid_json_closed_form(tmp_path, monkeypatch):
    row = {"nu0": 0.2, "theta0": 1.0, "q_c": 3.14159265358979, "S0": 0.3, "D_T": 2.3, "D1_0": 0.1, "D2_0": 0.0}
    path = tmp_path / "hybrid.json"
    path.write_text(json.dumps({"q_xi": 3.141592653589793, "table": [{**row, "sigma_c": -9.4}]}))
    monkeypatch.setattr(coefficients, "HYBRID_JSON", path)
    c = resolve_coefficients(from_dict(doc(coefficients__D1="derived", coefficients__D2="derived")))
    assert c.d12(0.0) == (0.1, 0.0) and c.d12(1.35)[0] < 1e-30
    assert c.as_dict()["D1_D2"]["kind"] == "derived"


def test_d12_hook_replaces_the_scene_values():
    s = from_dict(doc())
    c = resolve_coefficients(s, d12=coefficients.CallableD12(lambda t: (0.1 * t, 0.0), "ramp"))
    assert c.d12(2.0) == (0.2, 0.0) and c.sources["D1_D2"] == "hook"


def test_set_accepts_exactly_the_settable_keys():
    assert parse_sets(["grid.n=32", "coefficients.D1=derived", "initial.kind=uniform", "time.dtau=2e-4"]) == {
        "grid.n": 32,
        "coefficients.D1": "derived",
        "initial.kind": "uniform",
        "time.dtau": 2e-4,
    }
    for bad, match in [("grid.m=3", "not a settable key"), ("grid.n=abc", "integer"), ("time.dtau", "KEY=VALUE"),
                       ("coefficients.D=derived", "number")]:  # fmt: skip
        with pytest.raises(SceneError, match=match):
            parse_sets([bad])
    assert len(SETTABLE) == 12


def test_random_sines_are_periodic_seeded_and_grid_independent():
    s = from_dict(doc(grid__n=32, initial__max_wavenumber=6))
    a = initial.initial_field(s.initial, 32, 2)
    b = initial.initial_field(s.initial, 64, 2)
    np.testing.assert_allclose(a, b[::2, ::2], atol=1e-15)  # same function on both grids
    assert np.max(np.abs(a)) <= s.initial.amplitude
    modes = initial.draw_modes(s.initial, 2)
    assert all(abs(mx) <= 6 and abs(mz) <= 6 and (mx, mz) != (0, 0) for mx, mz, _ in modes)
    one = initial.initial_field(s.initial, 32, 1)
    assert one.shape == (1, 32)


def test_dtau_above_the_bound_is_refused_before_any_output(tmp_path):
    s = from_dict(doc(time__dtau=0.2, time__tau_end=1.0, time__snapshots=[]))
    with pytest.raises(StabilityError, match="above the RK4 stability bound"):
        runner.run_scene(s, out=tmp_path / "r", figures=False)
    assert not (tmp_path / "r").exists()


def test_forced_unstable_run_stops_and_keeps_its_snapshots(tmp_path):
    s = from_dict(doc(time__dtau=0.1, time__tau_end=50.0, time__snapshots=[0.2]))
    with pytest.raises(BlowUp):
        runner.run_scene(s, out=tmp_path / "r", force=True, figures=False)
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["status"] == "blown-up" and summary["stability"]["forced"]
    assert [e["tau"] for e in summary["snapshots"]] == pytest.approx([0.0, 0.2])
    assert all((tmp_path / "r" / e["file"]).exists() for e in summary["snapshots"])


def _overrides_for(path: Path) -> list[str]:
    """Shortened run. Coefficients the derivation has not produced yet (null), or with which the scene's
    equation is refused (e.g. derived beta_bar > 0 for the cubic scene), are set explicitly."""
    sets = ["grid.n=24", "time.tau_end=0.02", "time.dtau=1e-4"]
    s = load(path, sets)
    if s.coeff_source != "derived":
        return sets
    row = coefficients.lookup_row(s.nu0, s.theta0)
    for k, v in (("sigma_c", 2.0), ("D", 0.2), ("beta_bar", -1.0), ("gamma_bar", -10.0)):
        if row.get(k) is None:
            sets.append(f"coefficients.{k}={v}")
    try:
        coefficients.derived_d12(s.nu0, s.theta0, s.eps)
    except coefficients.CoefficientError:
        sets += ["coefficients.D1=0.05", "coefficients.D2=0.02"]
    try:
        resolve_coefficients(load(path, sets))
    except SceneError:
        sets += ["coefficients.beta_bar=-1.0", "coefficients.gamma_bar=-10.0"]
    return sets


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: p.stem)
def test_every_scene_runs_end_to_end_shortened_with_figures(path, tmp_path, capsys):
    out = tmp_path / path.stem
    argv = ["run", str(path), "--out", str(out)] + [x for kv in _overrides_for(path) for x in ("--set", kv)]
    assert cli.main(argv) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] in ("tau_end", "steady")
    assert s["overrides"]["grid.n"] == "24"
    for k in ("sigma_c", "D", "beta_bar", "gamma_bar", "eps", "D1_D2"):
        assert k in s["coefficients"]
    taus = [e["tau"] for e in s["snapshots"]]
    assert taus[0] == 0.0 and taus[-1] == pytest.approx(0.02)
    assert s["not_reached"] == [0.70, 1.15, 1.35]
    assert s["git_commit"] is None or len(s["git_commit"]) >= 40
    for f in ("fig1_maps.png", "fig2_profiles.png", "fig3_steady.png"):
        assert (out / f).stat().st_size > 1000
    assert "fig1_maps.png" in capsys.readouterr().out


def test_band_demo_snapshot_times_and_growth(tmp_path):
    s = load(SCENES / "band-demo.toml", ["grid.n=24", "time.tau_end=1.4", "time.dtau=5e-4"])
    summary = runner.run_scene(s, out=tmp_path / "b", figures=False)
    req = [e for e in summary["snapshots"] if e["kind"] == "requested"]
    assert [e["requested_tau"] for e in req] == [0.70, 1.15, 1.35]
    assert [e["tau"] for e in req] == pytest.approx([0.70, 1.15, 1.35])


@pytest.mark.parametrize(
    "argv,match",
    [
        (["run", "nope.toml"], "not found"),
        (["run", str(SCENES / "band-demo.toml"), "--set", "grid.q=1"], "not a settable key"),
        (["run", str(SCENES / "band-demo.toml"), "--set", "coefficients.beta_bar=1"], "does not converge"),
        (["run", str(SCENES / "band-demo.toml"), "--set", "time.dtau=0.01"], "stability bound"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(argv, match, capsys, tmp_path):
    with pytest.raises(SystemExit) as info:
        cli.main(argv + ["--out", str(tmp_path / "x")])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_closed_form_hybrid_d1_d2_start_at_d1_0_and_decay():
    c = coefficients.ClosedFormD12(D1_0=0.4, D2_0=0.0, S0=-1.0, D_T=1.2, sigma_c=-9.0, q_c=np.pi, q_xi=np.pi,
                                   eps=0.01, nu0=0.2)  # fmt: skip
    assert c(0.0) == (0.4, 0.0)
    d1, d2 = c.values(np.array([[0.0, 0.7, 1.35]]))
    assert d1.shape == (1, 3) and d1[0, 2] < 1e-12 and np.all(d2 == 0)


def test_force_runs_past_the_convergence_refusal_and_records_it(tmp_path):
    s = from_dict(doc(coefficients__beta_bar=0.5, coefficients__sigma_c=-1.0, time__snapshots=[],
                      initial__amplitude=1.0, time__tau_end=0.05))  # fmt: skip
    with pytest.raises(SceneError, match="--force runs it anyway"):
        resolve_coefficients(s)
    summary = runner.run_scene(s, out=tmp_path / "f", force=True, figures=False)
    assert summary["coefficients"]["forced_past"] and any("--force" in n for n in summary["notes"])


def test_cubic_with_positive_beta_runs_when_data_lie_below_the_unstable_branch(tmp_path):
    s = from_dict(
        doc(coefficients__beta_bar=0.5, coefficients__sigma_c=-1.0, time__snapshots=[], initial__kind="uniform",
            initial__amplitude=0.5, time__tau_end=40.0, time__dtau=1e-3)  # fmt: skip
    )
    c = resolve_coefficients(s)
    assert not c.forced and "unstable uniform branch |A| = 1.41421" in c.convergence
    summary = runner.run_scene(s, out=tmp_path / "d", figures=False)
    assert summary["status"] == "steady" and summary["snapshots"][-1]["max_abs"] <= 1e-12
    with pytest.raises(SceneError, match="does not converge"):
        resolve_coefficients(from_dict(doc(coefficients__beta_bar=0.5, coefficients__sigma_c=-1.0,
                                           initial__amplitude=0.8)))  # fmt: skip


def test_derived_cubic_and_quintic_coefficients_enter_in_the_papers_rescaled_amplitude():
    s = from_dict(doc(coefficients__source="derived", **{f"coefficients__{k}": None for k in EXPLICIT}))
    row = coefficients.lookup_row(s.nu0, s.theta0)
    c = resolve_coefficients(s)
    assert c.beta_bar == pytest.approx(s.eps * row["beta_bar"], rel=1e-15)
    assert c.gamma_bar == pytest.approx(s.eps * row["gamma_bar"], rel=1e-15)


def test_steady_state_stop_from_uniform_data(tmp_path):
    s = from_dict(
        doc(initial__kind="uniform", initial__amplitude=0.1, grid__n=8, initial__max_wavenumber=2, time__dtau=1e-3,
            time__tau_end=50.0, time__snapshots=[0.5], time__steady_tol=1e-9)  # fmt: skip
    )
    summary = runner.run_scene(s, out=tmp_path / "u", figures=False)
    assert summary["status"] == "steady" and summary["steady"]["reached"]
    assert summary["steady"]["ratio"] <= 1e-9 and summary["tau_final"] < 50.0
    assert summary["snapshots"][-1]["max_abs"] == pytest.approx(2.0**0.5, rel=1e-8)  # |A|^2 = -sigma/beta


def test_decay_to_zero_is_a_steady_state(tmp_path):
    s = from_dict(doc(coefficients__sigma_c=-5.0, time__tau_end=50.0, time__snapshots=[], time__dtau=1e-3))
    summary = runner.run_scene(s, out=tmp_path / "z", figures=False)
    assert summary["status"] == "steady" and summary["snapshots"][-1]["max_abs"] <= 1e-12


def test_one_dimensional_scene_runs(tmp_path):
    s = from_dict(doc(scene__dim=1, scene__model="quintic", time__tau_end=0.02, time__snapshots=[0.01]))
    summary = runner.run_scene(s, out=tmp_path / "d1", figures=True)
    assert summary["kernel"]["variant"] == "quintic1d" and summary["scene"]["grid"]["shape"] == [1, 16]
    assert (tmp_path / "d1" / "fig1_maps.png").exists()


def test_progress_line_only_when_enabled(capsys):
    quiet = runner.Progress(1.0)  # stderr is not a terminal under pytest
    quiet.update(0.5)
    quiet.close()
    assert capsys.readouterr().err == ""
    loud = runner.Progress(1.0, enabled=True, delay=0.0)
    loud.update(0.5)
    loud.close()
    err = capsys.readouterr().err
    assert "tau" in err and err.endswith("\n")
