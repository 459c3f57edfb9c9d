"""`shearband sweep SWEEP.toml`: many independent runs of one command on Dask, one tidy table, one figure.

Sweep file (TOML; unknown tables and keys, wrong types and bad axis specs are one-line errors)::

    [sweep]   name (required; no '/'), command (required: coefficients | hydro1d | run, see studies/tasks.py),
              title, description, output (folder; default sweeps/results/<name>, relative paths from the
              current directory), zip = [["a", "b"], ...] (axes that advance together, equal lengths)
    [fixed]   parameter = value, the same for every task
    [axes]    parameter = [v1, v2, ...]                  explicit values
              parameter = {linspace = [start, stop, num]}  num values, evenly spaced, endpoints included
              parameter = {logspace = [start, stop, num]}  num values, geometrically spaced from start to
                                                          stop (endpoints are values, not exponents)
              the tasks are the product of the axes (zipped axes count as one), last axis fastest
    [plot]    x (an axis; default the first), y (a result column or a list of them; default per command),
              logx, logy (booleans), title

Parameters are checked against the command (names and kinds) before any work; values out of range fail
their task, which is recorded and does not stop the sweep. Dotted parameters (`run`: "time.tau_end")
may be written quoted or as sub-tables ([fixed.time]). Spaced values are rounded to 12 significant
digits, so that keys and table entries read as written.

Outputs, in the output folder: results.parquet (one row per task: the parameters, status ok | failed,
error, wall_s, key, then the result fields; a result field named like a parameter is dropped if it
equals it in every row, else stored as result_<name>), <name>.png (the [plot] figure), sweep.json (what
was run, code version, counts) and cache/<key>.json (one per finished task). The key is the first 16
hex digits of sha256 over the command, its resolved parameters and its code version (studies/tasks.py:
sha256 over its source files and the package version), plus the content of any file a parameter names
(the `run` scene). A rerun executes only the tasks without a cache file; failed tasks are kept as
failed until a rerun with retry_failed (--retry-failed).
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import logging
import math
import os
import sys
import time
import tomllib
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, TYPE_CHECKING

from shearband.rundir.errors import ParameterError

from . import tasks as registry

if TYPE_CHECKING:  # heavy imports stay inside the functions that need them
    import pandas as pd

RESULTS = Path("sweeps/results")
TABLE = "results.parquet"
CACHE = "cache"
RECORD_FORMAT = "shearband-sweep-task/1"
BOOKKEEPING = ("status", "error", "wall_s", "key")

_KEYS: dict[str, dict[str, tuple[type, ...]]] = {
    "sweep": {
        "name": (str,),
        "command": (str,),
        "title": (str,),
        "description": (str,),
        "output": (str,),
        "zip": (list,),
    },
    "plot": {"x": (str,), "y": (str, list), "logx": (bool,), "logy": (bool,), "title": (str,)},
}
_TABLES = ("sweep", "fixed", "axes", "plot")
_SPECS = ("linspace", "logspace")
_SPEC_HELP = "want a list of values, {linspace = [start, stop, num]} or {logspace = [start, stop, num]}"


class SweepError(ParameterError):
    """A sweep file that cannot be run as given; the message is one line saying why."""


@dataclass(frozen=True)
class Plot:
    """Which result column(s) to draw against which axis."""

    x: str
    y: tuple[str, ...]
    logx: bool = False
    logy: bool = False
    title: str = ""


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: command, fixed parameters, axes (name -> values), zipped groups, plot."""

    name: str
    command: str
    fixed: dict[str, object]
    axes: dict[str, tuple]
    zip: tuple[tuple[str, ...], ...] = ()
    plot: Plot | None = None
    title: str = ""
    description: str = ""
    output: Path | None = None
    path: str = ""
    kinds: dict[str, str] = field(default_factory=dict)  # parameter -> kind

    def groups(self) -> list[tuple[str, ...]]:
        """The factors of the product, in axis order: a zip group at the place of its first axis."""
        out, placed = [], set()
        for name in self.axes:
            if name in placed:
                continue
            group = next((g for g in self.zip if name in g), (name,))
            out.append(group)
            placed.update(group)
        return out

    def tasks(self) -> list[dict[str, object]]:
        """Parameters of every task (axes first, in file order, then the fixed ones)."""
        groups = self.groups()
        out = []
        for combo in itertools.product(*(range(len(self.axes[g[0]])) for g in groups)):
            params: dict[str, object] = {}
            for g, i in zip(groups, combo, strict=True):
                for name in g:
                    params[name] = self.axes[name][i]
            out.append({**params, **self.fixed})
        return out

    def out_dir(self) -> Path:
        return self.output if self.output is not None else RESULTS / self.name


