"""time.method = "auto" (solver/work_precision.py): the cheapest (method, grid, step) within the tolerance by the
model, refusals, the record in summary.json, coarse grids written on the scene's grid, resume with the recorded
choice. A synthetic model on explicit-coefficient scenes, except the check that the shipped model file is whole."""

import json
import math

import numpy as np
import pytest

from shearband.solver import methods, output, runner, work_precision
from shearband.solver.closure import CallableClosure
from shearband.solver.coefficients import resolve
from shearband.solver.scene import SceneError, from_dict, load, with_overrides
from tests.conftest import SCENES, decaying_d12, interrupting_d12
from tests.solver.test_scene import doc

AUTO = dict(time__method="auto", time__tolerance=1e-3, time__dtau=1e-4, time__tau_end=0.2, time__snapshots=[0.1, 0.2],
            grid__n=24, initial__max_wavenumber=2)  # fmt: skip


def auto_scene(**changes):
    return from_dict(doc(**{**AUTO, **changes}))


def synthetic_model(scene, closure=None, **entry_changes) -> dict:
    """A model measured (so it says) on `scene`: round numbers, every table the choice reads."""
    c = resolve(scene, closure).coefficients
    entry = {
        "signature_of": work_precision.signature(scene, c),
        "times": [0.1, 0.2],
        "reference": {"floor": 1e-12},
        "paper": {"C_h": 50.0, "C_t": 1e9},
        "spectral": {"C_t": 2.0, "dt": [0.02, 0.4], "space_error": [[8, 0.2], [12, 1e-2], [16, 1e-5], [24, 1e-9]]},
        "cost": {"paper": [[16, 2e-8], [64, 1e-8]], "spectral": [[8, 1e-6], [32, 3e-7]]},
    }
    entry.update(entry_changes)
    return {"format": work_precision.FORMAT, "measured": "now", "code": {"git_commit": "x"}, "machine": {},
            "scenes": {"synthetic": entry}}  # fmt: skip


def interp(table, n):
    xs, ys = zip(*sorted(table), strict=True)
    return math.exp(np.interp(math.log(n), np.log(xs), np.log(ys)))


def test_auto_takes_the_cheapest_candidate_whose_modelled_error_meets_the_tolerance():
    sc = auto_scene()
    c = resolve(sc).coefficients
    model = synthetic_model(sc)
    choice = work_precision.choose(sc, c, model=model)
    entry = model["scenes"]["synthetic"]
    ok = [k for k in choice.candidates if k.feasible]
    assert choice.chosen in ok and choice.chosen.cost_s == min(k.cost_s for k in ok)
    assert choice.chosen.error <= 1e-3 and choice.record["basis"] == {**choice.record["basis"], "scene": "synthetic",
                                                                      "holds": True}  # fmt: skip
    spectral_n = sorted(k.n for k in choice.candidates if k.method == "spectral")
    assert spectral_n == [12, 16, 24]  # n = 8 does not resolve |m| <= 2 with margin; none above the scene's 24
    stops = work_precision.stop_times(sc, 0.2)
    for k in choice.candidates:  # the model as documented, its cost used as recorded
        if k.method == "paper":
            assert k.n == 24 and k.error == pytest.approx(50.0 * (2 / 24) ** 2 + 1e9 * k.dtau**4)
            assert k.steps == round(0.2 / k.dtau) and not k.feasible  # 50 h^2 = 0.35 > 1e-3
        else:
            assert k.error == pytest.approx(work_precision.space_error(entry, k.n) + 2.0 * k.dtau**4)
            assert k.steps == methods.graded_steps(stops, k.dtau)
        assert k.cost_s == pytest.approx(k.steps * k.n**2 * interp(entry["cost"][k.method], k.n))
    assert [r["method"] for r in choice.record["candidates"]] == [k.method for k in choice.candidates]
    assert choice.scene.method == choice.chosen.method and choice.scene.dtau == choice.chosen.dtau
    assert choice.scene.n == 24  # the scene's grid: the fields are written there


