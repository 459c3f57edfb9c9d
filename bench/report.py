"""Charts (bench/*.png, matplotlib Agg) and bench/report.md from the results dict of `make bench`."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

from shearband.rundir import figstyle  # noqa: E402

from . import accuracy, dns  # noqa: E402

_STYLE = {
    "kernel": ("C0", "o", "paper's scheme: generated kernel (RK4 + FD)"),
    "numpy": ("C1", "s", "paper's scheme: numpy reference"),
    "pypde": ("C2", "^", "paper's scheme: py-pde (numba RHS)"),
    "spectral-uniform": ("C3", "v", "IFRK4 pseudo-spectral, uniform dt"),
    "spectral-graded": ("C4", "D", "IFRK4 pseudo-spectral, graded dt"),
}


def _dress(ax: plt.Axes) -> None:
    """The benchmark figures' look: small title, log grid, small legend."""
    ax.title.set_fontsize(8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def charts(res: dict, out: Path) -> list[Path]:
    out = Path(out)
    paths = [_speed(res["speed"], out / "speed.png"), _roofline(res["speed"], out / "roofline.png")]
    paths.append(_stability(res["stability"], out / "stability.png"))
    for name, wp in res.get("work_precision", {}).items():
        paths.append(_work_precision(wp, out / f"work_precision_{name}.png"))
    return paths


def _ticks(ax, ns) -> None:
    ax.set_xticks(ns, [str(n) for n in ns])
    ax.xaxis.set_minor_formatter(NullFormatter())


def _speed(sp: dict, path: Path) -> Path:
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    rows = sp["rows"]
    ns = [r["n"] for r in rows]
    for name in ("kernel", "numpy", "pypde"):
        pts = [(r["n"], r["impls"][name]) for r in rows if name in r["impls"]]
        if not pts:
            continue
        c, m, _ = _STYLE[name]
        label = pts[0][1]["label"]
        a.loglog([p[0] for p in pts], [p[1]["us_per_step"] for p in pts], marker=m, color=c, label=label)
        if name != "kernel":
            b.semilogx([p[0] for p in pts], [p[1]["ratio_to_kernel"] for p in pts], marker=m, color=c, label=label)
    a.set(xlabel="n (n x n grid)", ylabel="us per RK4 step", title=f"seconds per step, {sp['case']}")
    _ticks(a, ns)
    b.set(xlabel="n", ylabel="time / generated kernel's time", title="ratio to the generated kernel (same run)")
    _ticks(b, ns)
    for ax in (a, b):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    a.title.set_fontsize(8)
    fig.tight_layout()
    return figstyle.save(fig, path)


def _roofline(sp: dict, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    peak = sp["flops_probe"]["flops_per_s"] / 1e9
    ai = sp["counts"]["intensity_flop_per_byte"]
    xs = [0.02, 100]
    ax.axhline(peak, color="k", lw=1, label=f"dgemm, 1 thread: {peak:.0f} GFLOP/s")
    for i, r in enumerate(sp["rows"]):
        bw = r["bandwidth_bytes_per_s"] / 1e9
        c = f"C{i}"
        knee = [xs[0], peak / bw, xs[1]]  # the ridge point: bandwidth-bound to its left, flop-bound to its right
        ax.loglog(knee, [min(peak, x * bw) for x in knee], color=c, lw=0.8, ls="--")
        label = f"n = {r['n']}: {100 * r['roofline_fraction']:.0f}% of {bw:.0f} GB/s x {ai:.2f} flop/B"
        ax.loglog([ai], [r["kernel_flops_per_s"] / 1e9], "o", color=c, label=label)
    ax.set(xlabel="arithmetic intensity (flop / byte, counted from the generated code)", ylabel="GFLOP/s",
           title="roofline of the generated kernel (quintic2d), bandwidth measured at each footprint")  # fmt: skip
    _dress(ax)
    fig.tight_layout()
    return figstyle.save(fig, path)


def _stability(st: dict, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    rows = st["rows"]
    ns = [r["n"] for r in rows]
    ax.loglog(ns, [r["predicted"] for r in rows], "k-", label="predicted: stepper bound (worst stage time, D1 = D1_0)")
    ax.loglog(ns, [r["predicted_after_D1_decay"] for r in rows], "k:", label="predicted once D1 has decayed")
    ax.loglog(
        ns, [r["observed_frozen"] for r in rows], "o", color="C3", label="observed, D1 frozen at D1_0 (bisection)"
    )
    td = [(r["n"], r["observed_time_dependent_run"]) for r in rows if "observed_time_dependent_run" in r]
    if td:
        ax.loglog(*zip(*td, strict=True), "x", color="C0", ms=8, label="observed, the real run to tau = 0.1")
    ax.axhline(1e-4, color="C2", lw=1, label="the paper's dtau = 1e-4")
    ax.plot([100], [1e-4], "*", color="C2", ms=14, label="the paper's setting (100 x 100)")
    ax.set(xlabel="n", ylabel="dtau_max", title=f"RK4 + FD stability, {st['case']}")
    _ticks(ax, ns)
    _dress(ax)
    fig.tight_layout()
    return figstyle.save(fig, path)


def _work_precision(wp: dict, path: Path) -> Path:
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8))
    runs = wp["runs"]
    for method, (c, m, label) in _STYLE.items():
        rs = [r for r in runs if r["method"] == method]
        if not rs:
            continue
        a.loglog([r["wall_s"] for r in rs], [max(r["error"], 1e-16) for r in rs], m, color=c, ms=4, label=label,
                 alpha=0.8)  # fmt: skip
        if method.startswith("spectral"):
            for n in sorted({r["n"] for r in rs}):
                line = sorted((r for r in rs if r["n"] == n), key=lambda r: r["wall_s"])
                a.loglog([r["wall_s"] for r in line], [max(r["error"], 1e-16) for r in line], "-", color=c, lw=0.5)
        if method == "kernel":
            for n in sorted({r["n"] for r in rs}):
                line = sorted((r for r in rs if r["n"] == n), key=lambda r: r["wall_s"])
                a.loglog([r["wall_s"] for r in line], [r["error"] for r in line], "-", color=c, lw=0.7)
                a.annotate(f"n={n}", (line[0]["wall_s"], line[0]["error"]), fontsize=6, color=c)
    paper = [r for r in runs if r.get("paper_setting")]
    if paper:
        a.loglog([paper[0]["wall_s"]], [paper[0]["error"]], "*", color="k", ms=15, label="the paper's setting")
    a.set(xlabel="wall time (s)", ylabel="max error / max|A_ref|", title=f"{wp['scene']}: error at tau = {wp['tau']:g}")
    a.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=7)
    # error components of the paper's scheme against dtau
    fd = [r for r in runs if r["method"] == "kernel"]
    for i, n in enumerate(sorted({r["n"] for r in fd})):
        line = sorted((r for r in fd if r["n"] == n), key=lambda r: r["dtau"])
        b.loglog([r["dtau"] for r in line], [r["error"] for r in line], "o-", color=f"C{i}", ms=3, label=f"n={n} total")
        te = [(r["dtau"], r["time_error"]) for r in line if r.get("time_error")]
        if te:
            b.loglog(*zip(*te, strict=True), "x--", color=f"C{i}", ms=4, lw=0.7)
    for method in ("spectral-uniform", "spectral-graded"):
        pts = wp["orders"].get(f"{method}_time_points") or []
        if pts:
            c, m, label = _STYLE[method]
            b.loglog(*zip(*pts, strict=True), m + "-", color=c, ms=4, label=f"{label} (n = 128; dt_max if graded)")
    b.set(xlabel="dtau", ylabel="error", title="paper's scheme: total (o) and time error alone (x); IFRK4 (time)")
    b.title.set_fontsize(8)
    b.grid(True, which="both", alpha=0.3)
    b.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    return figstyle.save(fig, path)