# --- reading and validating a sweep file -----------------------------------------------------------------
def _where(name: str, table: str) -> str:
    return f"{table}.{name}" if "." not in name and name.isidentifier() else f'{table}."{name}"'


def _coerce(where: str, value: object, kind: str) -> object:
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise SweepError(f"{where} = {value!r}: want a finite number")
        return float(value)
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise SweepError(f"{where} = {value!r}: want an integer")
        return value
    if kind == "str":
        if not isinstance(value, str):
            raise SweepError(f"{where} = {value!r}: want a string")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise SweepError(f"{where} = {value!r}: want true or false")
        return value
    if not isinstance(value, bool | int | float | str) or (isinstance(value, float) and not math.isfinite(value)):
        raise SweepError(f"{where} = {value!r}: want a number, a string or a boolean")
    return value


def _is_spec(value: object) -> bool:
    return isinstance(value, Mapping) and any(k in value for k in _SPECS)


def _flatten(table: str, body: Mapping, prefix: str = "") -> dict[str, object]:
    """Parameters of [fixed] / [axes], sub-tables joined with dots (axis specs kept whole)."""
    out: dict[str, object] = {}
    for k, v in body.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping) and not (table == "axes" and _is_spec(v)):
            out.update(_flatten(table, v, name + "."))
        else:
            out[name] = v
    return out


def _round(x: float) -> float:
    return float(f"{x:.12g}")


def _axis(name: str, spec: object, kind: str) -> tuple:
    where = _where(name, "axes")
    if isinstance(spec, list):
        if not spec:
            raise SweepError(f"{where} is empty: give at least one value")
        values = tuple(_coerce(f"{where}[{i}]", v, kind) for i, v in enumerate(spec))
    elif _is_spec(spec):
        assert isinstance(spec, Mapping)
        if len(spec) != 1:
            raise SweepError(f"{where} = {dict(spec)!r}: {_SPEC_HELP}")
        how, args = next(iter(spec.items()))
        ok = isinstance(args, list) and len(args) == 3
        if ok:
            start, stop, num = args
            ok = all(not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v) for v in args)
            ok = ok and isinstance(num, int) and num >= 1
        if not ok:
            raise SweepError(
                f"{where} = {{{how} = {args!r}}}: want [start, stop, num] with numbers, num an integer >= 1"
            )
        if kind not in ("float", "scalar"):
            raise SweepError(f"{where}: {how} gives real numbers, parameter {name} wants {kind} values: list them")
        if how == "logspace" and not (start > 0 and stop > 0):
            raise SweepError(f"{where} = {{logspace = {args!r}}}: start and stop must be > 0 (they are values)")
        if num == 1:
            raw = [float(start)]
        elif how == "linspace":
            raw = [start + (stop - start) * i / (num - 1) for i in range(num)]
        else:
            raw = [start * (stop / start) ** (i / (num - 1)) for i in range(num)]
        values = tuple(_round(v) for v in raw)
    else:
        raise SweepError(f"{where} = {spec!r}: {_SPEC_HELP}")
    seen = set()
    for v in values:
        token = json.dumps(v)
        if token in seen:
            raise SweepError(f"{where} repeats the value {v!r}")
        seen.add(token)
    return values


