"""Cost of the 2D direct simulation: seconds per step, FFT share, and steps per unit time at equal accuracy.

For the exponential integrator of hydro2d and the plain RK4 reference of reference2d, on the paper's box
(Lx = Ly = 2/eps).  The step needed for a given accuracy is measured on a small grid (the error of a smooth run
is carried by the resolved long waves, so it does not depend on N); RK4 is in addition limited by its stability
bound 2.8 / max|lambda| over the band, which falls like N^-2 (the viscous and conductive rates at the largest K).
"""

from __future__ import annotations

import cProfile
import math
import pstats
import time

import numpy as np

from .hydro2d import ETDRK4, Hydro2D, Hydro2DParams
from .reference2d import Reference2D

__all__ = ["accuracy_steps", "cost_survey", "rk4_stable_dt", "seconds_per_step"]

RK4_STABILITY = 2.8  # extent of the RK4 stability region on the negative real and the imaginary axis


def _fft_seconds(stats: pstats.Stats) -> float:
    """Cumulative time of the outermost numpy.fft / scipy.fft calls in a profile."""

    def is_fft(key: tuple) -> bool:
        return "/fft/" in key[0] or "pocketfft" in key[2]

    total = 0.0
    for key, (_, _, _, cum, callers) in stats.stats.items():
        if is_fft(key) and not any(is_fft(c) for c in callers):
            total += cum
    return total


def seconds_per_step(params: Hydro2DParams, integrator: str = "etdrk4", steps: int = 3) -> tuple[float, float]:
    """(wall seconds per step, fraction of it in FFTs) of ``integrator`` ("etdrk4" or "rk4") at the step
    params.dt, from a smooth seed, after a warm-up (ETDRK4: one remap period, which fills its phase cache; RK4: one
    step); the FFT share comes from a profiled extra step."""
    md = Hydro2D(params)
    S = md.perturbed_state(1e-3, 3, seed=0)
    if integrator == "etdrk4":
        it = ETDRK4(md, S)

        def advance(k: int) -> None:  # k lattice steps (h0 = t_r / P <= dt)
            it.advance(it.t + k * it.h0)

    elif integrator == "rk4":
        ref = Reference2D(params)
        state = {"F": ref.from_fields(md.to_physical(S)), "s": 0.0}

        def advance(k: int) -> None:
            for _ in range(k):
                state["F"] = ref.rk4_step(state["F"], state["s"], md.dt)
                state["s"] += md.dt

    else:
        raise ValueError(f"integrator={integrator!r}: must be etdrk4 or rk4")
    advance(it.P if integrator == "etdrk4" else 1)
    t0 = time.perf_counter()
    advance(steps)
    per_step = (time.perf_counter() - t0) / steps
    prof = cProfile.Profile()
    prof.enable()
    t0 = time.perf_counter()
    advance(1)
    profiled = time.perf_counter() - t0
    prof.disable()
    return per_step, _fft_seconds(pstats.Stats(prof)) / profiled


def rk4_stable_dt(params: Hydro2DParams, samples: int = 5) -> float:
    """RK4 stability bound 2.8 / max|lambda| over the band and over frame times in [-t_r/2, t_r/2]."""
    md = Hydro2D(params)
    rate = max(
        float(np.abs(np.linalg.eigvals(md.band_blocks(s).reshape(-1, 4, 4))).max())
        for s in np.linspace(-md.t_r / 2, md.t_r / 2, samples)
    )
    return RK4_STABILITY / rate


def accuracy_steps(params: Hydro2DParams, t_end: float, tol: float, dts: tuple[float, ...]) -> dict:
    """Largest step of each integrator whose density error after t_end, relative to the disturbance, is below tol.

    Errors against ETDRK4 at min(dts)/8; each integrator's dt(tol) is the fourth-order extrapolation from its most
    accurate tested step (RK4 steps above its stability bound are skipped)."""
    md = Hydro2D(params)
    ref = Reference2D(params)
    S = md.perturbed_state(1e-3, 3, seed=0)
    fine = ETDRK4(md, S, dt=min(dts) / 8)
    fine.advance(t_end)
    want = md.to_physical(fine.S)[0]
    scale = float(np.abs(want - md.nu0).max())
    stable = rk4_stable_dt(params)
    out: dict = {"rk4_stable_dt": stable, "etdrk4": {}, "rk4": {}}
    for dt in dts:
        it = ETDRK4(md, S, dt=dt)
        it.advance(t_end)
        out["etdrk4"][dt] = float(np.abs(md.to_physical(it.S)[0] - want).max()) / scale
        if dt < stable:
            F, _ = ref.integrate(ref.from_fields(md.to_physical(S)), t_end, dt)
            out["rk4"][dt] = float(np.abs(ref.fields(F)[0] - want).max()) / scale
    for name in ("etdrk4", "rk4"):
        errs = out[name]
        if errs:
            dt = min(errs)
            out[f"{name}_dt_at_tol"] = dt * (tol / max(errs[dt], 1e-300)) ** 0.25
    return out


def cost_survey(
    sizes: tuple[int, ...] = (64, 128, 256),
    nu0: float = 0.2,
    eps: float = 0.01,
    steps: int = 3,
    tol: float = 1e-6,
    accuracy_grid: int = 32,
    accuracy_time: float = 400.0,
    accuracy_dts: tuple[float, ...] = (4.0, 2.0, 1.0, 0.5),
) -> dict:
    """Seconds per step and FFT share of both integrators at every size, and the steps per unit simulated time
    each needs for a density error tol after accuracy_time (measured on accuracy_grid^2; RK4 also capped by its
    stability bound at each size)."""
    acc = accuracy_steps(
        Hydro2DParams(nu0=nu0, eps=eps, theta0=1.0, Nx=accuracy_grid, Ny=accuracy_grid), accuracy_time, tol,
        accuracy_dts,
    )  # fmt: skip
    rows = []
    for N in sizes:
        base = dict(nu0=nu0, eps=eps, theta0=1.0, Nx=N, Ny=N)
        dt_etd = acc["etdrk4_dt_at_tol"]
        stable = rk4_stable_dt(Hydro2DParams(**base))
        dt_rk4 = min(acc.get("rk4_dt_at_tol", math.inf), 0.9 * stable)
        etd, etd_fft = seconds_per_step(Hydro2DParams(**base, dt=dt_etd), "etdrk4", steps)
        rk4, rk4_fft = seconds_per_step(Hydro2DParams(**base, dt=dt_rk4), "rk4", steps)
        rows.append(
            {
                "N": N,
                "etdrk4_seconds_per_step": etd,
                "etdrk4_fft_share": etd_fft,
                "etdrk4_dt": dt_etd,
                "etdrk4_steps_per_unit_time": 1.0 / dt_etd,
                "rk4_seconds_per_step": rk4,
                "rk4_fft_share": rk4_fft,
                "rk4_stable_dt": stable,
                "rk4_dt": dt_rk4,
                "rk4_steps_per_unit_time": 1.0 / dt_rk4,
                "speedup_at_equal_accuracy": (rk4 / dt_rk4) / (etd / dt_etd),
            }
        )
    return {"tol": tol, "accuracy": acc, "sizes": rows}
