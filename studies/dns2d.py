"""The paper's scenes and a layering-unstable band in the 2D direct simulation of Eqs. (1)-(6) (hydro/hydro2d.py).

Runs scenes/dns-paper-nu020.toml, dns-paper-nu026.toml (the paper's box, nu0 = 0.20, 0.26, to tau = 1.35) and
dns-band-nu045.toml (nu0 = 0.45, L_y = 1.05 L_c, from the saturated 1D band plus x-dependent disturbances) with
`shearband hydro2d`'s machinery (run directories under runs/studies/dns2d/), and writes studies/results/dns2d.json
(stamped) and the figures studies/results/dns2d_*.png:

* the x-variance <(nu - <nu>_x)^2>_(x,y) against tau, and against the linear sheared-mode theory: every seeded
  Fourier mode c exp(i (k_x x' + k_y y)) followed through d c/dt = L(k_x, k_y - eps t k_x) c about phi_0 (the
  operator of generated/model.py, the derivation's, not hydro2d's hand-written one; fourth-order Magnus steps),
  whose density coefficients give the x-variance 2 sum_(m > 0, n) |c_mn|^2;
* the x-averaged density <nu>_x - nu0 against zeta at tau = 0.70, 1.15, 1.35 (the paper's Fig. 2 times) and the
  decay rate of its amplitude against the slowest layering rate of the linear theory;
* convergence of the nu0 = 0.20 run in the grid (64^2 -> 96^2) and the step (dt = 2 -> 1) to tau = 0.2;
* for the band: its amplitude and profile against the 1D saturated band through the run, and its x-variance
  against the linear sheared-mode theory about phi_0.

`python -m shearband.studies.dns2d [--quick]` (--quick: the paper scenes to tau = 0.2 only, no convergence runs;
writes nothing into studies/results/).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import ticker  # noqa: E402
from scipy.linalg import expm  # noqa: E402

from shearband.generated import model as generated  # noqa: E402
from shearband.hydro import runner  # noqa: E402
from shearband.hydro.hydro2d import Hydro2D  # noqa: E402
from shearband.hydro.scene import load, sine_modes  # noqa: E402
from shearband.hydro.scene import params as scene_params  # noqa: E402
from shearband.rundir.lifecycle import FINISHED  # noqa: E402

from .artefact import RESULTS, ROOT, inputs_digest, write_json  # noqa: E402

SCENES = ("dns-paper-nu020", "dns-paper-nu026")
BAND = "dns-band-nu045"
PAPER_TIMES = (0.70, 1.15, 1.35)
XVAR_TIMES = (0.05, 0.1, 0.2)
RUN_ROOT = Path("runs") / "studies" / "dns2d"
INPUTS = (
    "hydro/hydro2d.py",
    "hydro/hydro1d.py",
    "hydro/transport.py",
    "hydro/scene.py",
    "hydro/band.py",
    "hydro/runner.py",
    "hydro/output.py",
    "generated/model.py",
    "scenes/dns-paper-nu020.toml",
    "scenes/dns-paper-nu026.toml",
    "scenes/dns-band-nu045.toml",
    "studies/dns2d.py",
)
HYDRO_INPUTS = ("hydro/hydro2d.py", "hydro/hydro1d.py", "hydro/transport.py", "hydro/scene.py", "hydro/band.py")
"""What a DNS run's numbers depend on besides its scene file (the model, the integrator, the initial state; not
the file writing): a finished run with the same stamp and scene is reused."""


def scene_path(name: str) -> Path:
    return ROOT / "scenes" / f"{name}.toml"


def run(name: str, sets: tuple[str, ...] = (), tag: str = "", log=print) -> tuple[Path, dict]:
    """Run a scene (with --set overrides) into runs/studies/dns2d/<name><tag>, replacing an earlier run there, or
    reuse a finished run there of the same resolved scene made by the same code (the stamp of INPUTS)."""
    out = RUN_ROOT / f"{name}{tag}"
    scene = load(scene_path(name), list(sets))
    stamp = out / "study-inputs.sha256"
    digest = inputs_digest((*HYDRO_INPUTS, f"scenes/{name}.toml"))
    try:
        same = (stamp.read_text().strip() == digest
                and json.loads((out / "run.json").read_text())["scene"] == runner.description(scene))  # fmt: skip
        s = runner.read_summary(out) if same else None
    except (OSError, ValueError, KeyError):
        s = None
    if s is not None and s["status"] in FINISHED:
        log(f"  {name}{tag}: reused ({s['status']} at tau = {s['tau_final']:.4g}, {s['wall_time_s']:.1f} s stepping)")
        return out, s
    t0 = time.perf_counter()
    s = runner.run_scene(scene, out=out, mode="overwrite", progress=False)
    stamp.write_text(digest + "\n")
    log(f"  {name}{tag}: {s['status']} at tau = {s['tau_final']:.4g}, {s['steps']} steps, "
        f"{time.perf_counter() - t0:.1f} s")  # fmt: skip
    return out, s


# --- linear sheared-mode theory ---------------------------------------------------------------------------
def seeded_modes(name: str, sets: tuple[str, ...] = ()) -> tuple[Hydro2D, list[tuple[int, int, np.ndarray]]]:
    """The x-dependent Fourier modes of a scene's initial disturbance as (m, n, coefficient vector), m > 0."""
    sc = load(scene_path(name), list(sets))
    md = Hydro2D(scene_params(sc))
    modes = sine_modes(md, sc.initial, x_dependent_only=sc.initial.kind == "band1d")
    return md, [(m, n, v) for m, n, v in modes if m > 0]


