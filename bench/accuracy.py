"""Accuracy half of `make bench`: the work-precision study and the 2D -> 1D switch on the paper scenes.

Work-precision. For each scene, the error at tau_eval of every run is

    err = max_ij |A_ij - A_ref(xi_i, zeta_j)| / max |A_ref|,

A_ref the trigonometric interpolant of a converged reference evaluated on the run's own grid. The
reference is the pseudo-spectral integrating-factor RK4 of solver/spectral.py at n_ref = 128 with graded
steps of at most dt_ref; its error is estimated from two check runs, one with twice the step (time:
Richardson, |ref - check| / 15 for a fourth-order method) and one on a coarser grid (space), and is
reported with the results (`reference`). The runs:

- the paper's scheme (RK4 + the central differences (18)-(20), the generated kernel) on n = 32 ... 256
  at dtau = the paper's 1e-4 (where stable), and at 0.9, 0.45, 0.225 times the stepper's bound: along a
  grid the error does not move with dtau (space error dominates at every stable dtau), across grids it
  falls as h^2; the time error alone (against the same grid at the smallest dtau) is reported too;
- the numpy reference and py-pde on the same scheme at n = 64 and 100 (the same errors, other costs);
- IFRK4 with uniform steps and with graded steps (spectral.IFRK4.advance_graded) on n = 32 ... 128.

Wall time is the whole integration (set-up included), the best of a few repetitions for short runs.

The model of time.method = "auto" (`method_model`, solver/work_precision.json): on the paper scenes and
band-demo, shortened to their last snapshot, both methods run through the run loop itself (its stops, the
2D -> 1D switch off): the paper's scheme on MODEL_FD_SIZES at fractions of its RK4 bound, the spectral
method on MODEL_SPECTRAL_SIZES x MODEL_SPECTRAL_DT, against a spectral reference (n = 128) with a space and
a time check; errors at every snapshot time. `fit_model` turns the runs into the constants the solver's
choice reads (solver/work_precision.py documents the model); `method_model` then runs auto on every model
scene at MODEL_TOLERANCES (modelled against measured) and the paper scenes as configured, the paper's
scheme against auto, interleaved (wall time of the stepping, steps, errors).
"""

from __future__ import annotations

import math
import time

import numpy as np

from shearband.rundir.files import json_safe, write_json
from shearband.solver import spectral
from shearband.solver.coefficients import Coefficients
from shearband.solver.initial import initial_field
from shearband.solver.scene import Scene, load, with_overrides

from .speed import SOURCE_ROOT, KernelImpl, NumpyImpl, PyPDEImpl, bound, pypde_available, scene_case

SCENES = {
    # name: (tau at which errors are measured, why)
    "paper-supercritical": (1.35, "the paper's scene and time (Eq. 16, nu0 = 0.20, derived coefficients): A decays"),
    "band-demo": (
        6.0,
        "overridden coefficients (sigma_c = 5 > 0, beta_bar = -1): at tau = 6 the band forms"
        " (max|A| goes from 0.016 at tau = 5 to 1.2 at tau = 6; at tau = 1.35 A is still 5e-6). The drawn sines"
        " contain no xi-independent mode, so the growing ones are seeded by the nonlinear products and amplified by"
        " about e^25: round-off is amplified as much, which bounds how well any reference can be converged",
    ),
}
N_REF, DT_REF = 128, 2.5e-3
FD_SIZES = (32, 50, 64, 100, 128, 200, 256)
SPECTRAL_SIZES = (16, 24, 32, 48, 64, 96, 128)
SPECTRAL_DT = (0.1, 0.05, 0.02, 0.01, 0.005)
BUDGET_S = 60.0  # skip a finite-difference run whose estimated cost is above this


def _spectral(sc: Scene, case: Coefficients, n: int, tau: float, dt: float, graded: bool) -> tuple[spectral.IFRK4, int]:
    A0 = initial_field(sc.initial, n, 2)
    steps = max(1, round(tau / dt))
    s = spectral.IFRK4(A0, tau / steps, case)
    if graded:
        steps = s.advance_graded(tau, dt)
    else:
        s.advance(steps)
    return s, steps


def _best_time(fn, min_reps: int = 1, short_s: float = 0.5, max_reps: int = 3):
    t0 = time.perf_counter()
    out = fn()
    best = time.perf_counter() - t0
    reps = 1
    while reps < max_reps and (reps < min_reps or best < short_s):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
        reps += 1
    return out, best


def _error(A: np.ndarray, ref: spectral.IFRK4, scale: float) -> float:
    n_xi, n_z = A.shape
    return float(np.max(np.abs(A - spectral.evaluate_on_grid(ref.Ahat, n_xi, n_z))) / scale)


def _slope(x, y) -> float | None:
    x, y = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 2:
        return None
    return float(np.polyfit(x[ok], y[ok], 1)[0])


