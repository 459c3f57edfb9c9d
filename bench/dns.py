"""Speed of the 2D direct simulation (hydro/hydro2d.py), measured side by side in one process.

1. Per step (`step_costs`): wall seconds per ETDRK4 step at 64^2, 128^2, 256^2 on the paper's box (nu0 = 0.2,
   eps = 0.01, dt = 2: 50 steps per remap period), after a warm-up of one remap period that fills the phase cache
   (hydro2d.ETDRK4: the phi-functions of the P lattice phases, capped at PHI_CACHE_MB; the cache's memory and
   hit counts are reported).  The FFT share is the time inside the FFT calls (every call timed by a thin
   wrapper around the library's functions) over the step time, on the same steps.  Minimum over repetitions.
2. FFT library (`fft_choice`): the same steps with numpy.fft and with scipy.fft at 1 and 2 workers.
3. Against the numpy RK4 reference (`reference_speedup`): seconds per unit simulated time of hydro2d's ETDRK4 and
   of hydro/reference2d.py's RK4, each at the largest step whose density error after t = 400 is below tol (on
   32^2, where the error is measured; RK4 also within 0.9 of its stability bound at each size), per size.
4. Against the TDGL (`tdgl_comparison`): wall time of the paper-scene DNS (scenes/dns-paper-nu020.toml) against
   `shearband run` on scenes/paper-supercritical.toml with time.method = "paper" and "spectral", all to
   tau = 1.35, with each one's step error of its profile (DNS: x-rms profile at tau = 0.02; TDGL: <|A|>_xi at
   0.02 and 1.35), each against a run at half its step.

`python -m shearband.bench.dns [--quick]` prints JSON; the full run writes bench/dns.json and bench/dns.md.
`bench(log, quick)` and `report_lines(res)` are what bench/suite.py and bench/report.py call.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import scipy.fft as sfft

from shearband.hydro import hydro2d
from shearband.hydro.cost import accuracy_steps, rk4_stable_dt
from shearband.hydro.hydro2d import ETDRK4, Hydro2D, Hydro2DParams
from shearband.hydro.reference2d import Reference2D

SIZES = (64, 128, 256)
TOL = 1e-6
ROOT = Path(__file__).resolve().parent.parent


class _Clock:
    """Wraps an FFT module's rfft2 / irfft2 / rfft / irfft and adds up the wall time spent in them."""

    def __init__(self, lib: str = "scipy", workers: int | None = None) -> None:
        self.lib, self.workers, self.seconds, self.calls = lib, workers, 0.0, 0

    def _call(self, name: str, *args, **kw):
        if self.lib == "numpy":
            kw.pop("workers", None)
            fn = getattr(np.fft, name)
        else:
            if self.workers is not None:
                kw["workers"] = self.workers
            fn = getattr(sfft, name)
        t0 = time.perf_counter()
        out = fn(*args, **kw)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out

    def rfft2(self, *a, **k):
        return self._call("rfft2", *a, **k)

    def irfft2(self, *a, **k):
        return self._call("irfft2", *a, **k)

    def rfft(self, *a, **k):
        return self._call("rfft", *a, **k)

    def irfft(self, *a, **k):
        return self._call("irfft", *a, **k)


def _paper_params(N: int, **kw) -> Hydro2DParams:
    return Hydro2DParams(nu0=0.2, eps=0.01, theta0=1.0, Nx=N, Ny=N, **kw)


def step_cost(N: int, lib: str = "scipy", workers: int | None = None, steps: int = 10, repeats: int = 3,
              cache_mb: float | None = None, dt: float | None = None) -> dict:  # fmt: skip
    """ms per ETDRK4 step and FFT share at N^2 (minimum over repeats), after one remap period of warm-up."""
    md = Hydro2D(_paper_params(N, dt=dt))
    it = ETDRK4(md, md.perturbed_state(1e-5, 3, seed=0), cache_mb=cache_mb)
    clock = _Clock(lib, workers)
    saved = hydro2d.sfft
    hydro2d.sfft = clock
    try:
        it.advance(it.P * it.h0)
        best, share = math.inf, None
        for _ in range(repeats):
            clock.seconds = 0.0
            t0 = time.perf_counter()
            it.advance(it.t + steps * it.h0)
            wall = (time.perf_counter() - t0) / steps
            if wall < best:
                best, share = wall, clock.seconds / steps / wall
    finally:
        hydro2d.sfft = saved
    info = it.cache_info()
    return {"N": N, "lib": lib, "workers": workers or 1, "ms_per_step": 1e3 * best, "fft_share": share,
            "fft_calls_per_step": clock.calls / (it.steps or 1), "cache": info}  # fmt: skip