def test_a_loose_tolerance_lets_the_paper_scheme_win_when_it_is_cheaper():
    sc = auto_scene(time__tolerance=0.5)
    model = synthetic_model(sc, cost={"paper": [[16, 1e-10], [64, 1e-10]], "spectral": [[8, 1e-5], [32, 1e-5]]})
    choice = work_precision.choose(sc, resolve(sc).coefficients, model=model)
    assert choice.chosen.method == "paper" and choice.scene.method == "paper"
    bound = [k for k in choice.candidates if k.method == "paper"][0].note
    assert "RK4 bound" in bound and choice.chosen.dtau <= sc.check_every


@pytest.mark.parametrize("tol,match", [(1e-12, "below what the work-precision model could measure"),
                                       (1e-10, "out of reach of the work-precision model")])  # fmt: skip
def test_a_tolerance_the_model_cannot_reach_is_refused_in_one_line(tol, match):
    sc = auto_scene(time__tolerance=tol)
    with pytest.raises(SceneError, match=match) as info:
        work_precision.choose(sc, resolve(sc).coefficients, model=synthetic_model(sc))
    assert "\n" not in str(info.value)


def test_auto_refuses_what_the_model_was_not_measured_for():
    with pytest.raises(SceneError, match="2D scenes only"):
        sc = auto_scene(scene__dim=1)
        work_precision.choose(sc, resolve(sc).coefficients, model=synthetic_model(sc))
    with pytest.raises(SceneError, match="snapshot"):
        sc = auto_scene(time__snapshots=[])
        work_precision.choose(sc, resolve(sc).coefficients, model=synthetic_model(auto_scene()))


def test_a_coarser_grid_only_where_it_resolves_the_initial_data():
    sc = auto_scene(initial__max_wavenumber=5)
    assert [n for n in (8, 16, 20, 21, 24) if work_precision.resolves(sc, n)] == [21, 24]  # n / 2 > 2 x 5
    assert work_precision.resolves(auto_scene(initial__kind="uniform"), 4)
    filed = with_overrides(sc, initial=type(sc.initial)(kind="file", path="a.h5"))
    assert [n for n in (8, 16, 24) if work_precision.resolves(filed, n)] == [24]


def test_a_scene_the_model_was_not_measured_on_gets_the_envelope_and_says_so():
    measured = auto_scene()
    other = auto_scene(coefficients__sigma_c=1.5)
    model = synthetic_model(measured)
    choice = work_precision.choose(other, resolve(other).coefficients, model=model)
    b = choice.record["basis"]
    assert b["scene"] == "envelope" and not b["holds"] and "not measured on this scene" in b["reasons"][0]
    assert "does not hold" in choice.note()
    late = auto_scene(time__snapshots=[0.1, 0.3], time__tau_end=0.3)
    reasons = work_precision.choose(late, resolve(late).coefficients, model=model).record["basis"]["reasons"]
    assert any("latest measured time" in r for r in reasons)


@pytest.fixture
def model_file(tmp_path, monkeypatch):
    """Write a synthetic model where run_scene reads it."""

    def write(model: dict):
        path = tmp_path / "work_precision.json"
        path.write_text(json.dumps(model))
        monkeypatch.setattr(work_precision, "MODEL_PATH", path)
        return path

    return write