def _check_keys(table: str, body: Mapping) -> None:
    for key, value in body.items():
        if key not in _KEYS[table]:
            raise SweepError(f"unknown key {table}.{key} (known in [{table}]: {', '.join(_KEYS[table])})")
        types = _KEYS[table][key]
        if (isinstance(value, bool) and bool not in types) or not isinstance(value, types):
            raise SweepError(
                f"{table}.{key} = {value!r} has the wrong type: want {' or '.join(t.__name__ for t in types)}"
            )


def _unknown(name: str, table: str, command: str, kinds: Mapping[str, str]) -> SweepError:
    parent = name.rpartition(".")[0]
    if table == "axes" and parent in kinds:
        return SweepError(f"{_where(parent, 'axes')}: {_SPEC_HELP}")
    return SweepError(f"unknown parameter {_where(name, table)} for command {command} (known: {', '.join(kinds)})")


def from_dict(doc: Mapping, path: str = "") -> Sweep:
    """A sweep from a parsed TOML document, validated."""
    for table, body in doc.items():
        if table not in _TABLES:
            raise SweepError(f"unknown table [{table}] (known: {', '.join(_TABLES)})")
        if not isinstance(body, Mapping):
            raise SweepError(f"[{table}] must be a table")
    head = doc.get("sweep", {})
    _check_keys("sweep", head)
    for key in ("name", "command"):
        if key not in head:
            raise SweepError(f"missing sweep.{key}")
    name, command = head["name"], head["command"]
    if not name or "/" in name or name in (".", ".."):
        raise SweepError(f"sweep.name = {name!r}: want a non-empty name without '/'")
    if command not in registry.COMMANDS:
        raise SweepError(f"sweep.command = {command!r}: want one of {', '.join(registry.COMMANDS)}")
    cmd = registry.get(command)
    kinds = cmd.params()

    fixed_raw, axes_raw = _flatten("fixed", doc.get("fixed", {})), _flatten("axes", doc.get("axes", {}))
    fixed = {}
    for k, v in fixed_raw.items():
        if k not in kinds:
            raise _unknown(k, "fixed", command, kinds)
        fixed[k] = _coerce(_where(k, "fixed"), v, kinds[k])
    axes = {}
    for k, spec in axes_raw.items():
        if k not in kinds:
            raise _unknown(k, "axes", command, kinds)
        if k in fixed:
            raise SweepError(f"parameter {k} is both in [fixed] and in [axes]: give it once")
        axes[k] = _axis(k, spec, kinds[k])
    if not axes:
        raise SweepError("[axes] is empty: give at least one swept parameter")
    for k in cmd.required:
        if k not in fixed and k not in axes:
            raise SweepError(f"missing parameter {k} of command {command}: give it in [fixed] or [axes]")

    groups = []
    zipped: set[str] = set()
    for i, g in enumerate(head.get("zip", [])):
        if not (isinstance(g, list) and len(g) >= 2 and all(isinstance(a, str) for a in g)):
            raise SweepError(f"sweep.zip[{i}] = {g!r}: want a list of two or more axis names")
        for a in g:
            if a not in axes:
                raise SweepError(f"sweep.zip[{i}]: {a!r} is not an axis (axes: {', '.join(axes)})")
            if a in zipped:
                raise SweepError(f"sweep.zip: axis {a!r} is in more than one group")
            zipped.add(a)
        lengths = [len(axes[a]) for a in g]
        if len(set(lengths)) > 1:
            detail = ", ".join(f"{a}: {n}" for a, n in zip(g, lengths, strict=True))
            raise SweepError(f"sweep.zip[{i}]: zipped axes need equal lengths ({detail})")
        groups.append(tuple(g))

    body = doc.get("plot", {})
    _check_keys("plot", body)
    x = body.get("x", next(iter(axes)))
    if x not in axes:
        raise SweepError(f"plot.x = {x!r}: want an axis (axes: {', '.join(axes)})")
    y = body.get("y", list(cmd.plot_y))
    y = [y] if isinstance(y, str) else y
    if not y or not all(isinstance(c, str) and c for c in y):
        raise SweepError(f"plot.y = {body.get('y')!r}: want a result column name or a list of them")
    plot = Plot(x, tuple(y), body.get("logx", False), body.get("logy", False), body.get("title", ""))

    resolved = {**{k: kinds[k] for k in axes}, **{k: kinds[k] for k in fixed}}
    return Sweep(
        name=name,
        command=command,
        fixed=fixed,
        axes=axes,
        zip=tuple(groups),
        plot=plot,
        title=head.get("title", ""),
        description=head.get("description", ""),
        output=Path(head["output"]) if "output" in head else None,
        path=path,
        kinds=resolved,
    )


