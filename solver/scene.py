"""Scene files (TOML, in scenes/): a validated description of one TDGL run.

    [scene]        name, title, description, model = "cubic" (Eq. 16) | "quintic" (Eq. 17), dim = 2 | 1
    [physics]      nu0, theta0 (= 1), eps
    [grid]         n                       (n x n points on the box [-1, 1)^2, h = 2/n; 1 x n if dim = 1)
    [time]         dtau, tau_end (the cap), snapshots = [...], steady_tol, zero_tol, check_every, runaway
    [initial]      kind = "random-sines" | "uniform", amplitude, seed, modes, max_wavenumber
    [coefficients] source = "derived" | "explicit"; sigma_c, D, beta_bar, gamma_bar (numbers override the
                   derived table), D1, D2 (numbers, or "derived")

Everything is checked before any work: an unknown table or key, a value of the wrong type or out of
range, the cubic equation where beta_bar > 0, a density where neither equation converges, a missing
or not-yet-derived coefficient. Each refusal is a :class:`SceneError` whose message says why.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from . import coefficients as coef

SETTABLE = (
    "grid.n",
    "time.tau_end",
    "time.dtau",
    "initial.kind",
    "initial.amplitude",
    "initial.seed",
    "coefficients.sigma_c",
    "coefficients.D",
    "coefficients.D1",
    "coefficients.D2",
    "coefficients.beta_bar",
    "coefficients.gamma_bar",
)
MODELS = ("cubic", "quintic")
INITIAL_KINDS = ("random-sines", "uniform")
COEFF_SOURCES = ("derived", "explicit")

_KEYS: dict[str, dict[str, tuple[type, ...]]] = {
    "scene": {"name": (str,), "title": (str,), "description": (str,), "model": (str,), "dim": (int,)},
    "physics": {"nu0": (float, int), "theta0": (float, int), "eps": (float, int)},
    "grid": {"n": (int,)},
    "time": {
        "dtau": (float, int),
        "tau_end": (float, int),
        "snapshots": (list,),
        "steady_tol": (float, int),
        "zero_tol": (float, int),
        "check_every": (float, int),
        "runaway": (float, int),
    },
    "initial": {
        "kind": (str,),
        "amplitude": (float, int),
        "seed": (int,),
        "modes": (int,),
        "max_wavenumber": (int,),
    },
    "coefficients": {
        "source": (str,),
        "sigma_c": (float, int),
        "D": (float, int),
        "beta_bar": (float, int),
        "gamma_bar": (float, int),
        "D1": (float, int, str),
        "D2": (float, int, str),
    },
}
_REQUIRED = {"scene": ("name", "model"), "physics": ("nu0", "eps"), "grid": ("n",), "time": ("dtau", "tau_end")}


class SceneError(ValueError):
    """A scene that cannot be run as given; the message says why and what to change."""


@dataclass(frozen=True)
class InitialSpec:
    kind: str = "random-sines"
    amplitude: float = 0.01
    seed: int = 1
    modes: int = 16
    max_wavenumber: int = 10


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
    snapshots: tuple[float, ...] = ()
    steady_tol: float = 1e-6
    zero_tol: float = 1e-12
    check_every: float = 0.01
    runaway: float = 1e6
    initial: InitialSpec = field(default_factory=InitialSpec)
    coeff_source: str = "derived"
    coeff_values: Mapping[str, float | str] = field(default_factory=dict)
    overrides: Mapping[str, str] = field(default_factory=dict)
    path: str = ""

    @property
    def h(self) -> float:
        return 2.0 / self.n

    @property
    def shape(self) -> tuple[int, int]:
        return (self.n, self.n) if self.dim == 2 else (1, self.n)

    def validate(self) -> Scene:
        """Range checks of everything that needs no coefficient table; returns self."""
        _check(self.model in MODELS, "scene.model", self.model, f"one of {', '.join(MODELS)}")
        _check(self.dim in (1, 2), "scene.dim", self.dim, "1 or 2")
        _check(0 < self.nu0 < 0.7, "physics.nu0", self.nu0, "0 < nu0 < 0.7 (g(nu) of Eq. (7) holds below 0.7)")
        _check(self.theta0 > 0, "physics.theta0", self.theta0, "> 0")
        _check(0 < self.eps < 1, "physics.eps", self.eps, "0 < eps < 1 (the small parameter 2d/L)")
        _check(4 <= self.n <= 4096, "grid.n", self.n, "an integer 4 ... 4096")
        _check(_finite(self.dtau) and self.dtau > 0, "time.dtau", self.dtau, "> 0")
        _check(_finite(self.tau_end) and self.tau_end > 0, "time.tau_end", self.tau_end, "> 0")
        _check(self.tau_end / self.dtau <= 1e9, "time.tau_end", self.tau_end, "at most 1e9 steps of dtau")
        for t in self.snapshots:
            _check(_finite(t) and t > 0, "time.snapshots", t, "times > 0")
        snaps = list(self.snapshots)
        _check(snaps == sorted(set(snaps)), "time.snapshots", snaps, "increasing")
        _check(0 < self.steady_tol < 1, "time.steady_tol", self.steady_tol, "0 < tol < 1")
        _check(0 <= self.zero_tol < 1, "time.zero_tol", self.zero_tol, "0 <= tol < 1")
        _check(self.check_every > 0, "time.check_every", self.check_every, "> 0")
        _check(_finite(self.runaway) and self.runaway > 0, "time.runaway", self.runaway, "a finite number > 0")
        ini = self.initial
        _check(ini.kind in INITIAL_KINDS, "initial.kind", ini.kind, f"one of {', '.join(INITIAL_KINDS)}")
        _check(_finite(ini.amplitude) and ini.amplitude > 0, "initial.amplitude", ini.amplitude, "a number > 0")
        _check(ini.amplitude < self.runaway, "initial.amplitude", ini.amplitude, f"< time.runaway = {self.runaway:g}")
        _check(ini.seed >= 0, "initial.seed", ini.seed, "an integer >= 0")
        _check(ini.modes >= 1, "initial.modes", ini.modes, "an integer >= 1")
        _check(
            1 <= ini.max_wavenumber < self.n / 2,
            "initial.max_wavenumber",
            ini.max_wavenumber,
            f"1 <= m < n/2 = {self.n / 2:g} (K = pi m must be resolved by the grid)",
        )
        _check(self.coeff_source in COEFF_SOURCES, "coefficients.source", self.coeff_source, "derived or explicit")
        for k, v in self.coeff_values.items():
            if isinstance(v, str):
                _check(k in ("D1", "D2") and v == "derived", f"coefficients.{k}", v, "a number (D1, D2: or 'derived')")
            else:
                _check(_finite(v), f"coefficients.{k}", v, "a finite number")
        for k in ("D",):
            if k in self.coeff_values and not isinstance(self.coeff_values[k], str):
                _check(self.coeff_values[k] >= 0, f"coefficients.{k}", self.coeff_values[k], ">= 0 (diffusion)")
        if self.coeff_source == "explicit":
            need = ["sigma_c", "D", "beta_bar", "D1", "D2"] + (["gamma_bar"] if self.model == "quintic" else [])
            missing = [k for k in need if k not in self.coeff_values]
            if missing:
                names = ", ".join("coefficients." + k for k in missing)
                raise SceneError(f"coefficients.source = 'explicit' needs {names}")
        return self


def _finite(x: float) -> bool:
    return isinstance(x, int | float) and math.isfinite(x)


def _check(ok: bool, key: str, value: object, want: str) -> None:
    if not ok:
        raise SceneError(f"{key} = {value!r} is out of range: want {want}")


def _parse_value(key: str, text: str) -> object:
    """Value of --set KEY=VALUE, typed as the scene file would type it."""
    if key in ("grid.n", "initial.seed"):
        try:
            return int(text)
        except ValueError:
            raise SceneError(f"--set {key}: want an integer, got {text!r}") from None
    if key == "initial.kind":
        return text
    if key in ("coefficients.D1", "coefficients.D2") and text == "derived":
        return text
    try:
        return float(text)
    except ValueError:
        extra = " or 'derived'" if key in ("coefficients.D1", "coefficients.D2") else ""
        raise SceneError(f"--set {key}: want a number{extra}, got {text!r}") from None


def parse_sets(sets: Sequence[str]) -> dict[str, object]:
    """--set KEY=VALUE pairs -> {key: typed value}; only the SETTABLE keys."""
    out: dict[str, object] = {}
    for item in sets:
        if "=" not in item:
            raise SceneError(f"--set wants KEY=VALUE, got {item!r}")
        key, text = (s.strip() for s in item.split("=", 1))
        if key not in SETTABLE:
            raise SceneError(f"--set {key}: not a settable key (settable: {', '.join(SETTABLE)})")
        out[key] = _parse_value(key, text)
    return out


def from_dict(doc: Mapping, overrides: Mapping[str, object] | None = None, path: str = "") -> Scene:
    """Scene from a parsed TOML document plus --set overrides, validated."""
    doc = {k: dict(v) if isinstance(v, Mapping) else v for k, v in doc.items()}
    for table, body in doc.items():
        if table not in _KEYS:
            raise SceneError(f"unknown table [{table}] (known: {', '.join(_KEYS)})")
        if not isinstance(body, dict):
            raise SceneError(f"[{table}] must be a table")
        for key, value in body.items():
            if key not in _KEYS[table]:
                raise SceneError(f"unknown key {table}.{key} (known in [{table}]: {', '.join(_KEYS[table])})")
            types = _KEYS[table][key]
            if isinstance(value, bool) or not isinstance(value, types):
                want = " or ".join(t.__name__ for t in types)
                raise SceneError(f"{table}.{key} = {value!r} has the wrong type: want {want}")
    for table, keys in _REQUIRED.items():
        for key in keys:
            if key not in doc.get(table, {}):
                raise SceneError(f"missing {table}.{key}")
    ov = dict(overrides or {})
    for key, value in ov.items():
        table, name = key.split(".", 1)
        doc.setdefault(table, {})[name] = value
    s, ph, g, t = doc["scene"], doc["physics"], doc["grid"], doc["time"]
    ini, co = doc.get("initial", {}), dict(doc.get("coefficients", {}))
    snaps = t.get("snapshots", [])
    for x in snaps:
        if isinstance(x, bool) or not isinstance(x, int | float):
            raise SceneError(f"time.snapshots must be numbers, got {x!r}")
    source = co.pop("source", "derived")
    scene = Scene(
        name=s["name"],
        title=s.get("title", ""),
        description=s.get("description", ""),
        model=s["model"],
        dim=s.get("dim", 2),
        nu0=float(ph["nu0"]),
        theta0=float(ph.get("theta0", 1.0)),
        eps=float(ph["eps"]),
        n=g["n"],
        dtau=float(t["dtau"]),
        tau_end=float(t["tau_end"]),
        snapshots=tuple(float(x) for x in snaps),
        steady_tol=float(t.get("steady_tol", 1e-6)),
        zero_tol=float(t.get("zero_tol", 1e-12)),
        check_every=float(t.get("check_every", 0.01)),
        runaway=float(t.get("runaway", 1e6)),
        initial=InitialSpec(
            kind=ini.get("kind", "random-sines"),
            amplitude=float(ini.get("amplitude", 0.01)),
            seed=ini.get("seed", 1),
            modes=ini.get("modes", 16),
            max_wavenumber=ini.get("max_wavenumber", 10),
        ),
        coeff_source=source,
        coeff_values={k: (v if isinstance(v, str) else float(v)) for k, v in co.items()},
        overrides={k: str(v) for k, v in ov.items()},
        path=path,
    )
    if not isinstance(scene.name, str) or not scene.name or "/" in scene.name:
        raise SceneError(f"scene.name = {scene.name!r}: want a non-empty name without '/'")
    return scene.validate()


def load(path: str | Path, sets: Sequence[str] = ()) -> Scene:
    """Read, override (--set KEY=VALUE) and validate a scene file."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"scene file {str(path)!r} not found")
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path.name}: not valid TOML ({exc})") from None
    return from_dict(doc, parse_sets(sets), path=str(path))


