"""What every figure of the project shares: matplotlib Agg, readable sizes, numbers in mathtext, whole files."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import atomic  # noqa: E402

TITLE_PT = 11
MAX_MAPS = 4
"""A figure of maps shows at most this many snapshots."""
plt.rcParams.update({"font.size": 10, "axes.titlesize": TITLE_PT, "axes.labelsize": 11})


def sci(x: float, _pos: object = None) -> str:
    """x in mathtext, 2 significant digits in scientific notation outside [1e-2, 1e3): $3.1\\times10^{-5}$."""
    if x == 0 or not math.isfinite(x):
        return "$0$" if x == 0 else f"${x}$"
    e = math.floor(math.log10(abs(x)))
    if -2 <= e <= 2:
        return f"${x:.3g}$"
    return f"${x / 10**e:.2g}\\times10^{{{e}}}$"


def number(x: float) -> str:
    """A number inside mathtext: 4 significant digits, powers of ten as x 10^n."""
    e = math.floor(math.log10(abs(x))) if x else 0
    return f"{x:.4g}" if -3 <= e <= 3 else f"{x / 10**e:.4g}\\times10^{{{e}}}"


def decade(peak: float) -> int:
    """The power of ten a quantity of this size is shown in (0 when it reads well as it is)."""
    if not (peak > 0 and math.isfinite(peak)):
        return 0
    e = math.floor(math.log10(peak))
    return 0 if -2 <= e <= 2 else e


def scaled_label(label: str, e: int) -> str:
    """`label` with its unit of 10^e when e != 0, e.g. '$|A|$ ($\\times 10^{-19}$)'."""
    return label if e == 0 else f"{label} ($\\times 10^{{{e}}}$)"


def save(fig: plt.Figure, path: Path, dpi: int = 110) -> Path:
    """The figure as a PNG, written whole; the figure is closed."""
    with atomic.replacing(Path(path)) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    plt.close(fig)
    return Path(path)


def mark_snapshots(ax: plt.Axes, summary: dict) -> None:
    """Faint vertical lines at the requested snapshot times of a run, behind the curves."""
    for e in summary["snapshots"]:
        if e["kind"] == "requested":
            ax.axvline(e["tau"], color="0.8", lw=0.8, zorder=-1)


def map_entries(summary: dict, default: Callable[[list[dict]], list[dict]]) -> list[dict]:
    """The snapshots a figure of maps shows, in time order: those at the scene's figure times, else default(all);
    at most MAX_MAPS, evenly spread."""
    snaps = summary["snapshots"]
    wanted = summary["scene"].get("figure_times") or []
    chosen = [e for e in snaps if e.get("requested_tau") in wanted] if wanted else default(snaps)
    if len(chosen) > MAX_MAPS:
        idx = np.unique(np.linspace(0, len(chosen) - 1, MAX_MAPS).round().astype(int))
        chosen = [chosen[i] for i in idx]
    return sorted(chosen, key=lambda e: e["tau"])
