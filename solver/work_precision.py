"""time.method = "auto": the method, grid and step that reach time.tolerance at the least modelled cost.

The error of a run is measured as `make bench` measures it (bench/accuracy.py `method_model`): at every
requested snapshot time,

    err = max_ij |A_ij - A_ref(xi_i, zeta_j)| / max |A_ref|,

A_ref a converged pseudo-spectral reference; the tolerance bounds the largest err over the snapshots. The
bench runs both methods through the run loop (its stops, the 2D -> 1D switch off) on the paper scenes and
band-demo and fits, per scene, the model in work_precision.json (shipped with the package):

    paper      err(n, dtau) = C_h h^2 + C_t dtau^4              h = eps L / n  (space-dominated at stable dtau)
    spectral   err(n, dt)   = S(n) + C_t dt^4                   dt the largest graded step, S(n) the space
                                                                error measured at the smallest dt (a table)
    cost       steps * n^2 * c(method, n)                       c: seconds per step per grid point, measured
                                                                in the same runs (log-log interpolation in n)

S(n) and C_h h^2 are the errors at a grid's smallest step (C_h the largest ratio over the grids fitted), C_t
the largest ratio of the time error (the difference to the same grid's smallest step) to the step^4, all
maxima over the snapshot times: by the triangle inequality the model bounds every run it was fitted on (it
errs on the safe side of its measurements, and is tight at them). The steps are counted exactly:
round(tau / dtau) for the paper's scheme, the graded schedule through the run's stops for the spectral
method (methods.graded_steps), both up to the last snapshot (the steady test after it is not modelled).

The choice. Candidates: the paper's scheme on the scene's own grid at the largest dtau the model and
PAPER_SAFETY times its RK4 stability bound allow; the spectral method on each measured grid size up to the
scene's n (and on the scene's n) at the largest dt_max the model allows (at most the largest measured).
A grid coarser than the scene's is allowed only if it resolves the initial data with margin (random sines:
n / 2 > ALIAS_MARGIN * max_wavenumber, so the cubic products of the initial band do not alias back onto it;
uniform data: any n; data from a file: the scene's n only); the run then computes on it and writes every
field on the scene's grid (the trigonometric interpolant, methods.resample). The cheapest candidate whose
modelled error is <= tolerance wins; a tolerance no candidate reaches, or below what the reference could
measure, is refused in one line.

Honesty. The constants depend on the solution. The model holds for the scenes it was measured on (matched
by everything that determines the solution: equation, coefficients and the D1, D2 closure, box, initial
data, check_every; numbers to SIGNATURE_RTOL), at snapshot times up to the latest measured, with the
solver code it was measured with. Any other scene gets the envelope of the measured scenes (the largest
constants), and the summary says the estimate does not hold there. The summary's "method_choice" records
that the error is a model estimate, not a measurement of the run, with every candidate considered.

The 2D -> 1D switch is off under auto: the model is measured without it, and the field it drops is not in
the modelled error (with a test against switch_tol max|A(0)|, on a decaying scene the dropped xi-dependence
is most of the field at the later snapshots: bench/accuracy.py `headline_comparison` measures it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shearband.rundir.files import json_safe

from .coefficients import Coefficients
from .methods import MIN_RATIO, TAU_RAMP, SpectralMethod, graded_steps
from .scene import Scene, SceneError, with_overrides
from .stepper import stability

FORMAT = "shearband-work-precision/1"
MODEL_PATH = Path(__file__).resolve().with_name("work_precision.json")
PAPER_SAFETY = 0.9
"""The paper's scheme runs at most at this fraction of its linear RK4 bound (the bench measured there)."""
ALIAS_MARGIN = 2
"""A coarser grid must have n / 2 > ALIAS_MARGIN * max_wavenumber of random-sine initial data."""
FLOOR_FACTOR = 3.0
"""Tolerances below FLOOR_FACTOR x the reference's own accuracy are refused: the bench could not measure them."""
SIGNATURE_RTOL = 1e-6
"""Numbers of a scene's signature that agree to this relative tolerance describe the same solution."""
SOURCES = ("spectral.py", "methods.py", "stepper.py")
"""Solver files whose change may change the measured errors and costs (their sha256 is in the model)."""
_ROUND = 1 - 1e-9  # the largest step is taken a hair inside the modelled tolerance (round-off)
NO_SWITCH = ("off under time.method = 'auto': the model was measured without it, and what it changes is not part of"
             " the modelled error")  # fmt: skip