def load(path: str | Path) -> Sweep:
    """Read and validate a sweep file."""
    path = Path(path)
    if not path.is_file():
        raise SweepError(f"sweep file {str(path)!r} not found")
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path.name}: not valid TOML ({str(exc).splitlines()[0]})") from None
    return from_dict(doc, path=str(path))


# --- keys and the cache ----------------------------------------------------------------------------------
def _canonical(obj: object) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def task_key(command: str, params: Mapping[str, object], code_version: str, inputs: Sequence[Path] = ()) -> str:
    """Content address of a task: sha256 over command, parameters, code version and named input files."""
    h = hashlib.sha256(_canonical({"command": command, "params": dict(params), "code": code_version}).encode())
    for p in inputs:
        try:
            h.update(b"\0" + p.read_bytes())
        except OSError as exc:
            raise SweepError(f"input file {str(p)!r} of a {command} task cannot be read ({exc.strerror})") from None
    return h.hexdigest()[:16]


def _atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a temporary file in the same folder, then rename over path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _write_json(path: Path, data: object) -> None:
    _atomic(path, lambda tmp: tmp.write_text(json.dumps(data, indent=1) + "\n"))


def _read_record(path: Path, key: str) -> dict | None:
    try:
        rec = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(rec, dict) or rec.get("key") != key or rec.get("status") not in ("ok", "failed"):
        return None
    return rec


# --- progress --------------------------------------------------------------------------------------------
class Progress:
    """Progress on stderr: a one-line bar on a terminal; otherwise a line at every tenth of the tasks
    and for the first few failures. Always one summary line at the end."""

    MAX_FAILURE_LINES = 5

    def __init__(self, todo: int, stream: IO[str] | None = None, tty: bool | None = None):
        self.stream = sys.stderr if stream is None else stream
        self.tty = self.stream.isatty() if tty is None else tty
        self.todo, self.done, self.failed = todo, 0, 0
        self.t0, self.last = time.perf_counter(), 0.0

    def say(self, line: str) -> None:
        if self.tty:
            line = "\r" + line + "\x1b[K"
        self.stream.write(line + "\n")
        self.stream.flush()

    def update(self, where: Mapping[str, object], rec: Mapping) -> None:
        """One finished task; ``where`` names it (its axis values)."""
        self.done += 1
        elapsed = time.perf_counter() - self.t0
        if rec["status"] == "failed":
            self.failed += 1
            if self.failed <= self.MAX_FAILURE_LINES:
                at = ", ".join(f"{k}={v}" for k, v in where.items())
                self.say(f"  failed ({at}): {rec['error']}")
            elif self.failed == self.MAX_FAILURE_LINES + 1:
                self.say("  (further failures: see the status and error columns of the table)")
        if self.tty:
            if self.done == self.todo or elapsed - self.last >= 0.2:
                self.last = elapsed
                frac = self.done / self.todo
                bar = "#" * int(30 * frac)
                self.stream.write(
                    f"\r[{bar:<30s}] {self.done}/{self.todo}  failed {self.failed}  {elapsed:.1f} s\x1b[K"
                )
                self.stream.flush()
        elif any(self.done == math.ceil(self.todo * j / 10) for j in range(1, 11)):
            self.say(f"  {self.done}/{self.todo} done, {self.failed} failed, {elapsed:.1f} s")

    def close(self, summary: str) -> None:
        if self.tty and self.done:
            self.stream.write("\n")
        self.stream.write(summary + "\n")
        self.stream.flush()


