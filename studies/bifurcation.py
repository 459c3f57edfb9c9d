"""Supercritical bifurcation diagrams: the TDGL's saturated band against the full 1D hydrodynamics (Eqs. (1)-(6)).

The TDGL of the box's critical harmonic (Eqs. (10)-(12); Eqs. (16)-(17) in the rescaled amplitude) has the
uniform steady states |A|^2 = R with sigma + c3 R (+ c5 R^2) = 0. "DNS" is hydro/hydro1d.py in a box of
height L: its exact steady states by Newton's method (hydro/steady.py; the fixed points of its ETDRK4 time
integration, which converges to them: :func:`saturation`), and A is the density Fourier coefficient
c_1(nu) of the box's longest harmonic (the contract: the slow eigenvector has density component 1).

Predictions compared (all in units of tau, density amplitude):

    cubic_L      sqrt(-sigma_c / c3(L))          sigma_c, c3 of the box L (solver/landau.coefficients), as the
                                                 derived scenes integrate Eq. (16)
    cubic_Lc     sqrt(-sigma_c / c3(L_c))        c3 frozen at the critical box (the classical expansion about onset)
    quintic_L    stable root of sigma_c + c3 R + c5 R^2 (coefficients of the box L), Eq. (17)
    cubic_fe,    the same amplitude equations at the DNS's own eps = 0.01: sigma the exact growth rate of the box's
    quintic_fe   harmonic (the eigenvalue of the exact 4 x 4 operator, generated/model.operator) and c3, c5 the
                 finite-eps Stuart-Watson coefficients (solver/landau.hierarchy) instead of their eps -> 0 limits

sigma_c, c3 and c5 are eps -> 0 limits. At eps = 0.01 the exact growth rate exceeds sigma_c by ~1e-6 (the exact
critical box is 2e-4-5e-4 shorter than L_c), which near onset dominates the error of the *_L predictions (relative
error ~ -delta sigma / (2 sigma), growing like 1 / (L/L_c - 1)), and c3(eps) differs from its limit by ~5e-4
(relative). The *_fe predictions isolate the truncation of the amplitude equation: the cubic's error grows like
(L/L_c - 1), the quintic's like (L/L_c - 1)^2 against the slow-mode amplitude l.c_1 (``dns_projected``, the
amplitude the expansion defines: l.phi_mn = 0 on the first harmonic); the density coefficient differs from it at
O(|A|^3) (the slaved phi_21 term), a first-order term with a small coefficient.

Sweep commands (studies/tasks.py): ``steady`` (:func:`steady_point`), ``saturation`` (:func:`saturation`).
studies/bifurcation_figures.py reads their tables, fits the error exponents, runs the c3 check
(:func:`c3_check`) and writes studies/results/bifurcation.json and the figures.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from functools import cache

import numpy as np

from shearband.generated import model as generated_model
from shearband.hydro import steady
from shearband.hydro.hydro1d import Hydro1D, Hydro1DParams, simulate
from shearband.rundir.errors import ParameterError
from shearband.solver import landau

EPS = 0.01
THETA0 = 1.0
N_DEFAULT = 48
STEP = 0.005
"""Amplitude step of the branch continuation (density amplitude)."""
DENSITIES = (0.40, 0.45, 0.50)
SWEEPS = {nu: f"bifurcation-nu{round(100 * nu):03d}" for nu in DENSITIES}
PREDICTIONS = ("cubic_L", "cubic_Lc", "quintic_L", "cubic_fe", "quintic_fe")


# --- the linear problem and the critical box ------------------------------------------------------------
def exact_mode(nu0: float, L: float, theta0: float = THETA0, eps: float = EPS) -> tuple[float, np.ndarray, np.ndarray]:
    """(sigma, r, l) of the box's harmonic m = 1 at finite eps: the top slow eigenvalue of the exact 4 x 4
    operator L(k = 2 pi / L) over eps^2 (units of tau), its eigenvector (r[0] = 1) and left eigenvector (l.r = 1)."""
    th, e = landau.resolve(nu0, theta0, None, eps)
    op = np.array(generated_model.operator(nu0, e, th, eps, 0.0, 2 * math.pi / L), dtype=complex)
    lam, V = np.linalg.eig(op)
    W = np.linalg.inv(V)
    slow = np.argsort(np.abs(lam), kind="stable")[:2]
    i = slow[np.argmax(lam[slow].real)]
    r = V[:, i] / V[0, i]
    left = W[i] * V[0, i]
    return float(lam[i].real / eps**2), r, left / (left @ r)


def _root(f: Callable[[float], float], a: float, b: float) -> float:
    from scipy.optimize import brentq

    return float(brentq(f, a, b, xtol=1e-14 * b, rtol=1e-15))


@cache
def critical(nu0: float, theta0: float = THETA0, eps: float = EPS) -> dict[str, float]:
    """L_c and c3, c5 there (solver/landau.critical_box, eps -> 0), and the exact critical box L_c_exact where the
    exact growth rate at this eps vanishes, with the finite-eps Stuart-Watson c3, c5 there (landau.hierarchy)."""
    cb = landau.critical_box(nu0, theta0=theta0, eps=eps)
    L_c = float(cb["L_c"])
    L_x = _root(lambda L: exact_mode(nu0, L, theta0, eps)[0], 0.99 * L_c, 1.01 * L_c)
    th, _ = landau.resolve(nu0, theta0, None, eps)
    q = 2 * math.pi / (eps * L_x)
    h = landau.hierarchy(np.array([nu0]), np.array([th]), np.array([q]), np.array([eps]))
    (lim,) = landau.landau_limits([nu0], [th], [q])
    return {
        "L_c": L_c, "c3": float(cb["c3"]), "c5": float(cb["c5"]), "D": float(cb["D"]),
        "L_c_exact": L_x, "L_c_exact_over_L_c": L_x / L_c,
        "c3_exact_box": float(lim["c3"]), "c5_exact_box": float(lim["c5"]),
        "c3_finite_eps": float(h["c3"][0].real / eps**2), "c5_finite_eps": float(h["c5"][0].real / eps**2),
    }  # fmt: skip


# --- the TDGL's uniform states ---------------------------------------------------------------------------
def uniform_states(sigma: float, c3: float, c5: float = 0.0) -> list[tuple[float, bool]]:
    """(R, stable) of the uniform states R = |A|^2 > 0 of sigma + c3 R + c5 R^2 = 0, increasing in R."""
    if c5 == 0.0:
        roots = [-sigma / c3] if c3 != 0.0 else []
    else:
        disc = c3 * c3 - 4 * c5 * sigma
        roots = [] if disc < 0 else [(-c3 + s * math.sqrt(disc)) / (2 * c5) for s in (1.0, -1.0)]
    return [(R, c3 + 2 * c5 * R < 0) for R in sorted(r for r in roots if r > 0)]


def saturated(sigma: float, c3: float, c5: float = 0.0) -> float:
    """|A| of the largest stable uniform state (nan if none: decay or unbounded growth)."""
    stable = [R for R, ok in uniform_states(sigma, c3, c5) if ok]
    return math.sqrt(stable[-1]) if stable else math.nan


def threshold(sigma: float, c3: float, c5: float = 0.0) -> float:
    """|A| of the smallest unstable uniform state (the threshold where sigma < 0; nan if none)."""
    unstable = [R for R, ok in uniform_states(sigma, c3, c5) if not ok]
    return math.sqrt(unstable[0]) if unstable else math.nan


def finite_eps(nu0: float, L: float, theta0: float = THETA0, eps: float = EPS) -> tuple[float, float]:
    """(c3, c5) of the box's harmonic at this eps (units of tau): the Stuart-Watson hierarchy of solver/landau
    at one eps, c3(eps) / eps^2 and c5(eps) / eps^2, without the extrapolation eps -> 0."""
    th, _ = landau.resolve(nu0, theta0, None, eps)
    q = 2 * math.pi / (eps * L)
    h = landau.hierarchy(np.array([nu0]), np.array([th]), np.array([q]), np.array([eps]))
    return float(h["c3"][0].real / eps**2), float(h["c5"][0].real / eps**2)


def predictions(nu0: float, L: float, theta0: float = THETA0, eps: float = EPS) -> dict[str, float]:
    """The TDGL's coefficients at the box L and at L_c, the exact growth rate, and its saturated amplitudes."""
    crit = critical(nu0, theta0, eps)
    co = landau.coefficients(nu0, theta0=theta0, eps=eps, L=L)
    s, c3, c5 = float(co["sigma_c"]), float(co["c3"]), float(co["c5"])
    s_x = exact_mode(nu0, L, theta0, eps)[0]
    c3_fe, c5_fe = finite_eps(nu0, L, theta0, eps)
    return {
        "sigma_c": s, "sigma_exact": s_x, "D": float(co["D"]), "c3_L": c3, "c5_L": c5, "c3_Lc": crit["c3"],
        "c5_Lc": crit["c5"], "c3_fe": c3_fe, "c5_fe": c5_fe, "gap_ok": bool(co["gap_ok"]),
        "A_cubic_L": saturated(s, c3), "A_cubic_Lc": saturated(s, crit["c3"]), "A_quintic_L": saturated(s, c3, c5),
        "A_cubic_fe": saturated(s_x, c3_fe), "A_quintic_fe": saturated(s_x, c3_fe, c5_fe),
    }  # fmt: skip


