"""Figures of a run, from its output files only (summary.json and fields/*.npz), matplotlib Agg.

fig1_maps.png      |A(xi, zeta)| at the requested snapshot times (the paper's Fig. 1)
fig2_profiles.png  the xi-average of |A| against zeta at those times (Fig. 2)
fig3_steady.png    the final (steady, or at the tau cap) xi-averaged |A| against zeta (Fig. 3)

`compare_steady(run_dirs, png)` overlays the final profiles of several runs, as the paper's Fig. 3
does for nu0 = 0.20 and 0.26. Titles name the scene, the equation, nu0 and every override.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .output import read_snapshot, read_summary  # noqa: E402

MARKERS = ("s", "o", "^", "D", "v", "P")


def _title(summary: dict, what: str) -> str:
    sc = summary["scene"]
    t = f"{sc['name']}: {what}  (Eq. {sc['equation']}, nu0 = {sc['nu0']:g}, "
    t += f"{sc['grid']['n']} pts, dtau = {sc['time']['dtau']:g})"
    ov = summary.get("overrides") or {}
    if ov:
        t += "\noverrides: " + ", ".join(f"{k}={v}" for k, v in sorted(ov.items()))
    c = summary["coefficients"]
    t += f"\nsigma_c = {c['sigma_c']:.4g}, D = {c['D']:.4g}, beta_bar = {c['beta_bar']:.4g}"
    if sc["model"] == "quintic":
        t += f", gamma_bar = {c['gamma_bar']:.4g}, eps = {c['eps']:g}"
    if summary.get("status") == "blown-up":
        t += "  [BLOWN UP]"
    if c.get("forced_past") or summary.get("stability", {}).get("forced"):
        t += "  [--force]"
    return t


def _scale(ax, profiles: list[np.ndarray]) -> None:
    """Log scale when the curves span more than two decades (decaying runs), linear otherwise."""
    peaks = [float(p.max()) for p in profiles if p.size]
    if peaks and min(peaks) > 0 and max(peaks) / min(peaks) > 100:
        ax.set_yscale("log")


def _profile(A: np.ndarray) -> np.ndarray:
    return np.abs(A).mean(axis=0)


def make_all(run_dir: Path) -> list[Path]:
    """Write the three figures of a run directory; returns their paths."""
    run_dir = Path(run_dir)
    s = read_summary(run_dir)
    snaps = s["snapshots"]
    req = [e for e in snaps if e["kind"] == "requested"] or [e for e in snaps if e["kind"] == "initial"]
    data = [read_snapshot(run_dir, e) for e in req]
    paths = []

    k = len(data)
    fig, axes = plt.subplots(1, k, figsize=(4.2 * k + 0.8, 4.6), squeeze=False)
    for ax, d, e in zip(axes[0], data, req, strict=True):
        A = np.abs(d["A"])
        ext = [-1, 1, -1, 1]
        im = ax.imshow(A.T, origin="lower", extent=ext, aspect="auto" if A.shape[0] == 1 else "equal", cmap="viridis")
        ax.set_xlabel("xi")
        ax.set_ylabel("zeta")
        ax.set_title(f"|A| at tau = {e['tau']:.4g}")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle(_title(s, "|A| maps"), fontsize=8)
    fig.tight_layout()
    paths.append(run_dir / "fig1_maps.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    _scale(ax, [_profile(d["A"]) for d in data])
    for i, (d, e) in enumerate(zip(data, req, strict=True)):
        ax.plot(d["zeta"], _profile(d["A"]), marker=MARKERS[i % len(MARKERS)], mfc="none", ms=4, lw=0.8,
                label=f"tau = {e['tau']:.4g}")  # fmt: skip
    ax.set_xlabel("zeta")
    ax.set_ylabel("<|A|>_xi")
    ax.legend()
    ax.set_title(_title(s, "xi-averaged |A|"), fontsize=7)
    fig.tight_layout()
    paths.append(run_dir / "fig2_profiles.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    final = [e for e in snaps if e["kind"] == "final"] or snaps[-1:]
    d = read_snapshot(run_dir, final[-1])
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    steady = s.get("steady", {}).get("reached")
    lab = f"tau = {d['tau']:.4g} ({'steady' if steady else s.get('status', '')})"
    ax.plot(d["zeta"], _profile(d["A"]), "o-", ms=3, lw=0.8, label=lab)
    ax.set_xlabel("zeta")
    ax.set_ylabel("<|A|>_xi")
    ax.legend()
    ax.set_title(_title(s, "steady amplitude" if steady else "final amplitude (not steady)"), fontsize=7)
    fig.tight_layout()
    paths.append(run_dir / "fig3_steady.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths


def compare_steady(run_dirs: Sequence[Path], png: Path) -> Path:
    """Final xi-averaged |A| of several runs on one plot (the paper's Fig. 3 shows nu0 = 0.20 and 0.26)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for i, r in enumerate(run_dirs):
        s = read_summary(Path(r))
        e = [x for x in s["snapshots"] if x["kind"] == "final"][-1]
        d = read_snapshot(Path(r), e)
        ov = s.get("overrides") or {}
        lab = f"{s['scene']['name']} (nu0 = {s['scene']['nu0']:g}, tau = {e['tau']:.3g}{', overrides' if ov else ''})"
        ax.plot(d["zeta"], _profile(d["A"]), marker="o", mfc="none" if i == 0 else None, ms=3, lw=0.8, label=lab)
    ax.set_xlabel("zeta")
    ax.set_ylabel("<|A|>_xi")
    ax.legend(fontsize=7)
    ax.set_title("steady amplitudes", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return Path(png)
