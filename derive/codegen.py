"""Generated fused RK4 kernels of the 2D hybrid TDGL equations (16) and (17): generated/tdgl_kernels.pyx.

What SymPy builds here, and nothing else does:

* the discretised right-hand side of Eqs. (16) and (17) of the paper on a periodic grid with the
  central differences of Eqs. (18)-(20), as an expression in the 3 x 3 stencil values of A,

      F(A) = sigma_c A + D1(tau) d_xi^2 A + D2(tau) d_xi d_zeta A + D d_zeta^2 A
             + beta_bar A |A|^2  [+ eps gamma_bar A |A|^4  (model "quintic", Eq. (17))],

  one variant per model and dimension (2D; 1D = zeta only, d_xi = 0);
* its real and imaginary parts (the kernels keep complex128 arrays and read them as interleaved
  float64 pairs: SymPy's C printer has no complex arithmetic, and the split keeps every operation a
  real one, so no `__muldc3` and no hidden NaN handling);
* a lowering of F: the linear part grouped by coefficient (loop-invariant coefficients such as
  D1/h^2 are hoisted out of the loops), the nonlinear part A * G(|A|^2) in Horner form, then
  `sympy.cse` and `create_expand_pow_optimization` (no `pow` call is left);
* the fused RK4 stage updates (stage s evaluates k_s = F(U_s) once per point and in the same pass
  writes U_{s+1} = A + c_{s+1} dtau k_s and accumulates the RK4 sum), printed by
  :class:`CythonPrinter`, a SymPy CodePrinter subclass.

The template strings below hold only the loop skeleton: declarations, row pointers, periodic
neighbour indices and the stores. Every arithmetic expression in the emitted file is printed by SymPy.

Array layout: A[i, j], i the xi index (axis 0), j the zeta index (axis 1, contiguous);
xi = -1 + i h, zeta = -1 + j h, h = 2 / N (box [-1, 1)^2). The 1D variants treat each row i as an
independent zeta line (a single row is the 1D equation).

RK4 with four arrays A, U1, U2, ACC (no temporaries), stage times tau, tau + dtau/2 (twice), tau + dtau:

    stage 1  "first": k = F(A);  U1  = A + dtau/2 k;  ACC  = A + dtau/6 k
    stage 2  "mid"  : k = F(U1); U2  = A + dtau/2 k;  ACC += dtau/3 k
    stage 3  "mid"  : k = F(U2); U1  = A + dtau k;    ACC += dtau/3 k
    stage 4  "last" : k = F(U1); A   = ACC + dtau/6 k  (and the blow-up flag: NaN, Inf, or |Re A| or
                      |Im A| > runaway anywhere)
"""

from __future__ import annotations

import ast
import hashlib
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.codegen.rewriting import create_expand_pow_optimization
from sympy.printing.c import C99CodePrinter

GENERATOR = "shearband.derive.codegen"
OUTPUT = "tdgl_kernels.pyx"
OUTPUT_AVX2 = "tdgl_kernels_avx2.pyx"
INPUTS = ("codegen.py",)
"""The derive/ files the kernels depend on (the stamp's declared inputs)."""

# --- run-time parameters (passed to the kernels, never baked in) ------------------------------------
sigma_c, D, D1, D2, beta_bar, gamma_bar, eps, h = sp.symbols("sigma_c D D1 D2 beta_bar gamma_bar eps h", real=True)
PARAMS = (sigma_c, D, D1, D2, beta_bar, gamma_bar, eps, h)
c_next, w_acc = sp.symbols("c w", real=True)
"""Stage constants: U_next = A + c k, ACC (+)= w k."""

MODELS = ("cubic", "quintic")
DIMS = (2, 1)
VARIANTS = tuple(f"{m}{d}d" for d in DIMS for m in MODELS)  # cubic2d, quintic2d, cubic1d, quintic1d
STAGE_KINDS = ("rhs", "first", "mid", "last")

