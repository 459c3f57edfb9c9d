"""The long-box scenes: with coefficients derived at their box, the TDGL forms a band and saturates."""

from __future__ import annotations

import math

import pytest

from shearband.solver import landau, runner, scene
from tests.conftest import SCENES


def run(name: str, tmp_path) -> dict:
    sc = scene.load(SCENES / f"{name}.toml")
    return sc, runner.run_scene(sc, out=tmp_path / name, progress=False, figures=False)


@pytest.mark.parametrize("name", ["longbox-supercritical", "longbox-subcritical"])
def test_a_long_box_scene_records_its_box_and_where_its_coefficients_come_from(name, tmp_path):
    sc, s = run(name, tmp_path)
    L_c = landau.critical_box(sc.nu0, theta0=sc.theta0, eps=sc.eps)["L_c"]
    assert s["scene"]["L"] == pytest.approx(sc.L_over_Lc * L_c, rel=1e-12)
    assert sc.coeff_source == "derived"
    for key in ("sigma_c", "D", "beta_bar"):
        assert s["coefficients"]["sources"][key].startswith("solver/landau.py")
        assert f"L = {s['scene']['L']:.6g}" in s["coefficients"]["sources"][key]


def test_the_supercritical_long_box_forms_a_band_at_the_cubic_amplitude(tmp_path):
    sc, s = run("longbox-supercritical", tmp_path)
    c = s["coefficients"]
    assert c["sigma_c"] > 0 and c["beta_bar"] < 0 and sc.model == "cubic"
    assert s["status"] == "finished-steady"
    final = s["snapshots"][-1]["max_abs"]
    assert final > 10 * sc.initial.amplitude  # the band grew from small data
    assert final == pytest.approx(math.sqrt(-c["sigma_c"] / c["beta_bar"]), rel=1e-3)


def test_the_subcritical_long_box_forms_a_band_from_data_above_the_threshold(tmp_path):
    sc, s = run("longbox-subcritical", tmp_path)
    c = s["coefficients"]
    assert c["sigma_c"] < 0 < c["beta_bar"] and c["gamma_bar"] < 0 and sc.model == "quintic"
    b, g = c["beta_bar"], sc.eps * c["gamma_bar"]
    disc = math.sqrt(b * b - 4 * g * c["sigma_c"])
    threshold, band = math.sqrt((-b + disc) / (2 * g)), math.sqrt((-b - disc) / (2 * g))
    assert threshold < sc.initial.amplitude < band
    assert s["status"] == "finished-steady"
    assert s["snapshots"][-1]["max_abs"] == pytest.approx(band, rel=1e-3)
