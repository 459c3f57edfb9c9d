"""`shearband closure`: one sheared-frame Fourier mode of the 2D TDGL (16)-(17), linear part, with a closure,
and (--hydro) the same mode of the linearised hydrodynamics of Eqs. (1)-(6).

The mode is named by its scaled hydrodynamic wavevector at tau = 0, (q_xi, q_zeta), k = eps q. Under
assumption A1 (derive/closure.py: A is the envelope of e^{i q_c zeta}) it is the TDGL's Fourier mode
K = (q_xi, q_zeta - q_c), and

    ln(|A(tau)| / |A(0)|) = (sigma_c - D K_zeta^2) tau + int_0^tau (xi-part of the closure's rate),

the xi-part being -D1 K_xi^2 - D2 K_xi K_zeta for the constant and H1-H3 closures (integrals of D1, D2)
and the adiabatic closure's exact per-mode exponent otherwise. --hydro integrates d phi/dt = L(k(t)) phi,
k(t) = eps (q_xi, q_zeta - eps t q_xi), t = tau / eps^2, from the least stable eigenvector of L(k(0)) and
prints ln(|nu_hat(t)| / |nu_hat(0)|): a Taylor series in t (exact, L being quadratic in t along k(t)) summed to
round-off in fixed-point integers with 10^-dps resolution relative to the solution, renormalised every step.
Extended precision is needed beyond tau ~ 0.15, where the least damped branch changes and the branch taking
over is seeded some 10^-40 below the solution: double precision scatters there by several units of ln.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence

import mpmath
import numpy as np

from shearband.rundir.errors import ParameterError

from . import homogeneous, linear_theory
from .closure import AdiabaticClosure, Closure, ConstantClosure, HybridClosure, SlowRate
from .tables import TableError

CLOSURE_NAMES = ("adiabatic", "hybrid-H1-H3", "constant")
Q_MAX = 1e4
TAU_MAX = 20.0


def _number(name: str):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return value

    return parse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `shearband closure`."""
    parser.add_argument("--nu0", type=_number("--nu0"), required=True, help="mean area fraction")
    state = parser.add_mutually_exclusive_group(required=True)
    state.add_argument("--theta0", type=_number("--theta0"), help="homogeneous temperature")
    state.add_argument("--e", type=_number("--e"), help="restitution coefficient (theta0 then follows)")
    parser.add_argument("--eps", type=_number("--eps"), default=0.01, help="shear rate 2d/L (default 0.01)")
    parser.add_argument("--q-xi", type=_number("--q-xi"), required=True, help="scaled wavevector, xi component")
    parser.add_argument("--q-zeta", type=_number("--q-zeta"), required=True, help="... zeta component at tau = 0")
    parser.add_argument("--tau", type=_number("--tau"), nargs="+", required=True, help="times (units of tau)")
    parser.add_argument("--closure", choices=CLOSURE_NAMES, default="adiabatic",
                        help="the closure of the TDGL's xi-dependence (default adiabatic)")
    parser.add_argument("--d1", type=_number("--d1"), help="D1 of --closure constant")
    parser.add_argument("--d2", type=_number("--d2"), help="D2 of --closure constant")
    parser.add_argument("--hydro", action="store_true",
                        help="also integrate the linearised hydrodynamics (extended precision; seconds to minutes)")
    parser.add_argument("--dps", type=int, default=60, help="decimal digits of the --hydro integration (default 60)")
    parser.add_argument("--json", action="store_true", help="print JSON")


# --- the TDGL side ----------------------------------------------------------------------------------------
def make_closure(name: str, nu0: float, theta0: float, eps: float, q_c: float, d1: float | None = None,
                 d2: float | None = None, e: float | None = None) -> Closure:
    """The named closure at (nu0, theta0, eps); ParameterError if it cannot be had."""
    if name == "constant":
        if d1 is None or d2 is None:
            raise ParameterError("--closure constant needs --d1 and --d2")
        return ConstantClosure(float(d1), float(d2))
    if d1 is not None or d2 is not None:
        raise ParameterError(f"--d1, --d2 are the constants of --closure constant, not of {name}")
    if name == "hybrid-H1-H3":
        try:
            return HybridClosure.derived(nu0, theta0, eps)
        except TableError as exc:
            raise ParameterError(f"--closure hybrid-H1-H3: {exc}") from None
    if name == "adiabatic":
        return AdiabaticClosure(nu0, theta0, eps, q_c, e=e)
    raise ParameterError(f"--closure {name!r}: want one of {', '.join(CLOSURE_NAMES)}")


def _layering(sigma_c: float, D: float, K_zeta: float) -> float:
    from shearband.generated import closure as generated_closure

    return float(generated_closure.layering_rate(sigma_c, D, K_zeta))


