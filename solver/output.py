"""Run outputs: runs/<scene>/summary.json, one .npz per snapshot, and the figures (figures.py).

summary.json (format "shearband-run/1"):
    scene        name, path, title, model, dim, nu0, theta0, eps, grid, time and initial settings
    overrides    the --set KEY=VALUE pairs applied, as given
    coefficients sigma_c, D, beta_bar, gamma_bar, eps, D1_D2 (a description of D1(tau), D2(tau)), sources
    stability    the linear RK4 bound (stepper.StabilityReport.as_dict) and whether --force was used
    kernel       module and variant that ran
    git_commit   HEAD of the source tree (with "-dirty" if it has local changes), or null
    status       running | steady | tau_end | blown-up
    steps, tau_final, wall_time_s (stepping only), started, finished (UTC ISO 8601)
    steady       criterion, tolerance, reached, tau, last ratio
    snapshots    [{"tau", "mean_abs", "max_abs", "step", "kind", "file"}], kind = initial | requested | final;
                 includes tau = 0 and every requested time reached
    not_reached  requested snapshot times beyond where the run stopped
    notes        plain-language remarks (e.g. the derived sigma_c against the paper's claim)
    model_reduction  the 2D -> 1D switch (solver/runner.py): criterion, switch_tol, enabled, switched, and
                 where it switched: tau, step, xi_variation, xi_coupling_bound, a_scale, variant_after

snapshot files fields/snap_<k>.npz: A (complex128, shape (n_xi, n_zeta), A[i, j] at xi = -1 + i h,
zeta = -1 + j h), tau, step, xi, zeta, meta (the JSON of scene name, model, coefficients, h).
Everything is rewritten after each snapshot, so a run that stops keeps what it had written.
"""

from __future__ import annotations

import datetime as _dt
import json
import subprocess
from pathlib import Path

import numpy as np

FORMAT = "shearband-run/1"
SOURCE_ROOT = Path(__file__).resolve().parent.parent


def git_commit(root: Path = SOURCE_ROOT) -> str | None:
    """HEAD of the source tree, '-dirty' appended when tracked files differ; None outside git."""
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("-dirty" if dirty else "")


def now() -> str:
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()


def _clean(x):
    """JSON-safe: floats that are not finite become strings."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return str(x)
    return x


class RunWriter:
    """Writes a run directory incrementally."""

    def __init__(self, out: Path, summary: dict):
        self.out = Path(out)
        (self.out / "fields").mkdir(parents=True, exist_ok=True)
        for old in (self.out / "fields").glob("snap_*.npz"):
            old.unlink()
        summary["format"] = FORMAT
        summary["snapshots"] = []
        self.summary = summary  # the caller keeps updating this dict; write_summary() writes it
        self.write_summary()

    def write_summary(self) -> Path:
        path = self.out / "summary.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(_clean(self.summary), indent=1) + "\n")
        tmp.replace(path)
        return path

    def snapshot(self, A: np.ndarray, tau: float, step: int, kind: str, meta: dict, requested: float | None = None):
        k = len(self.summary["snapshots"])
        name = f"fields/snap_{k:02d}.npz"
        n_xi, n_z = A.shape
        z = -1.0 + 2.0 * np.arange(n_z) / n_z
        xi = -1.0 + 2.0 * np.arange(n_xi) / n_z if n_xi > 1 else np.zeros(1)
        np.savez(
            self.out / name,
            A=A,
            tau=tau,
            step=step,
            xi=xi,
            zeta=z,
            meta=json.dumps(_clean({**meta, "kind": kind, "requested_tau": requested})),
        )
        absA = np.abs(A)
        entry = {
            "tau": float(tau),
            "mean_abs": float(absA.mean()),
            "max_abs": float(absA.max()),
            "step": int(step),
            "kind": kind,
            "file": name,
        }
        if requested is not None:
            entry["requested_tau"] = float(requested)
        self.summary["snapshots"].append(entry)
        self.write_summary()


def read_summary(run_dir: Path) -> dict:
    return json.loads((Path(run_dir) / "summary.json").read_text())


def read_snapshot(run_dir: Path, entry: dict) -> dict:
    with np.load(Path(run_dir) / entry["file"]) as z:
        return {
            "A": z["A"],
            "tau": float(z["tau"]),
            "xi": z["xi"],
            "zeta": z["zeta"],
            "meta": json.loads(str(z["meta"])),
        }
