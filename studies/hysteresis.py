"""Subcritical hysteresis below L_c (c3 > 0, c5 < 0): the TDGL's threshold and band against the full 1D hydrodynamics.

At a density with c3 > 0 and c5 < 0 (0.35108 < nu0 < 0.39511 in the critical box, generated/regimes.json) the
uniform states of the quintic TDGL, sigma + c3 R + c5 R^2 = 0 (Eq. (12); Eq. (17) rescaled), exist below L_c
(sigma < 0) down to the fold sigma = -c3^2 / (4 |c5|): the smaller R is unstable (the threshold), the larger
stable (the band). The cubic's only state, sqrt(-sigma / c3), is the unstable one.

The full hydrodynamics (hydro/hydro1d.py):

* :func:`branch`: its exact steady states by Newton's method with the amplitude as parameter and the box height
  as unknown (hydro/steady.newton with ``amplitude``), which passes the fold; the Jacobian says which are stable;
* :func:`threshold_point` (sweep command ``threshold``): in a box L < L_c, bisection on the initial amplitude a0
  of the slow eigenmode (phi_0 + a0 r e^{iky} + c.c.) for the smallest a0 whose disturbance grows. A trial is
  decided when |c_1(nu)| leaves the band between 0.3 times the lower Newton state and the mid-point of the two
  states, or else, once the fast transients have decayed (t >= t_decide, ``decide`` e-folds of the slowest
  decaying non-amplitude mode), by the sign of d|c_1(nu)|/dt: on the slow manifold it fixes the fate;
* :func:`landing` (sweep command ``landing``): from above the threshold to the end state (the implicit BDF2
  integration of the same discrete equations, hydro/steady.march), and the Newton state of the upper branch it
  converges to.
"""

from __future__ import annotations

import math
import time

import numpy as np

from shearband.hydro import steady
from shearband.hydro.hydro1d import Hydro1DParams, simulate
from shearband.rundir.errors import ParameterError
from shearband.solver import landau

from .bifurcation import EPS, THETA0, critical, exact_mode, finite_eps, hydro_model, relax, saturated, threshold

NU0 = 0.37
N_DEFAULT = 32
AMPLITUDES = tuple(round(0.0025 * j, 6) for j in range(2, 40))
"""Density amplitudes of the branch continuation (it stops where the band leaves nu < 0.7)."""


def branch(nu0: float = NU0, N: int = N_DEFAULT, amplitudes: tuple[float, ...] = AMPLITUDES,
           theta0: float = THETA0, eps: float = EPS) -> list[steady.Steady]:
    """Exact steady bands along their amplitude, from the exact onset (L = L_c_exact), until the continuation stops
    (the band's density reaches the validity limit nu = 0.7 of g(nu), Eq. (7))."""
    crit = critical(nu0, theta0, eps)
    out = []
    try:
        for st in steady.branch(hydro_model(nu0, crit["L_c_exact"], N, theta0, eps), amplitudes):
            out.append(st)
    except ParameterError:
        pass
    return out


def fold_index(states: list[steady.Steady]) -> int:
    """Index of the state with the smallest box: the fold between the lower (unstable) and upper branch."""
    return int(np.argmin([s.L for s in states]))


def state_at(states: list[steady.Steady], L: float, which: str) -> steady.Steady:
    """The lower (which = "lower") or upper steady band of the box L: Newton at L from the linear interpolation of the
    two branch states that bracket L on that side of the fold."""
    i = fold_index(states)
    side = states[: i + 1][::-1] if which == "lower" else states[i:]
    for a, b in zip(side, side[1:], strict=False):
        if (a.L - L) * (b.L - L) <= 0:
            f = (L - a.L) / (b.L - a.L)
            target = steady.box(a.model, L)
            st = steady.newton(target, a.state + f * (b.state - a.state))
            if not st.converged:
                raise ParameterError(f"Newton did not converge on the {which} branch at L = {L:g}")
            return st
    raise ParameterError(f"L = {L:g} is not on the computed {which} branch (L from {min(s.L for s in side):g}"
                         f" to {max(s.L for s in side):g})")  # fmt: skip


