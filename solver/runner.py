"""`shearband run SCENE`: validate, check stability, step to the snapshots and on to a steady state.

Order of work: the scene, its coefficients and the run directory are validated (refusals before any
output), the linear RK4 bound is checked for the paper's method (refusal above it unless force), the
initial field is written as the tau = 0 snapshot, then the run stops at every requested snapshot time and
every multiple of check_every (in tau) up to tau_end, the cap. After the last requested snapshot it ends
at the first stop where

    max |dA/dtau| <= steady_tol * max |A|   (status finished-steady), or
    max |A| <= zero_tol                      (status decayed: the homogeneous state A = 0),

else at tau_end (status tau-end). A blow-up ends it as blown-up, SIGINT / SIGTERM as interrupted (state
saved, exit 130 / 143), a write error as failed. A checkpoint (solver/output.py) is written at the start,
every checkpoint_every_s of wall time or checkpoint_every_tau, and at the end; `--resume DIR` continues
from it to bit-identical fields.

Model reduction (summary.json "model_reduction"): a 2D run switches, once and for good, to the 1D
(zeta-only) equation on the xi-mean of A at the first stop where

    (P / U) e^g <= switch_tol,

P the norm of the xi-structure of A, U its largest layering Fourier coefficient, and g the bound of
closure.XiGrowth on how much any oblique mode can still grow relative to that layering mode up to tau_end
(the closure's linear rates plus a bound on the nonlinear coupling). The switch is relative to the current
field, so it never visibly changes the solution; where the xi-structure persists (the H1-H3 closure, whose
D1, D2 vanish) the run stays 2D.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from shearband.rundir import interrupts, provenance
from shearband.rundir.directory import MARKER, RunDirectory, RunDirectoryError
from shearband.rundir.files import write_json
from shearband.rundir.lifecycle import (
    Lifecycle,
    ResumeError,
    check_resumable,
    default_directory,
    description,
    point_latest,
    run_command,
)
from shearband.rundir.progress import Progress

from . import output, work_precision
from .closure import Closure
from .coefficients import Resolution, resolve
from .initial import draw_modes, initial_field
from .methods import PaperMethod, SpectralMethod
from .scene import Scene, SceneError
from .stepper import RK4_REAL_LIMIT, StabilityReport, stability

SWITCH_TOL = 1e-6
FIGURE_LEVELS = (0.1, 0.5, 0.9)
"""Growing runs also save the field where max|A| first reaches these fractions of the saturated amplitude."""


class StabilityError(ValueError):
    """dtau above the linear RK4 stability bound (pass force=True / --force to run anyway)."""


# --- before any output ------------------------------------------------------------------------------------
def check_stability(scene: Scene, res: Resolution, force: bool) -> StabilityReport | None:
    """The RK4 bound of the paper's method (None for the spectral method, whose linear part is exact).

    The paper's method integrates Eq. (16) with D1(tau), D2(tau) on the stencils (18)-(20); a per-mode closure
    enters it only through its long-wave expansion, which is refused where it is backward diffusion."""
    if scene.method != "paper":
        return None
    c = res.coefficients
    stab = stability(scene.shape, scene.spacing, scene.dtau, scene.tau_end, c)
    kind = c.closure.describe().get("kind", "D1, D2") if c.dim == 2 else "1D"
    if not stab.well_posed and not force:
        taus = np.linspace(0.0, scene.tau_end, 2001)
        d1, d2 = c.closure.values(taus)
        bad = np.flatnonzero((d1 < 0) | (d1 * c.D < d2**2 / 4 - 1e-15))
        k = int(bad[0]) if bad.size else 0
        raise StabilityError(
            f"the {kind} closure makes the diffusion tensor [[D1, D2/2], [D2/2, D]] indefinite (tau = {taus[k]:g}:"
            f" D1 = {d1[k]:.4g}, D2 = {d2[k]:.4g}, D = {c.D:.4g}): Eq. (16) on the stencils (18)-(20) is ill-posed"
            " (backward diffusion); use --set time.method=spectral (exact per Fourier mode), or --force"
        )
    if not stab.ok and not force:
        raise StabilityError(
            f"time.dtau = {scene.dtau:g} is above the RK4 stability bound {stab.dtau_max:.4g} of the {kind} closure"
            f" (largest |lambda| = {abs(stab.lambda_min):.5g} at tau = {stab.tau_at:g}, |lambda| dtau ="
            f" {abs(stab.lambda_min) * scene.dtau:.3f} > {abs(RK4_REAL_LIMIT):.4f}): use --set time.dtau=<smaller>,"
            " --set time.method=spectral, or --force"
        )
    return stab


def paper_notes(scene: Scene, res: Resolution) -> list[str]:
    """Plain-language remarks: the derived coefficients against the paper's claims, overrides, forced runs."""
    c = res.coefficients
    notes = []
    paper_box = scene.L is None or abs(scene.eps * scene.L - 2.0) <= 1e-12
    if c.sigma_c < 0:
        note = (f"sigma_c = {c.sigma_c:.6g} < 0 at nu0 = {scene.nu0:g}: the homogeneous state is linearly stable"
                " in this model, so small initial data decay")  # fmt: skip
        threshold = c.threshold_amplitude()
        if threshold is not None and scene.initial.kind == "uniform" and scene.initial.amplitude > threshold:
            note += (f"; these data lie above the unstable uniform branch |A| = {threshold:.6g} and can reach the"
                     " finite-amplitude band (subcritical)")  # fmt: skip
        if paper_box and 0.2 <= scene.nu0 <= 0.275:
            note += "; the paper states the homogeneous shear state is unstable there and shows a band growing"
        notes.append(note + ".")
    else:
        notes.append(f"sigma_c = {c.sigma_c:.6g} > 0: the homogeneous state is linearly unstable (bands can grow).")
    derived = c.sources.get("beta_bar", "").startswith("generated/")
    if derived and scene.nu0 < 0.245 and c.beta_bar > 0:
        notes.append(
            f"derived beta_bar = {c.beta_bar:.6g} > 0 at nu0 = {scene.nu0:g}; the paper states beta_bar < 0"
            " (supercritical) for nu0 < 0.245."
        )
    if c.sources.get("gamma_bar", "").startswith("generated/") and 0.245 < scene.nu0 < 0.275 and c.gamma_bar > 0:
        notes.append(
            f"derived gamma_bar = {c.gamma_bar:.6g} > 0 at nu0 = {scene.nu0:g}; the paper states beta_bar > 0 and"
            " gamma_bar < 0 (subcritical, Eq. (17) converges) for 0.245 < nu0 < 0.275."
        )
    if res.convergence:
        notes.append(res.convergence)
    notes += [f"run with --force past: {f}" for f in res.forced]
    if any(v == "override" or v.startswith("override") for v in c.sources.values()):
        notes.append("coefficients overridden (see overrides): this run explores, it is not the derived model.")
    return notes