_TAG = {-1: "m", 0: "0", 1: "p"}
_ROW = {-1: "Um", 0: "U0", 1: "Up"}
_COL = {-1: "jm", 0: "j", 1: "jp"}


def stencil_symbol(di: int, dj: int, part: str) -> sp.Symbol:
    """Real symbol for Re/Im of A[i + di, j + dj]: u_<di><dj>_re, tags m, 0, p."""
    return sp.Symbol(f"u_{_TAG[di]}{_TAG[dj]}_{part}", real=True)


def stencil_value(di: int, dj: int) -> sp.Expr:
    return stencil_symbol(di, dj, "re") + sp.I * stencil_symbol(di, dj, "im")


def offsets(dim: int) -> list[tuple[int, int]]:
    if dim == 2:
        return [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)]
    return [(0, -1), (0, 0), (0, 1)]


# --- the equations ------------------------------------------------------------------------------------
def nonlinear_gain(model: str, s: sp.Symbol) -> sp.Expr:
    """G(s) with F_nonlinear = A G(|A|^2): beta s (Eq. 16) or beta s + eps gamma s^2 (Eq. 17)."""
    if model == "cubic":
        return beta_bar * s
    if model == "quintic":
        return beta_bar * s + eps * gamma_bar * s**2
    raise ValueError(f"unknown model {model!r}")


def discrete_rhs(model: str, dim: int) -> sp.Expr:
    """F(A) at one grid point, complex, in the stencil values: Eqs. (16)/(17) with Eqs. (18)-(20)."""
    A = stencil_value
    a = A(0, 0)
    d_zz = (A(0, 1) - 2 * a + A(0, -1)) / h**2  # Eq. (20)
    F = sigma_c * a + D * d_zz
    if dim == 2:
        d_xx = (A(1, 0) - 2 * a + A(-1, 0)) / h**2  # Eq. (18)
        d_xz = (A(1, 1) - A(1, -1) - A(-1, 1) + A(-1, -1)) / (4 * h**2)  # Eq. (19)
        F += D1 * d_xx + D2 * d_xz
    elif dim != 1:
        raise ValueError(f"dim must be 1 or 2, not {dim}")
    s = sp.Dummy("s")
    return F + a * nonlinear_gain(model, s).subs(s, a * sp.conjugate(a))


# --- lowering -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Lowered:
    """F split into loop-invariant definitions and per-point expressions of Re F, Im F."""

    invariants: tuple[tuple[sp.Symbol, sp.Expr], ...]  # k_n = expression of PARAMS only
    f_re: sp.Expr
    f_im: sp.Expr
    stencil: tuple[sp.Symbol, ...]  # the stencil symbols used, sorted


class _Invariants:
    """Table of loop-invariant subexpressions, named k0, k1, ... in order of first request."""

    def __init__(self) -> None:
        self.table: dict[sp.Expr, sp.Symbol] = {}

    def get(self, expr: sp.Expr) -> sp.Expr:
        if expr.is_Symbol or expr.is_Number:
            return expr
        if expr not in self.table:
            self.table[expr] = sp.Symbol(f"k{len(self.table)}", real=True)
        return self.table[expr]


def _is_param_only(expr: sp.Expr) -> bool:
    return expr.free_symbols <= set(PARAMS)


def _group_linear(expr: sp.Expr, syms: list[sp.Symbol], inv: _Invariants) -> sp.Expr:
    """sum_k c_k(params) u_k -> sum_g K_g (sum of +-u_k with coefficient +-K_g), K_g hoisted."""
    expr = sp.expand(expr)
    groups: dict[sp.Expr, list[sp.Expr]] = {}
    rest = expr
    for u in syms:
        c = expr.coeff(u)
        rest -= c * u
        if c == 0:
            continue
        if not _is_param_only(c):
            raise RuntimeError(f"coefficient of {u} is not loop invariant: {c}")
        sign = 1
        if c.could_extract_minus_sign():
            c, sign = -c, -1
        groups.setdefault(sp.factor(c), []).append(sign * u)
    if sp.expand(rest) != 0:
        raise RuntimeError(f"linear part is not linear in the stencil: {rest}")
    keys = sorted(groups, key=sp.default_sort_key)
    return sp.Add(*[inv.get(k) * sp.Add(*groups[k]) for k in keys])


