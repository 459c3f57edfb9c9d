"""Figures of a run, from its output files only (summary.json, fields/*.h5, series.h5), matplotlib Agg.

fig_maps.png       |A(xi, zeta)| at up to MAX_MAPS times (the paper's Fig. 1): figures.times if the scene
                   lists them, else where max|A| reached 10 %, 50 %, 90 % of the saturated amplitude and the
                   final field (a growing run), else the requested snapshots (a decaying run); a 1D run
                   shows |A|(zeta, tau) over its snapshots instead
fig_profiles.png   the xi-average of |A| against zeta at those times (Fig. 2)
fig_final.png      the final xi-averaged |A| against zeta, titled steady only for finished-steady (Fig. 3)
fig_amplitude.png  max|A| and mean|A| against tau, log scale

`compare_final(run_dirs, png)` overlays the final profiles of several runs, as the paper's Fig. 3 does
for nu0 = 0.20 and 0.26. Titles name the scene, the equation, nu0, the grid and every override.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib import ticker

from shearband.rundir import figstyle
from shearband.rundir.figstyle import TITLE_PT, decade, plt, scaled_label, sci
from shearband.rundir.figstyle import number as _m
from shearband.rundir.figstyle import save as _save

from .output import SERIES, read_series, read_snapshot, read_summary

MARKERS = ("s", "o", "^", "D", "v", "P")


def amplitude_symbol(summary: dict) -> str:
    """The paper's symbol: |A-bar_1| for Eq. (16), |A-check| for Eq. (17)."""
    # mathtext draws \check beside its base, so the caron comes as the precomposed letter
    return r"|\bar{A}_1|" if summary["scene"]["model"] == "cubic" else "|\\mathit{\u01cd}|"


def _title(summary: dict, what: str) -> str:
    sc = summary["scene"]
    n = sc["grid"]["n"]
    grid = f"{n} $\\times$ {n}" if sc["dim"] == 2 else f"1D, {n} points"
    t = f"{sc['name']}: {what}\nEq. {sc['equation']}, $\\nu_0 = {sc['nu0']:g}$, {grid}, "
    t += f"{summary['method']['name']} method, $d\\tau = {sc['time']['dtau']:g}$"
    c = summary["coefficients"]
    t += f"\n$\\sigma_c = {_m(c['sigma_c'])}$, $\\bar D = {_m(c['D'])}$, $\\bar\\beta = {_m(c['beta_bar'])}$"
    if sc["model"] == "quintic":
        t += f", $\\bar\\gamma = {_m(c['gamma_bar'])}$"
    ov = summary.get("overrides") or {}
    if ov:
        t += "\noverrides: " + ", ".join(f"{k}={v}" for k, v in sorted(ov.items()))
    flags = [f for f, on in (("BLOWN UP", summary.get("status") == "blown-up"),
                             ("--force", bool(summary.get("forced_past")))) if on]  # fmt: skip
    return t + (f"  [{', '.join(flags)}]" if flags else "")


def _profile(A: np.ndarray) -> np.ndarray:
    return np.abs(A).mean(axis=0)


def map_entries(summary: dict) -> list[dict]:
    """The snapshots the maps show: the figure times, else the growth levels and the final state, else the
    requested times, else the initial field."""

    def default(snaps: list[dict]) -> list[dict]:
        if any(e["kind"] == "figure" for e in snaps):
            return [e for e in snaps if e["kind"] == "figure"] + [e for e in snaps if e["kind"] == "final"][-1:]
        return [e for e in snaps if e["kind"] == "requested"] or [e for e in snaps if e["kind"] == "initial"]

    return figstyle.map_entries(summary, default)


def _space_time(s: dict, run_dir: Path) -> Path:
    """A 1D run: |A|(zeta, tau) over every snapshot, one panel."""
    sym = amplitude_symbol(s)
    snaps = sorted(s["snapshots"], key=lambda e: e["tau"])
    data = [read_snapshot(run_dir, e) for e in snaps]
    taus = np.array([e["tau"] for e in snaps])
    field = np.array([np.abs(d["A"][0]) for d in data]).T
    k = decade(float(field.max()))
    fig, ax = plt.subplots(figsize=(8.0, 4.8), layout="constrained")
    im = ax.pcolormesh(taus, data[0]["zeta"], field / 10.0**k, shading="nearest", cmap="viridis")
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel(r"$\zeta$")
    cb = fig.colorbar(im, ax=ax, format=ticker.ScalarFormatter(useOffset=False))
    cb.set_label(scaled_label(f"${sym}$", k))
    ax.set_title(_title(s, f"${sym}(\\zeta, \\tau)$ at the {len(snaps)} snapshots"))
    return _save(fig, run_dir / "fig_maps.png")


def _maps(s: dict, run_dir: Path, entries: list[dict], data: list[dict]) -> Path:
    if s["scene"]["dim"] == 1:
        return _space_time(s, run_dir)
    sym = amplitude_symbol(s)
    k = len(data)
    fig, axes = plt.subplots(1, k, figsize=(4.5 * k + 0.6, 4.9), squeeze=False, layout="constrained")
    ext = s["scene"]["grid"]["extent"] / 2
    for ax, d, e in zip(axes[0], data, entries, strict=True):
        A = np.abs(d["A"])
        k = decade(float(A.max()))
        im = ax.imshow(A.T / 10.0**k, origin="lower", extent=[-ext, ext, -ext, ext], cmap="viridis",
                       aspect="auto" if A.shape[0] == 1 else "equal")  # fmt: skip
        ax.set_xlabel(r"$\xi$")
        ax.set_ylabel(r"$\zeta$")
        ax.set_title(f"$\\tau = {e['tau']:.4g}$")
        cb = fig.colorbar(im, ax=ax, shrink=0.8, format=ticker.ScalarFormatter(useOffset=False))
        cb.set_label(scaled_label(f"${sym}$", k))
    fig.suptitle(_title(s, f"${sym}(\\xi, \\zeta)$"), fontsize=TITLE_PT)
    return _save(fig, run_dir / "fig_maps.png")


