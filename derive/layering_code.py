"""generated/layering.py: the 1D layering right-hand side of Eqs. (1)-(3) as type-generic Python.

The solver's weakly nonlinear expansion (solver/landau.py) evaluates the right-hand side of
:func:`multiscale.layering_rhs` on truncated power series in (A, conj A), by operator overloading:
the numeric analogue of :meth:`multiscale.System.evaluate`. For that the printed function must
use nothing but ``+ - * /`` and ``**`` on its arguments: the Table 1 functions and their
nu-derivatives are written out explicitly in nu and e (Eq. (7) for g), every rational power is
printed as ``x ** 0.5``-style (no ``sqrt``), and the only library name is the number ``pi``.

The one assumption that matters: the inelasticity Delta = 1 - e^2 of Eq. (6) is an argument of
its own, not recomputed from e. It is O(eps^2) and sets the O(eps^2) slow dynamics, so computing
it as ``1 - e ** 2`` in double precision would lose digits (e enters Table 1 only at relative
O(eps^2), where its rounding is harmless). The shear rate eps enters only through the base jet
u_y = eps.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from . import emit, multiscale, transport
from . import hydrodynamics as hd

OUTPUT = "layering.py"
INPUTS = ("transport.py", "hydrodynamics.py", "multiscale.py", "emit.py", "layering_code.py")
"""The derive/ sources generated/layering.py depends on (its stamp)."""

Y_ORDER = hd.MAX_DERIVATIVE
"""Highest y-derivative of a field in the layering equations (viscous and conductive terms)."""

_e, _delta = sp.symbols("e Delta", positive=True)


class GenericPrinter(PythonCodePrinter):
    """Python printer whose output runs on any number type with + - * / and ** (no math calls).

    Rational powers print as ``x ** 0.5``, ``x ** (-1.5)``; integer powers as ``x ** 3``.
    """

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": False, "standard": "python3"})

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, ex = expr.args
        prec = sp.printing.precedence.precedence(expr)
        b = self.parenthesize(base, prec, strict=True)
        if ex.is_Integer:
            e = str(int(ex)) if ex > 0 else f"({int(ex)})"
        elif ex.is_Rational:
            value = float(ex)
            if float(sp.Rational(value)) != value or sp.Rational(value) != ex:
                raise ValueError(f"exponent {ex} is not exact in binary floating point")
            e = repr(value) if value > 0 else f"({value!r})"
        else:
            raise ValueError(f"non-rational exponent {ex} cannot be printed type-generically")
        return f"{b} ** {e}"


def jet_name(field: str, ny: int) -> str:
    """Python identifier of the jet d^ny field / dy^ny: nu, nu_y, nu_yy, ..."""
    return field + ("_" + "y" * ny if ny else "")


def jet_arguments() -> list[tuple[str, int]]:
    """(field, ny) of every jet the layering right-hand side depends on, in FIELDS order."""
    free = set().union(*(r.free_symbols for r in multiscale.layering_rhs()))
    return [(f, ny) for f in hd.FIELDS for ny in range(Y_ORDER + 1) if hd.jet(f, 0, ny) in free]


def explicit_rhs() -> tuple[sp.Expr, ...]:
    """multiscale.layering_rhs() with Table 1 written out in nu and e, Delta kept, jets renamed."""
    n = hd.jet("nu")
    x = sp.Symbol("x", positive=True)
    table = transport.table1(x, _e)
    reps: dict[sp.Basic, sp.Expr] = {}
    for name, f in hd.TRANSPORT.items():
        reps[sp.Derivative(f(n), n)] = sp.diff(table[name], x).subs(x, n)
        reps[f(n)] = table[name].subs(x, n)
    rename = {hd.jet(f, 0, ny): sp.Symbol(jet_name(f, ny), real=True) for f, ny in jet_arguments()}
    rename[hd.Delta] = _delta
    out = []
    for r in multiscale.layering_rhs():
        if any(isinstance(d, sp.Derivative) and d.derivative_count > 1 for d in r.atoms(sp.Derivative)):
            raise RuntimeError("the layering equations need higher nu-derivatives of Table 1 than printed")
        expr = r.subs(reps).xreplace(rename)
        if not expr.free_symbols <= set(rename.values()) | {_e}:
            raise RuntimeError(f"unexpected symbols {expr.free_symbols} in the layering right-hand side")
        out.append(expr)
    return tuple(out)


def function_source(name: str, args: Sequence[str], outputs: Sequence[sp.Expr], doc: str) -> str:
    """``def name(*args)`` returning the tuple ``outputs``, shared subexpressions hoisted by cse."""
    printer = GenericPrinter()
    subs, reduced = sp.cse(list(outputs), symbols=sp.numbered_symbols("x"), order="canonical")
    lines = [f"def {name}({', '.join(args)}):", f'    """{doc}"""']
    lines += [f"    {sym} = {printer.doprint(e)}" for sym, e in subs]
    lines.append("    return (")
    lines += [f"        {printer.doprint(e)}," for e in reduced]
    lines.append("    )")
    return "\n".join(lines) + "\n"


def source() -> str:
    """Source of generated/layering.py."""
    jets = jet_arguments()
    args = [jet_name(f, ny) for f, ny in jets] + ["e", "Delta"]
    body = function_source(
        "rhs",
        args,
        explicit_rhs(),
        "d(nu, u, w, theta)/dt of Eqs. (1)-(3) for y-dependent fields (units of t): jets, e, Delta = 1 - e^2.",
    )
    fields = ", ".join(repr(f) for f in hd.FIELDS)
    table = ", ".join(f"({f!r}, {ny})" for f, ny in jets)
    head = (
        '"""Layering right-hand side of Eqs. (1)-(3), type-generic (+ - * / ** only): runs on floats,\n'
        "complex numbers, numpy arrays or truncated power series.\n\n"
        "The base state enters through the jets: nu = nu0, theta = theta0, u_y = eps, the rest 0 (the\n"
        'field u itself multiplies only x-derivatives). Delta = 1 - e^2 is passed separately for precision."""\n\n'
        "from math import pi  # noqa: F401\n\n"
        f"FIELDS = ({fields})\n"
        f"JETS = ({table})\n"
        '"""(field, number of y-derivatives) of the arguments of rhs before e and Delta, in order."""\n\n\n'
    )
    return emit.header("shearband.derive.layering_code", inputs=INPUTS) + head + body