# --- coefficients -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Coefficients:
    """The numbers a run uses, and where each came from."""

    sigma_c: float
    D: float
    beta_bar: float
    gamma_bar: float | None
    eps: float
    d12: coef.D12Provider
    sources: Mapping[str, str]
    forced: tuple[str, ...] = ()  # refusals overridden by --force
    convergence: str = ""  # why a run that could diverge is allowed (sigma_c < 0, small initial data)

    def as_dict(self) -> dict:
        return {
            "sigma_c": self.sigma_c,
            "D": self.D,
            "beta_bar": self.beta_bar,
            "gamma_bar": self.gamma_bar,
            "eps": self.eps,
            "D1_D2": self.d12.describe(),
            "sources": dict(self.sources),
            "forced_past": list(self.forced),
            "convergence": self.convergence,
        }


def unstable_branch(sigma_c: float, beta_bar: float, gamma_eff: float) -> float | None:
    """|A| of the smallest uniform state sigma_c + beta_bar |A|^2 + gamma_eff |A|^4 = 0, if any (|A|^2 > 0)."""
    if gamma_eff == 0:
        s = -sigma_c / beta_bar if beta_bar != 0 else -1.0
        return math.sqrt(s) if s > 0 else None
    disc = beta_bar**2 - 4 * gamma_eff * sigma_c
    if disc < 0:
        return None
    roots = [(-beta_bar + sg * math.sqrt(disc)) / (2 * gamma_eff) for sg in (1, -1)]
    pos = [r for r in roots if r > 0]
    return math.sqrt(min(pos)) if pos else None


