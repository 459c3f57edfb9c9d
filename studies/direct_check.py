"""The amplitude expansion (derive/multiscale.py) against a direct simulation of the full 1D equations.

The direct simulation is hydro/hydro1d.py, a numpy pseudo-spectral integration of the full 1D
equations (1)-(6) written from the paper without reading derive/. Each case starts either ON the
slow manifold of the expansion (the truncated series phi(A0) of multiscale.py) or from the pure
slow eigenmode, measures the amplitude A(t) = l . c_1(t) (l the left eigenvector: by the amplitude
convention l . phi_mn = 0 for h = 1, so this is A to all orders), and fits the measured
d ln|A|/dt - lambda against |A|^2 and |A|^4: the slopes are Re c3 and Re c5.

Cases: a decaying one in the paper's box (nu0 = 0.2, theta0 = 1, eps = 0.01, q = pi, where
gap_ok is false) and a growing one in a taller box (nu0 = 0.5, theta0 = 0.1, eps = 0.05, q = 0.4,
where the long-wave instability lives and the gap is fine).
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import mpmath
import numpy as np
import sympy as sp

from shearband.derive import multiscale


@dataclass(frozen=True)
class Case:
    """One comparison: parameters, seed ('manifold' or 'eigen'), initial amplitude, run length."""

    name: str
    nu0: sp.Rational
    theta0: sp.Rational
    eps: str
    q: str
    A0: float
    seed: str
    growth_factor: float  # run until |A| has changed by this factor at the linear rate
    N: int = 32
    stepper: str = "rk4"


CASES = (
    *(Case("decay", sp.Rational(1, 5), sp.Integer(1), "0.01", "pi", a, s, 1 / np.e**0.75) for s in ("manifold", "eigen")
      for a in (0.003, 0.006, 0.012)),
    *(Case("growth", sp.Rational(1, 2), sp.Rational(1, 10), "0.05", "0.4", a, "manifold", 3.0, N=16, stepper="etdrk4")
      for a in (0.005, 0.01)),
)  # fmt: skip


def _wavenumber(case: Case) -> mpmath.mpf:
    q = mpmath.pi if case.q == "pi" else mpmath.mpf(case.q)
    return mpmath.mpf(case.eps) * q


def expansion(case: Case) -> multiscale.Expansion:
    """The amplitude expansion at the case's (nu0, theta0, eps, k), 30 digits."""
    with mpmath.workdps(multiscale.DPS):
        system = multiscale.granular_system(case.nu0, case.theta0, mpmath.mpf(case.eps))
        return multiscale.amplitude_expansion(system, _wavenumber(case))


def manifold_fields(ex: multiscale.Expansion, case: Case, L: float) -> np.ndarray:
    """phi_0 + sum A0^m conj(A0)^n phi_mn e^{i(m-n)ky} on hydro1d's grid y_j = -L/2 + j L/N: (nu, u', w, theta)."""
    y = -L / 2 + np.arange(case.N) * L / case.N
    f = np.zeros((4, case.N))
    f[0] += float(case.nu0)
    f[3] += float(case.theta0)
    k = float(ex.k)
    for (m, n), vec in ex.phi.items():
        v = np.array([complex(x) for x in vec])
        f += np.real(case.A0**m * case.A0**n * v[:, None] * np.exp(1j * (m - n) * k * y)[None, :])
    return f


