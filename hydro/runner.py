"""`shearband hydro2d SCENE`: the 2D direct simulation of Eqs. (1)-(6) of a scene file, in a locked run directory.

Order of work: the scene and the run directory are validated (refusals before any output), run.json is written,
the initial state is made (hydro/scene.py) and written as the tau = 0 snapshot, then the run stops at every
multiple of time.check_every (tau) and every requested snapshot up to tau_end.  At every stop the series gets
the x-variance <(nu - <nu>_x)^2>_x (mean and max over y), the amplitude of the x-averaged profile and the
largest density disturbance.  After the last requested snapshot it ends at the first stop where

    max |nu - nu0| <= zero_tol                                                   (status decayed), or
    max_y |d<nu>_x/dtau| <= steady_tol max_y |<nu>_x - nu0| and
    max_y x-variance <= (steady_tol max_y |<nu>_x - nu0|)^2                       (status finished-steady),

else at tau_end (tau-end).  A blow-up ends it as blown-up, SIGINT / SIGTERM as interrupted (state saved, exit
130 / 143), a write error as failed.  A checkpoint (the band state, the integrator's time, step and remap
count, the series) is written at the start, every checkpoint_every_s of wall time or checkpoint_every_tau, and at
the end; `--resume DIR` continues from it to bit-identical fields.

Files (every one written whole: temporary name, then rename):

    run.json            the resolved scene (format "shearband-dns-run-description/1"); makes the folder a run
    summary.json        format "shearband-dns-run/1": status, scene, model (e, theta0, t_r, step lattice),
                        initial-state record, snapshots, not_reached, steady test, checkpoints, cost, provenance
    fields/snap_NN.h5   lab-frame fields nu, u (= u - eps y), w, theta (Ny, Nx), x, y, xi, zeta, the x-averaged
                        density ("profile"), <|nu - nu0|>_x ("abs_profile", the analogue of the paper's <|A|>_xi) and
                        the x-variance against y, parameters as attributes ("shearband-dns-field/1")
    checkpoint.h5       the band state S, the integrator and run-loop state
    series.h5           tau, t, x-variance (mean, max over y), profile amplitude, max |nu - nu0|, mass
    fig_*.png           hydro/figures.py, from these files only
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from shearband.rundir import interrupts, provenance
from shearband.rundir.directory import MARKER, RunDirectory, RunDirectoryError
from shearband.rundir.errors import BlowUp, ParameterError
from shearband.rundir.files import h5_replacing, json_safe, write_attrs, write_json
from shearband.rundir.lifecycle import (
    Lifecycle,
    ResumeError,
    check_resumable,
    default_directory,
    description,
    run_command,
)
from shearband.rundir.progress import Progress

from .hydro2d import ETDRK4, FIELDS, Hydro2D, run
from .output import (
    CHECKPOINT,
    FIELD_FORMAT,
    FORMAT,
    SERIES,
    read_series,
    read_snapshot,
    read_summary,
)
from .scene import DnsScene, DnsSceneError, initial_state, load, params

__all__ = ["CHECKPOINT", "FORMAT", "SERIES", "ResumeError", "add_arguments", "main", "read_series", "read_snapshot",
           "read_summary", "run_scene"]  # fmt: skip

SERIES_KEYS = ("tau", "t", "xvar_mean", "xvar_max", "profile_amp", "dnu_max", "mass")


# --- the run ----------------------------------------------------------------------------------------------
def diagnostics(model: Hydro2D, S: np.ndarray, lab: np.ndarray) -> dict:
    """x-averaged density profile, x-variance against y, and the scalars of the series."""
    prof = model.density_profile(S)
    xv = model.x_variance(S)
    return {"profile": prof, "x_variance": xv, "abs_profile": np.abs(lab[0] - model.nu0).mean(axis=1),
            "xvar_mean": float(xv.mean()), "xvar_max": float(xv.max()),
            "profile_amp": float(np.abs(prof - model.nu0).max()), "dnu_max": float(np.abs(lab[0] - model.nu0).max()),
            "mass": model.mass(S)}  # fmt: skip


class DnsRun(Lifecycle):
    """One DNS run in its locked directory: stops, snapshots, checkpoints, the final status."""

    def __init__(self, scene: DnsScene, directory: Path, progress: bool | None) -> None:
        self.scene, self.dir = scene, Path(directory)
        self.model = Hydro2D(params(scene))
        self.it: ETDRK4 | None = None
        self.eps2 = scene.eps**2
        taus = {round(k * scene.check_every, 12) for k in range(1, int(scene.tau_end / scene.check_every + 1e-9) + 1)}
        self.stops = sorted(taus | set(scene.snapshots) | {scene.tau_end})
        self.progress = Progress(scene.tau_end, enabled=progress)
        self.wall = 0.0
        self.last_checkpoint_wall = 0.0
        self.series: dict[str, list[float]] = {k: [] for k in SERIES_KEYS}
        self.prev_profile: np.ndarray | None = None
        self.summary: dict = {}

    @property
    def tau(self) -> float:
        return self.it.t * self.eps2

    def start(self) -> dict:
        S, rec = initial_state(self.scene, self.model)
        self.it = ETDRK4(self.model, S, cache_mb=self.scene.phi_cache_mb)
        return rec

    def model_record(self) -> dict:
        md, it = self.model, self.it
        return {"e": md.e, "one_minus_e": md.delta, "theta0": md.theta0, "Lx": md.Lx, "Ly": md.Ly, "Nx": md.Nx,
                "Ny": md.Ny, "modes": {"Mx": md.Mx, "My": md.My}, "t_r": md.t_r, "dt": it.dt, "h0": it.h0,
                "phases_per_period": it.P, "t_end": self.scene.t_end}  # fmt: skip

    def new_summary(self, argv: list[str] | None, init: dict) -> dict:
        sc = self.scene
        inputs = {"scene_file": Path(sc.path)} if sc.path and Path(sc.path).is_file() else {}
        return {
            "format": FORMAT,
            "scene": {**description(sc), "path": sc.path},
            "overrides": dict(sc.overrides),
            "model": self.model_record(),
            "initial_state": init,
            "provenance": provenance.record(argv, inputs),
            "status": "running",
            "started": provenance.now(),
            "steps": 0,
            "tau_final": 0.0,
            "t_final": 0.0,
            "wall_time_s": 0.0,
            "snapshots": [],
            "not_reached": [],
            "steady": {"criterion": "max|nu - nu0| <= zero_tol (decayed); max|d<nu>_x/dtau| <= steady_tol max|<nu>_x"
                       " - nu0| and max x-variance <= (steady_tol max|<nu>_x - nu0|)^2 (finished-steady)",
                       "reached": False, "tau": None, "ratio": None},  # fmt: skip
            "checkpoints": {"every_s": sc.checkpoint_every_s, "every_tau": sc.checkpoint_every_tau, "last_tau": None},
        }

    def write_summary(self) -> None:
        s = self.summary
        s["steps"], s["tau_final"], s["t_final"], s["wall_time_s"] = self.it.steps, self.tau, self.it.t, self.wall
        s["phi_cache"] = self.it.cache_info()
        write_json(self.dir / "summary.json", s)

    def snapshot(self, kind: str, requested: float | None = None, lab: np.ndarray | None = None) -> dict:
        md, it, sc = self.model, self.it, self.scene
        lab = it.lab_fields() if lab is None else lab
        dg = diagnostics(md, it.S, lab)
        k = len(self.summary["snapshots"])
        name = f"fields/snap_{k:02d}.h5"
        (self.dir / "fields").mkdir(exist_ok=True)
        attrs = {"format": FIELD_FORMAT, "tau": self.tau, "t": it.t, "step": it.steps, "remaps": it.remaps,
                 "frame_time": it.s, "kind": kind, "requested_tau": requested, "scene": sc.name, "nu0": md.nu0,
                 "theta0": md.theta0, "e": md.e, "eps": md.eps, "Lx": md.Lx, "Ly": md.Ly, "Nx": md.Nx, "Ny": md.Ny,
                 "dt": it.dt, "frame": "lab (u stored as u - eps y)", "shearband": provenance.package_version(),
                 "git_commit": self.summary["provenance"]["git_commit"]}  # fmt: skip
        with h5_replacing(self.dir / name) as f:
            for i, fld in enumerate(FIELDS):
                f.create_dataset(fld, data=lab[i])
            f.create_dataset("x", data=md.x)
            f.create_dataset("y", data=md.y)
            f.create_dataset("xi", data=md.eps * md.x)
            f.create_dataset("zeta", data=md.eps * md.y)
            f.create_dataset("profile", data=dg["profile"])
            f.create_dataset("x_variance", data=dg["x_variance"])
            f.create_dataset("abs_profile", data=dg["abs_profile"])
            write_attrs(f, attrs)
        entry = {"tau": self.tau, "t": it.t, "step": it.steps, "kind": kind, "file": name,
                 "xvar_max": dg["xvar_max"], "profile_amp": dg["profile_amp"], "dnu_max": dg["dnu_max"]}  # fmt: skip
        if requested is not None:
            entry["requested_tau"] = requested
        self.summary["snapshots"].append(entry)
        self.write_summary()
        return dg

    def record(self, lab: np.ndarray) -> dict:
        dg = diagnostics(self.model, self.it.S, lab)
        for k, v in (("tau", self.tau), ("t", self.it.t)):
            self.series[k].append(v)
        for k in SERIES_KEYS[2:]:
            self.series[k].append(dg[k])
        return dg

    def checkpoint(self) -> None:
        st = self.it.state()
        arrays = {"S": st.pop("S"), **{f"series_{k}": np.asarray(v, float) for k, v in self.series.items()}}
        if self.prev_profile is not None:
            arrays["prev_profile"] = self.prev_profile
        s = self.summary
        state = {"integrator": st, "wall": self.wall, "snapshots": s["snapshots"], "steady": s["steady"]}
        with h5_replacing(self.dir / CHECKPOINT) as f:
            for k, v in arrays.items():
                f.create_dataset(k, data=v)
            f.attrs["format"] = "shearband-dns-checkpoint/1"
            f.attrs["state"] = json.dumps(json_safe(state))
        with h5_replacing(self.dir / SERIES) as f:
            for k, v in self.series.items():
                f.create_dataset(k, data=np.asarray(v, float))
        s["checkpoints"]["last_tau"] = self.tau
        self.last_checkpoint_wall = self.wall

    def restore(self) -> None:
        """Continue from the directory's checkpoint (summary and series as they were then)."""
        with h5py.File(self.dir / CHECKPOINT, "r") as f:
            arrays = {k: np.array(f[k]) for k in f}
            state = json.loads(f.attrs["state"])
        self.it = ETDRK4(self.model, self.model.base_state(), cache_mb=self.scene.phi_cache_mb)
        self.it.set_state({**state["integrator"], "S": arrays["S"]})
        self.wall = self.last_checkpoint_wall = float(state["wall"])
        self.series = {k: list(arrays[f"series_{k}"]) for k in SERIES_KEYS}
        self.prev_profile = arrays.get("prev_profile")
        self.summary["steady"] = state["steady"]
        self.summary["snapshots"] = [e for e in state["snapshots"] if e["kind"] != "interrupted"]
        keep = {Path(e["file"]).name for e in self.summary["snapshots"]}
        for stale in (self.dir / "fields").glob("*"):
            if stale.name not in keep:
                stale.unlink()
        for tmp in self.dir.glob(".*.tmp"):
            tmp.unlink()

    def steady(self, dg: dict, dtau: float) -> str | None:
        sc, st = self.scene, self.summary["steady"]
        prev, self.prev_profile = self.prev_profile, dg["profile"]
        if dg["dnu_max"] <= sc.zero_tol:
            st.update({"reached": True, "tau": self.tau, "why": "max|nu - nu0| <= zero_tol"})
            return "decayed"
        if prev is None or dtau <= 0 or dg["profile_amp"] == 0.0:
            return None
        ratio = float(np.abs(dg["profile"] - prev).max()) / (dtau * dg["profile_amp"])
        st["ratio"] = ratio
        if ratio <= sc.steady_tol and dg["xvar_max"] <= (sc.steady_tol * dg["profile_amp"]) ** 2:
            st.update({"reached": True, "tau": self.tau, "why": "profile steady and homogeneous in x"})
            return "finished-steady"
        return None

    def loop(self, stop: interrupts.StopRequest) -> str:
        sc = self.scene
        last_target = max(sc.snapshots) if sc.snapshots else None
        prev_tau = self.tau
        for tau in self.stops:
            if tau <= self.tau * (1 + 1e-12):
                continue
            t0 = time.perf_counter()
            out: list[np.ndarray] = []
            try:
                run(self.it, [tau / self.eps2], lambda t, f, out=out: out.append(f))
            finally:
                self.wall += time.perf_counter() - t0
            dg = self.record(out[0])
            self.progress.update(self.tau, f"x-var {dg['xvar_max']:.2e}")
            if tau in sc.snapshots:
                self.snapshot("requested", tau, out[0])
            if last_target is None or tau > last_target:
                status = self.steady(dg, tau - prev_tau)
                if status:
                    return status
            else:
                self.prev_profile = dg["profile"]
            prev_tau = tau
            if self.interval_done(self.tau, stop):
                return "interrupted"
        return "tau-end"

    def cost(self) -> dict:
        steps = self.it.steps
        ms = 1e3 * self.wall / steps if steps else None
        grid = [self.model.Ny, self.model.Nx]
        return {"cost": {"steps": steps, "wall_time_s": self.wall, "ms_per_step": ms, "grid": grid}}

    def blow_up_record(self, exc: BlowUp) -> dict:
        if isinstance(exc.partial, dict):  # the last good state is what the summary's final fields show
            self.it.set_state(exc.partial)
        tau = None if exc.time is None else exc.time * self.eps2
        return {"step": exc.step, "t": exc.time, "tau": tau, "message": str(exc)}

    def make_figures(self) -> list[Path]:
        from . import figures

        return figures.make_all(self.dir)


