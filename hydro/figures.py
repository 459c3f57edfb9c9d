"""Figures of a DNS run, from its output files only (summary.json, fields/*.h5, series.h5), matplotlib Agg.

fig_maps.png       nu - nu0 in the lab frame at up to MAX_MAPS snapshot times (figures.times, else the requested
                   snapshots, else the initial and final fields), against (xi, zeta) = eps (x, y)
fig_profiles.png   the x-averaged density <nu>_x - nu0 against zeta at those times
fig_xvariance.png  the x-variance <(nu - <nu>_x)^2>_x (mean and max over y) against tau, log scale
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import ticker

from shearband.rundir import figstyle
from shearband.rundir.figstyle import TITLE_PT, plt, sci
from shearband.rundir.figstyle import save as _save

from .output import read_series, read_snapshot, read_summary

MARKERS = ("s", "o", "^", "D", "v", "P")


def title(summary: dict, what: str) -> str:
    """Scene, nu0, eps, box, grid, step and overrides, under ``what``."""
    sc, md = summary["scene"], summary["model"]
    t = f"{sc['name']}: {what}\nDNS of Eqs. (1)-(6), $\\nu_0 = {sc['nu0']:g}$, $\\theta_0 = {md['theta0']:.4g}$, "
    t += f"$\\epsilon = {sc['eps']:g}$, $L_x \\times L_y = {md['Lx']:.4g} \\times {md['Ly']:.4g}$, "
    t += f"{md['Nx']} $\\times$ {md['Ny']}, $dt = {md['h0']:.3g}$"
    ov = summary.get("overrides") or {}
    if ov:
        t += "\noverrides: " + ", ".join(f"{k}={v}" for k, v in sorted(ov.items()))
    if summary.get("status") == "blown-up":
        t += "  [BLOWN UP]"
    return t


def map_entries(summary: dict) -> list[dict]:
    """The snapshots the maps show: the figure times, else the requested times, else the first and the last."""

    def default(snaps: list[dict]) -> list[dict]:
        requested = [e for e in snaps if e["kind"] == "requested"]
        first, later = [e for e in snaps if e["kind"] == "initial"], [e for e in snaps if e["kind"] != "initial"]
        return requested or first + later[-1:]

    return figstyle.map_entries(summary, default)


def maps(s: dict, run_dir: Path, entries: list[dict], data: list[dict]) -> Path:
    k = len(data)
    fig, axes = plt.subplots(1, k, figsize=(4.4 * k + 0.8, 5.0), squeeze=False, layout="constrained")
    nu0 = s["scene"]["nu0"]
    for ax, d, e in zip(axes[0], data, entries, strict=True):
        xi, zeta = d["xi"], d["zeta"]
        dx, dz = xi[1] - xi[0], zeta[1] - zeta[0]
        ext = [xi[0], xi[-1] + dx, zeta[0], zeta[-1] + dz]
        im = ax.imshow(d["nu"] - nu0, origin="lower", extent=ext, cmap="RdBu_r", aspect="auto")
        lim = float(np.abs(d["nu"] - nu0).max()) or 1.0
        im.set_clim(-lim, lim)
        ax.set_xlabel(r"$\xi = \epsilon x$")
        ax.set_ylabel(r"$\zeta = \epsilon y$")
        ax.set_title(f"$\\tau = {e['tau']:.4g}$")
        cb = fig.colorbar(im, ax=ax, shrink=0.8, format=ticker.FuncFormatter(sci))
        cb.set_label(r"$\nu - \nu_0$")
    fig.suptitle(title(s, r"density $\nu - \nu_0$, lab frame"), fontsize=TITLE_PT)
    return _save(fig, run_dir / "fig_maps.png")


def profiles(s: dict, run_dir: Path, entries: list[dict], data: list[dict]) -> Path:
    fig, ax = plt.subplots(figsize=(7.4, 5.6), layout="constrained")
    nu0 = s["scene"]["nu0"]
    curves = [d["profile"] - nu0 for d in data]
    peaks = [float(np.abs(c).max()) for c in curves]
    if peaks and min(peaks) > 0 and max(peaks) / min(peaks) > 100:
        ax.set_yscale("symlog", linthresh=min(peaks) / 10)
    else:
        ax.yaxis.set_major_formatter(ticker.FuncFormatter(sci))
    for i, (d, e, c) in enumerate(zip(data, entries, curves, strict=True)):
        ax.plot(d["zeta"], c, marker=MARKERS[i % len(MARKERS)], mfc="none", ms=4, lw=0.8,
                label=f"$\\tau = {e['tau']:.4g}$")  # fmt: skip
    ax.set_xlabel(r"$\zeta = \epsilon y$")
    ax.set_ylabel(r"$\langle \nu \rangle_x - \nu_0$")
    ax.legend()
    ax.set_title(title(s, r"$x$-averaged density"))
    return _save(fig, run_dir / "fig_profiles.png")


def xvariance(s: dict, run_dir: Path) -> Path:
    ser = read_series(run_dir)
    fig, ax = plt.subplots(figsize=(7.4, 5.2), layout="constrained")
    curves = (("xvar_max", r"$\max_y \langle (\nu - \langle\nu\rangle_x)^2 \rangle_x$", "-"),
              ("xvar_mean", r"$\langle (\nu - \langle\nu\rangle_x)^2 \rangle_{x,y}$", "--"))  # fmt: skip
    for key, label, style in curves:
        y = ser[key]
        ok = y > 0
        ax.plot(ser["tau"][ok], y[ok], style, lw=1.2, label=label)
    amp = ser["profile_amp"] ** 2
    ok = amp > 0
    ax.plot(ser["tau"][ok], amp[ok], ":", lw=1.2, label=r"$\max_y (\langle \nu \rangle_x - \nu_0)^2$")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\tau = \epsilon^2 t$")
    ax.set_ylabel(r"$x$-variance of $\nu$")
    figstyle.mark_snapshots(ax, s)
    ax.legend()
    ax.set_title(title(s, r"$x$-variance of the density against time"))
    return _save(fig, run_dir / "fig_xvariance.png")


def make_all(run_dir: Path) -> list[Path]:
    """Write the three figures of a run directory; returns their paths."""
    run_dir = Path(run_dir)
    s = read_summary(run_dir)
    entries = map_entries(s)
    data = [read_snapshot(run_dir, e) for e in entries]
    return [maps(s, run_dir, entries, data), profiles(s, run_dir, entries, data), xvariance(s, run_dir)]
