"""Figures and numbers of the band studies, from the committed sweep tables (studies/results/<sweep>/results.parquet).

    python -m shearband.studies.bifurcation_figures [bifurcation | hysteresis | all]

bifurcation: reads the steady sweeps of sweeps/bifurcation-nu040/045/050.toml, the resolution and the two
    time-integration cross-check sweeps (BDF2, ETDRK4), measures the fixed-step stability of hydro1d's ETDRK4
    about the bands (:func:`etdrk4_stability`), fits the error exponents (power laws in L/L_c - 1), runs the c3 check
    (studies/bifurcation.c3_check) and writes studies/results/bifurcation.json and bifurcation.png;
hysteresis: the exact subcritical branch at nu0 = 0.37 (studies/hysteresis.branch, computed here, ~1 min), the
    TDGL's branches, the threshold and landing sweeps of sweeps/hysteresis-nu037-*.toml, and the subcritical
    scene's band; writes studies/results/hysteresis.json and hysteresis.png.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from shearband.rundir.files import json_safe

from . import artefact, sweep
from . import bifurcation as bf
from . import hysteresis as hy

RESULTS = artefact.RESULTS
SWEEPS = {nu: f"bifurcation-nu{round(100 * nu):03d}" for nu in bf.DENSITIES}
CROSSCHECK, CROSSCHECK_ETD, RESOLUTION = "bifurcation-crosscheck", "bifurcation-crosscheck-etdrk4", \
    "bifurcation-resolution"  # fmt: skip
THRESHOLD, LANDING = "hysteresis-nu037-threshold", "hysteresis-nu037-landing"
SUBCRITICAL_SCENE = artefact.ROOT / "scenes" / "longbox-subcritical.toml"

FIT_RANGES = {
    "cubic_fe_projected": (0.0, math.inf),
    "quintic_fe_projected": (0.0, math.inf),
    "cubic_fe": (0.0, math.inf),
    "cubic_L": (0.05, math.inf),
    "cubic_Lc": (0.05, math.inf),
    "quintic_L": (0.07, math.inf),
    "onset_offset": (0.0, 0.02),
}
"""(L/L_c - 1) ranges of the power-law fits |error| = C (L/L_c - 1)^p. The *_fe errors (the amplitude equation at
the DNS's eps against the slow-mode amplitude l.c_1 or the density coefficient) are power laws throughout; the
as-integrated *_L errors also carry the O(eps^2) shift of the onset, which dominates below L/L_c - 1 ~ 0.02
(onset_offset: |sqrt(sigma_c / sigma_exact) - 1|, ~ (L/L_c - 1)^-1) and for the quintic changes sign near 0.05."""


def read(name: str):
    path = RESULTS / name
    return sweep.read_table(path) if (path / sweep.TABLE).is_file() else None


def _valid(t):
    return t[(t["status"] == "ok") & t["valid"].fillna(False).astype(bool)].sort_values("L_over_Lc")


def power_law(x: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """Least-squares fit |y| = C x^p on log-log axes: exponent p, prefactor C, the points and range used."""
    x, y = np.asarray(x, float), np.abs(np.asarray(y, float))
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if ok.sum() < 2:
        return {"exponent": math.nan, "prefactor": math.nan, "points": int(ok.sum())}
    p, c = np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)
    return {"exponent": float(p), "prefactor": float(math.exp(c)), "points": int(ok.sum()),
            "x_min": float(x[ok].min()), "x_max": float(x[ok].max())}  # fmt: skip


def error_fits(table) -> dict[str, dict[str, float]]:
    """Power-law exponents of |prediction / DNS - 1| against L/L_c - 1 over FIT_RANGES; where the error changes sign
    in the range, over the points past the last sign change (recorded as sign_change_before)."""
    ok = _valid(table)
    x = ok["eps_L"].to_numpy(float)
    out = {}
    for k, (lo, hi) in FIT_RANGES.items():
        if k == "onset_offset":
            y = np.sqrt(ok["sigma_c"].to_numpy(float) / ok["sigma_exact"].to_numpy(float)) - 1
        else:
            y = ok[f"err_{k}"].to_numpy(float)
        sel = (x >= lo) & (x <= hi) & np.isfinite(y)
        idx = np.flatnonzero(sel)
        flips = [i for a, i in zip(idx, idx[1:], strict=False) if np.sign(y[a]) != np.sign(y[i])]
        if flips:  # a sign change is not a power law: fit the points past the last one
            sel &= np.arange(len(x)) >= flips[-1]
        out[k] = {**power_law(x[sel], y[sel]), "range": [lo, hi if math.isfinite(hi) else None],
                  "sign_change_before": float(x[flips[-1]]) if flips else None}  # fmt: skip
    return out


# --- the supercritical diagrams ----------------------------------------------------------------------------
STYLES = {
    "cubic_L": ("C0", "-", "o", r"cubic, $c_3(L)$: $\sqrt{-\sigma_c/c_3}$"),
    "cubic_Lc": ("C1", "--", "s", r"cubic, $c_3(L_c)$"),
    "quintic_L": ("C2", "-", "^", r"quintic, $c_3(L)$, $c_5(L)$"),
    "cubic_fe_projected": ("C0", ":", None, r"cubic at $\varepsilon = 0.01$, vs $|l\cdot c_1|$"),
    "quintic_fe_projected": ("C2", ":", None, r"quintic at $\varepsilon = 0.01$, vs $|l\cdot c_1|$"),
    "onset_offset": ("0.5", "-.", None, r"onset shift $|\sqrt{\sigma_c/\sigma_\mathrm{exact}} - 1|$"),
}


def etdrk4_stability(cases: tuple = ((0.45, 1.05, "supercritical"), (0.45, 1.2, "supercritical"),
                                     (0.37, 0.98, "upper")), dts: tuple = (25.0, 250.0, 1000.0, 1600.0),
                     N: int = 32, t_end: float = 1e6) -> list[dict]:
    """hydro1d's ETDRK4 with a fixed step started on an exact band: the largest distance to it after t_end (after
    removing the translation and the mean u'), or the time of the blow-up. The automatic step of the stepper is
    cfl 2.5 / max|Re lambda| ~ 1600 at these boxes."""
    from shearband.hydro import steady
    from shearband.hydro.hydro1d import Hydro1DParams, simulate
    from shearband.rundir.errors import BlowUp

    out = []
    for nu0, r, which in cases:
        L = r * bf.critical(nu0)["L_c"]
        st = bf.steady_state(nu0, L, N) if which == "supercritical" else hy.state_at(hy.branch(nu0, N), L, which)
        md = st.model
        ph = md.to_physical(st.state)
        for dt in dts:
            p = Hydro1DParams(nu0=nu0, eps=bf.EPS, theta0=bf.THETA0, L=L, N=N, stepper="etdrk4", adaptive=False,
                              dt=dt, initial=ph, amplitude=0.0, t_end=t_end, output_every=t_end, resolution_tol=None)
            row = {"nu0": nu0, "L_over_Lc": r, "band": which, "amplitude": abs(st.coeffs[0, 1]),
                   "theta_min": float(ph[3].min()), "dt": dt}  # fmt: skip
            try:
                c = simulate(p).coeffs[-1]
                c = md.to_coeffs(steady.rotate(md, md.from_coeffs(c)))
                c[1, 0] = st.coeffs[1, 0]
                row["distance"] = float(np.abs(c - st.coeffs).max())
                row["stable"] = bool(row["distance"] < 1e-8)
            except BlowUp as exc:
                row["stable"], row["blow_up_t"] = False, exc.time
            out.append(row)
    return out


def bifurcation_figure(tables: dict, fits: dict, crosscheck: dict, path: Path) -> Path:
    """One column per density: |A| against L/L_c (DNS and TDGL) and |relative error| against L/L_c - 1 (log-log)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(tables), figsize=(4.8 * len(tables), 9.0), squeeze=False)
    for j, (nu, t) in enumerate(sorted(tables.items())):
        ok = t[t["status"] == "ok"].sort_values("L_over_Lc")
        v = _valid(t)
        ax, bx = axes[0, j], axes[1, j]
        grid = ok["L_over_Lc"].to_numpy(float)
        for k in ("cubic_L", "cubic_Lc", "quintic_L"):
            c, ls, _, lab = STYLES[k]
            ax.plot(grid, ok[f"A_{k}"], color=c, ls=ls, lw=1.4, label="TDGL " + lab)
        ax.plot(v["L_over_Lc"], v["dns_amplitude"], "ks", ms=4.5, label=r"DNS, Newton: $|\nu_1|$")
        for table, mk, lab in ((crosscheck.get("bdf2"), "o", "DNS, BDF2 in time from the TDGL state"),
                               (crosscheck.get("etdrk4"), "D", "DNS, ETDRK4 in time from the TDGL state")):
            if table is None:
                continue
            cc = table[(table["status"] == "ok") & np.isclose(table["nu0"], nu)]
            if len(cc):
                ax.plot(cc["L_over_Lc"], cc["A_final"], mk, mfc="none", mec="C3", ms=10 if mk == "o" else 7,
                        mew=1.4, label=lab)  # fmt: skip
        bad = ok[~ok["valid"].fillna(False).astype(bool)]
        for r in bad["L_over_Lc"]:
            ax.axvspan(r - 0.004, r + 0.004, color="0.85", zorder=0)
        ax.set_ylim(0, 1.5 * float(v["dns_amplitude"].max()))
        ax.set_xlabel(r"$L/L_c$")
        ax.set_ylabel(r"saturated $|A|$ (density coefficient $|\nu_1|$)")
        L_c = float(ok["critical_L_c"].iloc[0])
        ax.set_title(rf"$\nu_0 = {nu:.2f}$: $L_c = {L_c:.2f}$ ($\theta_0 = 1$, $\varepsilon = 0.01$)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
        x = v["eps_L"].to_numpy(float)
        for k, (c, ls, mk, lab) in STYLES.items():
            if k == "onset_offset":
                y = np.abs(np.sqrt(v["sigma_c"].to_numpy(float) / v["sigma_exact"].to_numpy(float)) - 1)
            else:
                y = np.abs(v[f"err_{k}"].to_numpy(float))
            f = fits[nu].get(k, {})
            p = f.get("exponent", math.nan)
            bx.loglog(x, y, color=c, ls=ls, marker=mk, ms=3.5, lw=1.2,
                      label=lab + (rf", $p = {p:.2f}$" if math.isfinite(p) else ""))  # fmt: skip
        bx.set_xlabel(r"$L/L_c - 1$")
        bx.set_ylabel(r"$|A_\mathrm{TDGL} / A_\mathrm{DNS} - 1|$")
        bx.grid(alpha=0.3, which="both")
        bx.legend(fontsize=6.5, loc="lower right")
    fig.suptitle("Saturated bands: the full 1D hydrodynamics (exact steady states) against the TDGL;"
                 " p: fitted exponent of |error| ~ (L/L_c - 1)^p", fontsize=10)  # fmt: skip
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def _rows(t, cols: list[str]) -> list[dict]:
    return [{c: (r[c].item() if hasattr(r[c], "item") else r[c]) for c in cols if c in r} for _, r in t.iterrows()]


def bifurcation_summary() -> dict[str, object]:
    tables = {nu: t for nu, name in SWEEPS.items() if (t := read(name)) is not None}
    if not tables:
        sys.exit("no tables in studies/results/bifurcation-nu*/: run the sweep files sweeps/bifurcation-nu*.toml")
    crosscheck = {"bdf2": read(CROSSCHECK), "etdrk4": read(CROSSCHECK_ETD)}
    resolution = read(RESOLUTION)
    fits = {nu: error_fits(t) for nu, t in tables.items()}
    cols = ["L_over_Lc", "eps_L", "dns_amplitude", "dns_projected", "stable", "amplitude_rate", "sigma_c",
            "sigma_exact", "c3_L", "c5_L", "c3_fe", "c5_fe", "nu_max", "theta_min", "resolution"]  # fmt: skip
    cols += [f"A_{k}" for k in bf.PREDICTIONS] + [f"err_{k}" for k in bf.PREDICTIONS]
    cols += [f"err_{k}_projected" for k in bf.PREDICTIONS]
    doc: dict[str, object] = {"densities": {}}
    for nu, t in sorted(tables.items()):
        ok = t[t["status"] == "ok"]
        v = _valid(t)
        doc["densities"][f"{nu:.2f}"] = {
            "critical": {k.removeprefix("critical_"): float(ok[k].iloc[0]) for k in ok.columns
                         if k.startswith("critical_")},  # fmt: skip
            "largest_valid_L_over_Lc": float(v["L_over_Lc"].max()) if len(v) else None,
            "not_valid": _rows(ok[~ok["valid"].fillna(False).astype(bool)], ["L_over_Lc", "note"]),
            "failed": _rows(t[t["status"] != "ok"], ["L_over_Lc", "error"]),
            "error_exponents": fits[nu],
            "rows": _rows(v, cols),
        }
    if resolution is not None:
        doc["resolution"] = _rows(resolution.sort_values(["nu0", "N"]),
                                  ["nu0", "N", "L_over_Lc", "dns_amplitude", "resolution", "status", "valid"])
    for name, table in crosscheck.items():
        if table is not None:
            doc[f"time_integration_{name}"] = _rows(table.sort_values(["nu0", "L_over_Lc"]), [
                "nu0", "L_over_Lc", "N", "start", "integrator", "status", "error", "A_initial", "A_newton",
                "A_final", "relative_distance_initial", "relative_distance_final", "max_coefficient_distance",
                "tau_final", "status_run", "distance_decay_rate", "amplitude_rate_newton", "wall_run_s"])  # fmt: skip
    doc["etdrk4_stability"] = etdrk4_stability()
    doc["c3_check"] = bf.c3_check()
    bifurcation_figure(tables, fits, crosscheck, RESULTS / "bifurcation.png")
    return doc


# --- the subcritical hysteresis ----------------------------------------------------------------------------
def scene_band(scene: Path) -> dict[str, object]:
    """`shearband run` of the subcritical scene (a subprocess): its final |A-bar| and coefficients."""
    import json

    with tempfile.TemporaryDirectory(prefix="shearband-hysteresis-") as tmp:
        out = Path(tmp) / "run"
        subprocess.run([sys.executable, "-m", "shearband.cli.main", "run", str(scene), "--out", str(out)],
                       check=True, capture_output=True)  # fmt: skip
        s = json.loads((out / "summary.json").read_text())
    co = s["coefficients"]
    return {"status": s["status"], "L": s["scene"]["L"], "tau_final": s["tau_final"], "steps": s["steps"],
            "initial_abs": s["snapshots"][0]["max_abs"], "final_abs": s["snapshots"][-1]["max_abs"],
            "sigma_c": co["sigma_c"], "beta_bar": co["beta_bar"], "gamma_bar": co["gamma_bar"], "eps": co["eps"],
            "sources": co["sources"]}  # fmt: skip


def hysteresis_figure(doc: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.8, 5.6))
    br = doc["exact_branch"]
    r = np.array([b["L_over_Lc"] for b in br])
    a = np.array([b["amplitude"] for b in br])
    st = np.array([b["stable"] for b in br])
    ax.plot(r[st], a[st], "k-", lw=2.2, label="DNS, exact steady band (Newton): stable")
    ax.plot(r[~st], a[~st], "k--", lw=2.2, label="DNS, exact steady band: unstable (threshold)")
    cur = doc["tdgl"]
    rr = np.array([c["L_over_Lc"] for c in cur])
    for key, c, ls, lab in (("quintic_band", "C2", "-", r"TDGL quintic, stable root"),
                            ("quintic_threshold", "C2", "--", r"TDGL quintic, unstable root"),
                            ("cubic_threshold", "C0", "--", r"TDGL cubic: $\sqrt{-\sigma_c/c_3}$")):  # fmt: skip
        ax.plot(rr, [x[key] if x[key] is not None else np.nan for x in cur], color=c, ls=ls, lw=1.3, label=lab)
    for row in doc.get("thresholds", []):
        if row.get("status") == "ok":
            lo, hi = row["threshold_lo"], row["threshold_hi"]
            ax.errorbar(row["L_over_Lc"], 0.5 * (lo + hi), yerr=0.5 * (hi - lo), fmt="o", color="C3", ms=6, capsize=4)
    ax.plot([], [], "o", color="C3", label="DNS threshold: bisection on the initial eigenmode")
    for row in doc.get("landings", []):
        if row.get("status") == "ok":
            ax.plot(row["L_over_Lc"], row["A_final"], "D", mfc="none", mec="C3", ms=9, mew=1.5)
            ax.annotate("", (row["L_over_Lc"], row["A_final"]), (row["L_over_Lc"], row["A_initial"]),
                        arrowprops={"arrowstyle": "->", "color": "C3", "lw": 1})  # fmt: skip
    ax.plot([], [], "D", mfc="none", mec="C3", label="DNS in time (BDF2) from above the threshold: end state")
    sc = doc.get("scene")
    if sc:
        ax.plot(sc["L_over_Lc"], sc["final_density_amplitude"], "*", color="C4", ms=12,
                label=r"shearband run longbox-subcritical (Eq. (17)): $\varepsilon^{1/2}|\bar A|$")  # fmt: skip
    ax.axvline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$L/L_c$")
    ax.set_ylabel(r"$|A|$ (density coefficient $|\nu_1|$)")
    ax.set_title(rf"Subcritical bands, $\nu_0 = {doc['nu0']}$ ($c_3 > 0$, $c_5 < 0$), $\theta_0 = 1$,"
                 r" $\varepsilon = 0.01$")  # fmt: skip
    ax.set_xlim(0.9, 1.05)
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def hysteresis_summary() -> dict[str, object]:
    nu0 = hy.NU0
    crit = bf.critical(nu0)
    doc: dict[str, object] = {"nu0": nu0, "critical": crit, "exact_branch": hy.branch_table(nu0),
                              "tdgl": hy.tdgl_curves(nu0), "tdgl_fold": hy.fold(nu0)}  # fmt: skip
    br = doc["exact_branch"]
    i = int(np.argmin([b["L_over_Lc"] for b in br]))
    doc["exact_fold"] = {"L_over_Lc": br[i]["L_over_Lc"], "amplitude": br[i]["amplitude"]}
    keep_t = ["L_over_Lc", "status", "error", "threshold", "threshold_lo", "threshold_hi", "newton_lower",
              "newton_upper", "lower_stable", "upper_stable", "lower_amplitude_rate", "cubic_threshold",
              "quintic_threshold", "quintic_band", "cubic_threshold_fe", "quintic_threshold_fe", "quintic_band_fe",
              "sigma_c", "sigma_exact", "c3_L", "c5_L", "trials", "trials_by_slope", "t_decide", "wall_trials_s",
              "trial_log"]  # fmt: skip
    if (t := read(THRESHOLD)) is not None:
        doc["thresholds"] = _rows(t.sort_values("L_over_Lc"), keep_t)
    keep_l = ["L_over_Lc", "status", "error", "A_initial", "A_final", "A_newton", "newton_lower", "quintic_band",
              "quintic_band_fe", "quintic_threshold", "relative_distance_final", "max_coefficient_distance",
              "tau_final", "status_run", "wall_run_s"]  # fmt: skip
    if (t := read(LANDING)) is not None:
        doc["landings"] = _rows(t.sort_values("L_over_Lc"), keep_l)
    sc = scene_band(SUBCRITICAL_SCENE)
    sc["L_over_Lc"] = sc["L"] / crit["L_c"]
    sc["final_density_amplitude"] = sc["final_abs"] * math.sqrt(sc["eps"])
    states = hy.branch(nu0)
    try:
        upper = hy.state_at(states, sc["L"], "upper")
        sc["newton_upper"] = abs(upper.coeffs[0, 1])
        sc["newton_lower"] = abs(hy.state_at(states, sc["L"], "lower").coeffs[0, 1])
    except Exception as exc:  # noqa: BLE001 - recorded, not fatal
        sc["newton_note"] = str(exc)
    doc["scene"] = sc
    hysteresis_figure(doc, RESULTS / "hysteresis.png")
    return doc


INPUTS = ("studies/bifurcation_figures.py", "studies/bifurcation.py", "studies/hysteresis.py", "hydro/steady.py",
          "hydro/hydro1d.py", "hydro/transport.py", "solver/landau.py")  # fmt: skip
"""The files the results depend on (their stamp; the sweep tables carry their own code versions)."""


def main(argv: list[str] | None = None) -> None:
    what = (argv or sys.argv[1:] or ["all"])[0]
    if what not in ("bifurcation", "hysteresis", "all"):
        sys.exit(f"usage: python -m shearband.studies.bifurcation_figures [bifurcation | hysteresis | all]: {what!r}")
    gen = "shearband.studies.bifurcation_figures"
    if what in ("bifurcation", "all"):
        doc = bifurcation_summary()
        doc["description"] = (bf.__doc__ or "").strip()
        artefact.write_json(RESULTS / "bifurcation.json", json_safe(doc, digits=10), gen, INPUTS)
    if what in ("hysteresis", "all"):
        doc = hysteresis_summary()
        doc["description"] = (hy.__doc__ or "").strip()
        artefact.write_json(RESULTS / "hysteresis.json", json_safe(doc, digits=10), gen, INPUTS)


if __name__ == "__main__":
    main()
