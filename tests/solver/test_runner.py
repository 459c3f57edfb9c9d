"""`shearband run`: every scene end to end (shortened), honest statuses, outputs that carry their parameters."""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from shearband.cli import main as cli
from shearband.rundir.errors import BlowUp
from shearband.rundir.progress import Progress
from shearband.solver import output, runner
from shearband.solver.runner import StabilityError
from shearband.solver.scene import from_dict, load
from tests.conftest import SCENES, TDGL_SCENES
from tests.solver.test_scene import doc

SCENE_FILES = TDGL_SCENES


def _short(path: Path) -> list[str]:
    """A shortened run of a scene: a small grid, a short time, its snapshots dropped."""
    s = load(path)
    sets = ["grid.n=24", "time.tau_end=0.02", "time.snapshots=0.01"]
    if s.method == "paper":
        sets.append("time.dtau=1e-4")
    return sets


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: p.stem)
def test_every_scene_runs_end_to_end_shortened_with_figures(path, tmp_path, capsys):
    out = tmp_path / path.stem
    sets = _short(path)
    argv = ["run", str(path), "--out", str(out)] + [x for kv in sets for x in ("--set", kv)]
    assert cli.main(argv) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] in ("tau-end", "finished-steady", "decayed")
    assert s["overrides"]["grid.n"] == "24"
    for k in ("sigma_c", "D", "beta_bar", "gamma_bar", "c3", "eps", "D1_D2"):
        assert k in s["coefficients"]
    prov = s["provenance"]
    assert prov["inputs_sha256"]["scene_file"] and prov["command_line"] and prov["software"]["numpy"]
    assert prov["machine"]["cpu"] and prov["machine"]["hostname"]
    for f in ("fig_maps.png", "fig_profiles.png", "fig_final.png", "fig_amplitude.png"):
        assert (out / f).stat().st_size > 1000


def test_shortened_scene_with_snapshots_beyond_tau_end_is_refused_up_front(tmp_path):
    with pytest.raises(SystemExit) as info:
        cli.main(["run", str(SCENES / "band-demo.toml"), "--set", "time.tau_end=0.5", "--out", str(tmp_path / "x")])
    assert info.value.code == 2 and not (tmp_path / "x").exists()


def test_band_demo_snapshot_times_and_field_files_carry_the_parameters(tmp_path):
    s = load(SCENES / "band-demo.toml", ["grid.n=24", "time.tau_end=1.4", "time.dtau=5e-4"])
    summary = runner.run_scene(s, out=tmp_path / "b", figures=False)
    req = [e for e in summary["snapshots"] if e["kind"] == "requested"]
    assert [e["requested_tau"] for e in req] == [0.70, 1.15, 1.35]
    assert [e["tau"] for e in req] == pytest.approx([0.70, 1.15, 1.35])
    assert summary["status"] == "tau-end" and summary["not_reached"] == []
    with h5py.File(tmp_path / "b" / req[0]["file"]) as f:
        assert f["A"].dtype == np.complex128 and f["A"].shape == (24, 24)
        assert f.attrs["format"] == output.FIELD_FORMAT and f.attrs["nu0"] == 0.2 and f.attrs["tau"] == req[0]["tau"]
        assert json.loads(f.attrs["coefficients"])["beta_bar"] == -1.0


def test_dtau_above_the_bound_is_refused_before_any_output(tmp_path):
    s = from_dict(doc(time__dtau=0.2, time__tau_end=1.0, time__snapshots=[]))
    with pytest.raises(StabilityError, match="above the RK4 stability bound"):
        runner.run_scene(s, out=tmp_path / "r", figures=False)
    assert not (tmp_path / "r").exists()


def test_forced_unstable_run_stops_keeps_its_snapshots_and_lists_what_it_did_not_reach(tmp_path):
    s = from_dict(doc(time__dtau=0.1, time__tau_end=50.0, time__snapshots=[0.2, 40.0]))
    with pytest.raises(BlowUp):
        runner.run_scene(s, out=tmp_path / "r", force=True, figures=False)
    summary = output.read_summary(tmp_path / "r")
    assert summary["status"] == "blown-up" and summary["blow_up"]["tau"] > 0.2
    assert [e["tau"] for e in summary["snapshots"] if e["kind"] != "figure"] == pytest.approx([0.0, 0.2])
    assert summary["not_reached"] == [40.0]
    assert all((tmp_path / "r" / e["file"]).exists() for e in summary["snapshots"])