# --- report ---------------------------------------------------------------------------------------------
def _f(x, fmt=".3g") -> str:
    return "-" if x is None else format(x, fmt)


def report(res: dict) -> str:
    sp, st = res["speed"], res["stability"]
    L = ["# `make bench`: speed against accuracy", ""]
    m = res["machine"]
    L += [
        f"Machine: {m['cores']} cores, load average at start {m['loadavg_at_start']} (other processes were running:"
        " every figure is measured side by side in this one run; ratios are the trustworthy part).",
        f"Kernel builds: {', '.join(m['kernel_builds'])}; numpy {m['numpy']};"
        f" py-pde {sp.get('pypde') or 'not installed'}.",
        f"Total bench time {res.get('wall_time_s', 0):.0f} s.",
        "",
        *_summary(res),
        "## 1. Speed, side by side",
        "",
        f"Case: {sp['case']}; dtau = half the stability bound at each n; seconds per step = minimum over"
        " interleaved repetitions.",
        "",
        "| n | kernel us/step | numpy us/step | py-pde us/step | numpy / kernel | py-pde / kernel |"
        " kernel updates/s (point-stage) | roofline fraction |"
        " max rel. diff vs kernel after 20 steps (numpy, py-pde) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sp["rows"]:
        im = r["impls"]
        k, npy, pp = im["kernel"], im.get("numpy"), im.get("pypde")
        L.append(
            f"| {r['n']} | {k['us_per_step']:.1f} | {_f(npy and npy['us_per_step'], '.1f')} |"
            f" {_f(pp and pp['us_per_step'], '.1f')} | {_f(npy and npy['ratio_to_kernel'], '.1f')} |"
            f" {_f(pp and pp['ratio_to_kernel'], '.1f')} | {k['point_stage_updates_per_s']:.3g} |"
            f" {100 * r['roofline_fraction']:.0f}% | {_f(npy and npy['max_rel_diff_vs_kernel'], '.1e')},"
            f" {_f(pp and pp['max_rel_diff_vs_kernel'], '.1e')} |"
        )
    c = sp["counts"]
    L += [
        "",
        f"Counted from the generated code ({c['counted_from']}): {c['flops_per_point_step']} flops and"
        f" {c['bytes_per_point_step']} bytes per point per RK4 step ({c['flops_per_point_stage']:g} flops,"
        f" {c['bytes_per_point_stage']:g} B per point per stage; intensity {c['intensity_flop_per_byte']:.3f}"
        f" flop/B). Not counted: {c['not_counted']}. Flop ceiling: {sp['flops_probe']['probe']},"
        f" {sp['flops_probe']['flops_per_s'] / 1e9:.1f} GFLOP/s. Bandwidth at each n's footprint (4 complex n x n"
        " arrays), best of numpy add, copy, scale: "
        + ", ".join(f"n={r['n']}: {r['bandwidth_bytes_per_s'] / 1e9:.0f} GB/s" for r in sp["rows"])
        + ". The roofline min(flop ceiling, intensity x bandwidth) is set by "
        + ", ".join(
            f"n={r['n']}: {_bound(r, sp)} ({100 * r['bandwidth_fraction']:.0f}% of the bandwidth)" for r in sp["rows"]
        )
        + ": where the four arrays sit in L2 (n <= 100) the measured bandwidth times the intensity is above the"
        " one-thread dgemm rate.",
        "",
        "py-pde: its own fixed-step RK4 (`RungeKuttaSolver(adaptive=False)`, numba backend) around a custom numba"
        " right-hand side with the stencils (18)-(20), the mixed term and the closed-form D1(tau), D2(tau) at each"
        " stage time: py-pde expresses all of Eq. (17) this way, nothing is approximated. (Its expression-string"
        " `PDE` also parses `d_dx(d_dy(A))` and `exp(...t...)`, but compiles for 10-20 s per expression here; not"
        " benchmarked.) py-pde numba compile time per grid: "
        + ", ".join(f"n={r['n']}: {_f(r['pypde_compile_s'], '.1f')} s" for r in sp["rows"])
        + ". OpenMP: not built (the one-thread kernel is bandwidth-bound at 256 x 256 and above).",
        "",
        "## 2. Stability of RK4 + central differences",
        "",
        "Bound (solver/stepper.py `stability`, reused): the discrete operator's eigenvalues on the periodic grid"
        " are lambda(a, b) = sigma_c - 4 D1 sin^2(a/2)/h^2 - 4 D sin^2(b/2)/h^2 - D2 sin a sin b / h^2, real;"
        f" RK4 is stable for lambda dtau in [{st['rk4_real_axis_limit']:.6f}, 0]; dtau_max = 2.785 / |lambda_min|"
        " over every stage time of the run. Observed: bisection on dtau with the stepper's blow-up detection"
        " (seeded noise 1e-10, blow-up = growth past 1e-2, 800 steps, resolution 0.2%).",
        "",
        f"Case: {st['case']}; D1, D2 at tau = 0: {st['D1_D2_at_tau0']}.",
        "",
        "| n | predicted (worst stage) | observed, D1 frozen at D1_0 | observed / predicted |"
        " predicted once D1 decayed | observed, real run to tau = 0.1 | paper's 1e-4 inside |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in st["rows"]:
        L.append(
            f"| {r['n']} | {r['predicted']:.4e} | {r['observed_frozen']:.4e} | {r['observed_over_predicted']:.4f} |"
            f" {r['predicted_after_D1_decay']:.4e} | {_f(r.get('observed_time_dependent_run'), '.4e')} |"
            f" {'yes' if r['paper_dtau_inside'] else 'NO'} |"
        )
    L += [
        "",
        "The real run's D1(tau) decays within tau ~ 0.05, so a run whose dtau lies between the two predictions is"
        " unstable only for a few dozen early steps and does not blow up: its observed limit is the late-time"
        " bound. The runner refuses above the worst-stage bound (conservative).",
        "",
        "## 3. Work-precision",
        "",
        "Methods: the paper's scheme (classic RK4 + the central differences (18)-(20), the generated kernel, and"
        " the numpy reference and py-pde on the same scheme) and the pseudo-spectral integrating-factor RK4 of"
        " solver/spectral.py (Lawson IFRK4: the linear part, diagonal in Fourier space, integrated exactly with"
        " the Gauss-Legendre integral of D1(tau), D2(tau) over each stage; the nonlinear part by RK4), with"
        " uniform steps and with graded steps dt = dt_max clip(tau, 0.01, 1). Error = max |A - A_ref| / max|A_ref|"
        " on the run's grid at the stated tau; wall time of the whole integration.",
        "",
        "Uniform IFRK4 steps lose their order on these scenes (the data start with short waves decaying at rates"
        " up to D k^2 ~ 10^3 and, in the paper scene, D1(tau) decays on tau ~ 0.02: the linear part is exact, but"
        " the nonlinear products of those fast modes need dt x rate <~ 1); steps graded in proportion to tau"
        " restore fourth order, and that variant wins. The paper's scheme cannot use large steps anywhere: its"
        " step is capped by the stability bound at every tau, where its time error is already negligible.",
        "",
    ]
    prof = res.get("spectral_profile")
    if prof:
        L += [
            "Where an IFRK4 step goes (why its nonlinear term is numpy, not a generated kernel): "
            + ", ".join(
                f"n = {n}: step {1e3 * p['step_s']:.2f} ms, its 8 FFTs {1e3 * p['fft_s']:.2f} ms, the 4 pointwise"
                f" nonlinear evaluations {1e3 * p['nonlinear_pointwise_s']:.3f} ms"
                f" ({100 * p['nonlinear_fraction']:.0f}%)"
                for n, p in prof.items()
            )
            + ". The rest is the complex multiply-adds of the stages and, with time-dependent D1, the stage"
            " factors exp(Lambda).",
            "",
        ]
    for name, wp in res.get("work_precision", {}).items():
        ref, o, eq = wp["reference"], wp["orders"], wp["equal_accuracy"]
        L += [
            f"### {name}, error at tau = {wp['tau']:g}",
            "",
            f"Why this scene and time: {wp['why']}.",
            "",
            f"Reference: {ref['method']}, {ref['steps']} steps, {ref['wall_s']:.1f} s; max|A_ref| ="
            f" {ref['max_abs']:.3e}. Convergence: against twice the step it differs by"
            f" {ref['diff_vs_twice_the_step']:.1e} (time error ~ {ref['estimated_time_error']:.1e}), against n = 96"
            f" by {ref['diff_vs_n96']:.1e}: converged to about {ref['converged_to']:.0e} relative.",
            "",
            f"Measured orders: paper's scheme in space {_f(o.get('fd_space_order'), '.2f')} (n >= 50, smallest"
            f" dtau), in time {_f(o.get('fd_time_order'), '.2f')} (time error alone at n ="
            f" {o.get('fd_time_points', {}).get('n', '-')}); IFRK4 in time: uniform steps"
            f" {_f(o.get('spectral-uniform_time_order'), '.2f')}, graded steps"
            f" {_f(o.get('spectral-graded_time_order'), '.2f')} (n = 128); IFRK4 in space (graded, smallest dt):"
            " " + ", ".join(f"n={n}: {e:.1e}" for n, e in o.get("spectral_space_error_by_n", [])) + ".",
            "",
            "| target error | cheapest paper's-scheme run | cheapest IFRK4 run | FD cost / IFRK4 cost |"
            " paper setting's cost / IFRK4 cost |",
            "|---|---|---|---|---|",
        ]
        for t in eq["targets"]:
            L.append(
                f"| {t['target']:.2e} | {_run(t['fd'])} | {_run(t['spectral'])} |"
                f" {_f(t.get('fd_over_spectral_cost'), '.1f')} | {_f(t.get('paper_over_spectral_cost'), '.1f')} |"
            )
        if "paper_setting" in eq:
            p = eq["paper_setting"]
            L += ["", f"The paper's setting (n = 100, dtau = 1e-4, {p['steps']} steps): error {p['error']:.2e},"
                      f" {p['wall_s']:.2f} s."]  # fmt: skip
        peers = [r for r in wp["runs"] if r["method"] in ("numpy", "pypde")]
        if peers:
            L += ["", "Peers on the same scheme (the same steps as the kernel; their difference from the kernel"
                  " relative to the final max|A| and, in brackets, to the initial one): " + "; ".join(
                f"{r['method']} n = {r['n']}: error {r['error']:.2e} in {r['wall_s']:.2f} s"
                f" (vs kernel {r['max_rel_diff_vs_kernel']:.1e} [{_f(r.get('max_diff_over_initial_max'), '.1e')}])"
                for r in peers) + ". Round-off is amplified by the dynamics: the paper scene decays by 1e-13, so"
                " differences of order 1e-16 of the initial field are large against the final one; band-demo grows"
                " its bands from small seeds by about e^25."]  # fmt: skip
        if eq.get("reference_floor"):
            L += ["", f"Targets below 3 x the reference's accuracy ({eq['reference_floor']:.0e}) are not listed."]
        L.append("")
    sw = res.get("switch")
    if sw:
        L += [
            "## 4. Model no more than a scene needs: the 2D -> 1D switch",
            "",
            f"Tolerance switch_tol = {sw['switch_tol']:g} (solver/runner.py), criterion: "
            + next((sw[n]["switch"]["criterion"] for n in ("paper-supercritical", "paper-subcritical") if n in sw), "-")
            + ". Where the xi-structure of the initial data persists (the H1-H3 closure: D1, D2 -> 0) the criterion"
            " never holds and the run stays 2D (no switch: the wall times then differ by noise alone). Cubic scenes"
            " never touch quintic terms: the cubic kernels contain no gamma_bar (tests/bench/test_bench.py reads the"
            " generated source).",
            "",
            "| scene | switch at tau (step) | wall 2D | wall with switch | saved | final max abs diff | allowed |",
            "|---|---|---|---|---|---|---|",
        ]
        for name in ("paper-supercritical", "paper-subcritical"):
            r = sw.get(name)
            if not r:
                continue
            L.append(
                f"| {name} | {_f(r['switch'].get('tau'), '.4g')} ({r['switch'].get('step')}) | {r['wall_s_2d']:.2f} s |"
                f" {r['wall_s_switch']:.2f} s | {100 * r['time_saved_fraction']:.0f}% |"
                f" {_f(r['final_max_abs_diff'], '.1e')} | {r['allowed']:.1e} |"
            )
        L.append("")
    L += accuracy.report_lines(res.get("method_model"))
    if "dns" in res:
        L += dns.report_lines(res["dns"]) + [""]
    return "\n".join(L) + "\n"


def _bound(r: dict, sp: dict) -> str:
    return "the flop ceiling" if r["roofline_flops_per_s"] >= 0.999 * sp["flops_probe"]["flops_per_s"] else "bandwidth"


def _summary(res: dict) -> list[str]:
    """The headline figures, first."""
    sp, st = res["speed"], res["stability"]
    rows = {r["n"]: r for r in sp["rows"]}
    L = ["## Summary", ""]
    for n in (100, 256):
        r = rows.get(n)
        if not r:
            continue
        im = r["impls"]
        pp = im.get("pypde")
        L.append(
            f"- n = {n}: generated kernel {im['kernel']['us_per_step']:.1f} us/step;"
            f" {im['numpy']['ratio_to_kernel']:.1f}x faster than the numpy reference"
            + (f", {pp['ratio_to_kernel']:.1f}x faster than py-pde" if pp else "")
            + f"; {100 * r['roofline_fraction']:.0f}% of the roofline (bound by {_bound(r, sp)})."
        )
    p = next((r for r in st["rows"] if r["n"] == 100), None)
    if p:
        L.append(
            f"- dtau_max at the paper's setting (100 x 100, nu0 = 0.20): predicted {p['predicted']:.4e} (worst stage,"
            f" D1 = D1_0), observed {p['observed_frozen']:.4e} (D1 frozen at D1_0); {p['predicted_after_D1_decay']:.4e}"
            f" once D1 has decayed, observed on the real run {_f(p.get('observed_time_dependent_run'), '.4e')}. The"
            f" paper's dtau = 1e-4 is {'inside' if p['paper_dtau_inside'] else 'OUTSIDE'} the bound"
            f" ({p['predicted'] / 1e-4:.2f}x margin)."
        )
    for name, wp in res.get("work_precision", {}).items():
        first = next((t for t in wp["equal_accuracy"]["targets"] if t.get("spectral") and t.get("fd")), None)
        if first:
            fd, sp_ = first["fd"], first["spectral"]
            L.append(
                f"- {name} (tau = {wp['tau']:g}): at error {first['target']:.1e} the cheapest paper's-scheme run costs"
                f" {fd['wall_s']:.3g} s (n = {fd['n']}), the best method ({sp_['method']}, n = {sp_['n']})"
                f" {sp_['wall_s']:.3g} s: {first['fd_over_spectral_cost']:.0f}x less."
            )
    sw = res.get("switch", {})
    for name in ("paper-supercritical", "paper-subcritical"):
        r = sw.get(name)
        if r:
            if not r["switch"].get("switched"):
                L.append(f"- 2D -> 1D switch on {name}: does not switch (the xi-structure stays above switch_tol).")
                continue
            L.append(
                f"- 2D -> 1D switch on {name}: at tau = {_f(r['switch'].get('tau'), '.3g')}, saves"
                f" {100 * r['time_saved_fraction']:.0f}% of the wall time; final field changed by"
                f" {_f(r['final_max_abs_diff'], '.1e')} (tolerance {r['allowed']:.1e})."
            )
    return L + [""]


def _run(r: dict | None) -> str:
    if r is None:
        return "not reached"
    return (
        f"{r['method']} n = {r['n']}, dt {r['dtau']:.3g}, {r['steps']} steps: {r['error']:.1e} in {r['wall_s']:.3g} s"
    )


if __name__ == "__main__":  # pragma: no cover - `python -m shearband.solver.bench_report [bench/results.json]`
    import json
    import sys

    src = Path(sys.argv[1] if len(sys.argv) > 1 else "bench/results.json")
    res = json.loads(src.read_text())
    res["charts"] = [str(p) for p in charts(res, src.parent)]
    (src.parent / "report.md").write_text(report(res))
    src.write_text(json.dumps(res, indent=1) + "\n")
    print(f"wrote {src.parent / 'report.md'} and {len(res['charts'])} charts")
