"""Speed and stability of the paper's scheme, measured side by side in one process (bench/suite.py runs them).

1. Speed (`speed`): seconds per RK4 step of the generated Cython kernel (the AVX2 build where the CPU has
   it; the headline variant quintic2d, Eq. (17), with time-dependent D1(tau), D2(tau)), of the package's
   numpy reference of the same scheme (solver/reference.py) and of py-pde (optional: `pip install
   'shearband[bench]'`; its own RK4 driver around a custom numba right-hand side that implements the same
   stencils (18)-(20) and the same H1-H3 closure, so nothing is approximated), at n = 64, 100, 256, 512.
   Implementations run interleaved, repetition by repetition, and the minimum over repetitions is reported
   (the least-disturbed one); every implementation is checked against the kernel after the same steps from
   the same data (`max_rel_diff_vs_kernel`). Grid-point-stage updates per second = 4 n^2 / (s per step).
2. Roofline (`roofline`): flops and bytes per point per stage as derive/codegen.py counted them in the
   point loop it printed (exported in the kernels as COUNTS: every +, -, *, / on doubles is one flop,
   index arithmetic excluded; bytes = 16 B per complex grid array read and per array written in the stage
   pass, the compulsory traffic, no write-allocate), the machine's streaming bandwidth measured in the same
   run at the kernel's own footprint (4 complex n x n arrays; the best of numpy's add, copy and scale,
   per-call overhead subtracted) and its flop rate (one-thread dgemm). Fraction = achieved / min(peak flops,
   intensity x bandwidth).
3. Stability (`stability`): the stepper's linear RK4 bound (solver/stepper.py `stability`, reused)
   predicted over grid sizes for the paper's nu0 = 0.20 coefficients, and the bound observed by
   bisection on dtau with the stepper's blow-up detection (see `observed_dtau_max`).
"""

from __future__ import annotations

import ctypes
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from shearband.generated import hybrid as generated_hybrid
from shearband.rundir.errors import BlowUp
from shearband.solver import kernels, reference
from shearband.solver.closure import Closure, ConstantClosure, HybridClosure
from shearband.solver.coefficients import Coefficients, resolve
from shearband.solver.initial import initial_field
from shearband.solver.scene import InitialSpec, Scene, load
from shearband.solver.stepper import RK4_REAL_LIMIT, Stepper, stability

SIZES = (64, 100, 256, 512)
PAPER_N, PAPER_DTAU, TAU_CHECK = 100, 1e-4, 1.35
PAPER_INITIAL = InitialSpec(kind="random-sines", amplitude=0.01, seed=20120516, modes=16, max_wavenumber=10)
SOURCE_ROOT = Path(__file__).resolve().parent.parent


class BenchError(ValueError):
    """Bad bench input (one-line message)."""


# --- counts from the generated code ---------------------------------------------------------------------
RK4_STAGES = ("first", "mid", "mid", "last")


def step_counts(variant: str) -> dict:
    """Per grid point per RK4 step (stages first, mid, mid, last) and per stage on average, from the counts
    derive/codegen.py exported into the compiled kernels (COUNTS)."""
    per = {k: v for k, v in kernels.counts(variant).items() if k in ("first", "mid", "last")}
    fl = sum(per[k]["flops"] for k in RK4_STAGES)
    by = sum(per[k]["bytes"] for k in RK4_STAGES)
    return {
        "variant": variant,
        "stages": per,
        "flops_per_point_step": fl,
        "bytes_per_point_step": by,
        "flops_per_point_stage": fl / 4,
        "bytes_per_point_stage": by / 4,
        "intensity_flop_per_byte": fl / by,
        "counted_from": "derive/codegen.py (stage_counts of the printed point loop), exported as COUNTS",
        "not_counted": "the last stage's blow-up screen (re-reads the row just written, from L1)",
    }


# --- machine probes ------------------------------------------------------------------------------------
def _openblas_threads(n: int | None) -> int | None:
    """Set (n given) or read OpenBLAS's thread count through numpy's bundled library; None if not found."""
    try:
        libs = [ln.split()[-1] for ln in Path("/proc/self/maps").read_text().splitlines() if "openblas" in ln]
    except OSError:
        return None
    for path in dict.fromkeys(libs):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for prefix in ("scipy_openblas", "openblas"):
            for suffix in ("64_", ""):
                get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                put = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                if get is None or put is None:
                    continue
                old = int(get())
                if n is not None:
                    put(ctypes.c_int(n))
                return old
    return None