def sheared_x_variance(md: Hydro2D, seeds: list, t_end: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, x-variance) of the seeds under d c/dt = L(K(t)) c, L from generated/model.py, fourth-order Magnus
    steps of h (Gauss nodes); a mode below 1e-40 of its start is dropped (it has left every resolved scale)."""
    n_steps = int(math.ceil(t_end / h - 1e-9))
    h = t_end / n_steps
    kx = np.array([float(md.kx[m]) for m, _, _ in seeds])
    ky0 = np.array([2.0 * math.pi * n / md.Ly for _, n, _ in seeds])
    C = np.array([v for _, _, v in seeds], complex)  # (modes, 4)
    start = np.abs(C).max(axis=1)
    alive = np.ones(len(seeds), bool)
    g = h / (2.0 * math.sqrt(3.0))

    def L(t: float, idx: np.ndarray) -> np.ndarray:
        return np.array([np.array(generated.operator(md.nu0, md.e, md.theta0, md.eps, kx[i], ky0[i] - md.eps * t
                                                     * kx[i]), complex) for i in idx])  # fmt: skip

    ts = [0.0]
    xv = [2.0 * float(np.sum(np.abs(C[:, 0]) ** 2))]
    for k in range(n_steps):
        idx = np.flatnonzero(alive)
        if idx.size:
            tm = (k + 0.5) * h
            A1, A2 = L(tm - g, idx), L(tm + g, idx)
            Om = 0.5 * h * (A1 + A2) + (math.sqrt(3.0) / 12.0) * h * h * (A2 @ A1 - A1 @ A2)
            C[idx] = np.einsum("mij,mj->mi", expm(Om), C[idx])
            dead = idx[np.abs(C[idx]).max(axis=1) < 1e-40 * start[idx]]
            C[dead] = 0.0
            alive[dead] = False
        ts.append((k + 1) * h)
        xv.append(2.0 * float(np.sum(np.abs(C[:, 0]) ** 2)))
    return np.array(ts), np.array(xv)


def _step_check(coarse: np.ndarray, fine: np.ndarray) -> float:
    """Largest relative difference of the x-variance at step h and h/2 (common times), where it is above 1e-20
    of its start."""
    fine = fine[::2]
    keep = fine > 1e-20 * fine[0]
    return float(np.max(np.abs(coarse[keep] - fine[keep]) / fine[keep]))


def layering_rate(md: Hydro2D, n: int = 1) -> float:
    """The slowest-decaying (largest real part) slow eigenvalue of the layering mode n, over eps^2 (units of tau)."""
    ev = np.linalg.eigvals(np.array(generated.operator(md.nu0, md.e, md.theta0, md.eps, 0.0, 2 * math.pi * n / md.Ly),
                                    complex))  # fmt: skip
    slow = sorted(ev, key=abs)[:2]
    return float(max(z.real for z in slow)) / md.eps**2


# --- one scene --------------------------------------------------------------------------------------------
def _snap(out: Path, summary: dict, tau: float) -> dict:
    e = min(summary["snapshots"], key=lambda e: abs(e["tau"] - tau))
    return runner.read_snapshot(out, e)


def _interp(ser: dict, key: str, tau: float) -> float:
    return float(np.interp(tau, ser["tau"], ser[key]))


def paper_case(name: str, quick: bool, log=print) -> dict:
    sets = ("time.tau_end=0.2", "time.snapshots=0.05,0.1,0.2") if quick else ()
    out, s = run(name, sets, log=log)
    ser = runner.read_series(out)
    md, seeds = seeded_modes(name, sets)
    t_end = s["t_final"]
    t_lin, xv_lin = sheared_x_variance(md, seeds, min(t_end, 0.3 / md.eps**2), h=1.0)
    _, xv_lin2 = sheared_x_variance(md, seeds, min(t_end, 0.3 / md.eps**2), h=0.5)
    rec: dict = {"run_dir": str(out), "status": s["status"], "steps": s["steps"], "wall_time_s": s["wall_time_s"],
                 "ms_per_step": s["cost"]["ms_per_step"], "model": s["model"],
                 "initial_modes": s["initial_state"]["drawn"],
                 "x_variance": {}, "profile": {}}  # fmt: skip
    rec["initial_m_xi_zero_modes"] = sum(1 for m in s["initial_state"]["drawn"] if m[0] == 0)
    for tau in XVAR_TIMES:
        dns = _interp(ser, "xvar_mean", tau)
        lin = float(np.interp(tau / md.eps**2, t_lin, xv_lin))
        rec["x_variance"][f"{tau:g}"] = {"dns_mean": dns, "dns_max_over_y": _interp(ser, "xvar_max", tau),
                                         "linear_sheared_mode": lin, "dns_over_linear": dns / lin if lin else None}
    rec["x_variance"]["initial"] = float(ser["xvar_mean"][0])
    rec["linear_theory_step_check"] = _step_check(xv_lin, xv_lin2)
    rec["series"] = {k: ser[k].tolist() for k in ("tau", "xvar_mean", "xvar_max", "profile_amp")}
    rec["linear_series"] = {"tau": (t_lin * md.eps**2).tolist()[::10], "xvar_mean": xv_lin.tolist()[::10]}
    for tau in (PAPER_TIMES if not quick else (0.2,)):
        d = _snap(out, s, tau)
        rec["profile"][f"{tau:g}"] = {"tau": d["tau"], "zeta": d["zeta"].tolist(), "nu_minus_nu0":
                                      (d["profile"] - md.nu0).tolist(),
                                      "amplitude": float(np.abs(d["profile"] - md.nu0).max()),
                                      "abs_profile": d["abs_profile"].tolist(),
                                      "abs_profile_max": float(d["abs_profile"].max())}  # fmt: skip
    rec["layering_rate_n1_tau"] = layering_rate(md, 1)
    if not quick:
        a1, a2 = (rec["profile"][f"{t:g}"]["amplitude"] for t in (0.7, 1.35))
        rec["profile_decay_rate_0p7_1p35"] = math.log(a2 / a1) / (1.35 - 0.7)
    rec["nu0"] = md.nu0
    return rec


def linearity_scan(log=print) -> dict:
    """Both paper scenes to tau = 0.1 at initial amplitudes 1e-8 and 1e-6 (the scenes run 1e-10): the normalised
    x-variance against the linear sheared-mode theory at every check; the largest amplitude at which they agree."""
    out: dict = {}
    for name in SCENES:
        md, seeds = seeded_modes(name)
        t_lin, xv_lin = sheared_x_variance(md, seeds, 0.1 / md.eps**2, h=1.0)
        rows = {}
        for amp in ("1e-10", "1e-8", "1e-6"):
            sets = (f"initial.amplitude={amp}", "time.tau_end=0.1", "time.snapshots=0.05")
            d, _ = run(name, sets, tag=f"-scan-{amp}", log=log)
            ser = runner.read_series(d)
            lin = np.interp(ser["t"], t_lin, xv_lin) / xv_lin[0]
            dns = ser["xvar_mean"] / ser["xvar_mean"][0]
            floor = 1e-31 / ser["xvar_mean"][0]  # (round-off of O(1) fields)^2 relative to the start
            ok = lin > 100 * floor
            dev = np.abs(dns[ok] / lin[ok] - 1.0)
            first_bad = float(ser["tau"][ok][np.argmax(dev > 0.01)]) if np.any(dev > 0.01) else None
            rows[amp] = {"max_rel_dev_above_floor": float(dev.max()), "first_tau_dev_over_1pct": first_bad,
                         "tau": ser["tau"].tolist(), "dns_normalised": dns.tolist(), "linear_normalised": lin.tolist()}
        out[name] = rows
        log(f"  {name}: max deviation from linear theory above the round-off floor: "
            + ", ".join(f"A = {a}: {r['max_rel_dev_above_floor']:.2g}" for a, r in rows.items()))
    return out


def tdgl_amplitude_runs(log=print) -> dict:
    """Both paper scenes at the density amplitude that maps the TDGL's initial rescaled amplitude 0.01 (1e-3):
    the x-averaged density that the nonlinear terms make, or the blow-up."""
    from shearband.rundir.errors import BlowUp

    out: dict = {}
    for name in SCENES:
        try:
            d, s = run(name, ("initial.amplitude=1e-3",), tag="-amp1e-3", log=log)
        except BlowUp as exc:
            out[name] = {"status": "blown-up", "message": str(exc), "t": exc.time}
            log(f"  {name}-amp1e-3: blown-up: {exc}")
            continue
        ser = runner.read_series(d)
        rec = {"status": s["status"], "wall_time_s": s["wall_time_s"], "profile": {}, "x_variance": {},
               "max_velocity_start": None}  # fmt: skip
        for tau in XVAR_TIMES:
            rec["x_variance"][f"{tau:g}"] = _interp(ser, "xvar_mean", tau)
        for tau in (0.05, 0.2, *PAPER_TIMES):
            p = _snap(d, s, tau)
            rec["profile"][f"{tau:g}"] = {"tau": p["tau"], "amplitude": float(np.abs(p["profile"] - s["scene"]["nu0"])
                                                                              .max()),
                                          "nu_minus_nu0": (p["profile"] - s["scene"]["nu0"]).tolist()}  # fmt: skip
        first = runner.read_snapshot(d, s["snapshots"][0])
        rec["max_velocity_start"] = float(max(np.abs(first["u"]).max(), np.abs(first["w"]).max()))
        a1, a2 = rec["profile"]["0.7"]["amplitude"], rec["profile"]["1.35"]["amplitude"]
        rec["profile_decay_rate_0p7_1p35"] = math.log(a2 / a1) / (1.35 - 0.7) if a1 > 0 and a2 > 0 else None
        out[name] = rec
    return out


def convergence(name: str, log=print) -> dict:
    """The nu0 = 0.20 scene to tau = 0.05 at 64^2 dt 2 (the committed setting), 96^2 and dt = 1: the normalised
    x-variance and the x-rms profile <(nu - <nu>_x)^2>_x^(1/2) against zeta at tau = 0.01, 0.02, 0.03, while they
    are far above the round-off floor (the x-averaged density itself is zero to round-off here)."""
    base = ("time.tau_end=0.05", "time.snapshots=0.01,0.02,0.03")
    runs = {"64_dt2": base, "96_dt2": (*base, "grid.nx=96", "grid.ny=96"), "64_dt1": (*base, "time.dt=1")}
    got = {}
    for tag, sets in runs.items():
        out, s = run(name, sets, tag=f"-conv-{tag}", log=log)
        got[tag] = (out, s, runner.read_series(out))
    ref_out, ref_s, ref_ser = got["64_dt2"]
    res: dict = {"wall_time_s": {k: v[1]["wall_time_s"] for k, v in got.items()}}
    for tag in ("96_dt2", "64_dt1"):
        out, s, ser = got[tag]
        row: dict = {"x_variance_rel_diff": {}, "x_rms_profile_rel_diff": {}}
        for t in (0.01, 0.02, 0.03):
            a = _interp(ref_ser, "xvar_mean", t) / ref_ser["xvar_mean"][0]
            b = _interp(ser, "xvar_mean", t) / ser["xvar_mean"][0]
            row["x_variance_rel_diff"][f"{t:g}"] = abs(b / a - 1.0)
            pa = _snap(ref_out, ref_s, t)
            pb = _snap(out, s, t)
            qa, qb = np.sqrt(pa["x_variance"]), np.sqrt(pb["x_variance"])
            if qb.size != qa.size:  # 96 and 64 points share every third and every second one (32 points)
                qa, qb = qa[::2], qb[::3]
            row["x_rms_profile_rel_diff"][f"{t:g}"] = float(np.abs(qb - qa).max() / np.abs(qa).max())
        res[tag] = row
    return res


def band_case(log=print) -> dict:
    out, s = run(BAND, log=log)
    ser = runner.read_series(out)
    md, seeds = seeded_modes(BAND)
    t_lin, xv_lin = sheared_x_variance(md, seeds, min(s["t_final"], 0.6 / md.eps**2), h=5.0)
    _, xv_lin2 = sheared_x_variance(md, seeds, min(s["t_final"], 0.6 / md.eps**2), h=2.5)
    b1 = s["initial_state"]["band1d"]
    first, last = runner.read_snapshot(out, s["snapshots"][0]), runner.read_snapshot(out, s["snapshots"][-1])
    amp1d = b1["profile_amplitude"]
    rec = {"run_dir": str(out), "status": s["status"], "steps": s["steps"], "wall_time_s": s["wall_time_s"],
           "ms_per_step": s["cost"]["ms_per_step"], "model": s["model"], "band1d": b1,
           "band_amplitude_1d": amp1d, "band_amplitude_final": float(np.abs(last["profile"] - md.nu0).max()),
           "band_amplitude_series_minmax": [float(ser["profile_amp"].min()), float(ser["profile_amp"].max())],
           "profile_final_minus_1d_max": float(np.abs(last["profile"] - first["profile"]).max()),
           "x_variance_of_final_field_max": float(last["x_variance"].max()),
           "x_variance": {}, "series": {k: ser[k].tolist() for k in ("tau", "xvar_mean", "xvar_max", "profile_amp")},
           "linear_series": {"tau": (t_lin * md.eps**2).tolist(), "xvar_mean": xv_lin.tolist()},
           "linear_theory_step_check": _step_check(xv_lin, xv_lin2),
           "zeta": first["zeta"].tolist(), "profile_1d": (first["profile"] - md.nu0).tolist(),
           "profile_final": (last["profile"] - md.nu0).tolist(), "tau_final": last["tau"]}  # fmt: skip
    rec["x_variance"]["initial"] = float(ser["xvar_mean"][0])
    peak = int(np.argmax(ser["xvar_mean"]))
    rec["x_variance"]["peak"] = {"tau": float(ser["tau"][peak]), "dns_mean": float(ser["xvar_mean"][peak]),
                                 "linear_sheared_mode": float(np.interp(ser["tau"][peak] / md.eps**2, t_lin, xv_lin))}
    for tau in (0.05, 0.1, 0.2, 0.3, 0.4, 0.5):
        dns = _interp(ser, "xvar_mean", tau)
        lin = float(np.interp(tau / md.eps**2, t_lin, xv_lin))
        rec["x_variance"][f"{tau:g}"] = {"dns_mean": dns, "linear_sheared_mode": lin,
                                         "dns_over_linear": dns / lin if lin > 0 else None}  # fmt: skip
    shutil.copyfile(out / "fig_maps.png", RESULTS / f"dns2d_{BAND}_maps.png")
    return rec


# --- figures ----------------------------------------------------------------------------------------------
def _sci(x: float, _pos: object = None) -> str:
    if x == 0 or not math.isfinite(x):
        return "$0$"
    e = math.floor(math.log10(abs(x)))
    return f"${x:.3g}$" if -2 <= e <= 2 else f"${x / 10**e:.2g}\\times10^{{{e}}}$"


def paper_figure(res: dict, path: Path) -> Path:
    """(a) normalised x-variance of both paper scenes against the linear sheared-mode theory, with the amplitude
    scan; (b) the x-averaged density of the nu0 = 0.20 run at the TDGL's amplitude 1e-3 (made by the nonlinear
    terms; at 1e-10 it is zero to round-off); (c) its amplitude against tau and the layering rate sigma_c."""
    fig, axes = plt.subplots(1, 3, figsize=(17.5, 5.4), layout="constrained")
    ax = axes[0]
    for i, name in enumerate(SCENES):
        r = res[name]
        ser, lin = r["series"], r["linear_series"]
        x0 = ser["xvar_mean"][0]
        ax.semilogy(ser["tau"], np.array(ser["xvar_mean"]) / x0, color=f"C{i}", lw=1.6,
                    label=f"{name}, DNS $A_0 = 10^{{-10}}$")  # fmt: skip
        lv = np.array(lin["xvar_mean"])
        ok = lv > 0
        ax.semilogy(np.array(lin["tau"])[ok], lv[ok] / lv[0], "--", color=f"C{i}", lw=1.2,
                    label=f"{name}, linear sheared modes")  # fmt: skip
        scan = res.get("linearity", {}).get(name, {}).get("1e-6")
        if scan:
            ax.semilogy(scan["tau"], scan["dns_normalised"], ":", color=f"C{i}", lw=1.2,
                        label=f"{name}, DNS $A_0 = 10^{{-6}}$")  # fmt: skip
    ax.set_xlim(0, 0.1)
    ax.set_ylim(1e-16, 1e3)
    ax.set_xlabel(r"$\tau = \epsilon^2 t$")
    ax.set_ylabel(r"$\langle (\nu - \langle \nu \rangle_x)^2 \rangle_{x,y}$ / initial")
    ax.set_title("$x$-variance: DNS against linear theory\n(flat part: the round-off floor)", fontsize=11)
    ax.legend(fontsize=8)
    amp = res.get("tdgl_amplitude", {}).get(SCENES[0], {})
    ax = axes[1]
    if "profile" in amp:
        for i, t in enumerate(("0.7", "1.15", "1.35")):
            p = np.array(amp["profile"][t]["nu_minus_nu0"])
            z = np.array(res[SCENES[0]]["profile"]["0.7"]["zeta"])
            ax.plot(z, p / np.abs(p).max(), marker="so^"[i], mfc="none", ms=4, lw=0.8,
                    label=f"$\\tau = {t}$ (max {_sci(float(np.abs(p).max()))})")  # fmt: skip
    ax.set_xlabel(r"$\zeta = \epsilon y$")
    ax.set_ylabel(r"$(\langle \nu \rangle_x - \nu_0)$ / its maximum")
    ax.set_title(f"{SCENES[0]} at the TDGL's $A_0 = 10^{{-3}}$: $x$-averaged density\n(made by the nonlinear terms;"
                 " zero to round-off at $A_0 = 10^{-10}$)", fontsize=11)  # fmt: skip
    ax.legend(fontsize=9)
    ax = axes[2]
    if "profile" in amp:
        ts = [float(t) for t in amp["profile"]]
        a = [amp["profile"][t]["amplitude"] for t in amp["profile"]]
        ax.semilogy(ts, a, "ko-", label="DNS, max $|\\langle \\nu \\rangle_x - \\nu_0|$")
        sc = res[SCENES[0]]["layering_rate_n1_tau"]
        tt = np.linspace(0.2, 1.35, 20)
        ax.semilogy(tt, a[1] * np.exp(sc * (tt - 0.2)), "C3--",
                    label=f"$e^{{\\sigma_c \\tau}}$, $\\sigma_c = {sc:.4g}$")  # fmt: skip
        ax.legend(fontsize=9)
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel("profile amplitude")
    ax.set_title("its decay against the critical layering rate", fontsize=11)
    with open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=100)
    plt.close(fig)
    return path


def band_figure(r: dict, path: Path) -> Path:
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), layout="constrained")
    ax = axes[0]
    ax.plot(r["zeta"], r["profile_1d"], "k-", lw=2.5, alpha=0.4, label="1D saturated band (Newton), $\\tau = 0$")
    ax.plot(r["zeta"], r["profile_final"], "C3o", ms=3, mfc="none", label=f"DNS, $\\tau = {r['tau_final']:.3g}$")
    ax.set_xlabel(r"$\zeta = \epsilon y$")
    ax.set_ylabel(r"$\langle \nu \rangle_x - \nu_0$")
    ax.yaxis.set_major_formatter(ticker.FuncFormatter(_sci))
    ax.set_title(f"{BAND}: $x$-averaged density\n$\\nu_0 = 0.45$, $L_y = 1.05 L_c$, amplitude DNS"
                 f" {r['band_amplitude_final']:.6f} vs 1D {r['band_amplitude_1d']:.6f}", fontsize=11)  # fmt: skip
    ax.legend()
    ax = axes[1]
    ser, lin = r["series"], r["linear_series"]
    ok = np.array(ser["xvar_mean"]) > 0
    ax.semilogy(np.array(ser["tau"])[ok], np.array(ser["xvar_mean"])[ok], "C0.-", ms=3,
                label="DNS about the band (every 0.01)")  # fmt: skip
    lv = np.array(lin["xvar_mean"])
    ok = lv > 0
    ax.semilogy(np.array(lin["tau"])[ok], lv[ok], "C1-", lw=0.5, alpha=0.7,
                label=r"linear sheared modes about $\phi_0$ (every 5 $t$)")  # fmt: skip
    ax.set_ylim(1e-30, None)
    ax.set_xlabel(r"$\tau = \epsilon^2 t$")
    ax.set_ylabel(r"$\langle (\nu - \langle \nu \rangle_x)^2 \rangle_{x,y}$")
    ax.set_title("$x$-variance of the density", fontsize=11)
    ax.legend()
    with open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=100)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m shearband.studies.dns2d", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="paper scenes to tau = 0.2 only; writes no results")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    res: dict = {"format": "shearband-study-dns2d/1"}
    print("paper scenes:")
    for name in SCENES:
        res[name] = paper_case(name, args.quick)
    if args.quick:
        for name in SCENES:
            print(name, res[name]["x_variance"])
        return 0
    print("linearity (amplitude scan to tau = 0.1):")
    res["linearity"] = linearity_scan()
    print("the TDGL's own density amplitude 1e-3 (eps^(1/2) x 0.01):")
    res["tdgl_amplitude"] = tdgl_amplitude_runs()
    print("convergence (nu0 = 0.20, to tau = 0.05):")
    res["convergence_nu020"] = convergence(SCENES[0])
    print("band (nu0 = 0.45):")
    res[BAND] = band_case()
    for name in SCENES:
        shutil.copyfile(RUN_ROOT / name / "fig_maps.png", RESULTS / f"dns2d_{name}_maps.png")
    res["figures"] = [str(paper_figure(res, RESULTS / "dns2d_paper.png").relative_to(ROOT)),
                      str(band_figure(res[BAND], RESULTS / "dns2d_band.png").relative_to(ROOT)),
                      *(f"studies/results/dns2d_{n}_maps.png" for n in (*SCENES, BAND))]  # fmt: skip
    res["wall_time_s"] = time.perf_counter() - t0
    write_json(RESULTS / "dns2d.json", res, "shearband.studies.dns2d", INPUTS)
    print(f"wrote {RESULTS / 'dns2d.json'} and {len(res['figures'])} figures ({res['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