def tdgl(nu0: float, L: float, theta0: float = THETA0, eps: float = EPS) -> dict[str, float]:
    """The TDGL's states of the box L: the cubic threshold sqrt(-sigma/c3) and the quintic's threshold and band,
    with sigma_c, c3, c5 (eps -> 0, as the scenes integrate) and at the DNS's eps (suffix _fe: the exact growth
    rate and the finite-eps Stuart-Watson c3, c5, studies/bifurcation.finite_eps)."""
    co = landau.coefficients(nu0, theta0=theta0, eps=eps, L=L)
    s, c3, c5 = float(co["sigma_c"]), float(co["c3"]), float(co["c5"])
    sx = exact_mode(nu0, L, theta0, eps)[0]
    c3x, c5x = finite_eps(nu0, L, theta0, eps)
    return {
        "sigma_c": s, "sigma_exact": sx, "c3_L": c3, "c5_L": c5, "c3_fe": c3x, "c5_fe": c5x,
        "gap_ok": bool(co["gap_ok"]),
        "cubic_threshold": threshold(s, c3), "quintic_threshold": threshold(s, c3, c5),
        "quintic_band": saturated(s, c3, c5),
        "cubic_threshold_fe": threshold(sx, c3x), "quintic_threshold_fe": threshold(sx, c3x, c5x),
        "quintic_band_fe": saturated(sx, c3x, c5x),
    }  # fmt: skip


class _Decided(Exception):
    def __init__(self, grows: bool, t: float, how: str) -> None:
        super().__init__(how)
        self.grows, self.t, self.how = grows, t, how


def trial(nu0: float, L: float, N: int, a0: float, low: float, high: float, t_decide: float, t_max: float,
          tol: float, theta0: float = THETA0, eps: float = EPS, outputs: int = 40) -> dict[str, object]:
    """One run of hydro1d from the slow eigenmode of amplitude a0: does the disturbance grow? (see the module doc)."""
    params = Hydro1DParams(nu0=nu0, eps=eps, theta0=theta0, L=L, N=N, stepper="etdrk4", amplitude=a0, tol=tol,
                           t_end=t_max, output_every=t_decide / outputs)  # fmt: skip
    last: list[float] = []

    def hook(t: float, c: np.ndarray) -> None:
        a = float(abs(c[0, 1]))
        if t > 0 and a > high:
            raise _Decided(True, t, "level")
        if t > 0 and a < low:
            raise _Decided(False, t, "level")
        if t >= t_decide and last:
            raise _Decided(a > last[-1], t, "slope")
        last.append(a)

    t0 = time.perf_counter()
    try:
        simulate(params, progress=hook)
    except _Decided as d:
        return {"a0": a0, "grows": d.grows, "t": d.t, "how": d.how, "wall_s": time.perf_counter() - t0}
    raise ParameterError(f"trial a0 = {a0:g} undecided at t = {t_max:g}")


def threshold_point(params: dict) -> dict[str, object]:
    """Sweep command ``threshold``: nu0, L_over_Lc (< 1), N, bisections, decide, tol, theta0, eps.

    The DNS threshold amplitude by bisection (the bracket starts at 0.5 and 1.5 times the lower Newton state, or
    0.9 of the decision level if lower, and both ends are run), the lower and upper Newton states of the box,
    and the TDGL's thresholds and band."""
    p = {"theta0": THETA0, "eps": EPS, "N": N_DEFAULT, "bisections": 6, "decide": 12.0, "tol": 1e-5, **params}
    nu0, theta0, eps, N = float(p["nu0"]), float(p["theta0"]), float(p["eps"]), int(p["N"])
    crit = critical(nu0, theta0, eps)
    L = float(p["L_over_Lc"]) * crit["L_c"]
    states = branch(nu0, N, theta0=theta0, eps=eps)
    lower, upper = state_at(states, L, "lower"), state_at(states, L, "upper")
    a_lo, a_up = abs(lower.coeffs[0, 1]), abs(upper.coeffs[0, 1])
    stab_lo, stab_up = steady.stability(lower), steady.stability(upper)
    fast = abs(stab_lo["leading_rate"])
    t_decide = float(p["decide"]) / fast
    t_max = 50 * t_decide
    low, high = 0.3 * a_lo, 0.5 * (a_lo + a_up)
    lo, hi = 0.5 * a_lo, min(1.5 * a_lo, 0.9 * high)
    run = [trial(nu0, L, N, a, low, high, t_decide, t_max, float(p["tol"]), theta0, eps) for a in (lo, hi)]
    if run[0]["grows"] or not run[1]["grows"]:
        raise ParameterError(f"the bracket [{lo:g}, {hi:g}] does not contain the threshold: {run}")
    for _ in range(int(p["bisections"])):
        mid = 0.5 * (lo + hi)
        r = trial(nu0, L, N, mid, low, high, t_decide, t_max, float(p["tol"]), theta0, eps)
        run.append(r)
        lo, hi = (lo, mid) if r["grows"] else (mid, hi)
    pred = tdgl(nu0, L, theta0, eps)
    out: dict[str, object] = {
        "L": L, "threshold": 0.5 * (lo + hi), "threshold_lo": lo, "threshold_hi": hi,
        "newton_lower": a_lo, "newton_upper": a_up,
        "lower_stable": stab_lo["stable"], "upper_stable": stab_up["stable"],
        "lower_amplitude_rate": float(stab_lo["amplitude_rate"].real / eps**2),
        "upper_amplitude_rate": float(stab_up["amplitude_rate"].real / eps**2),
        "t_decide": t_decide, "trials": len(run), "trials_by_slope": sum(r["how"] == "slope" for r in run),
        "wall_trials_s": sum(r["wall_s"] for r in run), "fold_L_over_Lc": states[fold_index(states)].L / crit["L_c"],
        "fold_amplitude": abs(states[fold_index(states)].coeffs[0, 1]), **pred,
    }  # fmt: skip
    out["trial_log"] = "; ".join(f"{r['a0']:.6g}:{'grow' if r['grows'] else 'decay'}@{r['t']:.3g}({r['how']})"
                                 for r in run)  # fmt: skip
    return out