def measure_flops(size: int = 384, repeats: int = 5) -> dict:
    """One-thread dgemm rate (numpy's OpenBLAS), the machine's flop ceiling for a serial kernel."""
    old = _openblas_threads(1)
    try:
        rng = np.random.default_rng(0)
        a, b = rng.standard_normal((size, size)), rng.standard_normal((size, size))
        a @ b
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            a @ b
            best = min(best, time.perf_counter() - t0)
    finally:
        if old is not None:
            _openblas_threads(old)
    probe = f"dgemm {size}^3, OpenBLAS threads = 1"
    return {"flops_per_s": 2 * size**3 / best, "probe": probe, "threads_set": old is not None}


def measure_bandwidth(footprint_bytes: float, repeats: int = 9, target_s: float = 0.01) -> float:
    """Streaming bytes/s over a footprint of this size: the best of numpy's add (2 loads + 1 store),
    copy and scale (1 load + 1 store) of float64 arrays, per-call overhead (measured on 16 elements)
    subtracted. The best of several streaming kernels and repetitions, so that it is a ceiling."""
    m = max(2048, int(footprint_bytes // 24))
    a, b, c = np.zeros(m), np.ones(m), np.full(m, 2.0)
    s0, s1, s2 = np.zeros(16), np.ones(16), np.ones(16)
    probes = {
        "add": (lambda x, y, z: np.add(y, z, out=x), 24),
        "copy": (lambda x, y, z: np.copyto(x, y), 16),
        "scale": (lambda x, y, z: np.multiply(y, 3.0, out=x), 16),
    }

    def per_call(fn, x, y, z, calls):
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(calls):
                fn(x, y, z)
            best = min(best, (time.perf_counter() - t0) / calls)
        return best

    best_bw = 0.0
    for fn, nbytes in probes.values():
        fn(a, b, c)
        t1 = per_call(fn, a, b, c, 1)
        calls = max(2, int(target_s / max(t1, 1e-7)))
        t = per_call(fn, a, b, c, calls)
        t0 = per_call(fn, s0, s1, s2, 2000)
        best_bw = max(best_bw, nbytes * m / max(t - t0, 0.25 * t))
    return best_bw


# --- the benchmark case ---------------------------------------------------------------------------------
def make_stepper(c: Coefficients, A: np.ndarray, dtau: float, which: str | None = None, runaway: float = 1e6,
                 closure: Closure | None = None) -> Stepper:  # fmt: skip
    """The kernel stepper of these coefficients on A's grid of the box [-1, 1)^2 (a closure may replace theirs)."""
    c = c if closure is None else replace(c, closure=closure)
    return Stepper(A, dtau, 2.0 / A.shape[1], c, runaway=runaway, which=which)


def bound(c: Coefficients, n: int, dtau: float, tau_end: float, closure: Closure | None = None):
    """The stepper's RK4 bound on the n x n grid of [-1, 1)^2 over [0, tau_end]."""
    c = c if closure is None else replace(c, closure=closure)
    return stability((n, n), 2.0 / n, dtau, tau_end, c)


def scene_case(name: str) -> tuple[Scene, Coefficients]:
    """A scene of scenes/ and its coefficients as the runner resolves them (a paper scene whose equation would
    diverge from large data is accepted as `shearband run` accepts it, force=True otherwise)."""
    sc = load(SOURCE_ROOT / "scenes" / f"{name}.toml")
    return sc, resolve(sc, force=True).coefficients


def speed_case() -> tuple[str, Coefficients]:
    """The headline: scenes/paper-subcritical.toml (Eq. 17, nu0 = 0.26, derived coefficients and the H1-H3
    closure); the derived D2_0 is 0, so D2_0 is set to D1_0 / 2 here, so that every stencil term of the
    kernel carries a value."""
    _, c = scene_case("paper-subcritical")
    closure = c.closure
    if isinstance(closure, HybridClosure):
        closure = replace(closure, D2_0=0.5 * closure.D1_0)
    else:  # pragma: no cover - another closure in generated/
        closure = ConstantClosure(0.1, 0.05)
    return "paper-subcritical (Eq. 17, quintic2d, derived) with D2_0 = D1_0/2", replace(c, closure=closure)


# --- implementations ------------------------------------------------------------------------------------
class KernelImpl:
    name = "kernel"

    def __init__(self, c: Coefficients, A0: np.ndarray, dtau: float, which: str | None = None):
        self.c, self.A0, self.dtau, self.which = c, A0, dtau, which
        self.reset()
        self.label = f"generated Cython ({self.st.module.__name__.rsplit('.', 1)[-1]}, {self.st.variant})"

    def reset(self) -> None:
        self.st = make_stepper(self.c, self.A0, self.dtau, which=self.which)

    def run(self, nsteps: int) -> None:
        self.st.advance(nsteps)

    def field(self) -> np.ndarray:
        return self.st.A


class NumpyImpl:
    name = "numpy"
    label = "numpy reference (solver/reference.py, np.roll)"

    def __init__(self, c: Coefficients, A0: np.ndarray, dtau: float):
        self.c, self.A0, self.dtau = c, A0, dtau
        self.h = 2.0 / A0.shape[1]
        self.reset()

    def reset(self) -> None:
        self.A, self.tau = self.A0.copy(), 0.0

    def run(self, nsteps: int) -> None:
        self.A = reference.integrate(self.A, self.tau, self.dtau, nsteps, self.c, self.h)
        self.tau += nsteps * self.dtau

    def field(self) -> np.ndarray:
        return self.A


def pypde_available() -> str | None:
    """py-pde's version, or None if it is not installed."""
    try:
        import pde  # noqa: F401
    except Exception:
        return None
    import pde

    return str(pde.__version__)


class PyPDEImpl:
    """py-pde's fixed-step RK4 (RungeKuttaSolver, adaptive=False, numba backend) around a custom numba
    right-hand side: the stencils (18)-(20), the H1-H3 closure D1(tau), D2(tau) (the generated
    generated/hybrid.py log_weight, compiled by numba) evaluated at each stage's time inside the compiled
    function, and the cubic/quintic nonlinearity. Nothing is approximated."""

    name = "pypde"

    def __init__(self, c: Coefficients, A0: np.ndarray, dtau: float):
        import warnings

        import pde

        self.c, self.A0, self.dtau = c, A0, dtau
        nx, nz = A0.shape
        self.label = f"py-pde {pde.__version__} (its RK4, custom numba RHS)"
        grid = pde.CartesianGrid([[-1.0, 1.0], [-1.0, 1.0]], [nx, nz], periodic=True)
        self.state = pde.ScalarField(grid, np.array(A0, dtype=np.complex128), dtype=np.complex128)
        eq = _tdgl_pde_class()(c, 2.0 / nz)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            solver = pde.solvers.RungeKuttaSolver(eq, backend="numba", adaptive=False)
            self.stepper = solver.make_stepper(self.state, dt=dtau)
            self.reset()
            self.run(1)  # compile
        self.compile_s = time.perf_counter() - t0
        self.reset()

    def reset(self) -> None:
        self.state.data[...] = self.A0
        self.t = 0.0

    def run(self, nsteps: int) -> None:
        self.t = self.stepper(self.state, self.t, self.t + nsteps * self.dtau)

    def field(self) -> np.ndarray:
        return np.array(self.state.data)


def _tdgl_pde_class():
    import pde

    class TDGL(pde.PDEBase):
        complex_valued = True

        def __init__(self, c: Coefficients, h: float):
            super().__init__()
            self.c, self.h = c, h
            d = c.closure
            if isinstance(d, HybridClosure):
                self.args, self.d10, self.d20 = (d.eps, d.S0, d.sigma_c, d.D_T, d.q_c, d.q_xi), d.D1_0, d.D2_0
            elif isinstance(d, ConstantClosure):
                self.args, self.d10, self.d20 = None, d.D1, d.D2
            else:  # pragma: no cover
                raise BenchError("py-pde right-hand side: the closure must be H1-H3 or constant")

        def evolution_rate(self, state, t=0):
            out = state.copy()
            out.data[...] = reference.rhs(state.data, self.c, *self.c.closure(t), self.h)
            return out

        def make_evolution_rate(self, state, backend):
            import numba

            c = self.c
            sig, D, beta, eg = c.sigma_c, c.D, c.beta_bar, c.quintic
            d10, d20, h = self.d10, self.d20, self.h
            ih2, iq = 1.0 / h**2, 1.0 / (4 * h**2)
            log_weight = numba.njit(generated_hybrid.log_weight)
            eps_, s0, sc, dt_, qc, qx = self.args if self.args else (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)

            def rhs(a, t):
                amp = math.exp(log_weight(t, eps_, s0, sc, dt_, qc, qx))
                d1, d2 = d10 * amp, d20 * amp
                nx, nz = a.shape
                out = np.empty_like(a)
                for i in range(nx):
                    im = i - 1 if i > 0 else nx - 1
                    ip = i + 1 if i < nx - 1 else 0
                    for j in range(nz):
                        jm = j - 1 if j > 0 else nz - 1
                        jp = j + 1 if j < nz - 1 else 0
                        u = a[i, j]
                        lap_z = (a[i, jp] - 2 * u + a[i, jm]) * ih2
                        lap_x = (a[ip, j] - 2 * u + a[im, j]) * ih2
                        mix = (a[ip, jp] - a[ip, jm] - a[im, jp] + a[im, jm]) * iq
                        s = u.real * u.real + u.imag * u.imag
                        out[i, j] = sig * u + d1 * lap_x + d2 * mix + D * lap_z + u * s * (beta + eg * s)
                return out

            return rhs

    return TDGL


# --- timing ---------------------------------------------------------------------------------------------
def _timed(impl, nsteps: int) -> float:
    impl.reset()
    t0 = time.perf_counter()
    impl.run(nsteps)
    return (time.perf_counter() - t0) / nsteps


def time_side_by_side(impls: list, target_s: float, repeats: int, max_steps: int = 20000) -> dict[str, dict]:
    """Seconds per step of each implementation, interleaved repetition by repetition; min and median."""
    steps = {}
    for im in impls:
        t1 = _timed(im, 2)
        steps[im.name] = int(min(max_steps, max(2, target_s / max(t1, 1e-7))))
    times: dict[str, list[float]] = {im.name: [] for im in impls}
    for _ in range(repeats):
        for im in impls:
            times[im.name].append(_timed(im, steps[im.name]))
    return {
        k: {"s_per_step": min(v), "s_per_step_median": float(np.median(v)), "steps_per_rep": steps[k], "reps": len(v)}
        for k, v in times.items()
    }


def agreement(impls: list, nsteps: int) -> dict[str, float]:
    """max |A_impl - A_kernel| / max |A_kernel| after the same nsteps from the same data."""
    fields = {}
    for im in impls:
        im.reset()
        im.run(nsteps)
        fields[im.name] = im.field()
    ref = fields["kernel"]
    scale = float(np.max(np.abs(ref)))
    return {k: float(np.max(np.abs(v - ref)) / scale) for k, v in fields.items() if k != "kernel"}


def speed(sizes=SIZES, target_s: float = 0.15, repeats: int = 5, with_pypde: bool = True, log=print) -> dict:
    """The side-by-side speed table and the kernel's roofline fraction at each n."""
    label, case = speed_case()
    counts = step_counts(kernels.variant(case.model, 2))
    flops = measure_flops()
    pypde = pypde_available() if with_pypde else None
    rows = []
    for n in sizes:
        A0 = initial_field(PAPER_INITIAL, n, 2)
        dmax = bound(case, n, 1e-7, 0.01).dtau_max
        dtau = 0.5 * dmax
        impls = [KernelImpl(case, A0, dtau), NumpyImpl(case, A0, dtau)]
        compile_s = None
        if pypde:
            try:
                impls.append(PyPDEImpl(case, A0, dtau))
                compile_s = impls[-1].compile_s
            except Exception as exc:  # pragma: no cover - depends on the optional install
                log(f"  py-pde failed at n = {n}: {exc}")
        t = time_side_by_side(impls, target_s, repeats)
        agree = agreement(impls, 20)
        bw = measure_bandwidth(4 * 16 * n * n)
        tk = t["kernel"]["s_per_step"]
        ach_bw = counts["bytes_per_point_step"] * n * n / tk
        ach_fl = counts["flops_per_point_step"] * n * n / tk
        roof = min(flops["flops_per_s"], counts["intensity_flop_per_byte"] * bw)
        row = {
            "n": n,
            "dtau": dtau,
            "footprint_bytes": 4 * 16 * n * n,
            "impls": {},
            "bandwidth_bytes_per_s": bw,
            "kernel_bytes_per_s": ach_bw,
            "kernel_flops_per_s": ach_fl,
            "roofline_flops_per_s": roof,
            "roofline_fraction": ach_fl / roof,
            "bandwidth_fraction": ach_bw / bw,
            "pypde_compile_s": compile_s,
        }
        for im in impls:
            s = t[im.name]["s_per_step"]
            row["impls"][im.name] = {
                "label": im.label,
                **t[im.name],
                "us_per_step": 1e6 * s,
                "point_stage_updates_per_s": 4 * n * n / s,
                "ratio_to_kernel": s / tk,
                "max_rel_diff_vs_kernel": agree.get(im.name, 0.0),
            }
        rows.append(row)
        log(
            f"  n = {n:4d}: "
            + ", ".join(f"{k} {v['us_per_step']:.1f} us" for k, v in row["impls"].items())
            + f"; roofline {100 * row['roofline_fraction']:.0f}%"
        )
    return {"case": label, "counts": counts, "flops_probe": flops, "pypde": pypde, "rows": rows}


# --- stability: predicted against observed ----------------------------------------------------------------
def observed_dtau_max(
    case: Coefficients,
    n: int,
    predicted: float,
    closure: Closure | None = None,
    steps: int = 800,
    tau_span: float | None = None,
    rel_tol: float = 2e-3,
    noise: float = 1e-10,
    runaway: float = 1e-2,
    seed: int = 0,
) -> float:
    """The largest stable dtau found by bisection with the stepper's blow-up detection.

    Each trial runs the generated kernel from seeded noise of amplitude `noise` (every grid mode present,
    far in the linear regime) for `steps` steps (or up to tau_span), and counts as unstable when BlowUp
    fires: |Re A| or |Im A| above `runaway`, a growth of 1e8 (with tau_span: max(steps, tau_span / dtau)
    steps from tau = 0, the real time-dependent run). An unstable mode at dtau = (1 + delta)
    dtau_max grows by about 1 + 4.2 delta per step, so 800 steps resolve the bound to about 1%.
    """
    rng = np.random.default_rng(seed)
    A0 = noise * (rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)))

    def blows(dt: float) -> bool:
        k = steps if tau_span is None else max(steps, int(math.ceil(tau_span / dt)))
        st = make_stepper(case, A0, dt, runaway=runaway, closure=closure)
        try:
            st.advance(k)
        except BlowUp:
            return True
        return False

    lo, hi = 0.8 * predicted, 1.25 * predicted
    for _ in range(8):
        if not blows(lo):
            break
        hi, lo = lo, lo / 1.25
    for _ in range(8):
        if blows(hi):
            break
        lo, hi = hi, hi * 1.25
    while hi / lo - 1 > rel_tol:
        mid = math.sqrt(lo * hi)
        if blows(mid):
            hi = mid
        else:
            lo = mid
    return math.sqrt(lo * hi)


