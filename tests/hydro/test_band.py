"""The saturated 1D band of hydro/band.py: a steady solution of Eqs. (1)-(6) with d_x = 0, not phi_0, and steady in
both direct simulations (hydro1d's time stepping and hydro2d's, where it also stays independent of x)."""

from __future__ import annotations

import numpy as np
import pytest

from shearband.hydro.band import steady_band
from shearband.hydro.hydro1d import Hydro1DParams, simulate
from shearband.hydro.hydro2d import ETDRK4, Hydro2D, Hydro2DParams
from shearband.rundir.errors import ParameterError

L_C = 3438.67  # the critical box height at nu0 = 0.5, theta0 = 1, eps = 0.01 (sigma of the m = 1 mode crosses 0)


@pytest.fixture(scope="module")
def band():
    return steady_band(0.5, 0.01, 1.05 * L_C, theta0=1.0, N=32, amplitude=0.05)


def test_the_band_is_a_nontrivial_steady_state_with_the_mean_density_kept(band):
    f, rec = band
    assert rec["slow_eigenvalue"][0] > 0  # the layering mode is unstable in this box
    assert 0.05 < rec["profile_amplitude"] < 0.2 and rec["residual"] < 1e-15
    assert f[0].mean() == pytest.approx(0.5, abs=1e-15)
    assert np.abs(f[2]).max() == 0.0  # w = 0 in a steady 1D state (nu w uniform, zero mean momentum)
    np.testing.assert_allclose(f[0], f[0][::-1][np.r_[-1, 0:31]], atol=1e-13)  # even about y = 0
    assert rec["top_third_share"] < 1e-5  # resolved on 32 points


def test_the_band_stays_put_under_time_stepping(band):
    f, rec = band
    p = Hydro1DParams(nu0=0.5, eps=0.01, e=rec["e"], L=1.05 * L_C, N=32, initial=f, amplitude=0.0, t_end=2e4,
                      output_every=1e4, stepper="etdrk4", store_fields=True)  # fmt: skip
    res = simulate(p)
    assert np.abs(res.fields[-1] - f).max() < 1e-9 * rec["profile_amplitude"]


def test_a_2d_run_from_the_band_stays_independent_of_x_and_steady(band):
    f, rec = band
    md = Hydro2D(Hydro2DParams(nu0=0.5, eps=0.01, e=rec["e"], Lx=1.05 * L_C, Ly=1.05 * L_C, Nx=8, Ny=32, dt=20.0))
    c = np.fft.rfft(f, axis=-1) / 32 * np.where(np.arange(17) % 2 == 0, 1.0, -1.0)
    S = md.base_state()
    for n in range(1, md.My + 1):
        S[:, md.My + n, 0], S[:, md.My - n, 0] = c[:, n], np.conj(c[:, n])
    S[1:, md.My, 0] = c[1:, 0].real
    it = ETDRK4(md, S)
    it.advance(1000.0)
    assert it.remaps == 10
    assert np.abs(it.S[:, :, 1:]).max() < 1e-16
    assert np.abs(md.density_profile(it.S) - f[0]).max() < 1e-9 * rec["profile_amplitude"]


def test_no_band_below_the_critical_box_is_refused_with_one_line():
    with pytest.raises(ParameterError, match="Newton found no band") as exc:
        steady_band(0.5, 0.01, 0.9 * L_C, theta0=1.0, N=16, amplitude=0.05)
    assert "\n" not in str(exc.value)