def _scene_study(name: str, log=print) -> dict:
    tau, why = SCENES[name]
    sc, case = scene_case(name)
    log(f"  {name}: reference (IFRK4, n = {N_REF}, graded dt <= {DT_REF:g}) ...")
    (ref, ref_steps), ref_s = _best_time(lambda: _spectral(sc, case, N_REF, tau, DT_REF, True), max_reps=1)
    scale = float(np.max(np.abs(ref.A)))
    chk_t, _ = _spectral(sc, case, N_REF, tau, 2 * DT_REF, True)
    chk_x, _ = _spectral(sc, case, 96, tau, DT_REF, True)
    e_t = _error(chk_t.A, ref, scale)
    e_x = _error(chk_x.A, ref, scale)
    reference_info = {
        "method": f"IFRK4 pseudo-spectral, n = {N_REF}, graded steps dt = {DT_REF:g} * clip(tau, 0.01, 1)",
        "steps": ref_steps,
        "wall_s": ref_s,
        "max_abs": scale,
        "diff_vs_twice_the_step": e_t,
        "estimated_time_error": e_t / 15,
        "diff_vs_n96": e_x,
        "converged_to": max(e_t / 15, e_x),
        "note": "the n = 96 run bounds the space error of the coarser grid, so the reference's own is smaller",
    }
    log(f"    reference: max|A| = {scale:.3e}, time-error estimate {e_t / 15:.1e}, n = 96 differs by {e_x:.1e}")
    runs: list[dict] = []

    def add(method: str, n: int, dtau: float | None, steps: int, wall: float, A: np.ndarray, **kw) -> dict:
        r = {"method": method, "n": n, "dtau": dtau, "steps": steps, "wall_s": wall, "error": _error(A, ref, scale)}
        r.update(kw)
        runs.append(r)
        return r

    # the paper's scheme: the generated kernel on several grids and steps
    A0s = {n: initial_field(sc.initial, n, 2) for n in set(FD_SIZES) | {64, 100}}
    us_per_step = {}
    for n in FD_SIZES:
        dmax = bound(case, n, 1e-4, tau).dtau_max
        dts = sorted({0.9 * dmax, 0.45 * dmax, 0.225 * dmax} | ({1e-4} if 1e-4 <= dmax else set()), reverse=True)
        if n not in us_per_step:
            probe = KernelImpl(case, A0s[n], dts[-1])
            t0 = time.perf_counter()
            probe.run(20)
            us_per_step[n] = (time.perf_counter() - t0) / 20
        finest = None
        for dt in dts:
            steps = max(1, round(tau / dt))
            if steps * us_per_step[n] > BUDGET_S:
                log(f"    skip kernel n = {n}, dtau = {tau / steps:.3g} ({steps} steps, over the budget)")
                continue
            im = KernelImpl(case, A0s[n], tau / steps)
            _, wall = _best_time(lambda im=im, steps=steps: (im.reset(), im.run(steps)))
            r = add(
                "kernel",
                n,
                tau / steps,
                steps,
                wall,
                im.field(),
                dtau_over_bound=(tau / steps) / dmax,
                paper_setting=(n == 100 and abs(tau / steps - 1e-4) < 1e-12 and name.startswith("paper")),
            )
            r["field"] = im.field()
            finest = r
        for r in runs:
            if r["method"] == "kernel" and r["n"] == n and finest is not None:
                diff = float(np.max(np.abs(r["field"] - finest["field"])) / scale)
                r["time_error"] = diff if r is not finest else None
        log(
            f"    kernel n = {n}: "
            + ", ".join(
                f"dtau {r['dtau']:.3g}: {r['error']:.2e}" for r in runs if r["method"] == "kernel" and r["n"] == n
            )
        )
    for r in runs:
        r.pop("field", None)
    # the same scheme, other implementations
    peers = [("numpy", NumpyImpl)] + ([("pypde", PyPDEImpl)] if pypde_available() else [])
    for n in (64, 100):
        dmax = bound(case, n, 1e-4, tau).dtau_max
        steps = max(1, round(tau / (0.9 * dmax)))
        for method, cls in peers:
            try:
                im = cls(case, A0s[n], tau / steps)
            except Exception as exc:  # pragma: no cover - optional install
                log(f"    {method} failed: {exc}")
                continue
            t0 = time.perf_counter()
            im.run(steps)
            wall = time.perf_counter() - t0
            k = KernelImpl(case, A0s[n], tau / steps)
            k.run(steps)
            absdiff = float(np.max(np.abs(im.field() - k.field())))
            diff = absdiff / float(np.max(np.abs(k.field())))
            add(
                method,
                n,
                tau / steps,
                steps,
                wall,
                im.field(),
                max_rel_diff_vs_kernel=diff,
                max_diff_over_initial_max=absdiff / float(np.max(np.abs(A0s[n]))),
                compile_s=getattr(im, "compile_s", None),
            )
            log(
                f"    {method} n = {n}: error {runs[-1]['error']:.2e}, {wall:.2f} s, vs kernel {diff:.1e} of the final"
                f" max|A|, {runs[-1]['max_diff_over_initial_max']:.1e} of the initial"
            )
    # the pseudo-spectral IFRK4, uniform and graded steps
    for graded in (False, True):
        method = "spectral-graded" if graded else "spectral-uniform"
        for n in SPECTRAL_SIZES:
            for dt in SPECTRAL_DT:
                (s, steps), wall = _best_time(lambda n=n, dt=dt, g=graded: _spectral(sc, case, n, tau, dt, g))
                add(method, n, dt, steps, wall, s.A)
        log(f"    {method}: best error {min(r['error'] for r in runs if r['method'] == method):.2e}")
    return {
        "scene": name,
        "tau": tau,
        "why": why,
        "reference": reference_info,
        "runs": runs,
        "orders": _orders(runs),
        "equal_accuracy": _equal_accuracy(runs, reference_info["converged_to"]),
    }


