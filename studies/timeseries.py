"""Growth to saturation in time: |c_1(nu)|(tau) of the full 1D hydrodynamics against the TDGL's A(tau).

One supercritical box, the one of scenes/longbox-supercritical.toml (nu0 = 0.45, L = 1.05 L_c, theta0 = 1,
eps = 0.01). The direct simulation (hydro/hydro1d.py, ETDRK4 with adaptive step) starts from phi_0 plus the slow
eigenmode of density amplitude A0 = 1e-3 = eps^(1/2) x 0.01 (the scene's uniform rescaled amplitude 0.01); the TDGL
from the same amplitude:

    uniform ODE   dA/dtau = sigma A + c3 |A|^2 A (+ c5 |A|^4 A), Eq. (10) / (12) without the envelope (the uniform
                  envelope is the only growing one), with sigma_c, c3, c5 of the box (eps -> 0), or (suffix _fe) at
                  the DNS's eps: the exact growth rate and the finite-eps c3, c5 (studies/bifurcation.py);
    shearband run the scene itself (Eq. (16), dim = 1, derived coefficients), its |A-bar| times eps^(1/2).

The run ends at the Newton state of hydro/steady.py (the same discrete equations), which it approaches at the
Jacobian's amplitude rate. ``python -m shearband.studies.timeseries`` writes studies/results/timeseries.json and
timeseries.png (about 10-30 minutes of stepping).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from shearband.hydro.hydro1d import Hydro1DParams, simulate
from shearband.rundir.files import json_safe

from . import artefact
from . import bifurcation as bf

NU0 = 0.45
L_OVER_LC = 1.05
A0 = 1e-3
N = 32
TOL = 1e-6
TAU_END = 8e4
SCENE = artefact.ROOT / "scenes" / "longbox-supercritical.toml"


def tdgl_ode(tau: np.ndarray, a0: float, sigma: float, c3: float, c5: float = 0.0) -> np.ndarray:
    """|A|(tau) of the uniform TDGL from |A(0)| = a0 (R = |A|^2 obeys dR/dtau = 2 R (sigma + c3 R + c5 R^2))."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda t, R: 2 * R * (sigma + c3 * R + c5 * R * R), (0.0, float(tau[-1])), [a0 * a0],
                    t_eval=tau, rtol=1e-11, atol=1e-20, method="LSODA")  # fmt: skip
    return np.sqrt(sol.y[0])


def scene_series(scene: Path, out: Path) -> dict[str, object]:
    """`shearband run SCENE` (a subprocess, as a user runs it) and its amplitude series and summary."""
    subprocess.run([sys.executable, "-m", "shearband.cli.main", "run", str(scene), "--out", str(out), "--overwrite"],
                   check=True, capture_output=True)  # fmt: skip
    import h5py

    with h5py.File(out / "series.h5", "r") as f:
        series = {k: np.asarray(f[k]) for k in f.keys()}
    summary = json.loads((out / "summary.json").read_text())
    return {"tau": series["tau"], "max_abs": series["max_abs"], "summary": summary}


def run(nu0: float = NU0, L_over_Lc: float = L_OVER_LC, a0: float = A0, n: int = N, tol: float = TOL,
        tau_end: float = TAU_END, scene: Path | None = None) -> dict[str, object]:
    """The direct simulation, the TDGL ODEs and the scene run from the same initial amplitude, and their comparison."""
    eps = bf.EPS
    crit = bf.critical(nu0)
    L = L_over_Lc * crit["L_c"]
    pred = bf.predictions(nu0, L)
    st = bf.steady_state(nu0, L, n)
    _, _, left = bf.exact_mode(nu0, L)
    every = 200.0 / eps**2
    hp = Hydro1DParams(nu0=nu0, eps=eps, theta0=bf.THETA0, L=L, N=n, stepper="etdrk4", amplitude=a0, tol=tol,
                       t_end=tau_end / eps**2, output_every=every)  # fmt: skip
    t0 = time.perf_counter()
    res = simulate(hp)
    wall = time.perf_counter() - t0
    tau = res.t * eps**2
    dns = np.abs(res.coeffs[:, 0, 1])
    proj = np.abs(res.coeffs[:, :, 1] @ left)
    curves = {
        "cubic": tdgl_ode(tau, a0, pred["sigma_c"], pred["c3_L"]),
        "quintic": tdgl_ode(tau, a0, pred["sigma_c"], pred["c3_L"], pred["c5_L"]),
        "cubic_fe": tdgl_ode(tau, a0, pred["sigma_exact"], pred["c3_fe"]),
        "quintic_fe": tdgl_ode(tau, a0, pred["sigma_exact"], pred["c3_fe"], pred["c5_fe"]),
    }
    a_star = abs(st.coeffs[0, 1])

    def half_time(a: np.ndarray, level: float) -> float:
        i = int(np.argmax(a >= level))
        if a[i] < level or i == 0:
            return math.nan
        return float(np.interp(math.log(level), np.log(a[i - 1 : i + 1]), tau[i - 1 : i + 1]))

    level = 0.5 * a_star
    out: dict[str, object] = {
        "nu0": nu0, "L_over_Lc": L_over_Lc, "L": L, "A0": a0, "N": n, "tol": tol, "wall_dns_s": wall,
        "steps": res.info["steps"], "newton_amplitude": a_star, "dns_final": float(dns[-1]),
        "dns_final_relative_to_newton": float(dns[-1] / a_star - 1), **pred,
        "tau_half": {"dns": half_time(dns, level), **{k: half_time(v, level) for k, v in curves.items()}},
        "final": {k: float(v[-1]) for k, v in curves.items()},
        "max_log_ratio": {k: float(np.max(np.abs(np.log(v / dns)))) for k, v in curves.items()},
        "series": {"tau": tau.tolist(), "dns": dns.tolist(), "dns_projected": proj.tolist(),
                   **{k: v.tolist() for k, v in curves.items()}},
    }  # fmt: skip
    if scene is not None:
        with tempfile.TemporaryDirectory(prefix="shearband-timeseries-") as tmp:
            sc = scene_series(scene, Path(tmp) / "run")
        summ = sc["summary"]
        scale = math.sqrt(eps)
        a_scene = sc["max_abs"] * scale
        on_dns = np.interp(sc["tau"], tau, dns)
        out["scene"] = {
            "path": str(scene.relative_to(artefact.ROOT)) if scene.is_relative_to(artefact.ROOT) else str(scene),
            "status": summ["status"], "tau_final": summ["tau_final"], "steps": summ["steps"],
            "wall_time_s": summ["wall_time_s"], "coefficients": {k: summ["coefficients"][k] for k in
                                                                  ("sigma_c", "beta_bar", "c3", "D", "sources")},
            "L": summ["scene"]["L"], "final_abs_rescaled": float(sc["max_abs"][-1]),
            "final_density_amplitude": float(a_scene[-1]),
            "max_log_ratio_to_dns": float(np.max(np.abs(np.log(a_scene / on_dns)))),
            "series": {"tau": sc["tau"].tolist(), "density_amplitude": a_scene.tolist()},
        }  # fmt: skip
    return out


