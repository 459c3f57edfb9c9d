"""Regime map of the layering TDGL over (nu0, theta0): which amplitude equation, if any, can saturate.

For eps = 0.01 and two boxes, (a) the paper's box L = 2/eps (zeta in [-1, 1), q_c = n pi) and (b) the
critical box L_c(nu0, theta0) (the longest harmonic marginal, sigma_c = 0), the run-time coefficients of
solver/landau.py classify every point:

    no steady state   no e in (0, 1) balances the shear heating (theta0 too small for eps)
    unresolved        the box's critical harmonic fails the long-wave ordering test (landau.ORDERING_FACTOR)
    no L_c            (b) nu0 at or below the long-wave onset: no box is unstable
    supercritical     c3 < 0: the cubic Eq. (11)/(16) saturates
    quintic           c3 > 0, c5 < 0: subcritical, the quintic Eq. (12)/(17) saturates
    neither           c3 > 0, c5 > 0

plus whether the homogeneous state is unstable (sigma_c > 0, box (a)) and whether gap_ok holds. The
boundaries are roots (false position on the run-time functions, bracketed by the grid), each classified
as a zero or a pole (a resonance m sigma_c = slaved rate, where the coefficient changes sign through
infinity). The assumption that matters: c3, c5 are the eps -> 0 coefficients at fixed theta0 and q_c,
so by the invariance theta -> s^2 theta, v -> s v, t -> t/s, eps -> s eps of Eqs. (1)-(6) their signs
depend on (nu0, q_c theta0^(1/2)) only: box (b) has theta0-independent signs, box (a) signs set by
pi theta0^(1/2); only the steady-state and ordering limits depend on eps / theta0^(1/2).

`python -m shearband.studies.regimes` writes generated/regimes.json and generated/regimes.svg.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from shearband.generated import model
from shearband.rundir.errors import ParameterError
from shearband.solver import landau

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
INPUTS = ("generated/layering.py", "generated/model.py", "solver/landau.py", "studies/regimes.py")
"""The files regimes.json and regimes.svg are computed from (their provenance digest)."""

EPS = 0.01
NU_RANGE = (0.05, 0.60)
THETA_RANGE = (1e-3, 10.0)
N_NU = 45
N_THETA = 33
"""Grid (for the picture and to bracket roots): nu0 every 0.0125, theta0 8 points per decade."""
MAP_RTOL = 1e-7
"""Relative tolerance of the map boundaries (in nu0 or theta0)."""
CROSSING_RTOL = 1e-11
"""Relative tolerance (in nu0) of the headline crossings."""
PAPER_CLAIMS = (
    ("supercritical", NU_RANGE[0], 0.245, r"$\bar\beta<0$"),
    ("quintic", 0.245, 0.275, r"$\bar\beta>0,\ \bar\gamma<0$"),
    ("neither", 0.275, NU_RANGE[1], r"$\bar\beta,\bar\gamma>0$"),
)
"""The paper's claimed regimes in nu0 (section 'Results'): beta_bar < 0 below 0.245, beta_bar > 0 and
gamma_bar < 0 in 0.245-0.275, both positive above."""
REGIMES = ("no steady state", "unresolved", "no L_c", "supercritical", "quintic", "neither")
BOXES = ("paper", "critical")


# --- points and the quantities whose zeros are the boundaries ---------------------------------------


def regime(row: dict | ParameterError) -> str:
    """The regime name of one evaluated point (a result of landau.coefficients_batch)."""
    if isinstance(row, ParameterError):
        text = str(row)
        if "balances" in text:
            return "no steady state"
        if "onset" in text:
            return "no L_c"
        return "unresolved"
    if row["c3"] < 0:
        return "supercritical"
    return "quintic" if row["c5"] < 0 else "neither"


def evaluate(box: str, nu0: Sequence[float], theta0: Sequence[float], eps: float = EPS) -> list[dict | ParameterError]:
    """landau.coefficients_batch for box 'paper' (L = 2/eps) or 'critical' (L = L_c)."""
    return landau.coefficients_batch([float(x) for x in nu0], [float(x) for x in theta0], eps=eps, box=box)


def quantity(box: str, name: str, eps: float = EPS) -> Callable[[float, float], float]:
    """f(nu0, theta0) whose sign change is a boundary: sigma_c, c3, c5, gap (gap_ratio - GAP_FACTOR), ordering.

    NaN where the point is refused.
    """

    def f(nu: float, th: float) -> float:
        if name == "ordering":
            try:
                th_, e = landau.resolve(nu, th, None, eps)
                q = landau.q_max(nu, th_) if box == "critical" else math.pi
            except ParameterError:
                return math.nan
            return float(landau.ordering_ratio(nu, th_, e, eps, eps * q)[0]) - landau.ORDERING_FACTOR
        (row,) = evaluate(box, [nu], [th], eps)
        if isinstance(row, ParameterError):
            return math.nan
        if name == "gap":
            return math.inf if row["gap_ratio"] is None else row["gap_ratio"] - landau.GAP_FACTOR
        return float(row[name])

    return f


def _false_position(f: Callable[[float], float], a: float, b: float, fa: float, fb: float, xtol: float
                    ) -> tuple[float, float, float]:
    """Illinois false position on a bracket (f(a) f(b) < 0) to width xtol; returns (root, a, b), the final bracket."""
    side = 0
    for _ in range(200):
        if abs(b - a) <= xtol:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not min(a, b) < c < max(a, b):
            c = (a + b) / 2
        fc = f(c)
        if fc == 0.0 or math.isnan(fc):
            return c, c, c
        if (fc > 0) == (fb > 0):
            b, fb = c, fc
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb /= 2
            side = 1
    return (a + b) / 2, a, b


def _refine(f: Callable[[float], float], x0: float, x1: float, v0: float, v1: float, rtol: float, log: bool
            ) -> dict[str, object] | None:
    """One sign change of f in [x0, x1] (values v0, v1): its location and kind, None if f is refused inside."""
    memo: dict[float, float] = {}

    def fx(t: float) -> float:
        if t not in memo:
            memo[t] = f(math.exp(t)) if log else f(t)
        return memo[t]

    scale = math.sqrt(abs(v0 * v1))

    def h(t: float) -> float:
        v = fx(t)
        return 0.0 if math.isinf(v) else scale * v / (scale**2 + v**2)

    a, b = (math.log(x0), math.log(x1)) if log else (x0, x1)
    memo[a], memo[b] = v0, v1
    xtol = rtol if log else rtol * max(abs(x0), abs(x1))
    root, a, b = _false_position(h, a, b, h(a), h(b), xtol)
    near = [fx(a), fx(b)]
    if any(math.isnan(v) for v in near):
        return None
    kind = "pole" if max(abs(v) for v in near) > min(abs(v0), abs(v1)) else "zero"
    return {"at": float(math.exp(root) if log else root), "kind": kind}


def roots_on_line(f: Callable[[float], float], xs: Sequence[float], values: Sequence[float], rtol: float,
                  log: bool = False) -> list[dict[str, object]]:
    """Sign changes of f between consecutive finite grid values, refined; each a 'zero' or a 'pole'.

    The root is sought of s f / (s^2 + f^2) (s: the bracket's scale), which has a simple zero both at a
    zero and at a pole of f (the coefficient changing sign through infinity at a resonance); the kind is
    told by |f| at the final bracket, small at a zero and large at a pole. ``log``: refine in log x
    (theta0 lines); the tolerance is relative in x.
    """
    out = []
    for x0, x1, v0, v1 in zip(xs, xs[1:], values, values[1:], strict=False):
        if math.isfinite(v0) and math.isfinite(v1) and (v0 > 0) != (v1 > 0):
            root = _refine(f, x0, x1, v0, v1, rtol, log)
            if root is not None:
                out.append(root)
    return out


def steady_state_limit(nu0: float, eps: float = EPS) -> float:
    """Smallest theta0 with a steady homogeneous state: the energy balance at e -> 0.

    theta0 = sqrt(2 pi) eta(nu0; 0) eps^2 / (2 nu0^2 g(nu0)); a closed form, not a root.
    """
    t = model.table1(nu0, 0.0)
    return math.sqrt(2 * math.pi) * t["eta"] * eps**2 / (2 * nu0**2 * t["g"])


def long_wave_onset(theta0: float = 1.0, q0: float = 1e-4) -> float:
    """nu0 where sigma''(0) changes sign (generated/model.slow_rate).

    Roots of sigma''(q0) and sigma''(q0/2), extrapolated in q0^2 (error O(q0^4)).
    """

    def root(q: float) -> float:
        f = lambda nu: float(np.real(model.slow_rate(nu, theta0, q)["d2sigma"]))  # noqa: E731
        r, _, _ = _false_position(f, 0.30, 0.40, f(0.30), f(0.40), 1e-15)
        return r

    a, b = root(q0), root(q0 / 2)
    return b + (b - a) / 3


# --- the map --------------------------------------------------------------------------------------


def _grid(box: str, nus: np.ndarray, ths: np.ndarray, eps: float) -> dict[str, object]:
    pts = [(nu, th) for th in ths for nu in nus]
    rows = evaluate(box, [p[0] for p in pts], [p[1] for p in pts], eps)
    shape = (len(ths), len(nus))

    def field(get: Callable[[dict], float]) -> np.ndarray:
        return np.array([get(r) if isinstance(r, dict) else math.nan for r in rows]).reshape(shape)

    return {
        "regime": np.array([REGIMES.index(regime(r)) for r in rows]).reshape(shape),
        "sigma_c": field(lambda r: r["sigma_c"]),
        "c3": field(lambda r: r["c3"]),
        "c5": field(lambda r: r["c5"]),
        "gap": field(lambda r: math.inf if r["gap_ratio"] is None else r["gap_ratio"] - landau.GAP_FACTOR),
        "gap_ok": field(lambda r: float(r["gap_ok"])),
    }


def _boundaries(box: str, grid: dict, nus: np.ndarray, ths: np.ndarray, eps: float) -> dict[str, list]:
    """Roots of sigma_c, c3, c5 (where c3 > 0) and the gap along every grid row (in nu0) and column (in theta0)."""
    names = ("c3", "c5", "gap") + (("sigma_c",) if box == "paper" else ())
    out: dict[str, list] = {n: [] for n in names}
    for name in names:
        f = quantity(box, name, eps)
        vals = np.array(grid[name], dtype=float)
        if name == "c5":
            vals = np.where(grid["c3"] > 0, vals, np.nan)
        for i, th in enumerate(ths):  # along nu0 at fixed theta0
            for r in roots_on_line(lambda x, th=th, f=f: f(x, th), nus.tolist(), vals[i].tolist(), MAP_RTOL):
                out[name].append({"nu0": r["at"], "theta0": float(th), "kind": r["kind"], "along": "nu0"})
        for j, nu in enumerate(nus):  # along theta0 at fixed nu0
            col = vals[:, j].tolist()
            for r in roots_on_line(lambda x, nu=nu, f=f: f(nu, x), ths.tolist(), col, MAP_RTOL, log=True):
                out[name].append({"nu0": float(nu), "theta0": r["at"], "kind": r["kind"], "along": "theta0"})
    ordering = quantity(box, "ordering", eps)
    out["ordering"] = []
    for nu in nus:
        vals = [ordering(nu, th) for th in ths]
        for r in roots_on_line(lambda x, nu=nu: ordering(nu, x), ths.tolist(), vals, MAP_RTOL, log=True):
            out["ordering"].append({"nu0": float(nu), "theta0": r["at"], "kind": r["kind"], "along": "theta0"})
    return out


def headline_crossings(eps: float = EPS) -> dict[str, object]:
    """The density crossings at theta0 = 1: the long-wave onset, where c3, c5 change sign in the critical box.

    Also the signs c3, c5 take in the paper's box over NU_RANGE at theta0 = 1 (one sign each: no crossing).
    """
    onset = long_wave_onset(1.0)
    out: dict[str, object] = {"long_wave_onset_nu0": onset}
    nus = np.linspace(onset + 1e-3, NU_RANGE[1], 28)
    rows = evaluate("critical", nus, np.ones_like(nus), eps)
    for name in ("c3", "c5"):
        f = quantity("critical", name, eps)
        vals = [r[name] if isinstance(r, dict) else math.nan for r in rows]
        roots = roots_on_line(lambda x, f=f: f(x, 1.0), nus.tolist(), vals, CROSSING_RTOL)
        zeros = [r["at"] for r in roots if r["kind"] == "zero"]
        out[f"{name}_sign_change_nu0"] = zeros[0] if len(zeros) == 1 else zeros
        out[f"{name}_sign_changes"] = roots
    wide = np.linspace(*NU_RANGE, 23)
    paper = evaluate("paper", wide, np.ones_like(wide), eps)
    out["paper_box_theta0_1_signs"] = {
        name: sorted({int(np.sign(r[name])) for r in paper if isinstance(r, dict)}) for name in ("c3", "c5")
    }
    return out


def critical_box_rows(onset: float, eps: float = EPS, n: int = 30) -> list[dict[str, object]]:
    """The critical box at theta0 = 1 for nu0 from just above the onset to 0.6, denser near the onset.

    nu0 = onset + (0.6 - onset) (i/n)^2, i = 1 ... n; a refused point (unresolved) says why.
    """
    nus = [round(onset + (NU_RANGE[1] - onset) * (i / n) ** 2, 6) for i in range(1, n + 1)]
    rows = evaluate("critical", nus, [1.0] * len(nus), eps)
    out = []
    for nu, r in zip(nus, rows, strict=True):
        if isinstance(r, ParameterError):
            out.append({"nu0": nu, "theta0": 1.0, "refused": str(r)})
            continue
        out.append({k: r[k] for k in ("nu0", "theta0", "L_c", "q_c", "c3", "c5", "beta_bar", "gamma_bar", "gap_ok",
                                      "slowest_slaved_rate", "ordering_ratio")})
    return out


def _round(obj: object) -> object:
    """Floats to 12 significant digits, arrays to lists: reproducible text."""
    if isinstance(obj, float):
        return float(f"{obj:.12g}") if math.isfinite(obj) else None
    if isinstance(obj, np.ndarray):
        return _round(obj.tolist())
    if isinstance(obj, dict):
        return {k: _round(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_round(v) for v in obj]
    if isinstance(obj, np.generic):
        return _round(obj.item())
    return obj


def regime_map(nus: Sequence[float] | None = None, thetas: Sequence[float] | None = None, eps: float = EPS,
               boundaries: bool = True) -> dict[str, object]:
    """The regime document: both boxes on the grid, their root-found boundaries, crossings, critical-box rows."""
    nus = np.round(np.linspace(*NU_RANGE, N_NU), 6) if nus is None else np.asarray(nus, dtype=float)
    ths = np.geomspace(*THETA_RANGE, N_THETA) if thetas is None else np.asarray(thetas, dtype=float)
    crossings = headline_crossings(eps)
    doc: dict[str, object] = {
        "conventions": {
            "eps": eps,
            "boxes": "paper: L = 2/eps (q_c = n pi); critical: L = L_c, sigma(2 pi / (eps L_c)) = 0 "
            "(m = 1, sigma_c = 0)",
            "regimes": "supercritical: c3 < 0; quintic: c3 > 0, c5 < 0; neither: c3 > 0, c5 > 0 (c3, c5: units of "
            "tau, density amplitude, eps -> 0; beta_bar = eps c3, gamma_bar = eps c5 have the same signs)",
            "gap": f"gap_ok: slaved slow modes decay >= {landau.GAP_FACTOR:g} x faster than |sigma_c|; in the "
            "critical box sigma_c = 0, so gap_ok means every slaved mode decays",
            "ordering": f"unresolved: ordering ratio < {landau.ORDERING_FACTOR:g} (solver/landau.critical_mode)",
            "boundaries": "roots (false position, relative tolerance MAP_RTOL) between grid neighbours of opposite "
            "sign, along nu0 (fixed theta0) and along theta0 (fixed nu0); kind zero or pole (resonance)",
            "paper_claims": "beta_bar < 0 for nu0 < 0.245; beta_bar > 0, gamma_bar < 0 for 0.245-0.275; neither above",
        },
        "grid": {"nu0": nus, "theta0": ths, "regimes": list(REGIMES)},
        "crossings": crossings,
        "critical_box": critical_box_rows(crossings["long_wave_onset_nu0"], eps),  # type: ignore[arg-type]
        "steady_state_theta0_min": [{"nu0": float(nu), "theta0": steady_state_limit(float(nu), eps)} for nu in nus],
    }
    for box in BOXES:
        grid = _grid(box, nus, ths, eps)
        entry: dict[str, object] = {
            "regime": grid["regime"],
            "unstable": (grid["sigma_c"] > 0) if box == "paper" else None,
            "gap_ok": grid["gap_ok"] == 1,
        }
        if boundaries:
            entry["boundaries"] = _boundaries(box, grid, nus, ths, eps)
        doc[f"{box}_box_map"] = entry
    return _round(doc)  # type: ignore[return-value]


def provenance() -> dict[str, str]:
    """Inputs and their digest, in the form of derive/emit.write_json (sha256 over name, NUL, bytes, NUL, sorted)."""
    h = hashlib.sha256()
    for name in sorted(INPUTS):
        path = ROOT / name
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return {"generator": "shearband.studies.regimes (python -m shearband.studies.regimes)",
            "inputs": " ".join(sorted(INPUTS)), "inputs_sha256": h.hexdigest()}


# --- the figure -----------------------------------------------------------------------------------

COLORS = ("#969696", "#e0e0e0", "#ffffff", "#9ecae1", "#fdae6b", "#fc9272")
"""One colour per entry of REGIMES."""


def _edges(x: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around grid points: midpoints (geometric for a log axis), half a step beyond the ends."""
    y = np.log(x) if log else x
    mid = (y[1:] + y[:-1]) / 2
    e = np.concatenate([[2 * y[0] - mid[0]], mid, [2 * y[-1] - mid[-1]]]) if len(y) > 1 else y + [-0.5, 0.5]
    return np.exp(e) if log else e


def _hatch_cells(ax: object, nus: np.ndarray, ths: np.ndarray, mask: np.ndarray) -> None:
    """Hatch the grid cells where ``mask`` holds, one rectangle per run of cells along nu0."""
    from matplotlib.patches import Rectangle

    xe, ye = _edges(nus, False), _edges(ths, True)
    for i in range(len(ths)):
        j = 0
        while j < len(nus):
            if not mask[i, j]:
                j += 1
                continue
            k = j
            while k + 1 < len(nus) and mask[i, k + 1]:
                k += 1
            ax.add_patch(Rectangle((xe[j], ye[i]), xe[k + 1] - xe[j], ye[i + 1] - ye[i], fill=False, hatch="///",
                                   lw=0, edgecolor="k"))
            j = k + 1


def figure(doc: dict, path: Path) -> None:
    """Both maps side by side, root-found boundaries on the grid's regimes, the paper's claims on top (SVG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    plt.rcParams.update({"svg.hashsalt": "shearband-regimes", "svg.fonttype": "none", "font.size": 8})
    nus, ths = np.array(doc["grid"]["nu0"]), np.array(doc["grid"]["theta0"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), sharey=True, constrained_layout=True)
    cmap = ListedColormap(COLORS)
    norm = BoundaryNorm(np.arange(len(COLORS) + 1) - 0.5, len(COLORS))
    styles = {"c3": ("k", "-", r"$c_3=0$"), "c5": ("#a63603", "--", r"$c_5=0$ ($c_3>0$)"),
              "gap": ("#31a354", ":", r"gap ratio $=3$"), "sigma_c": ("#756bb1", "-.", r"$\sigma_c=0$"),
              "ordering": ("#636363", (0, (1, 3)), "ordering limit")}
    for ax, box, title in zip(axes, BOXES, (r"(a) paper's box $L=2/\epsilon$", r"(b) critical box $L=L_c$"),
                              strict=True):
        m = doc[f"{box}_box_map"]
        ax.pcolormesh(_edges(nus, False), _edges(ths, True), np.array(m["regime"]), cmap=cmap, norm=norm,
                      shading="flat", rasterized=True)
        _hatch_cells(ax, nus, ths, np.array(m["gap_ok"], dtype=bool))
        for name, pts in m.get("boundaries", {}).items():
            color, ls, label = styles[name]
            zero = [p for p in pts if p["kind"] == "zero"]
            pole = [p for p in pts if p["kind"] == "pole"]
            if zero:
                ax.plot([p["nu0"] for p in zero], [p["theta0"] for p in zero], ls="none", marker="o", ms=2.2,
                        color=color, label=label)
            if pole:
                ax.plot([p["nu0"] for p in pole], [p["theta0"] for p in pole], ls="none", marker="x", ms=2.5,
                        color=color, label=label.replace("=0", r"\ \mathrm{pole}") if "=0" in label else label)
        ss = doc["steady_state_theta0_min"]
        ax.plot([p["nu0"] for p in ss], [p["theta0"] for p in ss], color="k", lw=0.8)
        onset = doc["crossings"]["long_wave_onset_nu0"]
        ax.axvline(onset, color="#756bb1", lw=0.8)
        ax.text(onset + 0.004, ths[0] * 1.1, "long-wave onset", rotation=90, fontsize=6, color="#756bb1", va="bottom")
        for _, lo, hi, label in PAPER_CLAIMS:  # the paper's claimed regimes, on a band at the top
            ax.axvline(lo, color="#e6550d", lw=0.6, ls="--") if lo > NU_RANGE[0] else None
            ax.text((lo + hi) / 2, ths[-1] * 1.6, label, ha="center", va="bottom", fontsize=7, color="#e6550d")
        ax.set_yscale("log")
        ax.set_xlim(*NU_RANGE)
        ax.set_ylim(ths[0] * 0.85, ths[-1] * 4)
        ax.set_xlabel(r"$\nu_0$")
        ax.set_title(title, loc="left")
    axes[0].set_ylabel(r"$\theta_0$")
    handles = [Patch(facecolor=c, edgecolor="#969696", lw=0.5, label=r) for c, r in zip(COLORS, REGIMES, strict=True)]
    handles.append(Patch(facecolor="none", edgecolor="k", hatch="///", label="gap_ok"))
    h2, l2 = axes[0].get_legend_handles_labels()
    h3, l3 = axes[1].get_legend_handles_labels()
    seen = dict(zip(l2 + l3, h2 + h3, strict=True))
    fig.legend(handles + list(seen.values()), [h.get_label() for h in handles] + list(seen), loc="outside right",
               fontsize=7, frameon=False)
    fig.suptitle(rf"Layering TDGL regimes, $\epsilon={doc['conventions']['eps']:g}$ (dashed orange: the paper's "
                 r"claimed boundaries 0.245, 0.275)", fontsize=9)
    buf = io.StringIO()
    stamp = provenance()
    meta = {"Date": None, "Creator": stamp["generator"],
            "Description": f"inputs {stamp['inputs']} sha256 {stamp['inputs_sha256']}"}
    fig.savefig(buf, format="svg", metadata=meta, dpi=150)
    plt.close(fig)
    path.write_text(buf.getvalue())


def write(out: Path = GENERATED, **kwargs: object) -> tuple[Path, Path]:
    """generated/regimes.json (with provenance) and generated/regimes.svg."""
    doc = regime_map(**kwargs)  # type: ignore[arg-type]
    doc["provenance"] = provenance()
    j = out / "regimes.json"
    j.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    s = out / "regimes.svg"
    figure(doc, s)
    return j, s


def main(argv: Sequence[str] | None = None) -> None:
    """Command line: write the regime map (optionally a coarser grid for a quick look)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=GENERATED)
    p.add_argument("--n-nu", type=int, default=N_NU)
    p.add_argument("--n-theta", type=int, default=N_THETA)
    a = p.parse_args(argv)
    nus = np.round(np.linspace(*NU_RANGE, a.n_nu), 6)
    ths = np.geomspace(*THETA_RANGE, a.n_theta)
    for path in write(a.out, nus=nus, thetas=ths):
        print(path)


if __name__ == "__main__":
    main()
