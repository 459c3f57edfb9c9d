"""Scene files: validation refusals with reasons, --set parsing, seeded initial data."""

import numpy as np
import pytest

from shearband.solver import initial
from shearband.solver.scene import SETTABLE, SceneError, from_dict, load, parse_sets
from tests.conftest import SCENES, TDGL_SCENES

SCENE_FILES = TDGL_SCENES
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
            d.setdefault(table, {})[name] = value
    return d


def test_the_paper_scenes_and_the_band_demo_exist():
    assert {p.stem for p in SCENE_FILES} >= {"paper-supercritical", "paper-subcritical", "band-demo"}


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: p.stem)
def test_scene_files_validate(path):
    s = load(path)
    assert 4 <= s.n <= 4096 and s.dtau > 0 and all(t <= s.tau_end for t in s.snapshots)


def test_paper_scenes_are_the_papers():
    sup, sub = load(SCENES / "paper-supercritical.toml"), load(SCENES / "paper-subcritical.toml")
    assert (sup.model, sup.nu0, sub.model, sub.nu0) == ("cubic", 0.20, "quintic", 0.26)
    assert sup.coeff_source == sub.coeff_source == "derived"
    for s in (sup, sub):
        assert (s.n, s.dtau, s.eps, s.snapshots, s.method) == (100, 1e-4, 0.01, (0.70, 1.15, 1.35), "paper")
        assert s.extent == 2.0 and s.spacing == 0.02


@pytest.mark.parametrize(
    "changes,match",
    [
        ({"scene__colour": "red"}, "unknown key scene.colour"),
        ({"grid__n": 3}, r"grid.n = 3 is out of range"),
        ({"grid__n": 16.0}, "wrong type"),
        ({"time__dtau": -1e-4}, "time.dtau"),
        ({"time__snapshots": [0.008, 0.002]}, "increasing"),
        ({"time__snapshots": [0.005, 0.02]}, "tau_end"),
        ({"time__snapshots": list(np.linspace(0.0001, 0.01, 201))}, "at most 200"),
        ({"time__method": "euler"}, "time.method"),
        ({"time__method": "auto"}, "tolerance"),
        ({"time__check_every": float("nan")}, "check_every"),
        ({"physics__nu0": 0.75}, "nu0 < 0.7"),
        ({"physics__L": -3.0}, "physics.L"),
        ({"scene__model": "septic"}, "scene.model"),
        ({"scene__name": ".."}, "plain file name"),
        ({"scene__name": "a/b"}, "plain file name"),
        ({"scene__name": ""}, "plain file name"),
        ({"initial__kind": "gaussian"}, "initial.kind"),
        ({"initial__kind": "file"}, "initial.path"),
        ({"initial__max_wavenumber": 8}, r"m < n/2"),
        ({"initial__amplitude": 0.0}, "initial.amplitude"),
        ({"coefficients__D": -1.0}, "diffusion"),
        ({"coefficients__D1": "computed"}, "coefficients.D1"),
        ({"coefficients__source": "guess"}, "coefficients.source"),
        ({"coefficients__beta_bar": None}, "needs coefficients.beta_bar"),
        ({"coefficients__c3": 1.0}, "name one number"),
        ({"figures__times": [0.3]}, "figures.times"),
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


def test_set_accepts_exactly_the_settable_keys():
    assert parse_sets(["grid.n=32", "coefficients.D1=derived", "initial.kind=uniform", "time.dtau=2e-4",
                       "time.method=spectral", "coefficients.c3=3.5"]) == {  # fmt: skip
        "grid.n": 32,
        "coefficients.D1": "derived",
        "initial.kind": "uniform",
        "time.dtau": 2e-4,
        "time.method": "spectral",
        "coefficients.c3": 3.5,
    }
    for bad, match in [("grid.m=3", "not a settable key"), ("grid.n=abc", "integer"), ("time.dtau", "KEY=VALUE"),
                       ("coefficients.D=derived", "number"), ("time.dtau=nan", "finite"),
                       ("time.tau_end=inf", "finite"), ("time.snapshots=0.1,x", "comma-separated")]:  # fmt: skip
        with pytest.raises(SceneError, match=match):
            parse_sets([bad])
    assert {"time.method", "time.tolerance", "coefficients.c3", "coefficients.c5"} <= set(SETTABLE)
    assert parse_sets(["time.snapshots=0.1, 0.2", "time.tau_end=1"])["time.snapshots"] == [0.1, 0.2]
    assert parse_sets(["time.snapshots="])["time.snapshots"] == []


def test_set_of_one_coefficient_convention_replaces_the_other():
    s = from_dict(doc(), {"coefficients.c3": 250.0})
    assert "beta_bar" not in s.coeff_values and s.coeff_values["c3"] == 250.0
    back = from_dict(doc(coefficients__beta_bar=None, coefficients__c3=250.0), {"coefficients.beta_bar": -2.0})
    assert "c3" not in back.coeff_values and back.coeff_values["beta_bar"] == -2.0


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


def test_random_sines_on_a_long_box_are_periodic_in_it():
    s = from_dict(doc(grid__n=32, physics__L=3000.0))
    assert s.extent == pytest.approx(30.0) and s.spacing == pytest.approx(30.0 / 32)
    a = initial.initial_field(s.initial, 32, 2, s.extent)
    z = initial.grid_coordinates(32, s.extent)
    assert z[0] == pytest.approx(-15.0) and z[-1] + s.spacing == pytest.approx(15.0)
    k = 2 * np.pi / s.extent
    mx, mz, _ = initial.draw_modes(s.initial, 2)[0]
    assert np.allclose(np.sin(k * (mx * z[:, None] + mz * z[None, :])), np.sin(k * (mx * (z[:, None] + 30.0)
                       + mz * z[None, :])))  # fmt: skip
    assert np.max(np.abs(a)) <= s.initial.amplitude