def _resume_check(directory: Path, scene: DnsScene) -> None:
    check_resumable(directory, json.loads((directory / MARKER).read_text())["scene"], description(scene),
                    read_summary(directory).get("status"), directory / CHECKPOINT)  # fmt: skip


def run_scene(
    scene: DnsScene,
    out: Path | None = None,
    progress: bool | None = None,
    figures: bool = True,
    mode: str = "new",
    argv: list[str] | None = None,
    log: Callable[[str], None] | None = None,
) -> dict:
    """Run a validated DNS scene in its run directory; returns the summary (also in DIR/summary.json).

    mode "new" (the directory must be missing or empty), "overwrite" or "resume".  Raises DnsSceneError,
    RunDirectoryError, ResumeError before any file is written; BlowUp after writing what was reached.  SIGINT /
    SIGTERM end the run with status interrupted (summary["exit_status"] 130 / 143)."""
    directory = Path(out) if out is not None else default_directory(scene)
    with RunDirectory(directory, mode) as rd, interrupts.catching() as stop:
        if mode == "resume":
            _resume_check(rd.path, scene)
        r = DnsRun(scene, rd.path, progress)

        def begin() -> None:
            if mode == "resume":
                r.resume(read_summary(rd.path))
                return
            write_json(rd.path / MARKER, {"format": "shearband-dns-run-description/1", "scene": description(scene),
                                          "overrides": dict(scene.overrides)})  # fmt: skip
            t0 = time.perf_counter()
            init = r.start()
            init["wall_time_s"] = time.perf_counter() - t0
            r.summary = r.new_summary(argv, init)
            lab = r.it.lab_fields()
            r.snapshot("initial", lab=lab)
            r.prev_profile = r.record(lab)["profile"]
            r.checkpoint()
            r.write_summary()

        summary = r.execute(begin, stop, figures)
    if log:
        log(f"{scene.name}: {summary['status']} at tau = {r.tau:.6g} (t = {r.it.t:.6g}) after {r.it.steps} steps"
            f" ({r.wall:.2f} s of stepping); outputs in {rd.path}")  # fmt: skip
    return summary


