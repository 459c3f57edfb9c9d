"""derive/layering_code.py: generated/layering.py is current, reproducible, type-generic, and is Eqs. (1)-(3)."""

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import mpmath
import pytest
import sympy as sp

from shearband.derive import emit, layering_code, multiscale
from shearband.derive import hydrodynamics as hd
from shearband.generated import layering

GENERATED = Path(layering_code.__file__).resolve().parent.parent / "generated"


@pytest.fixture(scope="module")
def fresh() -> str:
    return layering_code.source()


def _stamped_sympy(text: str) -> str:
    match = re.search(r"^# SymPy (\S+)$", text, re.M)
    return match[1] if match else ""


def test_committed_module_equals_a_fresh_emission_byte_for_byte(fresh):
    committed = (GENERATED / layering_code.OUTPUT).read_text()
    if _stamped_sympy(committed) != sp.__version__:
        pytest.skip(f"generated with SymPy {_stamped_sympy(committed)}, running {sp.__version__}")
    assert committed == fresh, "generated/layering.py is stale: run `python -m shearband.derive.layering_code`"


def test_emission_is_identical_under_another_hash_seed(fresh):
    code = "import sys; from shearband.derive import layering_code; sys.stdout.write(layering_code.source())"
    env = {**os.environ, "PYTHONHASHSEED": "4711"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert out == fresh


def test_stamp_names_generator_declared_inputs_and_their_digest(fresh):
    head = fresh.splitlines()[:3]
    assert "Written by shearband.derive.layering_code" in head[0]
    assert f"sha256 {emit.inputs_digest(layering_code.INPUTS)}" in head[1]
    assert "derive/layering_code.py" in head[1] and "derive/multiscale.py" in head[1]
    assert head[2] == f"# SymPy {sp.__version__}"


@pytest.mark.parametrize(
    ("expr", "text"),
    [
        (sp.sqrt(sp.Symbol("theta", positive=True)) / sp.Symbol("nu") ** 2, "theta ** 0.5/nu ** 2"),
        (sp.Symbol("theta", positive=True) ** sp.Rational(3, 2) / (1 - sp.Symbol("nu")) ** 2,
         "theta ** 1.5/(1 - nu) ** 2"),
        (1 / sp.sqrt(sp.Symbol("theta", positive=True)), "theta ** (-0.5)"),
        (sp.sqrt(2 * sp.pi) * sp.Symbol("nu"), "2 ** 0.5*pi ** 0.5*nu"),
        (1 / (1 - sp.Rational(7, 16) * sp.Symbol("nu")), "(1 - 7/16*nu) ** (-1)"),
    ],
)
def test_printer_writes_powers_as_exponents_a_series_type_can_overload(expr, text):
    assert layering_code.GenericPrinter().doprint(expr) == text


def test_printer_refuses_an_exponent_it_cannot_write_exactly():
    with pytest.raises(ValueError):
        layering_code.GenericPrinter().doprint(sp.Symbol("x") ** sp.Rational(1, 3))


def test_generated_rhs_calls_no_function_and_imports_only_pi(fresh):
    tree = ast.parse(fresh)
    imports = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert [(n.module, [a.name for a in n.names]) for n in imports] == [("math", ["pi"])]
    (func,) = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert not [n for n in ast.walk(func) if isinstance(n, ast.Call)]
    assert [a.arg for a in func.args.args][-2:] == ["e", "Delta"]


def test_generated_rhs_equals_the_symbolic_layering_equations_at_a_generic_jet():
    """Against derive's own route: abstract Table 1 functions fed their lambdified nu-derivatives (System.evaluate)."""
    values = {("nu", 0): "0.31", ("nu", 1): "0.07", ("nu", 2): "-0.4", ("u", 1): "0.013", ("u", 2): "0.21",
              ("w", 0): "0.05", ("w", 1): "-0.03", ("w", 2): "0.6", ("theta", 0): "1.7", ("theta", 1): "-0.2",
              ("theta", 2): "0.33"}
    e = mpmath.mpf("0.93")
    with mpmath.workdps(30):
        jets = {f: tuple(hd.jet(f, 0, ny) for ny in range(4)) for f in hd.FIELDS}
        base = {hd.jet(f, 0, ny): mpmath.mpf(v) for (f, ny), v in values.items()}
        x = base[hd.jet("nu")]
        functions = {fn: [d(x, e) for d in multiscale._transport_derivatives(name, 2)].__getitem__
                     for name, fn in hd.TRANSPORT.items()}
        system = multiscale.System(fields=hd.FIELDS, rhs=multiscale.layering_rhs(), jets=jets, base=base,
                                   functions=functions, constants={hd.Delta: 1 - e**2, hd.eps: mpmath.mpf(0)})
        reference = [complex(s.c[(0, 0)]) for s in system.evaluate({}, 0, order=0)]
    args = [float(values[j]) for j in layering.JETS]
    out = layering.rhs(*args, float(e), float(1 - e**2))
    for got, want in zip(out, reference, strict=True):
        assert got == pytest.approx(want.real, rel=1e-13, abs=1e-15)


def test_jets_table_lists_the_arguments_in_order():
    names = [layering_code.jet_name(f, ny) for f, ny in layering.JETS]
    func = ast.parse((GENERATED / layering_code.OUTPUT).read_text()).body[-1]
    assert [a.arg for a in func.args.args] == [*names, "e", "Delta"]
    assert layering.FIELDS == hd.FIELDS