# --- the model file ---------------------------------------------------------------------------------------
def load_model(path: Path | None = None) -> dict:
    """The work-precision model (work_precision.json); SceneError if it is missing or not of this format."""
    path = MODEL_PATH if path is None else Path(path)
    try:
        model = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SceneError(f"time.method = 'auto' needs the work-precision model {path.name} (`make bench` writes it):"
                         f" {exc}") from None  # fmt: skip
    if model.get("format") != FORMAT or not model.get("scenes"):
        raise SceneError(f"{path.name} is not a {FORMAT} model with measured scenes: rerun `make bench`")
    return model


def sources_sha256() -> dict[str, str]:
    """sha256 of the solver files the measured numbers depend on."""
    here = Path(__file__).resolve().parent
    return {f"solver/{name}": hashlib.sha256((here / name).read_bytes()).hexdigest() for name in SOURCES}


def signature(scene: Scene, c: Coefficients) -> dict:
    """What determines the solution and the run's stops, apart from the method, grid and step (JSON-plain)."""
    ini = dataclasses.asdict(scene.initial)
    if scene.initial.kind != "random-sines":
        ini = {k: ini[k] for k in ("kind", "amplitude", "path")}
    return json_safe({
        "model": scene.model,
        "dim": scene.dim,
        "nu0": scene.nu0,
        "theta0": scene.theta0,
        "eps": scene.eps,
        "extent": scene.extent,
        "initial": ini,
        "sigma_c": c.sigma_c,
        "D": c.D,
        "beta_bar": c.beta_bar,
        "quintic": c.quintic,
        "D1_D2": c.closure.describe(),
        "check_every": scene.check_every,
    })