def ln_ratio(closure: Closure, sigma_c: float, D: float, K_xi: float, K_zeta: float,
             taus: Sequence[float]) -> list[float]:
    """ln(|A(tau)|/|A(0)|) of the TDGL's Fourier mode K from the linear part of Eq. (16) with the closure."""
    taus = np.asarray(taus, float)
    base = _layering(sigma_c, D, K_zeta) * taus
    if K_xi == 0.0:
        return [float(x) for x in base]
    if closure.per_mode:
        xi = closure.xi_exponent(K_xi, K_zeta, 0.0, taus)  # type: ignore[attr-defined]
    else:
        from .closure import _integrals

        order = np.argsort(taus)
        edges = np.concatenate([[0.0], taus[order]])
        pieces = np.array(_integrals(closure, list(zip(edges[:-1], edges[1:], strict=True))))
        I1, I2 = np.empty(taus.size), np.empty(taus.size)
        I1[order], I2[order] = np.cumsum(pieces[:, 0]), np.cumsum(pieces[:, 1])
        xi = -(K_xi**2) * I1 - K_xi * K_zeta * I2
    return [float(x) for x in base + xi]


# --- the hydrodynamic side --------------------------------------------------------------------------------
def hydro_ln_ratio(nu0: float, theta0: float, eps: float, e: float, q_xi: float, q_zeta: float,
                   taus: Sequence[float], dps: int = 60, rho: float = 8.0) -> list[float]:
    """ln(|nu_hat(t)| / |nu_hat(0)|) of the linearised hydrodynamics, t = tau / eps^2, from the least stable
    eigenvector of L(k(0)) (the operator of generated/closure.py, its parts as the doubles it prints).

    Along k(t) = (k_x, k_y0 - eps t k_x) the operator is M0 + s M1 + s^2 M2 in s = t - t0, so the Taylor
    coefficients of a step obey (n + 1) c_(n+1) = M0 c_n + M1 c_(n-1) + M2 c_(n-2) exactly; steps keep
    ||h M0|| + h^2 ||M1|| + h^3 ||M2|| <= rho, the step matrices are formed at the working precision (so the
    path is the same smooth one at every step), terms are summed until three in a row vanish at the fixed-point
    resolution 2^-bits (bits = dps log2(10) + guard bits for the e^rho cancellation)."""
    rate = SlowRate(nu0, theta0, eps, e)
    bits = int(math.ceil(dps * math.log2(10))) + 16 + int(math.ceil(rho / math.log(2)))
    with mpmath.workdps(int(bits / math.log2(10)) + 10):
        P = {pw: mpmath.matrix([[mpmath.mpc(complex(x)) for x in row] for row in part])
             for pw, part in zip(rate.powers, rate.parts, strict=True)}  # fmt: skip
        kx, ky0 = mpmath.mpf(eps) * mpmath.mpf(q_xi), mpmath.mpf(eps) * mpmath.mpf(q_zeta)
        c = -mpmath.mpf(eps) * kx

        def operator(a):
            return sum((kx**pa * a**pb * P[(pa, pb)] for pa, pb in rate.powers), mpmath.zeros(4, 4))

        vals, vecs = mpmath.eig(operator(ky0))
        i = max(range(4), key=lambda j: vals[j].real)
        vec = [vecs[r, i] for r in range(4)]
        big = max(vec, key=abs)
        y = [_fixed_mp(z / big, bits) for z in vec]
        ln0 = _ln_abs(y[0], bits)
        targets = sorted((mpmath.mpf(float(tau)) / mpmath.mpf(eps) ** 2, k) for k, tau in enumerate(taus))
        out = [0.0] * len(taus)
        t, log_scale = mpmath.mpf(0), 0.0
        for t_out, k in targets:
            while t < t_out:
                a = ky0 + c * t
                M0 = operator(a)
                M1 = c * (P[(0, 1)] + kx * P[(1, 1)] + 2 * a * P[(0, 2)])
                M2 = c**2 * P[(0, 2)]
                n0, n1, n2 = (float(mpmath.mnorm(m, "inf")) for m in (M0, M1, M2))
                h = rho / n0 if n0 > 0 else float(t_out - t)
                while h * n0 + h * h * n1 + h**3 * n2 > rho:
                    h *= 0.9
                h = mpmath.mpf(h)
                last = t + h >= t_out
                if last:
                    h = t_out - t
                y = _taylor_step(y, [h * M0, h**2 * M1, h**3 * M2], bits)
                t = t_out if last else t + h
                shift = max(max(abs(r), abs(i)) for r, i in y).bit_length() - 1 - bits
                if shift > 0:
                    y = [((r + (1 << (shift - 1))) >> shift, (i + (1 << (shift - 1))) >> shift) for r, i in y]
                elif shift < 0:
                    y = [(r << -shift, i << -shift) for r, i in y]
                log_scale += shift * math.log(2)
            out[k] = _ln_abs(y[0], bits) + log_scale - ln0
    return out


def _fixed_mp(z, bits: int) -> tuple[int, int]:
    z = mpmath.mpc(z)
    return int(mpmath.nint(mpmath.ldexp(z.real, bits))), int(mpmath.nint(mpmath.ldexp(z.imag, bits)))