def _hoist(expr: sp.Expr, inv: _Invariants) -> sp.Expr:
    """Replace the parameter-only factors of every product by one hoisted invariant."""
    if expr.is_Atom:
        return expr
    if expr.is_Mul:
        const = [a for a in expr.args if _is_param_only(a)]
        other = [_hoist(a, inv) for a in expr.args if not _is_param_only(a)]
        if len(const) > 1 or (const and not (const[0].is_Symbol or const[0].is_Number)):
            const = [inv.get(sp.Mul(*const))]
        return sp.Mul(*const, *other)
    return expr.func(*[_hoist(a, inv) for a in expr.args])


def lower(model: str, dim: int) -> Lowered:
    """Lower F for (model, dim) and check the result equals :func:`discrete_rhs` identically."""
    F = discrete_rhs(model, dim)
    syms = sorted((stencil_symbol(di, dj, p) for di, dj in offsets(dim) for p in ("re", "im")), key=sp.default_sort_key)
    ur, ui = stencil_symbol(0, 0, "re"), stencil_symbol(0, 0, "im")
    s = sp.Symbol("absA2", real=True)
    gain = sp.horner(sp.expand(nonlinear_gain(model, s)), s)
    lin_re, lin_im = sp.expand(F.subs({beta_bar: 0, gamma_bar: 0}), complex=True).as_real_imag()
    inv = _Invariants()
    # The centre value multiplies its linear coefficient plus the nonlinear gain: one product per part.
    centre = sp.expand(lin_re).coeff(ur)
    if sp.expand(sp.expand(lin_im).coeff(ui) - centre) != 0 or not _is_param_only(centre):
        raise RuntimeError("centre coefficient differs between Re and Im, or is not loop invariant")
    others = [u for u in syms if u not in (ur, ui)]
    g_re = _group_linear(sp.expand(lin_re - centre * ur), others, inv)
    g_im = _group_linear(sp.expand(lin_im - centre * ui), others, inv)
    bracket = inv.get(sp.factor(centre)) + _hoist(gain, inv).subs(s, ur**2 + ui**2)
    f_re, f_im = g_re + ur * bracket, g_im + ui * bracket
    # Self-check: the lowered form is F, identically.
    back = {v: k for k, v in inv.table.items()}
    diff = sp.expand((f_re + sp.I * f_im).xreplace(back) - sp.expand(F, complex=True))
    if sp.simplify(diff) != 0:
        raise RuntimeError(f"lowering changed F by {diff}")
    used = sorted((f_re.free_symbols | f_im.free_symbols) & set(syms), key=sp.default_sort_key)
    invariants = tuple((v, k) for k, v in inv.table.items())
    return Lowered(invariants=invariants, f_re=f_re, f_im=f_im, stencil=tuple(used))


# --- printing -----------------------------------------------------------------------------------------
class CythonPrinter(C99CodePrinter):
    """C99 arithmetic is Cython arithmetic on typed doubles; refuse anything that is not.

    Integer powers are expanded beforehand (create_expand_pow_optimization); a remaining Pow is a bug.
    Rationals print as C double divisions (1.0/4.0), never as integer division.
    """

    printmethod = "_cython"
    language = "Cython"

    def _print_Pow(self, expr: sp.Pow) -> str:
        if expr.exp == -1:
            return f"1.0/{self.parenthesize(expr.base, 100)}"
        raise ValueError(f"unexpanded power in generated kernel: {expr}")

    def doprint(self, expr, assign_to=None):
        calls = sp.sympify(expr).atoms(sp.Function)
        if calls:
            raise ValueError(f"function call in generated kernel: {sorted(map(str, calls))}")
        return super().doprint(expr, assign_to)


