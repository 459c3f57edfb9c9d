"""The run's 2D -> 1D switch (solver/runner.py): recorded, irreversible, and within its stated tolerance."""

import json

import numpy as np
import pytest

from shearband.bench.accuracy import shortened_scene
from shearband.solver import output, runner
from shearband.solver.closure import AdiabaticClosure, HybridClosure
from shearband.solver.scene import InitialSpec

TOL = 1e-4
LAYERED = InitialSpec(seed=3, modes=6, max_wavenumber=2, amplitude=0.01)  # oblique sines and one layering sine


def run(scene, tmp_path, label, tol, closure):
    s = runner.run_scene(scene, out=tmp_path / label, figures=False, switch_tol=tol, closure=closure)
    return s, output.read_snapshot(tmp_path / label, s["snapshots"][-1])["A"]


@pytest.mark.parametrize("name", ["paper-supercritical", "paper-subcritical"])
def test_switch_changes_the_final_profile_by_less_than_its_tolerance(name, tmp_path):
    # zero_tol = 0: both runs go on to tau_end; the adiabatic closure damps the oblique sines within tau ~ 0.1
    sc = shortened_scene(name, n=16, dtau=2e-3, tau_end=0.3, zero_tol=0.0, method="spectral", initial=LAYERED)
    closure = AdiabaticClosure.derived(sc.nu0, sc.theta0, sc.eps)
    s2, A2 = run(sc, tmp_path, "2d", None, closure)
    s1, A1 = run(sc, tmp_path, "switch", TOL, closure)
    red = s1["model_reduction"]
    assert red["switched"] and red["switch_tol"] == TOL and red["variant_after"].endswith("1D")
    assert 0 < red["tau"] < 0.3 and red["xi_coupling_bound"] <= TOL
    assert not s2["model_reduction"]["switched"]
    assert s1["tau_final"] == pytest.approx(0.3) and s2["tau_final"] == pytest.approx(0.3)
    assert A1.shape == A2.shape == (16, 16)
    assert np.linalg.norm(A1 - A2) < TOL * np.linalg.norm(A2)
    on_disk = json.loads((tmp_path / "switch" / "summary.json").read_text())["model_reduction"]
    assert on_disk["switched"] and on_disk["tau"] == red["tau"] and on_disk["step"] == red["step"]
    assert np.ptp(A1.real, axis=0).max() == 0.0


def test_no_switch_while_the_xi_structure_persists(tmp_path):
    """H1-H3: D1 vanishes by tau ~ 0.05, the oblique sines decay no faster than the layering one."""
    sc = shortened_scene("paper-supercritical", n=16, dtau=2e-3, tau_end=0.2, method="spectral", initial=LAYERED)
    s, _ = run(sc, tmp_path, "h", 1e-2, HybridClosure.derived(sc.nu0, sc.theta0, sc.eps))
    assert s["model_reduction"]["enabled"] and not s["model_reduction"]["switched"]


def test_no_switch_while_d1_stays_on(tmp_path):
    """band-demo has a constant D1 = 0.6: the xi-coupling never decays, the run stays 2D."""
    sc = shortened_scene("band-demo", n=16, dtau=1e-3, tau_end=0.3)
    s = runner.run_scene(sc, out=tmp_path / "b", figures=False, switch_tol=1e-2)
    assert s["model_reduction"]["enabled"] and not s["model_reduction"]["switched"]


def test_one_dimensional_scenes_have_nothing_to_switch(tmp_path):
    sc = shortened_scene("paper-supercritical", n=32, dtau=1e-3, tau_end=0.1, dim=1)
    s = runner.run_scene(sc, out=tmp_path / "r", figures=False)
    assert not s["model_reduction"]["enabled"] and not s["model_reduction"]["switched"]