# --- command line -----------------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of `shearband hydro2d`."""
    parser.add_argument("scene", help="path of the DNS scene file (scenes/dns-*.toml)")
    parser.add_argument("--out", help="run directory (default runs/<scene name>/<hash of the resolved scene>)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scene value (repeatable)")
    parser.add_argument("--overwrite", action="store_true", help="replace the run in a non-empty run directory")
    parser.add_argument("--resume", metavar="DIR", help="continue the interrupted or killed run in DIR")


def main(args: argparse.Namespace) -> int:
    """`shearband hydro2d`: one-line errors on stderr; exit 0, 1 (blow-up, write failure), 2 (bad input), 130/143."""

    def start(mode: str, out: str | None) -> dict:
        if mode == "resume" and getattr(args, "out", None) and os.path.abspath(args.out) != os.path.abspath(out):
            raise ParameterError("--resume DIR is the run directory: do not give another --out")
        return run_scene(load(args.scene, args.set or []), out=out, mode=mode, log=print, argv=sys.argv)

    return run_command("shearband hydro2d", args, start, (DnsSceneError, ParameterError, RunDirectoryError,
                                                          ResumeError))  # fmt: skip


def _standalone(argv: list[str] | None = None) -> int:
    """`python -m shearband.hydro.runner SCENE ...` (the same as `shearband hydro2d`)."""
    p = argparse.ArgumentParser(prog="shearband hydro2d", description=__doc__.splitlines()[0])
    add_arguments(p)
    return main(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(_standalone())