_expand_pow = create_expand_pow_optimization(8)
_PRINTER = CythonPrinter({"strict": True})


def _print(expr: sp.Expr) -> str:
    """Expand integer powers (negative ones become 1.0/(x*x...)) and print."""

    def neg_pow(e: sp.Expr) -> sp.Expr:
        return e.replace(
            lambda x: x.is_Pow and x.exp.is_Integer and x.exp < -1,
            lambda x: sp.Pow(_expand_pow(sp.Pow(x.base, -x.exp)), -1, evaluate=False),
        )

    return _PRINTER.doprint(_expand_pow(neg_pow(expr)))


def _cse(outputs: list[sp.Expr], prefix: str) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    subs, reduced = sp.cse(outputs, symbols=sp.numbered_symbols(prefix, real=True), order="canonical")
    return list(subs), list(reduced)


# --- kernel assembly ------------------------------------------------------------------------------------
a_re, a_im, acc_re, acc_im, f_re_s, f_im_s = sp.symbols("a_re a_im acc_re acc_im f_re f_im", real=True)
thr2 = sp.Symbol("thr2", positive=True)
"""runaway**2: the last stage flags a component of the new A whose square is not <= thr2."""

# Per stage kind: the arrays one row pass touches (name, C type, role) besides the stencil rows of U.
_ROW_ARRAYS = {
    "rhs": [("O0", "out")],
    "first": [("N0", "out"), ("C0", "out")],
    "mid": [("A0", "in"), ("N0", "out"), ("C0", "out")],
    "last": [("A0", "out"), ("C0", "in")],
}
_GRID_ARRAYS = {"O0": "O", "N0": "N", "C0": "C", "A0": "A"}


def stage_stores(kind: str) -> list[tuple[str, sp.Expr]]:
    """(lvalue, SymPy expression) of one stage's stores, in f = F(U) and the arrays at the point."""
    if kind == "rhs":
        return [("O0[2*j]", f_re_s), ("O0[2*j + 1]", f_im_s)]
    if kind in ("first", "mid"):
        base_re, base_im = (acc_re, acc_im) if kind == "mid" else (a_re, a_im)
        return [
            ("N0[2*j]", a_re + c_next * f_re_s),
            ("N0[2*j + 1]", a_im + c_next * f_im_s),
            ("C0[2*j]", base_re + w_acc * f_re_s),
            ("C0[2*j + 1]", base_im + w_acc * f_im_s),
        ]
    if kind == "last":
        return [("A0[2*j]", acc_re + w_acc * f_re_s), ("A0[2*j + 1]", acc_im + w_acc * f_im_s)]
    raise ValueError(kind)


@dataclass(frozen=True)
class PointBody:
    loads: tuple[tuple[str, str], ...]  # (local, array element)
    lines: tuple[str, ...]  # statements, printed by SymPy
    temps: tuple[str, ...]  # local doubles assigned in lines
    scalars: tuple[str, ...]  # run-time scalars the body reads (invariants, beta_bar, c, w, thr2), sorted