def run(case: Case) -> dict[str, object]:
    """Simulate the case and fit the measured nonlinear rate."""
    from shearband.hydro import hydro1d

    ex = expansion(case)
    lam, c3, c5 = (float(mpmath.re(x)) for x in (ex.lam, ex.c[1], ex.c[2]))
    left = np.array([complex(x) for x in ex.left])
    L = 2 * np.pi / float(ex.k)
    t_end = abs(np.log(case.growth_factor) / lam)
    seed = (
        {"initial": manifold_fields(ex, case, L), "amplitude": 0.0, "init_field": "nu"}
        if case.seed == "manifold"
        else {"amplitude": case.A0, "init_field": "eigen"}
    )
    params = hydro1d.Hydro1DParams(
        nu0=float(case.nu0), eps=float(case.eps), theta0=float(case.theta0), L=L, N=case.N, t_end=t_end,
        output_every=t_end / 300, stepper=case.stepper, tol=1e-10, cfl=0.25, **seed,
    )  # fmt: skip
    res = hydro1d.simulate(params.validate())
    A = res.coeffs[:, :, 1] @ left
    rate = np.gradient(np.log(np.abs(A)), res.t)
    s = np.abs(A) ** 2
    sel = slice(3, -3)
    fit, *_ = np.linalg.lstsq(np.vstack([s[sel], s[sel] ** 2]).T, rate[sel] - lam, rcond=None)
    return {
        "name": case.name,
        "seed": case.seed,
        "nu0": float(case.nu0),
        "theta0": float(case.theta0),
        "eps": float(case.eps),
        "q": case.q,
        "L": L,
        "A0": case.A0,
        "A_end": float(abs(A[-1])),
        "lambda": lam,
        "c3_predicted": c3,
        "c3_measured": float(fit[0]),
        "c3_rel_error": float(abs(fit[0] / c3 - 1)),
        "c5_predicted": c5,
        "c5_measured": float(fit[1]),
        "c5_rel_error": float(abs(fit[1] / c5 - 1)),
        "series": {
            "abs_A_sq": [float(x) for x in s[sel][::10]],
            "excess_rate": [float(x) for x in (rate[sel] - lam)[::10]],
        },
    }


INPUTS = ("studies/direct_check.py", "hydro/hydro1d.py", "hydro/transport.py", "derive/multiscale.py",
          "derive/hydrodynamics.py", "derive/transport.py", "derive/homogeneous.py")
"""The files the result depends on (its stamp)."""


def document() -> dict[str, object]:
    """studies/results/direct_check.json: every case, rounded for reproducible text."""

    def rnd(x: object) -> object:
        if isinstance(x, float):
            return float(f"{x:.10g}")
        if isinstance(x, dict):
            return {k: rnd(v) for k, v in x.items()}
        if isinstance(x, list):
            return [rnd(v) for v in x]
        return x

    return {"description": (__doc__ or "").strip(), "cases": [rnd(run(c)) for c in CASES]}


def direct_svg(doc: dict) -> str:
    """Measured nonlinear rate d ln|A|/dt - lambda against |A|^2, with the predicted c3 s + c5 s^2 (SVG text)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "shearband"
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, name in zip(axes, ("decay", "growth"), strict=True):
        for c in (c for c in doc["cases"] if c["name"] == name):
            s = c["series"]["abs_A_sq"]
            ax.plot(s, c["series"]["excess_rate"], "o" if c["seed"] == "manifold" else "x", ms=3,
                    label=f"direct, {c['seed']} seed, A0 = {c['A0']}")  # fmt: skip
        c = next(c for c in doc["cases"] if c["name"] == name)
        smax = max(max(x["series"]["abs_A_sq"]) for x in doc["cases"] if x["name"] == name)
        grid = [smax * i / 50 for i in range(51)]
        ax.plot(grid, [c["c3_predicted"] * x + c["c5_predicted"] * x * x for x in grid], "k-", lw=1.2,
                label="expansion: c3 |A|^2 + c5 |A|^4")  # fmt: skip
        ax.set_xlabel("|A|^2")
        ax.set_ylabel("d ln|A|/dt - lambda  (units of t)")
        ax.set_title(f"{name}: nu0 = {c['nu0']}, theta0 = {c['theta0']}, eps = {c['eps']}, q = {c['q']}")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "shearband.studies.direct_check"})
    plt.close(fig)
    return buf.getvalue()


def main() -> None:
    """Rerun every case; write studies/results/direct_check.json and direct_check.svg."""
    from . import artefact

    doc = document()
    artefact.write_json(artefact.RESULTS / "direct_check.json", doc, "shearband.studies.direct_check", INPUTS)
    (artefact.RESULTS / "direct_check.svg").write_text(direct_svg(doc))


if __name__ == "__main__":
    main()
