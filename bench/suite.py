"""`shearband bench [--quick] [--json] [--out DIR]`: the whole benchmark, measured in one process.

The full run (`make bench`) writes bench/results.json, bench/report.md and the PNG charts bench/*.png;
`--quick` measures only n = 100 (kernel and numpy) and the paper-setting stability bound, prints the result
and writes nothing. SHEARBAND_BENCH_TINY=1 shrinks --quick further (n = 32, a few steps) for the test suite;
the keys are the same. The measurements are in bench/speed.py and bench/accuracy.py, the charts and the
report in bench/report.py.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from shearband.rundir.files import json_safe, write_json
from shearband.solver import kernels

from . import accuracy, dns, report
from .speed import PAPER_N, BenchError, speed, stability_study

QUICK_KEYS = (
    "kernel_us_per_step_100",
    "numpy_us_per_step_100",
    "speedup_vs_numpy",
    "roofline_fraction",
    "dtau_max_predicted",
    "dtau_max_observed",
)


def quick(tiny: bool = False, log=print) -> dict:
    """The quick figures: n = 100 kernel against numpy, roofline, the paper-setting dtau bound."""
    n = 32 if tiny else PAPER_N
    sp = speed(sizes=(n,), target_s=0.005 if tiny else 0.15, repeats=2 if tiny else 9, with_pypde=False, log=log)
    row = sp["rows"][0]
    st = stability_study(sizes=(n,), quick=True, log=log)["rows"][0]
    k, npy = row["impls"]["kernel"], row["impls"]["numpy"]
    return {
        "n": n,
        "tiny": tiny,
        "kernel_us_per_step_100": k["us_per_step"],
        "numpy_us_per_step_100": npy["us_per_step"],
        "speedup_vs_numpy": npy["s_per_step"] / k["s_per_step"],
        "roofline_fraction": row["roofline_fraction"],
        "bandwidth_fraction": row["bandwidth_fraction"],
        "dtau_max_predicted": st["predicted"],
        "dtau_max_observed": st["observed_frozen"],
        "dtau_max_after_D1_decay": st["predicted_after_D1_decay"],
        "paper_dtau_inside_bound": st["paper_dtau_inside"],
        "numpy_max_rel_diff_vs_kernel": npy["max_rel_diff_vs_kernel"],
        "kernel": k["label"],
        "case": sp["case"],
        "pypde": "skipped in --quick (numba compiles for 10-20 s); see `make bench`",
    }


def full(out: Path, log=print) -> dict:
    """Every measurement; writes results.json, report.md and the charts into `out`."""
    t0 = time.perf_counter()
    res: dict = {"format": "shearband-bench/1", "machine": machine_info()}
    log("speed (side by side):")
    res["speed"] = speed(log=log)
    log("stability (predicted against observed):")
    res["stability"] = stability_study(log=log)
    log("work-precision:")
    res["work_precision"] = accuracy.work_precision(log=log)
    res["spectral_profile"] = accuracy.spectral_profile()
    log("work-precision model of time.method = auto (solver/work_precision.json):")
    res["method_model"] = accuracy.method_model(log=log)
    log("2D -> 1D switch on the paper scenes:")
    res["switch"] = accuracy.switch_study(log=log)
    log("2D direct simulation (bench/dns.py):")
    res["dns"] = dns.bench(log=log)
    res["wall_time_s"] = time.perf_counter() - t0
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "results.json", res)
    res["charts"] = [str(p) for p in report.charts(res, out)]
    (out / "report.md").write_text(report.report(res))
    write_json(out / "results.json", res)
    return res


def machine_info() -> dict:
    import platform

    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {
        "cpu": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "loadavg_at_start": list(load) if load else None,
        "kernel_builds": kernels.available(),
        "numpy": np.__version__,
        "python": sys.version.split()[0],
    }


def cli(args) -> None:
    """`shearband bench`: one-line error and exit 2 on bad input."""

    def fail(msg: str) -> None:
        print(f"shearband bench: error: {msg}", file=sys.stderr)
        raise SystemExit(2)

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        fail(f"--out {str(out)!r} exists and is not a directory")
    log = (lambda m: print(m, file=sys.stderr)) if args.json else print
    try:
        if args.quick:
            tiny = os.environ.get("SHEARBAND_BENCH_TINY", "") not in ("", "0")
            res = quick(tiny=tiny, log=log)
        else:
            res = full(out, log=log)
    except (BenchError, kernels.KernelError) as exc:
        fail(str(exc))
    if args.json:
        print(json.dumps(json_safe(res if args.quick else {k: res[k] for k in res if k != "work_precision"}), indent=1))
    elif args.quick:
        for k, v in res.items():
            print(f"{k:<30s} {v:.6g}" if isinstance(v, float) else f"{k:<30s} {v}")
    else:
        print(f"wrote {out / 'results.json'}, {out / 'report.md'} and {len(res.get('charts', []))} charts in {out}")