def point_body(low: Lowered, kind: str) -> PointBody:
    """Loads, statements and names of one grid point of a stage kind."""
    stores = stage_stores(kind)
    if kind == "first":  # U is A in the first stage: a = u_00
        centre = {a_re: stencil_symbol(0, 0, "re"), a_im: stencil_symbol(0, 0, "im")}
        stores = [(lv, e.subs(centre)) for lv, e in stores]
    subs, (fr, fi) = _cse([low.f_re, low.f_im], "t")
    lines = [f"{s} = {_print(e)}" for s, e in subs] + [f"f_re = {_print(fr)}", f"f_im = {_print(fi)}"]
    temps = [str(s) for s, _ in subs] + ["f_re", "f_im"]
    exprs = [e for _, e in subs] + [fr, fi] + [e for _, e in stores]
    lines += [f"{lv} = {_print(e)}" for lv, e in stores]
    used = set().union(*(e.free_symbols for e in exprs))
    loads = []
    tag = {v: k for k, v in _TAG.items()}
    for u in sorted(used & set(low.stencil), key=sp.default_sort_key):
        di, dj = tag[u.name[2]], tag[u.name[3]]
        loads.append((u.name, f"{_ROW[di]}[2*{_COL[dj]}{'' if u.name.endswith('_re') else ' + 1'}]"))
    extra = {a_re: "A0[2*j]", a_im: "A0[2*j + 1]", acc_re: "C0[2*j]", acc_im: "C0[2*j + 1]"}
    for s in sorted(used & set(extra), key=sp.default_sort_key):
        loads.append((s.name, extra[s]))
    local = set(low.stencil) | set(extra) | {f_re_s, f_im_s} | {s for s, _ in subs}
    scalars = sorted({str(s) for s in used - local} | ({"thr2"} if kind == "last" else set()))
    return PointBody(tuple(loads), tuple(lines), tuple(temps), tuple(scalars))


class _Flops(ast.NodeVisitor):
    """Floating-point +, -, *, / of one printed statement (index arithmetic inside [] excluded)."""

    def __init__(self) -> None:
        self.n = 0

    def visit_BinOp(self, node: ast.BinOp) -> None:
        if isinstance(node.op, ast.Add | ast.Sub | ast.Mult | ast.Div):
            self.n += 1
        self.generic_visit(node)

    def visit_Subscript(self, node: ast.Subscript) -> None:
        return


_GRID_OF = {"Um": "U", "U0": "U", "Up": "U", "A0": "A", "N0": "N", "C0": "C", "O0": "O"}


def stage_counts(variant: str, kind: str) -> dict[str, object]:
    """Per grid point of one stage pass of the interior loop: flops, element loads and stores, the grid
    arrays read and written, and the compulsory bytes (16 B per complex array read or written)."""
    model, dim = variant[:-2], int(variant[-2])
    body = point_body(lower(model, dim), kind)
    flops, stores, written = 0, 0, set()
    for line in body.lines:
        target, value = (part.strip() for part in line.split("=", 1))
        counter = _Flops()
        counter.visit(ast.parse(value, mode="eval"))
        flops += counter.n
        if "[" in target:
            stores += 1
            written.add(_GRID_OF[target.split("[")[0]])
    read = {_GRID_OF[element.split("[")[0]] for _, element in body.loads}
    return {
        "flops": flops,
        "element_loads": len(body.loads),
        "element_stores": stores,
        "arrays_read": sorted(read),
        "arrays_written": sorted(written),
        "bytes": 16 * (len(read) + len(written)),
    }


def kernel_counts() -> dict[str, dict[str, dict[str, object]]]:
    """{variant: {stage kind: stage_counts}}: the kernel facts the benchmark's roofline uses."""
    return {v: {k: stage_counts(v, k) for k in STAGE_KINDS} for v in VARIANTS}


# --- templates: loop skeleton only ------------------------------------------------------------------------
_MODULE_DOC = """\
# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
\"\"\"Fused RK4-stage kernels of the hybrid TDGL equations (16)/(17) with the stencils of Eqs. (18)-(20).

Variants: {variants}. Arrays are C-contiguous complex128 of shape (nx, nz), A[i, j] at
(xi, zeta) = (-1 + i h, -1 + j h), periodic in both directions; the 1D variants advance each row as an
independent zeta line (D1, D2 are ignored there). The four arrays of an RK4 call must be distinct.
See derive/codegen.py for the scheme.
\"\"\"

cdef extern from *:
    \"\"\"
    typedef const double * __restrict__ sb_in;
    typedef double * __restrict__ sb_out;
    \"\"\"
    ctypedef const double* sb_in
    ctypedef double* sb_out

VARIANTS = {variants_tuple}
SYMPY_VERSION = "{sympy}"
INPUT_DIGEST = "{digest}"
COUNTS = {counts}
"""

