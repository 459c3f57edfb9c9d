"""The commands a sweep can run: name -> (params -> flat dict of scalars, the source files it depends on).

Each :class:`Command` knows its parameters (name -> kind, for validating a sweep file before any work),
the function that runs one task, and the files whose content, with the package version, is its code
version: the Python modules reached by import from its entry modules inside ``shearband`` (found by
reading their ``import`` statements, so a new dependency is picked up by itself) plus listed data files.
"""

from __future__ import annotations

import ast
import hashlib
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent  # the folder holding solver/, hydro/, generated/, studies/, ...
PACKAGE = "shearband"


Kind = str  # "float" (int accepted, stored as float), "int", "str", "bool", "scalar" (any of those, as given)
KINDS = ("float", "int", "str", "bool", "scalar")


@dataclass(frozen=True)
class Command:
    """One runnable command of a sweep."""

    name: str
    run: Callable[[dict], dict]
    params: Callable[[], dict[str, Kind]]
    required: tuple[str, ...]
    modules: tuple[str, ...]  # entry modules; their shearband imports are followed
    data: tuple[str, ...] = ()  # further files (globs relative to ROOT) that change the results
    inputs: Callable[[dict], list[Path]] = field(default=lambda params: [])  # files named by the parameters
    plot_y: tuple[str, ...] = ()  # default result column(s) of the figure

    def source_files(self) -> list[str]:
        """Files (relative to ROOT) the command's results depend on, sorted."""
        files = set(_closure(self.modules)) | {"studies/tasks.py"}
        for pattern in self.data:
            matches = sorted(p.relative_to(ROOT).as_posix() for p in ROOT.glob(pattern))
            files.update(matches or [pattern])
        return sorted(files)

    def code_version(self) -> str:
        """sha256 over the source files (path and bytes; a missing one as missing) and the package version."""
        from shearband.solver import __version__

        h = hashlib.sha256(f"{PACKAGE} {__version__}\n".encode())
        for rel in self.source_files():
            path = ROOT / rel
            h.update(rel.encode() + b"\0")
            h.update(path.read_bytes() if path.is_file() else b"<missing>")
            h.update(b"\0")
        return h.hexdigest()


# --- dependency closure -----------------------------------------------------------------------------------
def _module_file(name: str) -> Path | None:
    """File of a shearband module, found in the source tree without importing anything."""
    parts = name.split(".")[1:]
    if not parts:
        return ROOT / "__init__.py" if (ROOT / "__init__.py").is_file() else None
    for path in (ROOT.joinpath(*parts).with_suffix(".py"), ROOT.joinpath(*parts, "__init__.py")):
        if path.is_file():
            return path
    return None


def _imports(name: str, path: Path) -> set[str]:
    """shearband modules imported anywhere in a module (top level or inside functions)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_bytes())):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.add(mod)
            found.update(f"{mod}.{a.name}" for a in node.names)  # `from pkg import module`
    return {m for m in found if m == PACKAGE or m.startswith(PACKAGE + ".")}


@cache
def _closure(entries: tuple[str, ...]) -> tuple[str, ...]:
    """Relative paths of the entry modules and every shearband module they import, transitively."""
    seen: dict[str, Path] = {}
    todo = list(entries)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        path = _module_file(name)
        if path is None:
            if name in entries:  # an entry module that does not exist (yet): fingerprint it as missing
                seen[name] = ROOT / (name.removeprefix(PACKAGE + ".").replace(".", "/") + ".py")
            continue
        seen[name] = path
        todo.extend(_imports(name, path))
    out = set()
    for path in seen.values():
        try:
            out.add(path.relative_to(ROOT).as_posix())
        except ValueError:  # outside the source tree
            continue
    return tuple(sorted(out))


# --- scalars ---------------------------------------------------------------------------------------------
def scalars(d: Mapping, prefix: str = "") -> dict[str, object]:
    """Flatten nested dicts to dotted keys, keeping scalar leaves only (numpy scalars made plain,
    complex numbers split into NAME_re and NAME_im; lists, arrays and other objects left out)."""
    out: dict[str, object] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(scalars(v, key + "."))
        elif isinstance(v, np.generic):
            out.update(scalars({k: v.item()}, prefix))
        elif isinstance(v, complex):
            out[key + "_re"], out[key + "_im"] = v.real, v.imag
        elif v is None or isinstance(v, bool | int | float | str):
            out[key] = v
    return out


# --- coefficients ----------------------------------------------------------------------------------------
COEFFICIENT_PARAMS = {"nu0": "float", "theta0": "float", "e": "float", "eps": "float", "L": "float"}


def coefficients(params: dict) -> dict:
    """TDGL coefficients at (nu0, theta0 | e, eps, L) from solver/landau.py; theta0 = 1 if neither theta0 nor e
    is given, as `shearband coefficients`."""
    from shearband.solver import landau

    p = dict(params)
    if "theta0" not in p and "e" not in p:
        p["theta0"] = 1.0
    return landau.coefficients(**p)


# --- hydro1d ---------------------------------------------------------------------------------------------
_HYDRO_SKIP = ("initial", "store_fields")


def _hydro_params() -> dict[str, Kind]:
    from dataclasses import fields

    from shearband.hydro.hydro1d import Hydro1DParams

    kinds = {"float": "float", "complex": "float", "int": "int", "str": "str", "bool": "bool"}
    out = {}
    for f in fields(Hydro1DParams):
        base = str(f.type).split("|")[0].strip()
        if f.name not in _HYDRO_SKIP and base in kinds:
            out[f.name] = kinds[base]
    return out


def hydro1d(params: dict) -> dict:
    """Direct simulation (hydro/hydro1d.py): the scalars of Result.summary(), the slow eigenvalue, and the
    final |A| with its growth rate over the last output interval."""
    from shearband.hydro import hydro1d as h

    res = h.simulate(h.Hydro1DParams(**params))
    out = scalars(res.summary())
    lam = res.info.get("slow_eigenvalue")
    if isinstance(lam, list | tuple) and len(lam) == 2:
        out["slow_eigenvalue_re"], out["slow_eigenvalue_im"] = float(lam[0]), float(lam[1])
    a = np.abs(res.A)
    out["abs_A_final"] = float(a[-1])
    ok = len(a) >= 2 and a[-1] > 0 and a[-2] > 0 and res.t[-1] > res.t[-2]
    out["growth_rate_final"] = float(np.log(a[-1] / a[-2]) / (res.t[-1] - res.t[-2])) if ok else None
    return out


# --- run (TDGL scene) ------------------------------------------------------------------------------------
def _run_params() -> dict[str, Kind]:
    from shearband.solver.scene import SETTABLE

    return {"scene": "str", **{k: "scalar" for k in SETTABLE}}


def _scene_file(params: dict) -> list[Path]:
    return [Path(params["scene"])]


def run(params: dict) -> dict:
    """A scene (path) with --set overrides (the other parameters) through the TDGL runner, into a
    temporary folder: the scalar leaves of summary.json and the final snapshot's max and mean |A|."""
    from shearband.solver import runner, scene

    p = dict(params)
    sc = scene.load(p.pop("scene"), [f"{k}={v}" for k, v in p.items()])
    with tempfile.TemporaryDirectory(prefix="shearband-sweep-") as tmp:
        summary = runner.run_scene(sc, out=Path(tmp), progress=False, figures=False)
    out = scalars(summary)
    if summary.get("snapshots"):
        last = summary["snapshots"][-1]
        out["final_max_abs"], out["final_mean_abs"] = last.get("max_abs"), last.get("mean_abs")
    return out