def _ln_abs(z: tuple[int, int], bits: int) -> float:
    r, i = z
    with mpmath.workdps(30):
        return float(mpmath.log(mpmath.sqrt(mpmath.mpf(r) ** 2 + mpmath.mpf(i) ** 2)) - bits * mpmath.log(2))


def _taylor_step(y: list[tuple[int, int]], mats: list, bits: int) -> list[tuple[int, int]]:
    """y(t0 + h) from the recursion with N_m = h^(m+1) M_m (mpmath matrices, made fixed-point)."""
    rows = []
    for m in mats:
        rows.append([[(j, *_fixed_mp(m[i, j], bits)) for j in range(4) if m[i, j] != 0] for i in range(4)])
    hist = [y, [(0, 0)] * 4, [(0, 0)] * 4]
    total = [list(v) for v in y]
    zeros = 0
    for n in range(100_000):
        div = (n + 1) << bits
        half = div >> 1
        new = []
        for i in range(4):
            ar = ai = 0
            for m, rmat in enumerate(rows):
                c = hist[m]
                for j, mr, mi in rmat[i]:
                    xr, xi = c[j]
                    ar += mr * xr - mi * xi
                    ai += mr * xi + mi * xr
            new.append(((ar + half) // div, (ai + half) // div))
        hist = [new, hist[0], hist[1]]
        if any(r or i for r, i in new):
            zeros = 0
            for i in range(4):
                total[i][0] += new[i][0]
                total[i][1] += new[i][1]
        else:
            zeros += 1
            if zeros == 3:
                return [(r, i) for r, i in total]
    raise RuntimeError("the Taylor series did not reach round-off")  # pragma: no cover


# --- the command ------------------------------------------------------------------------------------------
def query(args: argparse.Namespace) -> dict:
    """The record `shearband closure` prints (ParameterError on bad input)."""
    homogeneous.check_nu0(args.nu0)
    homogeneous.check_eps(args.eps)
    for name in ("q_xi", "q_zeta"):
        q = getattr(args, name)
        if not abs(q) <= Q_MAX:
            raise ParameterError(f"--{name.replace('_', '-')} = {q!r}: want |q| <= {Q_MAX:g} (k = eps q)")
    for t in args.tau:
        if not 0.0 <= t <= TAU_MAX:
            raise ParameterError(f"--tau {t!r}: want 0 <= tau <= {TAU_MAX:g}")
    if args.dps < 20 or args.dps > 400:
        raise ParameterError(f"--dps {args.dps}: want 20 ... 400 decimal digits")
    st = homogeneous.resolve(args.nu0, args.eps, theta0=args.theta0, e=args.e)
    row = linear_theory.coefficient_row(st.nu0, st.theta0)
    q_c, sigma_c, D = row["q_c"], row["sigma_c"], row["D"]
    closure = make_closure(args.closure, st.nu0, st.theta0, st.eps, q_c, args.d1, args.d2, e=st.e)
    K_xi, K_zeta = float(args.q_xi), float(args.q_zeta) - q_c
    out = {
        "nu0": st.nu0, "theta0": st.theta0, "e": st.e, "eps": st.eps, "q_xi": args.q_xi, "q_zeta": args.q_zeta,
        "q_c": q_c, "K_xi": K_xi, "K_zeta": K_zeta, "sigma_c": sigma_c, "D": D, "closure": args.closure,
        "mapping": "A1: A is the envelope of exp(i q_c zeta); hydrodynamic mode (q_xi, q_zeta) = TDGL mode"
        " (K_xi, K_zeta) = (q_xi, q_zeta - q_c)",
        "tau": list(args.tau),
        "ln_ratio": ln_ratio(closure, sigma_c, D, K_xi, K_zeta, args.tau),
    }  # fmt: skip
    if isinstance(closure, AdiabaticClosure):
        out["rate_interpolation_error"] = closure.interpolation_error()
    if args.hydro:
        out["ln_ratio_hydro"] = hydro_ln_ratio(st.nu0, st.theta0, st.eps, st.e, args.q_xi, args.q_zeta, args.tau,
                                               dps=args.dps)  # fmt: skip
        out["hydro"] = f"linearised Eqs. (1)-(6), least stable start, Taylor series at {args.dps} digits"
    return out


def main(args: argparse.Namespace) -> int:
    """`shearband closure`: print the record (table or --json); bad input: one line on stderr, exit 2."""
    try:
        rec = query(args)
    except ParameterError as exc:
        print(f"shearband closure: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(rec, indent=1))
        return 0
    scalars = [k for k, v in rec.items() if not isinstance(v, list)]
    width = max(len(k) for k in rec)
    for k in scalars:
        v = rec[k]
        print(f"{k:<{width}}  {v:.10g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    cols = ["ln_ratio"] + (["ln_ratio_hydro"] if "ln_ratio_hydro" in rec else [])
    print(f"{'tau':>10} " + " ".join(f"{c:>16}" for c in cols))
    for i, t in enumerate(rec["tau"]):
        print(f"{t:10.6g} " + " ".join(f"{rec[c][i]:16.8g}" for c in cols))
    return 0