def _scene_record(scene: Scene) -> dict:
    rec = {
        "name": scene.name,
        "path": scene.path,
        "title": scene.title,
        "model": scene.model,
        "equation": "(16)" if scene.model == "cubic" else "(17)",
        "dim": scene.dim,
        "nu0": scene.nu0,
        "theta0": scene.theta0,
        "eps": scene.eps,
        "L": scene.box_height,
        "grid": {"n": scene.n, "shape": list(scene.shape), "spacing": scene.spacing, "extent": scene.extent},
        "time": {k: getattr(scene, k) for k in ("method", "dtau", "tolerance", "tau_end", "snapshots", "steady_tol",
                                                "zero_tol", "check_every", "runaway", "checkpoint_every_s",
                                                "checkpoint_every_tau")},  # fmt: skip
        "initial": dataclasses.asdict(scene.initial),
        "figure_times": list(scene.figure_times),
    }
    if scene.initial.kind == "random-sines":
        rec["initial"]["drawn"] = [list(m) for m in draw_modes(scene.initial, scene.dim)]
    return rec


def _stops(scene: Scene, position: Callable[[float], object]) -> tuple[list, dict]:
    """Every stop of the run in order (positions of the method) and the requested tau of each target stop."""
    end = position(scene.tau_end)
    targets = {position(t): t for t in scene.snapshots if 0 < position(t) <= end}
    ncheck = int(math.floor(scene.tau_end / scene.check_every + 1e-9))
    checks = {position(k * scene.check_every) for k in range(1, ncheck + 1)}
    stops = sorted({p for p in checks | set(targets) | {end} if p > position(0.0) and p <= end})
    return stops, targets


