"""The 2D TDGL, Eqs. (16)-(17), against the 2D direct simulation of Eqs. (1)-(6): x-variance and x-averaged density.

The DNS side is the runs of studies/dns2d.py (runs/studies/dns2d/<scene>; rerun there if missing).  The TDGL side
is `shearband run` (solver/runner.py) on scenes/paper-supercritical.toml (Eq. (16), nu0 = 0.20) and
scenes/paper-subcritical.toml (Eq. (17), nu0 = 0.26) with the same seed, with the adiabatic closure
(coefficients.closure = "adiabatic", solver/closure.py) and with the old one ("hybrid-H1-H3"), method spectral,
and for the band (nu0 = 0.45, L_y = 1.05 L_c) on a TDGL scene built here from the DNS's initial state.

Mapping.  The TDGL amplitude A is the density amplitude of the critical mode (the layering mode q_c, density
component r[0] = 1); the solver integrates the paper's rescaled amplitude A-bar = A / eps^(1/2).  So the TDGL's
density disturbance is nu - nu0 = A e^{i q_c zeta} + c.c. = 2 eps^(1/2) Re(A-bar e^{i q_c zeta}), and the DNS's
initial data are built from the same random sines in that way (hydro/scene.py).  The TDGL starts at A-bar = 0.01
(density amplitude 1e-3), the DNS at 1e-6 (its oblique least stable eigenvectors carry velocities up to 2.6e4
times their density, see the scene files); both are linear there, so x-variances are compared divided by their
initial values and profiles divided by the initial density amplitude.  Nothing is fitted.

Writes studies/results/dns2d_tdgl.json (stamped) and studies/results/dns2d_tdgl_*.png.
`python -m shearband.studies.dns2d_tdgl`.
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from shearband.hydro import runner as dns_runner  # noqa: E402
from shearband.hydro.hydro2d import Hydro2D  # noqa: E402
from shearband.hydro.scene import load as dns_load  # noqa: E402
from shearband.hydro.scene import params as dns_params  # noqa: E402
from shearband.solver import output as tdgl_output  # noqa: E402
from shearband.solver import runner as tdgl_runner  # noqa: E402
from shearband.solver.closure import closure_for_scene  # noqa: E402
from shearband.solver.scene import from_dict as tdgl_from_dict  # noqa: E402
from shearband.solver.scene import load as tdgl_load  # noqa: E402

from .artefact import RESULTS, ROOT, write_json  # noqa: E402
from .dns2d import BAND, PAPER_TIMES, RUN_ROOT, SCENES  # noqa: E402

TDGL_SCENES = {"dns-paper-nu020": "paper-supercritical", "dns-paper-nu026": "paper-subcritical"}
CLOSURES = ("adiabatic", "hybrid-H1-H3")
XVAR_GRID = tuple(round(0.01 * k, 2) for k in range(1, 31))
INPUTS = (
    "studies/dns2d_tdgl.py",
    "studies/dns2d.py",
    "solver/closure.py",
    "solver/runner.py",
    "solver/methods.py",
    "solver/spectral.py",
    "solver/scene.py",
    "scenes/paper-supercritical.toml",
    "scenes/paper-subcritical.toml",
    "scenes/dns-paper-nu020.toml",
    "scenes/dns-paper-nu026.toml",
    "scenes/dns-band-nu045.toml",
    "hydro/hydro2d.py",
    "hydro/scene.py",
    "generated/coefficients.json",
    "generated/hybrid.json",
)


def tdgl_density(A: np.ndarray, zeta: np.ndarray, eps: float, q_c: float) -> np.ndarray:
    """nu - nu0 of the TDGL field A-bar[i, j] at (xi_i, zeta_j): 2 eps^(1/2) Re(A-bar e^{i q_c zeta})."""
    return 2.0 * math.sqrt(eps) * np.real(A * np.exp(1j * q_c * zeta)[None, :])


def x_variance(dnu: np.ndarray) -> float:
    """Mean over zeta of the variance over xi of dnu[i, j] (xi_i, zeta_j)."""
    return float(np.mean(np.var(dnu, axis=0)))


def run_tdgl(scene: Path | dict, sets: list[str], out: Path) -> tuple[dict, list[dict]]:
    """A TDGL run; returns its summary and its snapshots (A, xi, zeta, tau).  The closure is the one the scene's
    coefficients.closure names (solver/closure.py closure_for_scene), handed to the runner explicitly."""
    sc = tdgl_load(scene, sets) if isinstance(scene, Path) else tdgl_from_dict(scene, None)
    closure, source = closure_for_scene(sc)
    s = tdgl_runner.run_scene(sc, out=out, closure=closure, figures=False, progress=False, switch_tol=None)
    s["closure_used"] = {"source": source, **closure.describe()}
    return s, [tdgl_output.read_snapshot(out, e) for e in s["snapshots"]]


def compare_paper(name: str, tmp: Path, log=print) -> dict:
    dns_dir = RUN_ROOT / name
    if not (dns_dir / "summary.json").is_file():
        raise FileNotFoundError(f"{dns_dir}: run `python -m shearband.studies.dns2d` first")
    ds = dns_runner.read_summary(dns_dir)
    ser = dns_runner.read_series(dns_dir)
    eps, a_dns = ds["scene"]["eps"], ds["scene"]["initial"]["amplitude"]
    dns_x = {f"{t:g}": float(np.interp(t, ser["tau"], ser["xvar_mean"]) / ser["xvar_mean"][0]) for t in XVAR_GRID}
    dns_prof = {}
    for t in PAPER_TIMES:
        e = min(ds["snapshots"], key=lambda e, t=t: abs(e["tau"] - t))
        d = dns_runner.read_snapshot(dns_dir, e)
        dns_prof[f"{t:g}"] = ((d["profile"] - ds["scene"]["nu0"]) / a_dns, d["zeta"])
    lin = json.loads((RESULTS / "dns2d.json").read_text())[name]["linear_series"]
    lin_x = {f"{t:g}": float(np.interp(t, lin["tau"], lin["xvar_mean"]) / lin["xvar_mean"][0]) for t in XVAR_GRID}
    floor = 1e-31 / ser["xvar_mean"][0]  # the DNS's round-off floor, relative
    rec: dict = {"dns": {"x_variance_normalised": dns_x, "initial_amplitude": a_dns, "status": ds["status"],
                         "round_off_floor_normalised": floor},
                 "linear_sheared_modes": {"x_variance_normalised": lin_x,
                                          "note": "studies/dns2d.py; the DNS follows it to 2.4e-4 (nu0 = 0.20) and "
                                          "1.2e-3 (0.26) until the DNS reaches its round-off floor"}}  # fmt: skip
    snaps = ",".join(f"{t:g}" for t in (*XVAR_GRID, *PAPER_TIMES))
    for closure in CLOSURES:
        sets = ["time.tau_end=1.35", f"time.snapshots={snaps}", "time.method=spectral", "time.dtau=1e-2",
                f"coefficients.closure={closure}"]  # fmt: skip
        t0 = time.perf_counter()
        try:
            s, snap = run_tdgl(ROOT / "scenes" / f"{TDGL_SCENES[name]}.toml", sets, tmp / f"{name}-{closure}")
        except Exception as exc:  # the TDGL side is another layer's code: report, do not hide
            rec[closure] = {"error": f"{type(exc).__name__}: {exc}"}
            log(f"  {name} TDGL {closure}: {type(exc).__name__}: {exc}")
            continue
        wall = time.perf_counter() - t0
        q_c = math.pi  # the critical layering mode of the box [-1, 1)
        a_t = math.sqrt(eps) * s["scene"]["initial"]["amplitude"]
        X = {round(e["tau"], 6): x_variance(tdgl_density(e["A"], e["zeta"], eps, q_c)) for e in snap}
        x0 = X[min(X)]
        tx = {f"{t:g}": X[min(X, key=lambda k, t=t: abs(k - t))] / x0 for t in XVAR_GRID}
        prof, err = {}, {}
        for t in PAPER_TIMES:
            e = min(snap, key=lambda e, t=t: abs(e["tau"] - t))
            p_t = tdgl_density(e["A"], e["zeta"], eps, q_c).mean(axis=0) / a_t
            p_d, z_d = dns_prof[f"{t:g}"]
            p_ti = np.interp(z_d, e["zeta"], p_t, period=2.0)
            prof[f"{t:g}"] = {"tdgl_max": float(np.abs(p_t).max()), "dns_max": float(np.abs(p_d).max())}
            err[f"{t:g}"] = float(np.abs(p_ti - p_d).max())
        xerr = {k: abs(math.log(tx[k] / dns_x[k])) if tx[k] > 0 and dns_x[k] > 100 * floor else None for k in
                ("0.01", "0.02", "0.03", "0.04", "0.05", "0.1", "0.2")}  # fmt: skip
        lerr = {k: math.log10(tx[k] / lin_x[k]) if tx[k] > 0 and lin_x[k] > 0 else None for k in
                ("0.01", "0.02", "0.03", "0.04", "0.05")}  # fmt: skip
        rec[closure] = {"wall_s": wall, "status": s["status"], "coefficients": {k: s["coefficients"].get(k) for k in
                        ("sigma_c", "D", "beta_bar", "gamma_bar")}, "closure": _closure_record(s),
                        "x_variance_normalised": tx,
                        "x_variance_log_error_vs_dns": xerr, "x_variance_log10_ratio_vs_linear_theory": lerr,
                        "profile_over_initial_amplitude": prof,
                        "profile_error_vs_dns_over_initial_amplitude": err}  # fmt: skip
        log(f"  {name} TDGL {closure}: x-variance/initial at tau = 0.05, 0.1, 0.2: "
            + ", ".join(f"{tx[k]:.3g} (DNS {dns_x[k]:.3g})" for k in ("0.05", "0.1", "0.2")))  # fmt: skip
    return rec


def _closure_record(s: dict) -> dict:
    c = s.get("closure_used", {})
    return {k: c.get(k) for k in ("source", "kind", "label", "D1", "D2", "at_tau") if k in c}


def band_tdgl_scene(tmp: Path, closure: str, model: str) -> tuple[dict, dict]:
    """A TDGL scene of the band case: nu0 = 0.45, L = L_y, its initial A-bar from the DNS's initial state (the
    band's m = 1 density coefficient over eps^(1/2), uniform, plus the x-dependent part of the DNS's initial
    density demodulated by the carrier and divided by eps^(1/2)), written as a field file."""
    dns_dir = RUN_ROOT / BAND
    ds = dns_runner.read_summary(dns_dir)
    sc = dns_load(ROOT / "scenes" / f"{BAND}.toml")
    md = Hydro2D(dns_params(sc))
    first = dns_runner.read_snapshot(dns_dir, ds["snapshots"][0])
    eps, L = md.eps, md.Ly
    n = 64
    ext = eps * L
    z = -0.5 * ext + ext * np.arange(n) / n
    q_c = 2.0 * math.pi / ext
    # the DNS density on the TDGL grid (spectral interpolation of the smooth lab field at t = 0)
    dnu = first["nu"] - md.nu0  # (Ny, Nx) at (y_j, x_i)
    F = np.fft.fft2(dnu)
    ky = np.fft.fftfreq(md.Ny, d=md.Ly / md.Ny) * 2 * np.pi
    kx = np.fft.fftfreq(md.Nx, d=md.Lx / md.Nx) * 2 * np.pi
    Y, X = z / eps, z / eps
    ph_y = np.exp(1j * np.outer(Y - md.y[0], ky))
    ph_x = np.exp(1j * np.outer(X - md.x[0], kx))
    dnu_t = np.real(ph_y @ F @ ph_x.T) / (md.Nx * md.Ny)  # (zeta_j, xi_i)
    # A-bar: demodulate the carrier (the m = 1 component in zeta of every xi row) and rescale
    A = np.zeros((n, n), complex)
    c1 = (dnu_t * np.exp(-1j * q_c * z)[:, None]).mean(axis=0)  # per xi: the e^{i q_c zeta} coefficient
    for i in range(n):
        A[i, :] = c1[i] / math.sqrt(eps)
    A = A.real + 0j  # the band is even about zeta = 0 and its carrier coefficient real
    path = tmp / f"band-initial-{closure}-{model}.h5"
    tdgl_output.write_field(path, A, z, z, {"tau": 0.0, "kind": "initial"})
    doc = {
        "scene": {"name": f"tdgl-band-{closure}", "model": model, "dim": 2},
        "physics": {"nu0": md.nu0, "theta0": 1.0, "eps": eps, "L": L},
        "grid": {"n": n},
        "time": {"method": "spectral", "dtau": 1e-2, "tau_end": 2.0,
                 "snapshots": [round(0.01 * k, 2) for k in range(1, 61)] + [1.0, 2.0], "steady_tol": 1e-15},
        "initial": {"kind": "file", "path": str(path)},
        "coefficients": {"source": "derived", "closure": closure} if closure != "constant-zero" else
        {"source": "derived", "closure": "constant", "D1": 0.0, "D2": 0.0},
    }  # fmt: skip
    return doc, {"q_c": q_c, "A_bar_band_initial": float(np.abs(A).mean()), "grid": n}


def compare_band(tmp: Path, log=print) -> dict:
    dns_dir = RUN_ROOT / BAND
    ds = dns_runner.read_summary(dns_dir)
    ser = dns_runner.read_series(dns_dir)
    eps = ds["scene"]["eps"]
    last = dns_runner.read_snapshot(dns_dir, ds["snapshots"][-1])
    q_c = 2.0 * math.pi / (eps * ds["model"]["Ly"])
    c1_dns = float(np.real(np.mean((last["profile"] - ds["scene"]["nu0"]) * np.exp(-1j * q_c * last["zeta"]))))
    rec: dict = {"dns": {"A_bar_band_final": c1_dns / math.sqrt(eps), "profile_amplitude_final":
                         float(np.abs(last["profile"] - ds["scene"]["nu0"]).max()),
                         "x_variance_normalised": {f"{t:g}": float(np.interp(t, ser["tau"], ser["xvar_mean"])
                                                                   / ser["xvar_mean"][0]) for t in
                                                   (0.05, 0.1, 0.2, 0.3, 0.5)}}}  # fmt: skip
    for closure, model in (("adiabatic", "cubic"), ("hybrid-H1-H3", "cubic"), ("hybrid-H1-H3", "quintic"),
                           ("constant-zero", "cubic")):  # fmt: skip
        key = f"{closure}/{model}"
        try:
            doc, info = band_tdgl_scene(tmp, closure, model)
            s, snap = run_tdgl(doc, [], tmp / f"band-{closure}-{model}")
        except Exception as exc:
            rec[key] = {"error": f"{type(exc).__name__}: {exc}".splitlines()[0]}
            log(f"  band TDGL {key}: {rec[key]['error']}")
            continue
        X = [(e["tau"], x_variance(tdgl_density(e["A"], e["zeta"], eps, info["q_c"]))) for e in snap]
        x0 = X[0][1]
        final = snap[-1]
        Ab = float(np.abs(final["A"]).mean())
        c = s["coefficients"]
        sat = None
        if model == "cubic" and c["beta_bar"] < 0 < c["sigma_c"]:
            sat = math.sqrt(-c["sigma_c"] / c["beta_bar"])
        elif model == "quintic" and c.get("gamma_bar") and c["gamma_bar"] < 0:
            b, g, sg = c["beta_bar"], c["gamma_bar"], c["sigma_c"]
            sat = math.sqrt((-b - math.sqrt(b * b - 4 * g * sg)) / (2 * g))
        rec[key] = {"status": s["status"], "coefficients": {k: c.get(k) for k in ("sigma_c", "D", "beta_bar",
                    "gamma_bar")}, "closure": _closure_record(s), **info,
                    "A_bar_final_mean": Ab, "A_bar_saturated_uniform": sat,
                    "band_amplitude_error_vs_dns": Ab / rec["dns"]["A_bar_band_final"] - 1.0,
                    "x_variance_normalised": {f"{t:g}": float(np.interp(t, [x[0] for x in X], [x[1] for x in X]) / x0)
                                              for t in (0.05, 0.1, 0.2, 0.3, 0.5)}}  # fmt: skip
        log(f"  band TDGL {key}: A-bar {Ab:.4f} (DNS {rec['dns']['A_bar_band_final']:.4f}, uniform saturation "
            f"{sat}); x-variance/initial at 0.2: {rec[key]['x_variance_normalised']['0.2']:.3g} (DNS "
            f"{rec['dns']['x_variance_normalised']['0.2']:.3g})")  # fmt: skip
    return rec


def figure(res: dict, path: Path) -> Path:
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.2), layout="constrained")
    for ax, name in zip(axes[:2], SCENES, strict=True):
        r = res[name]
        t = np.array(XVAR_GRID)
        ax.semilogy(t, [r["dns"]["x_variance_normalised"][f"{x:g}"] for x in t], "k-", lw=2, label="DNS, Eqs. (1)-(6)")
        if "linear_sheared_modes" in r:
            lx = np.array([r["linear_sheared_modes"]["x_variance_normalised"][f"{x:g}"] for x in t])
            ax.semilogy(t[lx > 0], lx[lx > 0], "k:", lw=1.2, label="linear sheared modes (exact per mode)")
            ax.axhline(r["dns"]["round_off_floor_normalised"], color="0.7", lw=0.8,
                       label="bound of the DNS round-off ($10^{-31}$ absolute)")  # fmt: skip
        for i, closure in enumerate(CLOSURES):
            if "x_variance_normalised" in r.get(closure, {}):
                ax.semilogy(t, [r[closure]["x_variance_normalised"][f"{x:g}"] for x in t], "--", color=f"C{i}",
                            label=f"TDGL, closure {closure}")  # fmt: skip
        ax.set_ylim(1e-30, 10)
        ax.set_xlabel(r"$\tau$")
        ax.set_ylabel(r"$x$-variance of $\nu$ / its initial value")
        ax.set_title(f"{name}: $x$-variance, DNS against the TDGL", fontsize=11)
        ax.legend(fontsize=9)
    ax = axes[2]
    b = res.get("band", {})
    ts = (0.05, 0.1, 0.2, 0.3, 0.5)
    if b:
        ax.semilogy(ts, [b["dns"]["x_variance_normalised"][f"{x:g}"] for x in ts], "k-o", lw=2, label="DNS")
        for i, (key, r) in enumerate(k for k in b.items() if k[0] != "dns"):
            if "x_variance_normalised" in r:
                ax.semilogy(ts, [r["x_variance_normalised"][f"{x:g}"] for x in ts], "--s", color=f"C{i}",
                            label=f"TDGL {key}")  # fmt: skip
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel(r"$x$-variance of $\nu$ / its initial value")
    ax.set_title(f"{BAND}: band plus x-disturbances", fontsize=11)
    ax.legend(fontsize=8)
    with open(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=100)
    plt.close(fig)
    return path


def main() -> int:
    t0 = time.perf_counter()
    res: dict = {"format": "shearband-study-dns2d-tdgl/1", "mapping": "nu - nu0 = 2 eps^(1/2) Re(A-bar e^{i q_c zeta});"
                 " A = eps^(1/2) A-bar is the density amplitude of the critical mode (r[0] = 1)"}  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        print("paper scenes:")
        for name in SCENES:
            res[name] = compare_paper(name, Path(tmp))
        print("band:")
        res["band"] = compare_band(Path(tmp))
    res["figures"] = [str(figure(res, RESULTS / "dns2d_tdgl.png").relative_to(ROOT))]
    res["wall_time_s"] = time.perf_counter() - t0
    write_json(RESULTS / "dns2d_tdgl.json", res, "shearband.studies.dns2d_tdgl", INPUTS)
    print(f"wrote {RESULTS / 'dns2d_tdgl.json'} ({res['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