def test_an_auto_run_takes_the_modelled_steps_records_the_choice_and_writes_on_the_scene_grid(tmp_path, model_file):
    sc = auto_scene()
    model_file(synthetic_model(sc))
    s = runner.run_scene(sc, out=tmp_path / "auto", figures=False)
    ch = s["method_choice"]
    assert ch["requested"] == "auto" and ch["tolerance"] == 1e-3 and "model estimate" in ch["estimate"]
    assert s["steps"] == ch["chosen"]["steps_to_last_snapshot"]  # tau_end is the last snapshot
    n = ch["chosen"]["n"]
    assert ch["computed_on"] == [n, n] and ch["written_on"] == [24, 24] and n < 24
    assert len(ch["candidates"]) == 4
    assert all("modelled_error" in k and "modelled_cost_s" in k for k in ch["candidates"])
    assert s["method"]["name"] == "spectral" and f"computed on {n} x {n}" in s["method"]["variant"]
    assert not s["model_reduction"]["enabled"] and "off under time.method = 'auto'" in ch["model_reduction"]
    assert any(note.startswith("time.method = auto") for note in s["notes"])
    # the fields: the coarse computation's trigonometric interpolant on the scene's 24 x 24 grid
    direct = runner.run_scene(with_overrides(sc, method="spectral", dtau=ch["chosen"]["dtau"], n=n),
                              out=tmp_path / "direct", figures=False)  # fmt: skip
    for a, b in zip(s["snapshots"], direct["snapshots"], strict=True):
        A = output.read_snapshot(tmp_path / "auto", a)["A"]
        coarse = output.read_snapshot(tmp_path / "direct", b)["A"]
        assert A.shape == (24, 24) and coarse.shape == (n, n) and a["tau"] == b["tau"]
        assert np.max(np.abs(A - methods.resample(coarse, (24, 24)))) < 1e-14


def test_an_interrupted_auto_run_resumes_with_its_recorded_choice(tmp_path, model_file):
    """The model file changes between the interrupt and --resume: the run keeps the choice it started with."""
    sc = auto_scene(time__tau_end=0.6, time__snapshots=[0.2, 0.6], time__checkpoint_every_tau=0.1)
    closure = CallableClosure(decaying_d12, "d")
    model_file(synthetic_model(sc, closure))
    interrupting, sent = interrupting_d12(after=0.3)

    ref = runner.run_scene(sc, out=tmp_path / "ref", figures=False, closure=closure)
    cut = runner.run_scene(sc, out=tmp_path / "cut", figures=False, closure=interrupting)
    assert cut["status"] == "interrupted"
    cheap_24 = {"paper": [[16, 1.0], [64, 1.0]], "spectral": [[8, 1.0], [23, 1.0], [24, 1e-12]]}
    model_file(synthetic_model(sc, closure, cost=cheap_24))  # would now choose n = 24
    assert work_precision.choose(sc, resolve(sc, closure).coefficients).n == 24
    done = runner.run_scene(sc, out=tmp_path / "cut", figures=False, mode="resume", closure=closure)
    assert done["method_choice"]["chosen"] == ref["method_choice"]["chosen"] and done["steps"] == ref["steps"]
    for e in ref["snapshots"]:
        np.testing.assert_array_equal(output.read_field(tmp_path / "cut" / e["file"]),
                                      output.read_field(tmp_path / "ref" / e["file"]))  # fmt: skip


def test_without_a_model_file_auto_is_refused_before_any_output(tmp_path, monkeypatch):
    monkeypatch.setattr(work_precision, "MODEL_PATH", tmp_path / "missing.json")
    with pytest.raises(SceneError, match="make bench"):
        runner.run_scene(auto_scene(), out=tmp_path / "r", figures=False)
    assert not (tmp_path / "r").exists()


def test_the_shipped_model_covers_the_paper_scenes_and_band_demo():
    """Whole and usable (no number of it asserted: the bench re-measures it)."""
    model = work_precision.load_model()
    assert {"paper-supercritical", "paper-subcritical", "band-demo"} <= set(model["scenes"])
    assert model["code"]["git_commit"] and model["code"]["sources_sha256"] and model["machine"]["loadavg_at_start"]
    for name, entry in model["scenes"].items():
        assert entry["signature_of"]["D1_D2"]["kind"] and entry["times"] and entry["reference"]["floor"] >= 0
        assert entry["paper"]["C_h"] > 0 and entry["spectral"]["C_t"] >= 0 and entry["spectral"]["space_error"]
        assert entry["cost"]["paper"] and entry["cost"]["spectral"]
        sc = with_overrides(load(SCENES / f"{name}.toml"), method="auto", tolerance=0.1)
        choice = work_precision.choose(sc, resolve(sc, force=True).coefficients)
        assert choice.chosen.feasible and choice.record["basis"]["scene"] in (name, "envelope")