def step_costs(sizes=SIZES, steps: int = 10, repeats: int = 3, log=print) -> list[dict]:
    rows = []
    for N in sizes:
        r = step_cost(N, steps=steps, repeats=repeats)
        r["uncached_ms_per_step"] = step_cost(N, steps=max(2, steps // 3), repeats=2, cache_mb=0)["ms_per_step"]
        rows.append(r)
        log(f"  {N}^2: {r['ms_per_step']:.2f} ms/step ({100 * r['fft_share']:.0f}% FFT), uncached "
            f"{r['uncached_ms_per_step']:.2f} ms; cache {r['cache']['bytes'] / 2**20:.0f} MB of "
            f"{r['cache']['bytes_all_phases'] / 2**20:.0f} MB for all {r['cache']['phases_per_period']} phases")
    return rows


def fft_choice(N: int = 128, steps: int = 6, repeats: int = 3, log=print) -> dict:
    out = {}
    for lib, workers in (("numpy", None), ("scipy", 1), ("scipy", 2)):
        r = step_cost(N, lib, workers, steps, repeats)
        out[f"{lib}-{workers or 1}"] = {"ms_per_step": r["ms_per_step"], "fft_share": r["fft_share"]}
        log(f"  {lib} workers={workers or 1}: {r['ms_per_step']:.2f} ms/step, FFT {100 * r['fft_share']:.0f}%")
    fastest = min(out, key=lambda k: out[k]["ms_per_step"])
    return {"N": N, "rows": out, "fastest": fastest, "chosen": "scipy-1",
            "why": "scipy.fft (pocketfft) at one worker: the machine's two cores are shared, so a second worker only"
            " pays on an idle machine; numpy.fft is the same pocketfft without the workers option"}  # fmt: skip


def reference_speedup(sizes=SIZES, accuracy_grid: int = 32, t_end: float = 400.0, tol: float = TOL,
                      dts: tuple[float, ...] = (4.0, 2.0, 1.0, 0.5), log=print) -> dict:  # fmt: skip
    """Seconds per unit simulated time of ETDRK4 and of the RK4 reference, each at its step for density error tol."""
    acc = accuracy_steps(_paper_params(accuracy_grid), t_end, tol, dts)
    rows = []
    for N in sizes:
        dt_e = acc["etdrk4_dt_at_tol"]
        stable = rk4_stable_dt(_paper_params(N))
        dt_r = min(acc.get("rk4_dt_at_tol", math.inf), 0.9 * stable)
        etd = step_cost(N, steps=6, repeats=2, dt=dt_e)
        ref = Reference2D(_paper_params(N))
        md = Hydro2D(_paper_params(N))
        F = ref.from_fields(md.to_physical(md.perturbed_state(1e-5, 3, seed=0)))
        ref.rk4_step(F, 0.0, dt_r)
        best = math.inf
        for _ in range(2):
            t0 = time.perf_counter()
            for k in range(3):
                F = ref.rk4_step(F, k * dt_r, dt_r)
            best = min(best, (time.perf_counter() - t0) / 3)
        row = {"N": N, "etdrk4_dt": dt_e, "etdrk4_ms_per_step": etd["ms_per_step"], "rk4_dt": dt_r,
               "rk4_stable_dt": stable, "rk4_ms_per_step": 1e3 * best,
               "etdrk4_s_per_unit_time": etd["ms_per_step"] / 1e3 / dt_e, "rk4_s_per_unit_time": best / dt_r}
        row["speedup"] = row["rk4_s_per_unit_time"] / row["etdrk4_s_per_unit_time"]
        rows.append(row)
        log(f"  {N}^2: ETDRK4 dt {dt_e:.3g} x {etd['ms_per_step']:.1f} ms, RK4 dt {dt_r:.3g} (stable {stable:.3g}) x"
            f" {1e3 * best:.1f} ms: {row['speedup']:.1f}x per unit time")  # fmt: skip
    return {"tol": tol, "accuracy": acc, "rows": rows}


def tdgl_comparison(log=print) -> dict:
    """Wall time of the paper-scene DNS against the TDGL's two methods to tau = 1.35, with each one's step error of
    its profile: the DNS's x-rms profile <(nu - <nu>_x)^2>_x^(1/2) at tau = 0.02 (its x-dependent field has decayed
    to round-off by 0.05,
    and its x-averaged density is zero to round-off: this seed has no m_xi = 0 sine), the TDGL's <|A|>_xi at
    tau = 0.02 and 1.35 (the paper's Fig. 2 quantity), each against a run at half the step."""
    import tempfile

    from shearband.hydro import runner as dns_runner
    from shearband.hydro.scene import load as dns_load
    from shearband.solver import output as tdgl_output
    from shearband.solver import runner as tdgl_runner
    from shearband.solver.scene import load as tdgl_load

    out: dict = {}
    dns_scene = ROOT / "scenes" / "dns-paper-nu020.toml"
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        s = dns_runner.run_scene(dns_load(dns_scene), out=Path(tmp) / "dns", figures=False, progress=False)
        out["dns"] = {"wall_s": time.perf_counter() - t0, "stepping_s": s["wall_time_s"], "steps": s["steps"],
                      "grid": s["cost"]["grid"], "dt": s["model"]["h0"], "tau_end": s["tau_final"]}  # fmt: skip
        prof = {}
        for tag, sets in (("dt", []), ("dt/2", ["time.dt=1"])):
            d = Path(tmp) / f"dns-{len(prof)}"
            r = dns_runner.run_scene(dns_load(dns_scene, ["time.tau_end=0.03", "time.snapshots=0.02", *sets]), out=d,
                                     figures=False, progress=False)  # fmt: skip
            e = [x for x in r["snapshots"] if x.get("requested_tau") == 0.02][0]
            prof[tag] = np.sqrt(dns_runner.read_snapshot(d, e)["x_variance"])
        out["dns"]["x_rms_profile_step_error_at_0.02"] = float(np.abs(prof["dt"] - prof["dt/2"]).max()
                                                             / np.abs(prof["dt/2"]).max())  # fmt: skip
        tdgl_scene = ROOT / "scenes" / "paper-supercritical.toml"
        for method in ("paper", "spectral"):
            row = {}
            base = ["time.tau_end=1.35", "time.snapshots=0.02", f"time.method={method}"]
            dtau = tdgl_load(tdgl_scene, base).dtau
            for tag, sets in (("run", base), ("half", [*base, f"time.dtau={dtau / 2:g}"])):
                d = Path(tmp) / f"tdgl-{method}-{tag}"
                t0 = time.perf_counter()
                r = tdgl_runner.run_scene(tdgl_load(tdgl_scene, sets), out=d, figures=False, progress=False,
                                          switch_tol=None)  # fmt: skip
                wall = time.perf_counter() - t0
                fin = [x for x in r["snapshots"] if x["kind"] == "final"][-1]
                early = [x for x in r["snapshots"] if x.get("requested_tau") == 0.02][0]
                row[tag] = {"wall_s": wall, "steps": r["steps"], "dtau": tdgl_load(tdgl_scene, sets).dtau,
                            "status": r["status"],
                            "p135": np.abs(tdgl_output.read_field(d / fin["file"])).mean(axis=0),
                            "p002": np.abs(tdgl_output.read_field(d / early["file"])).mean(axis=0)}  # fmt: skip
            a, b = row["run"], row.pop("half")
            for key, label in (("p135", "1.35"), ("p002", "0.02")):
                p, q = a.pop(key), b[key]
                a[f"abs_profile_step_error_at_{label}"] = float(np.abs(p - q).max() / max(np.abs(q).max(), 1e-300))
            out[f"tdgl_{method}"] = a
            log(f"  TDGL {method}: {a['wall_s']:.1f} s to tau = 1.35 ({a['steps']} steps), step error of <|A|>_xi "
                f"{a['abs_profile_step_error_at_0.02']:.1e} (tau 0.02), {a['abs_profile_step_error_at_1.35']:.1e}"
                " (tau 1.35)")  # fmt: skip
    d = out["dns"]
    log(f"  DNS: {d['wall_s']:.1f} s to tau = 1.35 ({d['steps']} steps on {d['grid']}),"
        f" step error of its x-rms profile {d['x_rms_profile_step_error_at_0.02']:.1e} at tau = 0.02")  # fmt: skip
    return out


def bench(log=print, quick: bool = False, with_tdgl: bool = True) -> dict:
    """Every measurement of this module (quick: 32^2 and 48^2, few steps, no TDGL runs)."""
    t0 = time.perf_counter()
    sizes = (32, 48) if quick else SIZES
    steps, repeats = (3, 1) if quick else (10, 3)
    res: dict = {"format": "shearband-bench-dns/1"}
    log("DNS step cost:")
    res["steps"] = step_costs(sizes, steps, repeats, log=log)
    log("FFT library:")
    res["fft"] = fft_choice(sizes[-1] if quick else 128, steps, repeats, log=log)
    log("against the numpy RK4 reference at equal accuracy:")
    res["reference"] = reference_speedup(sizes, t_end=100.0 if quick else 400.0,
                                         dts=(4.0, 2.0) if quick else (4.0, 2.0, 1.0, 0.5), log=log)  # fmt: skip
    if with_tdgl and not quick:
        log("paper scene, DNS against the TDGL:")
        res["tdgl"] = tdgl_comparison(log=log)
    row128 = next((r for r in res["steps"] if r["N"] == 128), res["steps"][-1])
    ref128 = next((r for r in res["reference"]["rows"] if r["N"] == row128["N"]), res["reference"]["rows"][-1])
    res["targets"] = {"N": row128["N"], "fft_share": row128["fft_share"], "fft_share_target": 0.6,
                      "fft_share_met": row128["fft_share"] >= 0.6, "speedup_vs_rk4": ref128["speedup"],
                      "speedup_target": 5.0, "speedup_met": ref128["speedup"] >= 5.0}  # fmt: skip
    res["wall_time_s"] = time.perf_counter() - t0
    return res


def report_lines(res: dict) -> list[str]:
    """A markdown section of the DNS measurements (for bench/report.md)."""
    L = ["## 2D direct simulation (hydro/hydro2d.py, bench/dns.py)", "",
         "| grid | ms / step | FFT share | ms / step without the phase cache | cache MB (all phases) |",
         "|---|---|---|---|---|"]  # fmt: skip
    for r in res["steps"]:
        c = r["cache"]
        L.append(f"| {r['N']}^2 | {r['ms_per_step']:.2f} | {100 * r['fft_share']:.0f}% | "
                 f"{r.get('uncached_ms_per_step', float('nan')):.2f} | {c['bytes'] / 2**20:.0f} "
                 f"({c['bytes_all_phases'] / 2**20:.0f}) |")  # fmt: skip
    f = res["fft"]
    L += ["", f"FFT library at {f['N']}^2: " + ", ".join(f"{k} {v['ms_per_step']:.2f} ms" for k, v in f["rows"].items())
          + f"; fastest {f['fastest']}, chosen {f['chosen']} ({f['why']}).", "",
          f"Against the numpy RK4 reference at density error {res['reference']['tol']:g} after t = 400:", "",
          "| grid | ETDRK4 dt | ms / step | RK4 dt (stable) | ms / step | speedup per unit time |", "|---|---|---|---|---|---|"]  # noqa: E501  # fmt: skip
    for r in res["reference"]["rows"]:
        L.append(f"| {r['N']}^2 | {r['etdrk4_dt']:.3g} | {r['etdrk4_ms_per_step']:.2f} | {r['rk4_dt']:.3g} "
                 f"({r['rk4_stable_dt']:.3g}) | {r['rk4_ms_per_step']:.2f} | {r['speedup']:.1f}x |")  # fmt: skip
    t = res["targets"]
    L += ["", f"Targets at {t['N']}^2: FFT share {100 * t['fft_share']:.0f}% (target 60%: "
          f"{'met' if t['fft_share_met'] else 'missed'}); speedup {t['speedup_vs_rk4']:.1f}x (target 5x: "
          f"{'met' if t['speedup_met'] else 'missed'})."]  # fmt: skip
    if "tdgl" in res:
        d = res["tdgl"]
        L += ["", "Paper scene nu0 = 0.20 to tau = 1.35: DNS {:.0f} s ({} steps on {}, step error of its x-rms profile "
              "{:.1e} at tau = 0.02); TDGL paper method {:.1f} s (step error of <|A|>_xi {:.1e} at 0.02, {:.1e} at "
              "1.35), spectral {:.1f} s ({:.1e}, {:.1e}).".format(
                  d["dns"]["wall_s"], d["dns"]["steps"], "x".join(map(str, d["dns"]["grid"])),
                  d["dns"]["x_rms_profile_step_error_at_0.02"], d["tdgl_paper"]["wall_s"],
                  d["tdgl_paper"]["abs_profile_step_error_at_0.02"], d["tdgl_paper"]["abs_profile_step_error_at_1.35"],
                  d["tdgl_spectral"]["wall_s"], d["tdgl_spectral"]["abs_profile_step_error_at_0.02"],
                  d["tdgl_spectral"]["abs_profile_step_error_at_1.35"])]  # fmt: skip
    return L


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m shearband.bench.dns", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small grids, few steps; prints JSON, writes nothing")
    p.add_argument("--no-tdgl", action="store_true", help="skip the TDGL comparison")
    p.add_argument("--out", default=str(ROOT / "bench"), help="output directory of the full run")
    args = p.parse_args(argv)
    def log(m: str) -> None:
        print(m, file=sys.stderr)

    res = bench(log=log, quick=args.quick, with_tdgl=not args.no_tdgl)
    text = json.dumps(res, indent=1, default=float)
    if args.quick:
        print(text)
        return 0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "dns.json").write_text(text + "\n")
    (out / "dns.md").write_text("\n".join(report_lines(res)) + "\n")
    print(f"wrote {out / 'dns.json'} and {out / 'dns.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