def _orders(runs: list[dict]) -> dict:
    """Measured convergence orders (least-squares slopes of log error)."""
    out: dict = {}
    fd = [r for r in runs if r["method"] == "kernel"]
    best = {}
    for r in fd:
        if r["n"] not in best or r["dtau"] < best[r["n"]]["dtau"]:
            best[r["n"]] = r
    ns = sorted(n for n in best if n >= 50)
    # error ~ h^p: the slope of log error against log h
    out["fd_space_order"] = _slope([2.0 / n for n in ns], [best[n]["error"] for n in ns]) if len(ns) >= 2 else None
    out["fd_space_points"] = [[n, best[n]["error"]] for n in ns]
    te = [r for r in fd if r.get("time_error")]
    if te:
        n0 = min(r["n"] for r in te)
        pts = [(r["dtau"], r["time_error"]) for r in te if r["n"] == n0]
        out["fd_time_order"] = _slope(*zip(*pts, strict=True)) if len(pts) >= 2 else None
        out["fd_time_points"] = {"n": n0, "dtau_and_time_error": pts}
    for method in ("spectral-uniform", "spectral-graded"):
        sp = [r for r in runs if r["method"] == method and r["n"] == max(SPECTRAL_SIZES)]
        pts = sorted((r["dtau"], r["error"]) for r in sp if r["error"] > 1e-13)
        out[f"{method}_time_order"] = _slope(*zip(*pts, strict=True)) if len(pts) >= 2 else None
        out[f"{method}_time_points"] = pts
    sp = [r for r in runs if r["method"] == "spectral-graded" and r["dtau"] == min(SPECTRAL_DT)]
    out["spectral_space_error_by_n"] = sorted((r["n"], r["error"]) for r in sp)
    return out


def _cheapest(runs: list[dict], methods: tuple[str, ...], target: float) -> dict | None:
    ok = [r for r in runs if r["method"] in methods and r["error"] <= target]
    return min(ok, key=lambda r: r["wall_s"]) if ok else None


def _equal_accuracy(runs: list[dict], floor: float) -> dict:
    """The cost of the cheapest run reaching a target error, per method; at the paper setting's error.
    Targets below 3 x the reference's own accuracy (floor) are left out: they would not be measured."""
    out: dict = {"targets": [], "reference_floor": floor}
    paper = next((r for r in runs if r.get("paper_setting")), None)
    targets = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8]
    if paper:
        out["paper_setting"] = {k: paper[k] for k in ("n", "dtau", "steps", "wall_s", "error")}
        targets = [paper["error"]] + targets
    for t in targets:
        if t < 3 * floor:
            continue
        fd = _cheapest(runs, ("kernel",), t)
        sp = _cheapest(runs, ("spectral-graded", "spectral-uniform"), t)
        row = {"target": t, "fd": _brief(fd), "spectral": _brief(sp)}
        if fd and sp:
            row["fd_over_spectral_cost"] = fd["wall_s"] / sp["wall_s"]
        if paper and sp:
            row["paper_over_spectral_cost"] = paper["wall_s"] / sp["wall_s"]
        out["targets"].append(row)
    return out


def _brief(r: dict | None) -> dict | None:
    return None if r is None else {k: r[k] for k in ("method", "n", "dtau", "steps", "wall_s", "error")}


def work_precision(log=print) -> dict:
    return {name: _scene_study(name, log=log) for name in SCENES}


