"""Scene files of the 2D direct simulation (TOML, scenes/dns-*.toml): one validated description of one DNS run.

    [scene]      name (a plain file name), title, description
    [physics]    nu0, theta0 | e (one of them; neither: theta0 = 1), eps, Lx, Ly (units of d; default 2/eps each,
                 the paper's square box, (xi, zeta) = eps (x, y) in [-1, 1)^2)
    [grid]       nx, ny (even, 8 ... 2048)
    [time]       dt (the largest step, units 2d/U; default 0.02 / eps), tau_end (the cap, tau = eps^2 t),
                 snapshots = [...] (tau), check_every (tau: the series cadence and the stops of the run),
                 steady_tol, zero_tol, checkpoint_every_s (wall seconds), checkpoint_every_tau
    [initial]    kind = "random-sines" | "band1d"
                 random-sines: the TDGL's initial data (solver/initial.py), A = amplitude sum_n w_n sin(K_xi,n xi
                   + K_zeta,n zeta) / sum_n w_n, K = 2 pi m / (eps L), |m| <= max_wavenumber, the same draws for the
                   same seed, as the density disturbance of the critical mode: nu - nu0 = A e^{i q_c zeta} + c.c. =
                   2 A cos(q_c zeta), q_c = 2 pi carrier / (eps L_y) (the TDGL amplitude is the density amplitude
                   of the critical layering mode, carrier = 1 in the paper's box and in the long box; carrier = 0
                   takes nu - nu0 = A).  Every Fourier mode of it is carried on the least stable slow eigenvector
                   of the linearised Eqs. (1)-(6) at its wavevector (density component 1) when field = "eigen",
                   on the density alone when field = "density"
                 band1d: the saturated 1D band (hydro/band.py: Newton's method on the steady Eqs. (1)-(6) with
                   d_x = 0 on hydro1d's band_n-point grid, started from the slow eigenmode band_mode with density
                   coefficient band_amplitude), plus the random sines above restricted to m_xi != 0
                   (x-dependent disturbances)
                 amplitude, seed, modes, max_wavenumber, carrier, field, band_amplitude, band_mode, band_n
    [numerics]   fft_workers, phi_cache_mb, resolution_tol, nu_limit
    [figures]    times = [...] (among time.snapshots; default the snapshots, at most 4; --set time.snapshots drops
                 the times it removes)

Every refusal is a :class:`DnsSceneError` (a ValueError) with a one-line message naming the key and its range.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from shearband.rundir import schema
from shearband.rundir.directory import RunDirectoryError, check_name
from shearband.rundir.errors import ParameterError

from .hydro2d import DT_EPS, PHI_CACHE_MB, Hydro2D, Hydro2DParams

__all__ = ["DnsScene", "DnsSceneError", "InitialSpec", "draw_modes", "from_dict", "initial_state", "load", "params"]

MAX_SNAPSHOTS = 200
INITIAL_KINDS = ("random-sines", "band1d")
INITIAL_FIELDS = ("eigen", "density")
SETTABLE = (
    "grid.nx",
    "grid.ny",
    "time.dt",
    "time.tau_end",
    "time.snapshots",
    "time.check_every",
    "time.checkpoint_every_s",
    "time.checkpoint_every_tau",
    "initial.amplitude",
    "initial.seed",
    "initial.field",
    "initial.band_amplitude",
    "numerics.fft_workers",
    "numerics.phi_cache_mb",
)
_NUM = schema.NUMBER
_KEYS: dict[str, dict[str, tuple[type, ...]]] = {
    "scene": {"name": (str,), "title": (str,), "description": (str,)},
    "physics": {"nu0": _NUM, "theta0": _NUM, "e": _NUM, "eps": _NUM, "Lx": _NUM, "Ly": _NUM},
    "grid": {"nx": (int,), "ny": (int,)},
    "time": {
        **schema.RUN_TIME_KEYS,
        "dt": _NUM,
    },
    "initial": {
        **schema.RANDOM_SINES_KEYS,
        "field": (str,),
        "band_amplitude": _NUM,
        "band_mode": (int,),
        "band_n": (int,),
        "carrier": (int,),
    },
    "numerics": {"fft_workers": (int,), "phi_cache_mb": _NUM, "resolution_tol": _NUM, "nu_limit": _NUM},
    "figures": {"times": (list,)},
}
_REQUIRED = {"scene": ("name",), "physics": ("nu0", "eps"), "grid": ("nx", "ny"), "time": ("tau_end",)}
_INTEGER_KEYS = ("grid.nx", "grid.ny", "initial.seed", "numerics.fft_workers")
_TEXT_KEYS = ("initial.field",)


class DnsSceneError(ValueError):
    """A DNS scene that cannot be run as given; the message is one line saying why and what to change."""


@dataclass(frozen=True)
class InitialSpec:
    kind: str = "random-sines"
    amplitude: float = 1e-3
    seed: int = 1
    modes: int = 16
    max_wavenumber: int = 10
    field: str = "eigen"
    band_amplitude: float = 1e-2
    band_mode: int = 1
    band_n: int = 32
    carrier: int = 1


@dataclass(frozen=True)
class DnsScene:
    """A validated DNS scene; ``overrides`` holds the --set KEY=VALUE pairs applied (as given)."""

    name: str
    nu0: float
    eps: float
    nx: int
    ny: int
    tau_end: float
    title: str = ""
    description: str = ""
    theta0: float | None = None
    e: float | None = None
    Lx: float | None = None
    Ly: float | None = None
    dt: float | None = None
    snapshots: tuple[float, ...] = ()
    check_every: float = 0.005
    steady_tol: float = 1e-6
    zero_tol: float = 1e-13
    checkpoint_every_s: float = 60.0
    checkpoint_every_tau: float | None = None
    initial: InitialSpec = field(default_factory=InitialSpec)
    fft_workers: int = 1
    phi_cache_mb: float = PHI_CACHE_MB
    resolution_tol: float | None = 1e-3
    nu_limit: float = 0.7
    figure_times: tuple[float, ...] = ()
    overrides: Mapping[str, str] = field(default_factory=dict)
    path: str = ""

    @property
    def t_end(self) -> float:
        """tau_end in units of 2d/U: t = tau / eps^2."""
        return self.tau_end / self.eps**2

    def validate(self) -> DnsScene:
        """Every range check (the model's own through Hydro2DParams.validate); returns self."""
        try:
            check_name(self.name)
        except RunDirectoryError as exc:
            raise DnsSceneError(str(exc)) from None
        try:
            params(self)
        except ParameterError as exc:
            raise DnsSceneError(_key_of(str(exc))) from None
        _check(_finite(self.tau_end) and self.tau_end > 0, "time.tau_end", self.tau_end, "> 0")
        dt = self.dt if self.dt is not None else DT_EPS / self.eps
        _check(self.t_end / dt <= 1e8, "time.tau_end", self.tau_end, f"at most 1e8 steps of dt = {dt:g}")
        for t in self.snapshots:
            _check(_finite(t) and 0 < t <= self.tau_end, "time.snapshots", t,
                   f"times in (0, tau_end = {self.tau_end:g}]")  # fmt: skip
        snaps = list(self.snapshots)
        _check(snaps == sorted(set(snaps)), "time.snapshots", snaps, "increasing")
        _check(len(snaps) <= MAX_SNAPSHOTS, "time.snapshots", f"{len(snaps)} times", f"at most {MAX_SNAPSHOTS}")
        _check(_finite(self.check_every) and 0 < self.check_every <= self.tau_end, "time.check_every",
               self.check_every, "0 < check_every <= tau_end")  # fmt: skip
        _check(self.tau_end / self.check_every <= 1e6, "time.check_every", self.check_every, "at most 1e6 checks")
        _check(_finite(self.steady_tol) and 0 < self.steady_tol < 1, "time.steady_tol", self.steady_tol, "0 < tol < 1")
        _check(_finite(self.zero_tol) and 0 <= self.zero_tol < 1, "time.zero_tol", self.zero_tol, "0 <= tol < 1")
        _check(_finite(self.checkpoint_every_s) and self.checkpoint_every_s > 0, "time.checkpoint_every_s",
               self.checkpoint_every_s, "> 0 seconds")  # fmt: skip
        if self.checkpoint_every_tau is not None:
            _check(_finite(self.checkpoint_every_tau) and self.checkpoint_every_tau > 0, "time.checkpoint_every_tau",
                   self.checkpoint_every_tau, "> 0")  # fmt: skip
        for t in self.figure_times:
            _check(t in self.snapshots, "figures.times", t, "times among time.snapshots")
        self._validate_initial()
        return self

    def _validate_initial(self) -> None:
        ini = self.initial
        _check(ini.kind in INITIAL_KINDS, "initial.kind", ini.kind, f"one of {', '.join(INITIAL_KINDS)}")
        _check(ini.field in INITIAL_FIELDS, "initial.field", ini.field, f"one of {', '.join(INITIAL_FIELDS)}")
        _check(_finite(ini.amplitude) and 0 < ini.amplitude < 0.1, "initial.amplitude", ini.amplitude,
               "0 < amplitude < 0.1 (a small density disturbance)")  # fmt: skip
        _check(ini.seed >= 0, "initial.seed", ini.seed, "an integer >= 0")
        _check(0 <= ini.carrier <= 64, "initial.carrier", ini.carrier, "an integer 0 ... 64 (0: no carrier)")
        _check(1 <= ini.modes <= 10_000, "initial.modes", ini.modes, "an integer 1 ... 10000")
        mmax = min((self.nx - 1) // 3, (self.ny - 1) // 3 - ini.carrier)
        _check(1 <= ini.max_wavenumber <= mmax, "initial.max_wavenumber", ini.max_wavenumber,
               f"1 ... {mmax} (the modes and their carrier shift inside the 2/3-rule band of the grid)")  # fmt: skip
        if ini.kind == "band1d":
            _check(_finite(ini.band_amplitude) and 0 < ini.band_amplitude < 0.2, "initial.band_amplitude",
                   ini.band_amplitude, "0 < band_amplitude < 0.2")  # fmt: skip
            _check(8 <= ini.band_n <= self.ny and ini.band_n % 2 == 0, "initial.band_n", ini.band_n,
                   f"even, 8 ... grid.ny = {self.ny}")  # fmt: skip
            _check(1 <= ini.band_mode <= (ini.band_n - 1) // 3, "initial.band_mode", ini.band_mode,
                   f"1 ... {(ini.band_n - 1) // 3}")  # fmt: skip


_PARAM_KEYS = {"nu0": "physics.nu0", "eps": "physics.eps", "theta0": "physics.theta0", "e": "physics.e",
               "Lx": "physics.Lx", "Ly": "physics.Ly", "Nx": "grid.nx", "Ny": "grid.ny", "Nx*Ny": "grid.nx*grid.ny",
               "dt": "time.dt", "nu_limit": "numerics.nu_limit", "resolution_tol": "numerics.resolution_tol",
               "fft_workers": "numerics.fft_workers"}  # fmt: skip


def _key_of(msg: str) -> str:
    """A model message 'name=value: ...' with the scene's key in place of the parameter name."""
    head, sep, rest = msg.partition("=")
    if sep and head in _PARAM_KEYS:
        return f"{_PARAM_KEYS[head]} = {rest}"
    return msg


def params(scene: DnsScene) -> Hydro2DParams:
    """The model parameters of a scene (validated: ParameterError)."""
    th = scene.theta0 if scene.theta0 is not None or scene.e is not None else 1.0
    p = Hydro2DParams(nu0=scene.nu0, eps=scene.eps, theta0=th, e=scene.e, Lx=scene.Lx, Ly=scene.Ly, Nx=scene.nx,
                      Ny=scene.ny, dt=scene.dt, nu_limit=scene.nu_limit, resolution_tol=scene.resolution_tol,
                      fft_workers=scene.fft_workers)  # fmt: skip
    if not (_finite(scene.phi_cache_mb) and 0 <= scene.phi_cache_mb <= 1e5):
        raise ParameterError(f"phi_cache_mb={scene.phi_cache_mb!r}: must satisfy 0 <= phi_cache_mb <= 1e5")
    return p.validate()


def _finite(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _check(ok: bool, key: str, value: object, want: str) -> None:
    if not ok:
        raise DnsSceneError(f"{key} = {value!r} is out of range: want {want}")


# --- initial data -----------------------------------------------------------------------------------------
def draw_modes(spec: InitialSpec, x_dependent_only: bool = False) -> list[tuple[int, int, float]]:
    """(m_xi, m_zeta, weight) of each sine from the seed alone, drawn as the TDGL draws them (solver/initial.py:
    m_xi, m_zeta uniform in [-M, M], weight 1 - U[0, 1), (0, 0) skipped); ``x_dependent_only`` also skips m_xi = 0."""
    rng = np.random.default_rng(spec.seed)
    M = spec.max_wavenumber
    out: list[tuple[int, int, float]] = []
    while len(out) < spec.modes:
        mx = int(rng.integers(-M, M + 1))
        mz = int(rng.integers(-M, M + 1))
        w = float(1.0 - rng.random())
        if (mx, mz) != (0, 0) and not (x_dependent_only and mx == 0):
            out.append((mx, mz, w))
    return out


def slow_eigenvector(model: Hydro2D, kx: float, ky: float) -> tuple[complex, np.ndarray]:
    """(lambda, v): the slow eigenvalue (of the two of smallest modulus) with the largest real part of L(K) at
    K = (kx, ky), and its eigenvector with density component 1."""
    lam, V = np.linalg.eig(model.linear_block(kx, ky))
    slow = np.argsort(np.abs(lam), kind="stable")[:2]
    i = slow[np.argmax(lam[slow].real)]
    return complex(lam[i]), V[:, i] / V[0, i]


def sine_modes(model: Hydro2D, spec: InitialSpec, x_dependent_only: bool = False) -> list[tuple[int, int, np.ndarray]]:
    """The Fourier modes of the random sines as (m, n, coefficient 4-vector), m >= 0 (module docstring): each
    drawn sine of the TDGL amplitude A times the carrier 2 cos(q_c zeta) is two density sines at (m_xi, m_zeta +-
    carrier); coincident labels are summed."""
    modes = draw_modes(spec, x_dependent_only)
    total = sum(w for _, _, w in modes)
    shifts = (spec.carrier, -spec.carrier) if spec.carrier else (0,)
    acc: dict[tuple[int, int], np.ndarray] = {}
    for mx0, mz0, w in modes:
        for shift in shifts:
            mx, mz = mx0, mz0 + shift
            c = spec.amplitude * w / total / 2j  # sin(theta) = (e^{i theta} - e^{-i theta}) / 2i
            if mx < 0 or (mx == 0 and mz < 0):
                mx, mz, c = -mx, -mz, -c
            if (mx, mz) == (0, 0):
                continue
            if mx > model.Mx or abs(mz) > model.My:
                raise DnsSceneError(f"initial.max_wavenumber = {spec.max_wavenumber}: the mode ({mx}, {mz}) is outside"
                                    f" the grid's band |m| <= {model.Mx}, |n| <= {model.My}")  # fmt: skip
            if spec.field == "eigen":
                _, v = slow_eigenvector(model, float(model.kx[mx]), 2.0 * math.pi * mz / model.Ly)
            else:
                v = np.array([1.0, 0.0, 0.0, 0.0])
            acc[(mx, mz)] = acc.get((mx, mz), 0.0) + c * v
    return [(m, n, v) for (m, n), v in sorted(acc.items())]


def sines_state(model: Hydro2D, spec: InitialSpec, x_dependent_only: bool = False) -> np.ndarray:
    """The band disturbance (4, 2My+1, Mx+1) of the random sines (module docstring), zero mean."""
    S = np.zeros((4,) + model.band_shape, complex)
    for m, n, v in sine_modes(model, spec, x_dependent_only):
        S += model.mode_state(m, n, v)
    return S


def band_1d(scene: DnsScene, model: Hydro2D) -> tuple[np.ndarray, dict]:
    """The saturated 1D band (hydro/band.py, Newton on the steady Eqs. (1)-(6) with d_x = 0) on the scene's L_y,
    as band state (4, 2My+1, Mx+1) centred at y = 0, and a record of it."""
    from .band import steady_band

    ini = scene.initial
    try:
        f, rec = steady_band(model.nu0, model.eps, model.Ly, e=model.e, N=ini.band_n, mode=ini.band_mode,
                             amplitude=ini.band_amplitude)  # fmt: skip
    except ParameterError as exc:
        raise DnsSceneError(f"initial.kind = 'band1d': {exc}") from None
    N = ini.band_n
    c = np.fft.rfft(f, axis=-1) / N * np.where(np.arange(N // 2 + 1) % 2 == 0, 1.0, -1.0)  # about the centre
    S = model.base_state()
    for n in range(1, min((N - 1) // 3, model.My) + 1):
        S[:, model.My + n, 0] = c[:, n]
        S[:, model.My - n, 0] = np.conj(c[:, n])
    for i in (1, 2, 3):
        S[i, model.My, 0] = c[i, 0].real
    return S, rec


def initial_state(scene: DnsScene, model: Hydro2D) -> tuple[np.ndarray, dict]:
    """The band state at t = 0 and a record of how it was made (drawn modes, the 1D band)."""
    ini = scene.initial
    if ini.kind == "random-sines":
        S = model.base_state() + sines_state(model, ini)
        return S, {"kind": ini.kind, "drawn": [list(m) for m in draw_modes(ini)]}
    S1, rec = band_1d(scene, model)
    S = S1 + sines_state(model, ini, x_dependent_only=True)
    return S, {"kind": ini.kind, "drawn": [list(m) for m in draw_modes(ini, True)], "band1d": rec}


# --- files ------------------------------------------------------------------------------------------------
def _check_document(doc: Mapping) -> dict:
    return schema.check_tables(doc, _KEYS, _REQUIRED, DnsSceneError)


def _times(values: list, key: str) -> tuple[float, ...]:
    return schema.numbers(values, key, DnsSceneError)


def _opt(d: Mapping, k: str) -> float | None:
    return float(d[k]) if k in d else None


def from_dict(doc: Mapping, overrides: Mapping[str, object] | None = None, path: str = "") -> DnsScene:
    """A scene from a parsed TOML document plus --set overrides, validated."""
    doc = _check_document(doc)
    ov = dict(overrides or {})
    for key, value in ov.items():
        table, name = key.split(".", 1)
        doc.setdefault(table, {})[name] = value
    s, ph, g, t = doc["scene"], doc["physics"], doc["grid"], doc["time"]
    ini, nm, fig = doc.get("initial", {}), doc.get("numerics", {}), doc.get("figures", {})
    d = InitialSpec()
    scene = DnsScene(
        name=s["name"],
        title=s.get("title", ""),
        description=s.get("description", ""),
        nu0=float(ph["nu0"]),
        theta0=_opt(ph, "theta0"),
        e=_opt(ph, "e"),
        eps=float(ph["eps"]),
        Lx=_opt(ph, "Lx"),
        Ly=_opt(ph, "Ly"),
        nx=g["nx"],
        ny=g["ny"],
        dt=_opt(t, "dt"),
        tau_end=float(t["tau_end"]),
        snapshots=_times(t.get("snapshots", []), "time.snapshots"),
        check_every=float(t.get("check_every", 0.005)),
        steady_tol=float(t.get("steady_tol", 1e-6)),
        zero_tol=float(t.get("zero_tol", 1e-13)),
        checkpoint_every_s=float(t.get("checkpoint_every_s", 60.0)),
        checkpoint_every_tau=_opt(t, "checkpoint_every_tau"),
        initial=InitialSpec(
            kind=ini.get("kind", d.kind),
            amplitude=float(ini.get("amplitude", d.amplitude)),
            seed=ini.get("seed", d.seed),
            modes=ini.get("modes", d.modes),
            max_wavenumber=ini.get("max_wavenumber", d.max_wavenumber),
            field=ini.get("field", d.field),
            band_amplitude=float(ini.get("band_amplitude", d.band_amplitude)),
            band_mode=ini.get("band_mode", d.band_mode),
            band_n=ini.get("band_n", d.band_n),
            carrier=ini.get("carrier", d.carrier),
        ),
        fft_workers=nm.get("fft_workers", 1),
        phi_cache_mb=float(nm.get("phi_cache_mb", PHI_CACHE_MB)),
        resolution_tol=_opt(nm, "resolution_tol") if "resolution_tol" in nm else 1e-3,
        nu_limit=float(nm.get("nu_limit", 0.7)),
        figure_times=tuple(t for t in _times(fig.get("times", []), "figures.times")
                           if "time.snapshots" not in ov or t in ov["time.snapshots"]),
        overrides={k: str(v) for k, v in ov.items()},
        path=path,
    )
    return scene.validate()


def parse_sets(sets: Sequence[str]) -> dict[str, object]:
    """--set KEY=VALUE pairs -> {key: typed value}; only the SETTABLE keys."""
    return schema.parse_sets(sets, SETTABLE, DnsSceneError, integers=_INTEGER_KEYS, texts=_TEXT_KEYS)


def load(path: str | Path, sets: Sequence[str] = ()) -> DnsScene:
    """Read, override (--set KEY=VALUE) and validate a scene file."""
    doc = schema.read_toml(path, DnsSceneError)
    return from_dict(doc, parse_sets(sets), path=str(path))


def with_overrides(scene: DnsScene, **changes: object) -> DnsScene:
    """A copy with fields replaced, validated again."""
    return replace(scene, **changes).validate()  # type: ignore[arg-type]