def _coupling_tail(closure: Closure, h: float, dtau: float, tau_end: float):
    """The bound on what the linear part can still do to xi-structure, relative to the uniform mode, from each
    stop on (solver/closure.XiGrowth: the sup over the rest of the run of int (Lambda_K - sigma_c), computed
    when a stop first asks; h, dtau are the grid's and the step's, kept for the record)."""
    from .closure import XiGrowth

    growth = XiGrowth(closure, tau_end)
    growth.spacing, growth.dtau = h, dtau
    return growth


# --- the run ----------------------------------------------------------------------------------------------
class Run(Lifecycle):
    """One run in its locked directory: the loop over stops, snapshots, checkpoints, the final status."""

    def __init__(self, scene: Scene, res: Resolution, directory: Path, stab: StabilityReport | None,
                 switch_tol: float | None, which: str | None, progress: bool | None) -> None:  # fmt: skip
        self.scene, self.res, self.dir, self.stab = scene, res, Path(directory), stab
        c = res.coefficients
        A0 = initial_field(scene.initial, scene.n, scene.dim, scene.extent)
        if scene.method == "spectral":
            self.method = SpectralMethod(A0, scene.dtau, c, scene.runaway, scene.extent)
        else:
            self.method = PaperMethod(A0, scene.dtau, scene.spacing, c, scene.runaway, which=which)
        self.full_shape = A0.shape
        self.stops, self.targets = _stops(scene, self.method.position)
        self.switch_tol = switch_tol if scene.dim == 2 else None
        self.a_scale = float(np.abs(A0).max()) or 1.0
        if self.switch_tol is not None:
            self.tail = _coupling_tail(c.closure, scene.spacing, scene.dtau, scene.tau_end)
        self.progress = Progress(scene.tau_end, enabled=progress)
        self.wall = 0.0
        self.series: dict[str, list[float]] = {"tau": [], "max_abs": [], "mean_abs": []}
        self.last_checkpoint_wall = 0.0
        self.summary: dict = {}
        sat = c.saturated_amplitude()
        grows = c.sigma_c > 0 and sat is not None and self.a_scale < FIGURE_LEVELS[0] * sat
        self.levels = [f * sat for f in FIGURE_LEVELS] if grows else []

    # -- records ------------------------------------------------------------------------------------------
    def new_summary(self, argv: list[str] | None) -> dict:
        sc, res = self.scene, self.res
        inputs = {"scene_file": Path(sc.path)} if sc.path and Path(sc.path).is_file() else {}
        return {
            "format": output.FORMAT,
            "scene": _scene_record(sc),
            "overrides": dict(sc.overrides),
            "coefficients": res.coefficients.as_dict(),
            "forced_past": list(res.forced),
            "convergence": res.convergence,
            "stability": self.stab.as_dict() if self.stab else {"method": sc.method, "note": "linear part exact"},
            "method": {"name": self.method.name, "dtau": sc.dtau, **self.method.kernel},
            "provenance": provenance.record(argv, inputs),
            "status": "running",
            "started": provenance.now(),
            "steps": 0,
            "tau_final": 0.0,
            "wall_time_s": 0.0,
            "snapshots": [],
            "not_reached": [],
            "steady": {
                "criterion": "max|dA/dtau| <= steady_tol * max|A| (finished-steady), max|A| <= zero_tol (decayed)",
                "reached": False,
                "tau": None,
                "ratio": None,
            },
            "model_reduction": {
                "criterion": "(P/U) e^g <= switch_tol: P the norm of the xi-structure, U the largest layering Fourier"
                " coefficient, g the closure.XiGrowth bound (linear rates relative to that mode, plus a nonlinear"
                " coupling bound) to tau_end, tested at every stop",
                "switch_tol": self.switch_tol,
                "enabled": self.switch_tol is not None,
                "switched": False,
                "tau": None,
            },
            "checkpoints": {"every_s": sc.checkpoint_every_s, "every_tau": sc.checkpoint_every_tau, "last_tau": None},
            "notes": paper_notes(sc, res),
        }

    def write_summary(self) -> None:
        s = self.summary
        s["steps"], s["tau_final"], s["wall_time_s"] = self.method.steps, self.method.tau, self.wall
        write_json(self.dir / "summary.json", s)

    def snapshot(self, kind: str, requested: float | None = None) -> None:
        A = self.method.field()
        if A.shape != self.full_shape:
            A = np.broadcast_to(A, self.full_shape)
        k = len(self.summary["snapshots"])
        name = f"fields/snap_{k:02d}.h5"
        sc, c = self.scene, self.res.coefficients
        z = -0.5 * sc.extent + sc.extent * np.arange(self.full_shape[1]) / self.full_shape[1]
        xi = z[: self.full_shape[0]] if self.full_shape[0] > 1 else np.zeros(1)
        (self.dir / "fields").mkdir(exist_ok=True)
        attrs = {
            "tau": self.method.tau, "step": self.method.steps, "kind": kind, "requested_tau": requested,
            "scene": sc.name, "model": sc.model, "equation": c.equation, "dim": sc.dim, "nu0": sc.nu0,
            "theta0": sc.theta0, "eps": sc.eps, "L": sc.box_height, "n": sc.n, "spacing": sc.spacing,
            "method": self.method.name, "coefficients": c.as_dict(), "shearband": provenance.package_version(),
            "git_commit": self.summary["provenance"]["git_commit"],
        }  # fmt: skip
        output.write_field(self.dir / name, A, xi, z, attrs)
        absA = np.abs(A)
        entry = {"tau": self.method.tau, "mean_abs": float(absA.mean()), "max_abs": float(absA.max()),
                 "step": self.method.steps, "kind": kind, "file": name}  # fmt: skip
        if requested is not None:
            entry["requested_tau"] = requested
        self.summary["snapshots"].append(entry)
        self.write_summary()

    def record_series(self) -> None:
        absA = np.abs(self.method.field())
        self.series["tau"].append(self.method.tau)
        self.series["max_abs"].append(float(absA.max()))
        self.series["mean_abs"].append(float(absA.mean()))

    def checkpoint(self) -> None:
        arrays, mstate = self.method.state()
        arrays = {**arrays, **{f"series_{k}": np.asarray(v) for k, v in self.series.items()}}
        s = self.summary
        state = {"method": mstate, "wall": self.wall, "snapshots": s["snapshots"], "steady": s["steady"],
                 "model_reduction": s["model_reduction"]}  # fmt: skip
        output.write_checkpoint(self.dir / output.CHECKPOINT, arrays, state)
        output.write_series(self.dir / output.SERIES, self.series)
        s["checkpoints"]["last_tau"] = self.method.tau
        self.last_checkpoint_wall = self.wall

    def restore(self) -> None:
        """Continue from the directory's checkpoint (the summary and series as they were then)."""
        arrays, state = output.read_checkpoint(self.dir / output.CHECKPOINT)
        self.method.restore(arrays, state["method"])
        self.wall = self.last_checkpoint_wall = float(state["wall"])
        self.series = {k: list(arrays[f"series_{k}"]) for k in self.series}
        for key in ("steady", "model_reduction"):
            self.summary[key] = state[key]
        self.summary["snapshots"] = [e for e in state["snapshots"] if e["kind"] != "interrupted"]
        for stale in (self.dir / "fields").glob("*"):
            if stale.name not in {Path(e["file"]).name for e in self.summary["snapshots"]}:
                stale.unlink()
        for tmp in self.dir.glob(".*.tmp"):
            tmp.unlink()

    # -- the loop -----------------------------------------------------------------------------------------
    def maybe_reduce(self) -> None:
        """Switch to the 1D equation on the xi-mean at the first stop where the xi-structure is, and stays, below
        switch_tol relative to the field. With A_hat the field's Fourier coefficients, P = (sum_{K_xi != 0}
        |A_hat|^2)^(1/2) the xi-structure and U the largest layering coefficient |A_hat(0, K_zeta*)|:

            (P / U) e^g <= switch_tol,   g: closure.XiGrowth bound from this stop to tau_end relative to the rate
                                         of the mode (0, K_zeta*), with L_N = 2 |G(R)| + 2 R |G'(R)|,
                                         R = max(max|A|^2, the saturated |A|^2), for the nonlinear coupling.

        The dropped xi-structure then stays below switch_tol of the field's norm (which is at least that of its
        mode (0, K_zeta*)) for the rest of the run, so the switch does not visibly change the solution."""
        red = self.summary["model_reduction"]
        if self.switch_tol is None or self.method.dim == 1:
            return
        A = self.method.field()
        Ahat = np.fft.fft2(A)
        P = float(np.sqrt(np.sum(np.abs(Ahat[1:]) ** 2)))
        j = int(np.argmax(np.abs(Ahat[0])))
        U = float(np.abs(Ahat[0, j]))
        if U == 0.0 or P > self.switch_tol * U:
            return
        from .spectral import wavenumbers

        c, sc = self.res.coefficients, self.scene
        nx, nz = getattr(self.method, "grid", A.shape)
        amax = float(np.abs(A).max())
        R = max(amax**2, c.saturated_state() or 0.0)
        L_N = 2 * abs(c.gain(R)) + 2 * R * abs(c.beta_bar + 2 * c.quintic * R)
        (kx, kx_odd), (kz, kz_odd) = wavenumbers(nx, sc.extent), wavenumbers(nz, sc.extent)
        per_mode = self.method.name != "paper" and c.closure.per_mode
        if self.method.name == "paper":  # the stencils' symbols (18)-(20), with the closure's D1, D2
            a, b, h = 2 * np.pi * np.arange(nx) / nx, 2 * np.pi * np.arange(nz) / nz, sc.spacing
            sa, sb = np.sin(a), np.sin(b)
            symbols = (4 * np.sin(a / 2) ** 2 / h**2, np.outer(sa, sb) / h**2, 4 * np.sin(b / 2) ** 2 / h**2)
        else:
            symbols = (kx**2, np.outer(kx_odd, kz_odd), kz**2)
        k_ref = 2 * np.pi * np.fft.fftfreq(A.shape[1], d=1.0 / A.shape[1])[j] / sc.extent
        ref = -c.D * (symbols[2][j] if self.method.name == "paper" else k_ref**2)  # rate - sigma_c of (0, K_zeta*)
        g = self.tail.bound(self.method.tau, c.D, kx, kz, L_N=2 * L_N, symbols=symbols, per_mode=per_mode,
                            reference=ref)  # fmt: skip
        bound = P / U * math.exp(min(g, 700.0))
        xi_var = float(np.abs(A - A.mean(axis=0, keepdims=True)).max())
        red["last_test"] = {"tau": self.method.tau, "xi_fraction": P / U, "growth_exponent": g}
        if bound > self.switch_tol:
            return
        self.method.reduce_to_1d()
        red.update({"switched": True, "tau": self.method.tau, "step": self.method.steps, "xi_variation": xi_var,
                    "xi_fraction": P / U, "xi_coupling_bound": bound, "growth_exponent": g, "reference_k_zeta": k_ref,
                    "nonlinear_rate_bound": L_N, "a_scale": amax, "wall_time_s_at_switch": self.wall,
                    "variant_after": self.method.kernel["variant"]})  # fmt: skip

    def steady(self) -> str | None:
        """finished-steady or decayed if the steady test passes at this stop, else None."""
        A = self.method.field()
        amax = float(np.abs(A).max())
        ratio = 0.0 if amax == 0.0 else float(np.abs(self.method.rhs()).max()) / amax
        st = self.summary["steady"]
        st["ratio"] = ratio
        if amax <= self.scene.zero_tol:
            st.update({"reached": True, "tau": self.method.tau, "max_abs": amax, "why": "max|A| <= zero_tol"})
            return "decayed"
        if ratio <= self.scene.steady_tol:
            st.update({"reached": True, "tau": self.method.tau, "max_abs": amax,
                       "why": "max|dA/dtau| <= steady_tol max|A|"})  # fmt: skip
            return "finished-steady"
        return None

    def loop(self, stop: interrupts.StopRequest) -> str:
        last_target = max(self.targets) if self.targets else None
        for position in self.stops:
            if position <= self.method.position(self.method.tau):
                continue
            t0 = time.perf_counter()
            try:
                self.method.advance_to(position)
            finally:
                self.wall += time.perf_counter() - t0
            self.record_series()
            self.progress.update(self.method.tau)
            done = sum(e["kind"] == "figure" for e in self.summary["snapshots"])
            if done < len(self.levels) and self.series["max_abs"][-1] >= self.levels[done]:
                self.snapshot("figure")
            if position in self.targets:
                self.snapshot("requested", self.targets[position])
            self.maybe_reduce()
            if last_target is None or position > last_target:
                status = self.steady()
                if status:
                    return status
            if self.interval_done(self.method.tau, stop):
                return "interrupted"
        return "tau-end"

    def cost(self) -> dict:
        steps = self.method.steps
        return {"us_per_step": 1e6 * self.wall / steps if steps else None}

    def make_figures(self) -> list[Path]:
        from . import figures

        return figures.make_all(self.dir)