_AVX2_DOC = """\
# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# The same kernels, compiled with -mavx2 -mfma (setup.py); shearband.solver.kernels loads this module only
# on a CPU that has both.
include "tdgl_kernels.pyx"
"""

_GRID_SIG = {
    "rhs": "const double* U, double* O",
    "first": "const double* U, double* N, double* C",
    "mid": "const double* U, const double* A, double* N, double* C",
    "last": "const double* U, double* A, const double* C",
}
_STAGE_CONSTS = {"rhs": [], "first": ["c", "w"], "mid": ["c", "w"], "last": ["w", "thr2"]}
_KIND_DOC = {
    "rhs": "O = F(U).",
    "first": "k = F(U) with U = A; N = U + c k; C = U + w k.",
    "mid": "k = F(U); N = A + c k; C += w k.",
    "last": "k = F(U); A = C + w k; returns 1 if a new Re A or Im A is NaN, Inf or has square > thr2.",
}
_PARAMS_SIG = "double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h"


def _indent(lines: list[str], n: int) -> list[str]:
    return [" " * n + ln for ln in lines]


def stage_functions(variant: str, kind: str) -> str:
    """Source of the row pass `_row_<kind>_<variant>` and the grid pass `_<kind>_<variant>`.

    The row pass takes restrict-qualified row pointers (that is what lets gcc vectorise the interior
    loop without run-time alias checks); the grid pass computes the loop invariants and walks the rows.
    """
    model, dim = variant[:-2], int(variant[-2])
    low = lower(model, dim)
    body = point_body(low, kind)
    ret = "int" if kind == "last" else "void"
    stencil_rows = ["Um", "U0", "Up"] if dim == 2 else ["U0"]
    rows = [f"sb_in {r}" for r in stencil_rows]
    rows += [f"{'sb_out' if role == 'out' else 'sb_in'} {name}" for name, role in _ROW_ARRAYS[kind]]
    row_sig = ", ".join(rows + ["Py_ssize_t nz"] + [f"double {s}" for s in body.scalars])
    point = [f"{n} = {ld}" for n, ld in body.loads] + list(body.lines)
    locals_ = [n for n, _ in body.loads] + list(body.temps)
    out = [
        f"cdef inline {ret} _row_{kind}_{variant}({row_sig}) noexcept nogil:",
        "    cdef Py_ssize_t j, jj, jm, jp",
        "    cdef double " + ", ".join(locals_),
    ]
    if kind == "last":
        out.append("    cdef int bad = 0")
    out += ["    for jj in range(2):  # the two periodic edge columns", "        j = jj * (nz - 1)"]
    out += _indent(["jm = j - 1 if j > 0 else nz - 1", "jp = j + 1 if j < nz - 1 else 0"], 8)
    out += _indent(point, 8)
    out += ["    for j in range(1, nz - 1):  # interior: no wrap", "        jm = j - 1", "        jp = j + 1"]
    out += _indent(point, 8)
    if kind == "last":
        # Screen the row just written (contiguous, in L1): NaN fails every comparison, so
        # `not (x*x <= thr2)` flags NaN, +-Inf and |Re A| or |Im A| > runaway. A separate loop over the
        # real components: folded into the point loop, the reduction costs the vectoriser dearly.
        x = sp.Symbol("A0[j]", real=True)
        out += ["    for j in range(2 * nz):", f"        bad = bad | (not ({_print(x**2)} <= thr2))", "    return bad"]

    inv_subs, inv_red = _cse([e for _, e in low.invariants], "p")
    inv_lines = [f"{s} = {_print(e)}" for s, e in inv_subs]
    inv_lines += [f"{k} = {_print(e)}" for (k, _), e in zip(low.invariants, inv_red, strict=True)]
    inv_locals = [str(s) for s, _ in inv_subs] + [str(k) for k, _ in low.invariants]
    consts = ", ".join(f"double {c}" for c in _STAGE_CONSTS[kind])
    sig = ", ".join(x for x in (_GRID_SIG[kind], "Py_ssize_t nx, Py_ssize_t nz", consts, _PARAMS_SIG) if x)
    call_rows = {"Um": "U + 2*nz*im", "U0": "U + 2*nz*i", "Up": "U + 2*nz*ip"}
    args = [call_rows[r] for r in stencil_rows] + [f"{_GRID_ARRAYS[n]} + 2*nz*i" for n, _ in _ROW_ARRAYS[kind]]
    args += ["nz"] + list(body.scalars)
    call = f"_row_{kind}_{variant}({', '.join(args)})"
    out += [
        "",
        f"cdef {ret} _{kind}_{variant}({sig}) noexcept nogil:",
        f'    """{kind} stage of {variant}: {_KIND_DOC[kind]}"""',
        "    cdef Py_ssize_t i, im, ip",
        "    cdef double " + ", ".join(inv_locals),
    ]
    if kind == "last":
        out.append("    cdef int bad = 0")
    out += _indent(inv_lines, 4)
    out.append("    for i in range(nx):")
    if dim == 2:
        out += _indent(["im = i - 1 if i > 0 else nx - 1", "ip = i + 1 if i < nx - 1 else 0"], 8)
    out.append(f"        {'bad = bad | ' if kind == 'last' else ''}{call}")
    if kind == "last":
        out.append("    return bad")
    return "\n".join(out) + "\n"


