"""Emit SymPy expressions as a plain-Python module in generated/ (the numeric bridge).

The solver never imports SymPy: what it evaluates of the derivation (Table 1, the operator
L(k, eps), the reduced slow matrix) is printed here by SymPy's Python code printer after
common-subexpression elimination, into functions of floats.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter


def _printer() -> PythonCodePrinter:
    """Python printer with bare ``sqrt``/``pi`` (the module header imports them from math)."""
    return PythonCodePrinter({"fully_qualified_modules": False, "standard": "python3"})


def function_source(
    name: str,
    args: Sequence[sp.Symbol],
    outputs: Sequence[tuple[str, sp.Expr]],
    doc: str,
    returns: str = "dict",
    shape: tuple[int, int] | None = None,
) -> str:
    """Source of ``def name(args)`` computing ``outputs`` with shared subexpressions hoisted.

    ``returns`` is "dict" (a dict keyed by output names) or "matrix" (a nested list of the
    given ``shape``, outputs in row-major order).
    """
    printer = _printer()
    arg_names = [f"a{i}" for i in range(len(args))]
    rename = dict(zip(args, [sp.Symbol(a) for a in arg_names], strict=True))
    exprs = [sp.sympify(e).xreplace(rename) for _, e in outputs]
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="canonical")
    lines = [f"def {name}({', '.join(str(a) for a in args)}):", f'    """{doc}"""']
    for a_new, a_old in zip(arg_names, args, strict=True):
        lines.append(f"    {a_new} = {a_old}")
    for sym, e in subs:
        lines.append(f"    {sym} = {printer.doprint(e)}")
    if returns == "dict":
        lines.append("    return {")
        for (key, _), e in zip(outputs, reduced, strict=True):
            lines.append(f"        {key!r}: {printer.doprint(e)},")
        lines.append("    }")
    else:
        assert shape is not None
        rows = []
        for i in range(shape[0]):
            row = ", ".join(printer.doprint(reduced[i * shape[1] + j]) for j in range(shape[1]))
            rows.append(f"        [{row}],")
        lines += ["    return [", *rows, "    ]"]
    return "\n".join(lines) + "\n"


DERIVE = Path(__file__).resolve().parent


def inputs_digest() -> str:
    """sha256 over the sources of derive/ (sorted by name): the fingerprint of every generated file."""
    h = hashlib.sha256()
    for path in sorted(DERIVE.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def header(generator: str, comment: str = "#") -> str:
    """The stamp every generated file carries: what made it, from which inputs, SymPy version."""
    return (
        f"{comment} GENERATED FILE - do not edit. Written by {generator} (run `make derive`).\n"
        f"{comment} Inputs: derive/*.py, sha256 {inputs_digest()}\n"
        f"{comment} SymPy {sp.__version__}\n"
    )
