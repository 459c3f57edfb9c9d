"""derive/codegen.py: the generated kernel source is current, reproducible, and is the paper's scheme."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from shearband.derive import codegen

GENERATED = Path(codegen.__file__).resolve().parent.parent / "generated"


def _stamped_sympy(text: str) -> str:
    for line in text.splitlines()[:5]:
        if line.startswith("# SymPy "):
            return line.split()[2]
    return ""


@pytest.fixture(scope="module")
def fresh() -> str:
    return codegen.kernel_source()


def _unstamped(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if "sha256" not in ln and not ln.startswith("INPUT_DIGEST")]


def test_committed_kernels_equal_a_fresh_emission_byte_for_byte(fresh):
    committed = (GENERATED / codegen.OUTPUT).read_text()
    if _stamped_sympy(committed) != sp.__version__:
        pytest.skip(f"generated with SymPy {_stamped_sympy(committed)}, running {sp.__version__}")
    assert _unstamped(committed) == _unstamped(fresh), "the kernels changed: run `make derive`"
    assert committed == fresh, "only the stamp is stale (derive/*.py changed since): run `make derive`"
    assert (GENERATED / codegen.OUTPUT_AVX2).read_text() == codegen.avx2_source()


def test_two_emissions_are_identical_also_under_another_hash_seed(fresh):
    assert codegen.kernel_source() == fresh
    code = "import sys; from shearband.derive import codegen; sys.stdout.write(codegen.kernel_source())"
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert out == fresh


def test_write_returns_the_paths_it_wrote(tmp_path):
    paths = codegen.write(tmp_path)
    assert [p.name for p in paths] == [codegen.OUTPUT, codegen.OUTPUT_AVX2]
    assert all(p.exists() for p in paths)


def test_header_stamp_names_generator_inputs_digest_and_sympy(fresh):
    head = fresh.splitlines()[:3]
    assert "Written by shearband.derive.codegen" in head[0]
    assert "sha256" in head[1]
    assert head[2] == f"# SymPy {sp.__version__}"


def test_no_power_or_library_call_is_left_in_the_kernels(fresh):
    body = fresh.split("cdef extern from *", 1)[1]
    assert "**" not in body.split("VARIANTS =", 1)[1].split("def _check", 1)[0]
    assert "pow(" not in body


@pytest.mark.parametrize("variant", codegen.VARIANTS)
def test_lowered_form_is_the_discrete_rhs(variant):
    model, dim = variant[:-2], int(variant[-2])
    low = codegen.lower(model, dim)  # raises if the lowering changed F
    back = {k: v for k, v in low.invariants}
    F = sp.expand(codegen.discrete_rhs(model, dim), complex=True)
    assert sp.simplify(sp.expand((low.f_re + sp.I * low.f_im).xreplace(back)) - F) == 0
    assert all(e.free_symbols <= set(codegen.PARAMS) for _, e in low.invariants)


@pytest.mark.parametrize("dim", [2, 1])
def test_stencils_on_a_fourier_mode_give_the_stated_eigenvalue(dim):
    """Eqs. (18)-(20) on exp(i(a i + b j)): sigma - 4 D1 sin^2(a/2)/h^2 - 4 D sin^2(b/2)/h^2 - D2 sin a sin b/h^2."""
    a, b = sp.symbols("a b", real=True)
    F = codegen.discrete_rhs("cubic", dim).subs(codegen.beta_bar, 0)
    subs = {}
    for di, dj in codegen.offsets(dim):
        z = sp.exp(sp.I * (a * di + b * dj))
        subs[codegen.stencil_symbol(di, dj, "re")] = sp.re(z)
        subs[codegen.stencil_symbol(di, dj, "im")] = sp.im(z)
    lam = codegen.sigma_c - 4 * codegen.D * sp.sin(b / 2) ** 2 / codegen.h**2
    if dim == 2:
        lam += -4 * codegen.D1 * sp.sin(a / 2) ** 2 / codegen.h**2 - codegen.D2 * sp.sin(a) * sp.sin(b) / codegen.h**2
    diff = F.subs(subs) - lam
    for vals in ((0.3, 1.1, 0.7, 0.2, -0.4, 0.05, 0.9), (2.0, -0.6, 1.3, 0.8, 0.5, 0.11, -2.2)):
        point = dict(zip((a, b, codegen.D, codegen.D1, codegen.D2, codegen.h, codegen.sigma_c), vals, strict=True))
        assert abs(complex(diff.evalf(30, subs=point))) < 1e-20


def test_quintic_term_and_cubic_variants_differ_only_by_eps_gamma():
    q, c = codegen.discrete_rhs("quintic", 2), codegen.discrete_rhs("cubic", 2)
    u = codegen.stencil_value(0, 0)
    assert sp.expand(q - c - codegen.eps * codegen.gamma_bar * u * (u * sp.conjugate(u)) ** 2) == 0


def test_printer_refuses_what_cython_would_not_compute_as_written():
    x = sp.Symbol("x", real=True)
    with pytest.raises(ValueError):
        codegen._PRINTER.doprint(sp.sqrt(x))
    with pytest.raises(ValueError):
        codegen._PRINTER.doprint(sp.sin(x))
    assert codegen._print(x**3 + x ** (-2)) in ("x*x*x + 1.0/(x*x)", "1.0/(x*x) + x*x*x")
    assert codegen._print(sp.Rational(1, 4) * x) == "(1.0/4.0)*x"