_DRIVER = """
def rk4_{v}(double complex[:, ::1] A, double complex[:, ::1] U1, double complex[:, ::1] U2,
        double complex[:, ::1] ACC, double dtau, double sigma_c, double D,
        const double[:, ::1] d1, const double[:, ::1] d2, double beta_bar, double gamma_bar,
        double eps, double h, double runaway):
    \"\"\"Advance A in place by d1.shape[0] classic RK4 steps of {v}.

    d1[n, s], d2[n, s]: D1, D2 at stage s (times tau_n, +dtau/2, +dtau/2, +dtau) of step n.
    U1, U2, ACC: work arrays of A's shape, distinct from A and from each other. Returns
    (steps done, blown): blown is True when the last step done produced NaN, Inf, or |Re A| or |Im A|
    > runaway somewhere (A then holds that step's values).
    \"\"\"
    cdef Py_ssize_t nx = A.shape[0], nz = A.shape[1], nsteps = d1.shape[0], n = 0, done = 0
    cdef double half = 0.5 * dtau, third = dtau / 3.0, sixth = dtau / 6.0, thr2 = runaway * runaway
    cdef int bad = 0
    _check(A, U1, U2, ACC, d1, d2)
    cdef double* pa = <double*> &A[0, 0]
    cdef double* p1 = <double*> &U1[0, 0]
    cdef double* p2 = <double*> &U2[0, 0]
    cdef double* pc = <double*> &ACC[0, 0]
    with nogil:
        for n in range(nsteps):
            _first_{v}(pa, p1, pc, nx, nz, half, sixth, sigma_c, D, d1[n, 0], d2[n, 0], beta_bar, gamma_bar, eps, h)
            _mid_{v}(p1, pa, p2, pc, nx, nz, half, third, sigma_c, D, d1[n, 1], d2[n, 1], beta_bar, gamma_bar, eps, h)
            _mid_{v}(p2, pa, p1, pc, nx, nz, dtau, third, sigma_c, D, d1[n, 2], d2[n, 2], beta_bar, gamma_bar, eps, h)
            bad = _last_{v}(p1, pa, pc, nx, nz, sixth, thr2, sigma_c, D, d1[n, 3], d2[n, 3], beta_bar, gamma_bar,
                            eps, h)
            done = n + 1
            if bad:
                break
    return done, bool(bad)


def rhs_{v}(double complex[:, ::1] A, double complex[:, ::1] out, double sigma_c, double D, double D1,
        double D2, double beta_bar, double gamma_bar, double eps, double h):
    \"\"\"out = F(A) of {v} with D1, D2 given (out distinct from A).\"\"\"
    if A.shape[0] != out.shape[0] or A.shape[1] != out.shape[1]:
        raise ValueError("out must have A's shape")
    if A.shape[1] < 3:
        raise ValueError("need at least 3 points along zeta")
    with nogil:
        _rhs_{v}(<double*> &A[0, 0], <double*> &out[0, 0], A.shape[0], A.shape[1], sigma_c, D, D1, D2,
                 beta_bar, gamma_bar, eps, h)
"""