def spectral_profile(sizes=(64, 100, 128), steps: int = 20, repeats: int = 5) -> dict:
    """Where an IFRK4 step's time goes (the paper's nu0 = 0.26 quintic scene): the whole step against its
    8 FFTs and its 4 pointwise nonlinear evaluations, timed separately on the same arrays, best of repeats.
    This is the measurement behind evaluating N(A) with numpy rather than a generated kernel."""
    sc, case = scene_case("paper-subcritical")
    out = {}
    for n in sizes:
        A0 = initial_field(sc.initial, n, 2)
        s = spectral.IFRK4(A0, 1e-3, case)
        a = s.A
        eg = s.eg

        def pointwise(a=a, eg=eg, beta=s.beta_bar):
            q = a.real * a.real + a.imag * a.imag
            return a * (q * (beta + eg * q))

        def ffts(a=a):
            return np.fft.fftn(np.fft.ifftn(a))

        def best(fn, k):
            b = math.inf
            for _ in range(repeats):
                t0 = time.perf_counter()
                for _ in range(k):
                    fn()
                b = min(b, (time.perf_counter() - t0) / k)
            return b

        step = best(lambda s=s: s.advance(1), steps)
        nl = 4 * best(pointwise, steps)
        ff = 4 * best(ffts, steps)
        out[str(n)] = {"step_s": step, "fft_s": ff, "nonlinear_pointwise_s": nl, "nonlinear_fraction": nl / step}
    return out


# --- the 2D -> 1D switch on the paper scenes ---------------------------------------------------------------
def switch_study(log=print, scenes=("paper-supercritical", "paper-subcritical"), tol: float | None = None) -> dict:
    """Each paper scene as configured (to its steady/decay stop), with and without the switch: wall
    time and the difference of the final fields; then both stopped at the same tau (the switched run's
    stop) to compare profiles at equal time."""
    import tempfile

    from shearband.solver import output, runner

    tol = runner.SWITCH_TOL if tol is None else tol
    out = {"switch_tol": tol}
    for name in scenes:
        sc = load(SOURCE_ROOT / "scenes" / f"{name}.toml")
        res = {}
        with tempfile.TemporaryDirectory() as tmp:
            for label, st in (("2d", None), ("switch", tol)):
                best, summ, A = math.inf, None, None
                for _ in range(2):  # best of two (a busy machine)
                    s = runner.run_scene(sc, out=f"{tmp}/{label}", figures=False, switch_tol=st, mode="overwrite")
                    if s["wall_time_s"] < best:
                        best, summ = s["wall_time_s"], s
                        A = output.read_snapshot(f"{tmp}/{label}", s["snapshots"][-1])["A"]
                res[label] = (summ, A)
        (s2, A2), (s1, A1) = res["2d"], res["switch"]
        same_tau = abs(s2["tau_final"] - s1["tau_final"]) < 1e-12
        a0 = float(s1["model_reduction"].get("a_scale") or 0.0)
        out[name] = {
            "tau_final_2d": s2["tau_final"],
            "tau_final_switch": s1["tau_final"],
            "same_final_tau": same_tau,
            "wall_s_2d": s2["wall_time_s"],
            "wall_s_switch": s1["wall_time_s"],
            "time_saved_fraction": 1 - s1["wall_time_s"] / s2["wall_time_s"],
            "switch": s1["model_reduction"],
            "final_max_abs_diff": float(np.max(np.abs(A1 - A2))) if same_tau else None,
            "final_profile_max_abs_diff": float(np.max(np.abs(np.abs(A1).mean(0) - np.abs(A2).mean(0))))
            if same_tau
            else None,
            "allowed": tol * a0,
            "final_max_abs_2d": float(np.max(np.abs(A2))),
            "snapshot_max_abs_diff": _snapshot_diffs(s2, s1),
        }
        r = out[name]
        log(
            f"  {name}: switch at tau = {r['switch'].get('tau')},"
            f" wall {r['wall_s_2d']:.2f} s -> {r['wall_s_switch']:.2f} s"
            f" ({100 * r['time_saved_fraction']:.0f}% saved), final |diff| = {r['final_max_abs_diff']}"
            f" (allowed {r['allowed']:.1e})"
        )
    return out


def _snapshot_diffs(s2: dict, s1: dict) -> list:
    return [
        [a["tau"], abs(a["max_abs"] - b["max_abs"])]
        for a, b in zip(s2["snapshots"], s1["snapshots"], strict=False)
        if abs(a["tau"] - b["tau"]) < 1e-12
    ]


def shortened_scene(name: str, **changes) -> Scene:
    """A scene of scenes/ with fields replaced (snapshots past a shortened tau_end dropped), validated."""
    sc = load(SOURCE_ROOT / "scenes" / f"{name}.toml")
    tau_end = changes.get("tau_end", sc.tau_end)
    changes.setdefault("snapshots", tuple(t for t in sc.snapshots if t <= tau_end))
    return with_overrides(sc, **changes)


# --- the work-precision model of time.method = "auto" (solver/work_precision.json) ------------------------
MODEL_SCENES = ("paper-supercritical", "paper-subcritical", "band-demo")
MODEL_REFERENCE = (128, 2.5e-3)  # spectral n and largest graded step of the reference
MODEL_CHECKS = ((96, 2.5e-3), (128, 5e-3))  # its space and time checks
MODEL_FD_SIZES = (64, 100, 128, 200)
MODEL_FD_FRACTIONS = (0.9, 0.45)  # of the RK4 bound; the smaller one where n <= MODEL_FD_TIME_N
MODEL_FD_TIME_N = 100
MODEL_FD_FIT_MIN_N = 64  # C_h from the grids where the h^2 term is asymptotic
MODEL_SPECTRAL_SIZES = (24, 32, 40, 44, 48, 64, 96)
MODEL_SPECTRAL_DT = (0.4, 0.2, 0.1, 0.05, 0.025)
MODEL_TOLERANCES = (3.5e-2, 1e-3)  # the paper setting's own error, and a tighter one
HEADLINE_REPEATS = 5


