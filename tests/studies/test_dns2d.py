"""The DNS study's pieces against independent code: the DNS initial density is the TDGL's random-sine field
(solver/initial.py) times the critical mode's carrier 2 cos(q_c zeta); the study's linear sheared-mode theory
(generated/model.py's operator, Magnus steps) follows a small-amplitude DNS; the layering rate is the derivation's
sigma_c."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shearband.hydro import runner
from shearband.hydro.hydro2d import Hydro2D
from shearband.hydro.scene import from_dict, initial_state, params
from shearband.solver.initial import initial_field
from shearband.solver.scene import InitialSpec as TdglInitial
from shearband.studies import dns2d

DOC = {
    "scene": {"name": "t"},
    "physics": {"nu0": 0.2, "eps": 0.05},
    "grid": {"nx": 32, "ny": 32},
    "time": {"tau_end": 0.2, "check_every": 0.005},
    "initial": {"amplitude": 1e-6, "seed": 11, "modes": 5, "max_wavenumber": 3, "field": "density"},
}


@pytest.mark.parametrize("field", ["density", "eigen"])
def test_the_dns_initial_density_is_the_tdgl_initial_field(field):
    doc = {**DOC, "initial": {**DOC["initial"], "field": field, "amplitude": 1e-3}}
    sc = from_dict(doc)
    md = Hydro2D(params(sc))
    S, rec = initial_state(sc, md)
    nu = md.to_lab(S, 0.0)[0]
    ini = sc.initial
    A = initial_field(TdglInitial(kind="random-sines", amplitude=ini.amplitude, seed=ini.seed, modes=ini.modes,
                                  max_wavenumber=ini.max_wavenumber), 32, 2, extent=2.0)  # fmt: skip
    carrier = 2.0 * np.cos(np.pi * md.eps * md.y)[:, None]  # the critical mode q_c = pi of the box [-1, 1)^2
    np.testing.assert_allclose(nu - 0.2, A.real.T * carrier, rtol=0, atol=1e-16)  # A[i, j] at (xi_i, zeta_j)
    assert len(rec["drawn"]) == 5


def test_linear_sheared_mode_theory_follows_a_small_dns(tmp_path, monkeypatch):
    """Five eigen-seeded oblique and layering sines at density amplitude 1e-6 (linear): the study's x-variance
    from generated/model.py's operator matches the DNS's through the transient and 3 decades of decay."""
    path = tmp_path / "lin.toml"
    path.write_text(
        '[scene]\nname = "lin"\n[physics]\nnu0 = 0.2\neps = 0.05\n[grid]\nnx = 32\nny = 32\n'
        "[time]\ntau_end = 0.15\ncheck_every = 0.005\n"
        '[initial]\namplitude = 1e-6\nseed = 11\nmodes = 5\nmax_wavenumber = 3\nfield = "eigen"\n'
    )
    monkeypatch.setattr(dns2d, "scene_path", lambda name: path)
    s = runner.run_scene(dns2d.load(path), out=tmp_path / "run", figures=False)
    ser = runner.read_series(tmp_path / "run")
    md, seeds = dns2d.seeded_modes("lin")
    t, xv = dns2d.sheared_x_variance(md, seeds, s["t_final"], h=0.2)
    lin = np.interp(ser["t"], t, xv)
    keep = ser["xvar_mean"] > 1e-6 * ser["xvar_mean"][0]
    assert keep.sum() > 10 and ser["xvar_mean"][keep].min() < 1e-2 * ser["xvar_mean"].max()
    np.testing.assert_allclose(ser["xvar_mean"][keep], lin[keep], rtol=2e-3)


def test_the_layering_rate_is_the_derivations_sigma_c():
    """docs/derivation-notes.md: the exact 4x4 operator at eps = 0.01 gives sigma_c = -9.4149 at nu0 = 0.20."""
    md = Hydro2D(params(from_dict({**DOC, "physics": {"nu0": 0.2, "eps": 0.01}})))
    assert dns2d.layering_rate(md, 1) == pytest.approx(-9.4149, abs=5e-4)
    assert math.isclose(dns2d.layering_rate(md, 2), dns2d.layering_rate(md, 2)) and dns2d.layering_rate(md, 2) < -9.42


def test_the_tdgl_to_density_mapping_of_the_comparison_gives_the_dns_initial_field():
    """nu - nu0 = 2 eps^(1/2) Re(A-bar e^{i q_c zeta}) applied to the TDGL's initial A-bar (rescaled amplitude 0.01)
    is the DNS's initial density built from the same seed, scaled by the ratio of the density amplitudes."""
    from shearband.studies.dns2d_tdgl import tdgl_density, x_variance

    sc = from_dict({**DOC, "physics": {"nu0": 0.2, "eps": 0.01}, "initial": {**DOC["initial"], "field": "eigen"}})
    md = Hydro2D(params(sc))
    S, _ = initial_state(sc, md)
    dns = md.to_lab(S, 0.0)[0] - 0.2  # (y_j, x_i)
    ini = sc.initial
    A = initial_field(TdglInitial(kind="random-sines", amplitude=0.01, seed=ini.seed, modes=ini.modes,
                                  max_wavenumber=ini.max_wavenumber), 32, 2)  # fmt: skip
    z = -1.0 + 2.0 * np.arange(32) / 32
    tdgl = tdgl_density(A, z, 0.01, np.pi) * (ini.amplitude / (0.1 * 0.01))  # (xi_i, zeta_j)
    np.testing.assert_allclose(tdgl.T, dns, rtol=0, atol=1e-16)
    assert x_variance(tdgl) == pytest.approx(float(np.mean(np.var(dns, axis=1))), rel=1e-9)