# --- the registry ----------------------------------------------------------------------------------------
COMMANDS: dict[str, Command] = {
    "coefficients": Command(
        name="coefficients",
        run=coefficients,
        params=lambda: dict(COEFFICIENT_PARAMS),
        required=("nu0",),
        modules=("shearband.solver.landau",),
        data=(),
        plot_y=("sigma_c",),
    ),
    "hydro1d": Command(
        name="hydro1d",
        run=hydro1d,
        params=_hydro_params,
        required=("nu0",),
        modules=("shearband.hydro.hydro1d",),
        plot_y=("abs_A_final",),
    ),
    "run": Command(
        name="run",
        run=run,
        params=_run_params,
        required=("scene",),
        modules=("shearband.solver.runner", "shearband.solver.scene"),
        data=("generated/*.json", "generated/*.pyx"),
        inputs=_scene_file,
        plot_y=("final_max_abs",),
    ),
}


# --- studies of the saturated bands (studies/bifurcation.py, studies/hysteresis.py) --------------------------
_BOX = {"nu0": "float", "L_over_Lc": "float", "N": "int", "theta0": "float", "eps": "float"}
STUDY_PARAMS: dict[str, dict[str, Kind]] = {
    "steady": {**_BOX, "step": "float"},
    "saturation": {**_BOX, "start": "str", "amplitude": "float", "integrator": "str", "t_end": "float",
                   "tol": "float", "dt": "float", "output_every": "float", "settle": "float"},  # fmt: skip
    "threshold": {**_BOX, "bisections": "int", "decide": "float", "tol": "float"},
    "landing": {**_BOX, "amplitude": "float", "integrator": "str", "dt": "float", "t_end": "float", "tol": "float",
                "settle": "float"},  # fmt: skip
}
_STUDY = {"steady": ("bifurcation", "steady_point"), "saturation": ("bifurcation", "saturation"),
          "threshold": ("hysteresis", "threshold_point"), "landing": ("hysteresis", "landing")}  # fmt: skip


def _study_task(name: str) -> Callable[[dict], dict]:
    module, function = _STUDY[name]

    def run(params: dict) -> dict:
        import importlib

        return getattr(importlib.import_module(f"shearband.studies.{module}"), function)(params)

    return run


COMMANDS.update({
    name: Command(
        name=name,
        run=_study_task(name),
        params=lambda name=name: dict(STUDY_PARAMS[name]),
        required=("nu0", "L_over_Lc"),
        modules=(f"shearband.studies.{_STUDY[name][0]}",),
        plot_y={"steady": ("dns_amplitude", "A_cubic_L", "A_quintic_L"), "saturation": ("A_final",),
                "threshold": ("threshold", "newton_lower"), "landing": ("A_final",)}[name],  # fmt: skip
    )
    for name in STUDY_PARAMS
})


def get(name: str) -> Command:
    """The command called name (KeyError if none)."""
    return COMMANDS[name]


def execute(name: str, params: dict) -> dict:
    """Run one task where it is scheduled: {status, error, wall_s, result}; never raises for the task's
    own failure (the error is its exception type and the first line of its message)."""
    import time

    t0 = time.perf_counter()
    try:
        result = scalars(COMMANDS[name].run(dict(params)))
        status, error = "ok", None
    except Exception as exc:  # noqa: BLE001 - a failed task is data, not a crash of the sweep
        first = (str(exc).strip().splitlines() or [""])[0]
        result, status, error = {}, "failed", f"{type(exc).__name__}: {first}" if first else type(exc).__name__
    return {"status": status, "error": error, "wall_s": time.perf_counter() - t0, "result": result}