# --- running ---------------------------------------------------------------------------------------------
@dataclass
class SweepReport:
    """What a sweep did: counts (executed counts only the tasks run this time), outputs, the table."""

    out: Path
    table_path: Path
    figure_path: Path | None
    total: int
    executed: int
    cached: int
    ok: int
    failed: int
    wall_s: float
    table: pd.DataFrame


def default_workers() -> int:
    return min(2, os.cpu_count() or 1)


def _run_local(todo: list, command: str, done: Callable[[str, dict], None]) -> None:
    for key, params in todo:
        done(key, registry.execute(command, params))


def _run_dask(todo: list, command: str, client, done: Callable[[str, dict], None]) -> None:
    from dask.distributed import as_completed

    tag = uuid.uuid4().hex[:8]
    futures = {client.submit(registry.execute, command, p, key=f"sweep-{k}-{tag}"): k for k, p in todo}
    try:
        for fut in as_completed(futures):
            key = futures[fut]
            try:
                rec = fut.result()
            except Exception as exc:  # noqa: BLE001 - the worker itself failed (killed, lost, unpicklable)
                first = (str(exc).strip().splitlines() or [""])[0]
                rec = {"status": "failed", "error": f"{type(exc).__name__}: {first}", "wall_s": math.nan, "result": {}}
            fut.release()
            done(key, rec)
    except BaseException:
        client.cancel(list(futures))
        raise


def run_sweep(
    sweep: Sweep,
    out: str | Path | None = None,
    client=None,
    scheduler: str | None = None,
    workers: int | None = None,
    retry_failed: bool = False,
    stream: IO[str] | None = None,
    tty: bool | None = None,
) -> SweepReport:
    """Run the tasks of a sweep that are not cached yet; write the table, the figure and sweep.json.

    Where: ``client`` (a dask.distributed.Client), else ``scheduler`` (an address), else a LocalCluster
    of ``workers`` processes with one thread each (default min(2, cpu count)); ``workers = 0`` runs in
    this process. No cluster is started when every task is cached.
    """
    t0 = time.perf_counter()
    out = Path(out) if out is not None else sweep.out_dir()
    cmd = registry.get(sweep.command)
    code = cmd.code_version()
    params_list = sweep.tasks()
    keys = [task_key(sweep.command, p, code, cmd.inputs(p)) for p in params_list]
    cache = out / CACHE
    records: dict[str, dict] = {}
    todo = []
    for key, params in zip(keys, params_list, strict=True):
        rec = _read_record(cache / f"{key}.json", key)
        if rec is not None and not (retry_failed and rec["status"] == "failed"):
            records[key] = rec
        else:
            todo.append((key, params))
    by_key = dict(zip(keys, params_list, strict=True))
    workers = default_workers() if workers is None else workers
    if client is not None:
        where = "the given client"
    elif scheduler:
        where = f"scheduler {scheduler}"
    elif workers == 0:
        where = "this process"
    else:
        where = f"a local cluster of {workers} worker process{'es' if workers > 1 else ''}"
    prog = Progress(len(todo), stream, tty)
    head = f"sweep {sweep.name}: {len(keys)} {sweep.command} tasks, {len(records)} cached, {len(todo)} to run"
    prog.say(head + (f" on {where}" if todo else ""))

    def done(key: str, rec: dict) -> None:
        rec = {
            "format": RECORD_FORMAT,
            "key": key,
            "command": sweep.command,
            "code_version": code,
            "params": by_key[key],
            **rec,
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        _write_json(cache / f"{key}.json", rec)
        records[key] = rec
        prog.update({k: by_key[key][k] for k in sweep.axes}, rec)

    if todo:
        if client is not None:
            _run_dask(todo, sweep.command, client, done)
        elif scheduler:
            from dask.distributed import Client

            try:
                c = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise SweepError(f"cannot connect to the scheduler at {scheduler} ({exc})") from None
            with c:
                _run_dask(todo, sweep.command, c, done)
        elif workers == 0:
            _run_local(todo, sweep.command, done)
        else:
            from dask.distributed import Client, LocalCluster

            try:
                cluster = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",
                    silence_logs=logging.ERROR,
                )
            except (OSError, RuntimeError) as exc:
                raise SweepError(f"the local cluster did not start ({exc}); --workers 0 runs in this process") from None
            with cluster, Client(cluster) as c:
                _run_dask(todo, sweep.command, c, done)

    ordered = [records[k] for k in keys]
    table = build_table(sweep, params_list, ordered)
    table_path = out / TABLE
    _atomic(table_path, lambda tmp: table.to_parquet(tmp, engine="pyarrow", index=False))
    n_ok = int((table["status"] == "ok").sum())
    n_failed = len(table) - n_ok
    _write_json(
        out / "sweep.json",
        {
            "name": sweep.name,
            "command": sweep.command,
            "title": sweep.title,
            "description": sweep.description,
            "sweep_file": sweep.path,
            "code_version": code,
            "source_files": cmd.source_files(),
            "fixed": sweep.fixed,
            "axes": {k: list(v) for k, v in sweep.axes.items()},
            "zip": [list(g) for g in sweep.zip],
            "tasks": len(keys),
            "ok": n_ok,
            "failed": n_failed,
            "table": TABLE,
            "figure": f"{sweep.name}.png" if sweep.plot else None,
        },
    )
    figure_path = None
    if sweep.plot is not None:
        figure_path = out / f"{sweep.name}.png"
        plot(table, sweep, figure_path)
    wall = time.perf_counter() - t0
    prog.close(
        f"sweep {sweep.name}: {len(keys)} tasks ({len(todo)} run, {len(keys) - len(todo)} cached):"
        f" {n_ok} ok, {n_failed} failed, {wall:.1f} s"
    )
    cached = len(keys) - len(todo)
    return SweepReport(out, table_path, figure_path, len(keys), len(todo), cached, n_ok, n_failed, wall, table)