def landing(params: dict) -> dict[str, object]:
    """Sweep command ``landing``: nu0, L_over_Lc, N, amplitude (initial slow-eigenmode amplitude, above the
    threshold), integrator, dt, t_end, tol, settle: the time integration's end state against the upper Newton band.

    Default integrator "bdf2" (hydro/steady.march): about the upper band (theta down to ~0.2) hydro1d's ETDRK4 is
    stable only with steps ~25 (studies/results/bifurcation.json, "etdrk4_stability")."""
    p = {"theta0": THETA0, "eps": EPS, "N": N_DEFAULT, "integrator": "bdf2", "dt": 1e6, "t_end": 4e9, "tol": 1e-6,
         "settle": 1e-6, **params}  # fmt: skip
    nu0, theta0, eps, N = float(p["nu0"]), float(p["theta0"]), float(p["eps"]), int(p["N"])
    L = float(p["L_over_Lc"]) * critical(nu0, theta0, eps)["L_c"]
    states = branch(nu0, N, theta0=theta0, eps=eps)
    upper = state_at(states, L, "upper")
    md = upper.model
    _, v, _ = md.slow_eigenmode(1)
    S0 = md.base_state() + md.mode_state(float(p["amplitude"]) * v, 1)
    out = relax(upper, S0, nu0, theta0, eps, integrator=str(p["integrator"]), tol=float(p["tol"]),
                t_end=float(p["t_end"]), settle=float(p["settle"]), dt=float(p["dt"]))  # fmt: skip
    return {**out, **tdgl(nu0, L, theta0, eps), "newton_lower": abs(state_at(states, L, "lower").coeffs[0, 1])}


def branch_table(nu0: float = NU0, N: int = N_DEFAULT, theta0: float = THETA0, eps: float = EPS) -> list[dict]:
    """The exact branch as rows: L/L_c, amplitude, projection, stability, extremes; and the TDGL at the same boxes."""
    crit = critical(nu0, theta0, eps)
    rows = []
    for st in branch(nu0, N, theta0=theta0, eps=eps):
        stab = steady.stability(st)
        ph = st.model.to_physical(st.state)
        _, _, left = exact_mode(nu0, st.L, theta0, eps)
        rows.append({
            "L_over_Lc": st.L / crit["L_c"], "amplitude": abs(st.coeffs[0, 1]),
            "projected": abs(left @ st.coeffs[:, 1]),
            "stable": stab["stable"], "amplitude_rate": float(stab["amplitude_rate"].real / eps**2),
            "nu_max": float(ph[0].max()), "theta_min": float(ph[3].min()), "newton_iterations": st.iterations,
        })  # fmt: skip
    return rows


def tdgl_curves(nu0: float = NU0, ratios: np.ndarray | None = None, theta0: float = THETA0,
                eps: float = EPS) -> list[dict]:
    """The TDGL's states on a grid of L/L_c (default 0.90 ... 1.06)."""
    crit = critical(nu0, theta0, eps)
    ratios = np.linspace(0.90, 1.06, 81) if ratios is None else ratios
    return [{"L_over_Lc": float(r), **tdgl(nu0, float(r) * crit["L_c"], theta0, eps)} for r in ratios]


def fold(nu0: float = NU0, theta0: float = THETA0, eps: float = EPS) -> dict[str, float]:
    """The quintic TDGL's fold (sigma_c = -c3^2 / (4 c5) with the box's coefficients): L/L_c and |A| there."""
    from scipy.optimize import brentq

    crit = critical(nu0, theta0, eps)

    def g(r: float) -> float:
        co = landau.coefficients(nu0, theta0=theta0, eps=eps, L=r * crit["L_c"])
        return co["c3"] ** 2 - 4 * co["c5"] * co["sigma_c"]

    r = float(brentq(g, 0.7, 1.0, xtol=1e-10))
    co = landau.coefficients(nu0, theta0=theta0, eps=eps, L=r * crit["L_c"])
    return {"L_over_Lc": r, "amplitude": math.sqrt(-co["c3"] / (2 * co["c5"]))}
