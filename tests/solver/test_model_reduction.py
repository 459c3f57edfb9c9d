"""The run's 2D -> 1D switch (solver/runner.py): recorded, irreversible, and within its stated tolerance."""

import json

import numpy as np
import pytest

from shearband.bench.accuracy import shortened_scene
from shearband.solver import output, runner

TOL = 1e-4  # larger than the default, so that the shortened runs switch early


def run(scene, tmp_path, label, tol):
    s = runner.run_scene(scene, out=tmp_path / label, figures=False, switch_tol=tol)
    return s, output.read_snapshot(tmp_path / label, s["snapshots"][-1])["A"]


@pytest.mark.parametrize("name", ["paper-supercritical", "paper-subcritical"])
def test_switch_changes_the_paper_scenes_final_profile_by_less_than_its_tolerance(name, tmp_path):
    # zero_tol = 0: both runs go on to tau_end (the switched run's xi-mean would reach zero_tol earlier)
    sc = shortened_scene(name, n=32, dtau=1e-3, tau_end=1.0, zero_tol=0.0)
    s2, A2 = run(sc, tmp_path, "2d", None)
    s1, A1 = run(sc, tmp_path, "switch", TOL)
    red = s1["model_reduction"]
    assert red["switched"] and red["switch_tol"] == TOL and red["variant_after"].endswith("1d")
    assert 0 < red["tau"] < 1.0 and red["step"] == round(red["tau"] / 1e-3)
    assert red["xi_variation"] <= TOL * red["a_scale"] and red["xi_coupling_bound"] <= TOL
    assert not s2["model_reduction"]["switched"]
    assert s1["tau_final"] == pytest.approx(1.0) and s2["tau_final"] == pytest.approx(1.0)
    assert A1.shape == A2.shape == (32, 32)
    allowed = TOL * red["a_scale"]
    assert np.max(np.abs(A1 - A2)) < allowed
    assert np.max(np.abs(np.abs(A1).mean(axis=0) - np.abs(A2).mean(axis=0))) < allowed
    # recorded in summary.json, and the field after the switch does not depend on xi
    on_disk = json.loads((tmp_path / "switch" / "summary.json").read_text())["model_reduction"]
    assert on_disk["switched"] and on_disk["tau"] == red["tau"] and on_disk["step"] == red["step"]
    assert np.ptp(A1.real, axis=0).max() == 0.0


def test_no_switch_while_d1_stays_on(tmp_path):
    """band-demo has a constant D1 = 0.6: the xi-coupling never decays, the run stays 2D."""
    sc = shortened_scene("band-demo", n=16, dtau=1e-3, tau_end=0.3)
    s = runner.run_scene(sc, out=tmp_path / "b", figures=False, switch_tol=1e-2)
    assert s["model_reduction"]["enabled"] and not s["model_reduction"]["switched"]


def test_one_dimensional_scenes_have_nothing_to_switch(tmp_path):
    sc = shortened_scene("paper-supercritical", n=32, dtau=1e-3, tau_end=0.1, dim=1)
    s = runner.run_scene(sc, out=tmp_path / "r", figures=False)
    assert not s["model_reduction"]["enabled"] and not s["model_reduction"]["switched"]