def _run_loop(sc: Scene, tmp, label: str, **changes) -> tuple[dict, dict[float, np.ndarray]]:
    """One run through solver/runner.run_scene (2D -> 1D switch off, no figures): summary and requested fields."""
    import shutil
    from pathlib import Path

    from shearband.solver import output, runner

    out = Path(tmp) / label
    s = runner.run_scene(with_overrides(sc, **changes) if changes else sc, out=out, figures=False, switch_tol=None,
                         mode="overwrite")  # fmt: skip
    fields = {e["requested_tau"]: output.read_snapshot(out, e)["A"] for e in s["snapshots"] if e["kind"] == "requested"}
    shutil.rmtree(out, ignore_errors=True)
    return s, fields


def _errors(fields: dict[float, np.ndarray], ref: dict[float, np.ndarray]) -> dict[float, float]:
    """err(t) = max|A - A_ref| / max|A_ref| on the run's grid at each requested time."""
    out = {}
    for t, A in fields.items():
        R = spectral.evaluate_on_grid(np.fft.fft2(ref[t]), *A.shape)
        out[t] = float(np.max(np.abs(A - R)) / np.max(np.abs(R)))
    return out


def _diff(a: dict[float, np.ndarray], b: dict[float, np.ndarray], ref: dict[float, np.ndarray]) -> float:
    return max(float(np.max(np.abs(a[t] - b[t])) / np.max(np.abs(ref[t]))) for t in a)


def _model_scene_runs(name: str, tmp, log=print) -> dict:
    """Every run of one scene for the model fit, through the run loop, to the scene's last snapshot."""
    from shearband.solver.stepper import stability

    sc0, case = scene_case(name)
    sc = with_overrides(sc0, tau_end=max(sc0.snapshots))
    n_ref, dt_ref = MODEL_REFERENCE
    log(f"  {name}: reference (spectral, n = {n_ref}, graded dt <= {dt_ref:g}) and its checks ...")
    s_ref, ref = _run_loop(sc, tmp, "ref", method="spectral", n=n_ref, dtau=dt_ref)
    (nx, dx), (nt, dtt) = MODEL_CHECKS
    _, chk_x = _run_loop(sc, tmp, "chk_x", method="spectral", n=nx, dtau=dx)
    _, chk_t = _run_loop(sc, tmp, "chk_t", method="spectral", n=nt, dtau=dtt)
    e_x = max(_errors(chk_x, ref).values())
    e_t = _diff(chk_t, ref, ref)
    reference = {"method": "spectral (IFRK4, graded steps) through the run loop", "n": n_ref, "dt_max": dt_ref,
                 "steps": s_ref["steps"], "wall_s": s_ref["wall_time_s"], "diff_vs_n": [nx, e_x],
                 "diff_vs_twice_the_step": e_t, "floor": max(e_x, e_t / 15)}  # fmt: skip
    log(f"    reference: converged to ~{reference['floor']:.1e} (n = {nx}: {e_x:.1e}; 2 dt: {e_t:.1e} / 15)")
    paper, spec = [], []
    for n in MODEL_FD_SIZES:
        bound = stability((n, n), sc.extent / n, 1e-4, sc.tau_end, case).dtau_max
        fields_by_dt = {}
        fractions = MODEL_FD_FRACTIONS if n <= MODEL_FD_TIME_N else MODEL_FD_FRACTIONS[:1]
        dts = sorted({round(f * bound, 15) for f in fractions} | ({1e-4} if n == 100 and 1e-4 <= bound else set()))
        for dt in sorted(dts, reverse=True):
            dtau = sc.check_every / math.ceil(sc.check_every / dt - 1e-9)  # lands on every check, as auto does
            s, fields = _run_loop(sc, tmp, f"fd{n}", method="paper", n=n, dtau=dtau)
            err = _errors(fields, ref)
            paper.append({"n": n, "dtau": dtau, "dtau_over_bound": dtau / bound, "steps": s["steps"],
                          "wall_s": s["wall_time_s"], "errors": err, "error": max(err.values())})  # fmt: skip
            fields_by_dt[dtau] = fields
        finest = min(fields_by_dt)
        for r in paper:
            if r["n"] == n and r["dtau"] != finest:
                r["time_error"] = _diff(fields_by_dt[r["dtau"]], fields_by_dt[finest], ref)
        log(f"    paper n = {n}: " + ", ".join(f"dtau {r['dtau']:.3g}: {r['error']:.2e} ({r['wall_s']:.2f} s)"
                                               for r in paper if r["n"] == n))  # fmt: skip
    for n in MODEL_SPECTRAL_SIZES:
        fields_by_dt = {}
        for dt in MODEL_SPECTRAL_DT:
            s, fields = _run_loop(sc, tmp, f"sp{n}", method="spectral", n=n, dtau=dt)
            err = _errors(fields, ref)
            spec.append({"n": n, "dtau": dt, "steps": s["steps"], "wall_s": s["wall_time_s"], "errors": err,
                         "error": max(err.values())})  # fmt: skip
            fields_by_dt[dt] = fields
        finest = min(fields_by_dt)
        for r in spec:
            if r["n"] == n and r["dtau"] != finest:
                r["time_error"] = _diff(fields_by_dt[r["dtau"]], fields_by_dt[finest], ref)
        log(f"    spectral n = {n}: " + ", ".join(f"dt {r['dtau']:g}: {r['error']:.1e}" for r in spec if r["n"] == n))
    spec.append({"n": n_ref, "dtau": dt_ref, "steps": s_ref["steps"], "wall_s": s_ref["wall_time_s"],
                 "cost_only": True})  # fmt: skip
    return {"scene": sc, "coefficients": case, "reference": reference, "reference_fields": ref, "paper": paper,
            "spectral": spec}  # fmt: skip