def stability_study(sizes=(16, 32, 64, 100, 128, 256, 512), quick: bool = False, log=print) -> dict:
    """For the paper's nu0 = 0.20 coefficients (Eq. 16, derived D1(tau), D2 = 0):

    - predicted (the stepper's bound over every stage time of a run to tau = 1.35: the worst case, at
      tau = 0 where D1 = D1_0) and the bound once D1 has decayed (D1 = D2 = 0);
    - observed with D1, D2 frozen at their tau = 0 values (the setting the linear bound speaks of);
    - observed on the real run from tau = 0 (D1 decays within tau ~ 0.05) for max(800 steps, tau 0.1), n <= 128.
    """
    _, case = scene_case("paper-supercritical")
    d0 = case.closure(0.0)
    frozen = ConstantClosure(float(d0[0]), float(d0[1]))
    rows = []
    for n in sizes:
        pred = bound(case, n, PAPER_DTAU, TAU_CHECK)
        late = bound(case, n, PAPER_DTAU, TAU_CHECK, closure=ConstantClosure(0.0, 0.0))
        row = {
            "n": n,
            "h": 2.0 / n,
            "predicted": pred.dtau_max,
            "lambda_min": pred.lambda_min,
            "tau_of_lambda_min": pred.tau_at,
            "predicted_after_D1_decay": late.dtau_max,
            "paper_dtau_inside": PAPER_DTAU <= pred.dtau_max,
        }
        row["observed_frozen"] = observed_dtau_max(case, n, pred.dtau_max, closure=frozen)
        row["observed_over_predicted"] = row["observed_frozen"] / pred.dtau_max
        if not quick and n <= 128:
            row["observed_time_dependent_run"] = observed_dtau_max(case, n, late.dtau_max, tau_span=0.1)
        rows.append(row)
        msg = f"  n = {n:4d}: predicted {pred.dtau_max:.4e}, observed (frozen D1_0) {row['observed_frozen']:.4e}"
        if "observed_time_dependent_run" in row:
            msg += f", observed (run to tau 0.1) {row['observed_time_dependent_run']:.4e}"
        log(msg)
    return {
        "case": "paper-supercritical",
        "D1_D2_at_tau0": [float(d0[0]), float(d0[1])],
        "rk4_real_axis_limit": RK4_REAL_LIMIT,
        "rows": rows,
        "method": observed_dtau_max.__doc__.strip().splitlines()[0],
    }