# --- exact steady states of the DNS ----------------------------------------------------------------------
class BeyondValidity(ParameterError):
    """The band's density leaves the validity of g(nu) (nu < 0.7, Eq. (7)) before the requested box."""


def hydro_model(nu0: float, L: float, N: int, theta0: float = THETA0, eps: float = EPS) -> Hydro1D:
    return Hydro1D(Hydro1DParams(nu0=nu0, eps=eps, theta0=theta0, L=L, N=N))


def _eigen_guess(md: Hydro1D, a: float) -> np.ndarray:
    _, v, _ = md.slow_eigenmode(1)
    return md.base_state() + md.mode_state(a * v, 1)


def steady_state(nu0: float, L: float, N: int = N_DEFAULT, theta0: float = THETA0, eps: float = EPS,
                 step: float = STEP) -> steady.Steady:
    """The supercritical band of the box L: continued along its amplitude from the exact onset (hydro/steady.branch,
    L free, amplitude steps ``step``, halved up to 3 times where the predictor leaves the physical domain) until the
    branch passes L, then Newton at L from the secant interpolation of the last two states."""
    crit = critical(nu0, theta0, eps)
    start = hydro_model(nu0, crit["L_c_exact"], N, theta0, eps)
    target = hydro_model(nu0, L, N, theta0, eps)
    guess_a = saturated(exact_mode(nu0, L, theta0, eps)[0], *finite_eps(nu0, L, theta0, eps))
    if not math.isfinite(guess_a) or guess_a <= step:  # close to onset: the eigenmode is a good enough guess
        st = steady.newton(target, _eigen_guess(target, guess_a if math.isfinite(guess_a) else step / 2))
    else:
        states: list[steady.Steady] = []
        h, a = step, step
        while not states or states[-1].L < L:
            seed = states[-2:]
            amps = [s.amplitude.real for s in seed] + [a + h * j for j in range(1, 10**4)] if seed else \
                [step * j for j in range(1, 10**4)]  # fmt: skip
            guess = seed[0].state if seed else None
            try:
                for st in steady.branch(seed[0].model if seed else start, amps, guess=guess):
                    if not seed or st.amplitude.real > seed[-1].amplitude.real * (1 + 1e-9):
                        states = (states + [st])[-2:]
                        a = st.amplitude.real
                        if st.L >= L:
                            break
            except ParameterError as exc:  # the predictor left the physical domain: shorter steps, up to h = step / 8
                if h <= step / 8 or len(states) < 2:
                    last = states[-1] if states else None
                    nu_max = float(last.model.to_physical(last.state)[0].max()) if last else math.nan
                    reached = last.L / crit["L_c"] if last else math.nan
                    raise BeyondValidity(f"the branch stops at L/L_c = {reached:.5f} (max nu = {nu_max:.4f}) before"
                                         f" L/L_c = {L / crit['L_c']:.5f}: {exc}") from None
                h /= 2
        prev, cur = (states[-2], states[-1]) if len(states) > 1 else (None, states[-1])
        if prev is None:
            S = cur.state
        else:
            f = (L - prev.L) / (cur.L - prev.L)
            S = prev.state + f * (cur.state - prev.state)
        st = steady.newton(target, S)
    if not st.converged:
        raise ParameterError(f"Newton did not converge at L = {L:g} (last update {st.history[-1][0]:.2e})")
    return st


