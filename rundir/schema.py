"""Checks every TOML description file shares (scenes, sweeps): known tables and keys, types, required keys."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Collection, Mapping, Sequence
from pathlib import Path

NUMBER = (float, int)
"""A scene number: TOML float or integer (booleans are refused by check_tables)."""
RUN_TIME_KEYS: dict[str, tuple[type, ...]] = {
    "tau_end": NUMBER,
    "snapshots": (list,),
    "steady_tol": NUMBER,
    "zero_tol": NUMBER,
    "check_every": NUMBER,
    "checkpoint_every_s": NUMBER,
    "checkpoint_every_tau": NUMBER,
}
"""The [time] keys of every run: its end, requested snapshots, stop tests (tau units), checkpoint spacing."""
RANDOM_SINES_KEYS: dict[str, tuple[type, ...]] = {
    "kind": (str,),
    "amplitude": NUMBER,
    "seed": (int,),
    "modes": (int,),
    "max_wavenumber": (int,),
}
"""The [initial] keys of the paper's initial data: seeded random sines of small amplitude."""

def read_toml(path: str | Path, error: type[Exception], what: str = "scene file") -> dict:
    """The TOML document at path, or `error` with one line (missing file, not TOML)."""
    path = Path(path)
    if not path.is_file():
        raise error(f"{what} {str(path)!r} not found")
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise error(f"{path.name}: not valid TOML ({exc})".replace("\n", " ")) from None

def check_tables(doc: Mapping, keys: Mapping[str, Mapping[str, tuple[type, ...]]],
                 required: Mapping[str, tuple[str, ...]], error: type[Exception]) -> dict:  # fmt: skip
    """`doc` as plain dicts, after refusing (with `error`) an unknown table or key, a wrong type, a missing key."""
    doc = {k: dict(v) if isinstance(v, Mapping) else v for k, v in doc.items()}
    for table, body in doc.items():
        if table not in keys:
            raise error(f"unknown table [{table}] (known: {', '.join(keys)})")
        if not isinstance(body, dict):
            raise error(f"[{table}] must be a table")
        for key, value in body.items():
            if key not in keys[table]:
                raise error(f"unknown key {table}.{key} (known in [{table}]: {', '.join(keys[table])})")
            types = keys[table][key]
            if isinstance(value, bool) or not isinstance(value, types):
                want = " or ".join(t.__name__ for t in types)
                raise error(f"{table}.{key} = {value!r} has the wrong type: want {want}")
    for table, names in required.items():
        for key in names:
            if key not in doc.get(table, {}):
                raise error(f"missing {table}.{key}")
    return doc


def numbers(values: list, key: str, error: type[Exception]) -> tuple[float, ...]:
    """A list of numbers (not booleans) as floats, or `error` naming the key."""
    for x in values:
        if isinstance(x, bool) or not isinstance(x, int | float):
            raise error(f"{key} must be numbers, got {x!r}")
    return tuple(float(x) for x in values)


def parse_sets(sets: Sequence[str], settable: Sequence[str], error: type[Exception], *,
               integers: Collection[str] = (), texts: Collection[str] = (),
               words: Mapping[str, Collection[str]] | None = None) -> dict[str, object]:  # fmt: skip
    """--set KEY=VALUE pairs -> {key: value typed as the scene file would type it}, only the `settable` keys.

    Integers and text by key; `time.snapshots` is comma-separated numbers (empty for none); every other value is a
    finite number, or one of the `words` its key allows. Anything else is refused with `error`.
    """
    words = words or {}
    out: dict[str, object] = {}
    for item in sets:
        if "=" not in item:
            raise error(f"--set wants KEY=VALUE, got {item!r}")
        key, text = (s.strip() for s in item.split("=", 1))
        if key not in settable:
            raise error(f"--set {key}: not a settable key (settable: {', '.join(settable)})")
        out[key] = _typed(key, text, error, integers, texts, words.get(key, ()))
    return out


def _typed(key: str, text: str, error: type[Exception], integers: Collection[str], texts: Collection[str],
           words: Collection[str]) -> object:  # fmt: skip
    if key in integers:
        try:
            return int(text)
        except ValueError:
            raise error(f"--set {key}: want an integer, got {text!r}") from None
    if key in texts or text in words:
        return text
    if key == "time.snapshots":
        try:
            return [float(x) for x in text.split(",") if x.strip()]
        except ValueError:
            raise error(f"--set {key}: want comma-separated numbers, got {text!r}") from None
    try:
        value = float(text)
    except ValueError:
        extra = "".join(f" or {w!r}" for w in words)
        raise error(f"--set {key}: want a number{extra}, got {text!r}") from None
    if not math.isfinite(value):
        raise error(f"--set {key}: want a finite number, got {text!r}")
    return value
