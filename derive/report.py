"""The derivation report for theorists: generated/derivation.md (+ coefficients.svg).

Every formula is printed by SymPy's LaTeX printer from the objects the code uses; every number
is read from generated/*.json or computed by the same functions that wrote them.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import mpmath
import sympy as sp

from . import closure, coefficients, emit, homogeneous, hybrid, linear, multiscale
from . import hydrodynamics as hd

STUDIES = Path(__file__).resolve().parent.parent / "studies" / "results"
"""The committed results of the studies (data only: the derivation reads them, never their code)."""


def _load(path: Path) -> dict | None:
    return json.loads(path.read_text()) if path.exists() else None


def _g(x: object, fmt: str = ".4g") -> str:
    return "-" if x is None else format(x, fmt)

PAPER = {
    "unstable_at": "homogeneous state linearly unstable at nu0 = 0.20 and 0.26 (most unstable mode layering)",
    "beta_crossing": 0.245,
    "gamma_crossing": 0.275,
}


def _tex(expr: sp.Basic) -> str:
    return sp.latex(expr)


def _eq(lhs: str, expr: sp.Basic) -> str:
    return f"$$ {lhs} = {_tex(expr)} $$\n"


def _matrix_entries(name: str, M: sp.Matrix) -> str:
    lines = []
    for i in range(M.rows):
        for j in range(M.cols):
            if M[i, j] != 0:
                lines.append(_eq(f"{name}_{{{hd.FIELDS[i][:2]},{hd.FIELDS[j][:2]}}}", sp.factor(M[i, j])))
    return "".join(lines)


def figure_svg(table: list[dict], crossings: dict) -> str:
    """sigma_c, D-bar, c3, c5 against nu0 with the paper's and our boundaries (SVG text)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "shearband"
    nu = [r["nu0"] for r in table]
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True)
    panels = [
        ("sigma_c", r"$\sigma_c$ (units of $\tau$)", False),
        ("D", r"$\bar D$", False),
        ("c3", r"$c_3 = \bar\beta/\epsilon$ (units of $\tau$)", True),
        ("c5", r"$c_5 = \bar\gamma/\epsilon$ (units of $\tau$)", True),
    ]
    for ax, (key, label, log) in zip(axes.flat, panels, strict=True):
        y = [r[key] for r in table]
        ax.plot(nu, y, "k-", lw=1.5)
        if log and all(v > 0 for v in y):
            ax.set_yscale("log")
        ax.axhline(0, color="0.6", lw=0.8) if not log else None
        for x, style, lab in ((0.245, "--", r"paper: $\bar\beta = 0$"), (0.275, ":", r"paper: $\bar\gamma = 0$")):
            ax.axvline(x, color="tab:red", ls=style, lw=1, label=lab)
        for x in crossings.get("long_wave_sigma2", []):
            ax.axvline(x, color="tab:blue", ls="-.", lw=1, label="derived: long-wave onset")
        gap_bad = [r["nu0"] for r in table if not r.get("gap_ok", True)]
        if gap_bad:
            ax.axvspan(min(gap_bad), max(gap_bad), color="0.93", zorder=-1, label="gap_ok = false")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel(r"$\nu_0$")
    axes[0, 0].legend(fontsize=7, loc="lower right")
    fig.suptitle(r"Derived TDGL coefficients, $\theta_0 = 1$, box $\zeta\in[-1,1)$, $q_c=\pi$")
    fig.tight_layout()
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "shearband.derive.report"})
    plt.close(fig)
    return buf.getvalue()


def _scaling_table() -> str:
    rows = [
        "| nu0 | eps | sigma (tau units) | c3(eps)/eps | c3(eps)/eps^2 | c5(eps)/eps^2 |",
        "|---|---|---|---|---|---|",
    ]
    for nu in (sp.Rational(1, 5), sp.Rational(13, 50)):
        for eps in ("1e-2", "1e-3", "1e-4"):
            with mpmath.workdps(coefficients.DPS):
                e = mpmath.mpf(eps)
                ex = coefficients.landau(nu, 1, e)
                rows.append(
                    f"| {float(nu)} | {eps} | {mpmath.nstr(mpmath.re(ex.lam) / e**2, 10)} | "
                    f"{mpmath.nstr(mpmath.re(ex.c[1]) / e, 8)} | {mpmath.nstr(mpmath.re(ex.c[1]) / e**2, 10)} | "
                    f"{mpmath.nstr(mpmath.re(ex.c[2]) / e**2, 10)} |"
                )
    return "\n".join(rows) + "\n"