def resolution(st: steady.Steady) -> float:
    """Largest coefficient of the top third of the band over the largest of all harmonics (hydro1d's test)."""
    M = st.model.M
    amp = np.abs(st.coeffs[:, 1:]).max(axis=0)
    return float(amp[(2 * M) // 3 :].max() / amp.max())


def describe_state(st: steady.Steady, nu0: float, theta0: float = THETA0, eps: float = EPS) -> dict[str, object]:
    """Amplitudes (density coefficient and slow-mode projection), extremes, resolution and stability of a state."""
    _, _, left = exact_mode(nu0, st.L, theta0, eps)
    ph = st.model.to_physical(st.state)
    stab = steady.stability(st)
    return {
        "dns_amplitude": abs(st.coeffs[0, 1]),
        "dns_projected": abs(left @ st.coeffs[:, 1]),
        "nu_max": float(ph[0].max()), "nu_min": float(ph[0].min()), "theta_min": float(ph[3].min()),
        "theta_max": float(ph[3].max()), "resolution": resolution(st), "newton_iterations": st.iterations,
        "residual": st.residual, "stable": stab["stable"],
        "amplitude_rate": float(stab["amplitude_rate"].real / eps**2),
        "leading_rate": float(stab["leading_rate"] / eps**2),
    }  # fmt: skip


def steady_point(params: dict) -> dict[str, object]:
    """Sweep command ``steady``: nu0, L_over_Lc (L_c of solver/landau), N, theta0, eps, step.

    The exact steady band (Newton), its stability, the TDGL's predictions and their relative errors
    (prediction / DNS - 1). A box whose band leaves nu < 0.7 is returned with valid = False."""
    p = {"theta0": THETA0, "eps": EPS, "N": N_DEFAULT, "step": STEP, **params}
    nu0, theta0, eps = float(p["nu0"]), float(p["theta0"]), float(p["eps"])
    crit = critical(nu0, theta0, eps)
    L = float(p["L_over_Lc"]) * crit["L_c"]
    out: dict[str, object] = {"L": L, "eps_L": L / crit["L_c"] - 1, **{f"critical_{k}": v for k, v in crit.items()}}
    out.update(predictions(nu0, L, theta0, eps))
    try:
        st = steady_state(nu0, L, int(p["N"]), theta0, eps, float(p["step"]))
    except BeyondValidity as exc:
        return {**out, "valid": False, "note": str(exc)}
    out.update(describe_state(st, nu0, theta0, eps))
    out["valid"] = bool(out["nu_max"] < 0.7)
    for k in PREDICTIONS:
        out[f"err_{k}"] = out[f"A_{k}"] / out["dns_amplitude"] - 1
        out[f"err_{k}_projected"] = out[f"A_{k}"] / out["dns_projected"] - 1
    return out


# --- the time integration to saturation ------------------------------------------------------------------
class _Settled(Exception):
    """Raised from the progress hook when the run has converged to the Newton state."""


def manifold_state(md: Hydro1D, nu0: float, a: float, theta0: float = THETA0, eps: float = EPS) -> np.ndarray:
    """The expansion's state at amplitude a: phi_0 + sum A^m conj(A)^n phi_mn e^{i(m-n)ky} (m + n <= 5, A = a real),
    phi_mn of the Stuart-Watson hierarchy at this eps and the box's harmonic (solver/landau.hierarchy); the
    TDGL's saturated state when a is its saturated amplitude. A hydro1d internal state of the box md."""
    th, _ = landau.resolve(nu0, theta0, None, eps)
    q = 2 * math.pi / (eps * md.L)
    phi = landau.hierarchy(np.array([nu0]), np.array([th]), np.array([q]), np.array([eps]))["phi"]
    c = np.zeros((4, md.M + 1), complex)
    c[0, 0], c[3, 0] = nu0, th
    for (m, n), v in phi.items():
        if m >= n and m + n <= landau.ORDER and m - n <= md.M:
            c[:, m - n] += a ** (m + n) * v[:, 0]
    return md.from_coeffs(c)


def relax(st: steady.Steady, S0: np.ndarray, nu0: float, theta0: float = THETA0, eps: float = EPS,
          integrator: str = "etdrk4", tol: float = 1e-6, t_end: float = 2e9, settle: float = 1e-6,
          dt: float | None = None, output_every: float | None = None) -> dict[str, object]:
    """Time integration of the discrete equations in the box of ``st`` from the state S0 until |c_1(nu)| is within
    ``settle`` (relative) of the Newton state ``st`` or t_end: integrator "etdrk4" (hydro1d.simulate, adaptive
    step-doubling control with ``tol``, steps at most dt) or "bdf2" (hydro/steady.march, steps up to dt).

    Returns the run's series (t, |c_1(nu)|; lists), the distance to st over time and its fitted decay rate (units
    of tau) against the Jacobian's amplitude rate, and at the end the largest distance in any coefficient after
    removing the translation and the mean u' (the freedoms hydro/steady.py fixes)."""
    if integrator not in ("etdrk4", "bdf2"):
        raise ParameterError(f"integrator={integrator!r}: must be etdrk4 or bdf2")
    md = st.model
    a_star = abs(st.coeffs[0, 1])
    stab = steady.stability(st)
    rate = abs(float(stab["amplitude_rate"].real))
    every = float(output_every) if output_every else 0.05 / rate
    ts: list[float] = []
    amps: list[float] = []
    last: list[np.ndarray] = []

    def hook(t: float, c: np.ndarray) -> None:
        ts.append(float(t))
        amps.append(float(abs(c[0, 1])))
        last[:] = [np.array(c)]
        if t > 0 and abs(amps[-1] / a_star - 1) < settle:
            raise _Settled

    t0 = time.perf_counter()
    try:
        if integrator == "etdrk4":
            hp = Hydro1DParams(nu0=nu0, eps=eps, theta0=theta0, L=md.L, N=md.N, stepper="etdrk4", amplitude=0.0,
                               initial=md.to_physical(S0), tol=tol, t_end=t_end, output_every=every, dt=dt)  # fmt: skip
            simulate(hp, progress=hook)
        else:
            steady.march(md, S0, t_end, dt if dt else 0.02 / rate, output_every=every, progress=hook)
        status = "t_end"
    except _Settled:
        status = "settled"
    wall = time.perf_counter() - t0
    tt, dd = np.array(ts), np.abs(np.array(amps) / a_star - 1)
    sel = (dd < 1e-2) & (dd > 0)
    fit = np.polyfit(tt[sel], np.log(dd[sel]), 1)[0] / eps**2 if sel.sum() >= 3 else math.nan
    out: dict[str, object] = {
        "L": md.L, "N": md.N, "integrator": integrator, "A_initial": amps[0], "A_newton": a_star,
        "A_final": amps[-1], "relative_distance_initial": float(dd[0]), "relative_distance_final": float(dd[-1]),
        "t_final": float(tt[-1]), "tau_final": float(tt[-1] * eps**2), "status_run": status,
        "distance_decay_rate": float(fit), "amplitude_rate_newton": float(stab["amplitude_rate"].real) / eps**2,
        "wall_run_s": wall, "series_t": ts, "series_A": amps,
    }  # fmt: skip
    c = md.to_coeffs(steady.rotate(md, md.from_coeffs(last[0])))
    c[1, 0] = st.coeffs[1, 0]
    out["max_coefficient_distance"] = float(np.abs(c - st.coeffs).max())
    return out


def saturation(params: dict) -> dict[str, object]:
    """Sweep command ``saturation``: nu0, L_over_Lc, N, start, amplitude, integrator, t_end, tol, dt, output_every,
    settle.

    The time integration of the supercritical box to its saturated band (:func:`relax`): start = "tdgl" from the
    expansion's state at the quintic TDGL's saturated amplitude (A_quintic_fe, :func:`manifold_state`), "eigen"
    from phi_0 plus the slow eigenmode of density amplitude ``amplitude``."""
    p = {"theta0": THETA0, "eps": EPS, "N": 32, "start": "tdgl", "amplitude": 1e-3, "integrator": "etdrk4",
         "t_end": 2e9, "tol": 1e-6, "dt": None, "output_every": None, "settle": 1e-6, **params}  # fmt: skip
    if p["start"] not in ("tdgl", "eigen"):
        raise ParameterError(f"start={p['start']!r}: must be tdgl or eigen")
    nu0, theta0, eps = float(p["nu0"]), float(p["theta0"]), float(p["eps"])
    L = float(p["L_over_Lc"]) * critical(nu0, theta0, eps)["L_c"]
    st = steady_state(nu0, L, int(p["N"]), theta0, eps)
    pred = predictions(nu0, L, theta0, eps)
    md = st.model
    S0 = manifold_state(md, nu0, pred["A_quintic_fe"], theta0, eps) if p["start"] == "tdgl" else \
        _eigen_guess(md, float(p["amplitude"]))  # fmt: skip
    out = relax(st, S0, nu0, theta0, eps, integrator=str(p["integrator"]), tol=float(p["tol"]),
                t_end=float(p["t_end"]), settle=float(p["settle"]), dt=p["dt"], output_every=p["output_every"])
    return {**out, "start": p["start"], **{f"pred_{k}": v for k, v in pred.items() if k.startswith("A_")}}


# --- the independent check of c3 at the critical box -----------------------------------------------------
def c3_check(nu0: float = 0.5, N: int = 24, offsets: tuple[float, ...] = (1e-3, 2e-3, 4e-3, 6e-3, 8e-3, 1e-2),
             theta0: float = THETA0, eps: float = EPS) -> dict[str, object]:
    """c3 from exact steady states near onset, without the expansion: Newton states at L = L_x (1 + offset), L_x the
    exact critical box, fitted as -sigma(L) / |A|^2 = c3 + b |A|^2 + c |A|^4 (sigma(L): the exact growth rate,
    units of tau; |A| the density coefficient). Compared with the expansion's c3 at the same eps and box
    (landau.hierarchy), its eps -> 0 limit there, and the limit at L_c (solver/landau.critical_box)."""
    crit = critical(nu0, theta0, eps)
    md = hydro_model(nu0, crit["L_c_exact"], N, theta0, eps)
    R, S = [], []
    for d in offsets:
        L = crit["L_c_exact"] * (1 + d)
        s = exact_mode(nu0, L, theta0, eps)[0]
        target = steady.box(md, L)
        st = steady.newton(target, _eigen_guess(target, math.sqrt(-s / crit["c3_finite_eps"])))
        if not st.converged:
            raise ParameterError(f"c3_check: Newton did not converge at L = {L:g}")
        R.append(abs(st.coeffs[0, 1]) ** 2)
        S.append(s)
    R_, S_ = np.array(R), np.array(S)
    fits = {}
    for deg in (1, 2):
        fits[deg] = np.linalg.lstsq(np.vstack([R_**j for j in range(deg + 1)]).T, -S_ / R_, rcond=None)[0]
    c3 = float(fits[2][0])
    return {
        "nu0": nu0, "N": N, "offsets": list(offsets), "R": R, "sigma": S, "c3_fit": c3,
        "c3_fit_linear": float(fits[1][0]), "b_fit": float(fits[2][1]),
        "c3_expansion_finite_eps": crit["c3_finite_eps"], "c3_expansion_limit_exact_box": crit["c3_exact_box"],
        "c3_expansion_limit_Lc": crit["c3"], "L_c": crit["L_c"], "L_c_exact": crit["L_c_exact"],
        "rel_error_finite_eps": c3 / crit["c3_finite_eps"] - 1,
        "rel_error_limit_exact_box": c3 / crit["c3_exact_box"] - 1, "rel_error_limit_Lc": c3 / crit["c3"] - 1,
    }  # fmt: skip
