"""Scene files (TOML, in scenes/): a complete, validated description of one TDGL run.

    [scene]        name (a plain file name), title, description, model = "cubic" (Eq. 16) | "quintic" (Eq. 17),
                   dim = 2 | 1
    [physics]      nu0, theta0 (= 1), eps, L (box height in particle diameters; default 2/eps, the paper's box:
                   the scaled box is the square of side eps L, zeta in [-eps L/2, eps L/2)), or L_over_Lc
                   (L as a multiple of the critical box height L_c of solver/landau.critical_box)
    [grid]         n                       (n x n points, h = eps L / n; 1 x n if dim = 1)
    [time]         method = "paper" (RK4 + Eqs. (18)-(20)) | "spectral" (integrating-factor RK4, graded steps)
                   | "auto" (the cheaper of the two for `tolerance`), dtau (the step; spectral: the largest step),
                   tolerance, tau_end (the cap), snapshots = [...], steady_tol, zero_tol, check_every (tau),
                   runaway, checkpoint_every_s (wall seconds), checkpoint_every_tau
    [initial]      kind = "random-sines" | "uniform" | "file", amplitude, seed, modes, max_wavenumber, path
    [coefficients] source = "derived" | "explicit"; sigma_c, D, beta_bar, gamma_bar (or c3, c5: beta_bar = eps c3,
                   gamma_bar = eps c5); D1, D2 (numbers, or "derived"); closure = "adiabatic" (default in 2D) |
                   "hybrid-H1-H3" | "constant" (D1, D2 numbers; numbers alone also mean constant)
    [figures]      times = [...] (the snapshot times the maps show; default: chosen from the run)

Everything is checked before any work: an unknown table or key, a value of the wrong type or out of range,
snapshots past tau_end, a missing or not-yet-derived coefficient. Each refusal is a :class:`SceneError`
whose message says why.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from shearband.rundir import schema
from shearband.rundir.directory import RunDirectoryError, check_name

MODELS = ("cubic", "quintic")
SETTABLE = (
    "grid.n",
    "time.method",
    "time.tolerance",
    "time.tau_end",
    "time.dtau",
    "time.snapshots",
    "time.checkpoint_every_s",
    "time.checkpoint_every_tau",
    "initial.kind",
    "initial.amplitude",
    "initial.seed",
    "initial.path",
    "coefficients.sigma_c",
    "coefficients.D",
    "coefficients.D1",
    "coefficients.D2",
    "coefficients.beta_bar",
    "coefficients.gamma_bar",
    "coefficients.c3",
    "coefficients.c5",
    "coefficients.closure",
)
METHODS = ("paper", "spectral", "auto")
INITIAL_KINDS = ("random-sines", "uniform", "file")
COEFF_SOURCES = ("derived", "explicit")
CLOSURES = ("adiabatic", "hybrid-H1-H3", "constant")
MAX_SNAPSHOTS = 200
"""More requested snapshots than this are refused (each is a field file; the figures show a few)."""

_NUM = schema.NUMBER
_KEYS: dict[str, dict[str, tuple[type, ...]]] = {
    "scene": {"name": (str,), "title": (str,), "description": (str,), "model": (str,), "dim": (int,)},
    "physics": {"nu0": _NUM, "theta0": _NUM, "eps": _NUM, "L": _NUM, "L_over_Lc": _NUM},
    "grid": {"n": (int,)},
    "time": {
        **schema.RUN_TIME_KEYS,
        "method": (str,),
        "dtau": _NUM,
        "tolerance": _NUM,
        "runaway": _NUM,
    },
    "initial": {
        **schema.RANDOM_SINES_KEYS,
        "path": (str,),
    },
    "coefficients": {
        "source": (str,),
        "sigma_c": _NUM,
        "D": _NUM,
        "beta_bar": _NUM,
        "gamma_bar": _NUM,
        "c3": _NUM,
        "c5": _NUM,
        "D1": (*_NUM, str),
        "D2": (*_NUM, str),
        "closure": (str,),
    },
    "figures": {"times": (list,)},
}
_REQUIRED = {"scene": ("name", "model"), "physics": ("nu0", "eps"), "grid": ("n",), "time": ("dtau", "tau_end")}
_INTEGER_KEYS = ("grid.n", "initial.seed")
_TEXT_KEYS = ("time.method", "initial.kind", "initial.path", "coefficients.closure")


class SceneError(ValueError):
    """A scene that cannot be run as given; the message says why and what to change."""


@dataclass(frozen=True)
class InitialSpec:
    kind: str = "random-sines"
    amplitude: float = 0.01
    seed: int = 1
    modes: int = 16
    max_wavenumber: int = 10
    path: str = ""


@dataclass(frozen=True)
class Scene:
    """A validated scene; `overrides` holds the --set KEY=VALUE pairs applied (as given)."""

    name: str
    model: str
    nu0: float
    eps: float
    n: int
    dtau: float
    tau_end: float
    title: str = ""
    description: str = ""
    dim: int = 2
    theta0: float = 1.0
    L: float | None = None
    L_over_Lc: float | None = None
    method: str = "paper"
    tolerance: float | None = None
    snapshots: tuple[float, ...] = ()
    steady_tol: float = 1e-6
    zero_tol: float = 1e-12
    check_every: float = 0.01
    runaway: float = 1e6
    checkpoint_every_s: float = 60.0
    checkpoint_every_tau: float | None = None
    initial: InitialSpec = field(default_factory=InitialSpec)
    coeff_source: str = "derived"
    coeff_values: Mapping[str, float | str] = field(default_factory=dict)
    closure: str | None = None
    figure_times: tuple[float, ...] = ()
    overrides: Mapping[str, str] = field(default_factory=dict)
    path: str = ""

    @property
    def box_height(self) -> float:
        """L in particle diameters (the paper's box: 2 / eps)."""
        return 2.0 / self.eps if self.L is None else self.L

    @property
    def extent(self) -> float:
        """Side of the scaled box, eps L (2 for the paper's box [-1, 1)^2)."""
        return self.eps * self.L if self.L is not None else 2.0

    @property
    def spacing(self) -> float:
        """Grid spacing of the scaled box, eps L / n."""
        return self.extent / self.n

    @property
    def shape(self) -> tuple[int, int]:
        return (self.n, self.n) if self.dim == 2 else (1, self.n)

    def validate(self) -> Scene:
        """Range checks of everything that needs no coefficient table; returns self."""
        try:
            check_name(self.name)
        except RunDirectoryError as exc:
            raise SceneError(str(exc)) from None
        _check(self.model in MODELS, "scene.model", self.model, f"one of {', '.join(MODELS)}")
        _check(self.dim in (1, 2), "scene.dim", self.dim, "1 or 2")
        _check(0 < self.nu0 < 0.7, "physics.nu0", self.nu0, "0 < nu0 < 0.7 (g(nu) of Eq. (7) holds below 0.7)")
        _check(_finite(self.theta0) and self.theta0 > 0, "physics.theta0", self.theta0, "> 0")
        _check(0 < self.eps < 1, "physics.eps", self.eps, "0 < eps < 1 (the small parameter 2d/L)")
        if self.L is not None:
            _check(_finite(self.L) and 0 < self.L <= 1e9, "physics.L", self.L, "0 < L <= 1e9 particle diameters")
        if self.L_over_Lc is not None:
            _check(_finite(self.L_over_Lc) and 0 < self.L_over_Lc <= 1e3, "physics.L_over_Lc", self.L_over_Lc,
                   "0 < L/L_c <= 1000")  # fmt: skip
        _check(4 <= self.n <= 4096, "grid.n", self.n, "an integer 4 ... 4096")
        _check(self.method in METHODS, "time.method", self.method, f"one of {', '.join(METHODS)}")
        _check(_finite(self.dtau) and self.dtau > 0, "time.dtau", self.dtau, "> 0")
        if self.tolerance is not None:
            _check(_finite(self.tolerance) and 0 < self.tolerance < 1, "time.tolerance", self.tolerance, "0 < tol < 1")
        _check(self.method != "auto" or self.tolerance is not None, "time.tolerance", None, "a number for method auto")
        _check(_finite(self.tau_end) and self.tau_end > 0, "time.tau_end", self.tau_end, "> 0")
        _check(self.tau_end / self.dtau <= 1e9, "time.tau_end", self.tau_end, "at most 1e9 steps of dtau")
        for t in self.snapshots:
            _check(_finite(t) and t > 0, "time.snapshots", t, "times > 0")
            _check(t <= self.tau_end, "time.snapshots", t, f"times <= tau_end = {self.tau_end:g}")
        snaps = list(self.snapshots)
        _check(snaps == sorted(set(snaps)), "time.snapshots", snaps, "increasing")
        _check(len(snaps) <= MAX_SNAPSHOTS, "time.snapshots", f"{len(snaps)} times", f"at most {MAX_SNAPSHOTS}")
        for t in self.figure_times:
            _check(t in self.snapshots, "figures.times", t, "times among time.snapshots")
        _check(0 < self.steady_tol < 1, "time.steady_tol", self.steady_tol, "0 < tol < 1")
        _check(0 <= self.zero_tol < 1, "time.zero_tol", self.zero_tol, "0 <= tol < 1")
        _check(_finite(self.check_every) and self.check_every > 0, "time.check_every", self.check_every, "> 0")
        _check(_finite(self.runaway) and self.runaway > 0, "time.runaway", self.runaway, "a finite number > 0")
        _check(_finite(self.checkpoint_every_s) and self.checkpoint_every_s > 0, "time.checkpoint_every_s",
               self.checkpoint_every_s, "> 0 seconds")  # fmt: skip
        if self.checkpoint_every_tau is not None:
            _check(_finite(self.checkpoint_every_tau) and self.checkpoint_every_tau > 0, "time.checkpoint_every_tau",
                   self.checkpoint_every_tau, "> 0")  # fmt: skip
        self._validate_initial()
        self._validate_coefficients()
        return self

    def _validate_initial(self) -> None:
        ini = self.initial
        _check(ini.kind in INITIAL_KINDS, "initial.kind", ini.kind, f"one of {', '.join(INITIAL_KINDS)}")
        if ini.kind == "file":
            _check(bool(ini.path), "initial.path", ini.path, "the path of a field file (.h5) for kind 'file'")
            return
        _check(_finite(ini.amplitude) and ini.amplitude > 0, "initial.amplitude", ini.amplitude, "a number > 0")
        _check(ini.amplitude < self.runaway, "initial.amplitude", ini.amplitude, f"< time.runaway = {self.runaway:g}")
        _check(ini.seed >= 0, "initial.seed", ini.seed, "an integer >= 0")
        _check(1 <= ini.modes <= 10_000, "initial.modes", ini.modes, "an integer 1 ... 10000")
        _check(
            1 <= ini.max_wavenumber < self.n / 2,
            "initial.max_wavenumber",
            ini.max_wavenumber,
            f"1 <= m < n/2 = {self.n / 2:g} (K = 2 pi m / (eps L) must be resolved by the grid)",
        )

    def _validate_coefficients(self) -> None:
        _check(self.coeff_source in COEFF_SOURCES, "coefficients.source", self.coeff_source, "derived or explicit")
        if self.closure is not None:
            _check(self.closure in CLOSURES, "coefficients.closure", self.closure, f"one of {', '.join(CLOSURES)}")
        vals = self.coeff_values
        for k, v in vals.items():
            if isinstance(v, str):
                _check(k in ("D1", "D2") and v == "derived", f"coefficients.{k}", v, "a number (D1, D2: or 'derived')")
            else:
                _check(_finite(v), f"coefficients.{k}", v, "a finite number")
        for paper, own in (("beta_bar", "c3"), ("gamma_bar", "c5")):
            if paper in vals and own in vals:
                raise SceneError(f"coefficients.{paper} and coefficients.{own} name one number (beta_bar = eps c3,"
                                 " gamma_bar = eps c5): give one of them")  # fmt: skip
        if "D" in vals and not isinstance(vals["D"], str):
            _check(vals["D"] >= 0, "coefficients.D", vals["D"], ">= 0 (diffusion)")
        if self.coeff_source == "explicit":
            need = ["sigma_c", "D", "beta_bar", "D1", "D2"] + (["gamma_bar"] if self.model == "quintic" else [])
            missing = [k for k in need if k not in vals and not (k == "beta_bar" and "c3" in vals)
                       and not (k == "gamma_bar" and "c5" in vals)]  # fmt: skip
            if missing:
                names = ", ".join("coefficients." + k for k in missing)
                raise SceneError(f"coefficients.source = 'explicit' needs {names}")


def _finite(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _check(ok: bool, key: str, value: object, want: str) -> None:
    if not ok:
        raise SceneError(f"{key} = {value!r} is out of range: want {want}")


def parse_sets(sets: Sequence[str]) -> dict[str, object]:
    """--set KEY=VALUE pairs -> {key: typed value}; only the SETTABLE keys."""
    return schema.parse_sets(sets, SETTABLE, SceneError, integers=_INTEGER_KEYS, texts=_TEXT_KEYS,
                             words=dict.fromkeys(("coefficients.D1", "coefficients.D2"), ("derived",)))


def _check_document(doc: Mapping) -> dict:
    return schema.check_tables(doc, _KEYS, _REQUIRED, SceneError)


def _times(values: list, key: str) -> tuple[float, ...]:
    return schema.numbers(values, key, SceneError)


def _box_height(ph: Mapping) -> float | None:
    """physics.L, or physics.L_over_Lc times the critical box height at the scene's (nu0, theta0, eps)."""
    if "L" in ph and "L_over_Lc" in ph:
        raise SceneError("physics.L and physics.L_over_Lc both set: give one of them")
    if "L" in ph:
        return float(ph["L"])
    if "L_over_Lc" not in ph:
        return None
    from shearband.rundir.errors import ParameterError

    from .landau import critical_box

    ratio = float(ph["L_over_Lc"])
    if not (math.isfinite(ratio) and ratio > 0):
        raise SceneError(f"physics.L_over_Lc = {ratio!r} is out of range: want > 0")
    try:
        L_c = critical_box(float(ph["nu0"]), theta0=float(ph.get("theta0", 1.0)), eps=float(ph["eps"]))["L_c"]
    except ParameterError as exc:
        raise SceneError(f"physics.L_over_Lc: {exc}") from None
    return ratio * L_c


def from_dict(doc: Mapping, overrides: Mapping[str, object] | None = None, path: str = "") -> Scene:
    """Scene from a parsed TOML document plus --set overrides (c3 replaces beta_bar and back), validated."""
    doc = _check_document(doc)
    ov = dict(overrides or {})
    for key, value in ov.items():
        table, name = key.split(".", 1)
        body = doc.setdefault(table, {})
        twin = {"beta_bar": "c3", "c3": "beta_bar", "gamma_bar": "c5", "c5": "gamma_bar"}.get(name)
        if table == "coefficients" and twin:
            body.pop(twin, None)  # --set c3 replaces a scene's beta_bar, and the other way round
        body[name] = value
    s, ph, g, t = doc["scene"], doc["physics"], doc["grid"], doc["time"]
    ini, co, fig = doc.get("initial", {}), dict(doc.get("coefficients", {})), doc.get("figures", {})
    source = co.pop("source", "derived")
    closure = co.pop("closure", None)
    scene = Scene(
        name=s["name"],
        title=s.get("title", ""),
        description=s.get("description", ""),
        model=s["model"],
        dim=s.get("dim", 2),
        nu0=float(ph["nu0"]),
        theta0=float(ph.get("theta0", 1.0)),
        eps=float(ph["eps"]),
        L=_box_height(ph),
        L_over_Lc=float(ph["L_over_Lc"]) if "L_over_Lc" in ph else None,
        n=g["n"],
        method=t.get("method", "paper"),
        dtau=float(t["dtau"]),
        tolerance=float(t["tolerance"]) if "tolerance" in t else None,
        tau_end=float(t["tau_end"]),
        snapshots=_times(t.get("snapshots", []), "time.snapshots"),
        steady_tol=float(t.get("steady_tol", 1e-6)),
        zero_tol=float(t.get("zero_tol", 1e-12)),
        check_every=float(t.get("check_every", 0.01)),
        runaway=float(t.get("runaway", 1e6)),
        checkpoint_every_s=float(t.get("checkpoint_every_s", 60.0)),
        checkpoint_every_tau=float(t["checkpoint_every_tau"]) if "checkpoint_every_tau" in t else None,
        initial=InitialSpec(
            kind=ini.get("kind", "random-sines"),
            amplitude=float(ini.get("amplitude", 0.01)),
            seed=ini.get("seed", 1),
            modes=ini.get("modes", 16),
            max_wavenumber=ini.get("max_wavenumber", 10),
            path=ini.get("path", ""),
        ),
        coeff_source=source,
        coeff_values={k: (v if isinstance(v, str) else float(v)) for k, v in co.items()},
        closure=closure,
        figure_times=_times(fig.get("times", []), "figures.times"),
        overrides={k: str(v) for k, v in ov.items()},
        path=path,
    )
    return scene.validate()


def load(path: str | Path, sets: Sequence[str] = ()) -> Scene:
    """Read, override (--set KEY=VALUE) and validate a scene file."""
    doc = schema.read_toml(path, SceneError)
    return from_dict(doc, parse_sets(sets), path=str(path))


def with_overrides(scene: Scene, **changes: object) -> Scene:
    """A copy of a scene with fields replaced, validated again."""
    return replace(scene, **changes).validate()  # type: ignore[arg-type]