def _profiles(s: dict, run_dir: Path, entries: list[dict], data: list[dict]) -> Path:
    sym = amplitude_symbol(s)
    fig, ax = plt.subplots(figsize=(7.2, 5.6), layout="constrained")
    curves = [_profile(d["A"]) for d in data]
    peaks = [float(p.max()) for p in curves if p.size]
    log = bool(peaks and min(peaks) > 0 and max(peaks) / min(peaks) > 100)
    k = 0 if log else decade(max(peaks, default=0.0))
    if log:
        ax.set_yscale("log")
    else:
        ax.yaxis.set_major_formatter(ticker.ScalarFormatter(useOffset=False))
    for i, (d, e, prof) in enumerate(zip(data, entries, curves, strict=True)):
        ax.plot(d["zeta"], prof / 10.0**k, marker=MARKERS[i % len(MARKERS)], mfc="none", ms=4, lw=0.8,
                label=f"$\\tau = {e['tau']:.4g}$")  # fmt: skip
    ax.set_xlabel(r"$\zeta$")
    ax.set_ylabel(scaled_label(f"$\\langle {sym} \\rangle_\\xi$", k))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    ax.set_title(_title(s, f"$\\xi$-averaged ${sym}$"))
    return _save(fig, run_dir / "fig_profiles.png")


def _final(s: dict, run_dir: Path) -> Path:
    sym = amplitude_symbol(s)
    final = [e for e in s["snapshots"] if e["kind"] in ("final", "interrupted")] or s["snapshots"][-1:]
    d = read_snapshot(run_dir, final[-1])
    prof = _profile(d["A"])
    status = s.get("status", "")
    what = {"finished-steady": "steady amplitude", "decayed": f"decayed to $A = 0$ (max ${sym}$ = {sci(prof.max())})",
            "tau-end": "final amplitude at the $\\tau$ cap (not steady)"}.get(status, f"final amplitude ({status})")
    fig, ax = plt.subplots(figsize=(7.2, 5.6), layout="constrained")
    k = decade(float(prof.max()))
    ax.plot(d["zeta"], prof / 10.0**k, "o-", ms=3, lw=0.8, label=f"$\\tau = {d['tau']:.4g}$ ({status})")
    ax.yaxis.set_major_formatter(ticker.ScalarFormatter(useOffset=False))
    ax.set_xlabel(r"$\zeta$")
    ax.set_ylabel(scaled_label(f"$\\langle {sym} \\rangle_\\xi$", k))
    ax.legend()
    ax.set_title(_title(s, what))
    return _save(fig, run_dir / "fig_final.png")


def _amplitude(s: dict, run_dir: Path) -> Path:
    sym = amplitude_symbol(s)
    ser = read_series(run_dir / SERIES)
    fig, ax = plt.subplots(figsize=(7.2, 5.0), layout="constrained")
    for key, label, style in (("max_abs", f"max ${sym}$", "-"), ("mean_abs", f"mean ${sym}$", "--")):
        y = ser[key]
        ok = y > 0
        ax.plot(ser["tau"][ok], y[ok], style, lw=1.2, label=label)
    ax.set_yscale("log")
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel(f"${sym}$")
    figstyle.mark_snapshots(ax, s)
    ax.legend()
    ax.set_title(_title(s, "amplitude against time"))
    return _save(fig, run_dir / "fig_amplitude.png")


def make_all(run_dir: Path) -> list[Path]:
    """Write the four figures of a run directory; returns their paths."""
    run_dir = Path(run_dir)
    s = read_summary(run_dir)
    entries = map_entries(s)
    data = [read_snapshot(run_dir, e) for e in entries]
    return [_maps(s, run_dir, entries, data), _profiles(s, run_dir, entries, data), _final(s, run_dir),
            _amplitude(s, run_dir)]  # fmt: skip


def compare_final(run_dirs: Sequence[Path], png: Path) -> Path:
    """Final xi-averaged |A| of several runs on one plot (the paper's Fig. 3 shows nu0 = 0.20 and 0.26)."""
    fig, ax = plt.subplots(figsize=(7.2, 5.6), layout="constrained")
    for i, r in enumerate(run_dirs):
        s = read_summary(Path(r))
        e = [x for x in s["snapshots"] if x["kind"] == "final"][-1]
        d = read_snapshot(Path(r), e)
        ov = ", overrides" if s.get("overrides") else ""
        lab = f"{s['scene']['name']} ($\\nu_0 = {s['scene']['nu0']:g}$, $\\tau = {e['tau']:.3g}${ov})"
        ax.plot(d["zeta"], _profile(d["A"]), marker="o", mfc="none" if i == 0 else None, ms=3, lw=0.8, label=lab)
    ax.set_xlabel(r"$\zeta$")
    ax.set_ylabel(r"$\langle |A| \rangle_\xi$")
    ax.legend(fontsize=9)
    ax.set_title("final amplitudes")
    return _save(fig, Path(png))
