"""The `shearband` command line: query the model, run scenes.

Every sub-command prints a readable table, or JSON with --json. Bad input ends with a one-line
error naming the parameter and its valid range, exit status 2, and no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Callable, Sequence

from shearband.rundir.errors import ParameterError
from shearband.solver import __version__, homogeneous, linear_theory

EXIT_USAGE = 2


def _emit(data: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(data, indent=1))
        return
    width = max(len(k) for k in data)
    for k, v in data.items():
        if isinstance(v, float):
            v = f"{v:.10g}"
        elif isinstance(v, list):
            v = "\n".join(
                (" " * (width + 2) if i else "") + (f"{x[0]:+.10e} {x[1]:+.10e}i" if isinstance(x, list) else str(x))
                for i, x in enumerate(v)
            )
        print(f"{k:<{width}}  {v}")


def _transport(args: argparse.Namespace) -> None:
    homogeneous.check_nu0(args.nu0)
    homogeneous.check_e(args.e)
    from shearband.generated import model

    _emit({k: float(v) for k, v in model.table1(args.nu0, args.e).items()}, args.json)


Q_MAX = 1e4
"""|q| above this is far outside the long-wave theory (k = eps q): refused."""


def _linear(args: argparse.Namespace) -> None:
    for name in ("q_zeta", "q_xi"):
        q = getattr(args, name)
        if not abs(q) <= Q_MAX:
            raise ParameterError(f"--{name.replace('_', '-')} = {q!r}: want a finite wavenumber with |q| <= {Q_MAX:g}")
    st = homogeneous.resolve(args.nu0, args.eps, theta0=args.theta0, e=args.e)
    ev = linear_theory.eigenvalues(st, args.eps * args.q_xi, args.eps * args.q_zeta)
    _emit(
        {
            "nu0": st.nu0,
            "eps": st.eps,
            "e": st.e,
            "theta0": st.theta0,
            "q_xi": args.q_xi,
            "q_zeta": args.q_zeta,
            "eigenvalues": [[float(z.real), float(z.imag)] for z in ev],
            "sigma_asymptotic": linear_theory.sigma_asymptotic(st.nu0, st.theta0, args.q_xi, args.q_zeta),
            "sigma_exact_over_eps2": _top_slow(ev, args.eps, 2 if args.q_xi == 0 else 1),
        },
        args.json,
    )


def _top_slow(ev: Sequence[complex], eps: float, n_slow: int) -> float:
    """Largest real part among the n_slow eigenvalues of smallest modulus (the slow ones), over eps^2."""
    return max(z.real for z in sorted(ev, key=abs)[:n_slow]) / eps**2


def _theta0(args: argparse.Namespace) -> float | None:
    """--theta0, or 1 (the paper's temperature) when neither --theta0 nor --e is given."""
    return 1.0 if args.theta0 is None and args.e is None else args.theta0


def _coefficients(args: argparse.Namespace) -> None:
    from shearband.solver import landau

    _emit(_flat(landau.coefficients(args.nu0, theta0=_theta0(args), e=args.e, eps=args.eps, L=args.L)), args.json)


def _critical_box(args: argparse.Namespace) -> None:
    from shearband.solver import landau

    _emit(_flat(landau.critical_box(args.nu0, theta0=_theta0(args), e=args.e, eps=args.eps)), args.json)


def _flat(row: dict) -> dict:
    """The slaved rates dict as slaved_rate_h=N keys (one level, for the table and the JSON alike)."""
    rates = row.pop("slaved_slow_rates", {}) or {}
    return {**row, **{f"slaved_rate_{k}": v for k, v in rates.items()}}


def _linear_survey(args: argparse.Namespace) -> None:
    rows = [linear_theory.coefficient_row(nu) for nu in (0.20, 0.26)]
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print("Linear theory at the paper's densities (theta0 = 1, box zeta in [-1, 1), units of tau):")
    print(f"{'nu0':>6} {'q_c':>9} {'sigma_c':>12} {'D':>10} {'dsigma/dq':>11}")
    for r in rows:
        print(f"{r['nu0']:6.3f} {r['q_c']:9.5f} {r['sigma_c']:12.6f} {r['D']:10.6f} {r['dsigma_dq']:11.6f}")
    print("sigma_c < 0: the homogeneous shear state is linearly stable there (the paper says unstable).")
    print("See generated/linear_survey.json and generated/derivation.md.")


def _number(name: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            return float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None

    return parse


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _add_run(sub: argparse._SubParsersAction) -> None:
    """`shearband run SCENE [--out DIR] [--set KEY=VALUE ...] [--force]` (solver/runner.py)."""

    def run(args: argparse.Namespace) -> None:
        from shearband.solver import runner

        status = runner.cli(args)
        if status:
            sys.exit(status)

    r = sub.add_parser("run", help="run a TDGL scene file (scenes/*.toml): snapshots, steady state, figures")
    r.add_argument("scene", help="path of the scene file")
    r.add_argument("--out", help="run directory (default runs/<scene name>/<hash of the resolved scene>)")
    r.add_argument("--overwrite", action="store_true", help="replace the run in a non-empty run directory")
    r.add_argument("--resume", metavar="DIR", help="continue the interrupted or killed run in DIR")
    r.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scene value (repeatable)")
    r.add_argument("--force", action="store_true", help="run past the stability and convergence refusals")
    r.set_defaults(func=run)


DELEGATED = (
    ("hydro1d", "shearband.hydro.hydro1d", "add_hydro1d_arguments", "main_hydro1d",
     "direct simulation of the full 1D (layering) hydrodynamics, Eqs. (1)-(6)"),
    ("hydro2d", "shearband.hydro.runner", "add_arguments", "main",
     "direct simulation of the full 2D hydrodynamics of a scene (scenes/dns-*.toml)"),
    ("closure", "shearband.solver.closure_query", "add_arguments", "main",
     "ln(|A(tau)|/|A(0)|) of one sheared-frame mode: the TDGL with a closure, and (--hydro) the linearised"
     " hydrodynamics"),
    ("sweep", "shearband.studies.sweep", "add_arguments", "main",
     "run a sweep file (sweeps/*.toml) on Dask: one table, one figure, cached tasks"),
)  # fmt: skip
"""Sub-commands whose arguments and entry point live in their module: (name, module, arguments, main, help)."""


def _add_delegated(sub: argparse._SubParsersAction, name: str, module: str, arguments: str, main: str,
                   help_text: str) -> None:  # fmt: skip
    """`shearband NAME ...` run by module.main(args); a non-zero return is the exit status."""
    mod = importlib.import_module(module)
    p = sub.add_parser(name, help=help_text)
    getattr(mod, arguments)(p)

    def run(args: argparse.Namespace) -> None:
        status = getattr(mod, main)(args)
        if status:
            sys.exit(status)

    p.set_defaults(func=run)


def _add_bench(sub: argparse._SubParsersAction) -> None:
    """`shearband bench [--quick] [--json] [--out DIR]` (bench/suite.py)."""

    def bench(args: argparse.Namespace) -> None:
        from shearband.bench import suite as b

        b.cli(args)

    b = sub.add_parser("bench", help="speed, roofline, stability and work-precision of the solvers, side by side")
    b.add_argument("--quick", action="store_true", help="n = 100 only, a few seconds; prints, writes nothing")
    b.add_argument("--json", action="store_true", help="print the results as JSON")
    b.add_argument("--out", default="bench", help="output directory of the full run (default bench/)")
    b.set_defaults(func=bench)


def _state_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--nu0", type=_number("nu0"), required=True)
    p.add_argument("--theta0", type=_number("theta0"), help="homogeneous temperature (default 1)")
    p.add_argument("--e", type=_number("e"), help="restitution coefficient (then theta0 follows)")
    p.add_argument("--eps", type=_number("eps"), default=0.01,
                   help="shear rate 2d/L of the units: beta_bar = eps c3, gamma_bar = eps c5 (default 0.01)")
    p.add_argument("--json", action="store_true")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command."""
    p = _Parser(prog="shearband", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"shearband {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    t = sub.add_parser("transport", help="Table 1 functions g, p, xi, eta, kappa, lambda at (nu0, e)")
    t.add_argument("--nu0", type=_number("nu0"), required=True)
    t.add_argument("--e", type=_number("e"), required=True)
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=_transport)

    ln = sub.add_parser("linear", help="spectrum of the linearised operator at wavevector eps*(q_xi, q_zeta)")
    ln.add_argument("--nu0", type=_number("nu0"), required=True)
    ln.add_argument("--eps", type=_number("eps"), required=True)
    ln.add_argument("--theta0", type=_number("theta0"))
    ln.add_argument("--e", type=_number("e"))
    ln.add_argument("--q-zeta", type=_number("q-zeta"), required=True)
    ln.add_argument("--q-xi", type=_number("q-xi"), default=0.0)
    ln.add_argument("--json", action="store_true")
    ln.set_defaults(func=_linear)

    c = sub.add_parser("coefficients", help="TDGL coefficients at (nu0, theta0 or e, eps, L): the critical mode,"
                       " sigma_c, D, c3, c5, beta_bar, gamma_bar, the spectral gap")
    _state_arguments(c)
    c.add_argument("--L", type=_number("L"), default=None, help="box height in particle diameters (default 2/eps)")
    c.set_defaults(func=_coefficients)

    cb = sub.add_parser("critical-box", help="the box height L_c where the longest harmonic turns unstable,"
                        " with the coefficients there")
    _state_arguments(cb)
    cb.set_defaults(func=_critical_box)

    s = sub.add_parser("linear-survey", help="linear theory at the paper's two densities")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_linear_survey)
    _add_run(sub)
    for entry in DELEGATED:
        _add_delegated(sub, *entry)
    _add_bench(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `shearband` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "theta0", None) is not None and getattr(args, "e", None) is not None:
        parser.exit(EXIT_USAGE, "shearband: error: give exactly one of --theta0 and --e\n")
    try:
        args.func(args)
    except ParameterError as exc:
        parser.exit(EXIT_USAGE, f"shearband: error: {exc}\n")
    except BrokenPipeError:  # the reader went away (e.g. `| head`): nothing more to say
        sys.stderr.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