_CHECK = """
def _check(A, U1, U2, ACC, d1, d2):
    if not (A.shape[0] == U1.shape[0] == U2.shape[0] == ACC.shape[0]
            and A.shape[1] == U1.shape[1] == U2.shape[1] == ACC.shape[1]):
        raise ValueError("A, U1, U2, ACC must have one shape")
    if A.shape[1] < 3:
        raise ValueError("need at least 3 points along zeta")
    if d1.shape[0] != d2.shape[0] or d1.shape[1] != 4 or d2.shape[1] != 4:
        raise ValueError("d1, d2 must have shape (nsteps, 4)")
"""

_TABLES = """
RK4 = {{{rk4}}}
RHS = {{{rhs}}}
"""


def _header() -> str:
    """The project's stamp (the format of emit.header): generator, its inputs and their sha256, SymPy.

    The only input is this file (equations, lowering, printer and templates all live here), hashed as
    emit.inputs_digest hashes a declared list: sha256 over name, NUL, bytes, NUL.
    """
    return (
        f"# GENERATED FILE - do not edit. Written by {GENERATOR} (run `make derive`).\n"
        f"# Inputs: {' '.join('derive/' + n for n in INPUTS)}, sha256 {inputs_digest()}\n"
        f"# SymPy {sp.__version__}\n"
    )


def inputs_digest() -> str:
    """sha256 of this generator's inputs (this file), in the project's stamp convention."""
    h = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for name in sorted(INPUTS):
        h.update(name.encode() + b"\0" + (here / name).read_bytes() + b"\0")
    return h.hexdigest()


def kernel_source() -> str:
    """The full text of generated/tdgl_kernels.pyx (deterministic)."""
    parts = [
        _header(),
        _MODULE_DOC.format(
            variants=", ".join(VARIANTS),
            variants_tuple=repr(VARIANTS),
            sympy=sp.__version__,
            digest=inputs_digest(),
            counts=repr(kernel_counts()),
        ),
    ]
    for v in VARIANTS:
        for kind in STAGE_KINDS:
            parts.append("\n\n" + stage_functions(v, kind))
    parts.append(_CHECK)
    for v in VARIANTS:
        parts.append(_DRIVER.format(v=v))
    rk4 = ", ".join(f'"{v}": rk4_{v}' for v in VARIANTS)
    rhs = ", ".join(f'"{v}": rhs_{v}' for v in VARIANTS)
    parts.append(_TABLES.format(rk4=rk4, rhs=rhs))
    return "".join(parts)


def avx2_source() -> str:
    """generated/tdgl_kernels_avx2.pyx: includes the kernels, compiled with AVX2/FMA flags."""
    return _header() + _AVX2_DOC


def write(outdir: Path) -> list[Path]:
    """Write tdgl_kernels.pyx and tdgl_kernels_avx2.pyx into outdir; returns the paths written."""
    outdir = Path(outdir)
    paths = [outdir / OUTPUT, outdir / OUTPUT_AVX2]
    paths[0].write_text(kernel_source())
    paths[1].write_text(avx2_source())
    return paths


if __name__ == "__main__":  # pragma: no cover
    for p in write(Path(__file__).resolve().parent.parent / "generated"):
        print(p)