def _cost_table(runs: list[dict]) -> list[list[float]]:
    """[[n, seconds per step per grid point], ...]: the least-disturbed (smallest) over the runs on each grid."""
    best: dict[int, float] = {}
    for r in runs:
        if r["steps"]:
            best[r["n"]] = min(best.get(r["n"], math.inf), r["wall_s"] / r["steps"] / r["n"] ** 2)
    return [[n, best[n]] for n in sorted(best)]


def fit_scene(m: dict) -> dict:
    """The model entry of one scene (see solver/work_precision.py) from its runs."""
    from shearband.solver import work_precision as wp

    sc, extent = m["scene"], m["scene"].extent
    paper = m["paper"]
    finest = {}
    for r in paper:
        if r["n"] not in finest or r["dtau"] < finest[r["n"]]["dtau"]:
            finest[r["n"]] = r
    fit_n = sorted(n for n in finest if n >= MODEL_FD_FIT_MIN_N) or sorted(finest)[-1:]
    c_h = max(finest[n]["error"] / (extent / n) ** 2 for n in fit_n)
    p_order = _slope([extent / n for n in fit_n], [finest[n]["error"] for n in fit_n])
    timed = [r for r in paper if r.get("time_error")]
    c_t_fd = max((r["time_error"] / r["dtau"] ** 4 for r in timed), default=0.0)
    spec = [r for r in m["spectral"] if not r.get("cost_only")]
    dts = sorted({r["dtau"] for r in spec})
    space = [[n, next(r["error"] for r in spec if r["n"] == n and r["dtau"] == dts[0])]
             for n in sorted({r["n"] for r in spec})]  # fmt: skip
    c_t_sp = max((r["time_error"] / r["dtau"] ** 4 for r in spec if r.get("time_error")), default=0.0)
    n_t = max(r["n"] for r in spec)
    dominated = sorted((r["dtau"], r["time_error"]) for r in spec if r["n"] == n_t and r.get("time_error"))
    return {
        "signature": wp.signature_key(wp.signature(sc, m["coefficients"])),
        "signature_of": wp.signature(sc, m["coefficients"]),
        "times": sorted(sc.snapshots),
        "reference": {k: v for k, v in m["reference"].items()},
        "paper": {
            "C_h": c_h,
            "C_t": c_t_fd,
            "order_in_h": p_order,
            "fitted_on_n": fit_n,
        },
        "spectral": {
            "C_t": c_t_sp,
            "order_in_dt": _slope(*zip(*dominated, strict=True)) if len(dominated) >= 2 else None,
            "order_measured_on_n": n_t,
            "dt": [dts[0], dts[-1]],
            "space_error": space,
        },
        "cost": {"paper": _cost_table(paper), "spectral": _cost_table(m["spectral"])},
    }


def fit_model(measured: dict[str, dict], machine: dict) -> dict:
    """The model file's content: one entry per measured scene, the code version, the machine."""
    from shearband.rundir import provenance
    from shearband.solver import work_precision as wp

    return {
        "format": wp.FORMAT,
        "measured": provenance.now(),
        "code": {"shearband": provenance.package_version(), "git_commit": provenance.git_commit(),
                 "sources_sha256": wp.sources_sha256()},  # fmt: skip
        "machine": machine,
        "error": "max over the snapshot times of max_ij |A_ij - A_ref(xi_i, zeta_j)| / max|A_ref|, A_ref the"
        " reference (spectral, n = 128) interpolated onto the run's grid",
        "measured_through": "solver/runner.run_scene: the run loop's stops, 2D -> 1D switch off, tau_end = the last"
        " snapshot; cost = its stepping wall time",
        "holds_for": "the scenes below (matched by signature_of: equation, coefficients, D1/D2 closure, box, initial"
        " data, check_every; numbers to 1e-6 relative), at times up to their last snapshot, with these solver"
        " sources; S(n) and C_h h^2 are errors at a grid's smallest step, C_t the largest time error / step^4 over"
        " the runs and times, so the model bounds every run it was fitted on",
        "schedule": {"tau_ramp": wp.TAU_RAMP, "min_ratio": wp.MIN_RATIO},
        "scenes": {name: fit_scene(m) for name, m in measured.items()},
    }