def _orders_table() -> str:
    with mpmath.workdps(coefficients.DPS):
        eps = mpmath.mpf("1e-3")
        system = multiscale.granular_system(sp.Rational(1, 5), 1, eps)
        ex = multiscale.amplitude_expansion(system, eps * mpmath.pi)
        rows = ["| degree p = m+n | (m, n) | harmonic h = m-n | slaving operator | density component of phi_mn |",
                "|---|---|---|---|---|"]
        for (m, n), vec in sorted(ex.phi.items(), key=lambda kv: (sum(kv[0]), -kv[0][0])):
            if m < n:
                continue
            op = "eigenvector r" if (m, n) == (1, 0) else f"L({m - n}k) - ({m} lambda + {n} conj lambda)"
            if m - n == 1 and m + n > 1:
                op += f"; solvability gives c{m + n}"
            rows.append(f"| {m + n} | ({m}, {n}) | {m - n} | {op} | {mpmath.nstr(vec[0], 8)} |")
        res = multiscale.residual(system, ex, 5)
    note = f"Residual of Eqs. (1)-(3) on the truncated series, all terms of degree <= 5: {res:.1e}."
    return "\n".join(rows) + f"\n\n{note}\n"


def _direct_section(doc: dict) -> list[str]:
    lines = [
        "\n### Direct simulation of Eqs. (1)-(6) (hydro/hydro1d.py, independent of derive/)\n",
        doc["description"].split("\n\n", 1)[1].strip() + "\n",
        "![direct check](../studies/results/direct_check.svg)\n",
        "| case | seed | A0 | lambda (t) | c3 predicted | c3 measured | rel. error | c5 predicted | c5 measured |"
        " rel. error |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in doc["cases"]:
        lines.append(
            f"| {c['name']} (nu0 = {c['nu0']}, theta0 = {c['theta0']}, eps = {c['eps']}, q = {c['q']}) | {c['seed']} |"
            f" {c['A0']} | {c['lambda']:.6g} | {c['c3_predicted']:.6g} | {c['c3_measured']:.6g} |"
            f" {c['c3_rel_error']:.2g} | {c['c5_predicted']:.5g} | {c['c5_measured']:.5g} | {c['c5_rel_error']:.2g} |"
        )
    lines.append(
        "\nOn the slow manifold the measured cubic coefficient agrees with the expansion and the error shrinks as "
        "A0 -> 0. From the pure eigenmode, in the paper's box, the fit is not even of the right sign: the mean "
        "temperature mode the expansion slaves relaxes more slowly than A decays (gap_ok = false), so the "
        "transient, not the Landau coefficient, dominates d ln|A|/dt.\n"
    )
    return lines


def _hybrid_section(hyb: dict) -> list[str]:
    f = hybrid.forms()
    body = (hybrid.__doc__ or "").split("\n\n", 1)[1]
    lines = [
        "\n## 6. Hybrid approach: D-bar_1(tau), D-bar_2(tau) of Eq. (16)\n",
        "```\n" + body.strip() + "\n```\n",
        "Rate of the oblique neutral mode, $\\sigma_{NL}(q) = S_0 - D_T |q|^2$:\n",
        _eq("S_0", f.S0),
        _eq("D_T", f.D_T),
        _eq("r^{NL}", f.r_NL),
        "Projections ($l_1, l_2$: the left eigenvector of $M(q_c)$ for $\\sigma_c$, normalised so that "
        "$l^L \\cdot r^L = 1$):\n",
        _eq("\\bar D_1(0)", hybrid.symbolic_D("D1")),
        _eq("\\bar D_2(0)", hybrid.symbolic_D("D2")),
        "| nu0 | D1(0) | D2(0) | ln a(0.05) | ln a(0.70) | ln a(1.35) | (eps = 0.01) |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in hyb["table"]:
        if round(row["nu0"] * 1000) % 50 and row["nu0"] not in (0.26,):
            continue
        la = [float(hybrid.log_weight(t, 0.01, row, row["q_c"])) for t in (0.05, 0.7, 1.35)]
        lines.append(
            f"| {row['nu0']:.3f} | {row['D1_0']:.6g} | {row['D2_0']:.3g} | {la[0]:.4g} | {la[1]:.4g} | "
            f"{la[2]:.4g} | |"
        )
    return lines


def _regimes_section(generated: Path) -> list[str]:
    reg = _load(generated / "regimes.json")
    if reg is None:
        return []
    cr = reg["crossings"]
    rows = {round(r["nu0"], 2): r for r in reg["critical_box"] if "L_c" in r}
    lines = [
        "\n## 8. Coefficients of any box, and where the TDGL holds (generated/regimes.json)\n",
        "The coefficients of any box height $L$ and temperature come from the run-time expansion "
        "(`solver/landau.py`: the generated right-hand side `generated/layering.py` evaluated on truncated "
        "power series, the Stuart-Watson hierarchy of section 4 in double precision, eps -> 0 by extrapolation); "
        "its tests equal this derivation to 1e-10 at sampled $(\\nu_0, \\theta_0, L)$. The critical box $L_c$ is "
        "where the longest harmonic $q = 2\\pi/(\\epsilon L)$ is marginal.\n",
        "![regimes](regimes.svg)\n",
        "| crossing (theta0 = 1, eps = 0.01) | nu0 |",
        "|---|---|",
        f"| long-wave onset (sigma''(0) = 0) | {_g(cr.get('long_wave_onset_nu0'), '.6f')} |",
        f"| c5 = 0 in the critical box | {_g(cr.get('c5_sign_change_nu0'), '.6f')} |",
        f"| c3 = 0 in the critical box | {_g(cr.get('c3_sign_change_nu0'), '.6f')} |",
        "\n| nu0 | L_c (d) | eps L_c | q_c | c3 | c5 | gap_ok |",
        "|---|---|---|---|---|---|---|",
    ]
    for nu in (0.35, 0.38, 0.40, 0.45, 0.50, 0.55, 0.60):
        r = min(rows.values(), key=lambda x: abs(x["nu0"] - nu)) if rows else None
        if r is not None and abs(r["nu0"] - nu) < 0.02:
            lines.append(f"| {r['nu0']:.4f} | {r['L_c']:.6g} | {0.01 * r['L_c']:.5g} | {r['q_c']:.5g} | "
                         f"{r['c3']:.4g} | {r['c5']:.4g} | {r['gap_ok']} |")
    lines.append(
        "\n**For the theorist.** With the paper's equations and box ($\\zeta \\in [-1, 1)$), the homogeneous shear "
        "state is linearly stable at every density the long-wave ordering resolves, and at $\\theta_0 = 1$ both "
        "$c_3$ and $c_5$ are positive at every $\\nu_0$ in $[0.05, 0.6]$: none of the paper's three regimes "
        "(supercritical below 0.245, subcritical with a saturating quintic for 0.245-0.275, neither above) "
        "appears. In the paper's box the signs are set by $\\theta_0$ (through $q_c \\sqrt{\\theta_0}$), not by "
        f"$\\nu_0$. Layering instability needs $\\nu_0 > {_g(cr.get('long_wave_onset_nu0'), '.4f')}$ and a box taller "
        "than $L_c$; in the critical box the sequence in density is: neither equation saturates from the onset to "
        f"$\\nu_0 = {_g(cr.get('c5_sign_change_nu0'), '.4f')}$, the quintic Eq. (17) saturates (c3 > 0, c5 < 0) up to "
        f"$\\nu_0 = {_g(cr.get('c3_sign_change_nu0'), '.4f')}$, and the bifurcation is supercritical above: three "
        "regimes, in the reverse order of the paper's, at densities above 0.335, independent of $\\theta_0$ by the "
        "scaling of Eqs. (1)-(6).\n"
    )
    return lines


def _closure_section() -> list[str]:
    chk = _load(STUDIES / "closure_check.json")
    body = (closure.__doc__ or "").split("\n\n", 1)[1]
    lines = [
        "\n## 9. The adiabatic closure of the 2D TDGL (derive/closure.py, the default)\n",
        "```\n" + body.strip() + "\n```\n",
    ]
    if chk is None:
        return lines
    lines += [
        "Against the independent linearised hydrodynamics (`tests/references/sheared_mode.py`, written from the "
        "paper alone, extended precision), ln(|A(tau)|/|A(0)|) of one sheared-frame mode from the least stable "
        "eigenvector; closure minus reference (`studies/results/closure_check.json`):\n",
        "| nu0 | (q_xi, q_zeta) | reference at tau = 0.05 / 0.1 / 0.2 | adiabatic error | H1-H3 error |",
        "|---|---|---|---|---|",
    ]
    for c in chk["cases"]:
        idx = [c["tau"].index(t) for t in (0.05, 0.1, 0.2) if t in c["tau"]]
        cols = [" / ".join(f"{c[k][i]:+.3g}" for i in idx) for k in ("reference", "adiabatic_error",
                                                                   "hybrid-H1-H3_error")]  # fmt: skip
        lines.append(f"| {c['nu0']} | ({c['q_xi']}, {c['q_zeta']}) | " + " | ".join(cols) + " |")
    lines.append(
        "\nThe oblique (tilted) modes are destroyed within $\\tau \\approx 0.1$, as the paper says; the H1-H3 "
        "closure keeps them (its D-bar_1 vanishes by $\\tau \\approx 0.05$) and misses by tens to hundreds of "
        "e-folds. The paper's finite-difference scheme cannot carry the adiabatic closure (its long-wave "
        "expansion is backward diffusion, $D_1 D - D_2^2/4 < 0$): `shearband run` refuses it there and runs it "
        "with the spectral method, exact per Fourier mode.\n"
    )
    return lines


def _dns2d_section() -> list[str]:
    dns, cmp = _load(STUDIES / "dns2d.json"), _load(STUDIES / "dns2d_tdgl.json")
    if dns is None or cmp is None:
        return []
    lines = [
        "\n## 10. The 2D hydrodynamics under Lees-Edwards shear against the 2D TDGL\n",
        "The direct simulation (`hydro/hydro2d.py`: Eqs. (1)-(6), pseudo-spectral in the sheared frame with "
        "Rogallo's remap, ETDRK4 on the 4 x 4 blocks; `studies/dns2d.py`, `studies/dns2d_tdgl.py`) of the paper's "
        f"scenes, initial data mapped from the TDGL's seeded sines ({cmp.get('mapping', '')}).\n",
        "![DNS and TDGL](../studies/results/dns2d_tdgl.png)\n",
        "| scene | tau | x-variance / initial: DNS | linear sheared modes | TDGL adiabatic | TDGL H1-H3 |",
        "|---|---|---|---|---|---|",
    ]
    for name in ("dns-paper-nu020", "dns-paper-nu026"):
        c = cmp.get(name, {})
        for t in ("0.01", "0.02", "0.05", "0.1", "0.2"):
            vals = [c.get(k, {}).get("x_variance_normalised", {}).get(t)
                    for k in ("dns", "linear_sheared_modes", "adiabatic", "hybrid-H1-H3")]  # fmt: skip
            lines.append(f"| {name} | {t} | " + " | ".join(_g(v, ".2e") for v in vals) + " |")
    band = dns.get("dns-band-nu045", {})
    if band:
        lines.append(
            f"\nUnstable scene (nu0 = 0.45, L = {band['model']['Ly']:.6g} d = 1.05 L_c, a {band['model']['Nx']} x "
            f"{band['model']['Ny']} grid): started from the saturated 1D band (Newton) plus x-dependent disturbances, "
            f"the band stays, homogeneous in x (final x-variance {band['x_variance_of_final_field_max']:.1e}), with "
            f"the 1D amplitude: {band['band_amplitude_final']:.7g} against {band['band_amplitude_1d']:.7g} "
            "(density Fourier amplitude).\n"
        )
    lines.append(
        "The DNS follows the linear sheared-mode theory until its round-off floor; the 2D TDGL with the "
        "adiabatic closure follows it within about a decade while the x-structure matters, the H1-H3 closure "
        "keeps the x-structure alive for orders of magnitude too long.\n"
    )
    return lines


def _longbox_section() -> list[str]:
    bif, hys, ts = (_load(STUDIES / f"{n}.json") for n in ("bifurcation", "hysteresis", "timeseries"))
    if bif is None:
        return []
    lines = [
        "\n## 11. Saturated bands in long boxes: the TDGL against the full 1D hydrodynamics\n",
        "Above the long-wave onset a box taller than $L_c$ is unstable. The exact steady bands of the full "
        "discrete 1D equations (Newton, `hydro/steady.py`, cross-checked by time integration) against the TDGL of "
        "the box's critical harmonic, cubic $|A| = \\sqrt{-\\sigma/c_3}$ and quintic, with $c_3, c_5$ of the box "
        "(`studies/bifurcation.py`, `sweeps/bifurcation-*.toml`; amplitudes are density Fourier coefficients):\n",
        "![bifurcation](../studies/results/bifurcation.png)\n",
        "Relative error of the TDGL's saturated amplitude ~ (L/L_c - 1)^p, exponent p fitted (the coefficients at "
        "the simulation's own eps, and as the scenes take them, eps -> 0 limits of the box's own harmonic; below "
        "L/L_c - 1 ~ 0.02 the O(eps^2) shift of the onset dominates the latter, exponent about -0.9):\n",
        "| nu0 | L_c (d) | c3 at L_c | p cubic (eps of the DNS) | p quintic (eps of the DNS) |"
        " p cubic, eps -> 0 (L/L_c - 1 >= 0.05) |",
        "|---|---|---|---|---|---|",
    ]
    for nu, d in sorted(bif["densities"].items()):
        ex = d.get("error_exponents", {})
        p = [ex.get(k, {}).get("exponent") for k in ("cubic_fe_projected", "quintic_fe_projected", "cubic_L")]
        lines.append(f"| {nu} | {d['critical']['L_c']:.6g} | {d['critical']['c3']:.4g} | "
                     + " | ".join(_g(x, ".3g") for x in p) + " |")
    c3 = bif.get("c3_check", {})
    if c3:
        lines.append(
            f"\nIndependent check of $c_3$ without the expansion (nu0 = {c3['nu0']}): the exact steady states near "
            f"onset fitted as $-\\sigma(L) = c_3 |A|^2 + c_5 |A|^4 + \\dots$ give $c_3$ = {c3['c3_fit']:.10g} against "
            f"the expansion's {c3['c3_expansion_finite_eps']:.10g} at the same eps (relative "
            f"{c3['rel_error_finite_eps']:.1e}).\n"
        )
    if hys is not None:
        lines += [
            f"Subcritical hysteresis at nu0 = {hys['nu0']} (c3 > 0, c5 < 0; `studies/hysteresis.py`): the exact fold "
            f"is at L/L_c = {hys['exact_fold']['L_over_Lc']:.5g}, the quintic TDGL's at "
            f"{hys['tdgl_fold']['L_over_Lc']:.5g}.\n",
            "| L/L_c | threshold (time integration, bisection) | exact unstable band | quintic threshold | "
            "cubic sqrt(-sigma/c3) | exact upper band | quintic band |",
            "|---|---|---|---|---|---|---|",
        ]
        for t in hys["thresholds"]:
            if t.get("status") == "ok":
                lines.append(f"| {t['L_over_Lc']} | {t['threshold']:.4g} | {t['newton_lower']:.4g} | "
                             f"{t['quintic_threshold']:.4g} | {t['cubic_threshold']:.4g} | {t['newton_upper']:.4g} | "
                             f"{t['quintic_band']:.4g} |")
        lines.append("")
    if ts is not None:
        lines.append(
            f"Time series (`studies/timeseries.py`, nu0 = {ts['nu0']}, L = {ts['L_over_Lc']} L_c, from |A| ="
            f" {ts['A0']}):"
            " the direct simulation grows through the linear regime to the exact band; the TDGL from the same "
            "initial amplitude follows it.\n\n![time series](../studies/results/timeseries.png)\n"
        )
    return lines


def report(generated: Path) -> str:
    """The Markdown text of generated/derivation.md."""
    doc = json.loads((generated / "coefficients.json").read_text())
    hyb = json.loads((generated / "hybrid.json").read_text())
    direct = json.loads((STUDIES / "direct_check.json").read_text())
    survey = json.loads((generated / "linear_survey.json").read_text())
    table, cross = doc["table"], doc["crossings"]
    r_nu, r_u, r_w, r_th = hd.rhs()
    c = hd.constitutive()
    L1, L2, L3 = (m.subs(linear.q_xi, 0) for m in linear.long_wave_orders())
    slow = linear.slow_subspace_layering()
    M = linear.reduced_matrix_layering()
    by_nu = {round(r["nu0"], 6): r for r in table}
    out = [
        emit.header("shearband.derive.report", comment="<!--", inputs=emit.REPORT_INPUTS).replace("\n", " -->\n"),
        "# shearband: derivation report\n",
        "Generated by `make derive`; formulas are printed by SymPy from the objects the code uses "
        "(`derive/*.py`), numbers from `generated/coefficients.json` and `generated/linear_survey.json`. "
        "Equation numbers are the paper's (see `../shared/README.md`).\n",
        "## 1. Model: Eqs. (1)-(6), Table 1, Eq. (7)\n",
        "Fields $\\phi = (\\nu, u, w, \\theta)$; subscripts are spatial derivatives (jet symbols); "
        "$\\Delta \\equiv 1 - e^2$. Stress (4), heat flux (5), dissipation (6):\n",
        _eq("P_{xx}", c.P[0, 0]), _eq("P_{xy}", c.P[0, 1]), _eq("P_{yy}", c.P[1, 1]),
        _eq("q_x", c.q[0]), _eq("q_y", c.q[1]), _eq("\\chi", c.chi),
        "Eqs. (1)-(3) solved for the time derivatives:\n",
        _eq("\\partial_t \\nu", r_nu), _eq("\\partial_t u", r_u), _eq("\\partial_t w", r_w),
        _eq("\\partial_t \\theta", r_th),
        "## 2. Homogeneous shear state\n",
        "At $\\phi_0 = (\\nu_0, \\epsilon y, 0, \\theta_0)$ Eqs. (1), (2) hold identically and (3) is the energy "
        "balance ($f_n$ is the $n$-th $\\nu$-derivative of a Table 1 function at $\\nu_0$):\n",
        _eq("-\\tfrac{\\nu_0}{2}\\,\\partial_t\\theta|_{\\phi_0}", homogeneous.energy_balance()),
        _eq("1 - e^2", homogeneous.delta_of_theta0()),
        f"Residual of Eqs. (1)-(3) at $\\phi_0$ with this balance: {homogeneous.residual()} (simplified).\n",
        "## 3. Linear theory in the sheared frame\n",
        "Modes $\\hat\\phi\\, e^{i\\mathbf{k}(t)\\cdot\\mathbf{r}}$, $\\mathbf{k}(t) = (k_x, k_y - \\epsilon t k_x)$; "
        "long-wave scaling $\\mathbf{k} = \\epsilon\\mathbf{q}$, $\\tau = \\epsilon^2 t$, "
        "$1-e^2 = \\bar\\Delta\\epsilon^2$ with",
        _eq("\\bar\\Delta", linear.delta_bar_value()),
        "Then $L(\\epsilon q, \\epsilon) = \\epsilon L_1 + \\epsilon^2 L_2 + \\epsilon^3 L_3$ exactly "
        "(transport values at fixed $e$; they depend on $e(\\epsilon)$ only at relative $O(\\epsilon^2)$, "
        "so $L_1, L_2$ are evaluated at $e = 1$). Layering modes ($q_\\xi = 0$), non-zero entries:\n",
        "### L1 (acoustic terms and shear coupling)\n", _matrix_entries("L_1", L1),
        "### L2 (viscosity, conduction, shear heating, dissipation)\n", _matrix_entries("L_2", L2),
        "### L3\n", _matrix_entries("L_3", L3),
        "### Slow subspace\n",
        "The kernel of $L_1$ is two-dimensional: the shear mode and the pressure-balanced density-temperature "
        "mode. Right vectors (columns) and the dual left vectors:\n",
        _eq("R", slow.R), _eq("L_k", slow.Lk),
        "The slow dynamics at $O(\\epsilon^2)$, units of $\\tau$, is $M(q) = L_k L_2 R$:\n",
        _eq("M_{11}", M[0, 0]), _eq("M_{12}", M[0, 1]), _eq("M_{21}", M[1, 0]), _eq("M_{22}", M[1, 1]),
        _eq("\\sigma(q)", linear.slow_growth_rate()),
        "The exact slow eigenvalue of the 4x4 $L$ divided by $\\epsilon^2$ converges to $\\sigma(q)$ like "
        "$\\epsilon^2$ for layering modes (reflection $x\\to -x$ maps $\\epsilon \\to -\\epsilon$) and like "
        "$\\epsilon$ for oblique modes (tests/test_linear_asymptotics.py). The numerical linearisation of an "
        "independent numpy implementation of Eqs. (1)-(6) agrees with $L$ to 1e-13 (tests/test_linear_operator.py).\n",
        "### Box and critical mode\n",
        "Reading of the paper's $d\\xi = L^*/100$: the grid spacing in units of $d$, i.e. the Lees-Edwards cell "
        "$L = 2d/\\epsilon$ is $\\zeta \\in [-1, 1)$ in scaled units, admissible layering modes $q = n\\pi$. "
        "$q_c$ is the admissible mode with the largest $\\sigma$; $\\bar D = -\\sigma''(q_c)/2$.\n",
        "## 4. Weakly nonlinear expansion (layering modes)\n",
        (multiscale.__doc__ or "").split("\n\n", 1)[1].replace("    ", "") + "\n",
        "Orders collected at $\\nu_0 = 0.2$, $\\theta_0 = 1$, $\\epsilon = 10^{-3}$ ($r$ has unit density "
        "component):\n",
        _orders_table(),
        "### The paper's scaling, tested\n",
        "The paper writes $\\beta = \\epsilon\\bar\\beta$ with $\\bar A_1 = \\epsilon^{1/2}A_1$. If that held, "
        "$c_3/\\epsilon$ would converge as $\\epsilon\\to 0$. It is $c_3/\\epsilon^2$ that converges: the cubic "
        "coefficient of the density amplitude is $O(1)$ in units of $\\tau$.\n",
        "**Names.** `c3`, `c5` are the coefficients of the density amplitude $A$ of the critical mode in units "
        "of $\\tau$, $\\partial_\\tau A = \\sigma_c A + \\bar D \\partial_\\zeta^2 A + c_3 |A|^2 A + c_5 |A|^4 A$ "
        "(the limits $c_3(\\epsilon)/\\epsilon^2$, $c_5(\\epsilon)/\\epsilon^2$ below). `beta_bar` $= \\epsilon c_3$ "
        "and `gamma_bar` $= \\epsilon c_5$ are the paper's rescaled coefficients, those of the amplitude "
        "$\\bar A = A/\\epsilon^{1/2}$ that Eqs. (11), (12), (16), (17) integrate (the solver's runs use them); "
        "same signs. The table below gives `beta_bar`, `gamma_bar` at the paper's $\\epsilon = 0.01$.\n",
        _scaling_table(),
        *_direct_section(direct),
        "## 5. Coefficients over $\\nu_0$ ($\\theta_0 = 1$)\n",
        "![coefficients](coefficients.svg)\n",
        "| nu0 | q_c | sigma_c | D | dsigma/dq | c3 | c5 | beta_bar (eps = 0.01) | gamma_bar (eps = 0.01) |"
        " gap_ratio | gap_ok |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table:
        out.append(
            f"| {r['nu0']:.3f} | {r['q_c']:.5f} | {r['sigma_c']:.6g} | {r['D']:.6g} | {r['dsigma_dq']:.6g} | "
            f"{r['c3']:.6g} | {r['c5']:.6g} | {r['beta_bar']:.6g} | {r['gamma_bar']:.6g} | {r['gap_ratio']:.3g} |"
            f" {r['gap_ok']} |"
        )
    s20, s26 = by_nu[0.2], by_nu[0.26]
    lw = cross["long_wave_sigma2"]
    out += [
        "\nSign changes located by root finding on the derived expressions, $\\nu_0 \\in (0.05, 0.6)$: "
        f"sigma_c: {cross['sigma_c'] or 'none'}; c3: {cross['c3'] or 'none'}; "
        f"c5: {cross['c5'] or 'none'}; long-wave coefficient $\\sigma''(0)$: {lw}.\n",
        "### Dependence on theta0\n",
        "| theta0 | max sigma(pi) over nu0 | long-wave onset nu0 | eps*L_c at nu0 = 0.35, 0.4, 0.5, 0.6 | "
        "signs of (c3, c5) at 0.1, 0.2, 0.26, 0.3, 0.4, 0.5 |",
        "|---|---|---|---|---|",
    ]
    for s in survey["survey"]:
        boxes = ", ".join("-" if v is None else f"{v:.4g}" for v in s["critical_box_eps_L"].values())
        signs = " ".join(
            f"({'+' if v['c3'] > 0 else '-'},{'+' if v['c5'] > 0 else '-'})"
            for v in s["nonlinear_signs"].values()
        )
        out.append(f"| {s['theta0']} | {s['max_sigma_q_pi']:.4g} | {s['long_wave_crossings']} | {boxes} | {signs} |")
    out += [
        *_hybrid_section(hyb),
        *_regimes_section(generated),
        *_closure_section(),
        *_dns2d_section(),
        *_longbox_section(),
        "\n## 7. The paper's statements against the derivation\n",
        "| statement of the paper | paper | derived here |",
        "|---|---|---|",
        f"| homogeneous state unstable at nu0 = 0.20 | unstable | sigma_c = {s20['sigma_c']:.4g} < 0: stable |",
        f"| homogeneous state unstable at nu0 = 0.26 | unstable | sigma_c = {s26['sigma_c']:.4g} < 0: stable |",
        f"| unstable layering modes of the box exist | yes | none for nu0 in (0.05, 0.6), theta0 in 0.1 ... 10; "
        f"long waves (q below q_max) are unstable only for nu0 > {lw[0] if lw else 'n/a'}, which needs a box "
        "eps*L > eps*L_c (table above) |",
        f"| beta-bar < 0 below nu0 = 0.245 (supercritical) | 0.245 | beta_bar > 0 at every nu0 "
        f"(crossings of c3: {cross['c3'] or 'none'}); at 0.20: {s20['beta_bar']:.6g} |",
        f"| gamma-bar < 0 for 0.245 < nu0 < 0.275 | 0.275 | gamma_bar > 0 at every nu0 "
        f"(crossings of c5: {cross['c5'] or 'none'}); at 0.26: {s26['gamma_bar']:.6g} |",
        "| beta = eps beta-bar, A-bar = eps^(1/2) A_1 | scaling | refuted: c3(eps) = O(eps^2) in units of t, "
        "c3 finite as "
        "the coefficient of the unscaled amplitude (section 4) |",
        "| a single amplitude equation describes the band | implied | gap_ok is false at every nu0: the mean "
        "temperature mode (h = 0) relaxes more slowly than the critical mode decays; a single TDGL is not a "
        "valid reduction of Eqs. (1)-(3) in this box |",
        "| shear band at zeta = 0 | Figs. 2, 3 | the TDGL with derived coefficients has sigma_c < 0, so A decays "
        "to 0 from small data; see the solver's runs |",
        "| three regimes in density: cubic below 0.245, quintic 0.245-0.275, neither above | Sec. Results | not in "
        "the paper's box (section 8); in the critical box L_c: neither 0.335-0.351, quintic 0.351-0.395, cubic "
        "above: the reverse order, at higher densities |",
        "| steady amplitudes homogeneous in xi because D-bar_1, D-bar_2 vanish | Figs. 1, 3 | the shear destroys the "
        "tilted modes within tau ~ 0.1 (linearised and direct 2D simulations, the adiabatic closure, sections 9-10); "
        "a closure whose D-bar_1 vanishes (H1-H3) keeps the xi-structure instead |",
        "| the TDGL reproduces the band | conclusion | in long boxes above L_c the full 1D hydrodynamics forms bands "
        "that the cubic TDGL matches to O(L/L_c - 1) and the quintic to about its square (section 11); in 2D the "
        "band stays homogeneous in x with the 1D amplitude (section 10) |",
    ]
    return "\n".join(out) + "\n"


def write(generated: Path) -> list[Path]:
    """Write derivation.md and coefficients.svg into ``generated``."""
    doc = json.loads((generated / "coefficients.json").read_text())
    svg = generated / "coefficients.svg"
    svg.write_text(figure_svg(doc["table"], doc["crossings"]))
    md = generated / "derivation.md"
    md.write_text(report(generated))
    return [md, svg]