def _resume_check(directory: Path, scene: Scene) -> None:
    check_resumable(directory, output.read_run(directory)["scene"], description(scene),
                    output.read_summary(directory).get("status"), directory / output.CHECKPOINT)  # fmt: skip


def run_scene(
    scene: Scene,
    out: Path | None = None,
    force: bool = False,
    progress: bool | None = None,
    closure: Closure | None = None,
    figures: bool = True,
    which: str | None = None,
    log: Callable[[str], None] | None = None,
    switch_tol: float | None = SWITCH_TOL,
    mode: str = "new",
    argv: list[str] | None = None,
) -> dict:
    """Run a validated scene in its run directory; returns the summary (also in DIR/summary.json).

    mode "new" (the directory must be missing or empty), "overwrite" or "resume". Raises SceneError,
    StabilityError, RunDirectoryError, ResumeError before any file is written; BlowUp after writing what
    was reached. An interrupt (SIGINT, SIGTERM) ends the run with status interrupted (summary["exit_status"]).
    """
    res = resolve(scene, closure, force=force)
    choice = None
    if scene.method == "auto":  # method, grid and step for time.tolerance from the work-precision model
        recorded = work_precision.recorded_choice(out) if mode == "resume" else None
        choice = work_precision.choose(scene, res.coefficients, recorded=recorded)
        scene, switch_tol = choice.scene, None  # the model was measured without the 2D -> 1D switch
    stab = check_stability(scene, res, force)
    directory = Path(out) if out is not None else default_directory(scene)
    with RunDirectory(directory, mode) as rd, interrupts.catching() as stop:
        if mode == "resume":
            _resume_check(rd.path, scene)
        run = Run(scene, res, rd.path, stab, switch_tol, which, progress)
        if choice is not None:
            run.method = choice.adopt(run.method)  # the chosen grid (fields still written on the scene's)

        def begin() -> None:
            if mode == "resume":
                run.resume(output.read_summary(rd.path))
            else:
                write_json(rd.path / MARKER, {"format": "shearband-run-description/1", "scene": description(scene),
                                              "overrides": dict(scene.overrides), "force": force})  # fmt: skip
                run.summary = run.new_summary(argv)
                if choice is not None:
                    run.summary["method_choice"] = choice.record
                    run.summary["notes"].append(choice.note())
                run.snapshot("initial")
                run.record_series()
                run.checkpoint()
                run.write_summary()
            if out is None:
                point_latest(rd.path)

        summary = run.execute(begin, stop, figures)
    if log:
        log(f"{scene.name}: {summary['status']} at tau = {run.method.tau:.6g} after {run.method.steps} steps"
            f" ({run.wall:.2f} s of stepping); outputs in {rd.path}")  # fmt: skip
    return summary


def cli(args) -> int:
    """`shearband run`: one-line errors on stderr; exit 0, 1 (blow-up, write failure), 2 (bad input), 130/143."""
    from .kernels import KernelError
    from .scene import load

    def start(mode: str, out: str | None) -> dict:
        scene = load(args.scene, args.set or [])
        return run_scene(scene, out=out, force=args.force, mode=mode, log=print, argv=sys.argv)

    return run_command("shearband run", args, start, (SceneError, StabilityError, KernelError, RunDirectoryError,
                                                       ResumeError))  # fmt: skip