def allowed_decay(
    model: str, sigma_c: float, beta_bar: float, gamma_bar: float | None, eps: float, amplitude: float
) -> str:
    """Why a divergent-looking equation still converges from this data: sigma_c < 0 (A = 0 is stable) and
    max|A(0)| <= amplitude is below half the unstable uniform branch. Empty string if that does not hold."""
    g = eps * (gamma_bar or 0.0) if model == "quintic" else 0.0
    branch = unstable_branch(sigma_c, beta_bar, g)
    if sigma_c >= 0 or branch is None or amplitude > branch / 2:
        return ""
    return (
        f"sigma_c = {sigma_c:.6g} < 0 and max|A(0)| <= {amplitude:g} is below half the unstable uniform branch"
        f" |A| = {branch:.6g}: the run converges to A = 0 although the {model} equation diverges above it"
    )


def check_convergence(model: str, sigma_c: float, beta_bar: float, gamma_bar: float | None, eps: float) -> None:
    """Refuse an equation whose uniform amplitude cannot saturate (paper: Eq. (16) needs beta_bar < 0,
    Eq. (17) needs gamma_bar < 0 where beta_bar > 0)."""
    if model == "cubic":
        if beta_bar > 0:
            raise SceneError(
                f"the cubic equation (16) does not converge for beta_bar = {beta_bar:g} > 0 (subcritical:"
                " |A|^2 A drives blow-up); use scene.model = 'quintic' (Eq. (17)), which needs gamma_bar < 0"
            )
        if beta_bar == 0 and sigma_c > 0:
            raise SceneError(f"beta_bar = 0 with sigma_c = {sigma_c:g} > 0: the cubic equation grows without bound")
        return
    g = eps * (gamma_bar if gamma_bar is not None else 0.0)
    if g > 0 and beta_bar > 0:
        raise SceneError(
            f"neither equation converges: beta_bar = {beta_bar:g} > 0 and gamma_bar = {gamma_bar:g} > 0"
            " (the paper's dense regime nu0 > 0.275)"
        )
    if g > 0:
        raise SceneError(
            f"the quintic equation (17) does not converge for gamma_bar = {gamma_bar:g} > 0 (eps gamma_bar |A|^4 A"
            f" drives blow-up); with beta_bar = {beta_bar:g} <= 0 use scene.model = 'cubic' (Eq. (16))"
        )
    if g == 0:
        check_convergence("cubic", sigma_c, beta_bar, None, eps)