def _loadavg() -> list[float] | None:
    import os

    return list(os.getloadavg()) if hasattr(os, "getloadavg") else None


def method_model(log=print, path=None, scenes=MODEL_SCENES, headline: bool = True) -> dict:
    """Measure, fit and write the work-precision model (solver/work_precision.json, or `path`); then check the
    choice it makes against measurement (every model scene at MODEL_TOLERANCES) and, for the paper scenes as
    configured, auto against the paper's scheme (wall time of the stepping, steps, errors at the snapshots)."""
    import os
    import tempfile
    from pathlib import Path

    from shearband.rundir import provenance
    from shearband.solver import work_precision as wp

    path = Path(path) if path is not None else wp.MODEL_PATH
    machine = {"cpu": provenance.cpu_model(), "cores": os.cpu_count(), "loadavg_at_start": _loadavg()}
    with tempfile.TemporaryDirectory() as tmp:
        measured = {name: _model_scene_runs(name, tmp, log=log) for name in scenes}
        machine["loadavg_at_end"] = _loadavg()
        model = fit_model(measured, machine)
        write_json(path, model)
        log(f"  wrote {path}")
        default, wp.MODEL_PATH = wp.MODEL_PATH, path  # the runs below choose from the model just written
        try:
            checks = {name: _choice_check(m, model, tmp) for name, m in measured.items()}
            for name, rows in checks.items():
                log(f"    {name}: " + "; ".join(_check_line(r) for r in rows))
            heads = {}
            if headline:
                for name in scenes:
                    if name.startswith("paper-"):
                        heads[name] = headline_comparison(name, measured[name]["reference_fields"], tmp, log=log)
        finally:
            wp.MODEL_PATH = default
    runs = {name: {k: m[k] for k in ("reference", "paper", "spectral")} for name, m in measured.items()}
    return json_safe({"path": str(path), "model": model, "runs": runs, "choice_checks": checks, "headline": heads})


def _check_line(r: dict) -> str:
    if "refused" in r:
        return f"tol {r['tolerance']:g}: refused"
    return (f"tol {r['tolerance']:g}: {r['method']} n = {r['n']} dt {r['dtau']:.3g}, error {r['measured_error']:.1e}"
            f" (modelled {r['modelled_error']:.1e})")  # fmt: skip


def _choice_check(m: dict, model: dict, tmp) -> list[dict]:
    """auto at each of MODEL_TOLERANCES on the (shortened) model scene: modelled against measured."""
    from shearband.solver import work_precision as wp

    rows = []
    for tol in MODEL_TOLERANCES:
        sc = with_overrides(m["scene"], method="auto", tolerance=tol)
        try:
            choice = wp.choose(sc, m["coefficients"], model=model)
        except Exception as exc:  # a refusal is a result too
            rows.append({"tolerance": tol, "refused": str(exc)})
            continue
        s, fields = _run_loop(sc, tmp, "auto")
        err = _errors(fields, m["reference_fields"])
        ch = choice.chosen
        rows.append({"tolerance": tol, "method": ch.method, "n": ch.n, "dtau": ch.dtau, "basis": choice.record[
            "basis"]["scene"], "modelled_error": ch.error, "measured_error": max(err.values()), "errors": err,
            "modelled_cost_s": ch.cost_s, "wall_s": s["wall_time_s"], "steps": s["steps"],
            "modelled_steps": ch.steps})  # fmt: skip
    return rows