def test_steady_state_from_uniform_data_is_finished_steady(tmp_path):
    s = from_dict(doc(initial__kind="uniform", initial__amplitude=0.1, grid__n=8, initial__max_wavenumber=2,
                      time__dtau=1e-3, time__tau_end=50.0, time__snapshots=[0.5], time__steady_tol=1e-9))  # fmt: skip
    summary = runner.run_scene(s, out=tmp_path / "u", figures=False)
    assert summary["status"] == "finished-steady" and summary["steady"]["reached"]
    assert summary["steady"]["ratio"] <= 1e-9 and summary["tau_final"] < 50.0
    assert summary["snapshots"][-1]["max_abs"] == pytest.approx(2.0**0.5, rel=1e-8)  # |A|^2 = -sigma/beta


def test_decay_to_zero_is_reported_as_decayed_not_steady(tmp_path):
    s = from_dict(doc(coefficients__sigma_c=-5.0, time__tau_end=50.0, time__snapshots=[], time__dtau=1e-3))
    summary = runner.run_scene(s, out=tmp_path / "z", figures=True)
    assert summary["status"] == "decayed" and summary["steady"]["why"] == "max|A| <= zero_tol"
    assert summary["snapshots"][-1]["max_abs"] <= 1e-12


def test_one_dimensional_scene_runs(tmp_path):
    s = from_dict(doc(scene__dim=1, scene__model="quintic", time__tau_end=0.02, time__snapshots=[0.01]))
    summary = runner.run_scene(s, out=tmp_path / "d1", figures=True)
    assert summary["method"]["variant"] == "quintic1d" and summary["scene"]["grid"]["shape"] == [1, 16]
    assert (tmp_path / "d1" / "fig_maps.png").exists()


def test_a_growing_run_saves_the_fields_where_the_band_forms(tmp_path):
    s = load(SCENES / "band-demo.toml", ["grid.n=24", "time.dtau=5e-4"])
    summary = runner.run_scene(s, out=tmp_path / "g", figures=False)
    figs = [e for e in summary["snapshots"] if e["kind"] == "figure"]
    sat = 5.0**0.5  # sqrt(-sigma_c / beta_bar) of the scene's coefficients
    assert [e["max_abs"] >= f * sat for e, f in zip(figs, runner.FIGURE_LEVELS, strict=True)] == [True] * 3
    assert figs[0]["tau"] < figs[1]["tau"] < figs[2]["tau"] <= summary["tau_final"]


def test_spectral_method_runs_a_scene_with_the_same_outputs(tmp_path):
    s = from_dict(doc(time__method="spectral", time__dtau=2e-3, time__tau_end=0.05, time__snapshots=[0.02]))
    summary = runner.run_scene(s, out=tmp_path / "sp", figures=True)
    assert summary["method"]["name"] == "spectral" and summary["status"] == "tau-end"
    assert [e["kind"] for e in summary["snapshots"]] == ["initial", "requested", "final"]
    assert summary["snapshots"][1]["tau"] == pytest.approx(0.02, abs=1e-14)


def test_progress_line_only_when_enabled(capsys):
    quiet = Progress(1.0)  # stderr is not a terminal under pytest
    quiet.update(0.5)
    quiet.close()
    assert capsys.readouterr().err == ""
    loud = Progress(1.0, enabled=True, delay=0.0)
    loud.update(0.5)
    loud.close()
    err = capsys.readouterr().err
    assert "tau" in err and err.endswith("\n")


@pytest.mark.parametrize(
    "argv,match",
    [
        (["run", "nope.toml"], "not found"),
        (["run", str(SCENES / "band-demo.toml"), "--set", "grid.q=1"], "not a settable key"),
        (["run", str(SCENES / "band-demo.toml"), "--set", "coefficients.beta_bar=1"], "does not converge"),
        (["run", str(SCENES / "band-demo.toml"), "--set", "time.dtau=0.01"], "stability bound"),
        (["run", str(SCENES / "band-demo.toml"), "--overwrite", "--resume", "/tmp"], "at most one"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(argv, match, capsys, tmp_path):
    with pytest.raises(SystemExit) as info:
        cli.main(argv + ["--out", str(tmp_path / "x")])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