# --- the table -------------------------------------------------------------------------------------------
def _column(values: list, nullable: bool = True):
    """A pandas array of one column: float64, Int64, boolean or str (nullable), or plain types if not."""
    import pandas as pd

    present = [v for v in values if v is not None]
    if not present:
        return pd.array([math.nan] * len(values), dtype="float64")
    if all(isinstance(v, bool) for v in present):
        return pd.array(values, dtype="boolean" if nullable else "bool")
    if all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pd.array(values, dtype="Int64" if nullable else "int64")
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return pd.array([math.nan if v is None else float(v) for v in values], dtype="float64")
    return pd.array([None if v is None else str(v) for v in values], dtype="str")


def _same(a: object, b: object) -> bool:
    if a is None or b is None:
        return True
    if isinstance(a, int | float) and isinstance(b, int | float) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0) or a == b
    return a == b


def build_table(sweep: Sweep, params_list: Sequence[Mapping], records: Sequence[Mapping]) -> pd.DataFrame:
    """One row per task: parameters, status, error, wall_s, key, result fields."""
    import pandas as pd

    cols: dict[str, object] = {}
    for name in sweep.kinds:
        cols[name] = _column([p[name] for p in params_list], nullable=False)
    cols["status"] = pd.array([r["status"] for r in records], dtype="str")
    cols["error"] = pd.array([r.get("error") for r in records], dtype="str")
    cols["wall_s"] = pd.array([r.get("wall_s") for r in records], dtype="float64")
    cols["key"] = pd.array([r["key"] for r in records], dtype="str")
    names: dict[str, None] = {}
    for r in records:
        names.update(dict.fromkeys(r.get("result", {})))
    for name in names:
        values = [r.get("result", {}).get(name) for r in records]
        if name in sweep.kinds:
            if all(_same(v, p[name]) for v, p in zip(values, params_list, strict=True)):
                continue
            cols[f"result_{name}"] = _column(values)
        elif name in BOOKKEEPING:
            cols[f"result_{name}"] = _column(values)
        else:
            cols[name] = _column(values)
    return pd.DataFrame(cols)