def figure(doc: dict, path: Path) -> Path:
    """|A|(tau) of the DNS and the TDGLs (log scale), and the TDGL / DNS ratio."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = doc["series"]
    tau, dns = np.array(s["tau"]), np.array(s["dns"])
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.5, 7.5), sharex=True, height_ratios=(3, 2))
    ax.semilogy(tau, dns, "k-", lw=2.5, alpha=0.5, label=r"DNS (hydro1d, ETDRK4): $|\nu_1|$")
    styles = {"cubic": ("C0", "-", r"TDGL cubic, $\sigma_c$, $c_3(L)$"),
              "quintic": ("C2", "--", r"TDGL quintic, $\sigma_c$, $c_3(L)$, $c_5(L)$"),
              "cubic_fe": ("C1", ":", r"TDGL cubic at $\varepsilon = 0.01$ ($\sigma$ exact, $c_3(\varepsilon)$)"),
              "quintic_fe": ("C3", "-.", r"TDGL quintic at $\varepsilon = 0.01$")}  # fmt: skip
    for k, (c, ls, lab) in styles.items():
        ax.semilogy(tau, s[k], color=c, ls=ls, lw=1.3, label=lab)
        bx.plot(tau, np.array(s[k]) / dns - 1, color=c, ls=ls, lw=1.3, label=lab)
    if "scene" in doc:
        sc = doc["scene"]["series"]
        step = max(1, len(sc["tau"]) // 40)
        st, sa = np.array(sc["tau"])[::step], np.array(sc["density_amplitude"])[::step]
        ax.semilogy(st, sa, "o", ms=4, color="C4", mfc="none",
                    label=r"shearband run longbox-supercritical (Eq. (16)): $\varepsilon^{1/2}|\bar A|$")  # fmt: skip
        bx.plot(st, sa / np.interp(st, tau, dns) - 1, "o", ms=4, color="C4", mfc="none")
    ax.axhline(doc["newton_amplitude"], color="0.5", lw=0.8, ls="--")
    ax.text(tau[0], doc["newton_amplitude"] * 1.05, "exact steady band (Newton)", ha="left", va="bottom", fontsize=8,
            color="0.4")  # fmt: skip
    ax.set_ylabel(r"$|A|$ (density coefficient of the critical harmonic)")
    ax.set_title(rf"$\nu_0 = {doc['nu0']}$, $L = {doc['L_over_Lc']}\,L_c$, $\theta_0 = 1$, $\varepsilon = 0.01$,"
                 rf" $|A(0)| = {doc['A0']:g}$")  # fmt: skip
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    bx.axhline(0, color="0.5", lw=0.8)
    bx.set_xlabel(r"$\tau = \varepsilon^2 t$")
    bx.set_ylabel(r"$|A_\mathrm{TDGL}| / |A_\mathrm{DNS}| - 1$")
    bx.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


INPUTS = ("studies/timeseries.py", "studies/bifurcation.py", "hydro/steady.py", "hydro/hydro1d.py",
          "hydro/transport.py", "solver/landau.py", "scenes/longbox-supercritical.toml")  # fmt: skip


def main() -> None:
    """Run the comparison; write studies/results/timeseries.json and timeseries.png."""
    doc = run(scene=SCENE)
    doc["description"] = (__doc__ or "").strip()
    figure(doc, artefact.RESULTS / "timeseries.png")
    artefact.write_json(artefact.RESULTS / "timeseries.json", json_safe(doc, digits=10), "shearband.studies.timeseries",
                        INPUTS)  # fmt: skip


if __name__ == "__main__":
    main()