def headline_comparison(name: str, ref: dict[float, np.ndarray], tmp, log=print) -> dict:
    """The paper scene as configured (tau_end, stops, steady test): the paper's scheme (with and without the 2D ->
    1D switch) against auto at MODEL_TOLERANCES, interleaved, best of HEADLINE_REPEATS: stepping wall time, steps,
    errors at the snapshot times against the model study's reference."""
    import shutil
    from pathlib import Path

    from shearband.solver import output, runner

    sc = load(SOURCE_ROOT / "scenes" / f"{name}.toml")
    configs = [("paper", {}, None), ("paper, 2D -> 1D switch on", {}, runner.SWITCH_TOL)]
    configs += [(f"auto, tolerance {t:g}", {"method": "auto", "tolerance": t}, None) for t in MODEL_TOLERANCES]
    best: dict[str, dict] = {}
    for _ in range(HEADLINE_REPEATS):
        for label, changes, switch in configs:
            out = Path(tmp) / "headline"
            s = runner.run_scene(with_overrides(sc, **changes) if changes else sc, out=out, figures=False,
                                 switch_tol=switch, mode="overwrite")  # fmt: skip
            if label not in best or s["wall_time_s"] < best[label]["wall_s"]:
                fields = {e["requested_tau"]: output.read_snapshot(out, e)["A"] for e in s["snapshots"]
                          if e["kind"] == "requested"}  # fmt: skip
                err = _errors(fields, ref)
                ch = s.get("method_choice", {}).get("chosen", {})
                best[label] = {"wall_s": s["wall_time_s"], "steps": s["steps"], "status": s["status"],
                               "tau_final": s["tau_final"], "errors": err, "error": max(err.values()),
                               "method": s["method"]["name"], "n": ch.get("n", sc.n), "dtau": s["method"]["dtau"],
                               "modelled_error": ch.get("modelled_error"), "modelled_cost_s": ch.get(
                                   "modelled_cost_s"), "closure": s["coefficients"]["D1_D2"].get("kind"),
                               "model_holds": s.get("method_choice", {}).get("basis", {}).get("holds")}  # fmt: skip
            shutil.rmtree(out, ignore_errors=True)
    paper = best["paper"]
    for label, r in best.items():
        r["paper_cost_over_this"] = paper["wall_s"] / r["wall_s"] if r["wall_s"] else None
        log(f"    {name}, {label}: {r['method']} n = {r['n']}, {r['steps']} steps, {r['wall_s']:.3f} s"
            f" ({r['paper_cost_over_this']:.1f}x less than the paper's scheme), errors "
            + ", ".join(f"{t:g}: {e:.1e}" for t, e in r["errors"].items()))  # fmt: skip
    return {"repeats": HEADLINE_REPEATS, "runs": best, "closure": paper["closure"]}


def report_lines(mm: dict | None) -> list[str]:
    """The report section of the work-precision model and of auto against the paper's scheme (markdown lines)."""
    if not mm:
        return []
    model = mm["model"]
    m = model["machine"]
    L = [
        "## 5. time.method = auto: the work-precision model and what it chooses",
        "",
        f"Model file {mm['path']} (format {model['format']}), measured {model['measured']} on {m.get('cpu')}"
        f" ({m.get('cores')} cores; load average {m.get('loadavg_at_start')} at the start,"
        f" {m.get('loadavg_at_end')} at the end), code {model['code'].get('git_commit')}. Error: {model['error']}."
        f" Runs: {model['measured_through']}. Holds for: {model['holds_for']}.",
        "",
        "| scene | D1, D2 closure | paper C_h (order) | paper C_t | spectral C_t (order) | spectral S(n) |"
        " reference floor |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, e in model["scenes"].items():
        p, sp = e["paper"], e["spectral"]
        L.append(
            f"| {name} | {e['signature_of']['D1_D2'].get('kind')} | {p['C_h']:.3g} ({_f(p.get('order_in_h'))}) |"
            f" {p['C_t']:.3g} | {sp['C_t']:.3g} ({_f(sp.get('order_in_dt'))}) | "
            + ", ".join(f"{n}: {v:.1e}" for n, v in sp["space_error"])
            + f" | {e['reference']['floor']:.1e} |"
        )
    L += ["", "auto on each model scene (to its last snapshot), modelled against measured:", "",
          "| scene | tolerance | choice | modelled error | measured error | modelled cost | stepping wall |",
          "|---|---|---|---|---|---|---|"]  # fmt: skip
    for name, rows in mm.get("choice_checks", {}).items():
        for r in rows:
            if "refused" in r:
                L.append(f"| {name} | {r['tolerance']:g} | refused: {r['refused']} | | | | |")
                continue
            L.append(f"| {name} | {r['tolerance']:g} | {r['method']} n = {r['n']}, dt {r['dtau']:.3g} |"
                     f" {r['modelled_error']:.2e} | {r['measured_error']:.2e} | {r['modelled_cost_s']:.3g} s |"
                     f" {r['wall_s']:.3g} s |")  # fmt: skip
    for name, h in mm.get("headline", {}).items():
        L += ["", f"{name} as configured (to its decay stop), best of {h['repeats']} interleaved, closure"
              f" {h['closure']}:", "", "| run | method, grid, step | steps | stepping wall | paper's / this |"
              " error at " + ", ".join(f"{t}" for t in next(iter(h["runs"].values()))["errors"]) + " |",
              "|---|---|---|---|---|---|"]  # fmt: skip
        for label, r in h["runs"].items():
            L.append(f"| {label} | {r['method']} n = {r['n']}, dtau {r['dtau']:.3g} | {r['steps']} |"
                     f" {r['wall_s']:.3g} s | {_f(r['paper_cost_over_this'], '.1f')} | "
                     + ", ".join(f"{e:.1e}" for e in r["errors"].values()) + " |")  # fmt: skip
    return L + [""]


def _f(x, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


__all__ = ["work_precision", "switch_study", "scene_case", "shortened_scene", "method_model", "fit_model",
           "report_lines"]
