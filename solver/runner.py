"""`shearband run SCENE`: validate, check stability, step to the snapshots and on to a steady state.

Order of work: the scene and its coefficients are validated, the linear RK4 bound is checked (refusal
above it unless force), the initial field is written as the tau = 0 snapshot, then the run steps in
chunks to each requested snapshot time (the nearest step: tau = k dtau) and, after the last one, on
until the steady-state test passes or tau_end (the cap) is reached:

    steady when  max |dA/dtau| <= steady_tol * max |A|   (F evaluated by the kernel at the current tau),
    or           max |A| <= zero_tol                      (decayed to the homogeneous state A = 0),

tested every check_every (in tau). A blow-up stops the run with a one-line message naming the step
and tau; the snapshots written until then stay, and summary.json says status = blown-up.

Model reduction (summary.json "model_reduction"): a 2D run switches, once and for good, to the 1D
(zeta-only) kernel on the xi-mean of A when both hold, tested after every check_every:

    (tau_end - tau) * sup_{[tau, tau_end]} (4 |D1| + |D2|) / h^2 <= switch_tol   (what D1, D2 can still do:
        a bound on the change of any grid mode over the rest of the run, sampled as the stability bound is),
    max_ij |A_ij - <A>_xi,j| <= switch_tol * max|A(0)|                           (xi-variation of A).

Where the rest of the run contracts (sigma_c < 0, the paper scenes) the final profile then differs from
the 2D run's by at most switch_tol * max|A(0)|. Snapshots after the switch hold the 1D row repeated
along xi. switch_tol = None keeps the run 2D.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import output
from .coefficients import D12Provider
from .initial import draw_modes, initial_field
from .scene import Coefficients, Scene, resolve_coefficients
from .stepper import BlowUp, StabilityError, Stepper, stability

RUNS = Path("runs")
SWITCH_TOL = 1e-6


class Progress:
    """A one-line progress report on a terminal (stderr), silent otherwise or for short runs."""

    def __init__(self, total_tau: float, enabled: bool | None = None, delay: float = 2.0):
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.total, self.t0, self.delay, self.last, self.shown = total_tau, time.perf_counter(), delay, -1.0, False

    def update(self, tau: float, note: str = "") -> None:
        if not self.enabled:
            return
        t = time.perf_counter() - self.t0
        if t < self.delay or t - self.last < 0.5:
            return
        self.last, self.shown = t, True
        frac = min(1.0, tau / self.total) if self.total > 0 else 1.0
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r[{bar:<30s}] tau {tau:9.4f} / {self.total:g}  {t:6.1f} s {note}\x1b[K")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.shown:
            sys.stderr.write("\n")


def paper_notes(scene: Scene, c: Coefficients) -> list[str]:
    notes = []
    if c.sigma_c < 0:
        notes.append(
            f"sigma_c = {c.sigma_c:.6g} < 0 at nu0 = {scene.nu0:g}: the homogeneous state is linearly stable in"
            " this model, so small initial data decay; the paper states the homogeneous shear state is unstable"
            " there and shows a band growing (its Figs. 1-3)."
        )
    else:
        notes.append(f"sigma_c = {c.sigma_c:.6g} > 0: the homogeneous state is linearly unstable (bands can grow).")
    derived_beta = c.sources.get("beta_bar", "").startswith("generated/")
    if derived_beta and scene.nu0 < 0.245 and c.beta_bar > 0:
        notes.append(
            f"derived beta_bar = {c.beta_bar:.6g} > 0 at nu0 = {scene.nu0:g}; the paper states beta_bar < 0"
            " (supercritical) for nu0 < 0.245."
        )
    g = c.gamma_bar
    if (
        c.sources.get("gamma_bar", "").startswith("generated/")
        and 0.245 < scene.nu0 < 0.275
        and g is not None
        and g > 0
    ):
        notes.append(
            f"derived gamma_bar = {g:.6g} > 0 at nu0 = {scene.nu0:g}; the paper states beta_bar > 0 and gamma_bar < 0"
            " (subcritical, Eq. (17) converges) for 0.245 < nu0 < 0.275."
        )
    if c.convergence:
        notes.append(c.convergence)
    for f in c.forced:
        notes.append(f"run with --force past: {f}")
    if any(k == "override" for k in c.sources.values()):
        notes.append("coefficients overridden (see overrides): this run explores, it is not the derived model.")
    return notes


def run_scene(
    scene: Scene,
    out: Path | None = None,
    force: bool = False,
    progress: bool | None = None,
    d12: D12Provider | None = None,
    figures: bool = True,
    which: str | None = None,
    log: Callable[[str], None] | None = None,
    switch_tol: float | None = SWITCH_TOL,
) -> dict:
    """Run a validated scene; returns the summary (also in out/summary.json).

    Raises SceneError (bad scene/coefficients), StabilityError (dtau above the bound, not forced) before
    any file is written, and BlowUp after writing what was reached.
    """
    c = resolve_coefficients(scene, d12, force=force)
    stab = stability(
        scene.shape, scene.h, scene.dtau, scene.tau_end, scene.model, scene.dim, c.sigma_c, c.D, c.beta_bar,
        c.gamma_bar, c.eps, c.d12,
    )  # fmt: skip
    if not stab.well_posed and not force:
        raise StabilityError(
            "the diffusion tensor [[D1, D2/2], [D2/2, D]] is not positive semi-definite at some tau of the run:"
            " the equation is ill-posed (backward diffusion); use --force to run anyway"
        )
    if not stab.ok and not force:
        raise StabilityError(
            f"time.dtau = {scene.dtau:g} is above the RK4 stability bound {stab.dtau_max:.4g} (largest |lambda| ="
            f" {abs(stab.lambda_min):.5g} at tau = {stab.tau_at:g},"
            f" |lambda| dtau = {abs(stab.lambda_min) * scene.dtau:.3f}"
            f" > 2.785): use --set time.dtau=<smaller> or --force"
        )
    out = Path(out) if out is not None else RUNS / scene.name
    A0 = initial_field(scene.initial, scene.n, scene.dim)
    st = Stepper(
        A0, scene.dtau, scene.h, scene.model, scene.dim, c.sigma_c, c.D, c.beta_bar, c.gamma_bar, c.eps, c.d12,
        runaway=scene.runaway, which=which,
    )  # fmt: skip
    meta = {
        "scene": scene.name,
        "model": scene.model,
        "dim": scene.dim,
        "h": scene.h,
        "coefficients": c.as_dict(),
        "overrides": dict(scene.overrides),
    }
    summary = {
        "scene": {
            "name": scene.name,
            "path": scene.path,
            "title": scene.title,
            "model": scene.model,
            "equation": "(16)" if scene.model == "cubic" else "(17)",
            "dim": scene.dim,
            "nu0": scene.nu0,
            "theta0": scene.theta0,
            "eps": scene.eps,
            "grid": {"n": scene.n, "shape": list(scene.shape), "h": scene.h, "box": [-1.0, 1.0]},
            "time": {
                "dtau": scene.dtau,
                "tau_end": scene.tau_end,
                "snapshots": list(scene.snapshots),
                "steady_tol": scene.steady_tol,
                "zero_tol": scene.zero_tol,
                "check_every": scene.check_every,
                "runaway": scene.runaway,
            },
            "initial": {
                "kind": scene.initial.kind,
                "amplitude": scene.initial.amplitude,
                "seed": scene.initial.seed,
                "modes": scene.initial.modes,
                "max_wavenumber": scene.initial.max_wavenumber,
                "drawn": [list(m) for m in draw_modes(scene.initial, scene.dim)]
                if scene.initial.kind == "random-sines"
                else None,
            },
        },
        "overrides": dict(scene.overrides),
        "coefficients": c.as_dict(),
        "stability": {**stab.as_dict(), "forced": bool(force and not stab.ok)},
        "kernel": {"module": st.module.__name__, "variant": st.variant},
        "git_commit": output.git_commit(),
        "status": "running",
        "started": output.now(),
        "steps": 0,
        "tau_final": 0.0,
        "wall_time_s": 0.0,
        "steady": {
            "criterion": "max|dA/dtau| <= steady_tol * max|A|, or max|A| <= zero_tol",
            "steady_tol": scene.steady_tol,
            "zero_tol": scene.zero_tol,
            "checked_every_tau": scene.check_every,
            "reached": False,
            "tau": None,
            "ratio": None,
        },
        "notes": paper_notes(scene, c),
        "model_reduction": {
            "criterion": "(tau_end - tau) sup (4|D1| + |D2|)/h^2 <= switch_tol and max|A - <A>_xi| <= switch_tol"
            " max|A(0)|, tested every check_every",
            "switch_tol": switch_tol,
            "enabled": switch_tol is not None and scene.dim == 2,
            "switched": False,
            "tau": None,
            "step": None,
        },
    }
    w = output.RunWriter(out, summary)
    w.snapshot(st.A, 0.0, 0, "initial", meta)
    dt = scene.dtau
    end_step = max(1, int(round(scene.tau_end / dt)))
    targets = []  # (step, requested tau)
    for t in scene.snapshots:
        k = int(round(t / dt))
        if 0 < k <= end_step:
            targets.append((k, t))
    summary["not_reached"] = [t for t in scene.snapshots if int(round(t / dt)) > end_step]
    check = max(1, int(round(scene.check_every / dt)))
    chunk = 2000
    full_shape = st.A.shape
    reduce = summary["model_reduction"]
    if reduce["enabled"]:
        chunk = check
        a_scale = float(np.abs(st.A).max()) or 1.0
        tail_tau, tail = _coupling_tail(c.d12, scene.h, scene.dtau, scene.tau_end)

    def full(A: np.ndarray) -> np.ndarray:
        return A if A.shape == full_shape else np.broadcast_to(A, full_shape)

    def maybe_reduce() -> None:
        if not reduce["enabled"] or st.dim == 1:
            return
        k = max(0, int(np.searchsorted(tail_tau, st.tau, side="right")) - 1)
        coupling = float(tail[k]) * max(0.0, scene.tau_end - st.tau)
        if coupling > switch_tol:
            return
        xi_var = float(np.abs(st.A - st.A.mean(axis=0, keepdims=True)).max())
        if xi_var > switch_tol * a_scale:
            return
        st.reduce_to_1d()
        reduce.update(
            {
                "switched": True,
                "tau": st.tau,
                "step": st.step,
                "xi_variation": xi_var,
                "xi_coupling_bound": coupling,
                "a_scale": a_scale,
                "variant_after": st.variant,
                "wall_time_s_at_switch": wall,
            }
        )

    prog = Progress(scene.tau_end, progress)
    wall = 0.0
    status = "tau_end"

    def step_to(k_target: int) -> None:
        nonlocal wall
        while st.step < k_target:
            n = min(chunk, k_target - st.step)
            t0 = time.perf_counter()
            try:
                st.advance(n)
            finally:
                wall += time.perf_counter() - t0
                summary["steps"], summary["tau_final"], summary["wall_time_s"] = st.step, st.tau, wall
            prog.update(st.tau)
            maybe_reduce()

    try:
        for k, t in targets:
            step_to(k)
            w.snapshot(full(st.A), st.tau, st.step, "requested", meta, requested=t)
        # on to the steady state
        while st.step < end_step:
            step_to(min(end_step, (st.step // check + 1) * check))
            ratio = st.steady_ratio()
            amax = float(np.abs(st.A).max())
            summary["steady"]["ratio"] = ratio
            if ratio <= scene.steady_tol or amax <= scene.zero_tol:
                summary["steady"].update({"reached": True, "tau": st.tau, "max_abs": amax})
                status = "steady"
                break
    except BlowUp as exc:
        prog.close()
        summary.update({"status": "blown-up", "finished": output.now(), "blow_up": {"step": exc.step, "tau": exc.tau}})
        summary["notes"].append(str(exc))
        w.write_summary()
        raise
    prog.close()
    w.snapshot(full(st.A), st.tau, st.step, "final", meta)
    summary.update({"status": status, "finished": output.now()})
    summary["steps_per_second"] = st.step / wall if wall > 0 else math.inf
    summary["us_per_step"] = 1e6 * wall / st.step if st.step else None
    w.write_summary()
    if figures:
        from . import figures as fig

        summary["figures"] = [str(p.relative_to(out)) for p in fig.make_all(out)]
        w.write_summary()
    if log:
        log(f"{scene.name}: {status} at tau = {st.tau:.6g} after {st.step} steps ({wall:.2f} s); outputs in {out}")
    return summary


def _coupling_tail(d12: D12Provider, h: float, dtau: float, tau_end: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample times and sup_{[tau_k, tau_end]} (4|D1| + |D2|) / h^2 at each (every stage time of the first
    2000 steps and 2001 even samples, as the stability bound samples them)."""
    dense = min(2000, max(1, int(math.ceil(tau_end / dtau))))
    taus = np.unique(np.concatenate([np.arange(2 * dense + 1) * 0.5 * dtau, np.linspace(0.0, tau_end, 2001)]))
    d1, d2 = d12.values(taus)
    rate = (4 * np.abs(d1) + np.abs(d2)) / h**2
    return taus, np.maximum.accumulate(rate[::-1])[::-1]


__all__ = ["run_scene", "Progress", "StabilityError", "BlowUp"]


def cli(args) -> None:
    """`shearband run`: one-line errors on stderr, exit 2 for bad input, 1 for a blow-up; no traceback."""
    from .kernels import KernelError
    from .scene import SceneError, load

    def fail(code: int, msg: str) -> None:
        print(f"shearband run: error: {msg}", file=sys.stderr)
        raise SystemExit(code)

    try:
        scene = load(args.scene, args.set or [])
        s = run_scene(scene, out=args.out, force=args.force, log=lambda m: print(m))
    except (SceneError, StabilityError, KernelError) as exc:
        fail(2, str(exc))
    except BlowUp as exc:
        fail(1, str(exc))
    for f in s.get("figures", []):
        print(f"  {Path(args.out or RUNS / scene.name) / f}")
    for note in s.get("notes", []):
        print(f"  note: {note}")