def read_table(path: str | Path) -> pd.DataFrame:
    """The table of a finished sweep (results.parquet, or its folder)."""
    import pandas as pd

    path = Path(path)
    return pd.read_parquet(path / TABLE if path.is_dir() else path, engine="pyarrow")


# --- the figure ------------------------------------------------------------------------------------------
LABELS = {
    "nu0": r"$\nu_0$",
    "theta0": r"$\theta_0$",
    "e": r"$e$",
    "eps": r"$\varepsilon$",
    "L": r"$L$",
    "q_c": r"$q_c$",
    "sigma_c": r"$\sigma_c$",
    "dsigma_dq": r"$d\sigma/dq\,|_{q_c}$",
    "D": r"$D$",
    "c3": r"$c_3$",
    "c5": r"$c_5$",
    "beta_bar": r"$\bar\beta$",
    "gamma_bar": r"$\bar\gamma$",
    "gap_ratio": "gap ratio",
    "N": r"$N$",
    "mode": r"$m$",
    "t_end": r"$t_\mathrm{end}$",
    "amplitude": r"$|A(0)|$",
    "abs_A_final": r"$|A(t_\mathrm{end})|$",
    "abs_A_initial": r"$|A(0)|$",
    "growth_rate_final": r"$d\ln|A|/dt$ (last interval)",
    "slow_eigenvalue_re": r"$\mathrm{Re}\,\lambda_\mathrm{slow}$",
    "mean_theta_final": r"$\langle\theta\rangle(t_\mathrm{end})$",
    "final_max_abs": r"$\max|A|$ (final)",
    "final_mean_abs": r"$\langle|A|\rangle$ (final)",
    "tau_final": r"$\tau_\mathrm{final}$",
    "time.tau_end": r"$\tau_\mathrm{end}$",
    "time.dtau": r"$\Delta\tau$",
    "grid.n": r"$n$",
    "initial.amplitude": r"$A_0$",
    "coefficients.sigma_c": r"$\sigma_c$",
    "coefficients.beta_bar": r"$\bar\beta$",
    "coefficients.gamma_bar": r"$\bar\gamma$",
    "coefficients.D": r"$D$",
}


def label(name: str) -> str:
    """Axis label of a column: mathtext for the model's symbols, else the name."""
    return LABELS.get(name, name.replace("$", r"\$"))


