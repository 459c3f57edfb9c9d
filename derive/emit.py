"""Emit SymPy expressions as a plain-Python module in generated/ (the numeric bridge).

The solver never imports SymPy: what it evaluates of the derivation (Table 1, the operator
L(k, eps), the reduced slow matrix) is printed here by SymPy's Python code printer after
common-subexpression elimination, into functions of floats.
"""

from __future__ import annotations

import hashlib
import json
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

MODEL_INPUTS = ("transport.py", "hydrodynamics.py", "homogeneous.py", "linear.py", "emit.py", "numeric_model.py")
"""The derive/ sources generated/model.py depends on."""
COEFFICIENT_INPUTS = (*MODEL_INPUTS, "coefficients.py", "multiscale.py")
"""... generated/coefficients.json and linear_survey.json."""
HYBRID_INPUTS = (*COEFFICIENT_INPUTS, "hybrid.py")
"""... generated/hybrid.json."""
REPORT_INPUTS = (*HYBRID_INPUTS, "report.py", "closure.py", "generated/regimes.json",
                 "studies/results/direct_check.json", "studies/results/closure_check.json",
                 "studies/results/dns2d.json", "studies/results/dns2d_tdgl.json", "studies/results/bifurcation.json",
                 "studies/results/hysteresis.json", "studies/results/timeseries.json")
"""... generated/derivation.md and coefficients.svg (the studies' committed results are data it reads)."""


def inputs_digest(inputs: Sequence[str] | None = None) -> str:
    """sha256 over derive/ sources (all of them, sorted by name, or the named ones): a file's fingerprint."""
    paths = (
        sorted(DERIVE.glob("*.py"))
        if inputs is None
        else [(DERIVE.parent / name if "/" in name else DERIVE / name) for name in sorted(inputs)]
    )
    h = hashlib.sha256()
    for path in paths:
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def inputs_label(inputs: Sequence[str] | None = None) -> str:
    """How a stamp names its inputs: 'derive/*.py' or the sorted list of derive/ files."""
    return "derive/*.py" if inputs is None else " ".join(n if "/" in n else f"derive/{n}" for n in sorted(inputs))


def header(generator: str, comment: str = "#", inputs: Sequence[str] | None = None) -> str:
    """The stamp every generated file carries: what made it, from which inputs, SymPy version."""
    return (
        f"{comment} GENERATED FILE - do not edit. Written by {generator} (run `make derive`).\n"
        f"{comment} Inputs: {inputs_label(inputs)}, sha256 {inputs_digest(inputs)}\n"
        f"{comment} SymPy {sp.__version__}\n"
    )


def write_json(path: Path, data: dict, inputs: tuple[str, ...] = COEFFICIENT_INPUTS) -> None:
    """Deterministic JSON (sorted keys, floats rounded by the producer) with a provenance block."""
    stamp = {
        "generator": "shearband.derive.pipeline (make derive)",
        "inputs": inputs_label(inputs),
        "inputs_sha256": inputs_digest(inputs),
        "sympy": sp.__version__,
    }
    path.write_text(json.dumps({**data, "provenance": stamp}, indent=1, sort_keys=True) + "\n")