def same_solution(a, b, rtol: float = SIGNATURE_RTOL) -> bool:
    """Two signatures of one solution: equal, numbers to a relative rtol (a regenerated table's last digits)."""
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return set(a) == set(b) and all(same_solution(a[k], b[k], rtol) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(same_solution(x, y, rtol) for x, y in zip(a, b, strict=True))
    num = (int, float)
    if isinstance(a, num) and isinstance(b, num) and not isinstance(a, bool) and not isinstance(b, bool):
        return math.isclose(a, b, rel_tol=rtol, abs_tol=0.0)
    return a == b


def signature_key(sig: Mapping) -> str:
    """16 hex digits of the sha256 of the signature's canonical JSON."""
    return hashlib.sha256(json.dumps(json_safe(sig), sort_keys=True).encode()).hexdigest()[:16]


# --- evaluating the model ---------------------------------------------------------------------------------
def _interp_loglog(table: list, n: float) -> tuple[float, bool]:
    """Log-log interpolation in a [[n, value], ...] table; clamped outside it (second value: clamped)."""
    pts = sorted((float(a), float(b)) for a, b in table)
    xs, ys = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    inside = pts[0][0] <= n <= pts[-1][0]
    return float(np.exp(np.interp(math.log(n), xs, ys))), not inside


def space_error(entry: Mapping, n: int) -> float | None:
    """S(n): the spectral space error measured on the largest measured grid <= n (None below the table)."""
    below = [(m, e) for m, e in entry["spectral"]["space_error"] if m <= n]
    return float(max(below)[1]) if below else None


def envelope(model: Mapping) -> dict:
    """The largest constants over the measured scenes (for a scene the model was not measured on)."""
    scenes = list(model["scenes"].values())
    space: dict[int, float] = {}
    for s in scenes:
        for m, e in s["spectral"]["space_error"]:
            space[int(m)] = max(space.get(int(m), 0.0), float(e))
    sizes = sorted(space)
    space_env = [[m, max(space[k] for k in sizes if k >= m)] for m in sizes]  # monotone: never better than coarser
    cost: dict[str, list] = {}
    for method in ("paper", "spectral"):
        by_n: dict[int, float] = {}
        for s in scenes:
            for m, v in s["cost"][method]:
                by_n[int(m)] = max(by_n.get(int(m), 0.0), float(v))
        cost[method] = [[m, by_n[m]] for m in sorted(by_n)]
    dts = [s["spectral"]["dt"] for s in scenes]
    return {
        "times": [min(max(s["times"]) for s in scenes)],
        "reference": {"floor": max(s["reference"]["floor"] for s in scenes)},
        "paper": {"C_h": max(s["paper"]["C_h"] for s in scenes), "C_t": max(s["paper"]["C_t"] for s in scenes)},
        "spectral": {"C_t": max(s["spectral"]["C_t"] for s in scenes), "space_error": space_env,
                     "dt": [max(d[0] for d in dts), min(d[1] for d in dts)]},  # fmt: skip
        "cost": cost,
    }


def basis(model: Mapping, scene: Scene, c: Coefficients) -> tuple[str, dict, list[str]]:
    """(name of the measured scene or "envelope", its model entry, why the model may not hold here)."""
    sig = signature(scene, c)
    name = next((k for k, s in model["scenes"].items() if same_solution(sig, s.get("signature_of"))), None)
    reasons = []
    if name is None:
        entry = envelope(model)
        reasons.append(f"not measured on this scene (measured: {', '.join(model['scenes'])}): the estimate is the"
                       " envelope of the measured scenes and may be far off")  # fmt: skip
        name = "envelope"
    else:
        entry = model["scenes"][name]
    t_max = max(entry["times"])
    if scene.snapshots and max(scene.snapshots) > t_max * (1 + 1e-12):
        reasons.append(f"snapshots after tau = {t_max:g}, the latest measured time (the estimate there is the one"
                       " measured up to it; on the measured scenes the error grows with tau)")  # fmt: skip
    changed = sorted(k for k, v in sources_sha256().items() if model.get("code", {}).get("sources_sha256", {}).get(k)
                     not in (None, v))  # fmt: skip
    if changed:
        reasons.append(f"{', '.join(changed)} changed since the model was measured: rerun `make bench`")
    return name, entry, reasons


def resolves(scene: Scene, n: int) -> bool:
    """May the run compute on an n-point grid (n <= the scene's n) and still represent its initial data?"""
    if n == scene.n:
        return True
    kind = scene.initial.kind
    if kind == "uniform":
        return n >= 4
    if kind == "random-sines":
        return n / 2 > ALIAS_MARGIN * scene.initial.max_wavenumber
    return False  # a field from a file: its content is not known to the model


def stop_times(scene: Scene, horizon: float) -> list[float]:
    """The run loop's stops up to `horizon`: every check_every, every snapshot, in increasing order."""
    k = int(math.floor(horizon / scene.check_every + 1e-9))
    stops = {round(i * scene.check_every, 12) for i in range(1, k + 1)} | {round(t, 12) for t in scene.snapshots}
    return sorted(t for t in stops | {round(horizon, 12)} if 0 < t <= horizon + 1e-12)


@dataclass(frozen=True)
class Candidate:
    """One (method, grid, step) the choice considered, with its modelled error and cost."""

    method: str
    n: int
    dtau: float
    steps: int
    error: float
    cost_s: float
    feasible: bool
    note: str = ""

    def record(self) -> dict:
        return {"method": self.method, "n": self.n, "dtau": self.dtau, "steps_to_last_snapshot": self.steps,
                "modelled_error": self.error, "modelled_cost_s": self.cost_s, "meets_tolerance": self.feasible,
                **({"note": self.note} if self.note else {})}  # fmt: skip


@dataclass
class Choice:
    """The outcome: the concrete scene to run (method and dtau set), the grid to compute on, the record."""

    scene: Scene
    chosen: Candidate
    candidates: list[Candidate] = field(default_factory=list)
    record: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.chosen.n

    def adopt(self, method):
        """The run's method on the chosen grid (the spectral method on a coarser grid; otherwise unchanged)."""
        if isinstance(method, SpectralMethod) and self.n != method.grid[1]:
            return SpectralMethod(method.field(), method.dtau, method.c, method.runaway, method.extent, grid=self.n)
        return method

    def note(self) -> str:
        """One line for the summary's notes."""
        c = self.chosen
        grid = f"n = {c.n}" + (f" (fields written on the scene's n = {self.scene.n})" if c.n != self.scene.n else "")
        b = self.record["basis"]
        holds = "" if b["holds"] else "; the model does not hold here: " + "; ".join(b["reasons"])
        return (f"time.method = auto, tolerance {self.record['tolerance']:g}: {c.method} on {grid}, dtau ="
                f" {c.dtau:.4g}; modelled error {c.error:.2g}, modelled cost {c.cost_s:.3g} s (a model estimate"
                f" measured on {b['scene']}, not a measured error of this run){holds}")  # fmt: skip


def _paper_candidate(scene: Scene, c: Coefficients, entry: Mapping, horizon: float, tol: float) -> Candidate:
    n, h = scene.n, scene.spacing
    e_space = entry["paper"]["C_h"] * h * h
    c_t = entry["paper"]["C_t"]
    bound = stability(scene.shape, h, scene.dtau, scene.tau_end, c).dtau_max
    cap = min(PAPER_SAFETY * bound, scene.check_every)
    dt_want = min(cap, ((tol - e_space) / c_t * _ROUND) ** 0.25) if e_space < tol and c_t > 0 else cap
    dtau = scene.check_every / math.ceil(scene.check_every / dt_want - 1e-9)  # lands on every check
    steps = max(1, round(horizon / dtau))
    per, out = _interp_loglog(entry["cost"]["paper"], n)
    err = e_space + c_t * dtau**4
    note = f"dtau <= {PAPER_SAFETY:g} x the RK4 bound {bound:.4g}" + ("; cost extrapolated in n" if out else "")
    return Candidate("paper", n, dtau, steps, err, steps * n * n * per, err <= tol, note)


def _spectral_candidates(scene: Scene, entry: Mapping, stops: list[float], tol: float) -> list[Candidate]:
    sp = entry["spectral"]
    dt_lo, dt_hi = sp["dt"]
    sizes = sorted({int(m) for m, _ in sp["space_error"] if m <= scene.n} | {scene.n})
    out = []
    for n in sizes:
        if not resolves(scene, n):
            continue
        S = space_error(entry, n)
        if S is None:
            continue
        dt = min(dt_hi, ((tol - S) / sp["C_t"] * _ROUND) ** 0.25) if S < tol and sp["C_t"] > 0 else dt_lo
        dt = dt_hi if S < tol and sp["C_t"] <= 0 else dt
        steps = graded_steps(stops, dt)
        per, extrapolated = _interp_loglog(entry["cost"]["spectral"], n)
        err = S + sp["C_t"] * dt**4
        notes = [f"space error measured on n = {max(m for m, _ in sp['space_error'] if m <= n)}"]
        if dt < dt_lo:
            notes.append(f"dt_max below the smallest measured {dt_lo:g} (fourth order assumed)")
        if extrapolated:
            notes.append("cost extrapolated in n")
        out.append(Candidate("spectral", n, dt, steps, err, steps * n * n * per, err <= tol, "; ".join(notes)))
    return out


def choose(scene: Scene, c: Coefficients, model: Mapping | None = None, recorded: Mapping | None = None) -> Choice:
    """The method, grid and step for scene.tolerance (SceneError, one line, if the model cannot reach it).

    `recorded`: the "method_choice" of a run being resumed; its choice is kept (the model may have changed)."""
    if recorded and recorded.get("chosen"):
        ch = recorded["chosen"]
        cand = Candidate(ch["method"], int(ch["n"]), float(ch["dtau"]), int(ch["steps_to_last_snapshot"]),
                         float(ch["modelled_error"]), float(ch["modelled_cost_s"]), bool(ch["meets_tolerance"]))
        concrete = with_overrides(scene, method=cand.method, dtau=cand.dtau)
        return Choice(concrete, cand, [], dict(recorded))
    tol = scene.tolerance
    if tol is None:
        raise SceneError("time.method = 'auto' needs time.tolerance")
    if scene.dim != 2:
        raise SceneError("time.method = 'auto': the work-precision model was measured on 2D scenes only;"
                         " choose time.method = 'paper' or 'spectral'")  # fmt: skip
    if not scene.snapshots:
        raise SceneError("time.method = 'auto' bounds the error at time.snapshots: give at least one snapshot time")
    model = load_model() if model is None else model
    name, entry, reasons = basis(model, scene, c)
    floor = FLOOR_FACTOR * entry["reference"]["floor"]
    if tol < floor:
        raise SceneError(f"time.tolerance = {tol:g} is below what the work-precision model could measure here"
                         f" ({floor:.1g}: {FLOOR_FACTOR:g} x its reference's accuracy); loosen it")  # fmt: skip
    horizon = max(scene.snapshots)
    stops = stop_times(scene, horizon)
    cands = [_paper_candidate(scene, c, entry, horizon, tol)] + _spectral_candidates(scene, entry, stops, tol)
    ok = [k for k in cands if k.feasible]
    if not ok:
        best = min(cands, key=lambda k: k.error)
        raise SceneError(f"time.tolerance = {tol:g} is out of reach of the work-precision model: its smallest"
                         f" modelled error is {best.error:.2g} ({best.method}, n = {best.n}); loosen time.tolerance"
                         " or choose time.method = 'paper' or 'spectral'")  # fmt: skip
    chosen = min(ok, key=lambda k: (k.cost_s, k.error))
    concrete = with_overrides(scene, method=chosen.method, dtau=chosen.dtau)
    record = {
        "requested": "auto",
        "tolerance": tol,
        "estimate": "model estimate (solver/work_precision.json), not a measured error of this run: err = max over"
        " the snapshot times of max|A - A_ref| / max|A_ref|",
        "chosen": chosen.record(),
        "computed_on": [chosen.n, chosen.n],
        "written_on": list(scene.shape),
        "interpolation": None if chosen.n == scene.n else "trigonometric interpolant of the computed field",
        "candidates": [k.record() for k in cands],
        "cost_horizon": f"stepping up to the last snapshot, tau = {horizon:g}",
        "basis": {"scene": name, "holds": not reasons, "reasons": reasons, "measured": model.get("measured"),
                  "code": model.get("code", {}).get("git_commit"), "machine": model.get("machine")},  # fmt: skip
        "model_reduction": NO_SWITCH,
        "schedule": {"tau_ramp": TAU_RAMP, "min_ratio": MIN_RATIO},
    }
    return Choice(concrete, chosen, cands, record)


def recorded_choice(directory: Path | None) -> dict | None:
    """The "method_choice" in a run directory's summary.json (None if there is none)."""
    if directory is None:
        return None
    try:
        return json.loads((Path(directory) / "summary.json").read_text()).get("method_choice")
    except (OSError, ValueError, AttributeError):
        return None