def _fmt(v: object) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def plot(table: pd.DataFrame, sweep: Sweep, path: Path) -> Path:
    """Each plot.y column against plot.x (one panel per column, one line per value of the other axes,
    failed tasks as red crosses on the x axis); PNG written atomically."""
    import numpy as np
    import pandas as pd
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    spec = sweep.plot
    assert spec is not None
    ok = table[table["status"] == "ok"]
    for y in spec.y:
        if y not in table.columns:
            if len(ok):
                known = [c for c in table.columns if c not in BOOKKEEPING and c not in sweep.kinds]
                raise SweepError(f"plot.y: no result column {y!r} (result columns: {', '.join(known)})")
        elif not (pd.api.types.is_numeric_dtype(table[y]) or pd.api.types.is_bool_dtype(table[y])):
            raise SweepError(f"plot.y: column {y!r} is not numeric")
    x = spec.x
    categorical = not pd.api.types.is_numeric_dtype(table[x])
    cats = list(dict.fromkeys(table[x])) if categorical else []

    def xs(frame: pd.DataFrame) -> np.ndarray:
        vals = frame[x].tolist()
        return np.array([cats.index(v) for v in vals] if categorical else vals, dtype=float)

    with_x = next((g for g in sweep.zip if x in g), (x,))
    others = [a for a in sweep.axes if a not in with_x]
    groups = list(ok.groupby(others, sort=False)) if others else [((), ok)]
    fig = Figure(figsize=(6.4, 1.0 + 2.4 * len(spec.y)), layout="constrained")
    FigureCanvasAgg(fig)
    panels = fig.subplots(len(spec.y), 1, sharex=True, squeeze=False)[:, 0]
    failed = table[table["status"] != "ok"]
    colors = [f"C{i % 10}" for i in range(len(groups))]
    for ax, y in zip(panels, spec.y, strict=True):
        for (gkey, frame), color in zip(groups, colors, strict=True):
            if y not in frame.columns:
                continue
            gkey = gkey if isinstance(gkey, tuple) else (gkey,)
            name = ", ".join(f"{label(a)} = {_fmt(v)}" for a, v in zip(others, gkey, strict=True)) or None
            yv = frame[y].astype("float64").to_numpy(na_value=np.nan)
            order = np.argsort(xs(frame), kind="stable")
            ax.plot(xs(frame)[order], yv[order], "o-", ms=3.5, lw=1.2, color=color, label=name)
        if len(failed):
            on_axis = {"transform": ax.get_xaxis_transform(), "clip_on": False}  # x in data, y in axes fraction
            ax.plot(
                xs(failed),
                np.full(len(failed), 0.03),
                "x",
                color="tab:red",
                ms=6,
                mew=1.5,
                **on_axis,
                label=f"failed ({len(failed)})",
            )
        if not len(ok):
            ax.text(0.5, 0.5, "no successful task", transform=ax.transAxes, ha="center", va="center", color="0.4")
        values = ok[y].astype("float64").to_numpy(na_value=np.nan) if y in ok.columns and len(ok) else np.array([])
        if not spec.logy and np.nanmin(values, initial=np.inf) < 0 < np.nanmax(values, initial=-np.inf):
            ax.axhline(0.0, color="0.45", lw=0.8, zorder=0)
        ax.set_ylabel(label(y))
        if spec.logy:
            ax.set_yscale("log")
        ax.grid(True, lw=0.4, alpha=0.5)
        if 1 < len(groups) <= 8 or len(failed):
            ax.legend(fontsize="small", frameon=False)
    if spec.logx and not categorical:
        panels[-1].set_xscale("log")
    if categorical:
        panels[-1].set_xticks(range(len(cats)), [str(c) for c in cats])
    panels[-1].set_xlabel(label(x))
    n_ok, n_failed = len(ok), len(failed)
    title = spec.title or sweep.title or sweep.name
    fig.suptitle(f"{title}\n{sweep.command}: {n_ok} ok, {n_failed} failed", fontsize="medium")
    _atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=120))
    return path


# --- command line ----------------------------------------------------------------------------------------
def _workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--workers wants an integer >= 0, got {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"--workers wants an integer >= 0, got {n}")
    return n


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `shearband sweep`."""
    parser.add_argument("sweep", help="sweep file (TOML), e.g. sweeps/example.toml")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask scheduler (tcp://host:port)")
    where.add_argument(
        "--workers",
        metavar="N",
        type=_workers,
        help=f"local worker processes, one thread each (default min(2, cpu count) = {default_workers()});"
        " 0 runs the tasks in this process",
    )
    parser.add_argument("--out", help="output folder (default: sweep.output, else sweeps/results/<name>)")
    parser.add_argument("--retry-failed", action="store_true", help="run again the tasks cached as failed")


def main(args: argparse.Namespace) -> int:
    """Run `shearband sweep` from parsed arguments: 0 when the sweep completed (failed tasks are in the
    table), 2 for a bad sweep file or scheduler address (one line on stderr)."""
    try:
        sweep = load(args.sweep)
        rep = run_sweep(
            sweep, out=args.out, scheduler=args.scheduler, workers=args.workers, retry_failed=args.retry_failed
        )
    except SweepError as exc:
        print(f"shearband sweep: error: {exc}", file=sys.stderr)
        return 2
    print(f"table  {rep.table_path}")
    if rep.figure_path is not None:
        print(f"figure {rep.figure_path}")
    return 0