def resolve_coefficients(scene: Scene, d12: coef.D12Provider | None = None, force: bool = False) -> Coefficients:
    """The coefficients of a scene: the derived row with overrides, or the explicit numbers.

    A `d12` handed in (a hook d12(tau) -> (D1, D2)) replaces whatever the scene says about D1, D2.
    force=True turns the convergence refusal into a recorded warning (`Coefficients.forced`): the run
    then shows what the equation does, and blow-up detection stops it if it diverges.
    """
    vals = dict(scene.coeff_values)
    sources: dict[str, str] = {}
    row: dict = {}
    if scene.coeff_source == "derived":
        try:
            row = coef.lookup_row(scene.nu0, scene.theta0)
        except coef.CoefficientError as exc:
            raise SceneError(str(exc)) from None
    out: dict[str, float | None] = {}
    names = ["sigma_c", "D", "beta_bar"] + (["gamma_bar"] if scene.model == "quintic" else [])
    for k in names:
        if k in vals:
            out[k] = float(vals[k])
            sources[k] = "scene" if f"coefficients.{k}" not in scene.overrides else "override"
        elif row.get(k) is not None:
            # The table holds the coefficients of the density amplitude A (units of tau); Eqs. (16)-(17) are
            # written for the paper's rescaled amplitude A / eps^(1/2), whose cubic and quintic coefficients
            # are eps * beta_bar and eps * gamma_bar (see generated/coefficients.json "conventions").
            scale = scene.eps if k in ("beta_bar", "gamma_bar") else 1.0
            out[k] = scale * float(row[k])
            sources[k] = f"generated/coefficients.json (nu0 = {row['nu0']:g}, theta0 = {row.get('theta0', 1.0):g})"
            if scale != 1.0:
                sources[k] += f" times eps = {scene.eps:g} (amplitude A/eps^(1/2) of Eqs. (16)-(17))"
        else:
            raise SceneError(
                f"{k} at nu0 = {scene.nu0:g} is null in generated/coefficients.json (not derived yet):"
                f" set it, e.g. --set coefficients.{k}=VALUE, or wait for the derivation"
            )
    if scene.model == "cubic":
        g = vals.get("gamma_bar")
        if g is None and row.get("gamma_bar") is not None:
            g = scene.eps * float(row["gamma_bar"])
        out["gamma_bar"] = None if g is None else float(g)
    if out["D"] < 0:
        raise SceneError(f"D = {out['D']:g} < 0: backward diffusion, Eq. (16) is ill-posed")
    forced: list[str] = []
    convergence = ""
    try:
        check_convergence(scene.model, out["sigma_c"], out["beta_bar"], out["gamma_bar"], scene.eps)
    except SceneError as exc:
        convergence = allowed_decay(
            scene.model, out["sigma_c"], out["beta_bar"], out["gamma_bar"], scene.eps, scene.initial.amplitude
        )
        if not convergence and not force:
            raise SceneError(f"{exc} (--force runs it anyway)") from None
        if not convergence:
            forced.append(str(exc))
    if d12 is None:
        d1, d2 = vals.get("D1", "derived"), vals.get("D2", "derived")
        if scene.dim == 1 and "D1" not in vals and "D2" not in vals:
            d1 = d2 = 0.0  # no xi dependence: D1, D2 never enter
        if isinstance(d1, str) or isinstance(d2, str):
            if not (isinstance(d1, str) and isinstance(d2, str)):
                raise SceneError("D1 and D2 must both be 'derived' or both numbers")
            try:
                d12 = coef.derived_d12(scene.nu0, scene.theta0, scene.eps)
            except coef.CoefficientError as exc:
                raise SceneError(str(exc)) from None
            sources["D1_D2"] = "derived"
        else:
            d12 = coef.ConstantD12(float(d1), float(d2))
            sources["D1_D2"] = "override" if {"coefficients.D1", "coefficients.D2"} & set(scene.overrides) else "scene"
    else:
        sources["D1_D2"] = "hook"
    return Coefficients(
        sigma_c=out["sigma_c"],  # type: ignore[arg-type]
        D=out["D"],  # type: ignore[arg-type]
        beta_bar=out["beta_bar"],  # type: ignore[arg-type]
        gamma_bar=out["gamma_bar"],
        eps=scene.eps,
        d12=d12,
        sources=sources,
        forced=tuple(forced),
        convergence=convergence,
    )


def with_overrides(scene: Scene, **changes: object) -> Scene:
    """A copy of a scene with fields replaced, validated again."""
    return replace(scene, **changes).validate()  # type: ignore[arg-type]
